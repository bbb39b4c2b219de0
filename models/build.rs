//! Discovers the machine variants (`models/NAME/NAME.rs`) so that adding a
//! variant is adding its folder: nothing to register by hand.

#[path = "build/discover.rs"]
mod discover;

fn main() {
    let root = std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").unwrap());
    // A new or removed folder, or an edited model file, reruns discovery.
    println!("cargo:rerun-if-changed={}", root.display());
    let variants = discover::variants(&root).expect("the models folder is readable");
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("machines.rs");
    std::fs::write(out, discover::generate(&variants)).expect("OUT_DIR is writable");
}

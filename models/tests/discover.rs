//! The build script's discovery of machine variants: a new folder with its
//! model file is a new variant, and nothing else is.

#[path = "../build/discover.rs"]
mod discover;

use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("awp-discover-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn write(path: &Path, text: &str) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, text).unwrap();
}

#[test]
fn a_folder_with_its_model_file_is_a_variant() {
    let d = scratch("new");
    // What a user adds: a folder, its model file and its parameters.
    write(
        &d.join("boom_awp/boom_awp.rs"),
        "//! A boom lift.\nawp_derive::model! {\n    /// Boom.\n    pub struct BoomAwp;\n    coordinates { y }\n}\n",
    );
    write(&d.join("boom_awp/boom_awp.json"), "{}");
    // Not variants: the crate's sources, a folder of data, a stray file.
    write(&d.join("src/lib.rs"), "");
    write(&d.join("reference/data.csv"), "");
    write(&d.join("notes.rs"), "");
    let found = discover::variants(&d).unwrap();
    assert_eq!(found.len(), 1, "{found:?}");
    assert_eq!(found[0].module, "boom_awp");
    assert_eq!(found[0].model, Ok("BoomAwp".to_string()));
    let code = discover::generate(&found);
    assert!(code.contains("pub mod boom_awp;"), "{code}");
    assert!(
        code.contains(
            "visitor.visit::<crate::boom_awp::BoomAwp, { crate::boom_awp::BoomAwp::N }>();"
        ),
        "{code}"
    );
    assert!(
        code.contains(r#"pub const MACHINE_FOLDERS: &[&str] = &["boom_awp"];"#),
        "{code}"
    );
}

#[test]
fn a_folder_whose_file_declares_no_model_is_a_compile_error() {
    let d = scratch("bad");
    write(&d.join("empty_awp/empty_awp.rs"), "// nothing yet\n");
    write(
        &d.join("Bad-Name/Bad-Name.rs"),
        "awp_derive::model! { pub struct B; }",
    );
    let code = discover::generate(&discover::variants(&d).unwrap());
    assert!(
        code.contains("compile_error!") && code.contains("empty_awp.rs: no `model!"),
        "{code}"
    );
    assert!(
        code.contains("models/Bad-Name: a machine's folder name is its module's"),
        "{code}"
    );
    assert!(!code.contains("pub mod empty_awp"), "{code}");
    // A keyword or the crate's own module as a folder name; a struct named
    // in a comment before the real one; the crate's own folders skipped.
    write(
        &d.join("type/type.rs"),
        "awp_derive::model! { pub struct T; }",
    );
    write(
        &d.join("registry/registry.rs"),
        "awp_derive::model! { pub struct R; }",
    );
    write(&d.join("tests/tests.rs"), "// not a machine");
    write(
        &d.join("boom/boom.rs"),
        "awp_derive::model! {\n    /// The struct of the boom.\n    /* struct Nope; */\n    pub struct Boom;\n}\n",
    );
    let found = discover::variants(&d).unwrap();
    assert!(!found.iter().any(|v| v.module == "tests"), "{found:?}");
    let boom = found.iter().find(|v| v.module == "boom").unwrap();
    assert_eq!(boom.model, Ok("Boom".to_string()));
    let code = discover::generate(&found);
    assert!(
        code.contains("models/type: a machine's folder name")
            && code.contains("models/registry: a machine's folder name"),
        "{code}"
    );
    // Each variant's name is checked against its folder's at compile time.
    assert!(
        code.contains("crate::registry::same_name(<crate::boom::Boom as ::awp_runtime::Model<{ crate::boom::Boom::N }>>::NAME, \"boom\")"),
        "{code}"
    );
}

#[test]
fn same_name_compares_whole_names() {
    assert!(models::registry::same_name("boom_awp", "boom_awp"));
    assert!(!models::registry::same_name("boom2", "boom_2"));
    assert!(!models::registry::same_name("boom", "boom_awp"));
}

#[test]
fn the_shipped_folders_are_the_registry() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let found: Vec<String> = discover::variants(root)
        .unwrap()
        .into_iter()
        .map(|v| v.module)
        .collect();
    assert_eq!(found, models::registry::FOLDERS);
}

//! A user adds a machine variant the way the README's tutorial says: a new
//! folder under `models/` with its model file, parameter file and a
//! scenario — nothing else edited. In a copy of the workspace, the new
//! variant must then be listed by `awp models`, simulate, and be covered
//! by the all-variants tests.
//!
//! It builds the copy's own crates (a few minutes), so it is ignored by
//! `cargo test --workspace` and run by `.ci/run`:
//! `cargo test --workspace --test new_variant -- --ignored`. The copy builds
//! into this workspace's target folder, with the whole workspace's features
//! as `cargo test --workspace` resolved them, so that it reuses the
//! registry's crates compiled there and compiles only its own. Cargo names
//! a workspace crate's artifacts by its path relative to the workspace and
//! its version, which the copy would share: the copy's crates are given
//! another version ([`COPY_VERSION`]), so that their artifacts stay apart.
//! The one file the copy replaces is the linked `target/debug/awp`, which
//! the next build of this workspace links back.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The workspace's root.
fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Copies `from` into `to`, leaving out build outputs and results.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().flatten() {
        let name = entry.file_name();
        if ["target", "results", ".git", ".venv"].contains(&name.to_string_lossy().as_ref()) {
            continue;
        }
        let (src, dst) = (entry.path(), to.join(&name));
        if src.is_dir() {
            copy_tree(&src, &dst);
        } else {
            std::fs::copy(&src, &dst).unwrap();
        }
    }
}

/// The version of the copy's crates: not the workspace's, so that their
/// artifacts in the shared target folder are not this workspace's.
const COPY_VERSION: &str = "0.0.0-copy";

/// Gives the copy's crates [`COPY_VERSION`].
fn set_copy_version(copy: &Path) {
    let manifest = copy.join("Cargo.toml");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let version = text
        .lines()
        .find(|l| l.starts_with("version = "))
        .expect("the workspace's manifest sets its crates' version")
        .to_string();
    let text = text.replacen(&version, &format!("version = \"{COPY_VERSION}\""), 1);
    std::fs::write(&manifest, text).unwrap();
}

/// What the user writes: the boom variant under a new name, its
/// parameters extending the reference machine's.
fn add_variant(models: &Path) {
    let dir = models.join("user_boom");
    std::fs::create_dir_all(&dir).unwrap();
    let boom = models.join("luffing_awp");
    let model = std::fs::read_to_string(boom.join("luffing_awp.rs"))
        .unwrap()
        .replace("LuffingAwp", "UserBoom");
    std::fs::write(dir.join("user_boom.rs"), model).unwrap();
    let params = std::fs::read_to_string(boom.join("luffing_awp.json"))
        .unwrap()
        .replace("\"luffing_awp\"", "\"user_boom\"");
    std::fs::write(dir.join("user_boom.json"), params).unwrap();
    let curb = std::fs::read_to_string(boom.join("curb.json"))
        .unwrap()
        .replace("\"luffing_awp\"", "\"user_boom\"")
        .replace("\"luffing_awp.json\"", "\"user_boom.json\"")
        .replace("\"t_end\": 5.0", "\"t_end\": 1.5");
    std::fs::write(dir.join("curb.json"), curb).unwrap();
}

/// Runs cargo in `dir` with the target folder `target`, offline (every
/// crate is already in the local registry: this workspace was built).
fn cargo(dir: &Path, target: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO"))
        .args(args)
        .arg("--offline")
        .current_dir(dir)
        .env("CARGO_TARGET_DIR", target)
        .output()
        .expect("cargo runs")
}

#[test]
#[ignore = "builds a copy of the workspace; run by .ci/run"]
fn a_new_folder_is_a_new_variant_listed_simulated_and_tested() {
    let scratch = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("new_variant");
    let copy = scratch.join("workspace");
    let _ = std::fs::remove_dir_all(&copy);
    copy_tree(&root(), &copy);
    set_copy_version(&copy);
    add_variant(&copy.join("models"));
    let target = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("..");
    let built = cargo(&copy, &target, &["build", "--workspace", "--bin", "awp"]);
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let awp = target.join("debug").join("awp");
    let run = |args: &[&str]| {
        let o = Command::new(&awp)
            .args(args)
            .current_dir(&copy)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "awp {args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let listed = run(&["models"]);
    assert!(listed.contains("user_boom"), "{listed}");
    let said = run(&["simulate", "models/user_boom/curb.json", "--no-plots"]);
    assert!(said.contains("user_boom: 1501 rows"), "{said}");
    assert!(copy.join("results/user_boom/curb/timeseries.csv").is_file());
    let header = std::fs::read_to_string(copy.join("results/user_boom/curb/timeseries.csv"))
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .to_string();
    assert!(
        header.contains(",beta,") && header.contains(",M_b,"),
        "{header}"
    );
    // The all-variants tests of the copy cover it.
    let tested = cargo(
        &copy,
        &target,
        &["test", "--workspace", "--test", "variants"],
    );
    let out = String::from_utf8_lossy(&tested.stdout);
    assert!(
        tested.status.success(),
        "{out}{}",
        String::from_utf8_lossy(&tested.stderr)
    );
    assert!(
        out.contains("every_variant_stands_and_runs_every_scenario_of_its_folder ... ok"),
        "{out}"
    );
}

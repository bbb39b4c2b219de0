//! What the command-line tests share: running the binary in a scratch
//! folder, and the shape of a clean error.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn awp(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_awp"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the awp binary runs")
}

/// The `models` folder, with the shipped parameter files and scenarios.
pub fn models() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../models")
}

/// A scratch directory with copies of the reference files.
pub fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("awp-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for f in ["medium_awp.json", "curb.json"] {
        std::fs::copy(models().join("medium_awp").join(f), d.join(f)).unwrap();
    }
    d
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// One line, starting with "error:", exit code 1, no panic.
pub fn assert_clean_error(o: &Output, contains: &[&str]) {
    let e = stderr(o);
    assert_eq!(o.status.code(), Some(1), "stderr: {e}");
    assert!(e.starts_with("error: "), "{e}");
    assert!(
        !e.contains("panicked") && !e.contains("RUST_BACKTRACE"),
        "{e}"
    );
    for c in contains {
        assert!(e.contains(c), "expected `{c}` in: {e}");
    }
}

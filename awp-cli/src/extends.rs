//! Parameter files that start from another: `"extends": "../medium_awp/
//! medium_awp.json"` reads that file first (relative to this one, and
//! itself possibly extending another), then this file's keys override it:
//! objects are merged key by key (so `"tyre": {"k_t": 7e5}` changes one
//! value of the group), anything else is replaced, new groups are added,
//! and `null` removes a key (`"sm": null` for a derived model without that
//! group): a JSON merge patch as RFC 7386 defines it.

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::app_err;
use crate::error::AppError;
use crate::files::load_referenced;

/// The key naming the file a parameter file extends.
const EXTENDS: &str = "extends";

/// The longest chain of files extending each other.
const MAX_CHAIN: usize = 32;

/// Parameters as JSON with their `extends` chain applied, and the origin
/// that names them in messages: the file, or the file and those it
/// extends (`boom.json (extending ../medium_awp/medium_awp.json)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Extended {
    pub value: Value,
    pub origin: String,
}

/// Applies the `extends` chain of `value`, read from `origin` in the
/// folder `dir`. A cycle, a chain longer than 32, a base that cannot be
/// read or is not an object, and an `extends` that is not a path are
/// errors naming the file and the key.
pub fn resolve(value: Value, origin: &str, dir: &Path) -> Result<Extended, AppError> {
    let mut chain: Vec<PathBuf> = Vec::new();
    let mut layers = vec![value];
    let mut names = vec![origin.to_string()];
    let mut dir = dir.to_path_buf();
    let first = canonical(Path::new(origin));
    while let Some(next) = base_of(
        layers.last().expect("one layer"),
        names.last().expect("one name"),
    )? {
        let path = dir.join(&next);
        let key = canonical(&path);
        let from = names.last().expect("one name").clone();
        if chain.contains(&key) || key == first {
            return Err(app_err!(
                "{from}: at `{EXTENDS}`: {} is already in the chain ({} → {}): files extending each other in a cycle",
                path.display(),
                names.join(" → "),
                path.display()
            ));
        }
        if chain.len() >= MAX_CHAIN {
            return Err(app_err!(
                "{from}: at `{EXTENDS}`: more than {MAX_CHAIN} files extend each other"
            ));
        }
        let base = load_referenced(&path, &from, EXTENDS)?;
        if !base.is_object() {
            return Err(app_err!(
                "{}: a parameter file is a JSON object",
                path.display()
            ));
        }
        chain.push(key);
        dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        names.push(path.display().to_string());
        layers.push(base);
    }
    let mut value = layers.pop().expect("one layer");
    while let Some(top) = layers.pop() {
        merge(&mut value, top);
    }
    if let Some(map) = value.as_object_mut() {
        map.remove(EXTENDS);
    }
    let origin = match names.len() {
        1 => names.remove(0),
        _ => format!(
            "{} (extending {})",
            names[0],
            names[1..].join(", which extends ")
        ),
    };
    Ok(Extended { value, origin })
}

/// The file `value` extends, if it names one.
fn base_of(value: &Value, origin: &str) -> Result<Option<String>, AppError> {
    match value.get(EXTENDS) {
        None => Ok(None),
        Some(Value::String(p)) => Ok(Some(p.clone())),
        Some(_) => Err(app_err!(
            "{origin}: at `{EXTENDS}`: expected the path of the parameter file this one starts from"
        )),
    }
}

/// A path as it is compared for cycles.
fn canonical(path: &Path) -> PathBuf {
    path.canonicalize().unwrap_or_else(|_| path.to_path_buf())
}

/// `top` over `base` as a JSON merge patch (RFC 7386): objects merged key
/// by key, a `null` removing its key (a group the derived model does not
/// have), anything else replaced.
pub fn merge(base: &mut Value, top: Value) {
    match (base, top) {
        (Value::Object(b), Value::Object(t)) => {
            for (k, v) in t {
                if v.is_null() {
                    b.remove(&k);
                    continue;
                }
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn folder(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("awp-extends-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(d.join("sub")).unwrap();
        d
    }

    fn write(path: &Path, v: &Value) {
        std::fs::write(path, v.to_string()).unwrap();
    }

    #[test]
    fn a_file_overrides_and_adds_to_the_one_it_extends() {
        let d = folder("merge");
        let base =
            json!({"model": "m", "tyre": {"k_t": 1.0, "c_t": 2.0}, "g": 9.81, "v": [1, 2, 3]});
        write(&d.join("base.json"), &base);
        write(
            &d.join("sub/mid.json"),
            &json!({"extends": "../base.json", "tyre": {"k_t": 5.0}}),
        );
        let top = json!({"extends": "mid.json", "boom": {"mass": 3.0}, "v": [0, 0, 1], "g": null, "tyre": {"c_t": null}, "absent": null});
        let r = resolve(
            top,
            &d.join("sub/top.json").display().to_string(),
            &d.join("sub"),
        )
        .unwrap();
        assert_eq!(
            r.value,
            json!({"model": "m", "tyre": {"k_t": 5.0}, "v": [0, 0, 1], "boom": {"mass": 3.0}})
        );
        assert!(
            r.origin.contains("top.json (extending ")
                && r.origin.contains("mid.json, which extends "),
            "{}",
            r.origin
        );
    }

    #[test]
    fn cycles_missing_files_and_bad_values_are_named() {
        let d = folder("bad");
        write(&d.join("a.json"), &json!({"extends": "b.json"}));
        write(&d.join("b.json"), &json!({"extends": "a.json"}));
        let a = d.join("a.json").display().to_string();
        let e = resolve(json!({"extends": "b.json"}), &a, &d).unwrap_err().0;
        assert!(e.contains("at `extends`") && e.contains("a cycle"), "{e}");
        let e = resolve(json!({"extends": "nope.json"}), &a, &d)
            .unwrap_err()
            .0;
        assert!(
            e.starts_with(&format!("{a}: at `extends`: cannot read")),
            "{e}"
        );
        let e = resolve(json!({"extends": 3}), &a, &d).unwrap_err().0;
        assert!(e.contains("at `extends`: expected the path"), "{e}");
        std::fs::write(d.join("list.json"), "[1]").unwrap();
        let e = resolve(json!({"extends": "list.json"}), &a, &d)
            .unwrap_err()
            .0;
        assert!(
            e.contains("list.json: a parameter file is a JSON object"),
            "{e}"
        );
        // A file extending itself.
        let e = resolve(json!({"extends": "a.json"}), &a, &d).unwrap_err().0;
        assert!(e.contains("a cycle"), "{e}");
    }
}

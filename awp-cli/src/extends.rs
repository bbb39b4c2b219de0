//! Parameter files that start from another: `"extends": "../medium_awp/
//! medium_awp.json"` reads that file first (relative to this one, and
//! itself possibly extending another), then this file's keys override it:
//! objects are merged key by key (so `"tyre": {"k_t": 7e5}` changes one
//! value of the group), anything else is replaced, new groups are added,
//! and `null` removes a key (`"sm": null` for a derived model without that
//! group): a JSON merge patch as RFC 7386 defines it. `"extends": ["a.json",
//! "b.json"]` merges several in order (a machine's file, then a pose).

use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::app_err;
use crate::error::AppError;
use crate::files::{json_kind, load_referenced};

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

/// Applies the `extends` of `value`, read from `origin` in the folder
/// `dir`: one base file, or a list of them merged in order (each possibly
/// extending others), then `value` over them. A cycle, more than 32 files
/// deep, a base that cannot be read or is not an object, and an `extends`
/// that is not a path or a list of paths are errors naming the file and
/// the key.
pub fn resolve(value: Value, origin: &str, dir: &Path) -> Result<Extended, AppError> {
    let mut walk = Walk {
        ancestors: vec![canonical(Path::new(origin))],
        names: vec![origin.to_string()],
        seen: Vec::new(),
        resolved: Default::default(),
        linear: true,
    };
    let value = walk.layer(value, origin, dir)?;
    let origin = match walk.names.len() {
        1 => walk.names.remove(0),
        _ => {
            let joint = if walk.linear {
                ", which extends "
            } else {
                ", "
            };
            format!(
                "{} (extending {})",
                walk.names[0],
                walk.names[1..].join(joint)
            )
        }
    };
    Ok(Extended { value, origin })
}

/// The files on the way down from the first (for cycles) and every file
/// read (for messages).
struct Walk {
    ancestors: Vec<PathBuf>,
    names: Vec<String>,
    /// The files read, as compared.
    seen: Vec<PathBuf>,
    /// Each file read with its own bases applied.
    resolved: std::collections::HashMap<PathBuf, Value>,
    /// No file extends more than one.
    linear: bool,
}

impl Walk {
    /// `value` over its bases, each resolved first.
    fn layer(&mut self, mut value: Value, origin: &str, dir: &Path) -> Result<Value, AppError> {
        let bases = bases_of(&value, origin)?;
        self.linear &= bases.len() <= 1;
        let mut merged = Value::Object(Default::default());
        for (key, base) in bases {
            let path = dir.join(&base);
            let known = canonical(&path);
            // A file two bases share is resolved once (a diamond of lists
            // would otherwise be read exponentially often).
            let resolved = match self.resolved.get(&known) {
                Some(v) => v.clone(),
                None => {
                    let base = self.read_base(&path, origin, &key)?;
                    let below = path.parent().map(Path::to_path_buf).unwrap_or_default();
                    let v = self.layer(base, &path.display().to_string(), &below)?;
                    self.ancestors.pop();
                    self.resolved.insert(known, v.clone());
                    v
                }
            };
            merge(&mut merged, resolved);
        }
        if let Some(map) = value.as_object_mut() {
            map.remove(EXTENDS);
        }
        merge(&mut merged, value);
        Ok(merged)
    }

    /// Reads base `path` named at `key` of `from`, refusing a cycle and a
    /// chain too deep; pushes it on the way down.
    fn read_base(&mut self, path: &Path, from: &str, key: &str) -> Result<Value, AppError> {
        let canonical_path = canonical(path);
        if self.ancestors.contains(&canonical_path) {
            let mut way: Vec<String> = self
                .ancestors
                .iter()
                .map(|a| a.display().to_string())
                .collect();
            way.push(path.display().to_string());
            return Err(app_err!(
                "{from}: at `{key}`: {} is already in the chain ({}): files extending each other in a cycle",
                path.display(),
                way.join(" → ")
            ));
        }
        if self.ancestors.len() >= MAX_CHAIN {
            return Err(app_err!(
                "{from}: at `{key}`: more than {MAX_CHAIN} files extend each other"
            ));
        }
        let base = load_referenced(path, from, key)?;
        if !base.is_object() {
            return Err(app_err!(
                "{}: a parameter file is a JSON object",
                path.display()
            ));
        }
        // A file two bases share (a diamond) is named once.
        if !self.seen.contains(&canonical_path) {
            self.seen.push(canonical_path.clone());
            self.names.push(path.display().to_string());
        }
        self.ancestors.push(canonical_path);
        Ok(base)
    }
}

/// The files `value` extends, each with the key naming it in messages.
fn bases_of(value: &Value, origin: &str) -> Result<Vec<(String, String)>, AppError> {
    const EXPECTED: &str =
        "expected the path of the parameter file this one starts from, or a list of such paths";
    match value.get(EXTENDS) {
        None => Ok(Vec::new()),
        Some(Value::String(p)) if p.is_empty() => Err(app_err!(
            "{origin}: at `{EXTENDS}`: {EXPECTED}, found an empty string"
        )),
        Some(Value::String(p)) => Ok(vec![(EXTENDS.to_string(), p.clone())]),
        Some(Value::Array(list)) if list.is_empty() => Err(app_err!(
            "{origin}: at `{EXTENDS}`: {EXPECTED}, found an empty list"
        )),
        Some(Value::Array(list)) => list
            .iter()
            .enumerate()
            .map(|(i, p)| match p {
                Value::String(p) if !p.is_empty() => Ok((format!("{EXTENDS}[{i}]"), p.clone())),
                other => Err(app_err!(
                    "{origin}: at `{EXTENDS}[{i}]`: expected the path of a parameter file, found {}",
                    json_kind(other)
                )),
            })
            .collect(),
        Some(other) => Err(app_err!(
            "{origin}: at `{EXTENDS}`: {EXPECTED}, found {}",
            json_kind(other)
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
    merge_where(base, top, &|_| true);
}

/// [`merge`], an object of `top` merging into the one below only where
/// `merges` says so (else replacing it whole).
pub fn merge_where(
    base: &mut Value,
    top: Value,
    merges: &dyn Fn(&serde_json::Map<String, Value>) -> bool,
) {
    match (base, top) {
        (Value::Object(b), Value::Object(t)) if merges(&t) => {
            for (k, v) in t {
                if v.is_null() {
                    b.remove(&k);
                    continue;
                }
                match b.get_mut(&k) {
                    Some(slot) => merge_where(slot, v, merges),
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
    fn a_list_of_bases_merges_in_order_under_the_file() {
        let d = folder("list");
        write(
            &d.join("machine.json"),
            &json!({"model": "m", "k": 1.0, "pose": {"slew": 0.0, "luff": 0.0}}),
        );
        write(
            &d.join("sub/pose.json"),
            &json!({"extends": "../machine.json", "pose": {"luff": 0.5}}),
        );
        write(
            &d.join("flex.json"),
            &json!({"extends": "machine.json", "model": "m_flex", "f": 1.2}),
        );
        let top = json!({"extends": ["flex.json", "sub/pose.json"], "model": "m_flex"});
        let r = resolve(top, &d.join("top.json").display().to_string(), &d).unwrap();
        assert_eq!(
            r.value,
            json!({"model": "m_flex", "k": 1.0, "f": 1.2, "pose": {"slew": 0.0, "luff": 0.5}})
        );
        assert!(
            r.origin.contains("flex.json, ") && r.origin.contains("pose.json"),
            "{}",
            r.origin
        );
        // A diamond is no cycle; a list naming the file itself is.
        let me = d.join("me.json").display().to_string();
        let e = resolve(json!({"extends": ["flex.json", "me.json"]}), &me, &d)
            .unwrap_err()
            .0;
        assert!(
            e.contains("at `extends[1]`") && e.contains("a cycle"),
            "{e}"
        );
        for (bad, said) in [
            (json!([]), "at `extends`: expected the path of the parameter file this one starts from, or a list of such paths, found an empty list"),
            (json!(["flex.json", 2]), "at `extends[1]`: expected the path of a parameter file, found a number"),
            (json!(null), "at `extends`: expected the path of the parameter file this one starts from, or a list of such paths, found null"),
            (json!(""), "at `extends`: expected the path of the parameter file this one starts from, or a list of such paths, found an empty string"),
        ] {
            let e = resolve(json!({"extends": bad}), &me, &d).unwrap_err().0;
            assert!(e.contains(said), "{e}");
        }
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
        assert!(
            e.contains("at `extends`: expected the path") && e.ends_with("found a number"),
            "{e}"
        );
        // At most 32 files: the first and 31 it extends in a chain.
        for i in 1..40 {
            write(
                &d.join(format!("c{i}.json")),
                &json!({"extends": format!("c{}.json", i + 1)}),
            );
        }
        write(&d.join("c40.json"), &json!({"k": 1}));
        for (first, ok) in [(9, true), (8, false)] {
            let top = d.join(format!("c{first}.json"));
            let v: Value = serde_json::from_str(&std::fs::read_to_string(&top).unwrap()).unwrap();
            let r = resolve(v, &top.display().to_string(), &d);
            assert_eq!(r.is_ok(), ok, "{first}: {r:?}");
        }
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

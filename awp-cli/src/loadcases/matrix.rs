//! The cases a load-case file names: its `matrix` — factors whose levels
//! combine, each combination a case named by its levels joined with `/` —
//! then its explicit `cases`. Each case is the list of override layers to
//! apply to the base scenario in order, with the JSON path naming each.

use std::path::Path;

use indexmap::IndexMap;
use serde_json::Value;

use crate::app_err;
use crate::error::{abbreviated, AppError};
use crate::extends;
use crate::files::load_referenced;
use crate::sweep::MAX_CASES;

/// A factor's levels: level name → overrides.
pub type Levels = IndexMap<String, Value>;

/// One override layer: the JSON path it was written at and its value.
pub type Layer = (String, Value);

/// Joins the level names of a combination into a case name.
pub const LEVEL_SEPARATOR: &str = "/";

/// Every case of `matrix` (factors in order, the last varying fastest)
/// then of `cases`, each with its layers; `origin` names the file.
pub fn expand(
    matrix: &IndexMap<String, Levels>,
    cases: &IndexMap<String, Value>,
    origin: &str,
) -> Result<Vec<(String, Vec<Layer>)>, AppError> {
    let mut count: usize = 1;
    for (factor, levels) in matrix {
        if levels.is_empty() {
            return Err(app_err!(
                "{origin}: at `matrix.{}`: expected at least one level",
                abbreviated(factor)
            ));
        }
        count = count
            .checked_mul(levels.len())
            .filter(|&n| n <= MAX_CASES)
            .ok_or_else(|| {
                app_err!("{origin}: at `matrix`: more than the {MAX_CASES:.0e} cases a load-case file may have")
            })?;
    }
    let mut all: Vec<(String, Vec<Layer>)> = Vec::new();
    if !matrix.is_empty() {
        all.reserve(count);
        combine(matrix, 0, &mut Vec::new(), &mut Vec::new(), &mut all);
    }
    for (name, overrides) in cases {
        all.push((
            name.clone(),
            vec![(format!("cases.{name}"), overrides.clone())],
        ));
    }
    if all.is_empty() {
        return Err(app_err!(
            "{origin}: expected at least one case: in `cases`, or levels in `matrix`"
        ));
    }
    let mut seen = std::collections::HashSet::new();
    for (name, _) in &all {
        if !seen.insert(name.as_str()) {
            return Err(app_err!(
                "{origin}: case `{}` is named twice (a matrix combination and an explicit case, or a level name with `{LEVEL_SEPARATOR}`)",
                abbreviated(name)
            ));
        }
    }
    Ok(all)
}

/// Depth-first over the factors from `f`: `names` and `layers` hold the
/// levels chosen so far.
fn combine(
    matrix: &IndexMap<String, Levels>,
    f: usize,
    names: &mut Vec<String>,
    layers: &mut Vec<Layer>,
    out: &mut Vec<(String, Vec<Layer>)>,
) {
    let Some((factor, levels)) = matrix.get_index(f) else {
        out.push((names.join(LEVEL_SEPARATOR), layers.clone()));
        return;
    };
    for (level, overrides) in levels {
        names.push(level.clone());
        layers.push((format!("matrix.{factor}.{level}"), overrides.clone()));
        combine(matrix, f + 1, names, layers, out);
        names.pop();
        layers.pop();
    }
}

/// A layer whose `parameters` names a file (relative to the load-case
/// file's folder `dir`) with that file read and its `extends` applied,
/// so that later layers change values of it rather than replace it.
pub fn with_parameter_file(
    mut layer: Value,
    at: &str,
    origin: &str,
    dir: &Path,
) -> Result<Value, AppError> {
    if let Some(Value::String(file)) = layer.get("parameters").cloned() {
        let path = dir.join(&file);
        let from = format!("{origin}: at `{at}`");
        let raw = load_referenced(&path, &from, "parameters")?;
        let below = path.parent().map(Path::to_path_buf).unwrap_or_default();
        layer["parameters"] = extends::resolve(raw, &path.display().to_string(), &below)?.value;
    }
    Ok(layer)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn levels(v: Value) -> Levels {
        serde_json::from_value(v).unwrap()
    }

    #[test]
    fn a_matrix_is_every_combination_named_by_its_levels_then_the_cases() {
        let mut m = IndexMap::new();
        m.insert(
            "pose".into(),
            levels(json!({"front": {"a": 1}, "rear": {"a": 2}})),
        );
        m.insert(
            "speed".into(),
            levels(json!({"slow": {"v": 0.5}, "fast": {"v": 1.5}, "top": {"v": 2.0}})),
        );
        let mut cases = IndexMap::new();
        cases.insert("extra".to_string(), json!({"v": 9}));
        let all = expand(&m, &cases, "f.json").unwrap();
        let names: Vec<&str> = all.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(
            names,
            [
                "front/slow",
                "front/fast",
                "front/top",
                "rear/slow",
                "rear/fast",
                "rear/top",
                "extra"
            ]
        );
        assert_eq!(
            all[4].1,
            vec![
                ("matrix.pose.rear".to_string(), json!({"a": 2})),
                ("matrix.speed.fast".to_string(), json!({"v": 1.5}))
            ]
        );
        assert_eq!(all[6].1, vec![("cases.extra".to_string(), json!({"v": 9}))]);
    }

    #[test]
    fn empty_clashing_and_huge_matrices_are_refused() {
        let mut m = IndexMap::new();
        m.insert("pose".into(), levels(json!({})));
        let e = expand(&m, &IndexMap::new(), "f.json").unwrap_err().0;
        assert!(
            e.contains("at `matrix.pose`: expected at least one level"),
            "{e}"
        );
        let e = expand(&IndexMap::new(), &IndexMap::new(), "f.json")
            .unwrap_err()
            .0;
        assert!(e.contains("expected at least one case"), "{e}");
        let mut m = IndexMap::new();
        m.insert("a".into(), levels(json!({"x": {}})));
        m.insert("b".into(), levels(json!({"y": {}})));
        let mut cases = IndexMap::new();
        cases.insert("x/y".to_string(), json!({}));
        let e = expand(&m, &cases, "f.json").unwrap_err().0;
        assert!(e.contains("case `x/y` is named twice"), "{e}");
        let wide: Levels = (0..1000).map(|i| (i.to_string(), json!({}))).collect();
        let m: IndexMap<String, Levels> = (0..3).map(|f| (f.to_string(), wide.clone())).collect();
        let e = expand(&m, &IndexMap::new(), "f.json").unwrap_err().0;
        assert!(e.contains("at `matrix`: more than"), "{e}");
    }
}

//! The cases a load-case file names: its `matrix` — factors whose levels
//! combine, each combination a case named by its levels joined with `/` —
//! then its explicit `cases`. Each case is the list of override layers to
//! apply to the base scenario in order, each layer kept once with the
//! JSON path naming it (cases are built one at a time when they run).

use std::path::Path;

use indexmap::IndexMap;
use serde_json::Value;

use crate::app_err;
use crate::error::{abbreviated, AppError};
use crate::extends;
use crate::files::load_referenced;

/// A factor's levels: level name → overrides.
pub type Levels = IndexMap<String, Value>;

/// Joins the level names of a combination into a case name.
pub const LEVEL_SEPARATOR: &str = "/";

/// The most cases a load-case file may have: each case's figures and
/// extremes are kept (a few kB each) until the envelope is written.
pub const MAX_LOAD_CASES: usize = 100_000;

/// The cases of a load-case file: every override layer once (each level
/// of the matrix, then each explicit case) with the JSON path it was
/// written at, and each case as its name and the layers it applies, in
/// order.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    pub layers: Vec<(String, Value)>,
    pub cases: Vec<(String, Vec<usize>)>,
}

/// Every case of `matrix` (factors in order, the last varying fastest)
/// then of `cases`; `origin` names the file.
pub fn expand(
    matrix: &IndexMap<String, Levels>,
    cases: &IndexMap<String, Value>,
    origin: &str,
) -> Result<Plan, AppError> {
    let count = matrix_size(matrix, origin)?;
    if count + cases.len() > MAX_LOAD_CASES {
        return Err(app_err!(
            "{origin}: {} cases, more than the {MAX_LOAD_CASES} a load-case file may have; a sweep runs more",
            count.saturating_add(cases.len())
        ));
    }
    let mut layers = Vec::new();
    let mut offsets = Vec::new();
    for (factor, levels) in matrix {
        offsets.push(layers.len());
        for (level, overrides) in levels {
            layers.push((format!("matrix.{factor}.{level}"), overrides.clone()));
        }
    }
    let mut all = Vec::with_capacity(count + cases.len());
    if !matrix.is_empty() {
        for k in 0..count {
            all.push(combination(matrix, &offsets, k));
        }
    }
    for (name, overrides) in cases {
        all.push((name.clone(), vec![layers.len()]));
        layers.push((format!("cases.{name}"), overrides.clone()));
    }
    if all.is_empty() {
        return Err(app_err!(
            "{origin}: expected at least one case: in `cases`, or levels in `matrix`"
        ));
    }
    refuse_twins(&all, origin)?;
    Ok(Plan { layers, cases: all })
}

/// The number of combinations of `matrix` (1 for none), refusing an
/// empty factor and more than [`MAX_LOAD_CASES`].
fn matrix_size(matrix: &IndexMap<String, Levels>, origin: &str) -> Result<usize, AppError> {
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
            .filter(|&n| n <= MAX_LOAD_CASES)
            .ok_or_else(|| {
                app_err!("{origin}: at `matrix`: more than the {MAX_LOAD_CASES} cases a load-case file may have; a sweep runs more")
            })?;
    }
    Ok(if matrix.is_empty() { 0 } else { count })
}

/// Combination `k` (the last factor varying fastest): its name and its
/// layers, `offsets` giving each factor's first layer.
fn combination(
    matrix: &IndexMap<String, Levels>,
    offsets: &[usize],
    mut k: usize,
) -> (String, Vec<usize>) {
    let mut picks = vec![0; matrix.len()];
    for (f, (_, levels)) in matrix.iter().enumerate().rev() {
        picks[f] = k % levels.len();
        k /= levels.len();
    }
    let names: Vec<&str> = matrix
        .values()
        .zip(&picks)
        .map(|(levels, &i)| levels.get_index(i).expect("in range").0.as_str())
        .collect();
    let layers = offsets.iter().zip(&picks).map(|(o, i)| o + i).collect();
    (names.join(LEVEL_SEPARATOR), layers)
}

fn refuse_twins(all: &[(String, Vec<usize>)], origin: &str) -> Result<(), AppError> {
    let mut seen = std::collections::HashSet::new();
    for (name, _) in all {
        if !seen.insert(name.as_str()) {
            return Err(app_err!(
                "{origin}: case `{}` is named twice (a matrix combination and an explicit case, or a level name with `{LEVEL_SEPARATOR}`)",
                abbreviated(name)
            ));
        }
    }
    Ok(())
}

/// A layer ready to apply: its overrides, and the parameters it replaces
/// the base's with when it names a parameter file (or starts its
/// parameters from one with `extends`).
#[derive(Clone, Debug, PartialEq)]
pub struct Prepared {
    /// The JSON path it was written at (`matrix.pose.front`).
    pub at: String,
    pub overrides: Value,
    /// The parameters and the origin naming them in messages (the file,
    /// and those it extends).
    pub parameters: Option<(Value, String)>,
}

/// The road files a layer's `road` names (a measured profile's, a time
/// history's), relative to the load-case file's folder `dir` as its
/// parameter files are, made absolute: the case's scenario reads them
/// from the base scenario's folder otherwise.
fn anchor_road_files(road: &mut Value, dir: &Path) {
    for file in crate::scenario::road_file_entries(road) {
        // (An absolute path joined to `dir` stays itself.)
        if let Ok(p) = std::path::absolute(dir.join(&*file)) {
            *file = p.display().to_string();
        }
    }
}

/// `layer`, written at `at` of `origin`, with a parameter file it names
/// read (relative to the load-case file's folder `dir`) and its `extends`
/// applied.
pub fn prepare(layer: &Value, at: &str, origin: &str, dir: &Path) -> Result<Prepared, AppError> {
    let Value::Object(map) = layer else {
        return Err(app_err!(
            "{origin}: at `{at}`: expected an object of overrides, found {}",
            crate::files::json_kind(layer)
        ));
    };
    let mut overrides = map.clone();
    let from = format!("{origin}: at `{at}.parameters`");
    let parameters = match overrides.get("parameters") {
        Some(Value::String(file)) => {
            let path = dir.join(file);
            let raw = load_referenced(&path, &format!("{origin}: at `{at}`"), "parameters")?;
            let below = path.parent().map(Path::to_path_buf).unwrap_or_default();
            let e = extends::resolve(raw, &path.display().to_string(), &below)?;
            Some((e.value, e.origin))
        }
        Some(inline @ Value::Object(o)) if o.contains_key("extends") => {
            let e = extends::resolve(inline.clone(), &from, dir)?;
            Some((e.value, e.origin))
        }
        Some(Value::Object(_)) | None => None,
        Some(other) => {
            return Err(app_err!(
            "{from}: expected a parameter file's path or an object of parameter values, found {}",
            crate::files::json_kind(other)
        ))
        }
    };
    if parameters.is_some() {
        overrides.remove("parameters");
    }
    if let Some(road) = overrides.get_mut("road") {
        anchor_road_files(road, dir);
    }
    Ok(Prepared {
        at: at.to_string(),
        overrides: Value::Object(overrides),
        parameters,
    })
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
        let plan = expand(&m, &cases, "f.json").unwrap();
        let names: Vec<&str> = plan.cases.iter().map(|(n, _)| n.as_str()).collect();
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
        let layer = |i: usize| plan.layers[i].clone();
        let rear_fast: Vec<_> = plan.cases[4].1.iter().map(|&i| layer(i)).collect();
        assert_eq!(
            rear_fast,
            vec![
                ("matrix.pose.rear".to_string(), json!({"a": 2})),
                ("matrix.speed.fast".to_string(), json!({"v": 1.5}))
            ]
        );
        assert_eq!(
            layer(plan.cases[6].1[0]),
            ("cases.extra".to_string(), json!({"v": 9}))
        );
        // Each level once, whatever the number of cases.
        assert_eq!(plan.layers.len(), 2 + 3 + 1);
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
        let wide: Levels = (0..400).map(|i| (i.to_string(), json!({}))).collect();
        let m: IndexMap<String, Levels> = (0..2).map(|f| (f.to_string(), wide.clone())).collect();
        let e = expand(&m, &IndexMap::new(), "f.json").unwrap_err().0;
        assert!(e.contains("at `matrix`: more than the 100000 cases"), "{e}");
    }

    #[test]
    fn a_layer_naming_a_parameter_file_replaces_the_parameters() {
        let d = std::env::temp_dir().join(format!("awp-prepare-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(
            d.join("base.json"),
            r#"{"model": "m", "k": 1, "sm": {"mass": 2}}"#,
        )
        .unwrap();
        std::fs::write(
            d.join("p.json"),
            r#"{"extends": "base.json", "sm": null, "k": 3}"#,
        )
        .unwrap();
        let file = prepare(
            &json!({"parameters": "p.json", "speed": 2}),
            "l",
            "f.json",
            &d,
        )
        .unwrap();
        let (value, named) = file.parameters.unwrap();
        assert_eq!(value, json!({"model": "m", "k": 3}));
        assert!(
            named.contains("p.json (extending ") && named.contains("base.json"),
            "{named}"
        );
        assert_eq!(file.overrides, json!({"speed": 2}));
        let inline = json!({"parameters": {"extends": "p.json", "k": 4}});
        let p = prepare(&inline, "l", "f.json", &d).unwrap();
        assert_eq!(p.parameters.unwrap().0, json!({"model": "m", "k": 4}));
        let values = prepare(&json!({"parameters": {"k": 5}}), "l", "f.json", &d).unwrap();
        assert_eq!(
            (values.parameters, values.overrides),
            (None, json!({"parameters": {"k": 5}}))
        );
        let e = prepare(&json!([1]), "matrix.a.b", "f.json", &d)
            .unwrap_err()
            .0;
        assert!(
            e.contains("at `matrix.a.b`: expected an object of overrides, found an array"),
            "{e}"
        );
        let e = prepare(&json!({"parameters": "gone.json"}), "l", "f.json", &d)
            .unwrap_err()
            .0;
        assert!(
            e.contains("f.json: at `l`: at `parameters`: cannot read"),
            "{e}"
        );
    }
}

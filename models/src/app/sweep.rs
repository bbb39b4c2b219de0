//! Parameter sweeps: a base scenario, parameters to vary (a full grid of
//! values or ranges, or a Latin hypercube), every case run in parallel
//! (rayon), one row of summary figures per case.

use std::path::{Path, PathBuf};

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::runner::SimOutput;
use super::scenario::{parse, read, scenario_from_json};
use super::AppError;
use crate::app_err;
use crate::registry;

/// How one parameter varies.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Variation {
    /// Explicit values.
    #[serde(default)]
    pub values: Option<Vec<f64>>,
    /// `[low, high]`: for a grid with `steps` points (default 5), or the
    /// interval a Latin hypercube samples.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    #[serde(default)]
    pub steps: Option<usize>,
}

/// How the cases are chosen.
#[derive(Clone, Debug, PartialEq, Deserialize, Default)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Design {
    /// Every combination of every parameter's values.
    #[default]
    Grid,
    /// `samples` cases spread over the ranges, reproducible from `seed`.
    LatinHypercube { samples: usize, seed: u64 },
}

/// An output to plot against a parameter.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlotSpec {
    /// A varied parameter's path.
    pub x: String,
    /// A column of the results, e.g. `F_fl_max`.
    pub y: String,
}

/// A sweep file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// The base scenario, relative to the sweep file.
    pub base: PathBuf,
    /// Dotted paths into the base scenario (parameters are reached
    /// through `parameters.`, e.g. `parameters.tyre.k_t`, `speed`,
    /// `road.left.H`) and how each varies. Kept in file order.
    pub vary: indexmap::IndexMap<String, Variation>,
    #[serde(default)]
    pub design: Design,
    /// Overrides the base scenario's integrator for every case.
    #[serde(default)]
    pub integrator: Option<awp_runtime::integrate::Integrator>,
    #[serde(default)]
    pub plot: Option<PlotSpec>,
}

/// One case's result row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseRow {
    pub case: usize,
    /// The varied parameters' values, in the sweep file's order.
    pub values: Vec<f64>,
    /// `ok`, or the error that stopped the case.
    pub status: String,
    /// Summary figures by name (empty for a failed case).
    pub figures: indexmap::IndexMap<String, f64>,
}

/// A whole sweep's (or shard's) results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResults {
    pub parameters: Vec<String>,
    pub total_cases: usize,
    pub rows: Vec<CaseRow>,
}

/// The cases: one value per varied parameter.
pub fn cases(sweep: &SweepFile, origin: &str) -> Result<Vec<Vec<f64>>, AppError> {
    if sweep.vary.is_empty() {
        return Err(app_err!(
            "{origin}: at `vary`: name at least one parameter to vary"
        ));
    }
    let axis = |name: &str, v: &Variation| -> Result<Vec<f64>, AppError> {
        match (&v.values, &v.range) {
            (Some(values), None) if !values.is_empty() => Ok(values.clone()),
            (None, Some([a, b])) => {
                let n = v.steps.unwrap_or(5);
                if n < 2 || !a.is_finite() || !b.is_finite() {
                    return Err(app_err!("{origin}: at `vary.{name}`: a range needs finite ends and at least 2 steps"));
                }
                Ok((0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect())
            }
            _ => Err(app_err!("{origin}: at `vary.{name}`: give either `values` (a non-empty list) or `range` ([low, high], with optional `steps`)")),
        }
    };
    match &sweep.design {
        Design::Grid => {
            let mut out: Vec<Vec<f64>> = vec![vec![]];
            for (name, v) in &sweep.vary {
                let values = axis(name, v)?;
                out = out
                    .into_iter()
                    .flat_map(|c| values.iter().map(move |x| [c.clone(), vec![*x]].concat()))
                    .collect();
            }
            Ok(out)
        }
        Design::LatinHypercube { samples, seed } => {
            if *samples == 0 {
                return Err(app_err!(
                    "{origin}: at `design.latin_hypercube.samples`: must be at least 1"
                ));
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(*seed);
            let mut columns = Vec::new();
            for (name, v) in &sweep.vary {
                let Some([a, b]) = v.range else {
                    return Err(app_err!(
                        "{origin}: at `vary.{name}`: a Latin hypercube needs a `range`"
                    ));
                };
                let mut strata: Vec<usize> = (0..*samples).collect();
                strata.shuffle(&mut rng);
                let col: Vec<f64> = strata
                    .iter()
                    .map(|&k| a + (b - a) * (k as f64 + rng.gen::<f64>()) / *samples as f64)
                    .collect();
                columns.push(col);
            }
            Ok((0..*samples)
                .map(|i| columns.iter().map(|c| c[i]).collect())
                .collect())
        }
    }
}

/// Sets the value at a dotted path of a JSON object; the key must exist.
fn set_path(v: &mut Value, path: &str, x: f64) -> Result<(), String> {
    let mut cur = v;
    let parts: Vec<&str> = path.split('.').collect();
    for (k, part) in parts.iter().enumerate() {
        let obj = cur
            .as_object_mut()
            .ok_or_else(|| format!("`{}` is not an object", parts[..k].join(".")))?;
        let next = obj
            .get_mut(*part)
            .ok_or_else(|| format!("no key `{}` in the base scenario", parts[..=k].join(".")))?;
        if k + 1 == parts.len() {
            if !next.is_number() {
                return Err(format!("`{path}` is not a number in the base scenario"));
            }
            *next = serde_json::json!(x);
            return Ok(());
        }
        cur = next;
    }
    Err("an empty path".into())
}

/// The summary figures of a run: per tyre its peak and minimum force and
/// the time it spent off the ground; per pin the peak |force| and
/// |moment| components; per coordinate in rad the peak |angle|.
pub fn figures(out: &SimOutput) -> indexmap::IndexMap<String, f64> {
    let ch = &out.summary["channels"];
    let get = |c: &str, k: &str| ch[c][k].as_f64().unwrap_or(f64::NAN);
    let mut f = indexmap::IndexMap::new();
    for t in &out.layout.tyres {
        f.insert(format!("{t}_max"), get(t, "max"));
        f.insert(format!("{t}_min"), get(t, "min"));
        let off: f64 = out
            .layout
            .lift_off
            .iter()
            .filter(|(n, _)| n == t)
            .flat_map(|(_, v)| v.iter().map(|[a, b]| b - a))
            .fold(0.0, |acc, d| acc + d);
        f.insert(format!("{t}_lift_off_s"), off);
    }
    for p in &out.layout.pins {
        f.insert(
            format!("{p}_absmax"),
            get(p, "max").abs().max(get(p, "min").abs()),
        );
    }
    for (c, u) in out
        .layout
        .coordinates
        .iter()
        .zip(&out.layout.coordinate_units)
    {
        if u == "rad" {
            f.insert(
                format!("{c}_absmax"),
                get(c, "max").abs().max(get(c, "min").abs()),
            );
        }
    }
    f
}

/// Loads a sweep: the file, its base scenario as JSON with the
/// parameters inline, and the cases.
pub fn load(path: &Path) -> Result<(SweepFile, Value, Vec<Vec<f64>>), AppError> {
    let origin = path.display().to_string();
    let sweep: SweepFile = parse(&read(path)?, &origin)?;
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let base_path = base_dir.join(&sweep.base);
    let mut base: Value = parse(&read(&base_path)?, &base_path.display().to_string())?;
    // Inline the parameter file so that `parameters.…` paths reach it.
    if let Some(Value::String(p)) = base.get("parameters").cloned() {
        let pp = base_path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_default()
            .join(p);
        let params: Value = parse(&read(&pp)?, &pp.display().to_string())?;
        base["parameters"] = params;
    }
    if let Some(i) = &sweep.integrator {
        base["integrator"] = serde_json::to_value(i).map_err(|e| AppError(e.to_string()))?;
    }
    let cases = cases(&sweep, &origin)?;
    for name in sweep.vary.keys() {
        let mut probe = base.clone();
        set_path(&mut probe, name, 0.0).map_err(|e| app_err!("{origin}: at `vary.{name}`: {e}"))?;
    }
    if let Some(p) = &sweep.plot {
        if !sweep.vary.contains_key(&p.x) {
            return Err(app_err!(
                "{origin}: at `plot.x`: `{}` is not a varied parameter",
                p.x
            ));
        }
    }
    Ok((sweep, base, cases))
}

/// Runs the cases `index % shards.1 == shards.0`, in parallel; a failing
/// case is recorded with its error and does not stop the others.
pub fn run(
    path: &Path,
    sweep: &SweepFile,
    base: &Value,
    cases: &[Vec<f64>],
    shard: (usize, usize),
    progress: &(dyn Fn() + Sync),
) -> SweepResults {
    let base_scenario = path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default()
        .join(&sweep.base);
    let names: Vec<String> = sweep.vary.keys().cloned().collect();
    let mine: Vec<usize> = (0..cases.len())
        .filter(|i| i % shard.1 == shard.0)
        .collect();
    let rows: Vec<CaseRow> = mine
        .par_iter()
        .map(|&i| {
            let values = cases[i].clone();
            let result = (|| -> Result<indexmap::IndexMap<String, f64>, AppError> {
                let mut v = base.clone();
                for (n, x) in names.iter().zip(&values) {
                    set_path(&mut v, n, *x).map_err(AppError)?;
                }
                let s = scenario_from_json(&base_scenario, &v)?;
                let runner = registry::find(&s.file.model)?;
                let out = runner.simulate(&s, &mut |_| {})?;
                Ok(figures(&out))
            })();
            progress();
            match result {
                Ok(figures) => CaseRow {
                    case: i,
                    values,
                    status: "ok".into(),
                    figures,
                },
                Err(e) => CaseRow {
                    case: i,
                    values,
                    status: e.0.replace('\n', "; "),
                    figures: Default::default(),
                },
            }
        })
        .collect();
    SweepResults {
        parameters: names,
        total_cases: cases.len(),
        rows,
    }
}

impl SweepResults {
    /// The figure names (from the first successful row).
    pub fn figure_names(&self) -> Vec<String> {
        self.rows
            .iter()
            .find(|r| r.status == "ok")
            .map(|r| r.figures.keys().cloned().collect())
            .unwrap_or_default()
    }

    /// One row per case: case, the parameters, status, the figures.
    pub fn to_csv(&self) -> String {
        let figs = self.figure_names();
        let mut s = String::from("case,");
        s.push_str(&self.parameters.join(","));
        s.push_str(",status,");
        s.push_str(&figs.join(","));
        s.push('\n');
        for r in &self.rows {
            let mut cells: Vec<String> = vec![r.case.to_string()];
            cells.extend(r.values.iter().map(|v| v.to_string()));
            let status = if r.status.contains(',') || r.status.contains('"') {
                format!("\"{}\"", r.status.replace('"', "\"\""))
            } else {
                r.status.clone()
            };
            cells.push(status);
            for f in &figs {
                cells.push(r.figures.get(f).map(|v| v.to_string()).unwrap_or_default());
            }
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// Joins shards: every case once, in case order.
    pub fn merge(parts: Vec<SweepResults>) -> Result<SweepResults, AppError> {
        let Some(first) = parts.first() else {
            return Err(app_err!("nothing to merge"));
        };
        let parameters = first.parameters.clone();
        let total = first.total_cases;
        let mut rows = Vec::new();
        for p in &parts {
            if p.parameters != parameters || p.total_cases != total {
                return Err(app_err!(
                    "the shards are of different sweeps (parameters or case counts differ)"
                ));
            }
            rows.extend(p.rows.iter().cloned());
        }
        rows.sort_by_key(|r| r.case);
        if let Some(w) = rows.windows(2).find(|w| w[0].case == w[1].case) {
            return Err(app_err!("case {} appears in two shards", w[0].case));
        }
        Ok(SweepResults {
            parameters,
            total_cases: total,
            rows,
        })
    }
}

//! Parameter sweeps: a base scenario, parameters to vary (a full grid of
//! values or ranges, or a Latin hypercube), every case run in parallel
//! (rayon), one row of summary figures per case.

use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use awp_runtime::integrate::Integrator;
use awp_runtime::results::{csv_number, ChannelSummary, RowSink};
use awp_runtime::simulate::{RowThread, STABILITY_CHANNELS};
use indexmap::IndexMap;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::Deserialize;
use serde_json::Value;

use crate::app_err;
use crate::error::AppError;
use crate::fatigue::{check_equivalent_cycles, check_slopes, StreamingSpectra};
use crate::files::{from_value, load_referenced, parse_json, read};
use crate::report::{CaseRow, Layout, SimOutput, SweepResults};
use crate::runner;
use crate::scenario::{road_file_entries, Scenario, ScenarioFile};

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
    pub range: Option<Vec<f64>>,
    #[serde(default)]
    pub steps: Option<usize>,
}

impl Variation {
    /// The range's two ends, if it has a range; one of another length is
    /// refused (of parameter `name`, in `origin`).
    fn ends(&self, name: &str, origin: &str) -> Result<Option<[f64; 2]>, AppError> {
        match self.range.as_deref() {
            None => Ok(None),
            Some(&[a, b]) => Ok(Some([a, b])),
            Some(other) => Err(app_err!(
                "{origin}: at `vary.{name}.range`: expected [low, high], found {} number{}",
                other.len(),
                if other.len() == 1 { "" } else { "s" }
            )),
        }
    }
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
    pub vary: IndexMap<String, Variation>,
    #[serde(default)]
    pub design: Design,
    /// Overrides the base scenario's integrator for every case.
    #[serde(default)]
    pub integrator: Option<Integrator>,
    #[serde(default)]
    pub plot: Option<PlotSpec>,
    /// Damage-equivalent loads of every pin component among the figures
    /// (`<pin>_del_m<m>`); the cases then compute their output rows.
    #[serde(default)]
    pub fatigue: Option<FatigueSpec>,
}

/// The DELs a sweep reports.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FatigueSpec {
    /// Wöhler slopes [default 3 and 5].
    #[serde(default = "default_slopes")]
    pub m: Vec<f64>,
    /// The reference number of cycles [default 1e6].
    #[serde(default = "default_equivalent_cycles")]
    pub n_eq: f64,
}

fn default_slopes() -> Vec<f64> {
    crate::fatigue::DEFAULT_SLOPES.to_vec()
}

fn default_equivalent_cycles() -> f64 {
    crate::fatigue::DEFAULT_EQUIVALENT_CYCLES
}

/// The most cases a sweep may have (all shards together), refused before
/// any work: each case's results row is kept until the sweep ends, and a
/// million cases are some hours on a workstation.
pub const MAX_CASES: usize = 1_000_000;

/// The number of cases of a grid with these axis lengths, refused when
/// beyond [`MAX_CASES`] (multiplied with overflow checks: 2^64 cases
/// are refused, not wrapped).
fn grid_size(lengths: &[usize], origin: &str) -> Result<usize, AppError> {
    let product = lengths
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .filter(|&n| n <= MAX_CASES);
    product.ok_or_else(|| {
        let estimate: f64 = lengths.iter().map(|&n| n as f64).product();
        app_err!(
            "{origin}: at `vary`: the grid has {} cases, more than the {MAX_CASES:.0e} a sweep may have; use fewer steps, or a Latin hypercube",
            awp_runtime::checks::count_text(estimate)
        )
    })
}

/// The cases: one value per varied parameter.
pub fn cases(sweep: &SweepFile, origin: &str) -> Result<Vec<Vec<f64>>, AppError> {
    if sweep.vary.is_empty() {
        return Err(app_err!(
            "{origin}: at `vary`: name at least one parameter to vary"
        ));
    }
    let axis = |name: &str, v: &Variation| -> Result<Vec<f64>, AppError> {
        match (&v.values, v.ends(name, origin)?) {
            (Some(_), None) if v.steps.is_some() => Err(app_err!(
                "{origin}: at `vary.{name}.steps`: `steps` divides a `range`; `values` are the points themselves"
            )),
            (Some(values), None) if !values.is_empty() => Ok(values.clone()),
            (None, Some([a, b])) => {
                let n = v.steps.unwrap_or(5);
                if n < 2 || !a.is_finite() || !b.is_finite() {
                    return Err(app_err!("{origin}: at `vary.{name}`: a range needs finite ends and at least 2 steps"));
                }
                if n > MAX_CASES {
                    return Err(app_err!("{origin}: at `vary.{name}.steps`: {n} steps, more than the {MAX_CASES:.0e} cases a sweep may have"));
                }
                Ok((0..n).map(|k| a + (b - a) * k as f64 / (n - 1) as f64).collect())
            }
            _ => Err(app_err!("{origin}: at `vary.{name}`: give either `values` (a non-empty list) or `range` ([low, high], with optional `steps`)")),
        }
    };
    match &sweep.design {
        Design::Grid => {
            let axes = sweep
                .vary
                .iter()
                .map(|(name, v)| axis(name, v))
                .collect::<Result<Vec<_>, _>>()?;
            grid_size(&axes.iter().map(Vec::len).collect::<Vec<_>>(), origin)?;
            let mut out: Vec<Vec<f64>> = vec![vec![]];
            for values in axes {
                out = out
                    .into_iter()
                    .flat_map(|c| values.iter().map(move |x| [c.clone(), vec![*x]].concat()))
                    .collect();
            }
            Ok(out)
        }
        Design::LatinHypercube { samples, seed } => {
            if *samples == 0 || *samples > MAX_CASES {
                return Err(app_err!(
                    "{origin}: at `design.latin_hypercube.samples`: must be from 1 to {MAX_CASES:.0e}, got {samples}"
                ));
            }
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(*seed);
            let mut columns = Vec::new();
            for (name, v) in &sweep.vary {
                let Some([a, b]) = v.ends(name, origin)? else {
                    return Err(app_err!(
                        "{origin}: at `vary.{name}`: a Latin hypercube needs a `range`"
                    ));
                };
                if v.steps.is_some() {
                    return Err(app_err!(
                        "{origin}: at `vary.{name}.steps`: a Latin hypercube draws `samples` points in the range; `steps` is a grid's"
                    ));
                }
                if v.values.is_some() {
                    return Err(app_err!(
                        "{origin}: at `vary.{name}.values`: a Latin hypercube draws its points in the `range`; `values` are a grid's"
                    ));
                }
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
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "`{path}` has an empty key (a dot at an end, or two together): a path is keys joined by single dots, e.g. `road.left.H`"
        ));
    }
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

/// The names of the summary figures of a run with this layout, in the
/// order [`figures`] gives them.
pub fn figure_names(layout: &Layout, fatigue: Option<&FatigueSpec>) -> Vec<String> {
    let mut names = Vec::new();
    for t in &layout.tyres {
        names.extend(["max", "min", "lift_off_s"].map(|k| format!("{t}_{k}")));
    }
    names.extend(layout.pins.iter().map(|p| format!("{p}_absmax")));
    for (c, u) in layout.coordinates.iter().zip(&layout.coordinate_units) {
        if u == "rad" {
            names.push(format!("{c}_absmax"));
        }
    }
    names.extend(STABILITY_FIGURES.map(String::from));
    if let Some(f) = fatigue {
        for p in &layout.pins {
            for m in &f.m {
                names.push(format!("{p}_del_m{}", crate::fatigue::slope_key(*m)));
            }
        }
    }
    names
}

/// The summary figures of a run: per tyre its peak and minimum force and
/// the time it spent off the ground; per pin the peak |force| and
/// |moment| components; per coordinate in rad the peak |angle|; the least
/// stability margin and tyre-load fraction ([`STABILITY_FIGURES`]).
pub fn figures(out: &SimOutput) -> IndexMap<String, f64> {
    let channels = &out.summary.run.channels;
    let layout = &out.summary.layout;
    // A missing or non-finite extreme is NaN (JSON has no infinities).
    let get = |c: &str, k: fn(&ChannelSummary) -> f64| {
        channels
            .get(c)
            .map(k)
            .filter(|v| v.is_finite())
            .unwrap_or(f64::NAN)
    };
    let absmax = |c: &str| get(c, |s| s.max).abs().max(get(c, |s| s.min).abs());
    let mut f = IndexMap::new();
    for t in &layout.tyres {
        f.insert(format!("{t}_max"), get(t, |s| s.max));
        f.insert(format!("{t}_min"), get(t, |s| s.min));
        let off: f64 = out.summary.run.lift_off.get(t).map_or(0.0, |intervals| {
            intervals.iter().fold(0.0, |acc, [a, b]| acc + (b - a))
        });
        f.insert(format!("{t}_lift_off_s"), off);
    }
    for p in &layout.pins {
        f.insert(format!("{p}_absmax"), absmax(p));
    }
    for (c, u) in layout.coordinates.iter().zip(&layout.coordinate_units) {
        if u == "rad" {
            f.insert(format!("{c}_absmax"), absmax(c));
        }
    }
    let stability = out.summary.run.stability.as_ref();
    let [margin, load] = STABILITY_FIGURES;
    f.insert(margin.into(), stability.map_or(f64::NAN, |s| s.min_margin));
    let fraction = stability.and_then(|s| s.min_wheel_load_fraction);
    f.insert(load.into(), fraction.unwrap_or(f64::NAN));
    f
}

/// The channels whose extremes [`figures`] reads: the tyres', the pins',
/// the angles' (coordinates in rad), and the stability margin's, whose
/// refinement finds the least margin.
pub fn figure_channels(layout: &Layout) -> HashSet<String> {
    let angles = layout
        .coordinates
        .iter()
        .zip(&layout.coordinate_units)
        .filter(|(_, u)| *u == "rad")
        .map(|(c, _)| c);
    let margin = STABILITY_CHANNELS[2];
    (layout
        .tyres
        .iter()
        .chain(&layout.pins)
        .chain(angles)
        .cloned())
    .chain([margin.to_string()])
    .collect()
}

/// A case's sink without a fatigue spectrum: no rows, and the extremes
/// of only the channels its figures read (all, when they are not known:
/// `None`).
#[derive(Clone)]
struct FiguresOnly(Option<Arc<HashSet<String>>>);

impl RowSink for FiguresOnly {
    fn begin(&mut self, _: &[String]) -> std::io::Result<()> {
        Ok(())
    }

    fn row(&mut self, _: &[f64]) -> std::io::Result<()> {
        Ok(())
    }

    fn wants_rows(&self) -> bool {
        false
    }

    fn extremes_of(&self, channel: &str) -> bool {
        match &self.0 {
            Some(channels) => channels.contains(channel),
            None => true,
        }
    }
}

/// How close a run came to tipping: the least stability margin (m) and
/// the least tyre load over a quarter of the weight at rest.
pub const STABILITY_FIGURES: [&str; 2] = ["stability_margin_min", "min_wheel_load_fraction"];

/// A stable 64-bit FNV-1a hash of `parts` (each ended by a 0 byte), in
/// hex: the same on every machine and build, unlike std's hasher.
fn fingerprint(parts: &[&str]) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0100_0000_01b3;
    let mut h = OFFSET;
    for b in parts.iter().flat_map(|p| p.bytes().chain([0])) {
        h = (h ^ u64::from(b)).wrapping_mul(PRIME);
    }
    format!("{h:016x}")
}

/// A loaded sweep: the file, its base scenario as JSON with the
/// parameters inline, and the cases.
#[derive(Clone, Debug)]
pub struct Sweep {
    pub file: SweepFile,
    /// Of the sweep file, the base with its parameters, its road files' contents and awp's version.
    pub fingerprint: String,
    /// The base scenario's path, which names every case in messages.
    pub base_path: PathBuf,
    pub base: Value,
    pub cases: Vec<Vec<f64>>,
    /// Loose integrator settings among the cases, each named by its file.
    warnings: Vec<String>,
}

/// The integrator as a scenario holds it, to read with its key's path.
#[derive(Deserialize)]
struct IntegratorOf {
    integrator: Integrator,
}

/// Loose integrators named one by one at most, the rest counted.
const LOOSE_SHOWN: usize = 3;

/// Every case's integrator (the base's, after the sweep's replaced it,
/// with the case's varied `integrator.…` values and `t_end`), read and
/// checked before any case runs: every case would fail on a mistake in
/// it, and a varied value out of range would fail its cases one by one.
/// A mistake in the integrator as written names `written_in` (the sweep
/// file or the base scenario); a varied value that makes it wrong names
/// the sweep file, the key and the case. Returns the warnings for loose
/// settings, each named by its file.
fn check_integrators(
    base: &Value,
    (sweep, cases): (&SweepFile, &[Vec<f64>]),
    origin: &str,
    written_in: &str,
) -> Result<Vec<String>, AppError> {
    let Some(written) = base.get("integrator").filter(|v| !v.is_null()) else {
        return Ok(Vec::new());
    };
    let as_written: IntegratorOf =
        from_value(&serde_json::json!({ "integrator": written }), written_in)?;
    let keys: Vec<&String> = sweep.vary.keys().collect();
    let varied: Vec<(usize, &str)> = (keys.iter().enumerate())
        .filter_map(|(k, n)| n.strip_prefix("integrator.").map(|key| (k, key)))
        .collect();
    let t_end_at = keys.iter().position(|n| n.as_str() == "t_end");
    let base_t_end = base.get("t_end").and_then(Value::as_f64);
    let mut loose = Loose::default();
    if varied.is_empty() && t_end_at.is_none() {
        let i = as_written.integrator;
        check_one(&i, base_t_end).map_err(|e| app_err!("{written_in}: at `integrator`: {e}"))?;
        loose.note(&i);
        return Ok(loose.warnings(written_in));
    }
    for (c, values) in cases.iter().enumerate() {
        let mut v = written.clone();
        for &(k, key) in &varied {
            v[key] = values[k].into();
        }
        let t_end = t_end_at.map(|k| values[k]).or(base_t_end);
        let named = |e: String| {
            let given: Vec<String> = (varied.iter().map(|&(k, _)| k).chain(t_end_at))
                .map(|k| format!("`{}` {}", keys[k], csv_number(values[k])))
                .collect();
            let given = given.join(", ");
            app_err!("{origin}: at `vary`: case {c} ({given}) cannot run: at `integrator`: {e}")
        };
        let i = serde_json::from_value(v).map_err(|e| named(e.to_string()))?;
        check_one(&i, t_end).map_err(named)?;
        loose.note(&i);
    }
    Ok(loose.warnings(origin))
}

/// That the base scenario's integrator, which the sweep's replaces, is
/// one (read and in range; the base's file named if not).
fn check_replaced_integrator(base: &Value, base_path: &Path) -> Result<(), AppError> {
    let Some(own) = base.get("integrator").filter(|v| !v.is_null()) else {
        return Ok(());
    };
    let origin = base_path.display().to_string();
    let read: IntegratorOf = from_value(&serde_json::json!({ "integrator": own }), &origin)?;
    read.integrator
        .check()
        .map_err(|e| app_err!("{origin}: at `integrator`: {e}"))
}

/// The folder of the base scenario `path`, which its road files are
/// relative to.
fn base_dir_of(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_default()
}

/// The files the `road` of a scenario (or of overrides of one) reads,
/// relative to `dir`; none where it cannot be read as a road.
pub fn road_files_of(scenario: &Value, dir: &Path) -> Vec<PathBuf> {
    // From the JSON rather than a parsed road: an override may change a
    // profile's `file` alone, without its `type`.
    let Some(mut road) = scenario.get("road").cloned() else {
        return Vec::new();
    };
    road_file_entries(&mut road)
        .into_iter()
        .map(|f| dir.join(f.as_str()))
        .collect()
}

/// Why `integrator` cannot run to `t_end` (s, where known), if it cannot.
fn check_one(integrator: &Integrator, t_end: Option<f64>) -> Result<(), String> {
    integrator.check()?;
    match t_end {
        Some(t) => awp_runtime::simulate::check_fixed_steps(integrator, t),
        None => Ok(()),
    }
}

/// The cases' warnings for loose settings: each distinct one with the
/// number of cases it is of, and the number of cases looked at.
#[derive(Default)]
struct Loose {
    distinct: Vec<(String, usize)>,
    cases: usize,
}

impl Loose {
    /// One case's integrator.
    fn note(&mut self, integrator: &Integrator) {
        self.cases += 1;
        for w in integrator.looseness() {
            match self.distinct.iter_mut().find(|(d, _)| *d == w) {
                Some((_, n)) => *n += 1,
                None => self.distinct.push((w, 1)),
            }
        }
    }

    /// The warnings, each named by `file` (and by its number of cases
    /// where the cases differ): at most [`LOOSE_SHOWN`], the rest counted.
    fn warnings(self, file: &str) -> Vec<String> {
        let one = self.cases == 1;
        let mut out: Vec<String> = (self.distinct.iter().take(LOOSE_SHOWN))
            .map(|(w, n)| match (one, *n) {
                (true, _) => format!("{file}: {w}"),
                (false, 1) => format!("{file}: in 1 case: {w}"),
                (false, n) => format!("{file}: in {n} cases: {w}"),
            })
            .collect();
        if self.distinct.len() > LOOSE_SHOWN {
            let more = self.distinct.len() - LOOSE_SHOWN;
            out.push(format!(
                "{file}: and {more} more loose settings among the cases"
            ));
        }
        out
    }
}

impl Sweep {
    /// Warnings for loose integrator settings among the cases, each named
    /// by the file that holds them: said once, not per case.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
}

/// The most worker threads a sweep may ask for (each has its own stack;
/// 100 000 used to fail after half a minute with "Resource temporarily
/// unavailable").
pub const MAX_THREADS: usize = 1024;

/// The worker threads of a sweep: `threads` of them [default: one per
/// core], at most [`MAX_THREADS`].
pub fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, AppError> {
    if let Some(t) = threads.filter(|t| !(1..=MAX_THREADS).contains(t)) {
        return Err(app_err!(
            "--threads {t}: expected a number of worker threads from 1 to {MAX_THREADS}"
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| AppError(e.to_string()))
}

/// The base scenario that `origin` names (at its key `base`) as JSON,
/// its parameters inline (a parameter file read, `extends` applied), so
/// that dotted paths and overrides reach them.
pub fn base_scenario(base_path: &Path, origin: &str) -> Result<Value, AppError> {
    let mut base = load_referenced(base_path, origin, "base")?;
    let dir = base_path
        .parent()
        .map(Path::to_path_buf)
        .unwrap_or_default();
    // Inline parameters may extend a file too (relative to the base).
    if let Some(inline @ Value::Object(_)) = base.get("parameters").cloned() {
        let origin = format!("{} (parameters)", base_path.display());
        base["parameters"] = crate::extends::resolve(inline, &origin, &dir)?.value;
    }
    if let Some(Value::String(p)) = base.get("parameters").cloned() {
        let pp = dir.join(p);
        let raw = load_referenced(&pp, &base_path.display().to_string(), "parameters")?;
        let pdir = pp.parent().map(Path::to_path_buf).unwrap_or_default();
        base["parameters"] = crate::extends::resolve(raw, &pp.display().to_string(), &pdir)?.value;
    }
    Ok(base)
}

/// Loads a sweep file, its base scenario (one parse each) and checks
/// that every varied path exists in the base.
pub fn load(path: &Path) -> Result<Sweep, AppError> {
    let origin = path.display().to_string();
    let raw = parse_json(&read(path)?, &origin)?;
    from_json(raw, path)
}

/// A sweep from its JSON `raw`, read from `path` or standing for it (a
/// sweep given as a dict in Python): `path` names it in messages and its
/// folder resolves the base scenario.
pub fn from_json(raw: Value, path: &Path) -> Result<Sweep, AppError> {
    let origin = path.display().to_string();
    let sweep: SweepFile = from_value(&raw, &origin)?;
    let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let base_path = base_dir.join(&sweep.base);
    let mut base = base_scenario(&base_path, &origin)?;
    if let Some(integrator) = raw.get("integrator").filter(|_| sweep.integrator.is_some()) {
        // The base's own, which no case runs, is still its file's: a
        // mistake in it is named rather than passed over.
        check_replaced_integrator(&base, &base_path)?;
        // The sweep's integrator (as written, already checked as typed
        // settings) replaces the base's in the base itself, so that a
        // varied `integrator.…` path varies it.
        base["integrator"] = integrator.clone();
    }
    if let Some(f) = &sweep.fatigue {
        check_slopes(&f.m).map_err(|e| app_err!("{origin}: at `fatigue.m`: {e}"))?;
        check_equivalent_cycles(f.n_eq)
            .map_err(|e| app_err!("{origin}: at `fatigue.n_eq`: {e}"))?;
    }
    let cases = cases(&sweep, &origin)?;
    for name in sweep.vary.keys() {
        let mut probe = base.clone();
        set_path(&mut probe, name, 0.0).map_err(|e| {
            let theirs = name.starts_with("integrator.") && sweep.integrator.is_some();
            // The sweep's integrator replaced the base's whole.
            let e = match theirs {
                true => e.replace(
                    "in the base scenario",
                    "in the sweep's `integrator`, which replaces the base scenario's",
                ),
                false => e,
            };
            app_err!("{origin}: at `vary.{name}`: {e}")
        })?;
    }
    let written_in = match sweep.integrator.is_some() {
        true => origin.clone(),
        false => base_path.display().to_string(),
    };
    let warnings = check_integrators(&base, (&sweep, &cases), &origin, &written_in)?;
    if let Some(p) = &sweep.plot {
        if !sweep.vary.contains_key(&p.x) {
            return Err(app_err!(
                "{origin}: at `plot.x`: `{}` is not a varied parameter",
                p.x
            ));
        }
    }
    // The road's files too: shards run on different road data differ.
    let roads: Vec<String> = road_files_of(&base, &base_dir_of(&base_path))
        .iter()
        .map(|f| match std::fs::read(f) {
            Ok(bytes) => String::from_utf8_lossy(&bytes).into_owned(),
            Err(e) => format!("{}: {e}", f.display()),
        })
        .collect();
    let mut parts = vec![
        raw.to_string(),
        base.to_string(),
        env!("CARGO_PKG_VERSION").into(),
    ];
    parts.extend(roads);
    let fingerprint = fingerprint(&parts.iter().map(String::as_str).collect::<Vec<_>>());
    let sweep = Sweep {
        file: sweep,
        fingerprint,
        base_path,
        base,
        cases,
        warnings,
    };
    sweep.check_plot(&origin)?;
    Ok(sweep)
}

impl Sweep {
    /// That the plot's `y` is one of the figures every case gives, before
    /// any case runs (from the layout of the first case).
    fn check_plot(&self, origin: &str) -> Result<(), AppError> {
        let Some(plot) = &self.file.plot else {
            return Ok(());
        };
        let Some(layout) = self.first_layout() else {
            return Ok(());
        };
        let names = figure_names(&layout, self.file.fatigue.as_ref());
        if names.contains(&plot.y) {
            Ok(())
        } else {
            Err(app_err!(
                "{origin}: at `plot.y`: `{}` is not a figure of this sweep; the figures are {}",
                plot.y,
                names.join(", ")
            ))
        }
    }

    /// The files the base scenario's road reads (no varied value names a
    /// file); a road that cannot be read names none (its cases fail).
    pub fn road_files(&self) -> Vec<PathBuf> {
        road_files_of(&self.base, &base_dir_of(&self.base_path))
    }

    /// The indices of the cases of shard `(k, n)`: `index % n == k`.
    pub fn shard(&self, (k, n): (usize, usize)) -> Vec<usize> {
        (0..self.cases.len()).filter(|i| i % n == k).collect()
    }

    /// Case `i` as a scenario: the base (with the sweep's integrator, if it
    /// names one) with the case's values set, read once.
    fn scenario(&self, i: usize) -> Result<Scenario, AppError> {
        let mut v = self.base.clone();
        for (n, x) in self.file.vary.keys().zip(&self.cases[i]) {
            set_path(&mut v, n, *x).map_err(AppError)?;
        }
        let file: ScenarioFile = from_value(&v, &self.base_path.display().to_string())?;
        Scenario::new(&self.base_path, file)
    }

    /// The layout of the first case whose system builds (a case that
    /// does not will fail on its own and be recorded as such); every case
    /// has the base's model, so the same channels.
    fn first_layout(&self) -> Option<Layout> {
        (0..self.cases.len()).find_map(|i| {
            let s = self.scenario(i).ok()?;
            runner::find(&s.file.model).ok()?.layout(&s).ok()
        })
    }

    /// The channels whose extremes the figures read; `None` if no case's
    /// system builds.
    fn figure_channels(&self) -> Option<HashSet<String>> {
        self.first_layout().map(|layout| figure_channels(&layout))
    }

    fn run_case(&self, i: usize, channels: &FiguresOnly) -> CaseRow {
        let result = self.scenario(i).and_then(|s| {
            let runner = runner::find(&s.file.model)?;
            let Some(spec) = &self.file.fatigue else {
                let out =
                    runner.simulate(&s, &mut channels.clone(), &mut |_| {}, RowThread::Same)?;
                return Ok(figures(&out));
            };
            let mut counting = StreamingSpectra::new(runner.layout(&s)?.pins);
            let out = runner.simulate(&s, &mut counting, &mut |_| {}, RowThread::Same)?;
            let mut f = figures(&out);
            f.extend(counting.figures(&spec.m, spec.n_eq));
            Ok(f)
        });
        let (status, figures) = match result {
            Ok(figures) => (CaseRow::OK.to_string(), figures),
            Err(e) => (e.0.replace('\n', "; "), Default::default()),
        };
        CaseRow {
            case: i,
            values: self.cases[i].clone(),
            status,
            figures,
        }
    }

    /// Runs the cases of `shard` in parallel; a failing case is recorded
    /// with its error and does not stop the others.
    pub fn run(&self, shard: (usize, usize), progress: &(dyn Fn() + Sync)) -> SweepResults {
        let channels = FiguresOnly(self.figure_channels().map(Arc::new));
        let rows: Vec<CaseRow> = self
            .shard(shard)
            .par_iter()
            .map(|&i| {
                let row = self.run_case(i, &channels);
                progress();
                row
            })
            .collect();
        SweepResults {
            parameters: self.file.vary.keys().cloned().collect(),
            total_cases: self.cases.len(),
            fingerprint: self.fingerprint.clone(),
            rows,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first `n` cases of the shipped sweep (its file with fewer
    /// samples; the base as it names it).
    fn shipped(n: usize) -> Sweep {
        let path =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp/sweep_10k.json");
        let mut raw: Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        raw["design"]["latin_hypercube"]["samples"] = n.into();
        from_json(raw, &path).unwrap()
    }

    #[test]
    fn keeping_only_the_figures_channels_extremes_changes_no_figure() {
        let sweep = shipped(4);
        let only = FiguresOnly(sweep.figure_channels().map(Arc::new));
        assert!(only.0.is_some());
        for i in 0..4 {
            let (some, all) = (
                sweep.run_case(i, &only),
                sweep.run_case(i, &FiguresOnly(None)),
            );
            assert_eq!(some.status, CaseRow::OK, "case {i}");
            assert_eq!(some.figures.len(), all.figures.len(), "case {i}");
            for (name, v) in &all.figures {
                assert_eq!(
                    some.figures[name].to_bits(),
                    v.to_bits(),
                    "case {i}: {name}"
                );
            }
        }
    }

    #[test]
    fn a_case_keeps_the_extremes_of_the_figures_channels_alone() {
        let sweep = shipped(1);
        let only = FiguresOnly(sweep.figure_channels().map(Arc::new));
        let s = sweep.scenario(0).unwrap();
        let runner = runner::find(&s.file.model).unwrap();
        let out = runner
            .simulate(&s, &mut only.clone(), &mut |_| {}, RowThread::Same)
            .unwrap();
        let channels = &out.summary.run.channels;
        // Not read by the figures: the centre of pressure, the stops'
        // moments, the height and the rates.
        for c in ["cop_x", "cop_z", "M_f", "y", "phi_dot"] {
            assert!(channels[c].max.is_nan() && channels[c].min.is_nan(), "{c}");
        }
        for c in ["F_fl", "pin_r_Mz", "phi", "stability_margin"] {
            assert!(
                channels[c].max.is_finite() && channels[c].min.is_finite(),
                "{c}"
            );
        }
    }
}

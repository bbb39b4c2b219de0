//! Load cases: named sets of overrides of one base scenario (its
//! parameters, pose, payload, road, speed…), run in parallel, and their
//! envelope: for every force and moment channel its largest and least
//! value over all cases, with the case and the time that govern it.

use std::path::{Path, PathBuf};

use awp_runtime::integrate::{Integrator, METHOD_NAMES};
use awp_runtime::results::{ChannelSummary, Discard};
use awp_runtime::simulate::RowThread;
use indexmap::IndexMap;
use rayon::prelude::*;
use serde::Deserialize;
use serde_json::Value;

use crate::app_err;
use crate::error::{abbreviated, AppError};
use crate::fatigue::{check_equivalent_cycles, check_slopes, StreamingSpectra};
use crate::files::{from_value, parse_json, read};
use crate::report::SimOutput;
use crate::runner;
use crate::scenario::{Scenario, ScenarioFile};
use crate::sweep::{base_scenario, figures, road_files_of, FatigueSpec};

mod case;
pub mod chart;
mod envelope;
mod matrix;
pub use case::CaseResult;
pub use envelope::{cases_csv, envelope, Bound, Envelope, EnvelopeEntry};

/// A load-case file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadCaseFile {
    /// The base scenario, relative to the file.
    pub base: PathBuf,
    /// Factor → level → overrides: every combination of one level per
    /// factor is a case, named by its levels joined with `/`, the levels'
    /// overrides applied in factor order.
    #[serde(default)]
    pub matrix: IndexMap<String, matrix::Levels>,
    /// Case name → overrides of the base scenario, in file order (after
    /// the matrix's cases).
    #[serde(default)]
    pub cases: IndexMap<String, Value>,
    /// Damage-equivalent loads of every pin component among the cases'
    /// figures (as a sweep's).
    #[serde(default)]
    pub fatigue: Option<FatigueSpec>,
}

/// A loaded load-case file: its base scenario and its cases, each built
/// into a scenario when it runs (a large matrix is never all in memory).
#[derive(Clone, Debug)]
pub struct LoadCases {
    pub file: LoadCaseFile,
    pub origin: String,
    base: Value,
    base_path: PathBuf,
    /// Each layer of [`matrix::Plan`], read once, or why it cannot be.
    layers: Vec<Result<matrix::Prepared, AppError>>,
    /// Each case's name and layers.
    cases: Vec<(String, Vec<usize>)>,
}

/// `top` over `base` as a parameter file over the one it extends
/// ([`crate::extends::merge`]: `null` removes a key), except that an
/// object with a `type` (a road profile) or a `method` (an integrator)
/// replaces the one below whole: its keys are those of its kind.
fn overridden(base: &mut Value, top: Value) {
    crate::extends::merge_where(base, without_nulls_where_whole(top), &|t| !whole(t));
}

/// Whether `top` changes some keys of an integrator (an object without
/// `method`) that `base` leaves to the default (none, or `null`).
fn changes_the_default_integrator(base: &Value, top: &Value) -> bool {
    let some_keys = top
        .get("integrator")
        .and_then(Value::as_object)
        .is_some_and(|i| !i.contains_key("method"));
    some_keys && base.get("integrator").is_none_or(Value::is_null)
}

/// Whether an override replaces the object below whole: a road profile
/// (`type`) or an integrator (`method`).
fn whole(t: &serde_json::Map<String, Value>) -> bool {
    WHOLE_KINDS.iter().any(|k| t.contains_key(*k))
}

/// The keys that make an override replace the object below whole: a road
/// profile's `type`, an integrator's `method`.
const WHOLE_KINDS: [&str; 2] = ["type", "method"];

/// `top` without the `null`s of the objects that replace the one below
/// whole: a `null` there removed a key of the one below (the way to
/// switch an integrator's method while it merged key by key), and a whole
/// object has no key below to remove.
fn without_nulls_where_whole(top: Value) -> Value {
    match top {
        Value::Object(map) => {
            let drop_nulls = whole(&map);
            let kept = map
                .into_iter()
                .filter(|(_, v)| !(drop_nulls && v.is_null()));
            Value::Object(
                kept.map(|(k, v)| (k, without_nulls_where_whole(v)))
                    .collect(),
            )
        }
        v => v,
    }
}

/// That the base scenario is one on its own, its mistakes named by its
/// own file before any case runs: a case's error is then its overrides'.
fn check_base(base: &Value, base_path: &Path) -> Result<(), AppError> {
    let origin = base_path.display().to_string();
    let f = from_value::<ScenarioFile>(base, &origin)?;
    if let Some(i) = &f.integrator {
        i.check()
            .map_err(|e| app_err!("{origin}: at `integrator`: {e}"))?;
    }
    Ok(())
}

/// That no object of the overrides `top` (the layer at `at`) has a `null`
/// `method` or `type`: that key names the kind of an object that replaces
/// the one below whole, and it cannot be removed (the nulls of its other
/// keys are dropped, [`without_nulls_where_whole`], so that a `null` kind
/// would leave the override changing nothing, or merging key by key).
fn kinds_named(top: &Value, at: &str) -> Result<(), String> {
    let Value::Object(map) = top else {
        return Ok(());
    };
    for (k, v) in map {
        let here = format!("{at}.{k}");
        if v.is_null() && WHOLE_KINDS.contains(&k.as_str()) {
            let kind = match k.as_str() {
                "method" => format!(
                    "integration method (one of `{}`)",
                    METHOD_NAMES.join("`, `")
                ),
                _ => "road profile's type".to_string(),
            };
            return Err(format!(
                "at `{here}`: expected the {kind}, found null: an object with a `{k}` replaces the one below whole; leave `{k}` out to change only some of the keys below, or write null for the whole object to remove it"
            ));
        }
        kinds_named(v, &here)?;
    }
    Ok(())
}

/// Reads a load-case file, its base scenario, and every layer of its
/// cases (a layer that cannot be read fails the cases using it).
pub fn load(path: &Path) -> Result<LoadCases, AppError> {
    let origin = path.display().to_string();
    let raw = parse_json(&read(path)?, &origin)?;
    let file: LoadCaseFile = from_value(&raw, &origin)?;
    let plan = matrix::expand(&file.matrix, &file.cases, &origin)?;
    if let Some(f) = &file.fatigue {
        check_slopes(&f.m).map_err(|e| app_err!("{origin}: at `fatigue.m`: {e}"))?;
        check_equivalent_cycles(f.n_eq)
            .map_err(|e| app_err!("{origin}: at `fatigue.n_eq`: {e}"))?;
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let base_path = dir.join(&file.base);
    let base = base_scenario(&base_path, &origin)?;
    if base.get("parameters").is_none() {
        return Err(app_err!(
            "{origin}: at `base`: {} is not a scenario (it has no `parameters`); a load case overrides a scenario",
            base_path.display()
        ));
    }
    check_base(&base, &base_path)?;
    let layers = plan
        .layers
        .iter()
        .map(|(at, layer)| {
            let prepared = matrix::prepare(layer, at, &origin, &dir)?;
            kinds_named(&prepared.overrides, at).map_err(|e| app_err!("{origin}: {e}"))?;
            Ok(prepared)
        })
        .collect();
    Ok(LoadCases {
        file,
        origin,
        base,
        base_path,
        layers,
        cases: plan.cases,
    })
}

impl LoadCases {
    /// The files the base's road and every layer's road read: a case's
    /// road files are found from the base scenario's folder.
    pub fn road_files(&self) -> Vec<PathBuf> {
        let dir = self.base_path.parent().unwrap_or(Path::new(""));
        let layers = self.layers.iter().flatten();
        let mut files = road_files_of(&self.base, dir);
        files.extend(layers.flat_map(|l| road_files_of(&l.overrides, dir)));
        files
    }

    /// The number of cases.
    pub fn len(&self) -> usize {
        self.cases.len()
    }

    /// Whether there is no case (never, once loaded).
    pub fn is_empty(&self) -> bool {
        self.cases.is_empty()
    }

    /// The model of the first case that makes a scenario.
    pub fn model(&self) -> Option<String> {
        (0..self.len()).find_map(|k| self.scenario(k).ok().map(|s| s.file.model))
    }

    /// Case `k`'s scenario: the base with its layers applied in order.
    pub fn scenario(&self, k: usize) -> Result<Scenario, AppError> {
        let (name, layers) = &self.cases[k];
        let mut v = self.base.clone();
        let case_origin = format!("{}: case `{}`", self.origin, abbreviated(name));
        let mut named = None;
        // The last layer that changed parameter values: a later parameter
        // file would replace them unseen.
        let mut changed: Option<&str> = None;
        for &i in layers {
            let layer = self.layers[i].as_ref().map_err(|e| {
                let own = format!("{}: ", self.origin);
                app_err!("{case_origin}: {}", e.0.strip_prefix(&own).unwrap_or(&e.0))
            })?;
            if let Some((p, origin)) = &layer.parameters {
                if let Some(earlier) = changed {
                    return Err(app_err!(
                        "{case_origin}: at `{}`: its parameter file would replace the parameters `{earlier}` changes; put the factor that names parameter files before those that change their values",
                        layer.at
                    ));
                }
                v["parameters"] = p.clone();
                named = Some(origin);
            }
            if layer.overrides.get("parameters").is_some() {
                changed = Some(&layer.at);
            }
            if changes_the_default_integrator(&v, &layer.overrides) {
                // The base runs at the default settings: an override of
                // some of their keys changes those.
                v["integrator"] = serde_json::to_value(Integrator::default())
                    .map_err(|e| app_err!("{case_origin}: {e}"))?;
            }
            overridden(&mut v, layer.overrides.clone());
        }
        let f = from_value::<ScenarioFile>(&v, &case_origin)?;
        if let Some(i) = &f.integrator {
            // Named as the case's, not the base scenario's.
            i.check()
                .map_err(|e| app_err!("{case_origin}: at `integrator`: {e}"))?;
        }
        let mut s =
            Scenario::new(&self.base_path, f).map_err(|e| app_err!("{case_origin}: {}", e.0))?;
        // Its parameters' mistakes name the file they came from.
        if let Some(origin) = named {
            s.parameters_origin = origin.clone();
        }
        Ok(s)
    }
}

/// The force and moment channels of a run: tyres, elements, pins.
fn load_channels(out: &SimOutput) -> Vec<String> {
    let layout = &out.summary.layout;
    let mut c = layout.tyres.clone();
    c.extend(layout.elements.iter().map(|(e, _)| e.clone()));
    c.extend(layout.pins.iter().cloned());
    c
}

/// A case's figures by name, its channels' extremes, its pin channels
/// and the run's warnings.
#[derive(Default)]
struct Outcome {
    figures: IndexMap<String, f64>,
    extremes: IndexMap<String, ChannelSummary>,
    pins: Vec<String>,
    warnings: Vec<String>,
}

fn run_case(s: &Scenario, fatigue: Option<&FatigueSpec>) -> Result<Outcome, AppError> {
    let runner = runner::find(&s.file.model)?;
    let (out, dels) = match fatigue {
        None => (
            runner.simulate(s, &mut Discard, &mut |_| {}, RowThread::Same)?,
            IndexMap::new(),
        ),
        Some(spec) => {
            let mut counting = StreamingSpectra::new(runner.layout(s)?.pins);
            let out = runner.simulate(s, &mut counting, &mut |_| {}, RowThread::Same)?;
            (out, counting.figures(&spec.m, spec.n_eq))
        }
    };
    let mut f = figures(&out);
    f.extend(dels);
    let channels = &out.summary.run.channels;
    let extremes = load_channels(&out)
        .into_iter()
        .filter_map(|c| channels.get(&c).map(|e| (c, e.clone())))
        .collect();
    Ok(Outcome {
        figures: f,
        extremes,
        pins: out.summary.layout.pins.clone(),
        warnings: out.summary.run.warnings.clone(),
    })
}

impl LoadCases {
    /// Runs every case in parallel; a failing case is recorded with its
    /// error and does not stop the others.
    pub fn run(&self) -> Vec<CaseResult> {
        (0..self.len())
            .into_par_iter()
            .map(|k| {
                let name = &self.cases[k].0;
                let result = self.scenario(k).and_then(|s| {
                    run_case(&s, self.file.fatigue.as_ref()).map_err(|e| {
                        app_err!("{}: case `{}`: {}", self.origin, abbreviated(name), e.0)
                    })
                });
                let (status, outcome) = match result {
                    Ok(o) => ("ok".to_string(), o),
                    Err(e) => (e.0.replace('\n', "; "), Outcome::default()),
                };
                CaseResult {
                    name: name.clone(),
                    status,
                    figures: outcome.figures,
                    extremes: outcome.extremes,
                    pins: outcome.pins,
                    warnings: outcome.warnings,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_null_kind_is_refused_wherever_it_is_and_other_nulls_are_not() {
        let cases = [
            (
                r#"{"integrator": {"method": null}}"#,
                Some("at `l.integrator.method`: expected the integration method"),
            ),
            (
                r#"{"road": {"right": {"type": null}}}"#,
                Some("at `l.road.right.type`: expected the road profile's type"),
            ),
            (
                r#"{"integrator": {"method": "rk4", "step": 1e-3, "rtol": null}}"#,
                None,
            ),
            (r#"{"integrator": null, "road": {"left": null}}"#, None),
            (r#"{"speed": 1.0}"#, None),
        ];
        for (json, expected) in cases {
            let got = kinds_named(&serde_json::from_str(json).unwrap(), "l").err();
            match expected {
                Some(start) => assert!(
                    got.as_deref().unwrap_or("").starts_with(start),
                    "{json}: {got:?}"
                ),
                None => assert_eq!(got, None, "{json}"),
            }
        }
    }

    #[test]
    fn overrides_merge_groups_and_replace_a_road_profile_whole() {
        let mut base: Value = serde_json::json!({
            "speed": 1.5,
            "parameters": {"tyre": {"k_t": 6e5, "c_t": 3e3}},
            "road": {"left": {"type": "curb", "H": 0.1, "L": 0.1}, "right": {"type": "flat"}}
        });
        overridden(
            &mut base,
            serde_json::json!({
                "speed": 1.0,
                "parameters": {"tyre": {"k_t": 7e5}},
                "road": {"left": {"type": "flat"}, "right": {"type": "curb", "H": 0.1}}
            }),
        );
        assert_eq!(base["speed"], 1.0);
        assert_eq!(
            base["parameters"]["tyre"],
            serde_json::json!({"k_t": 7e5, "c_t": 3e3})
        );
        assert_eq!(base["road"]["left"], serde_json::json!({"type": "flat"}));
        assert_eq!(
            base["road"]["right"],
            serde_json::json!({"type": "curb", "H": 0.1})
        );
    }
}

//! Scenario, parameter and state files, each read once into a typed value
//! with errors that name the file, the line and column or the JSON path,
//! and what was expected.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use awp_runtime::integrate::Integrator;
use awp_runtime::road::ProfileSpec;
use serde::Deserialize;

use crate::app_err;
use crate::error::AppError;
use crate::extends;
use crate::files::{from_value, json_kind, load_referenced, parse_json, read};

/// Where a simulation starts, as a scenario writes it.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(
    untagged,
    expecting = "\"static_equilibrium\" or a state {\"q\": [numbers, one per coordinate], \"q_dot\": [...]}"
)]
pub enum StartSpec {
    /// `"static_equilibrium"`.
    Named(String),
    /// `{"q": [...], "q_dot": [...]}`.
    State {
        q: Vec<f64>,
        #[serde(default)]
        q_dot: Option<Vec<f64>>,
    },
}

impl Default for StartSpec {
    fn default() -> StartSpec {
        StartSpec::Named("static_equilibrium".into())
    }
}

/// One wheel's own input, overriding its side's profile.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum WheelSpec {
    /// A CSV time history: time (s), height (m)[, rate (m/s)].
    TimeHistory { file: PathBuf },
}

/// The road per side, and optional per-wheel inputs by tyre channel.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoadSpec {
    /// Default flat.
    #[serde(default)]
    pub left: ProfileSpec,
    /// Default flat.
    #[serde(default)]
    pub right: ProfileSpec,
    #[serde(default)]
    pub wheels: BTreeMap<String, WheelSpec>,
}

/// The `file` of every side's profile and wheel input of a road as
/// written (JSON), whole or an override's part of one (a `file` without
/// its `type`): where a road names the files it reads.
pub fn road_file_entries(road: &mut serde_json::Value) -> Vec<&mut String> {
    let Some(road) = road.as_object_mut() else {
        return Vec::new();
    };
    let mut inputs: Vec<&mut serde_json::Value> = Vec::new();
    for (key, v) in road.iter_mut() {
        match (key.as_str(), v) {
            ("left" | "right", v) => inputs.push(v),
            ("wheels", serde_json::Value::Object(wheels)) => inputs.extend(wheels.values_mut()),
            _ => {}
        }
    }
    inputs
        .into_iter()
        .filter_map(|i| match i.get_mut("file") {
            Some(serde_json::Value::String(f)) => Some(f),
            _ => None,
        })
        .collect()
}

impl RoadSpec {
    /// The files the road reads (measured profiles, time histories),
    /// relative to `base`, the scenario's folder.
    pub fn files(&self, base: &Path) -> Vec<PathBuf> {
        let sides = [&self.left, &self.right]
            .into_iter()
            .filter_map(|p| match p {
                ProfileSpec::Measured(m) => Some(base.join(&m.file)),
                _ => None,
            });
        let wheels = self.wheels.values().map(|w| match w {
            WheelSpec::TimeHistory { file } => base.join(file),
        });
        sides.chain(wheels).collect()
    }
}

/// A scenario file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    pub model: String,
    /// A parameter file's path (relative to the scenario) or the
    /// parameters inline.
    pub parameters: serde_json::Value,
    /// Driving speed (m/s).
    #[serde(default)]
    pub speed: f64,
    #[serde(default)]
    pub road: RoadSpec,
    #[serde(default)]
    pub start: StartSpec,
    /// End time (s).
    pub t_end: f64,
    /// Output rate (Hz).
    pub output_rate_hz: f64,
    #[serde(default)]
    pub integrator: Option<Integrator>,
}

/// A loaded scenario: its file, its folder, the parsed file and the
/// parameters' JSON with where they came from.
#[derive(Clone, Debug)]
pub struct Scenario {
    pub path: PathBuf,
    pub base: PathBuf,
    pub file: ScenarioFile,
    /// The parameters as JSON, read into the model's own parameter type
    /// once the model is known (see `machine`).
    pub parameters: serde_json::Value,
    /// For messages: the parameter file, or `SCENARIO (parameters)`.
    pub parameters_origin: String,
}

/// What a PARAMS_OR_SCENARIO argument turned out to be.
pub enum Input {
    Scenario(Box<Scenario>),
    /// A parameter file with its model name.
    Parameters {
        path: PathBuf,
        model: String,
        /// Names them in messages: the file, and those it extends.
        origin: String,
        parameters: serde_json::Value,
    },
}

impl Input {
    /// The model it names.
    pub fn model(&self) -> &str {
        match self {
            Input::Scenario(s) => &s.file.model,
            Input::Parameters { model, .. } => model,
        }
    }
}

/// A state file for `awp inspect`: `{"t": …, "q": […], "q_dot": […]}`.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StateFile {
    /// Time (s), default 0.
    #[serde(default)]
    pub t: f64,
    /// Coordinates (m, rad).
    pub q: Vec<f64>,
    /// Their rates (m/s, rad/s), default 0.
    #[serde(default)]
    pub q_dot: Option<Vec<f64>>,
}

/// Loads a scenario file and its parameters.
pub fn load_scenario(path: &Path) -> Result<Scenario, AppError> {
    let origin = path.display().to_string();
    scenario_from_json(parse_json(&read(path)?, &origin)?, path)
}

/// A scenario from its JSON `value`, read from `path` or standing for it
/// (a scenario given as a dict in Python): `path` names it in messages
/// and its folder resolves relative files.
pub fn scenario_from_json(value: serde_json::Value, path: &Path) -> Result<Scenario, AppError> {
    let origin = path.display().to_string();
    let file: ScenarioFile = from_value(&object(value, &origin)?, &origin)?;
    Scenario::new(path, file)
}

/// `value` if it is a JSON object, else what it is instead.
fn object(value: serde_json::Value, origin: &str) -> Result<serde_json::Value, AppError> {
    if value.is_object() {
        Ok(value)
    } else {
        Err(app_err!(
            "{origin}: expected a JSON object (a scenario or a parameter file), found {}",
            json_kind(&value)
        ))
    }
}

impl Scenario {
    /// The scenario `file`, read from `path` (or standing for it, e.g. one
    /// case of a sweep): `path` names it in messages and its folder
    /// resolves relative files; a parameter file is read here.
    pub fn new(path: &Path, file: ScenarioFile) -> Result<Scenario, AppError> {
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let origin = path.display().to_string();
        let (parameters, parameters_origin) = match &file.parameters {
            serde_json::Value::String(p) => {
                let pp = base.join(p);
                let raw = load_referenced(&pp, &origin, "parameters")?;
                let dir = pp.parent().map(Path::to_path_buf).unwrap_or_default();
                let e = extends::resolve(raw, &pp.display().to_string(), &dir)?;
                (e.value, e.origin)
            }
            serde_json::Value::Object(_) => {
                let inline = format!("{origin} (parameters)");
                let e = extends::resolve(file.parameters.clone(), &inline, &base)?;
                (e.value, e.origin)
            }
            _ => {
                return Err(app_err!(
                    "{origin}: at `parameters`: expected a parameter file's path or the parameters as an object"
                ))
            }
        };
        Ok(Scenario {
            path: path.to_path_buf(),
            base,
            file,
            parameters,
            parameters_origin,
        })
    }
}

/// Loads a scenario or a parameter file (which names its model with a
/// top-level `"model"` key), parsing the file once.
pub fn load_input(path: &Path) -> Result<Input, AppError> {
    let origin = path.display().to_string();
    input_from_json(parse_json(&read(path)?, &origin)?, path)
}

/// A scenario or a parameter file from its JSON `value`, as
/// [`scenario_from_json`].
pub fn input_from_json(value: serde_json::Value, path: &Path) -> Result<Input, AppError> {
    let origin = path.display().to_string();
    let value = object(value, &origin)?;
    if value.get("parameters").is_some() {
        let file: ScenarioFile = from_value(&value, &origin)?;
        return Ok(Input::Scenario(Box::new(Scenario::new(path, file)?)));
    }
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let e = extends::resolve(value, &origin, &dir)?;
    match e.value.get("model") {
        Some(serde_json::Value::String(m)) => Ok(Input::Parameters {
            path: path.to_path_buf(),
            model: m.clone(),
            origin: e.origin,
            parameters: e.value,
        }),
        _ => Err(app_err!(
            "{origin}: neither a scenario (no `parameters` key) nor a parameter file naming its model (no top-level `\"model\": \"…\"`)"
        )),
    }
}

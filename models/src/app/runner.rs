//! Running any compiled-in model from files: one generic implementation
//! behind a trait object, so the command line need not know the model's
//! type or its number of coordinates.

use std::marker::PhantomData;
use std::sync::Arc;

use awp_runtime::equilibrium::static_equilibrium;
use awp_runtime::linear::{linearize, modes};
use awp_runtime::pins::pin_reactions;
use awp_runtime::results::TimeSeries;
use awp_runtime::road::{Road, TimeHistory, WheelInput};
use awp_runtime::simulate::{simulate_with_progress, Settings, Start};
use awp_runtime::{Machine, SetupError, State, System, Wheel};
use nalgebra::SVector;
use serde_json::{json, Map, Value};

use super::scenario::{from_value, Input, Scenario, StartSpec, WheelSpec};
use super::AppError;
use crate::app_err;
use crate::registry::ModelInfo;

/// A finished simulation, ready to be written.
pub struct SimOutput {
    pub series: TimeSeries,
    /// Everything of `summary.json`.
    pub summary: Value,
    /// The channel groups, for the plots.
    pub layout: super::plot::Layout,
}

/// What the command line can do with a model.
pub trait Runner: Send + Sync {
    fn info(&self) -> ModelInfo;
    fn simulate(&self, s: &Scenario, progress: &mut dyn FnMut(f64)) -> Result<SimOutput, AppError>;
    fn equilibrium(&self, input: &Input) -> Result<Value, AppError>;
    fn modes(&self, input: &Input) -> Result<Value, AppError>;
    fn inspect(&self, input: &Input, state: &Value, state_origin: &str) -> Result<Value, AppError>;
}

/// The generic runner of model `M`.
pub struct Entry<M, const N: usize>(PhantomData<M>);

impl<M, const N: usize> Default for Entry<M, N> {
    fn default() -> Self {
        Entry(PhantomData)
    }
}

/// The machine `M` with the parameters of `json`, validated once by the
/// runtime; every refused parameter on its own line, naming `origin`.
fn machine_system<M: Machine<N>, const N: usize>(
    json: &Value,
    origin: &str,
) -> Result<System<M, N>, AppError> {
    let p: M::Params = from_value(json, origin)?;
    System::for_machine(p).map_err(|e| match e {
        SetupError::InvalidParameters(e) => {
            let lines: Vec<String> =
                e.0.iter()
                    .map(|i| format!("{origin}: parameter `{}`: {}", i.parameter, i.problem))
                    .collect();
            AppError(lines.join("\n"))
        }
        e => app_err!("{origin}: {e}"),
    })
}

fn tyre_channels(wheels: &[Wheel]) -> Vec<String> {
    wheels.iter().map(|w| w.channel.clone()).collect()
}

fn build_road(s: &Scenario, wheels: &[Wheel]) -> Result<Road, AppError> {
    let origin = s.path.display();
    let load = |spec: &awp_runtime::road::ProfileSpec, side: &str| {
        spec.load(&s.base)
            .map(Arc::new)
            .map_err(|e| app_err!("{origin}: at `road.{side}`: {e}"))
    };
    let left = load(&s.file.road.left, "left")?;
    let right = load(&s.file.road.right, "right")?;
    let speed = s.file.speed;
    if !speed.is_finite() {
        return Err(app_err!("{origin}: at `speed`: must be a finite number"));
    }
    let mut road = Road::driven(wheels.iter().map(|w| (w.side, w.x)), left, right, speed);
    for (name, spec) in &s.file.road.wheels {
        let Some(wheel) = wheels.iter().position(|w| &w.channel == name) else {
            return Err(app_err!(
                "{origin}: at `road.wheels.{name}`: no tyre `{name}`; the tyres are {}",
                tyre_channels(wheels).join(", ")
            ));
        };
        match spec {
            WheelSpec::TimeHistory { file } => {
                let h = TimeHistory::load(&s.base.join(file)).map_err(AppError)?;
                road.wheels[wheel] = WheelInput::History(Arc::new(h));
            }
        }
    }
    Ok(road)
}

fn system_for<M: Machine<N>, const N: usize>(input: &Input) -> Result<System<M, N>, AppError> {
    match input {
        Input::Scenario(s) => {
            let sys = machine_system::<M, N>(&s.parameters, &s.parameters_origin)?;
            let road = build_road(s, &sys.wheels)?;
            sys.with_road(road)
                .map_err(|e| app_err!("{}: {e}", s.path.display()))
        }
        Input::Parameters {
            path, parameters, ..
        } => machine_system::<M, N>(parameters, &path.display().to_string()),
    }
}

fn named<const N: usize>(names: &[&str; N], v: &SVector<f64, N>) -> Value {
    let mut m = Map::new();
    for (n, x) in names.iter().zip(v.iter()) {
        m.insert(n.to_string(), json!(x));
    }
    Value::Object(m)
}

fn vector<const N: usize>(
    v: &[f64],
    what: &str,
    origin: &str,
) -> Result<SVector<f64, N>, AppError> {
    if v.len() != N {
        return Err(app_err!(
            "{origin}: at `{what}`: expected {N} values (one per coordinate), found {}",
            v.len()
        ));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(app_err!(
            "{origin}: at `{what}`: every value must be a finite number"
        ));
    }
    Ok(SVector::from_column_slice(v))
}

fn loads_json<M: Machine<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut awp_runtime::Workspace<N>,
    x: &State<N>,
    mode: &[bool],
) -> Result<(Value, Value), AppError> {
    let pins = pin_reactions(sys, ws, 0.0, x, mode).map_err(|e| AppError(e.to_string()))?;
    let mut elements = Map::new();
    for (e, ev) in sys.elements.iter().zip(&ws.evaluations) {
        elements.insert(e.channel().to_string(), json!(ev.value));
    }
    let mut pm = Map::new();
    for (j, r) in M::JOINTS.iter().zip(&pins) {
        let mut o = Map::new();
        o.insert("Fx".into(), json!(r.force[0]));
        o.insert("Fy".into(), json!(r.force[1]));
        o.insert("Fz".into(), json!(r.force[2]));
        for (n, v) in r.bending_moments(j.axis) {
            o.insert(n.into(), json!(v));
        }
        pm.insert(j.name.to_string(), Value::Object(o));
    }
    Ok((Value::Object(elements), Value::Object(pm)))
}

impl<M: Machine<N>, const N: usize> Runner for Entry<M, N> {
    fn info(&self) -> ModelInfo {
        crate::registry::info::<M, N>()
    }

    fn simulate(&self, s: &Scenario, progress: &mut dyn FnMut(f64)) -> Result<SimOutput, AppError> {
        let origin = s.path.display().to_string();
        let input = Input::Scenario(Box::new(s.clone()));
        let sys = system_for::<M, N>(&input)?;
        let start = match &s.file.start {
            StartSpec::Named(n) if n == "static_equilibrium" => Start::StaticEquilibrium,
            StartSpec::Named(n) => {
                return Err(app_err!(
                    "{origin}: at `start`: unknown start `{n}`; expected \"static_equilibrium\" or {{\"q\": [...], \"q_dot\": [...]}}"
                ))
            }
            StartSpec::State { q, q_dot } => Start::State(State {
                q: vector::<N>(q, "start.q", &origin)?,
                qd: match q_dot {
                    Some(v) => vector::<N>(v, "start.q_dot", &origin)?,
                    None => SVector::zeros(),
                },
            }),
        };
        let settings = Settings {
            start,
            t_end: s.file.t_end,
            output_rate_hz: s.file.output_rate_hz,
            integrator: s.file.integrator.unwrap_or_default(),
        };
        let sim = simulate_with_progress(&sys, &settings, progress)
            .map_err(|e| app_err!("{origin}: {e}"))?;
        let mut summary =
            serde_json::to_value(&sim.summary).map_err(|e| AppError(e.to_string()))?;
        let obj = summary.as_object_mut().expect("an object");
        obj.insert("model".into(), json!(M::NAME));
        obj.insert("scenario".into(), json!(origin));
        obj.insert(
            "integrator".into(),
            serde_json::to_value(settings.integrator).unwrap_or(Value::Null),
        );
        if let Some(eq) = &sim.equilibrium {
            obj.insert(
                "equilibrium".into(),
                json!({ "q": named(&M::COORDINATES, &eq.q), "iterations": eq.iterations, "residual": eq.residual }),
            );
        }
        obj.insert(
            "max_axial_pin_moment".into(),
            json!(sim.max_axial_pin_moment),
        );
        obj.insert("switch_times".into(), json!(sim.switch_times));
        let layout = super::plot::Layout {
            coordinates: M::COORDINATES.iter().map(|s| s.to_string()).collect(),
            coordinate_units: M::COORDINATE_UNITS.iter().map(|s| s.to_string()).collect(),
            tyres: tyre_channels(&sys.wheels),
            elements: sys
                .elements
                .iter()
                .skip(sys.wheels.len())
                .map(|e| {
                    let unit = match e.coordinate() {
                        Some(c) if M::COORDINATE_UNITS[c] == "rad" => "N·m",
                        _ => "N",
                    };
                    (e.channel().to_string(), unit.to_string())
                })
                .collect(),
            pins: awp_runtime::pins::pin_channels::<M, N>(),
            lift_off: sim
                .summary
                .lift_off
                .iter()
                .map(|(k, v)| (k.clone(), v.clone()))
                .collect(),
        };
        obj.insert(
            "layout".into(),
            serde_json::to_value(&layout).unwrap_or(Value::Null),
        );
        Ok(SimOutput {
            series: sim.series,
            summary,
            layout,
        })
    }

    fn equilibrium(&self, input: &Input) -> Result<Value, AppError> {
        let sys = system_for::<M, N>(input)?;
        let eq =
            static_equilibrium(&sys, 0.0, SVector::zeros()).map_err(|e| AppError(e.to_string()))?;
        let mut ws = sys.workspace();
        let x = State {
            q: eq.q,
            qd: SVector::zeros(),
        };
        let mode = sys.mode_at(&mut ws, 0.0, &x, true);
        let (elements, pins) = loads_json(&sys, &mut ws, &x, &mode)?;
        Ok(json!({
            "model": M::NAME,
            "q": named(&M::COORDINATES, &eq.q),
            "elements": elements,
            "pin_reactions": pins,
            "iterations": eq.iterations,
            "residual": eq.residual,
        }))
    }

    fn modes(&self, input: &Input) -> Result<Value, AppError> {
        let sys = system_for::<M, N>(input)?;
        let eq =
            static_equilibrium(&sys, 0.0, SVector::zeros()).map_err(|e| AppError(e.to_string()))?;
        let lin = linearize(&sys, 0.0, &eq.q).map_err(|e| AppError(e.to_string()))?;
        let m = modes(&lin).map_err(AppError)?;
        let shape = |v: &[f64]| {
            let mut o = Map::new();
            for (n, x) in M::COORDINATES.iter().zip(v) {
                o.insert(n.to_string(), json!(x));
            }
            Value::Object(o)
        };
        let undamped: Vec<Value> = m
            .undamped
            .iter()
            .map(|u| json!({"frequency_hz": u.frequency_hz, "zero_stiffness": u.zero_stiffness, "omega_squared": u.omega_squared, "shape": shape(&u.shape)}))
            .collect();
        let damped: Vec<Value> = m
            .damped
            .iter()
            .map(|d| {
                let mut o = Map::new();
                for (n, (re, im)) in M::COORDINATES.iter().zip(&d.shape) {
                    o.insert(n.to_string(), json!([re, im]));
                }
                json!({
                    "natural_frequency_hz": d.natural_frequency_hz,
                    "damped_frequency_hz": d.damped_frequency_hz,
                    "damping_ratio": d.damping_ratio,
                    "eigenvalue": [d.real, d.imag],
                    "shape": Value::Object(o),
                })
            })
            .collect();
        Ok(json!({
            "model": M::NAME,
            "equilibrium_q": named(&M::COORDINATES, &eq.q),
            "undamped": undamped,
            "damped": damped,
            "stiffness_asymmetry": m.stiffness_asymmetry,
        }))
    }

    fn inspect(&self, input: &Input, state: &Value, origin: &str) -> Result<Value, AppError> {
        #[derive(serde::Deserialize)]
        #[serde(deny_unknown_fields)]
        struct StateFile {
            #[serde(default)]
            t: f64,
            q: Vec<f64>,
            #[serde(default)]
            q_dot: Option<Vec<f64>>,
        }
        let sf: StateFile = from_value(state, origin)?;
        let q = vector::<N>(&sf.q, "q", origin)?;
        let qd = match &sf.q_dot {
            Some(v) => vector::<N>(v, "q_dot", origin)?,
            None => SVector::zeros(),
        };
        let sys = system_for::<M, N>(input)?;
        let mut ws = sys.workspace();
        let x = State { q, qd };
        let mode = sys.mode_at(&mut ws, sf.t, &x, false);
        let qf = sys
            .generalized_forces(&mut ws, sf.t, &x, &mode)
            .map_err(|e| AppError(e.to_string()))?;
        let mut elements = Map::new();
        for (e, ev) in sys.elements.iter().zip(&ws.evaluations) {
            elements.insert(e.channel().to_string(), json!(ev.value));
        }
        let m = M::mass_matrix(&sys.params, &q);
        let h = M::bias(&sys.params, &q, &qd);
        let qdd = sys
            .acceleration(&mut ws, sf.t, &x, &mode)
            .map_err(|e| AppError(e.to_string()))?;
        let rows: Vec<Vec<f64>> = (0..N)
            .map(|i| (0..N).map(|j| m[(i, j)]).collect())
            .collect();
        Ok(json!({
            "model": M::NAME,
            "coordinates": M::COORDINATES.to_vec(),
            "t": sf.t,
            "q": q.as_slice(),
            "q_dot": qd.as_slice(),
            "M": rows,
            "h": h.as_slice(),
            "Q": qf.as_slice(),
            "q_ddot": qdd.as_slice(),
            "elements": Value::Object(elements),
        }))
    }
}

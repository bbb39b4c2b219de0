//! Running any compiled-in model from files: one generic implementation
//! behind a trait object, so the commands need not know the model's type
//! or its number of coordinates; and the models by name.

use std::marker::PhantomData;

use awp_runtime::equilibrium::static_equilibrium;
use awp_runtime::linear::{linearize, mode_energy, modes};
use awp_runtime::pins::{pin_channels, pin_reactions};
use awp_runtime::results::{RowSink, Summary};
use awp_runtime::simulate::{simulate_into_with, RowThread, Settings, Start};
use awp_runtime::{FunctionOps, Machine, Model, State, System, Workspace};
use indexmap::IndexMap;
use models::registry::{self, MachineVisitor};
use nalgebra::SVector;

use crate::app_err;
use crate::error::{abbreviated, AppError};
use crate::machine::{
    element_bodies, element_units, element_values, scenario_system, system_for, tyre_channels,
};
use crate::report::{
    BodyMassReport, DampedReport, EquilibriumReport, InspectReport, Layout, LinearizedReport,
    MassPropertiesReport, ModesReport, Named, SimOutput, SimSummary, StartEquilibrium,
    StaticStability, UndampedReport,
};
use crate::scenario::{Input, Scenario, StartSpec, StateFile};

/// What the command line can tell about a model without knowing its type.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub name: &'static str,
    pub description: &'static str,
    pub coordinates: Vec<&'static str>,
    pub coordinate_units: Vec<&'static str>,
    pub bodies: &'static [&'static str],
    pub markers: &'static [&'static str],
    pub joints: Vec<&'static str>,
    pub parameters: &'static [&'static str],
    pub equations_text: &'static str,
    pub equations_latex: &'static str,
    pub op_counts: &'static [FunctionOps],
}

impl ModelInfo {
    /// The description of model `M`.
    pub fn of<M: Model<N>, const N: usize>() -> ModelInfo {
        ModelInfo {
            name: M::NAME,
            description: M::DESCRIPTION,
            coordinates: M::COORDINATES.to_vec(),
            coordinate_units: M::COORDINATE_UNITS.to_vec(),
            bodies: M::BODIES,
            markers: M::MARKERS,
            joints: M::JOINTS.iter().map(|j| j.name).collect(),
            parameters: M::PARAMETERS,
            equations_text: M::EQUATIONS_TEXT,
            equations_latex: M::EQUATIONS_LATEX,
            op_counts: M::OP_COUNTS,
        }
    }
}

/// What the command line can do with a model.
pub trait Runner: Send + Sync {
    fn info(&self) -> ModelInfo;
    /// Runs a scenario, its rows going to `rows` as they are computed on
    /// the thread `place` says (runs side by side, as a sweep's, keep
    /// theirs on their own thread: [`RowThread::Same`]).
    fn simulate(
        &self,
        s: &Scenario,
        rows: &mut dyn RowSink,
        progress: &mut dyn FnMut(f64),
        place: RowThread,
    ) -> Result<SimOutput, AppError>;
    /// The channel groups of a scenario's run, before running it (no
    /// lift-off intervals yet).
    fn layout(&self, s: &Scenario) -> Result<Layout, AppError>;
    fn equilibrium(&self, input: &Input) -> Result<EquilibriumReport, AppError>;
    /// Every body's and the machine's mass properties at q = 0.
    fn mass_properties(&self, input: &Input) -> Result<MassPropertiesReport, AppError>;
    fn modes(&self, input: &Input) -> Result<ModesReport, AppError>;
    /// `state_origin` names the state file in messages.
    fn inspect(
        &self,
        input: &Input,
        state: &StateFile,
        state_origin: &str,
    ) -> Result<InspectReport, AppError>;
}

/// The generic runner of model `M`.
pub struct Entry<M, const N: usize>(PhantomData<M>);

impl<M, const N: usize> Default for Entry<M, N> {
    fn default() -> Self {
        Entry(PhantomData)
    }
}

/// Collects one runner per compiled-in machine.
struct Runners(Vec<Box<dyn Runner>>);

impl MachineVisitor for Runners {
    fn visit<M: Machine<N>, const N: usize>(&mut self) {
        self.0.push(Box::new(Entry::<M, N>::default()));
    }
}

/// Every model compiled into this build (see `models::registry`).
pub fn runners() -> Vec<Box<dyn Runner>> {
    let mut r = Runners(Vec::new());
    registry::visit(&mut r);
    r.0
}

/// Every model's description.
pub fn all() -> Vec<ModelInfo> {
    runners().iter().map(|r| r.info()).collect()
}

/// A model by name, or an error listing the known ones.
pub fn find(name: &str) -> Result<Box<dyn Runner>, AppError> {
    let runners = runners();
    let names: Vec<&str> = runners.iter().map(|r| r.info().name).collect();
    let names = names.join(", ");
    runners
        .into_iter()
        .find(|r| r.info().name == name)
        .ok_or_else(|| {
            app_err!(
                "unknown model `{}`; the known models are: {names}",
                abbreviated(name)
            )
        })
}

/// The model that `origin` (a scenario or a parameter file) names at
/// its `model` key; an unknown one is an error naming the file.
pub fn named_in(model: &str, origin: &str) -> Result<Box<dyn Runner>, AppError> {
    find(model).map_err(|e| app_err!("{origin}: at `model`: {e}"))
}

fn named(names: &[&str], v: &[f64]) -> Named {
    names
        .iter()
        .zip(v)
        .map(|(n, x)| (n.to_string(), *x))
        .collect()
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

fn start<const N: usize>(spec: &StartSpec, origin: &str) -> Result<Start<N>, AppError> {
    Ok(match spec {
        StartSpec::Named(n) if n == "static_equilibrium" => Start::StaticEquilibrium,
        StartSpec::Named(n) => {
            return Err(app_err!(
                "{origin}: at `start`: unknown start `{n}`; expected \"static_equilibrium\" or {{\"q\": [...], \"q_dot\": [...]}}"
            ))
        }
        StartSpec::State { q, q_dot } => Start::State(State {
            q: vector::<N>(q, "start.q", origin)?,
            qd: match q_dot {
                Some(v) => vector::<N>(v, "start.q_dot", origin)?,
                None => SVector::zeros(),
            },
        }),
    })
}

/// The element forces and the pin reactions at `x`.
fn loads<M: Machine<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    x: &State<N>,
    mode: &[bool],
) -> Result<(Named, IndexMap<String, Named>), AppError> {
    let pins = pin_reactions(sys, ws, 0.0, x, mode).map_err(|e| AppError(e.to_string()))?;
    let mut pm = IndexMap::new();
    for (j, r) in M::JOINTS.iter().zip(&pins) {
        let o: Named = r
            .components(j.axis)
            .iter()
            .map(|(n, v)| (n.to_string(), *v))
            .collect();
        pm.insert(j.name.to_string(), o);
    }
    Ok((element_values(sys, ws), pm))
}

/// The support of the tyre forces last evaluated in `ws` at rest.
fn static_stability<M: Machine<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
) -> Option<StaticStability> {
    let s = sys.support(ws)?;
    let loads: Vec<f64> = ws.evaluations[..sys.wheels.len()]
        .iter()
        .map(|e| e.value.max(0.0))
        .collect();
    let quarter = loads.iter().sum::<f64>() / 4.0;
    Some(StaticStability {
        cop_x: s.cop[0],
        cop_z: s.cop[1],
        stability_margin: s.margin,
        edge: s.edge.map(|i| sys.wheels[i].channel.clone()),
        min_wheel_load_fraction: loads.iter().copied().fold(f64::INFINITY, f64::min) / quarter,
    })
}

/// The channel groups of a run of `sys`, for `summary.json` and the plots.
fn layout<M: Machine<N>, const N: usize>(sys: &System<M, N>, run: &Summary) -> Layout {
    let lift_off = run
        .lift_off
        .iter()
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect();
    layout_with(sys, lift_off)
}

/// The channel groups of `sys`, with these lift-off intervals.
fn layout_with<M: Machine<N>, const N: usize>(
    sys: &System<M, N>,
    lift_off: Vec<(String, Vec<[f64; 2]>)>,
) -> Layout {
    Layout {
        coordinates: M::COORDINATES.iter().map(|s| s.to_string()).collect(),
        coordinate_units: M::COORDINATE_UNITS.iter().map(|s| s.to_string()).collect(),
        tyres: tyre_channels(&sys.wheels),
        elements: element_units(sys),
        element_bodies: element_bodies(sys),
        pins: pin_channels::<M, N>(),
        lift_off,
    }
}

impl<M: Machine<N>, const N: usize> Runner for Entry<M, N> {
    fn info(&self) -> ModelInfo {
        ModelInfo::of::<M, N>()
    }

    fn simulate(
        &self,
        s: &Scenario,
        rows: &mut dyn RowSink,
        progress: &mut dyn FnMut(f64),
        place: RowThread,
    ) -> Result<SimOutput, AppError> {
        let origin = s.path.display().to_string();
        let sys = scenario_system::<M, N>(s)?;
        let settings = Settings {
            start: start::<N>(&s.file.start, &origin)?,
            t_end: s.file.t_end,
            output_rate_hz: s.file.output_rate_hz,
            integrator: s.file.integrator.unwrap_or_default(),
        };
        let sim = simulate_into_with(&sys, &settings, rows, progress, place)
            .map_err(|e| app_err!("{origin}: {e}"))?;
        let summary = SimSummary {
            model: M::NAME.to_string(),
            scenario: origin,
            integrator: settings.integrator.resolved(),
            equilibrium: sim.equilibrium.as_ref().map(|eq| StartEquilibrium {
                q: named(&M::COORDINATES, eq.q.as_slice()),
                iterations: eq.iterations,
                residual: eq.residual,
                wheels_off_ground: sys.wheel_channels(&eq.off_ground),
            }),
            max_axial_pin_moment: sim.max_axial_pin_moment,
            switch_times: sim.switch_times.clone(),
            output_rows: sim.rows,
            layout: layout(&sys, &sim.summary),
            run: sim.summary,
        };
        Ok(SimOutput { summary })
    }

    fn layout(&self, s: &Scenario) -> Result<Layout, AppError> {
        Ok(layout_with(&scenario_system::<M, N>(s)?, Vec::new()))
    }

    fn equilibrium(&self, input: &Input) -> Result<EquilibriumReport, AppError> {
        let sys = system_for::<M, N>(input)?;
        let eq =
            static_equilibrium(&sys, 0.0, SVector::zeros()).map_err(|e| AppError(e.to_string()))?;
        let mut ws = sys.workspace();
        let x = State {
            q: eq.q,
            qd: SVector::zeros(),
        };
        let mode = sys.mode_at(&mut ws, 0.0, &x, true);
        let (elements, pin_reactions) = loads(&sys, &mut ws, &x, &mode)?;
        let stability = static_stability(&sys, &mut ws);
        Ok(EquilibriumReport {
            model: M::NAME.to_string(),
            q: named(&M::COORDINATES, eq.q.as_slice()),
            elements,
            pin_reactions,
            iterations: eq.iterations,
            residual: eq.residual,
            wheels_off_ground: sys.wheel_channels(&eq.off_ground),
            stability,
        })
    }

    fn mass_properties(&self, input: &Input) -> Result<MassPropertiesReport, AppError> {
        let sys = system_for::<M, N>(input)?;
        let m = awp_runtime::mass::in_ground_axes::<M, N>(&sys.params, &SVector::zeros());
        let bodies = M::BODIES
            .iter()
            .zip(&m.bodies)
            .map(|(name, b)| {
                let parts = b
                    .parts
                    .iter()
                    .map(|(n, p)| (n.to_string(), p.into()))
                    .collect();
                let report = BodyMassReport {
                    combined: (&b.combined).into(),
                    parts,
                };
                (name.to_string(), report)
            })
            .collect();
        Ok(MassPropertiesReport {
            model: M::NAME.to_string(),
            bodies,
            machine: (&m.machine).into(),
        })
    }

    fn modes(&self, input: &Input) -> Result<ModesReport, AppError> {
        let sys = system_for::<M, N>(input)?;
        let eq =
            static_equilibrium(&sys, 0.0, SVector::zeros()).map_err(|e| AppError(e.to_string()))?;
        let lin = linearize(&sys, 0.0, &eq.q).map_err(|e| AppError(e.to_string()))?;
        let m = modes(&lin).map_err(AppError)?;
        let undamped = m
            .undamped
            .iter()
            .map(|u| {
                let e = mode_energy(&sys, &lin, &eq.q, &u.shape);
                UndampedReport {
                    frequency_hz: (!u.unstable).then_some(u.frequency_hz),
                    zero_stiffness: u.zero_stiffness,
                    unstable: u.unstable,
                    omega_squared: u.omega_squared,
                    shape: named(&M::COORDINATES, &u.shape),
                    dominant_coordinate: M::COORDINATES[e.dominant_coordinate].to_string(),
                    dominant_body: M::BODIES[e.dominant_body].to_string(),
                    kinetic_energy_share: named(&M::COORDINATES, &e.kinetic_by_coordinate),
                    potential_energy_share: named(&M::COORDINATES, &e.potential_by_coordinate),
                    kinetic_energy_share_by_body: named(M::BODIES, &e.kinetic_by_body),
                }
            })
            .collect();
        let damped = m
            .damped
            .iter()
            .map(|d| DampedReport {
                natural_frequency_hz: d.natural_frequency_hz,
                damped_frequency_hz: d.damped_frequency_hz,
                damping_ratio: d.damping_ratio,
                eigenvalue: [d.real, d.imag],
                shape: M::COORDINATES
                    .iter()
                    .zip(&d.shape)
                    .map(|(n, (re, im))| (n.to_string(), [*re, *im]))
                    .collect(),
            })
            .collect();
        let rows = |a: &nalgebra::DMatrix<f64>| -> Vec<Vec<f64>> {
            a.row_iter().map(|r| r.iter().copied().collect()).collect()
        };
        Ok(ModesReport {
            model: M::NAME.to_string(),
            equilibrium_q: named(&M::COORDINATES, eq.q.as_slice()),
            linearized: LinearizedReport {
                coordinates: M::COORDINATES.iter().map(|c| c.to_string()).collect(),
                mass: rows(&lin.mass),
                damping: rows(&lin.damping),
                stiffness: rows(&lin.stiffness),
            },
            undamped,
            damped,
            stiffness_asymmetry: m.stiffness_asymmetry,
        })
    }

    fn inspect(
        &self,
        input: &Input,
        state: &StateFile,
        origin: &str,
    ) -> Result<InspectReport, AppError> {
        let q = vector::<N>(&state.q, "q", origin)?;
        let qd = match &state.q_dot {
            Some(v) => vector::<N>(v, "q_dot", origin)?,
            None => SVector::zeros(),
        };
        let sys = system_for::<M, N>(input)?;
        let mut ws = sys.workspace();
        let t = state.t;
        let x = State { q, qd };
        let mode = sys.mode_at(&mut ws, t, &x, false);
        let qf = sys
            .generalized_forces(&mut ws, t, &x, &mode)
            .map_err(|e| AppError(e.to_string()))?;
        let elements = element_values(&sys, &ws);
        let m = M::mass_matrix(&sys.params, &q);
        let h = M::bias(&sys.params, &q, &qd);
        let qdd = sys
            .acceleration(&mut ws, t, &x, &mode)
            .map_err(|e| AppError(e.to_string()))?;
        Ok(InspectReport {
            model: M::NAME.to_string(),
            coordinates: M::COORDINATES.iter().map(|c| c.to_string()).collect(),
            t,
            q: q.as_slice().to_vec(),
            q_dot: qd.as_slice().to_vec(),
            mass: (0..N)
                .map(|i| (0..N).map(|j| m[(i, j)]).collect())
                .collect(),
            h: h.as_slice().to_vec(),
            forces: qf.as_slice().to_vec(),
            q_ddot: qdd.as_slice().to_vec(),
            elements,
        })
    }
}

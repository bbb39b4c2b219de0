//! A machine: a model, its parameters, its force elements and the road
//! under its tyres; the equations of motion M(q)·q̈ + h(q, q̇) = Q(t, q, q̇).

use nalgebra::{SMatrix, SVector};

use std::ops::Range;
use std::sync::Arc;

use crate::elements::{tyre_deflection, Element, Evaluation, ForceJacobian, Kinematics, Tyre};
use crate::evaluated::{At, Evaluated, RoadSide};
use crate::machine::{Machine, Wheel};
use crate::road::Road;
use crate::{InvalidParameters, MarkerKinematics, Model, State};

/// Why a system could not be set up.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SetupError {
    /// Non-physical parameter values, each named.
    #[error(transparent)]
    InvalidParameters(#[from] InvalidParameters),
    /// Elements, wheels and road that do not fit the model or each other.
    #[error("{0}")]
    Inconsistent(String),
}

/// A numerically singular mass matrix: a Cholesky pivot² at or below this
/// fraction of the largest diagonal entry (here or in the design pose).
const SINGULAR_PIVOT: f64 = 1e-14;

/// Why the dynamics could not be evaluated or integrated further.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DynamicsError {
    #[error("at t = {t} s the mass matrix is singular or not positive definite (a coordinate moves no mass in this configuration); state {}", state_text(.state))]
    MassMatrixNotPositiveDefinite { t: f64, state: Vec<f64> },
    #[error("at t = {t} s {what} is not finite; state {}", state_text(.state))]
    NonFinite {
        t: f64,
        what: String,
        state: Vec<f64>,
    },
    #[error("at t = {t} s the step size fell to {h:e} s without meeting the tolerances (the solution is diverging or the problem too stiff for this integrator); state {}", state_text(.state))]
    StepSizeUnderflow { t: f64, h: f64, state: Vec<f64> },
    #[error("at t = {t} s `{element}` switched {count} times within {window:e} s (chattering); state {}", state_text(.state))]
    Chattering {
        t: f64,
        element: String,
        count: usize,
        window: f64,
        state: Vec<f64>,
    },
    #[error("at t = {t} s the fixed step of {step:e} s does not resolve the motion: `{element}` switched {count} times at once, the solution having become unstable with this step; use a smaller `step` or an adaptive integrator; state {}", state_text(.state))]
    FixedStepTooLarge {
        t: f64,
        step: f64,
        element: String,
        count: usize,
        state: Vec<f64>,
    },
    #[error("at t = {t} s the fixed step of {step:e} s does not resolve the motion: the state ran away to values that are not finite; use a smaller `step` or an adaptive integrator; state {}", state_text(.state))]
    FixedStepDiverged { t: f64, step: f64, state: Vec<f64> },
    #[error("at t = {t} s the Newton iteration of the implicit integrator failed to converge at every step size down to {h:e} s; state {}", state_text(.state))]
    NewtonFailure { t: f64, h: f64, state: Vec<f64> },
    #[error("{0}")]
    Setup(String),
    #[error("at t = {t} s the output rows could not be written: {message}")]
    Output { t: f64, message: String },
}

fn state_text(s: &[f64]) -> String {
    let n = s.len() / 2;
    let f = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.6e}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!("q = [{}], q̇ = [{}]", f(&s[..n]), f(&s[n..]))
}

/// The stacked state as a plain vector, for error reports.
pub fn state_vec<const N: usize>(x: &State<N>) -> Vec<f64> {
    x.q.iter().chain(x.qd.iter()).copied().collect()
}

/// Scratch space for evaluating a [`System`] without allocating.
#[derive(Clone, Debug)]
pub struct Workspace<const N: usize> {
    pub markers: Vec<MarkerKinematics<N>>,
    pub road: Vec<(f64, f64)>,
    /// Each element's last evaluation.
    pub evaluations: Vec<Evaluation>,
    pub indicators: Vec<f64>,
    /// ∂J/∂q_k of every marker, for the exact Jacobians.
    pub marker_jacobians: Vec<[nalgebra::SMatrix<f64, 3, N>; N]>,
    /// Right-hand-side evaluations so far.
    pub rhs_evaluations: usize,
    /// The support polygon's buffers (see [`System::support`]).
    pub hull: crate::stability::HullScratch,
    /// The end (s) of the stretch between road breakpoints being
    /// integrated: at it the road is evaluated from before (its left
    /// limit), so that a step ending on a kink of the road sees the road
    /// of its own side, as its branches do. Infinite outside a run.
    pub segment_end: f64,
    /// The start (s) of that stretch: at it the road is evaluated from
    /// after (its right limit), the road distance of a breakpoint's time
    /// rounding to either side of it. −∞ outside a run.
    pub segment_start: f64,
    /// The point the markers, road inputs and evaluations belong to.
    evaluated: Evaluated<N>,
    /// The markers and road inputs of an indicator probe elsewhere than
    /// at that point (inside a step), so that a probe leaves the
    /// evaluation there (a step's end, whose row follows) as it was.
    probe_markers: Vec<MarkerKinematics<N>>,
    probe_road: Vec<(f64, f64)>,
}

/// A time this close (s) to [`Workspace::segment_end`] or
/// [`Workspace::segment_start`] is at it.
const SEGMENT_END_TOL: f64 = 1e-12;

/// A machine ready to simulate.
pub struct System<M: Model<N>, const N: usize> {
    pub params: M::Params,
    /// The machine's wheels; wheel i runs on road input i.
    pub wheels: Vec<Wheel>,
    /// Every force element: one tyre per wheel first, in the order of the
    /// wheels, then the machine's other elements.
    pub elements: Vec<Element<N>>,
    pub road: Road,
    /// Where each element's indicators are in the indicator vector (and
    /// its branches in a mode).
    spans: Vec<Range<usize>>,
    owners: Vec<(usize, usize)>,
    n_indicators: usize,
    /// Largest diagonal entry of M in the design pose q = 0.
    mass_scale: f64,
}

impl<M: Model<N>, const N: usize> Clone for System<M, N> {
    fn clone(&self) -> Self {
        System {
            params: self.params.clone(),
            wheels: self.wheels.clone(),
            elements: self.elements.clone(),
            road: self.road.clone(),
            spans: self.spans.clone(),
            owners: self.owners.clone(),
            n_indicators: self.n_indicators,
            mass_scale: self.mass_scale,
        }
    }
}

impl<M: Machine<N>, const N: usize> System<M, N> {
    /// The machine `M` with parameters `params` on flat ground: the
    /// parameters validated (once, here), then its wheels and elements.
    pub fn for_machine(params: M::Params) -> Result<Self, SetupError> {
        M::validate(&params)?;
        let wheels = M::wheels(&params)?;
        let elements = M::elements(&params)?;
        let road = Road::flat(wheels.len());
        Self::assemble(params, wheels, elements, road)
    }
}

impl<M: Model<N>, const N: usize> System<M, N> {
    /// Checks the parameters and that every wheel and element refers to
    /// existing markers and coordinates, and that the road has one input
    /// per wheel. `elements` are the elements other than the tyres.
    pub fn new(
        params: M::Params,
        wheels: Vec<Wheel>,
        elements: Vec<Element<N>>,
        road: Road,
    ) -> Result<Self, SetupError> {
        M::validate(&params)?;
        Self::assemble(params, wheels, elements, road)
    }

    /// The same system on another road (one input per wheel).
    pub fn with_road(mut self, road: Road) -> Result<Self, SetupError> {
        check_road(self.wheels.len(), &road)?;
        self.road = road;
        Ok(self)
    }

    fn assemble(
        params: M::Params,
        wheels: Vec<Wheel>,
        others: Vec<Element<N>>,
        road: Road,
    ) -> Result<Self, SetupError> {
        check_road(wheels.len(), &road)?;
        let mut elements = tyres(&wheels);
        elements.extend(others);
        let layout = IndicatorLayout::of(&elements);
        check_references::<M, N>(&elements)?;
        let mass_scale = M::mass_matrix(&params, &SVector::zeros()).diagonal().max();
        Ok(System {
            mass_scale,
            params,
            wheels,
            elements,
            road,
            spans: layout.spans,
            owners: layout.owners,
            n_indicators: layout.count,
        })
    }

    /// A workspace sized for this system.
    pub fn workspace(&self) -> Workspace<N> {
        let zero = MarkerKinematics {
            position: nalgebra::Vector3::zeros(),
            velocity: nalgebra::Vector3::zeros(),
            jacobian: nalgebra::SMatrix::zeros(),
        };
        Workspace {
            markers: vec![zero; M::MARKERS.len()],
            road: vec![(0.0, 0.0); self.road.wheels.len()],
            evaluations: vec![Evaluation::ZERO; self.elements.len()],
            indicators: vec![0.0; self.n_indicators],
            marker_jacobians: vec![[nalgebra::SMatrix::zeros(); N]; M::MARKERS.len()],
            rhs_evaluations: 0,
            hull: Default::default(),
            segment_end: f64::INFINITY,
            segment_start: f64::NEG_INFINITY,
            evaluated: Evaluated::default(),
            probe_markers: vec![zero; M::MARKERS.len()],
            probe_road: vec![(0.0, 0.0); self.road.wheels.len()],
        }
    }

    /// Number of indicators of all elements.
    pub fn n_indicators(&self) -> usize {
        self.n_indicators
    }

    /// Whether some force element reads the time itself (a prescribed
    /// force), beside the road: then a machine at rest on a level road
    /// need not stay at rest.
    pub fn depends_on_time(&self) -> bool {
        self.elements.iter().any(|e| e.depends_on_time())
    }

    /// The slice of `mode` that belongs to element `e`.
    pub fn element_mode<'a>(&self, e: usize, mode: &'a [bool]) -> &'a [bool] {
        &mode[self.spans[e].clone()]
    }

    /// The element and its local indicator index that indicator `i`
    /// belongs to.
    pub fn indicator_owner(&self, i: usize) -> (usize, usize) {
        self.owners[i]
    }

    /// The markers' kinematics (all of them, in one generated pass: cheaper
    /// than the used ones one by one) and the road inputs at (t, x).
    /// (Nothing to do if they are those already: a step's end, where its
    /// last stage left them, probed for switches.)
    fn update_kinematics(&self, ws: &mut Workspace<N>, t: f64, x: &State<N>) {
        let at = Self::point(ws, t, x);
        if !ws.evaluated.kinematics_hold(&at) {
            self.move_kinematics(ws, at);
        }
    }

    /// The markers and road inputs at the point `at`, into the workspace's
    /// own (and recorded as its point).
    fn move_kinematics(&self, ws: &mut Workspace<N>, at: At<N>) {
        M::markers(&self.params, &at.x.q, &at.x.qd, &mut ws.markers);
        self.road_at(&at, &mut ws.road);
        ws.evaluated.kinematics_at(at);
    }

    /// Every wheel's road height and rate at t into `ws.road`, from before
    /// t at the end of the stretch being integrated and from after it at
    /// its start; the markers already those at (t, x).
    fn road_inputs(&self, ws: &mut Workspace<N>, t: f64, x: &State<N>) {
        let at = Self::point(ws, t, x);
        self.road_at(&at, &mut ws.road);
        ws.evaluated.kinematics_at(at);
    }

    /// Every wheel's road height and rate at the point `at` into `road`,
    /// from the side of t that `at` says.
    fn road_at(&self, at: &At<N>, road: &mut [(f64, f64)]) {
        let t = at.t;
        for (w, slot) in self.road.wheels.iter().zip(road.iter_mut()) {
            *slot = match at.side {
                RoadSide::At => w.eval(t),
                RoadSide::Before => w.eval_before(t),
                RoadSide::After => w.eval_after(t),
            };
        }
    }

    /// (t, x) as a point of evaluation in `ws`.
    fn point(ws: &Workspace<N>, t: f64, x: &State<N>) -> At<N> {
        At {
            t,
            x: *x,
            side: if t >= ws.segment_end - SEGMENT_END_TOL {
                RoadSide::Before
            } else if t <= ws.segment_start + SEGMENT_END_TOL {
                RoadSide::After
            } else {
                RoadSide::At
            },
        }
    }

    /// All indicators at (t, x), into `ws.indicators`.
    ///
    /// At the point the workspace was last evaluated at (a step's end,
    /// by its last stage) they come from its markers and road inputs.
    /// Elsewhere, while the workspace keeps an acceleration, from markers
    /// and road inputs of their own, which leave that evaluation in place;
    /// otherwise the workspace's markers and road inputs move to (t, x),
    /// for an evaluation there to find (a static equilibrium's iteration).
    pub fn indicators(&self, ws: &mut Workspace<N>, t: f64, x: &State<N>) {
        let at = Self::point(ws, t, x);
        let mut out = std::mem::take(&mut ws.indicators);
        let k = if ws.evaluated.kinematics_hold(&at) {
            kinematics(t, x, &ws.markers, &ws.road)
        } else if ws.evaluated.keeps_acceleration() {
            M::markers(&self.params, &x.q, &x.qd, &mut ws.probe_markers);
            self.road_at(&at, &mut ws.probe_road);
            kinematics(t, x, &ws.probe_markers, &ws.probe_road)
        } else {
            self.move_kinematics(ws, at);
            kinematics(t, x, &ws.markers, &ws.road)
        };
        for (e, span) in self.elements.iter().zip(&self.spans) {
            e.indicators(&k, &mut out[span.clone()]);
        }
        ws.indicators = out;
    }

    /// The branches of every law at (t, x): indicator > 0 (or ≥ 0 with
    /// `inclusive`, the compression side at a switching point).
    pub fn mode_at(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        inclusive: bool,
    ) -> Vec<bool> {
        self.indicators(ws, t, x);
        ws.indicators
            .iter()
            .map(|&v| if inclusive { v >= 0.0 } else { v > 0.0 })
            .collect()
    }

    /// Generalised forces Q with the branches `mode`; each element's
    /// evaluation is left in `ws.evaluations`.
    pub fn generalized_forces(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<SVector<f64, N>, DynamicsError> {
        self.update_kinematics(ws, t, x);
        self.forces(ws, t, x, mode)
    }

    /// Q from the marker kinematics and road inputs already in `ws`.
    fn forces(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<SVector<f64, N>, DynamicsError> {
        ws.evaluated.forces_changed();
        let mut qf = SVector::<f64, N>::zeros();
        let k = kinematics(t, x, &ws.markers, &ws.road);
        for (i, (e, span)) in self.elements.iter().zip(&self.spans).enumerate() {
            let slot = &mut ws.evaluations[i];
            e.apply_into(&k, &mode[span.clone()], &mut qf, slot);
            if !slot.value.is_finite() {
                return Err(DynamicsError::NonFinite {
                    t,
                    what: format!("the output of element `{}`", e.channel()),
                    state: state_vec(x),
                });
            }
        }
        Ok(qf)
    }

    /// q̈ from M(q)·q̈ = Q − h by Cholesky ([`crate::cholesky`]). M, h and the markers come from
    /// the model's fused `dynamics` function.
    pub fn acceleration(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<SVector<f64, N>, DynamicsError> {
        let at = Self::point(ws, t, x);
        if let Some(qdd) = ws.evaluated.acceleration(&at, mode) {
            return Ok(qdd);
        }
        ws.rhs_evaluations += 1;
        // M and h used where they were returned: moved into locals of
        // their own they would be copied (200 bytes of M).
        let mh = M::dynamics(&self.params, &x.q, &x.qd, &mut ws.markers);
        let m = &mh.0;
        self.road_inputs(ws, t, x);
        let qf = self.forces(ws, t, x, mode)?;
        let npd = || DynamicsError::MassMatrixNotPositiveDefinite {
            t,
            state: state_vec(x),
        };
        let (a, smallest_pivot) = crate::cholesky::solve(m, &(qf - mh.1)).ok_or_else(npd)?;
        // Numerically singular: a Cholesky pivot² ≤ SINGULAR_PIVOT of the largest
        // diagonal entry here or in the design pose — a configuration
        // where a coordinate moves (almost) no mass.
        let scale = m.diagonal().max().max(self.mass_scale);
        if smallest_pivot <= SINGULAR_PIVOT * scale {
            return Err(npd());
        }
        if !a.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite {
                t,
                what: "the acceleration".into(),
                state: state_vec(x),
            });
        }
        ws.evaluated.acceleration_at(at, mode, a);
        Ok(a)
    }

    /// ∂Q/∂q and ∂Q/∂q̇ at (t, x) with the branches `mode`: every
    /// element's analytic derivatives (of its branch), through the
    /// markers' generated ∂J/∂q.
    pub fn force_jacobians(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
        self.update_kinematics(ws, t, x);
        M::marker_jacobian_derivatives(&self.params, &x.q, &mut ws.marker_jacobians);
        let mut out = ForceJacobian {
            dq: SMatrix::zeros(),
            dqd: SMatrix::zeros(),
            marker_jacobians: &ws.marker_jacobians,
        };
        let k = kinematics(t, x, &ws.markers, &ws.road);
        for (e, span) in self.elements.iter().zip(&self.spans) {
            e.jacobian(&k, &mode[span.clone()], &mut out);
        }
        (out.dq, out.dqd)
    }

    /// The exact Jacobians ∂q̈/∂q and ∂q̈/∂q̇ at (t, x) with the branches
    /// `mode`, from q̈ = M⁻¹·(Q − h):
    /// ∂q̈/∂q = M⁻¹·(∂Q/∂q − ∂h/∂q − Σ_k ∂M/∂q_k·q̈ ⊗ e_k),
    /// ∂q̈/∂q̇ = M⁻¹·(∂Q/∂q̇ − ∂h/∂q̇).
    pub fn acceleration_jacobians(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<(SMatrix<f64, N, N>, SMatrix<f64, N, N>), DynamicsError> {
        let qdd = self.acceleration(ws, t, x, mode)?;
        let (k, c) = self.stiffness_and_damping(ws, t, x, &qdd, mode);
        let m = M::mass_matrix(&self.params, &x.q);
        let npd = || DynamicsError::MassMatrixNotPositiveDefinite {
            t,
            state: state_vec(x),
        };
        let f = crate::cholesky::factor(&m).ok_or_else(npd)?;
        let dq = -f.solve_columns(&k);
        let dqd = -f.solve_columns(&c);
        Ok((dq, dqd))
    }

    /// The stiffness and damping of the equations of motion at (t, x) with
    /// the branches `mode`, for accelerations `qdd`:
    /// K = ∂(M·q̈ + h − Q)/∂q and C = ∂(h − Q)/∂q̇, exact. At a static
    /// equilibrium (q̇ = 0, q̈ = 0) these are the linearised [K] and [C] of
    /// [M]{ẍ} + [C]{ẋ} + [K]{x} = {F}.
    pub fn stiffness_and_damping(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        qdd: &SVector<f64, N>,
        mode: &[bool],
    ) -> (SMatrix<f64, N, N>, SMatrix<f64, N, N>) {
        let (dq_force, dqd_force) = self.force_jacobians(ws, t, x, mode);
        let d = M::equation_jacobians(&self.params, &x.q, &x.qd);
        (
            d.mass_times(qdd) + d.bias_q - dq_force,
            d.bias_qd - dqd_force,
        )
    }

    /// ẋ = (q̇, q̈).
    #[inline]
    pub fn derivative(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<State<N>, DynamicsError> {
        Ok(State {
            q: x.qd,
            qd: self.acceleration(ws, t, x, mode)?,
        })
    }

    /// The tyre channels of the wheels with indices `wheels`.
    pub fn wheel_channels(&self, wheels: &[usize]) -> Vec<String> {
        wheels
            .iter()
            .map(|&w| self.wheels[w].channel.clone())
            .collect()
    }

    /// The tyres, one per wheel in the order of the wheels (the first
    /// elements).
    pub fn tyres(&self) -> &[Element<N>] {
        &self.elements[..self.wheels.len()]
    }

    /// The machine's elements other than the tyres.
    pub fn other_elements(&self) -> &[Element<N>] {
        &self.elements[self.wheels.len()..]
    }

    /// Each wheel's tyre deflection δ = h + R₀ − y_w (m) at (t, x) into
    /// `out`, from the marker kinematics and road inputs there (those `ws`
    /// holds after an evaluation at (t, x), or evaluated now).
    pub fn tyre_deflections(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        out: &mut Vec<f64>,
    ) {
        self.update_kinematics(ws, t, x);
        let k = kinematics(t, x, &ws.markers, &ws.road);
        out.clear();
        let deflections = self.wheels.iter().enumerate();
        out.extend(deflections.map(|(i, w)| tyre_deflection(&w.tyre, w.marker, i, &k).0));
    }

    /// The centre of pressure of the tyre forces last evaluated in `ws`
    /// and its margin to the support polygon of the wheels' contact
    /// points (see [`crate::stability`]); `None` while no tyre carries
    /// load.
    pub fn support(&self, ws: &mut Workspace<N>) -> Option<crate::stability::Support> {
        let Workspace {
            markers,
            evaluations,
            hull,
            ..
        } = ws;
        hull.points.clear();
        hull.points.extend(self.wheels.iter().map(|w| {
            let p = markers[w.marker].position;
            [p.x, p.z]
        }));
        hull.forces.clear();
        hull.forces
            .extend(evaluations[..self.wheels.len()].iter().map(|e| e.value));
        crate::stability::support_of(hull)
    }

    /// The output channels of the elements, in order.
    pub fn element_channels(&self) -> Vec<String> {
        self.elements
            .iter()
            .map(|e| e.channel().to_string())
            .collect()
    }
}

/// What the elements see at (t, x): the markers' kinematics and the road
/// inputs of a workspace, taken by field so that the rest of the
/// workspace stays free to write.
fn kinematics<'a, const N: usize>(
    t: f64,
    x: &'a State<N>,
    markers: &'a [MarkerKinematics<N>],
    road: &'a [(f64, f64)],
) -> Kinematics<'a, N> {
    Kinematics {
        t,
        q: &x.q,
        qd: &x.qd,
        markers,
        road,
    }
}

/// The tyre of each wheel, wheel i on road input i.
fn tyres<const N: usize>(wheels: &[Wheel]) -> Vec<Element<N>> {
    wheels
        .iter()
        .enumerate()
        .map(|(i, w)| {
            Arc::new(Tyre {
                channel: w.channel.clone(),
                marker: w.marker,
                wheel: i,
                law: w.tyre,
            }) as Element<N>
        })
        .collect()
}

fn check_road(n_wheels: usize, road: &Road) -> Result<(), SetupError> {
    if road.wheels.len() != n_wheels {
        return Err(SetupError::Inconsistent(format!(
            "the road has {} wheel inputs, but the machine has {n_wheels} wheels",
            road.wheels.len()
        )));
    }
    Ok(())
}

/// An error for a marker or coordinate an element refers to that the
/// model does not have.
fn check_references<M: Model<N>, const N: usize>(
    elements: &[Element<N>],
) -> Result<(), SetupError> {
    for e in elements {
        for m in e.markers() {
            if m >= M::MARKERS.len() {
                return Err(SetupError::Inconsistent(format!(
                    "element `{}` refers to marker {m}, but `{}` has {} markers",
                    e.channel(),
                    M::NAME,
                    M::MARKERS.len()
                )));
            }
        }
        if let Some(c) = e.coordinate().filter(|&c| c >= N) {
            return Err(SetupError::Inconsistent(format!(
                "element `{}` acts on coordinate {c}, but `{}` has {N}",
                e.channel(),
                M::NAME
            )));
        }
    }
    Ok(())
}

/// Where each element's indicators sit in the system's indicator vector.
struct IndicatorLayout {
    /// Each element's indicators.
    spans: Vec<Range<usize>>,
    /// For each indicator, its element and its index within the element.
    owners: Vec<(usize, usize)>,
    count: usize,
}

impl IndicatorLayout {
    fn of<const N: usize>(elements: &[Element<N>]) -> IndicatorLayout {
        let mut layout = IndicatorLayout {
            spans: Vec::with_capacity(elements.len()),
            owners: Vec::new(),
            count: 0,
        };
        for (i, e) in elements.iter().enumerate() {
            let n = e.n_indicators();
            layout.spans.push(layout.count..layout.count + n);
            layout.owners.extend((0..n).map(|k| (i, k)));
            layout.count += n;
        }
        layout
    }
}

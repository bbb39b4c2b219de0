//! A machine: a model, its parameters, its force elements and the road
//! under its tyres; the equations of motion M(q)·q̈ + h(q, q̇) = Q(t, q, q̇).

use nalgebra::SVector;

use crate::elements::{Element, Evaluation, Kinematics};
use crate::road::Road;
use crate::{InvalidParameters, MarkerKinematics, Model, State};

/// A model together with the force elements that act on it: what a model
/// file adds to its `model!` to make it a machine the runtime can drive.
pub trait Machine<const N: usize>: Model<N> {
    /// The force elements for a parameter set, in output-channel order.
    fn elements(p: &Self::Params) -> Result<Vec<Element>, InvalidParameters>;
}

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
    #[error("at t = {t} s the Newton iteration of the implicit integrator failed to converge at every step size down to {h:e} s; state {}", state_text(.state))]
    NewtonFailure { t: f64, h: f64, state: Vec<f64> },
    #[error("{0}")]
    Setup(String),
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
    /// Right-hand-side evaluations so far.
    pub rhs_evaluations: usize,
    /// Storage of the pin-reaction recursion.
    pub pins: crate::pins::PinScratch<N>,
}

/// A machine ready to simulate.
pub struct System<M: Model<N>, const N: usize> {
    pub params: M::Params,
    pub elements: Vec<Element>,
    pub road: Road,
    used_markers: Vec<usize>,
    /// Offset of each element's indicators in the indicator vector.
    offsets: Vec<usize>,
    owners: Vec<(usize, usize)>,
    n_indicators: usize,
    /// Largest diagonal entry of M in the design pose q = 0.
    mass_scale: f64,
}

impl<M: Model<N>, const N: usize> Clone for System<M, N> {
    fn clone(&self) -> Self {
        System {
            params: self.params.clone(),
            elements: self.elements.clone(),
            road: self.road.clone(),
            used_markers: self.used_markers.clone(),
            offsets: self.offsets.clone(),
            owners: self.owners.clone(),
            n_indicators: self.n_indicators,
            mass_scale: self.mass_scale,
        }
    }
}

impl<M: Model<N>, const N: usize> System<M, N> {
    /// Checks the parameters and that every element refers to existing
    /// markers, coordinates and road inputs.
    pub fn new(
        params: M::Params,
        elements: Vec<Element>,
        road: Road,
    ) -> Result<Self, DynamicsError> {
        M::validate(&params).map_err(|e| DynamicsError::Setup(e.to_string()))?;
        let mut used = Vec::new();
        let mut offsets = Vec::new();
        let mut owners = Vec::new();
        let mut n_ind = 0;
        for e in &elements {
            for m in e.markers() {
                if m >= M::MARKERS.len() {
                    return Err(DynamicsError::Setup(format!(
                        "element `{}` refers to marker {m}, but `{}` has {} markers",
                        e.channel(),
                        M::NAME,
                        M::MARKERS.len()
                    )));
                }
                if !used.contains(&m) {
                    used.push(m);
                }
            }
            if let Some(c) = e.coordinate() {
                if c >= N {
                    return Err(DynamicsError::Setup(format!(
                        "element `{}` acts on coordinate {c}, but `{}` has {N}",
                        e.channel(),
                        M::NAME
                    )));
                }
            }
            if let Element::Tyre(t) = e {
                if t.wheel >= road.wheels.len() {
                    return Err(DynamicsError::Setup(format!(
                        "tyre `{}` runs on road input {}, but the road has {} wheel inputs",
                        t.channel,
                        t.wheel,
                        road.wheels.len()
                    )));
                }
            }
            offsets.push(n_ind);
            for k in 0..e.n_indicators() {
                owners.push((offsets.len() - 1, k));
            }
            n_ind += e.n_indicators();
        }
        let mass_scale = M::mass_matrix(&params, &SVector::zeros()).diagonal().max();
        Ok(System {
            mass_scale,
            params,
            elements,
            road,
            used_markers: used,
            offsets,
            owners,
            n_indicators: n_ind,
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
            evaluations: vec![
                Evaluation {
                    value: 0.0,
                    loads: [None, None]
                };
                self.elements.len()
            ],
            indicators: vec![0.0; self.n_indicators],
            rhs_evaluations: 0,
            pins: Default::default(),
        }
    }

    /// Number of indicators of all elements.
    pub fn n_indicators(&self) -> usize {
        self.n_indicators
    }

    /// The slice of `mode` that belongs to element `e`.
    pub fn element_mode<'a>(&self, e: usize, mode: &'a [bool]) -> &'a [bool] {
        let o = self.offsets[e];
        &mode[o..o + self.elements[e].n_indicators()]
    }

    /// The element and its local indicator index that indicator `i`
    /// belongs to.
    pub fn indicator_owner(&self, i: usize) -> (usize, usize) {
        self.owners[i]
    }

    fn update_kinematics(&self, ws: &mut Workspace<N>, t: f64, x: &State<N>) {
        for &m in &self.used_markers {
            ws.markers[m] = M::marker(&self.params, m, &x.q, &x.qd);
        }
        for (w, slot) in self.road.wheels.iter().zip(ws.road.iter_mut()) {
            *slot = w.eval(t);
        }
    }

    /// All indicators at (t, x), into `ws.indicators`.
    pub fn indicators(&self, ws: &mut Workspace<N>, t: f64, x: &State<N>) {
        self.update_kinematics(ws, t, x);
        let mut out = std::mem::take(&mut ws.indicators);
        let k = Kinematics {
            t,
            q: &x.q,
            qd: &x.qd,
            markers: &ws.markers,
            road: &ws.road,
        };
        for (e, &o) in self.elements.iter().zip(&self.offsets) {
            e.indicators(&k, &mut out[o..o + e.n_indicators()]);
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
        let mut qf = SVector::<f64, N>::zeros();
        let k = Kinematics {
            t,
            q: &x.q,
            qd: &x.qd,
            markers: &ws.markers,
            road: &ws.road,
        };
        for (i, (e, &o)) in self.elements.iter().zip(&self.offsets).enumerate() {
            let ev = e.apply(&k, &mode[o..o + e.n_indicators()], &mut qf);
            if !ev.value.is_finite() {
                return Err(DynamicsError::NonFinite {
                    t,
                    what: format!("the output of element `{}`", e.channel()),
                    state: state_vec(x),
                });
            }
            ws.evaluations[i] = ev;
        }
        Ok(qf)
    }

    /// q̈ from M(q)·q̈ = Q − h by Cholesky. M, h and the markers come from
    /// the model's fused `dynamics` function.
    pub fn acceleration(
        &self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<SVector<f64, N>, DynamicsError> {
        ws.rhs_evaluations += 1;
        let (m, h) = M::dynamics(&self.params, &x.q, &x.qd, &mut ws.markers);
        for (w, slot) in self.road.wheels.iter().zip(ws.road.iter_mut()) {
            *slot = w.eval(t);
        }
        let qf = self.forces(ws, t, x, mode)?;
        let npd = || DynamicsError::MassMatrixNotPositiveDefinite {
            t,
            state: state_vec(x),
        };
        let chol = m.cholesky().ok_or_else(npd)?;
        // Numerically singular: a Cholesky pivot ~1e-14 of the largest
        // diagonal entry here or in the design pose — a configuration
        // where a coordinate moves (almost) no mass.
        let scale = m.diagonal().max().max(self.mass_scale);
        if chol
            .l_dirty()
            .diagonal()
            .iter()
            .any(|&v| v * v <= 1e-14 * scale)
        {
            return Err(npd());
        }
        let a = chol.solve(&(qf - h));
        if !a.iter().all(|v| v.is_finite()) {
            return Err(DynamicsError::NonFinite {
                t,
                what: "the acceleration".into(),
                state: state_vec(x),
            });
        }
        Ok(a)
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

    /// The output channels of the elements, in order.
    pub fn element_channels(&self) -> Vec<String> {
        self.elements
            .iter()
            .map(|e| e.channel().to_string())
            .collect()
    }
}

//! Static equilibrium (SPEC §5): q* with Q(q*, 0) = h(q*, 0) on the road at
//! the start time, by Newton's method with a backtracking line search.
//!
//! The force laws' branches are taken on the compression side at a
//! switching point (indicator ≥ 0): at q = 0 every tyre deflection is
//! exactly 0, and a Newton step there needs the loaded tyre's stiffness.
//! Within free play a joint has no stiffness of its own; the Jacobian
//! stays regular as long as something else (the tyres) holds the body,
//! and a least-squares step is taken where it does not.

use nalgebra::{DMatrix, DVector, SVector};

use crate::differences::coordinate_step;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

/// A converged static equilibrium.
#[derive(Clone, Debug, PartialEq)]
pub struct Equilibrium<const N: usize> {
    pub q: SVector<f64, N>,
    /// Newton iterations taken.
    pub iterations: usize,
    /// max |Q − h| at q* (N or N·m).
    pub residual: f64,
}

/// Why no equilibrium was found.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    #[error("no static equilibrium found: after {iterations} Newton iterations the force residual is still {residual:.3e} (at q = {q:?}); the machine may have no equilibrium on this road (e.g. a wheel that cannot reach the ground)")]
    NotConverged {
        iterations: usize,
        residual: f64,
        q: Vec<f64>,
    },
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

fn residual<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    q: &SVector<f64, N>,
    mode: Option<&[bool]>,
) -> Result<SVector<f64, N>, DynamicsError> {
    let x = State {
        q: *q,
        qd: SVector::zeros(),
    };
    let own;
    let mode = match mode {
        Some(m) => m,
        None => {
            own = sys.mode_at(ws, t, &x, true);
            &own
        }
    };
    let qf = sys.generalized_forces(ws, t, &x, mode)?;
    Ok(qf - M::bias(&sys.params, q, &SVector::zeros()))
}

/// Converged when max |Q − h| is at most this fraction of the gravity
/// terms at the start (or of 1 N).
const RESIDUAL_TOL: f64 = 1e-10;
/// Newton iterations at most.
const MAX_ITERATIONS: usize = 100;
/// Singular values below this fraction of the largest are dropped from a
/// least-squares Newton step.
const SVD_CUTOFF: f64 = 1e-12;
/// Armijo's sufficient decrease: the residual must fall by this fraction
/// of the step taken.
const SUFFICIENT_DECREASE: f64 = 1e-4;
/// The line search halves the step down to this fraction, then takes it.
const MIN_STEP_FRACTION: f64 = 1e-6;
/// The line search's factor on the step.
const BACKTRACK: f64 = 0.5;
/// A step below this fraction of max(1, |q|) without convergence: stuck.
const STAGNATION: f64 = 1e-15;

/// Newton's method from `q0` at time `t` (road heights at that time).
pub fn static_equilibrium<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q0: SVector<f64, N>,
) -> Result<Equilibrium<N>, EquilibriumError> {
    let mut ws = sys.workspace();
    let mut q = q0;
    // Scale of the residual: the gravity terms at the start.
    let scale = M::bias(&sys.params, &q0, &SVector::zeros())
        .abs()
        .max()
        .max(1.0);
    let tol = RESIDUAL_TOL * scale;
    let mut r = residual(sys, &mut ws, t, &q, None)?;
    for it in 0..MAX_ITERATIONS {
        let norm = r.abs().max();
        if norm <= tol {
            return Ok(Equilibrium {
                q,
                iterations: it,
                residual: norm,
            });
        }
        let step = newton_step(sys, &mut ws, t, &q, &r)?;
        let alpha;
        (q, r, alpha) = line_search(sys, &mut ws, t, &q, &step, norm)?;
        if step.abs().max() * alpha < STAGNATION * (1.0 + q.abs().max()) && r.abs().max() > tol {
            return Err(not_converged(it + 1, &r, &q));
        }
    }
    Err(not_converged(MAX_ITERATIONS, &r, &q))
}

fn not_converged<const N: usize>(
    iterations: usize,
    r: &SVector<f64, N>,
    q: &SVector<f64, N>,
) -> EquilibriumError {
    EquilibriumError::NotConverged {
        iterations,
        residual: r.abs().max(),
        q: q.iter().copied().collect(),
    }
}

/// The Newton step −J⁻¹·r, J by central differences with the branches
/// frozen at q; a least-squares step where J is singular.
fn newton_step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    q: &SVector<f64, N>,
    r: &SVector<f64, N>,
) -> Result<SVector<f64, N>, EquilibriumError> {
    let x = State {
        q: *q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(ws, t, &x, true);
    let mut jac = DMatrix::zeros(N, N);
    for j in 0..N {
        let e = coordinate_step(q[j]);
        let mut qp = *q;
        let mut qm = *q;
        qp[j] += e;
        qm[j] -= e;
        let rp = residual(sys, ws, t, &qp, Some(&mode))?;
        let rm = residual(sys, ws, t, &qm, Some(&mode))?;
        for i in 0..N {
            jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * e);
        }
    }
    let rhs = DVector::from_iterator(N, r.iter().map(|v| -v));
    let step = match jac.clone().lu().solve(&rhs) {
        Some(s) if s.iter().all(|v| v.is_finite()) => s,
        _ => jac
            .svd(true, true)
            .solve(&rhs, SVD_CUTOFF)
            .map_err(|e| DynamicsError::Setup(format!("equilibrium: {e}")))?,
    };
    Ok(SVector::<f64, N>::from_iterator(step.iter().copied()))
}

/// Backtracking along `step` from `q` until the residual's size falls
/// enough below `norm`: the new q, its residual and the fraction taken.
fn line_search<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    q: &SVector<f64, N>,
    step: &SVector<f64, N>,
    norm: f64,
) -> Result<(SVector<f64, N>, SVector<f64, N>, f64), EquilibriumError> {
    let mut alpha = 1.0;
    loop {
        let trial = q + step * alpha;
        let rt = residual(sys, ws, t, &trial, None)?;
        if rt.abs().max() < (1.0 - SUFFICIENT_DECREASE * alpha) * norm || alpha < MIN_STEP_FRACTION
        {
            return Ok((trial, rt, alpha));
        }
        alpha *= BACKTRACK;
    }
}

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
    let tol = 1e-10 * scale;
    let mut r = residual(sys, &mut ws, t, &q, None)?;
    for it in 0..100 {
        let norm = r.abs().max();
        if norm <= tol {
            return Ok(Equilibrium {
                q,
                iterations: it,
                residual: norm,
            });
        }
        // Jacobian by central differences with the branches frozen at q.
        let x = State {
            q,
            qd: SVector::zeros(),
        };
        let mode = sys.mode_at(&mut ws, t, &x, true);
        let mut jac = DMatrix::zeros(N, N);
        for j in 0..N {
            let e = 1e-6 * q[j].abs().max(1e-2);
            let mut qp = q;
            let mut qm = q;
            qp[j] += e;
            qm[j] -= e;
            let rp = residual(sys, &mut ws, t, &qp, Some(&mode))?;
            let rm = residual(sys, &mut ws, t, &qm, Some(&mode))?;
            for i in 0..N {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * e);
            }
        }
        let rhs = DVector::from_iterator(N, r.iter().map(|v| -v));
        let step = match jac.clone().lu().solve(&rhs) {
            Some(s) if s.iter().all(|v| v.is_finite()) => s,
            _ => jac
                .svd(true, true)
                .solve(&rhs, 1e-12)
                .map_err(|e| DynamicsError::Setup(format!("equilibrium: {e}")))?,
        };
        let step = SVector::<f64, N>::from_iterator(step.iter().copied());
        // Backtracking line search on the residual's size.
        let mut alpha = 1.0;
        loop {
            let trial = q + step * alpha;
            let rt = residual(sys, &mut ws, t, &trial, None)?;
            if rt.abs().max() < (1.0 - 1e-4 * alpha) * norm || alpha < 1e-6 {
                q = trial;
                r = rt;
                break;
            }
            alpha *= 0.5;
        }
        if step.abs().max() * alpha < 1e-15 * (1.0 + q.abs().max()) && r.abs().max() > tol {
            return Err(EquilibriumError::NotConverged {
                iterations: it + 1,
                residual: r.abs().max(),
                q: q.iter().copied().collect(),
            });
        }
    }
    Err(EquilibriumError::NotConverged {
        iterations: 100,
        residual: r.abs().max(),
        q: q.iter().copied().collect(),
    })
}

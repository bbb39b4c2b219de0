//! An L-stable, stiffly accurate singly diagonally implicit Runge–Kutta
//! method of order 4 with an embedded order-3 estimate (Hairer & Wanner,
//! Solving ODEs II, Table IV.6.5, "SDIRK4"), for stiff settings such as very
//! stiff stops or cylinders. Each stage is solved by a simplified Newton
//! iteration with one exact Jacobian (the generated derivatives) and one LU decomposition
//! per step; the error estimate is filtered through (I − hγJ)⁻¹ as
//! Hairer & Wanner recommend for stiff problems.

use nalgebra::linalg::LU;
use nalgebra::{DMatrix, DVector, Dyn};

use super::control;
use super::dense::Dense;
use super::stepper::{Attempt, Point, StepResult, Stepper, Tolerances};
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

/// The method's order (of the solution; the embedded estimate is of order
/// 3).
pub const ORDER: f64 = 4.0;
/// The Jacobian is kept while the controller changes the step by a factor
/// within this range; outside it, it is evaluated afresh.
pub const JACOBIAN_KEPT_WITHIN: std::ops::RangeInclusive<f64> = 0.5..=1.5;
/// Newton iterations per stage before the step counts as failed.
const NEWTON_ITERATIONS: usize = 10;
/// A stage's Newton iteration has converged when its correction is below
/// this, in the scaled RMS norm of the tolerances.
const NEWTON_CONVERGED: f64 = 1e-3;
/// It diverges when a correction grows by more than this factor.
const NEWTON_DIVERGING: f64 = 2.0;

/// The diagonal coefficient γ of the tableau.
pub const GAMMA: f64 = 0.25;
pub const C: [f64; 5] = [0.25, 0.75, 11.0 / 20.0, 0.5, 1.0];
pub const A: [[f64; 5]; 5] = [
    [0.25, 0.0, 0.0, 0.0, 0.0],
    [0.5, 0.25, 0.0, 0.0, 0.0],
    [17.0 / 50.0, -1.0 / 25.0, 0.25, 0.0, 0.0],
    [371.0 / 1360.0, -137.0 / 2720.0, 15.0 / 544.0, 0.25, 0.0],
    [25.0 / 24.0, -49.0 / 48.0, 125.0 / 16.0, -85.0 / 12.0, 0.25],
];
/// The solution weights (= the last row of A: stiffly accurate).
pub const B: [f64; 5] = A[4];
/// The embedded order-3 weights.
pub const B_HAT: [f64; 5] = [59.0 / 48.0, -17.0 / 96.0, 225.0 / 32.0, -85.0 / 12.0, 0.0];

/// SDIRK4 with its tolerances and the Jacobian it keeps between steps.
#[derive(Clone, Debug, PartialEq)]
pub struct Sdirk4 {
    pub tol: Tolerances,
    /// ∂f/∂x at the start of the step where it was evaluated, while valid.
    jacobian: Option<DMatrix<f64>>,
    jacobian_evaluations: usize,
}

impl Sdirk4 {
    pub fn new(tol: Tolerances) -> Sdirk4 {
        Sdirk4 {
            tol,
            jacobian: None,
            jacobian_evaluations: 0,
        }
    }
}

impl<M: Model<N>, const N: usize> Stepper<M, N> for Sdirk4 {
    fn order(&self) -> f64 {
        ORDER
    }

    fn adapts(&self) -> bool {
        true
    }

    fn tolerances(&self) -> Option<Tolerances> {
        Some(self.tol)
    }

    fn first_step(
        &mut self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        at: &Point<N>,
    ) -> Result<f64, DynamicsError> {
        control::initial_step(sys, ws, at, ORDER, self.tol)
    }

    /// Evaluates the Jacobian at `at` first if none is kept.
    fn step(
        &mut self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        at: &Point<N>,
        h: f64,
    ) -> Result<Attempt<N>, DynamicsError> {
        let jac = match self.jacobian {
            Some(ref j) => j,
            None => {
                self.jacobian_evaluations += 1;
                self.jacobian.insert(jacobian(sys, ws, at)?)
            }
        };
        step(sys, ws, at, jac, h, self.tol)
    }

    fn next_step(&mut self, h: f64, err: f64) -> f64 {
        let fac = control::growth(err, ORDER);
        if !JACOBIAN_KEPT_WITHIN.contains(&fac) {
            self.jacobian = None;
        }
        h * fac
    }

    fn refresh(&mut self) {
        self.jacobian = None;
    }

    fn jacobian_evaluations(&self) -> usize {
        self.jacobian_evaluations
    }
}

fn to_vec<const N: usize>(x: &State<N>) -> DVector<f64> {
    DVector::from_iterator(2 * N, (0..2 * N).map(|i| x.get(i)))
}

fn from_vec<const N: usize>(v: &DVector<f64>) -> State<N> {
    let mut s = State::zeros();
    for i in 0..2 * N {
        s.set(i, v[i]);
    }
    s
}

/// ∂f/∂x at `at` with the branches frozen, exact: for x = (q, q̇) and
/// f = (q̇, q̈), J = [[0, I], [∂q̈/∂q, ∂q̈/∂q̇]] ([`System::acceleration_jacobians`]).
fn jacobian<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    at: &Point<N>,
) -> Result<DMatrix<f64>, DynamicsError> {
    let (dq, dqd) = sys.acceleration_jacobians(ws, at.t, &at.x, &at.mode)?;
    let mut j = DMatrix::zeros(2 * N, 2 * N);
    for r in 0..N {
        j[(r, N + r)] = 1.0;
        for c in 0..N {
            j[(N + r, c)] = dq[(r, c)];
            j[(N + r, N + c)] = dqd[(r, c)];
        }
    }
    Ok(j)
}

/// The simplified Newton iteration of one stage at time `t` (s):
/// Y = base + hγ·f(t, Y), with the LU decomposition of I − hγJ.
struct Newton<'a, const N: usize> {
    lu: &'a LU<f64, Dyn, Dyn>,
    t: f64,
    h_gamma: f64,
    mode: &'a [bool],
    tol: Tolerances,
}

impl<const N: usize> Newton<'_, N> {
    /// The stage's Y, starting from base + hγ·`guess`; `None` if the
    /// iteration diverges or does not converge in time.
    fn solve<M: Model<N>>(
        &self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        base: &State<N>,
        guess: &State<N>,
    ) -> Result<Option<State<N>>, DynamicsError> {
        let mut y = *base + *guess * self.h_gamma;
        let mut last = f64::INFINITY;
        for _ in 0..NEWTON_ITERATIONS {
            let f = sys.derivative(ws, self.t, &y, self.mode)?;
            let residual = y - *base - f * self.h_gamma;
            let Some(dy) = self.lu.solve(&to_vec(&residual)).map(|v| -v) else {
                return Ok(None);
            };
            let dy = from_vec::<N>(&dy);
            y = y + dy;
            let size = dy.scaled_rms(&y, &y, &self.tol);
            if size > NEWTON_DIVERGING * last {
                return Ok(None);
            }
            last = size;
            if size < NEWTON_CONVERGED {
                return Ok(Some(y));
            }
        }
        Ok(None)
    }
}

/// One step of size `h` (s) from `at` with the Jacobian `jac` there.
fn step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    at: &Point<N>,
    jac: &DMatrix<f64>,
    h: f64,
    tol: Tolerances,
) -> Result<Attempt<N>, DynamicsError> {
    let (t, x, f0, mode) = (at.t, &at.x, &at.f, &at.mode[..]);
    let n2 = 2 * N;
    let iteration = DMatrix::<f64>::identity(n2, n2) - jac * (h * GAMMA);
    let lu = iteration.lu();
    let mut stages: [State<N>; 5] = [State::zeros(); 5];
    let mut guess = *f0;
    for i in 0..5 {
        let mut base = *x;
        for (j, stage) in stages.iter().enumerate().take(i) {
            base = base + *stage * (h * A[i][j]);
        }
        let newton = Newton {
            lu: &lu,
            t: t + C[i] * h,
            h_gamma: h * GAMMA,
            mode,
            tol,
        };
        let Some(y) = newton.solve(sys, ws, &base, &guess)? else {
            return Ok(Attempt::NewtonFailed);
        };
        // F(Y) from the stage equation, exact at convergence.
        let f = (y - base) * (1.0 / (h * GAMMA));
        stages[i] = f;
        guess = f;
    }
    let mut x1 = *x;
    let mut e = State::<N>::zeros();
    for i in 0..5 {
        x1 = x1 + stages[i] * (h * B[i]);
        e = e + stages[i] * (h * (B[i] - B_HAT[i]));
    }
    let filtered = lu
        .solve(&to_vec(&e))
        .map(|v| from_vec::<N>(&v))
        .unwrap_or(e);
    let err = filtered.scaled_rms(x, &x1, &tol);
    let f1 = sys.derivative(ws, t + h, &x1, mode)?;
    Ok(Attempt::Done(StepResult {
        x1,
        f1,
        err,
        dense: Dense::Hermite {
            x0: *x,
            x1,
            f0: *f0,
            f1,
            h,
        },
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The order conditions up to order 4 for the solution weights, and
    /// up to order 3 for the embedded ones.
    #[test]
    fn tableau_satisfies_the_order_conditions() {
        let c: Vec<f64> = A.iter().map(|r| r.iter().sum()).collect();
        for i in 0..5 {
            assert!((c[i] - C[i]).abs() < 1e-15, "row sum {i}");
        }
        let dot = |w: &[f64; 5], v: &[f64]| w.iter().zip(v).map(|(a, b)| a * b).sum::<f64>();
        let a_times = |v: &[f64]| -> Vec<f64> { (0..5).map(|i| dot(&A[i], v)).collect() };
        let ones = [1.0; 5];
        let c2: Vec<f64> = C.iter().map(|c| c * c).collect();
        let c3: Vec<f64> = C.iter().map(|c| c * c * c).collect();
        let ac = a_times(&C);
        let cac: Vec<f64> = C.iter().zip(&ac).map(|(a, b)| a * b).collect();
        let ac2 = a_times(&c2);
        let aac = a_times(&ac);
        for (w, order) in [(&B, 4), (&B_HAT, 3)] {
            assert!((dot(w, &ones) - 1.0).abs() < 1e-14);
            assert!((dot(w, &C) - 0.5).abs() < 1e-14);
            assert!((dot(w, &c2) - 1.0 / 3.0).abs() < 1e-14);
            assert!((dot(w, &ac) - 1.0 / 6.0).abs() < 1e-14);
            if order == 4 {
                assert!((dot(w, &c3) - 0.25).abs() < 1e-14);
                assert!((dot(w, &cac) - 0.125).abs() < 1e-14);
                assert!((dot(w, &ac2) - 1.0 / 12.0).abs() < 1e-14);
                assert!((dot(w, &aac) - 1.0 / 24.0).abs() < 1e-14);
            }
        }
        // L-stability: stiffly accurate (b = last row of A), γ > 0.
        assert_eq!(B, A[4]);
    }
}

//! The classic fixed-step Runge–Kutta method of order 4, with cubic
//! Hermite dense output.

use super::dense::Dense;
use super::stepper::{Attempt, Point, StepResult, Stepper};
use crate::system::{DynamicsError, System, Workspace};
use crate::Model;

/// The method's order.
pub const ORDER: f64 = 4.0;

/// RK4 with its fixed step.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Rk4 {
    /// The step (s); only stops (road breakpoints, the end) and switches
    /// cut it.
    pub step: f64,
}

impl<M: Model<N>, const N: usize> Stepper<M, N> for Rk4 {
    fn order(&self) -> f64 {
        ORDER
    }

    fn adapts(&self) -> bool {
        false
    }

    fn first_step(
        &mut self,
        _: &System<M, N>,
        _: &mut Workspace<N>,
        _: &Point<N>,
    ) -> Result<f64, DynamicsError> {
        Ok(self.step)
    }

    fn step(
        &mut self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        at: &Point<N>,
        h: f64,
    ) -> Result<Attempt<N>, DynamicsError> {
        step(sys, ws, at, h).map(Attempt::Done)
    }

    fn next_step(&mut self, _: f64, _: f64) -> f64 {
        self.step
    }
}

/// One step of size `h` (s) from `at`.
fn step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    at: &Point<N>,
    h: f64,
) -> Result<StepResult<N>, DynamicsError> {
    let (t, x, mode) = (at.t, &at.x, &at.mode[..]);
    let k1 = at.f;
    let k2 = sys.derivative(ws, t + h / 2.0, &(*x + k1 * (h / 2.0)), mode)?;
    let k3 = sys.derivative(ws, t + h / 2.0, &(*x + k2 * (h / 2.0)), mode)?;
    let k4 = sys.derivative(ws, t + h, &(*x + k3 * h), mode)?;
    let x1 = *x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    let f1 = sys.derivative(ws, t + h, &x1, mode)?;
    Ok(StepResult {
        x1,
        f1,
        err: 0.0,
        dense: Dense::Hermite {
            x0: *x,
            x1,
            f0: k1,
            f1,
            h,
        },
    })
}

//! The classic fixed-step Runge–Kutta method of order 4, with cubic
//! Hermite dense output.

use super::dense::Dense;
use super::StepResult;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

pub fn step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    x: &State<N>,
    k1: &State<N>,
    h: f64,
    mode: &[bool],
) -> Result<StepResult<N>, DynamicsError> {
    let k1 = *k1;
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

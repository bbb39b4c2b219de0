//! Dormand–Prince 5(4): explicit, adaptive, FSAL, with 4th-order dense
//! output (Hairer, Nørsett & Wanner, Solving ODEs I, §II.5–6).

use super::control::{self, PiControl};
use super::dense::Dense;
use super::stepper::{Attempt, Point, StepResult, Stepper, Tolerances};
use crate::system::{DynamicsError, System, Workspace};
use crate::Model;

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The method's order (of the solution it returns; its embedded estimate
/// is of order 4).
pub const ORDER: f64 = 5.0;

/// Dormand–Prince 5(4) with its tolerances and its step-size controller.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct DormandPrince {
    pub tol: Tolerances,
    control: PiControl,
}

impl DormandPrince {
    pub fn new(tol: Tolerances) -> DormandPrince {
        DormandPrince {
            tol,
            control: PiControl::default(),
        }
    }
}

impl<M: Model<N>, const N: usize> Stepper<M, N> for DormandPrince {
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

    fn step(
        &mut self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        at: &Point<N>,
        h: f64,
    ) -> Result<Attempt<N>, DynamicsError> {
        step(sys, ws, at, h, self.tol).map(Attempt::Done)
    }

    fn next_step(&mut self, h: f64, err: f64) -> f64 {
        h * self.control.accepted(err, ORDER)
    }

    fn rejected(&mut self) {
        self.control.rejected();
    }

    /// The right-hand side changed: the errors before say nothing of the
    /// steps after.
    fn refresh(&mut self) {
        self.control = PiControl::default();
    }
}

/// One step of size `h` (s) from `at`; the error is the scaled RMS norm of
/// the embedded estimate.
fn step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    at: &Point<N>,
    h: f64,
    tol: Tolerances,
) -> Result<StepResult<N>, DynamicsError> {
    let (t, x, mode) = (at.t, &at.x, &at.mode[..]);
    let k1 = at.f;
    let k2 = sys.derivative(ws, t + C2 * h, &(*x + k1 * (h * A21)), mode)?;
    let k3 = sys.derivative(ws, t + C3 * h, &(*x + (k1 * A31 + k2 * A32) * h), mode)?;
    let k4 = sys.derivative(
        ws,
        t + C4 * h,
        &(*x + (k1 * A41 + k2 * A42 + k3 * A43) * h),
        mode,
    )?;
    let k5 = sys.derivative(
        ws,
        t + C5 * h,
        &(*x + (k1 * A51 + k2 * A52 + k3 * A53 + k4 * A54) * h),
        mode,
    )?;
    let k6 = sys.derivative(
        ws,
        t + h,
        &(*x + (k1 * A61 + k2 * A62 + k3 * A63 + k4 * A64 + k5 * A65) * h),
        mode,
    )?;
    let x1 = *x + (k1 * B1 + k3 * B3 + k4 * B4 + k5 * B5 + k6 * B6) * h;
    let k7 = sys.derivative(ws, t + h, &x1, mode)?;
    let e = (k1 * E1 + k3 * E3 + k4 * E4 + k5 * E5 + k6 * E6 + k7 * E7) * h;
    let err = e.scaled_rms(x, &x1, &tol);
    let r2 = x1 - *x;
    let r3 = k1 * h - r2;
    let r4 = r2 - k7 * h - r3;
    let r5 = (k1 * D1 + k3 * D3 + k4 * D4 + k5 * D5 + k6 * D6 + k7 * D7) * h;
    Ok(StepResult {
        x1,
        f1: k7,
        err,
        dense: Dense::DormandPrince([*x, r2, r3, r4, r5]),
    })
}

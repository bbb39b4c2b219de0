//! The classic fixed-step Runge–Kutta method of order 4, with cubic
//! Hermite dense output.

use nalgebra::Complex;

use super::dense::Dense;
use super::stepper::{Attempt, Point, StepResult, Stepper};
use crate::system::{DynamicsError, System, Workspace};
use crate::Model;

/// The method's order.
pub const ORDER: f64 = 4.0;

/// RK4's amplification factor R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 for
/// z = h·λ: a linear mode e^{λt} is multiplied by R each step, so |R| > 1
/// grows it without bound.
pub fn amplification(z: Complex<f64>) -> Complex<f64> {
    1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))
}

/// |R| above 1 by more than this is growth, not rounding.
const GROWTH_TOL: f64 = 1e-12;

/// Bisections of [`largest_stable_step`].
const STEP_BISECTIONS: usize = 60;

/// Whether step `h` (s) keeps every mode `eigenvalues` (1/s, Re λ ≤ 0)
/// from growing.
pub fn stable(h: f64, eigenvalues: &[Complex<f64>]) -> bool {
    eigenvalues
        .iter()
        .all(|&l| amplification(l * h).norm() <= 1.0 + GROWTH_TOL)
}

/// The largest step (s) up to `h` stable for every mode (RK4's region is
/// an interval along each ray of the left half-plane from 0), by
/// bisection.
pub fn largest_stable_step(h: f64, eigenvalues: &[Complex<f64>]) -> f64 {
    if stable(h, eigenvalues) {
        return h;
    }
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..STEP_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if stable(mid, eigenvalues) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stability_limits_of_rk4_are_the_textbooks() {
        // Along the negative real axis RK4 is stable to z = −2.785…, along
        // the imaginary axis to |z| = 2√2 (Hairer & Wanner, §IV.2).
        let real = [Complex::new(-1.0, 0.0)];
        let h = largest_stable_step(10.0, &real);
        assert!((h - 2.785_293_563).abs() < 1e-8, "{h}");
        let imaginary = [Complex::new(0.0, 1.0)];
        let h = largest_stable_step(10.0, &imaginary);
        assert!((h - 8f64.sqrt()).abs() < 1e-8, "{h}");
        // R(z) is the Taylor polynomial of e^z to z⁴.
        let z = Complex::new(-0.1, 0.05);
        assert!((amplification(z) - z.exp()).norm() < 1e-6);
        assert!(stable(1.0, &real) && !stable(3.0, &real));
    }
}

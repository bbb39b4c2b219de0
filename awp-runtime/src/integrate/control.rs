//! Step-size control: the first step, the next step after an accepted or a
//! rejected one, landing on stops, and the smallest step allowed.
//!
//! The controller is the standard one for embedded Runge–Kutta pairs
//! (Hairer, Nørsett & Wanner, Solving ODEs I, §II.4): the step is scaled by
//! `SAFETY · err^(−1/order)`, limited to [`FAC_MIN`, `FAC_MAX`], where `err`
//! is the step's error estimate in the scaled RMS norm (1 = on tolerance).

use super::stepper::{Point, Tolerances};
use crate::system::{DynamicsError, System, Workspace};
use crate::Model;

/// A step meets the tolerances when its scaled error is at most this.
pub const MAX_ERROR: f64 = 1.0;
/// Safety factor on the step size the error estimate predicts.
pub const SAFETY: f64 = 0.9;
/// The step never shrinks by more than this factor at once (also after a
/// step whose state is not finite).
pub const FAC_MIN: f64 = 0.2;
/// The step never grows by more than this factor at once.
pub const FAC_MAX: f64 = 5.0;
/// A step that would end closer to the next stop than this fraction of
/// itself is stretched onto the stop, so as not to leave a sliver.
pub const SLIVER: f64 = 1e-3;
/// The smallest step, relative to max(integration span, |t|): below it the
/// integration stops with an underflow (or Newton failure) error.
pub const UNDERFLOW: f64 = 1e-14;
/// Floor on the integration span (s) in that relative limit.
pub const MIN_SPAN: f64 = 1e-300;
/// After a failed Newton iteration the step is retried at this fraction.
pub const NEWTON_SHRINK: f64 = 0.25;
/// A step repeated to end at a switch that fails (Newton, or its error
/// estimate) is retried at this fraction of the repeated step.
pub const REDO_SHRINK: f64 = 0.5;

/// Hairer's starting-step heuristic (Solving ODEs I, §II.4): below this
/// scaled norm of x or ẋ, the first guess is [`FIRST_GUESS`].
const NEGLIGIBLE_NORM: f64 = 1e-5;
/// The first guess (s) when x or ẋ is negligible.
const FIRST_GUESS: f64 = 1e-6;
/// The first guess makes an Euler step change x by this fraction of its
/// scaled norm; the step then aims at this local error.
const FIRST_FRACTION: f64 = 0.01;
/// Below this scaled norm of ẋ and ẍ the order-based estimate is not used.
const NEGLIGIBLE_RATE: f64 = 1e-15;
/// Then the first step is this fraction of the first guess …
const QUIET_FRACTION: f64 = 1e-3;
/// … but at least this (s).
const QUIET_MIN: f64 = 1e-6;
/// The first step is at most this multiple of the first guess.
const FIRST_GROWTH: f64 = 100.0;

/// The first step (s) of a method of order `order` from `at`.
pub fn initial_step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    at: &Point<N>,
    order: f64,
    tol: Tolerances,
) -> Result<f64, DynamicsError> {
    let (x, f) = (&at.x, &at.f);
    let d0 = x.scaled_rms(x, x, &tol);
    let d1 = f.scaled_rms(x, x, &tol);
    let h0 = if d0 < NEGLIGIBLE_NORM || d1 < NEGLIGIBLE_NORM {
        FIRST_GUESS
    } else {
        FIRST_FRACTION * d0 / d1
    };
    let x1 = *x + *f * h0;
    let f1 = sys.derivative(ws, at.t + h0, &x1, &at.mode)?;
    let d2 = (f1 - *f).scaled_rms(x, x, &tol) / h0;
    let h1 = if d1.max(d2) <= NEGLIGIBLE_RATE {
        (h0 * QUIET_FRACTION).max(QUIET_MIN)
    } else {
        (FIRST_FRACTION / d1.max(d2)).powf(1.0 / order)
    };
    Ok((FIRST_GROWTH * h0).min(h1))
}

/// The factor on the step size after an accepted step with scaled error
/// `err` of a method of order `order`.
pub fn growth(err: f64, order: f64) -> f64 {
    if err == 0.0 {
        FAC_MAX
    } else {
        (SAFETY * err.powf(-1.0 / order)).clamp(FAC_MIN, FAC_MAX)
    }
}

/// Weight of the previous step's error in [`PiControl`] (Hairer's
/// stabilised DOPRI5 controller, Solving ODEs II, §IV.2: β = 0.04).
pub const PI_BETA: f64 = 0.04;
/// The previous error counts as at least this in [`PiControl`].
const PI_ERR_FLOOR: f64 = 1e-4;

/// A proportional–integral step-size controller: the factor is
/// `SAFETY · err^(−(1/order − 0.75·β)) · err_prev^β`, limited as
/// [`growth`] is, and not above 1 on the step right after a rejection.
/// On oscillating solutions it rejects far fewer steps than the
/// elementary controller, which overshoots and is rejected again.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PiControl {
    prev_err: f64,
    after_rejection: bool,
}

impl Default for PiControl {
    fn default() -> Self {
        PiControl {
            prev_err: PI_ERR_FLOOR,
            after_rejection: false,
        }
    }
}

impl PiControl {
    /// The factor on the step size after an accepted step with scaled
    /// error `err` of a method of order `order`.
    pub fn accepted(&mut self, err: f64, order: f64) -> f64 {
        let mut fac = if err == 0.0 {
            FAC_MAX
        } else {
            let exponent = 1.0 / order - 0.75 * PI_BETA;
            (SAFETY * err.powf(-exponent) * self.prev_err.powf(PI_BETA)).clamp(FAC_MIN, FAC_MAX)
        };
        if self.after_rejection {
            fac = fac.min(1.0);
        }
        self.prev_err = err.max(PI_ERR_FLOOR);
        self.after_rejection = false;
        fac
    }

    /// A step was rejected.
    pub fn rejected(&mut self) {
        self.after_rejection = true;
    }
}

/// The step (s) to retry after a step of size `h` (s) was rejected for its
/// scaled error `err` (> 1).
pub fn after_rejection(h: f64, err: f64, order: f64) -> f64 {
    h * (SAFETY * err.powf(-1.0 / order)).max(FAC_MIN)
}

/// The step (s) to try from `t` towards `stop` (s) when the controller
/// asks for `h` (s): cut at the stop, or stretched onto it rather than
/// leave a sliver.
pub fn towards_stop(h: f64, t: f64, stop: f64) -> f64 {
    let h_try = h.min(stop - t);
    if stop - t - h_try < SLIVER * h_try {
        stop - t
    } else {
        h_try
    }
}

/// The smallest step (s) at `t` of an integration over `span` (s).
pub fn smallest_step(span: f64, t: f64) -> f64 {
    UNDERFLOW * span.max(MIN_SPAN).max(t.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_grow_and_shrink_within_their_limits() {
        assert_eq!(growth(0.0, 5.0), FAC_MAX);
        assert_eq!(growth(1e-30, 5.0), FAC_MAX);
        assert_eq!(growth(1e30, 5.0), FAC_MIN);
        assert!((growth(1.0, 5.0) - SAFETY).abs() < 1e-15);
        assert_eq!(after_rejection(1.0, 1e30, 4.0), FAC_MIN);
        assert!(after_rejection(1.0, 2.0, 4.0) < SAFETY);
    }

    #[test]
    fn the_pi_controller_weighs_the_previous_error_and_holds_after_a_rejection() {
        // Error 0.1 after a step at the floor error: the factor is
        // 0.9·0.1^−(1/5 − 0.03)·(1e-4)^0.04, below the elementary one.
        let mut c = PiControl::default();
        let expected = SAFETY * 0.1f64.powf(-(0.2 - 0.75 * PI_BETA)) * PI_ERR_FLOOR.powf(PI_BETA);
        assert!((c.accepted(0.1, 5.0) - expected).abs() < 1e-12);
        assert!(expected < growth(0.1, 5.0));
        // A larger previous error lets the next step grow more.
        let mut a = PiControl::default();
        a.accepted(0.9, 5.0);
        let mut b = PiControl::default();
        b.accepted(0.01, 5.0);
        assert!(a.accepted(0.1, 5.0) > b.accepted(0.1, 5.0));
        // Right after a rejection the step does not grow, then it may.
        c.rejected();
        assert_eq!(c.accepted(1e-6, 5.0), 1.0);
        assert!(c.accepted(1e-6, 5.0) > 1.0);
        assert_eq!(c.accepted(0.0, 5.0), FAC_MAX);
    }

    #[test]
    fn a_step_lands_on_its_stop_without_a_sliver() {
        assert_eq!(towards_stop(0.1, 0.0, 1.0), 0.1);
        assert_eq!(towards_stop(2.0, 0.0, 1.0), 1.0);
        assert_eq!(towards_stop(1.0 - 1e-4, 0.0, 1.0), 1.0);
        assert_eq!(towards_stop(0.5, 0.0, 1.0), 0.5);
    }
}

//! Time integration with event location.
//!
//! Three integrators share one driver: adaptive Dormand–Prince 5(4) with
//! dense output, fixed-step RK4, and the implicit SDIRK4 for stiff
//! settings, each a [`Stepper`] in its own file ([`dopri5`], [`rk4`],
//! [`sdirk4`]); [`Integrator`], the settings, selects and builds one. The
//! driver (`driver.rs`)
//!
//! * freezes every force law's branch (the *mode*) over a step, so that
//!   each step integrates a smooth right-hand side;
//! * after each step, checks the elements' indicators; where one changed
//!   sign it locates the crossing on the step's dense output (Illinois
//!   method), repeats the step so that it ends exactly there, switches the
//!   branch and records the event (time, element, what);
//! * steps exactly onto the road profiles' breakpoints;
//! * produces the outputs exactly at the requested times from the dense
//!   output;
//! * stops with a clear error (time, state, cause) when the solution
//!   diverges or the step size underflows.
//!
//! Step-size control is in `control.rs`, the detection, location and
//! record of switches in `events.rs`, chattering in `chatter.rs`, the stops
//! and output times in `schedule.rs`.

mod chatter;
pub mod control;
mod dense;
pub mod dopri5;
mod driver;
pub mod events;
pub mod rk4;
mod schedule;
pub mod sdirk4;
pub mod stepper;

use serde::{Deserialize, Serialize};

pub use dense::Dense;
pub use dopri5::DormandPrince;
pub use driver::{Run, Statistics};
pub use events::{Event, Switched, EVENT_TOL};
pub use rk4::Rk4;
pub use schedule::{Monitor, OutputTimes, StepSpan};
pub use sdirk4::Sdirk4;
pub use stepper::{Attempt, Point, StepResult, Stepper, Tolerances};

use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};
use driver::Driver;
use schedule::Outputs;

/// Which integrator, with its settings.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Adaptive explicit Dormand–Prince 5(4).
    DormandPrince {
        rtol: f64,
        /// Absolute tolerance of the coordinates (m or rad).
        atol: f64,
        /// Absolute tolerance of the rates (m/s or rad/s); absent,
        /// [`RATE_ATOL_PER_ATOL`] × `atol`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        atol_rate: Option<f64>,
    },
    /// Classic RK4 with a fixed step (s).
    Rk4 { step: f64 },
    /// Adaptive implicit SDIRK4 (L-stable), for stiff settings.
    Sdirk4 {
        rtol: f64,
        /// As Dormand–Prince's.
        atol: f64,
        /// As Dormand–Prince's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        atol_rate: Option<f64>,
    },
}

/// The tightest relative tolerance an adaptive method accepts: a few
/// hundred ulps, below which rounding alone exceeds the error estimate.
pub const MIN_RTOL: f64 = 1e-13;

/// The tightest absolute tolerance (m or rad, m/s or rad/s) an adaptive
/// method accepts: a component near zero carries rounding noise of about
/// 1e-16 of the state's size. On the reference curb SDIRK4, whose Newton
/// iteration converges in the same norm, takes 1.6 times as long with
/// `atol_rate` 1e-16 as with 1e-8, 6 times at 1e-18 and 1000 times at
/// 1e-20; Dormand–Prince's step size falls to 0 at 1e-25.
pub const MIN_ATOL: f64 = 1e-16;

/// Above this rtol a run is warned of as loose: on the reference curb,
/// rtol 1e-3 already puts a channel a few tenths of a percent of its
/// range off, rtol 1e-1 several times its range.
pub const LOOSE_RTOL: f64 = 1e-3;

/// The default relative tolerance: every channel of the reference curb
/// run within 2.3e-6 of its range of the reference solution (issue 10
/// asks 1e-4), and every output row of every shipped scenario within
/// 4.4e-6 of its range of its own rtol-1e-10 run (the README's table).
/// Tighten it per scenario for more digits, loosen it where speed
/// matters more (the shipped sweep's rtol 1e-4).
pub const DEFAULT_RTOL: f64 = 1e-6;
/// The default absolute tolerance of the coordinates (m or rad):
/// rtol/100.
pub const DEFAULT_ATOL: f64 = 1e-8;
/// The rates' absolute tolerance (m/s or rad/s) per unit of the
/// coordinates' (m or rad) where a scenario gives none (1/s).
pub const RATE_ATOL_PER_ATOL: f64 = 1.0;

impl Default for Integrator {
    fn default() -> Integrator {
        Integrator::DormandPrince {
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            atol_rate: None,
        }
    }
}

impl Integrator {
    /// Why these settings cannot work, if they cannot.
    pub fn check(&self) -> Result<(), String> {
        let Some(tol) = self.tolerances() else {
            return match *self {
                Integrator::Rk4 { step } if !(step > 0.0 && step.is_finite()) => {
                    Err(format!("`step` must be > 0, got {step}"))
                }
                _ => Ok(()),
            };
        };
        let rtol = tol.rtol;
        if !(rtol > 0.0 && rtol < 1.0) {
            return Err(format!("`rtol` must be between 0 and 1, got {rtol}"));
        }
        if rtol < MIN_RTOL {
            return Err(format!(
                "`rtol` {rtol:e} is below {MIN_RTOL:e}: no step can meet it in double precision (the step size would fall to 0)"
            ));
        }
        check_absolute("atol", tol.atol, "m or rad")?;
        // Left out, it is atol's (checked just above).
        check_absolute("atol_rate", tol.atol_rate, "m/s or rad/s")
    }

    /// A warning for settings that are allowed but loose enough to give
    /// numbers far from converged: an adaptive method's rtol above
    /// [`LOOSE_RTOL`].
    pub fn looseness(&self) -> Option<String> {
        match *self {
            Integrator::DormandPrince { rtol, .. } | Integrator::Sdirk4 { rtol, .. }
                if rtol > LOOSE_RTOL =>
            {
                Some(format!(
                    "`rtol` {rtol} is loose (above {LOOSE_RTOL:e}): the results may be far from converged; the default is {DEFAULT_RTOL:e}, and a run at half the tolerance shows how far"
                ))
            }
            _ => None,
        }
    }
}

impl Integrator {
    /// An adaptive method's tolerances, the rates' filled in where the
    /// settings leave it out; `None` for a fixed step.
    pub fn tolerances(&self) -> Option<Tolerances> {
        match *self {
            Integrator::DormandPrince {
                rtol,
                atol,
                atol_rate,
            }
            | Integrator::Sdirk4 {
                rtol,
                atol,
                atol_rate,
            } => Some(tolerances(rtol, atol, atol_rate)),
            Integrator::Rk4 { .. } => None,
        }
    }

    /// These settings with the rates' tolerance written out where they
    /// leave it to its default: what a run's record states.
    pub fn resolved(&self) -> Integrator {
        let mut out = *self;
        if let (
            Integrator::DormandPrince { atol_rate, .. } | Integrator::Sdirk4 { atol_rate, .. },
            Some(tol),
        ) = (&mut out, self.tolerances())
        {
            *atol_rate = Some(tol.atol_rate);
        }
        out
    }

    /// The stepper these settings select.
    pub fn stepper<M: Model<N>, const N: usize>(&self) -> Box<dyn Stepper<M, N>> {
        match *self {
            Integrator::DormandPrince {
                rtol,
                atol,
                atol_rate,
            } => Box::new(DormandPrince::new(tolerances(rtol, atol, atol_rate))),
            Integrator::Rk4 { step } => Box::new(Rk4 { step }),
            Integrator::Sdirk4 {
                rtol,
                atol,
                atol_rate,
            } => Box::new(Sdirk4::new(tolerances(rtol, atol, atol_rate))),
        }
    }
}

/// Why the absolute tolerance `name` = `value` (in `unit`) cannot work, if
/// it cannot.
fn check_absolute(name: &str, value: f64, unit: &str) -> Result<(), String> {
    if !(value > 0.0 && value.is_finite()) {
        return Err(format!("`{name}` must be > 0, got {value}"));
    }
    if value < MIN_ATOL {
        return Err(format!(
            "`{name}` {value:e} is below {MIN_ATOL:e} {unit}: below the rounding of a machine's states, steps fail it until their size falls to 0, or the run grinds"
        ));
    }
    Ok(())
}

/// The tolerances of a scenario's settings, the rates' filled in where
/// they leave it out.
fn tolerances(rtol: f64, atol: f64, atol_rate: Option<f64>) -> Tolerances {
    Tolerances {
        rtol,
        atol,
        atol_rate: atol_rate.unwrap_or(RATE_ATOL_PER_ATOL * atol),
    }
}

/// Integrates from (t0, x0) to t_end (s), calling `observer` at each of the
/// sorted `outputs` (s) in [t0, t_end] and after each accepted step.
#[allow(clippy::too_many_arguments)]
pub fn integrate<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t0: f64,
    x0: State<N>,
    t_end: f64,
    outputs: &dyn OutputTimes,
    integrator: Integrator,
    observer: &mut dyn Monitor<N>,
) -> Result<Run, DynamicsError> {
    integrator.check().map_err(DynamicsError::Setup)?;
    let outputs = Outputs::new(outputs, observer);
    Driver::new(sys, ws, integrator.stepper(), outputs, (t0, x0), t_end)?.run()
}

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
mod settings;
pub mod stepper;

pub use dense::Dense;
pub use dopri5::DormandPrince;
pub use driver::{Run, Statistics};
pub use events::{Event, Switched, EVENT_TOL};
pub use rk4::Rk4;
pub use schedule::{Monitor, OutputTimes, StepSpan};
pub use sdirk4::Sdirk4;
pub use settings::{
    Integrator, DEFAULT_ATOL, DEFAULT_RTOL, LOOSE_ATOL, LOOSE_ATOL_RATE, LOOSE_RTOL, METHOD_NAMES,
    MIN_ATOL, MIN_RTOL, RATE_ATOL_PER_ATOL,
};
pub use stepper::{Attempt, Point, StepResult, Stepper, Tolerances};

use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};
use driver::Driver;
use schedule::Outputs;
use settings::tolerances;

impl Integrator {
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

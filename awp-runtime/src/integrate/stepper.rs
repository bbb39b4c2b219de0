//! What the driver asks of an integration method: one step with the
//! branches frozen, its order, whether its step size adapts, and what it
//! keeps between steps.

use super::dense::Dense;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

/// Where a step starts: the time (s), the state, its derivative there and
/// the branch of every force law (the *mode*), frozen over the step.
#[derive(Clone, Debug)]
pub struct Point<const N: usize> {
    pub t: f64,
    pub x: State<N>,
    /// ẋ at (t, x) with `mode`.
    pub f: State<N>,
    pub mode: Vec<bool>,
}

pub use crate::state::Tolerances;

/// One step's result.
pub struct StepResult<const N: usize> {
    pub x1: State<N>,
    /// The derivative at the end (with the step's mode).
    pub f1: State<N>,
    /// Scaled error estimate (≤ 1 meets the tolerances; 0 for fixed-step
    /// methods).
    pub err: f64,
    pub dense: Dense<N>,
}

/// Outcome of an attempted step: an implicit method's Newton iteration may
/// fail, and the driver then retries with a smaller step.
pub enum Attempt<const N: usize> {
    Done(StepResult<N>),
    NewtonFailed,
}

/// An integration method, as the driver uses it.
pub trait Stepper<M: Model<N>, const N: usize> {
    /// The order of the solution; the step-size controller scales steps by
    /// err^(−1/order).
    fn order(&self) -> f64;

    /// Whether the step size adapts to the error estimate (otherwise every
    /// step has the method's fixed size, except where a stop cuts it).
    fn adapts(&self) -> bool;

    /// The tolerances an adaptive method's steps meet (`None` for a fixed
    /// step).
    fn tolerances(&self) -> Option<Tolerances> {
        None
    }

    /// The first step size (s) to try from `at`.
    fn first_step(
        &mut self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        at: &Point<N>,
    ) -> Result<f64, DynamicsError>;

    /// One step of size `h` (s) from `at`, with `at.mode` frozen.
    fn step(
        &mut self,
        sys: &System<M, N>,
        ws: &mut Workspace<N>,
        at: &Point<N>,
        h: f64,
    ) -> Result<Attempt<N>, DynamicsError>;

    /// The step size (s) to try after an accepted step of size `h` (s)
    /// with scaled error `err`.
    fn next_step(&mut self, h: f64, err: f64) -> f64;

    /// A step was rejected for its error estimate (the controller may
    /// hold the step from growing right after).
    fn rejected(&mut self) {}

    /// Forgets what was kept from earlier steps (SDIRK4's Jacobian): the
    /// right-hand side changed (a switch, a road breakpoint) or a Newton
    /// iteration failed.
    fn refresh(&mut self) {}

    /// Jacobians evaluated so far.
    fn jacobian_evaluations(&self) -> usize {
        0
    }
}

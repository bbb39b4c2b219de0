//! The times the driver must meet: the stops (the road's breakpoints,
//! where steps end exactly, and the end time) and the output times (where
//! the observer sees the state, from the steps' dense output).

use super::dense::Dense;
use super::events::EVENT_TOL;
use crate::system::{DynamicsError, Workspace};
use crate::State;

/// An output time belongs to a step when it is at most this (s) past the
/// step's end.
const OUTPUT_SLACK: f64 = 0.5 * EVENT_TOL;

/// An accepted step as the driver reports it: from `t` (s) over `h` (s),
/// its dense output and the branches frozen over it.
pub struct StepSpan<'a, const N: usize> {
    pub t: f64,
    pub h: f64,
    pub dense: &'a Dense<N>,
    /// The state at the step's end, exactly as the next step starts from
    /// it (the dense output there may differ by rounding).
    pub x1: &'a State<N>,
    pub mode: &'a [bool],
}

/// What sees an integration as it goes: the state at each output time,
/// and each accepted step (after its outputs). A closure over the outputs
/// alone is one.
pub trait Monitor<const N: usize> {
    /// The state at output time `t` (s), with the branches in force there.
    fn output(
        &mut self,
        t: f64,
        x: &State<N>,
        mode: &[bool],
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError>;

    /// An accepted step, after the outputs within it.
    fn step(&mut self, _step: &StepSpan<N>, _ws: &mut Workspace<N>) -> Result<(), DynamicsError> {
        Ok(())
    }
}

impl<const N: usize, F> Monitor<N> for F
where
    F: FnMut(f64, &State<N>, &[bool], &mut Workspace<N>) -> Result<(), DynamicsError>,
{
    fn output(
        &mut self,
        t: f64,
        x: &State<N>,
        mode: &[bool],
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError> {
        self(t, x, mode, ws)
    }
}

/// The times (s) steps must end on, in order, and the next one.
#[derive(Clone, Debug)]
pub struct Stops {
    times: Vec<f64>,
    next: usize,
}

impl Stops {
    /// The `breakpoints` (s) before `t_end` (s), then `t_end`.
    pub fn new(breakpoints: Vec<f64>, t_end: f64) -> Stops {
        let mut times: Vec<f64> = breakpoints.into_iter().filter(|&s| s < t_end).collect();
        times.push(t_end);
        Stops { times, next: 0 }
    }

    /// The first stop (s) more than [`EVENT_TOL`] after `t` (s); the end
    /// time once all are passed.
    pub fn after(&mut self, t: f64) -> f64 {
        while self.next < self.times.len() && self.times[self.next] <= t + EVENT_TOL {
            self.next += 1;
        }
        let end = self.times[self.times.len() - 1];
        self.times.get(self.next).copied().unwrap_or(end)
    }
}

/// Sorted output times (s), read one at a time: a list, or a rule that
/// computes the k-th (so a long run needs no list of them in memory).
pub trait OutputTimes {
    /// How many there are.
    fn count(&self) -> usize;
    /// The k-th (s), for k < `count()`.
    fn at(&self, k: usize) -> f64;
}

impl OutputTimes for Vec<f64> {
    fn count(&self) -> usize {
        self.len()
    }

    fn at(&self, k: usize) -> f64 {
        self[k]
    }
}

/// The sorted output times (s) and the monitor that receives them.
pub struct Outputs<'o, 'a, const N: usize> {
    times: &'o dyn OutputTimes,
    next: usize,
    observer: &'o mut (dyn Monitor<N> + 'a),
}

impl<'o, 'a, const N: usize> Outputs<'o, 'a, N> {
    pub fn new(times: &'o dyn OutputTimes, observer: &'o mut (dyn Monitor<N> + 'a)) -> Self {
        Outputs {
            times,
            next: 0,
            observer,
        }
    }

    /// Skips the outputs before `t0` (s), observing one exactly at `t0`.
    pub fn start(
        &mut self,
        t0: f64,
        x: &State<N>,
        mode: &[bool],
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError> {
        while self.next < self.times.count() && self.times.at(self.next) <= t0 {
            if self.times.at(self.next) == t0 {
                self.observer.output(t0, x, mode, ws)?;
            }
            self.next += 1;
        }
        Ok(())
    }

    /// Observes the outputs in (t, `t_until`] (s) from the dense output of
    /// the step of size `h` (s) from `t` (s).
    pub fn emit(
        &mut self,
        t: f64,
        h: f64,
        dense: &Dense<N>,
        t_until: f64,
        mode: &[bool],
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError> {
        while self.next < self.times.count() && self.times.at(self.next) <= t_until + OUTPUT_SLACK {
            let to = self.times.at(self.next);
            let theta = ((to - t) / h).clamp(0.0, 1.0);
            let x = dense.at(theta);
            self.observer.output(to, &x, mode, ws)?;
            self.next += 1;
        }
        Ok(())
    }

    /// Reports an accepted step to the monitor, after its outputs.
    pub fn stepped(
        &mut self,
        step: &StepSpan<N>,
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError> {
        self.observer.step(step, ws)
    }
}

//! The extremes' refinement at the end of a run ([`Extremes::finish`]):
//! on the run's thread, or in two halves on two threads where the run had
//! its rows on a worker, which is idle by then. Every extreme is refined
//! the same way either way (each half evaluates the rows it needs, and a
//! row is the same whichever thread evaluates it), so the summaries are
//! the same bit for bit.

use std::convert::Infallible;

use crate::extremes::{join_halves, state_at, Evaluate, Extremes, StepCopy};
use crate::pins::PinScratch;
use crate::results::ChannelSummary;
use crate::rows::{channel_value, keep_tightest, note_tightest, output_row};
use crate::stability::Support;
use crate::system::{System, Workspace};
use crate::{Model, State};

/// What the extremes' refinement updates as it evaluates rows: the pin
/// scratch and row buffers, the largest axial pin moment and the least
/// stability margin met so far (when, and the support then).
pub(crate) struct Refined<'r, const N: usize> {
    /// A row's length, the time included.
    pub width: usize,
    pub pins: &'r mut PinScratch<N>,
    pub row: &'r mut Vec<f64>,
    pub axial: &'r mut f64,
    pub tightest: &'r mut Option<(f64, Support)>,
}

/// How many threads refine.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub(crate) enum Threads {
    One,
    Two,
}

/// Every channel's extremes refined inside the steps that hold them (see
/// [`Extremes::finish`]); the largest axial pin moment and the least
/// stability margin met on the way go into `out` (so the run's least
/// margin is over every row evaluated, the refinement's included, at
/// most the `stability_margin` channel's refined minimum); the
/// evaluations do not count as the run's.
pub(crate) fn refine_extremes<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    extremes: Extremes<N>,
    out: &mut Refined<N>,
    threads: Threads,
) -> Vec<ChannelSummary> {
    if threads == Threads::One {
        return refine_on(sys, ws, extremes, out);
    }
    let (first, second, in_second) = extremes.split();
    let width = out.width;
    let (found_first, (found_second, axial, tightest)) = std::thread::scope(|scope| {
        let other = std::thread::Builder::new()
            .name("awp-refine".into())
            .spawn_scoped(scope, move || {
                let (mut pins, mut row) = (PinScratch::default(), Vec::with_capacity(width));
                let (mut axial, mut tightest) = (0.0f64, None);
                let mut mine = Refined {
                    width,
                    pins: &mut pins,
                    row: &mut row,
                    axial: &mut axial,
                    tightest: &mut tightest,
                };
                let found = refine_on(sys, &mut sys.workspace(), second, &mut mine);
                (found, axial, tightest)
            });
        let other = other.expect("the refinement's second thread starts");
        let found = refine_on(sys, ws, first, out);
        let theirs = other
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        (found, theirs)
    });
    *out.axial = out.axial.max(axial);
    keep_tightest(out.tightest, tightest);
    join_halves(found_first, found_second, &in_second)
}

/// [`refine_extremes`] on this thread.
fn refine_on<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    extremes: Extremes<N>,
    out: &mut Refined<N>,
) -> Vec<ChannelSummary> {
    let counted = ws.rhs_evaluations;
    let found = extremes.finish(Rows { sys, ws, out });
    (ws.segment_start, ws.segment_end) = (f64::NEG_INFINITY, f64::INFINITY);
    ws.rhs_evaluations = counted;
    match found {
        Ok(found) => found,
        Err(never) => match never {},
    }
}

/// The refinement's rows and channels, at points of kept steps. A point
/// that cannot be evaluated refines nothing: its row or channel is NaN.
struct Rows<'s, 'r, 'o, M: Model<N>, const N: usize> {
    sys: &'s System<M, N>,
    ws: &'s mut Workspace<N>,
    out: &'o mut Refined<'r, N>,
}

impl<M: Model<N>, const N: usize> Rows<'_, '_, '_, M, N> {
    /// The row at θ of `step` into the row buffer (every channel NaN if
    /// it cannot be evaluated).
    fn evaluate_row(&mut self, step: &StepCopy<N>, theta: f64) {
        let (t, x) = self.point(step, theta);
        let (sys, out) = (self.sys, &mut *self.out);
        match output_row(sys, self.ws, out.pins, t, &x, &step.mode, out.row) {
            Ok(a) => {
                *out.axial = out.axial.max(a);
                note_tightest(sys, self.ws, t, out.row, out.tightest);
            }
            Err(_) => {
                // A row cut short by the error: every channel NaN.
                out.row.truncate(1);
                out.row.resize(out.width, f64::NAN);
            }
        }
    }

    /// The state at θ of `step`, the road read on the step's own side at
    /// its ends.
    fn point(&mut self, step: &StepCopy<N>, theta: f64) -> (f64, State<N>) {
        (self.ws.segment_start, self.ws.segment_end) = (step.t, step.t + step.h);
        state_at(step, theta)
    }
}

impl<M: Model<N>, const N: usize> Evaluate<N> for Rows<'_, '_, '_, M, N> {
    type Error = Infallible;

    fn row(&mut self, step: &StepCopy<N>, theta: f64) -> Result<Vec<f64>, Infallible> {
        self.evaluate_row(step, theta);
        Ok(self.out.row.clone())
    }

    fn append_row(
        &mut self,
        step: &StepCopy<N>,
        theta: f64,
        rows: &mut Vec<f64>,
    ) -> Result<(), Infallible> {
        self.evaluate_row(step, theta);
        rows.extend_from_slice(self.out.row);
        Ok(())
    }

    fn channel(
        &mut self,
        step: &StepCopy<N>,
        theta: f64,
        c: usize,
    ) -> Result<(f64, f64), Infallible> {
        let (t, x) = self.point(step, theta);
        let out = &mut *self.out;
        let (at, column) = ((t, &x), c + 1);
        let value = channel_value(
            self.sys,
            self.ws,
            out.pins,
            at,
            &step.mode,
            column,
            out.axial,
            out.tightest,
        );
        Ok((t, value.unwrap_or(f64::NAN)))
    }
}

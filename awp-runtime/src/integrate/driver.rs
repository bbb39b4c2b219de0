//! The driver loop: steps with the branches frozen, rejects and retries,
//! ends steps on switches and stops, and reports the outputs.

use serde::{Deserialize, Serialize};

use super::chatter::{Burst, Chatter};
use super::control::{self, FAC_MIN, MAX_ERROR, NEWTON_SHRINK, REDO_SHRINK};
use super::dense::Dense;
use super::events::{self, Event, Switch, EVENT_TOL};
use super::schedule::{Outputs, StepSpan, Stops};
use super::stepper::{Attempt, Point, StepResult, Stepper};
use crate::system::{state_vec, DynamicsError, System, Workspace};
use crate::{Model, State};

/// The step off a grazing point, as a fraction of the step the
/// controller asks for: short, so that the indicators not looked at over
/// it cannot go far on the wrong side.
const GRAZING_STEP: f64 = 1e-3;
/// A stretch at rest is one step when the motion it leaves out is at most
/// this fraction of what a step's error may be: the equilibrium's
/// residual, far below anything the tolerances let through.
const REST_ERROR: f64 = 1e-3;

/// Counters of one integration.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Statistics {
    pub steps: usize,
    pub rejected_steps: usize,
    pub rhs_evaluations: usize,
    pub jacobian_evaluations: usize,
    pub events: usize,
}

/// What an integration returns besides its outputs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Run {
    pub statistics: Statistics,
    pub events: Vec<Event>,
    /// Every time any indicator changed sign, including switches that do
    /// not change a force (a tyre's clamp while it is off the ground).
    pub switch_times: Vec<f64>,
}

/// An integration under way.
pub struct Driver<'s, 'o, 'a, M: Model<N>, const N: usize> {
    sys: &'s System<M, N>,
    ws: &'s mut Workspace<N>,
    stepper: Box<dyn Stepper<M, N>>,
    outputs: Outputs<'o, 'a, N>,
    stops: Stops,
    /// Where the next step starts.
    at: Point<N>,
    /// The step size (s) the controller asks for next.
    h: f64,
    /// The integration's span (s), the scale of the smallest step.
    span: f64,
    t_end: f64,
    chatter: Chatter,
    /// The last switch: when (s) and which indicators.
    last_switch: Option<(f64, Vec<usize>)>,
    /// The controller's step (s) when the grazing began: the short step
    /// is a fixed fraction of it (rejections do not compound), and the
    /// step after it resumes from it.
    resume_h: f64,
    /// Indicators at a grazing point, not looked at for one short step
    /// (see [`Driver::switch`]).
    grazing: Vec<usize>,
    rhs_evaluations_before: usize,
    run: Run,
}

impl<'s, 'o, 'a, M: Model<N>, const N: usize> Driver<'s, 'o, 'a, M, N> {
    /// Starts at (t0, x0): the branches there, the outputs at t0, the
    /// first step size.
    pub fn new(
        sys: &'s System<M, N>,
        ws: &'s mut Workspace<N>,
        mut stepper: Box<dyn Stepper<M, N>>,
        mut outputs: Outputs<'o, 'a, N>,
        (t0, x0): (f64, State<N>),
        t_end: f64,
    ) -> Result<Self, DynamicsError> {
        if !x0.is_finite() {
            return Err(DynamicsError::NonFinite {
                t: t0,
                what: "the initial state".into(),
                state: state_vec(&x0),
            });
        }
        let rhs_evaluations_before = ws.rhs_evaluations;
        // The start of a stretch: the road from after t0, whatever an
        // earlier use of this workspace left.
        ws.segment_end = f64::INFINITY;
        ws.segment_start = t0;
        let mode = sys.mode_at(ws, t0, &x0, false);
        let f = sys.derivative(ws, t0, &x0, &mode)?;
        let stops = Stops::new(sys.road.breakpoint_times(t0), t_end);
        outputs.start(t0, &x0, &mode, ws)?;
        let at = Point {
            t: t0,
            x: x0,
            f,
            mode,
        };
        let h = stepper.first_step(sys, ws, &at)?;
        Ok(Driver {
            sys,
            ws,
            stepper,
            outputs,
            stops,
            at,
            h,
            span: (t_end - t0).abs(),
            t_end,
            chatter: Chatter::default(),
            last_switch: None,
            grazing: Vec::new(),
            resume_h: 0.0,
            rhs_evaluations_before,
            run: Run::default(),
        })
    }

    /// Integrates to the end.
    pub fn run(mut self) -> Result<Run, DynamicsError> {
        let advanced = self.advance_to_end();
        // Outside a run the road is read as at any time, error or not.
        self.ws.segment_end = f64::INFINITY;
        self.ws.segment_start = f64::NEG_INFINITY;
        advanced?;
        let mut run = self.run;
        run.statistics.events = run.events.iter().filter(|e| e.is_switch()).count();
        run.statistics.rhs_evaluations = self.ws.rhs_evaluations - self.rhs_evaluations_before;
        run.statistics.jacobian_evaluations = self.stepper.jacobian_evaluations();
        Ok(run)
    }

    fn advance_to_end(&mut self) -> Result<(), DynamicsError> {
        while self.at.t < self.t_end {
            self.advance().map_err(|e| self.diverged(e))?;
        }
        Ok(())
    }

    /// One attempt: a step accepted up to the next stop, a step ended on a
    /// switch, or a rejected step.
    fn advance(&mut self) -> Result<(), DynamicsError> {
        let t = self.at.t;
        let stop = self.stops.after(t);
        self.ws.segment_end = stop;
        if let Some(rest) = self.rest_step(stop) {
            return self.conclude(stop - t, stop, &rest);
        }
        let mut h_try = control::towards_stop(self.h, t, stop);
        let short = self.resume_h * GRAZING_STEP;
        // Not below the smallest step (just before a stop: that step then).
        if !self.grazing.is_empty() && short >= 2.0 * control::smallest_step(self.span, t) {
            h_try = h_try.min(short);
        }
        if h_try < control::smallest_step(self.span, t) {
            return Err(DynamicsError::StepSizeUnderflow {
                t,
                h: h_try,
                state: state_vec(&self.at.x),
            });
        }
        let Some(step) = self.attempt(h_try)? else {
            return Ok(());
        };
        self.conclude(h_try, stop, &step)
    }

    /// A step of `h_try` (s) that met the tolerances: ended on the first
    /// switch inside it, or accepted.
    fn conclude(
        &mut self,
        h_try: f64,
        stop: f64,
        step: &StepResult<N>,
    ) -> Result<(), DynamicsError> {
        let span = (self.at.t, h_try);
        match events::find(self.sys, self.ws, span, step, &self.at.mode, &self.grazing) {
            Some(switch) => self.switch(h_try, switch, step),
            None => self.accept(h_try, stop, step),
        }
    }

    /// The stretch to `stop` (s) as one step when the solution stays at
    /// rest over it: it starts at rest (q̇ = 0, as a static equilibrium
    /// does) on a road that stays level up to `stop`, no force reads the
    /// time itself, and the acceleration
    /// left there (the equilibrium's residual) would move it by less than
    /// [`REST_ERROR`] of the tolerances over the stretch. Explicit steps
    /// would take the stretch at their stability limit, nothing moving.
    fn rest_step(&self, stop: f64) -> Option<StepResult<N>> {
        let tol = self.stepper.tolerances()?;
        let (t, x) = (self.at.t, self.at.x);
        let h = stop - t;
        // At rest is the rare case: asked first, it spares the rest.
        let at_rest = x.qd.iter().all(|&v| v == 0.0) && self.grazing.is_empty() && h > 0.0;
        if !at_rest || !self.sys.road.level_after(t) || self.sys.depends_on_time() {
            return None;
        }
        let qdd = self.at.f.qd;
        let drift = State {
            q: qdd * (0.5 * h * h),
            qd: qdd * h,
        };
        let err = drift.scaled_rms(&x, &x, &tol);
        (err <= REST_ERROR).then_some(StepResult {
            x1: x,
            f1: self.at.f,
            err,
            dense: Dense::Rest(x),
        })
    }

    /// A step of `h_try` (s) whose result is finite and meets the
    /// tolerances, or `None` (rejected: the next size is set).
    fn attempt(&mut self, h_try: f64) -> Result<Option<StepResult<N>>, DynamicsError> {
        let step = match self.stepper.step(self.sys, self.ws, &self.at, h_try)? {
            Attempt::Done(step) => step,
            Attempt::NewtonFailed => {
                // A fresh Jacobian and a smaller step.
                self.run.statistics.rejected_steps += 1;
                self.stepper.refresh();
                self.h = h_try * NEWTON_SHRINK;
                if self.h < control::smallest_step(self.span, self.at.t) {
                    return Err(DynamicsError::NewtonFailure {
                        t: self.at.t,
                        h: self.h,
                        state: state_vec(&self.at.x),
                    });
                }
                return Ok(None);
            }
        };
        if !step.x1.is_finite() {
            self.run.statistics.rejected_steps += 1;
            self.h = h_try * FAC_MIN;
            if !self.stepper.adapts() {
                return Err(DynamicsError::FixedStepDiverged {
                    t: self.at.t,
                    step: h_try,
                    state: state_vec(&self.at.x),
                });
            }
            return Ok(None);
        }
        if self.stepper.adapts() && step.err > MAX_ERROR {
            self.run.statistics.rejected_steps += 1;
            self.stepper.rejected();
            self.h = control::after_rejection(h_try, step.err, self.stepper.order());
            return Ok(None);
        }
        Ok(Some(step))
    }

    /// A fixed step's non-finite right-hand side, wherever it shows (the
    /// step, a step repeated to a switch, an output row), is the step's
    /// fault (the state ran away), and said so; other errors pass.
    fn diverged(&self, e: DynamicsError) -> DynamicsError {
        match e {
            DynamicsError::NonFinite { .. } if !self.stepper.adapts() => {
                DynamicsError::FixedStepDiverged {
                    t: self.at.t,
                    step: self.h,
                    state: state_vec(&self.at.x),
                }
            }
            e => e,
        }
    }

    /// Ends the step of `h_try` (s) that gave `step` exactly at the
    /// `switch` found in it, and switches the branches there.
    fn switch(
        &mut self,
        h_try: f64,
        switch: Switch,
        step: &StepResult<N>,
    ) -> Result<(), DynamicsError> {
        let t = self.at.t;
        let t_event = t + switch.theta * h_try;
        let flips_back = self.last_switch == Some((t, switch.which.clone()));
        if t_event - t <= EVENT_TOL && flips_back && self.stepper.adapts() {
            // The indicators that just switched here would switch back at
            // once: a grazing point, where each branch carries the state
            // across to the other (the law's two sides agree at the
            // switch to within the state's rounding). A short step on
            // the current branches, these indicators not looked at, moves
            // off it; their sign then decides. (A fixed step that flips a
            // law back and forth is the step's fault, and said so below.)
            self.grazing = switch.which;
            self.resume_h = self.h;
            return Ok(());
        }
        if t_event - t > EVENT_TOL {
            let Some((theta, dense, x1)) = self.step_to_switch(step, &switch, h_try)? else {
                self.run.statistics.rejected_steps += 1;
                self.h = (t_event - t) * REDO_SHRINK;
                return Ok(());
            };
            let t_event = t + theta * h_try;
            let h_event = t_event - t;
            let mode = &self.at.mode;
            self.outputs
                .emit(t, h_event, &dense, t_event, mode, self.ws)?;
            let span = StepSpan {
                t,
                h: h_event,
                dense: &dense,
                x1: &x1,
                mode,
            };
            self.outputs.stepped(&span, self.ws)?;
            self.run.statistics.steps += 1;
            self.end_grazing();
            self.at.t = t_event;
            self.at.x = x1;
        }
        let t = self.at.t;
        events::apply(
            self.sys,
            &mut self.at.mode,
            &switch.which,
            t,
            &mut self.run.events,
        );
        self.run.switch_times.push(t);
        self.last_switch = Some((t, switch.which.clone()));
        if let Some(burst) = self.chatter.record(t) {
            return Err(self.chattering(t, switch.which[0], burst));
        }
        self.restart()
    }

    /// The error of a `burst` of switches ending at `t` (s), the last of
    /// indicator `i`.
    fn chattering(&self, t: f64, i: usize, burst: Burst) -> DynamicsError {
        let (e, _) = self.sys.indicator_owner(i);
        let element = self.sys.elements[e].channel().to_string();
        let state = state_vec(&self.at.x);
        // A fixed step that lets the state run away ends the same way;
        // say so rather than blame the force law.
        if self.stepper.adapts() {
            DynamicsError::Chattering {
                t,
                element,
                count: burst.count,
                window: burst.window,
                state,
            }
        } else {
            DynamicsError::FixedStepTooLarge {
                t,
                step: self.h,
                element,
                count: burst.count,
                state,
            }
        }
    }

    /// The step from the current point to the `switch` found in `step`
    /// (of `h_try`, s): where it ends (θ of `step`), its interpolant and
    /// its end. The part of `step`'s own interpolant where that is as
    /// accurate as the method (Dormand–Prince's quartic: the state the
    /// switch was located on, without a step again); otherwise the step
    /// repeated to end there, and where its end lies past the switching
    /// surface (by its own error, not the interpolant's), its length
    /// found anew on its end's indicator; `None` if a step fails its
    /// tolerances (or its Newton iteration).
    fn step_to_switch(
        &mut self,
        step: &StepResult<N>,
        switch: &Switch,
        h_try: f64,
    ) -> Result<Option<(f64, Dense<N>, State<N>)>, DynamicsError> {
        let theta = switch.theta;
        if let Some(part) = step.dense.part(theta) {
            // The state the switch was located on, bit for bit.
            return Ok(Some((theta, part, step.dense.at(theta))));
        }
        let Some(r) = self.repeated(theta, h_try)? else {
            return Ok(None);
        };
        if !self.stepper.adapts() {
            return Ok(Some((theta, r.dense, r.x1)));
        }
        let i = switch.which[0];
        let g = self.indicator_at(i, theta * h_try, &r.x1);
        if (g > 0.0) == self.at.mode[i] {
            return Ok(Some((theta, r.dense, r.x1)));
        }
        let Some((found, r)) = self.crossing_of_repeated(i, (theta, g, r), h_try)? else {
            return Ok(None);
        };
        Ok(Some((found, r.dense, r.x1)))
    }

    /// Indicator `i` at `h` (s) after the current point, in state `x`.
    fn indicator_at(&mut self, i: usize, h: f64, x: &State<N>) -> f64 {
        self.sys.indicators(self.ws, self.at.t + h, x);
        self.ws.indicators[i]
    }

    /// Where in [0, θ_hi] of a step of `h_try` (s) from the current point
    /// the step repeated to end there has indicator `i` first on its new
    /// side, as [`events::crossing`] finds a switch on an interpolant, and
    /// that step; `hi` is θ_hi, the indicator there and the step ending
    /// there. `None` if a step fails its tolerances.
    fn crossing_of_repeated(
        &mut self,
        i: usize,
        hi: (f64, f64, StepResult<N>),
        h_try: f64,
    ) -> Result<Option<(f64, StepResult<N>)>, DynamicsError> {
        let (theta_hi, g_hi, r_hi) = hi;
        let old = self.at.mode[i];
        let mut error = None;
        // The latest step ending on the new side: the bracket's end.
        let mut newest = (theta_hi, r_hi);
        let mut g = |theta: f64| {
            if theta == 0.0 {
                let x = self.at.x;
                return Some(self.indicator_at(i, 0.0, &x));
            }
            if theta == theta_hi {
                return Some(g_hi);
            }
            let r = match self.repeated(theta, h_try) {
                Ok(Some(r)) => r,
                Ok(None) => return None,
                Err(e) => {
                    error = Some(e);
                    return None;
                }
            };
            let g = self.indicator_at(i, theta * h_try, &r.x1);
            if (g > 0.0) != old {
                newest = (theta, r);
            }
            Some(g)
        };
        let found = events::crossing(&mut g, old, theta_hi, h_try);
        if let Some(e) = error {
            return Err(e);
        }
        match found {
            // The bracket's end moves only to new-side points: the newest.
            Some(b) if b == newest.0 => Ok(Some(newest)),
            Some(b) => Ok(self.repeated(b, h_try)?.map(|r| (b, r))),
            None => Ok(None),
        }
    }

    /// The step from the current point repeated to end at θ = `theta` of
    /// one of `h_try` (s); `None` if it fails its tolerances (or its
    /// Newton iteration).
    fn repeated(&mut self, theta: f64, h_try: f64) -> Result<Option<StepResult<N>>, DynamicsError> {
        // Its length as the switch's time gives it.
        let h = (self.at.t + theta * h_try) - self.at.t;
        Ok(match self.stepper.step(self.sys, self.ws, &self.at, h)? {
            Attempt::Done(r) if !self.stepper.adapts() || r.err <= MAX_ERROR => Some(r),
            _ => None,
        })
    }

    /// Accepts the step of `h_try` (s), which may end on `stop` (s).
    fn accept(&mut self, h_try: f64, stop: f64, step: &StepResult<N>) -> Result<(), DynamicsError> {
        let t = self.at.t;
        let mode = &self.at.mode;
        self.outputs
            .emit(t, h_try, &step.dense, t + h_try, mode, self.ws)?;
        let span = StepSpan {
            t,
            h: h_try,
            dense: &step.dense,
            x1: &step.x1,
            mode,
        };
        self.outputs.stepped(&span, self.ws)?;
        self.run.statistics.steps += 1;
        let reached_stop = (t + h_try - stop).abs() <= EVENT_TOL;
        self.at.t = if reached_stop { stop } else { t + h_try };
        self.at.x = step.x1;
        self.h = self.stepper.next_step(h_try, step.err);
        self.end_grazing();
        if reached_stop && self.at.t < self.t_end {
            self.run.events.push(Event::road_breakpoint(self.at.t));
            // The next stretch: the road from after the breakpoint.
            self.ws.segment_start = self.at.t;
            self.ws.segment_end = self.stops.after(self.at.t);
            self.restart()?;
        } else {
            self.at.f = step.f1;
        }
        Ok(())
    }

    /// After the short step off a grazing point: its indicators looked at
    /// again, the step size back to what it was before (at least).
    fn end_grazing(&mut self) {
        if !self.grazing.is_empty() {
            self.grazing.clear();
            self.h = self.h.max(self.resume_h);
        }
    }

    /// The right-hand side changed at the current point (a switch, a road
    /// breakpoint): its derivative afresh, no reuse of earlier steps, and
    /// the next step at most what the starting-step estimate gives for
    /// the new branch (the old branch's step, kept as it was, is often
    /// far too long for the new one: a tyre touching down).
    fn restart(&mut self) -> Result<(), DynamicsError> {
        self.at.f = self
            .sys
            .derivative(self.ws, self.at.t, &self.at.x, &self.at.mode)?;
        self.stepper.refresh();
        if self.stepper.adapts() {
            let fresh = self.stepper.first_step(self.sys, self.ws, &self.at)?;
            self.h = self.h.min(fresh);
        }
        Ok(())
    }
}

//! Time integration with event location.
//!
//! Three integrators share one driver: adaptive Dormand–Prince 5(4) with
//! dense output, fixed-step RK4, and the implicit SDIRK4 for stiff
//! settings. The driver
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

mod dense;
pub mod dopri5;
pub mod rk4;
pub mod sdirk4;

use serde::{Deserialize, Serialize};

pub use dense::Dense;

use crate::system::{state_vec, DynamicsError, System, Workspace};
use crate::{Model, State};

/// Which integrator, with its settings.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Integrator {
    /// Adaptive explicit Dormand–Prince 5(4).
    DormandPrince { rtol: f64, atol: f64 },
    /// Classic RK4 with a fixed step (s).
    Rk4 { step: f64 },
    /// Adaptive implicit SDIRK4 (L-stable), for stiff settings.
    Sdirk4 { rtol: f64, atol: f64 },
}

impl Default for Integrator {
    fn default() -> Integrator {
        Integrator::DormandPrince {
            rtol: 1e-7,
            atol: 1e-9,
        }
    }
}

impl Integrator {
    /// Why these settings cannot work, if they cannot.
    pub fn check(&self) -> Result<(), String> {
        match *self {
            Integrator::DormandPrince { rtol, atol } | Integrator::Sdirk4 { rtol, atol } => {
                if !(rtol > 0.0 && rtol < 1.0) {
                    return Err(format!("`rtol` must be between 0 and 1, got {rtol}"));
                }
                if !(atol > 0.0 && atol.is_finite()) {
                    return Err(format!("`atol` must be > 0, got {atol}"));
                }
            }
            Integrator::Rk4 { step } => {
                if !(step > 0.0 && step.is_finite()) {
                    return Err(format!("`step` must be > 0, got {step}"));
                }
            }
        }
        Ok(())
    }
}

/// One step's result.
pub struct StepResult<const N: usize> {
    pub x1: State<N>,
    /// The derivative at the end (with the step's mode).
    pub f1: State<N>,
    /// Scaled error estimate (0 for fixed-step methods).
    pub err: f64,
    pub dense: Dense<N>,
}

/// A switch of a force law, or a road breakpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time (s).
    pub t: f64,
    /// The element's output channel, or `road`.
    pub element: String,
    /// What happened, e.g. `lift-off`, `touch-down`, `hits positive stop`.
    pub what: String,
}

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

/// Receives the state at each output time, with the mode in force there.
pub type Observer<'a, const N: usize> =
    dyn FnMut(f64, &State<N>, &[bool], &mut Workspace<N>) -> Result<(), DynamicsError> + 'a;

const SAFETY: f64 = 0.9;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 5.0;
/// Event times are located to this absolute accuracy (s).
const EVENT_TOL: f64 = 1e-12;

/// Integrates from (t0, x0) to t_end, calling `observer` at each of the
/// sorted `outputs` in [t0, t_end].
#[allow(clippy::too_many_arguments)]
pub fn integrate<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t0: f64,
    x0: State<N>,
    t_end: f64,
    outputs: &[f64],
    integrator: Integrator,
    observer: &mut Observer<N>,
) -> Result<Run, DynamicsError> {
    integrator.check().map_err(DynamicsError::Setup)?;
    if !x0.is_finite() {
        return Err(DynamicsError::NonFinite {
            t: t0,
            what: "the initial state".into(),
            state: state_vec(&x0),
        });
    }
    let evals_before = ws.rhs_evaluations;
    let mut run = Run::default();
    let mut t = t0;
    let mut x = x0;
    let mut mode = sys.mode_at(ws, t, &x, false);
    let mut f = sys.derivative(ws, t, &x, &mode)?;
    let mut stops: Vec<f64> = sys
        .road
        .breakpoint_times(t0)
        .into_iter()
        .filter(|&s| s < t_end)
        .collect();
    stops.push(t_end);
    let mut stop_index = 0;
    let mut next_output = 0;
    while next_output < outputs.len() && outputs[next_output] <= t0 {
        if outputs[next_output] == t0 {
            observer(t0, &x, &mode, ws)?;
        }
        next_output += 1;
    }
    let (order, rtol, atol) = match integrator {
        Integrator::DormandPrince { rtol, atol } => (5.0, rtol, atol),
        Integrator::Sdirk4 { rtol, atol } => (4.0, rtol, atol),
        Integrator::Rk4 { .. } => (4.0, 0.0, 0.0),
    };
    let mut h = match integrator {
        Integrator::Rk4 { step } => step,
        _ => initial_step(sys, ws, t, &x, &f, &mode, order, rtol, atol)?,
    };
    let h_span = (t_end - t0).abs().max(1e-300);
    let mut recent_events: Vec<f64> = Vec::new();
    let mut jac = None;
    while t < t_end {
        while stop_index < stops.len() && stops[stop_index] <= t + EVENT_TOL {
            stop_index += 1;
        }
        let stop = stops.get(stop_index).copied().unwrap_or(t_end);
        let mut h_try = h.min(stop - t);
        // Do not leave a sliver before the stop.
        if stop - t - h_try < 1e-3 * h_try {
            h_try = stop - t;
        }
        if h_try < 1e-14 * h_span.max(t.abs()) {
            return Err(DynamicsError::StepSizeUnderflow {
                t,
                h: h_try,
                state: state_vec(&x),
            });
        }
        let attempt = match integrator {
            Integrator::DormandPrince { rtol, atol } => {
                Some(dopri5::step(sys, ws, t, &x, &f, h_try, &mode, rtol, atol)?)
            }
            Integrator::Rk4 { .. } => Some(rk4::step(sys, ws, t, &x, &f, h_try, &mode)?),
            Integrator::Sdirk4 { rtol, atol } => {
                if jac.is_none() {
                    jac = Some(sdirk4::jacobian(sys, ws, t, &x, &f, &mode)?);
                    run.statistics.jacobian_evaluations += 1;
                }
                match sdirk4::step(
                    sys,
                    ws,
                    t,
                    &x,
                    &f,
                    jac.as_ref().expect("set"),
                    h_try,
                    &mode,
                    rtol,
                    atol,
                )? {
                    sdirk4::Attempt::Done(s) => Some(s),
                    sdirk4::Attempt::NewtonFailed => None,
                }
            }
        };
        let Some(step) = attempt else {
            // Newton failed: a fresh Jacobian and a quarter of the step.
            run.statistics.rejected_steps += 1;
            jac = None;
            h = h_try * 0.25;
            if h < 1e-14 * h_span.max(t.abs()) {
                return Err(DynamicsError::NewtonFailure {
                    t,
                    h,
                    state: state_vec(&x),
                });
            }
            continue;
        };
        if !step.x1.is_finite() {
            run.statistics.rejected_steps += 1;
            h = h_try * FAC_MIN;
            if matches!(integrator, Integrator::Rk4 { .. }) {
                return Err(DynamicsError::NonFinite {
                    t: t + h_try,
                    what: "the state".into(),
                    state: state_vec(&x),
                });
            }
            continue;
        }
        let adaptive = !matches!(integrator, Integrator::Rk4 { .. });
        if adaptive && step.err > 1.0 {
            run.statistics.rejected_steps += 1;
            h = h_try * (SAFETY * step.err.powf(-1.0 / order)).max(FAC_MIN);
            continue;
        }
        // Did a force law switch within the step? The end and two interior
        // points of the dense output are checked, so that an indicator
        // that dips across zero and back within one step is not missed.
        let mut changed: Vec<usize> = Vec::new();
        let mut theta_hi = 1.0;
        if !mode.is_empty() {
            for theta in [1.0 / 3.0, 2.0 / 3.0, 1.0] {
                let xs = if theta == 1.0 {
                    step.x1
                } else {
                    step.dense.at(theta)
                };
                sys.indicators(ws, t + theta * h_try, &xs);
                changed = (0..mode.len())
                    .filter(|&i| (ws.indicators[i] > 0.0) != mode[i])
                    .collect();
                if !changed.is_empty() {
                    theta_hi = theta;
                    break;
                }
            }
        }
        if !changed.is_empty() {
            let (theta, which) = locate(sys, ws, t, h_try, theta_hi, &step.dense, &mode, &changed);
            let t_event = t + theta * h_try;
            if t_event - t > EVENT_TOL {
                // Repeat the step so that it ends exactly at the switch.
                let h_event = t_event - t;
                let redo = match integrator {
                    Integrator::DormandPrince { rtol, atol } => Some(dopri5::step(
                        sys, ws, t, &x, &f, h_event, &mode, rtol, atol,
                    )?),
                    Integrator::Rk4 { .. } => Some(rk4::step(sys, ws, t, &x, &f, h_event, &mode)?),
                    Integrator::Sdirk4 { rtol, atol } => match sdirk4::step(
                        sys,
                        ws,
                        t,
                        &x,
                        &f,
                        jac.as_ref().expect("set"),
                        h_event,
                        &mode,
                        rtol,
                        atol,
                    )? {
                        sdirk4::Attempt::Done(s) => Some(s),
                        sdirk4::Attempt::NewtonFailed => None,
                    },
                };
                let Some(redo) = redo.filter(|r| !adaptive || r.err <= 1.0) else {
                    run.statistics.rejected_steps += 1;
                    h = h_event * 0.5;
                    continue;
                };
                emit(
                    outputs,
                    &mut next_output,
                    t,
                    h_event,
                    &redo.dense,
                    &mode,
                    ws,
                    observer,
                    t_event,
                )?;
                run.statistics.steps += 1;
                t = t_event;
                x = redo.x1;
            }
            for &i in &which {
                mode[i] = !mode[i];
            }
            run.switch_times.push(t);
            for &i in &which {
                let (e, k) = sys.indicator_owner(i);
                let element = &sys.elements[e];
                if element.switch_matters(k, sys.element_mode(e, &mode)) {
                    let meaning = element.indicator_meaning(k);
                    run.events.push(Event {
                        t,
                        element: element.channel().to_string(),
                        what: (if mode[i] { meaning.1 } else { meaning.0 }).to_string(),
                    });
                }
            }
            recent_events.push(t);
            if recent_events.len() > 50 {
                recent_events.remove(0);
                let window = t - recent_events[0];
                if window < 1e-9 {
                    let (e, _) = sys.indicator_owner(which[0]);
                    return Err(DynamicsError::Chattering {
                        t,
                        element: sys.elements[e].channel().to_string(),
                        count: recent_events.len(),
                        window,
                        state: state_vec(&x),
                    });
                }
            }
            f = sys.derivative(ws, t, &x, &mode)?;
            jac = None;
            continue;
        }
        emit(
            outputs,
            &mut next_output,
            t,
            h_try,
            &step.dense,
            &mode,
            ws,
            observer,
            t + h_try,
        )?;
        run.statistics.steps += 1;
        let reached_stop = (t + h_try - stop).abs() <= EVENT_TOL;
        t = if reached_stop { stop } else { t + h_try };
        x = step.x1;
        if reached_stop && t < t_end {
            // The road's input is not smooth here: restart the derivative.
            run.events.push(Event {
                t,
                element: "road".into(),
                what: "profile breakpoint".into(),
            });
            f = sys.derivative(ws, t, &x, &mode)?;
            jac = None;
        } else {
            f = step.f1;
        }
        if adaptive {
            let fac = if step.err == 0.0 {
                FAC_MAX
            } else {
                (SAFETY * step.err.powf(-1.0 / order)).clamp(FAC_MIN, FAC_MAX)
            };
            h = h_try * fac;
            if matches!(integrator, Integrator::Sdirk4 { .. }) && !(0.5..=1.5).contains(&fac) {
                jac = None;
            }
        } else if let Integrator::Rk4 { step } = integrator {
            h = step;
        }
    }
    run.statistics.events = run.events.iter().filter(|e| e.element != "road").count();
    run.statistics.rhs_evaluations = ws.rhs_evaluations - evals_before;
    Ok(run)
}

/// Calls the observer at the outputs in (t, t_until].
#[allow(clippy::too_many_arguments)]
fn emit<const N: usize>(
    outputs: &[f64],
    next: &mut usize,
    t: f64,
    h: f64,
    dense: &Dense<N>,
    mode: &[bool],
    ws: &mut Workspace<N>,
    observer: &mut Observer<N>,
    t_until: f64,
) -> Result<(), DynamicsError> {
    while *next < outputs.len() && outputs[*next] <= t_until + EVENT_TOL * 0.5 {
        let to = outputs[*next];
        let theta = ((to - t) / h).clamp(0.0, 1.0);
        let x = dense.at(theta);
        observer(to, &x, mode, ws)?;
        *next += 1;
    }
    Ok(())
}

/// The earliest sign change of the `changed` indicators within the step
/// (they have changed by θ = `theta_hi`):
/// its θ (the side where the new sign holds) and every indicator that
/// changes there.
#[allow(clippy::too_many_arguments)]
fn locate<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    h: f64,
    theta_hi: f64,
    dense: &Dense<N>,
    mode: &[bool],
    changed: &[usize],
) -> (f64, Vec<usize>) {
    let g = |theta: f64, i: usize, ws: &mut Workspace<N>| {
        let x = dense.at(theta);
        sys.indicators(ws, t + theta * h, &x);
        ws.indicators[i]
    };
    let mut best = 1.0f64;
    let mut roots = Vec::new();
    for &i in changed {
        // Find where sign(g) first differs from the mode: Illinois.
        let old = mode[i];
        let side = |v: f64| (v > 0.0) == old;
        let (mut a, mut b) = (0.0f64, theta_hi);
        let mut ga = g(a, i, ws);
        if !side(ga) {
            // Already on the new side at the start (round-off at a switch).
            ga = if old {
                f64::MIN_POSITIVE
            } else {
                -f64::MIN_POSITIVE
            };
        }
        let mut gb = g(b, i, ws);
        let mut last = 0;
        for _ in 0..200 {
            if (b - a) * h <= EVENT_TOL {
                break;
            }
            let mut c = b - gb * (b - a) / (gb - ga);
            if c <= a || c >= b || !c.is_finite() {
                c = 0.5 * (a + b);
            }
            let gc = g(c, i, ws);
            if side(gc) {
                a = c;
                ga = gc;
                if last == 1 {
                    gb *= 0.5;
                }
                last = 1;
            } else {
                b = c;
                gb = gc;
                if last == -1 {
                    ga *= 0.5;
                }
                last = -1;
            }
        }
        roots.push((b, i));
        best = best.min(b);
    }
    let which = roots
        .iter()
        .filter(|(b, _)| (b - best) * h <= 2.0 * EVENT_TOL)
        .map(|&(_, i)| i)
        .collect();
    (best, which)
}

/// Hairer's starting step-size heuristic.
#[allow(clippy::too_many_arguments)]
fn initial_step<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    x: &State<N>,
    f: &State<N>,
    mode: &[bool],
    order: f64,
    rtol: f64,
    atol: f64,
) -> Result<f64, DynamicsError> {
    let d0 = x.scaled_rms(x, x, rtol, atol);
    let d1 = f.scaled_rms(x, x, rtol, atol);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let x1 = *x + *f * h0;
    let f1 = sys.derivative(ws, t + h0, &x1, mode)?;
    let d2 = (f1 - *f).scaled_rms(x, x, rtol, atol) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / order)
    };
    Ok((100.0 * h0).min(h1))
}

#[cfg(test)]
mod tests;

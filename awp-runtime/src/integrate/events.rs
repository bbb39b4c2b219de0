//! Switches of force laws within a step: their detection on the step's
//! dense output, their location (Illinois method), and their record.

use serde::{Deserialize, Serialize};

use super::dense::Dense;
use super::stepper::StepResult;
use crate::system::{System, Workspace};
use crate::Model;

/// Event times are located to this absolute accuracy (s); stops and
/// switches closer than this to the current time count as reached.
pub const EVENT_TOL: f64 = 1e-12;
/// Indicators whose crossings lie within this (s) of the earliest one
/// switch together with it.
const SIMULTANEOUS: f64 = 2.0 * EVENT_TOL;
/// Where in a step (as fractions θ of it) the indicators are checked: the
/// end and two interior points, so that an indicator that dips across zero
/// and back within one step is not missed.
const PROBES: [f64; 3] = [1.0 / 3.0, 2.0 / 3.0, 1.0];
/// Illinois iterations per crossing at most (each halves the bracket at
/// least as well as bisection every other iteration).
const MAX_ITERATIONS: usize = 200;
/// Illinois' factor on the retained end's value when the same end is kept
/// twice in a row.
const ILLINOIS: f64 = 0.5;
/// The element name of road breakpoint events.
pub const ROAD: &str = "road";

/// A switch of a force law, or a road breakpoint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Time (s).
    pub t: f64,
    /// The element's output channel, or `road`.
    pub element: String,
    /// What happened, e.g. `lift-off`, `touch-down`, `hits positive stop`.
    pub what: String,
    /// Which indicator of which element switched (none for a road
    /// breakpoint); not part of the event's written form.
    #[serde(skip)]
    pub switched: Option<Switched>,
}

/// Which indicator of which element crossed zero, and which way.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct Switched {
    /// Index of the element in `System::elements`.
    pub element: usize,
    /// Index of the indicator within the element.
    pub indicator: usize,
    /// From negative to positive.
    pub rising: bool,
}

impl Event {
    /// A breakpoint of the road's profiles at `t` (s), where the road's
    /// input is not smooth.
    pub fn road_breakpoint(t: f64) -> Event {
        Event {
            t,
            element: ROAD.into(),
            what: "profile breakpoint".into(),
            switched: None,
        }
    }

    /// Whether this is a switch of a force law (not a road breakpoint).
    pub fn is_switch(&self) -> bool {
        self.element != ROAD
    }
}

/// The earliest switch within a step.
pub struct Switch {
    /// Where, as a fraction of the step: the side where the new branch
    /// holds.
    pub theta: f64,
    /// Every indicator that changes sign there.
    pub which: Vec<usize>,
}

/// A step as seen by the indicators: from `t` (s) over `h` (s).
struct Span<'a, const N: usize> {
    t: f64,
    h: f64,
    dense: &'a Dense<N>,
}

/// The earliest switch within the step of size `h` (s) from `t` (s) that
/// gave `step`, with the branches `mode` frozen over it; `None` if no
/// indicator changed sign. The indicators `ignored` (at a grazing point,
/// see the driver) are not looked at.
pub fn find<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    (t, h): (f64, f64),
    step: &StepResult<N>,
    mode: &[bool],
    ignored: &[usize],
) -> Option<Switch> {
    let span = Span {
        t,
        h,
        dense: &step.dense,
    };
    let (theta_hi, changed) = detect(sys, ws, &span, &step.x1, mode, ignored)?;
    Some(locate(sys, ws, &span, theta_hi, mode, &changed))
}

/// The first probe where some indicators differ from `mode`, and those.
fn detect<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    span: &Span<N>,
    x1: &crate::State<N>,
    mode: &[bool],
    ignored: &[usize],
) -> Option<(f64, Vec<usize>)> {
    if mode.is_empty() {
        return None;
    }
    for theta in PROBES {
        let xs = if theta == 1.0 {
            *x1
        } else {
            span.dense.at(theta)
        };
        sys.indicators(ws, span.t + theta * span.h, &xs);
        let differs = |i: &usize| (ws.indicators[*i] > 0.0) != mode[*i] && !ignored.contains(i);
        // Asked first without collecting: almost every probe finds none.
        if (0..mode.len()).any(|i| differs(&i)) {
            return Some((theta, (0..mode.len()).filter(differs).collect()));
        }
    }
    None
}

/// The earliest sign change of the `changed` indicators within the step
/// (they have changed by θ = `theta_hi`).
fn locate<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    span: &Span<N>,
    theta_hi: f64,
    mode: &[bool],
    changed: &[usize],
) -> Switch {
    let mut best = 1.0f64;
    let mut roots = Vec::new();
    for &i in changed {
        let mut g = |theta: f64| {
            let x = span.dense.at(theta);
            sys.indicators(ws, span.t + theta * span.h, &x);
            Some(ws.indicators[i])
        };
        // The interpolant is there at every θ.
        let b = crossing(&mut g, mode[i], theta_hi, span.h).unwrap_or(theta_hi);
        roots.push((b, i));
        best = best.min(b);
    }
    let which = roots
        .iter()
        .filter(|(b, _)| (b - best) * span.h <= SIMULTANEOUS)
        .map(|&(_, i)| i)
        .collect();
    Switch { theta: best, which }
}

/// Where in [0, `theta_hi`] the sign of `g` first differs from `old`
/// (`true`: positive), by the Illinois method, to [`EVENT_TOL`] of a step
/// of size `h` (s): the bracket's end on the new side; `None` as soon as
/// `g` has no value.
pub(crate) fn crossing(
    g: &mut impl FnMut(f64) -> Option<f64>,
    old: bool,
    theta_hi: f64,
    h: f64,
) -> Option<f64> {
    let side = |v: f64| (v > 0.0) == old;
    let (mut a, mut b) = (0.0f64, theta_hi);
    let mut ga = g(a)?;
    if !side(ga) {
        // Already on the new side at the start (round-off at a switch).
        ga = if old {
            f64::MIN_POSITIVE
        } else {
            -f64::MIN_POSITIVE
        };
    }
    let mut gb = g(b)?;
    let mut last = 0;
    for _ in 0..MAX_ITERATIONS {
        if (b - a) * h <= EVENT_TOL {
            break;
        }
        let mut c = b - gb * (b - a) / (gb - ga);
        if c <= a || c >= b || !c.is_finite() {
            c = 0.5 * (a + b);
        }
        let gc = g(c)?;
        if side(gc) {
            a = c;
            ga = gc;
            if last == 1 {
                gb *= ILLINOIS;
            }
            last = 1;
        } else {
            b = c;
            gb = gc;
            if last == -1 {
                ga *= ILLINOIS;
            }
            last = -1;
        }
    }
    Some(b)
}

/// Flips the branches of the indicators `which` in `mode` at `t` (s) and
/// records the switches that change a force in `events`.
pub fn apply<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    mode: &mut [bool],
    which: &[usize],
    t: f64,
    events: &mut Vec<Event>,
) {
    for &i in which {
        mode[i] = !mode[i];
    }
    for &i in which {
        let (e, k) = sys.indicator_owner(i);
        let element = &sys.elements[e];
        if element.switch_matters(k, sys.element_mode(e, mode)) {
            let meaning = element.indicator_meaning(k);
            events.push(Event {
                t,
                element: element.channel().to_string(),
                what: (if mode[i] { meaning.1 } else { meaning.0 }).to_string(),
                switched: Some(Switched {
                    element: e,
                    indicator: k,
                    rising: mode[i],
                }),
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn illinois_finds_a_crossing_to_the_event_tolerance() {
        // g(θ) = θ − 0.3 over a 1 s step: positive → negative at θ = 0.3
        // when starting from the negative side (old = false).
        let mut g = |theta: f64| Some(theta - 0.3);
        let b = crossing(&mut g, false, 1.0, 1.0).unwrap();
        assert!(b >= 0.3 && b - 0.3 <= EVENT_TOL, "{b}");
        // A strongly curved indicator, from the positive side.
        let mut g = |theta: f64| Some((0.7f64 - theta).powi(3));
        let b = crossing(&mut g, true, 1.0, 1.0).unwrap();
        assert!(b >= 0.7 && b - 0.7 <= 1e-9, "{b}");
        // An indicator that cannot be evaluated ends the search at once.
        let mut calls = 0;
        let mut g = |theta: f64| {
            calls += 1;
            (theta < 0.5).then_some(theta - 0.3)
        };
        assert_eq!(crossing(&mut g, false, 1.0, 1.0), None);
        assert_eq!(calls, 2);
    }
}

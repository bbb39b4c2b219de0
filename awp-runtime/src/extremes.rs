//! The extremes of every output channel over the solution itself, not only
//! over the output samples.
//!
//! Each channel's smallest and largest value is tracked over the output
//! rows and the end of every accepted step (steps end exactly on every
//! switch of a force law, where a channel can have a kink). For each
//! extreme the steps whose closed span holds it are kept (its dense output
//! and its branches); at the end the extreme is refined inside them by a
//! golden-section search on the channel evaluated from the dense output.
//! So the extremes do not depend on the output rate, to the integration
//! accuracy.

use crate::integrate::Dense;
use crate::results::ChannelSummary;
use crate::State;

/// Golden-section iterations per kept step: the bracket shrinks to
/// 0.618^20 ≈ 7e-5 of the step.
const GOLDEN_ITERATIONS: usize = 20;
/// 1/φ, the golden section.
const INV_PHI: f64 = 0.618_033_988_749_894_9;
/// A point this close (s) to a step's end belongs to that step too.
const SPAN_TOL: f64 = 1e-12;

/// One accepted step: from `t` (s) over `h` (s), its dense output and its
/// branches.
#[derive(Clone, Debug)]
pub struct StepCopy<const N: usize> {
    pub t: f64,
    pub h: f64,
    pub dense: Dense<N>,
    pub mode: Vec<bool>,
}

/// One extreme of one channel so far.
#[derive(Clone, Debug)]
struct Extreme<const N: usize> {
    value: f64,
    t: f64,
    /// +1 for a maximum, −1 for a minimum: `sign·value` is maximised.
    sign: f64,
    /// The steps that hold it (at most two: it may be on their boundary).
    steps: Vec<StepCopy<N>>,
}

impl<const N: usize> Extreme<N> {
    fn new(sign: f64) -> Self {
        Extreme {
            value: f64::NAN,
            t: 0.0,
            sign,
            steps: Vec::new(),
        }
    }

    /// Whether `v` beats the extreme so far (a NaN never does; anything
    /// beats a start at NaN).
    fn beaten_by(&self, v: f64) -> bool {
        !v.is_nan() && (self.value.is_nan() || self.sign * v > self.sign * self.value)
    }

    fn offer(&mut self, t: f64, v: f64) {
        if self.beaten_by(v) {
            self.value = v;
            self.t = t;
            self.steps.clear();
        }
    }
}

/// The running extremes of the channels of a row (all but the first, the
/// time).
#[derive(Clone, Debug)]
pub struct Extremes<const N: usize> {
    /// Per channel after `t`: (min, max).
    channels: Vec<[Extreme<N>; 2]>,
}

impl<const N: usize> Extremes<N> {
    /// For rows of `width` values (the time first).
    pub fn new(width: usize) -> Self {
        Extremes {
            channels: (1..width)
                .map(|_| [Extreme::new(-1.0), Extreme::new(1.0)])
                .collect(),
        }
    }

    /// A row of values at time `row[0]` (s): an output, or a step's end.
    pub fn observe(&mut self, row: &[f64]) {
        let t = row[0];
        for (pair, &v) in self.channels.iter_mut().zip(&row[1..]) {
            for e in pair {
                e.offer(t, v);
            }
        }
    }

    /// An accepted step from `t` (s) over `h` (s), after its outputs and
    /// its end were observed: kept (a copy of its dense output and
    /// branches) for every extreme it holds.
    pub fn step(&mut self, t: f64, h: f64, dense: &Dense<N>, mode: &[bool]) {
        let mut copy: Option<StepCopy<N>> = None;
        for e in self.channels.iter_mut().flatten() {
            let holds = e.t >= t - SPAN_TOL && e.t <= t + h + SPAN_TOL;
            if holds && e.steps.len() < 2 {
                let c = copy.get_or_insert_with(|| StepCopy {
                    t,
                    h,
                    dense: dense.clone(),
                    mode: mode.to_vec(),
                });
                e.steps.push(c.clone());
            }
        }
    }

    /// Refines every extreme inside its steps, `row(step, θ)` giving the
    /// row at t + θ·h of a kept step; then the extremes by channel.
    pub fn finish<E>(
        mut self,
        mut row: impl FnMut(&StepCopy<N>, f64) -> Result<Vec<f64>, E>,
    ) -> Result<Vec<ChannelSummary>, E> {
        for (c, pair) in self.channels.iter_mut().enumerate() {
            for e in pair.iter_mut() {
                let steps = std::mem::take(&mut e.steps);
                for s in &steps {
                    let (t, v) = golden(e.sign, |theta| {
                        let r = row(s, theta)?;
                        Ok((r[0], r[c + 1]))
                    })?;
                    e.offer(t, v);
                }
            }
        }
        Ok(self
            .channels
            .iter()
            .map(|[lo, hi]| ChannelSummary {
                min: lo.value,
                t_min: lo.t,
                max: hi.value,
                t_max: hi.t,
            })
            .collect())
    }
}

/// The largest `sign·f` over θ ∈ [0, 1] that a golden-section search
/// finds, `f(θ)` giving (t, value): the best (t, value) it evaluated.
fn golden<E>(sign: f64, mut f: impl FnMut(f64) -> Result<(f64, f64), E>) -> Result<(f64, f64), E> {
    let (mut a, mut b) = (0.0, 1.0);
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    let mut best = if sign * fc.1 >= sign * fd.1 { fc } else { fd };
    for _ in 0..GOLDEN_ITERATIONS {
        if sign * fc.1 >= sign * fd.1 {
            (b, d, fd) = (d, c, fc);
            c = b - INV_PHI * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + INV_PHI * (b - a);
            fd = f(d)?;
        }
        for p in [fc, fd] {
            if sign * p.1 > sign * best.1 || best.1.is_nan() {
                best = p;
            }
        }
    }
    Ok(best)
}

/// The state of a kept step at θ.
pub fn state_at<const N: usize>(step: &StepCopy<N>, theta: f64) -> (f64, State<N>) {
    (step.t + theta * step.h, step.dense.at(theta))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn golden_section_finds_an_interior_peak() {
        // f(θ) = −(θ − 0.3)², t = 10θ: the peak 0 at θ = 0.3.
        let (t, v) = golden(1.0, |th| Ok::<_, ()>((10.0 * th, -(th - 0.3f64).powi(2)))).unwrap();
        assert!((t - 3.0).abs() < 1e-3 && v > -1e-8, "{t} {v}");
        // And a minimum.
        let (t, v) = golden(-1.0, |th| Ok::<_, ()>((th, (th - 0.8f64).powi(2) + 1.0))).unwrap();
        assert!((t - 0.8).abs() < 1e-4 && (v - 1.0).abs() < 1e-8, "{t} {v}");
    }

    #[test]
    fn extremes_between_samples_are_found_in_the_kept_steps() {
        // One channel c(t) = sin(t) sampled at t = 0, 1, 2, 3 (step ends),
        // the steps' "dense output" the exact state q = t.
        let step = |t: f64| StepCopy::<1> {
            t,
            h: 1.0,
            dense: Dense::Hermite {
                x0: State::zeros(),
                x1: State::zeros(),
                f0: State::zeros(),
                f1: State::zeros(),
                h: 1.0,
            },
            mode: vec![],
        };
        let mut x = Extremes::<1>::new(2);
        x.observe(&[0.0, 0.0]);
        for k in 0..3 {
            let t1 = k as f64 + 1.0;
            x.observe(&[t1, t1.sin()]);
            let s = step(k as f64);
            x.step(s.t, s.h, &s.dense, &s.mode);
        }
        let s = x
            .finish(|s, th| {
                let t = s.t + th * s.h;
                Ok::<_, ()>(vec![t, t.sin()])
            })
            .unwrap();
        // The samples' largest is sin(2) = 0.909; the solution's is 1 at π/2.
        assert!((s[0].max - 1.0).abs() < 1e-9, "{:?}", s[0]);
        assert!((s[0].t_max - std::f64::consts::FRAC_PI_2).abs() < 1e-4);
        assert_eq!((s[0].min, s[0].t_min), (0.0, 0.0));
    }
}

//! The extremes of every output channel over the solution itself, not only
//! over the output samples.
//!
//! Each channel's smallest and largest value is tracked over the output
//! rows and the end of every accepted step (steps end exactly on every
//! switch of a force law, where a channel can have a kink). For each
//! extreme the steps whose closed span holds it are kept (its dense output
//! and its branches); at the end the extreme is refined inside them: each
//! kept step sampled at SAMPLES + 1 points (for all channels at once), then
//! successive parabolic interpolation on the channel evaluated from the
//! dense output.
//! So the extremes do not depend on the output rate, to the integration
//! accuracy.

use std::cell::OnceCell;
use std::sync::Arc;

use crate::integrate::Dense;
use crate::results::ChannelSummary;
use crate::State;

/// Each kept step is sampled at this many equal intervals (every channel
/// at once), which brackets each extreme within 2/SAMPLES of the step.
const SAMPLES: usize = 4;
/// Parabolic-interpolation iterations per extreme and kept step at most
/// (fewer once [`CONVERGED`]): on a smooth channel the error in θ falls superlinearly from the bracket's
/// 2/SAMPLES of the step; the value's error goes as its square.
const PARABOLIC_ITERATIONS: usize = 6;
/// Parabolic interpolation stops once a vertex's value is within this
/// fraction of the best value so far: orders of magnitude below any
/// integration's accuracy, and about where rounding takes over.
const CONVERGED: f64 = 1e-12;
/// Golden-section iterations on the interval between a step's end and
/// its next sample, where an extreme next to the end is refined: the
/// bracket shrinks to 1/SAMPLES · 0.618^12 ≈ 8e-4 of the step.
const END_ITERATIONS: usize = 12;
/// Where an extreme at a step's end is checked from, as a fraction of
/// the interval to the next sample (1/[`SAMPLES`] of the step): when the
/// end beats this point, the extreme is taken at the end. A smooth
/// channel's extreme missed so lies within half of that of the end, and
/// above it by at most ½·|f''|·(END_PROBE·h / (2·SAMPLES))² for a step h.
const END_PROBE: f64 = 1e-3;
/// 1/φ, the golden section.
const INV_PHI: f64 = 0.618_033_988_749_894_9;
/// A parabola's vertex this close to its best point (relative to the
/// bracket) adds nothing: the search has converged.
const VERTEX_TOL: f64 = 1e-9;
/// A point this close (s) to a step's end belongs to that step too.
const SPAN_TOL: f64 = 1e-12;

/// A kept step by the bits of its start and size: its rows, once sampled,
/// serve every extreme it holds.
type StepKey = (u64, u64);

/// One accepted step: from `t` (s) over `h` (s), its dense output and its
/// branches.
#[derive(Clone, Debug)]
pub struct StepCopy<const N: usize> {
    pub t: f64,
    pub h: f64,
    pub dense: Dense<N>,
    pub mode: Vec<bool>,
}

/// What an extreme keeps beside its value and time: the steps to refine
/// it in.
#[derive(Clone, Debug)]
struct Kept<const N: usize> {
    /// The steps that hold it (at most two: it may be on their boundary).
    steps: Vec<Arc<StepCopy<N>>>,
    /// The steps (one, or two beside a step end) whose points predict a
    /// value inside (the vertex of the parabola through their best point
    /// and its neighbours) that beat the extreme seen, with that value: a
    /// peak between the points seen, above them, which the points alone
    /// would miss. Every such prediction is kept while it beats the
    /// extreme, so that one far off (a parabola through a kink) cannot
    /// push a real one out.
    predicted: Vec<(f64, Vec<Arc<StepCopy<N>>>)>,
}

/// An accepted step as [`Extremes::step`] is given it: from `t` (s) over
/// `h` (s), its dense output and branches.
#[derive(Clone, Copy)]
struct StepSpanRef<'a, const N: usize> {
    t: f64,
    h: f64,
    dense: &'a Dense<N>,
    mode: &'a [bool],
}

/// Makes the kept copies of the steps a prediction points at.
type Steps<'a, const N: usize> = &'a dyn Fn() -> Vec<Arc<StepCopy<N>>>;

impl<const N: usize> Kept<N> {
    const NONE: Kept<N> = Kept {
        steps: Vec::new(),
        predicted: Vec::new(),
    };

    /// Steps whose points predict the value `score` inside them, for an
    /// extreme of `sign` whose value is `best`: kept if it beats it (and
    /// the predictions that no longer do dropped).
    fn predict(&mut self, sign: f64, best: f64, score: f64, steps: Steps<N>) {
        if beats(sign, score, best) {
            self.predicted.retain(|(p, _)| beats(sign, *p, best));
            self.predicted.push((score, steps()));
        }
    }

    /// The steps to refine in: those that hold the extreme seen (of
    /// `sign`, value `best`), and those of the predictions that still beat
    /// it.
    fn take_steps(&mut self, sign: f64, best: f64) -> Vec<Arc<StepCopy<N>>> {
        let mut steps = std::mem::take(&mut self.steps);
        for (score, predicted) in std::mem::take(&mut self.predicted) {
            if !beats(sign, score, best) {
                continue;
            }
            for step in predicted {
                if !steps.iter().any(|s| s.t == step.t && s.h == step.h) {
                    steps.push(step);
                }
            }
        }
        steps
    }
}

/// The sign of extreme `i`: channel i / 2's minimum (−1, i even) or
/// maximum (+1, i odd); `sign·value` is maximised.
fn sign_of(i: usize) -> f64 {
    if i % 2 == 1 {
        1.0
    } else {
        -1.0
    }
}

/// Whether `v` beats `best` for an extreme of `sign` (a NaN never does;
/// anything beats a start at NaN).
fn beats(sign: f64, v: f64, best: f64) -> bool {
    !v.is_nan() && (best.is_nan() || sign * v > sign * best)
}

/// A value `v` at `t` (s) offered to one extreme of `sign`, its value,
/// time and kept steps: kept if it beats it. The steps kept so far still
/// hold it if it is at the same time (a channel that jumps at a switch,
/// its value with the new branches beating the old): the step that ends
/// there may hold the solution's extreme just before.
fn offer_to<const N: usize>(
    sign: f64,
    (value, t_best, kept): (&mut f64, &mut f64, &mut Kept<N>),
    t: f64,
    v: f64,
) {
    if beats(sign, v, *value) {
        if (t - *t_best).abs() > SPAN_TOL {
            kept.steps.clear();
        }
        *value = v;
        *t_best = t;
    }
}

/// The running extremes of the channels of a row (all but the first, the
/// time).
///
/// Extreme i is channel i / 2's minimum (i even) or maximum (i odd); its
/// value and time sit in arrays of their own, apart from the steps kept
/// for it, so that the loops run at every row and step read two arrays.
#[derive(Clone, Debug)]
pub struct Extremes<const N: usize> {
    /// Per extreme: the best value so far (NaN before any).
    value: Vec<f64>,
    /// Per extreme: the time (s) of its value.
    t: Vec<f64>,
    /// Per extreme: the steps to refine it in.
    kept: Vec<Kept<N>>,
    /// How many channels after `t` are the state (q, then q̇), refined
    /// from the dense output alone.
    from_state: usize,
    /// The rows seen since the last step (time first, one after the
    /// other), the last step's end row first.
    points: Vec<f64>,
    /// Scratch: the points of a step in time order.
    order: Vec<usize>,
    /// Scratch: per channel, the least and the largest of a step's points
    /// (their index in `order`, their value).
    best: Vec<[(usize, f64); 2]>,
    width: usize,
    /// Whether only the steps' ends are observed (a run without output
    /// rows): peaks are then predicted across two steps.
    steps_only: bool,
    /// The step before, in a run of steps only.
    previous: Option<StepCopy<N>>,
    /// Per channel, whether its extremes are kept (those of the others
    /// stay NaN).
    tracked: Vec<bool>,
}

impl<const N: usize> Extremes<N> {
    /// For rows of `width` values (the time first).
    pub fn new(width: usize) -> Self {
        let extremes = 2 * width.saturating_sub(1);
        Extremes {
            value: vec![f64::NAN; extremes],
            t: vec![0.0; extremes],
            kept: vec![Kept::NONE; extremes],
            from_state: 0,
            points: Vec::new(),
            order: Vec::new(),
            best: Vec::new(),
            width,
            steps_only: false,
            previous: None,
            tracked: vec![true; extremes / 2],
        }
    }

    /// Only the channels `tracked` (one flag per channel after `t`; those
    /// beyond, tracked) have their extremes kept, the others' left NaN:
    /// neither observed nor refined.
    pub fn tracking(mut self, tracked: Vec<bool>) -> Self {
        for (mine, t) in self.tracked.iter_mut().zip(tracked) {
            *mine = t;
        }
        self
    }

    /// The channels after `t`.
    fn channels(&self) -> usize {
        self.value.len() / 2
    }

    /// Only the steps' ends (and at a switch their starts) will be
    /// observed, no rows inside: the peaks between them are predicted
    /// across two steps ([`Self::step`]).
    pub fn steps_only(mut self) -> Self {
        self.steps_only = true;
        self
    }

    /// The 2·N channels after `t` are the state, q then q̇: their
    /// extremes are refined on the dense output alone, without rows.
    pub fn state_first(mut self) -> Self {
        self.from_state = (2 * N).min(self.channels());
        self
    }

    /// A value `v` at `t` (s) for extreme `i`: kept if it beats it
    /// ([`offer_to`]).
    fn offer(&mut self, i: usize, t: f64, v: f64) {
        offer_to(
            sign_of(i),
            (&mut self.value[i], &mut self.t[i], &mut self.kept[i]),
            t,
            v,
        );
    }

    /// A row of values at time `row[0]` (s): an output, or a step's end.
    pub fn observe(&mut self, row: &[f64]) {
        let t = row[0];
        self.points.extend_from_slice(&row[..self.width]);
        let Extremes {
            value,
            t: times,
            kept,
            tracked,
            ..
        } = self;
        let columns = row[1..].iter().zip(tracked.iter());
        let extremes = value
            .chunks_exact_mut(2)
            .zip(times.chunks_exact_mut(2))
            .zip(kept.chunks_exact_mut(2));
        for ((&v, &tracked), ((value, times), kept)) in columns.zip(extremes) {
            // Most rows beat neither extreme; a value below the minimum
            // cannot beat the maximum, nor one above the maximum the
            // minimum, unless that extreme is still NaN. The negated
            // tests are true for a NaN on either side (one comparison
            // each, where `v < lo || lo.is_nan()` is two); a NaN value
            // then beats neither.
            if !tracked {
                continue;
            }
            #[allow(clippy::neg_cmp_op_on_partial_ord)]
            let (below, above) = (!(v >= value[0]), !(v <= value[1]));
            if below {
                offer_to(-1.0, (&mut value[0], &mut times[0], &mut kept[0]), t, v);
            }
            if above {
                offer_to(1.0, (&mut value[1], &mut times[1], &mut kept[1]), t, v);
            }
        }
    }

    /// An accepted step from `t` (s) over `h` (s), after its outputs and
    /// its end were observed: kept (a copy of its dense output and
    /// branches) for every extreme it holds, and for every extreme whose
    /// best value inside it, predicted from its points, beats it.
    pub fn step(&mut self, t: f64, h: f64, dense: &Dense<N>, mode: &[bool]) {
        // One copy, made only if kept, shared by every extreme that keeps it.
        let shared = OnceCell::new();
        let copy = || {
            let step = || StepCopy {
                t,
                h,
                dense: dense.clone(),
                mode: mode.to_vec(),
            };
            Arc::clone(shared.get_or_init(|| Arc::new(step())))
        };
        for (i, (&te, kept)) in self.t.iter().zip(&mut self.kept).enumerate() {
            let holds = te >= t - SPAN_TOL && te <= t + h + SPAN_TOL;
            if holds && kept.steps.len() < 2 && self.tracked[i / 2] {
                kept.steps.push(copy());
            }
        }
        match self.steps_only {
            true => self.predict_across_steps(StepSpanRef { t, h, dense, mode }, &copy),
            false => self.predict_peaks(&|| vec![copy()]),
        }
    }

    /// The points seen since the last step in time order, as indices: of
    /// rows at the same time (the new branches at a switch) the later
    /// one.
    fn time_order(&mut self) -> Vec<usize> {
        let w = self.width;
        // The buffer is kept: a step's few points need no allocation.
        let mut order = std::mem::take(&mut self.order);
        order.clear();
        order.extend(0..self.points.len() / w);
        order.sort_by(|&a, &b| self.points[a * w].total_cmp(&self.points[b * w]));
        order.dedup_by(|later, earlier| {
            let same = self.points[*later * w] == self.points[*earlier * w];
            if same {
                *earlier = (*earlier).max(*later);
            }
            same
        });
        order
    }

    /// Keeps the last `keep` points of `order` (in time order, their
    /// indices increasing) as the first of the next step's, and the
    /// buffer `order`.
    fn keep_last(&mut self, order: Vec<usize>, keep: usize) {
        let w = self.width;
        let tail = &order[order.len().saturating_sub(keep)..];
        for (to, &from) in tail.iter().enumerate() {
            self.points.copy_within(from * w..(from + 1) * w, to * w);
        }
        self.points.truncate(tail.len() * w);
        self.order = order;
    }

    /// Offers each extreme the peak that the step's points predict, and
    /// keeps the step's last point as the next step's first.
    fn predict_peaks(&mut self, steps: Steps<N>) {
        let order = self.time_order();
        if order.len() == 3 {
            self.predict_from_three(&order, steps);
        } else if order.len() > 3 {
            self.predict_from_many(&order, steps);
        }
        self.keep_last(order, 1);
    }

    /// [`Self::predict_peaks`] of a run without output rows, whose steps
    /// have only their ends for points: each extreme is offered the peak
    /// that the last three step ends predict, inside the two steps
    /// between them (this one, `current`, and the one before). A peak
    /// inside one step shows so: one of its ends is the best of the three.
    /// Across a switch of the branches or a road breakpoint too, where a
    /// channel may kink or jump and a peak often follows (a tyre's impact
    /// on a curb): a prediction there far off costs refinement rows, never
    /// a wrong value, and pushes no other out.
    fn predict_across_steps(
        &mut self,
        current: StepSpanRef<N>,
        copy: &dyn Fn() -> Arc<StepCopy<N>>,
    ) {
        let order = self.time_order();
        let mut before = self.previous.take();
        if let (Some(b), 3) = (&before, order.len()) {
            // Copied only if a prediction keeps it, once for all.
            let kept = OnceCell::new();
            let steps = || vec![Arc::clone(kept.get_or_init(|| Arc::new(b.clone()))), copy()];
            self.predict_from_three(&order, &steps);
        }
        // This step is the next one's step before, in the same buffers.
        let b = before.get_or_insert_with(|| StepCopy {
            t: 0.0,
            h: 0.0,
            dense: current.dense.clone(),
            mode: Vec::new(),
        });
        (b.t, b.h) = (current.t, current.h);
        b.dense.clone_from(current.dense);
        b.mode.clear();
        b.mode.extend_from_slice(current.mode);
        self.previous = before;
        self.keep_last(order, 2);
    }

    /// [`Self::predict_peaks`] of three points in time order, where only a
    /// middle point beyond both ends can peak.
    fn predict_from_three(&mut self, order: &[usize], steps: Steps<N>) {
        let w = self.width;
        let Extremes {
            value,
            kept,
            points,
            tracked,
            ..
        } = self;
        let [a, m, b] = [0, 1, 2].map(|j| &points[order[j] * w..(order[j] + 1) * w]);
        let times = [a[0], m[0], b[0]];
        // The points' spacing is every channel's: points a rounding apart
        // predict no channel's peak.
        if !evenly_spread(&times.map(|t| (t, 0.0))) {
            return;
        }
        let n = tracked.len();
        let (a, m, b) = (&a[1..=n], &m[1..=n], &b[1..=n]);
        for c in (0..n).filter(|&c| tracked[c]) {
            let (a, m, b) = (a[c], m[c], b[c]);
            let i = match m {
                m if m > a && m > b => 2 * c + 1,
                m if m < a && m < b => 2 * c,
                _ => continue,
            };
            let sign = sign_of(i);
            let p = [
                (times[0], sign * a),
                (times[1], sign * m),
                (times[2], sign * b),
            ];
            if let Some(theta) = vertex(p) {
                kept[i].predict(sign, value[i], sign * parabola_at(p, theta), steps);
            }
        }
    }

    /// [`Self::predict_peaks`] of a step with more than three points, in
    /// time order `order`: each channel's least and largest point found
    /// in one pass over the points, the peak predicted only where that
    /// point lies inside the step.
    fn predict_from_many(&mut self, order: &[usize], steps: Steps<N>) {
        let w = self.width;
        let Extremes {
            value,
            kept,
            points,
            best,
            tracked,
            ..
        } = self;
        let channels = value.len() / 2;
        best.clear();
        best.resize(channels, [(0, f64::INFINITY), (0, f64::NEG_INFINITY)]);
        for (k, &j) in order.iter().enumerate() {
            for (b, &v) in best.iter_mut().zip(&points[j * w + 1..(j + 1) * w]) {
                if v < b[0].1 {
                    b[0] = (k, v);
                }
                if v > b[1].1 {
                    b[1] = (k, v);
                }
            }
        }
        let m = order.len();
        for (c, b) in best.iter().enumerate().filter(|&(c, _)| tracked[c]) {
            let at = |k: usize| (points[order[k] * w], points[order[k] * w + c + 1]);
            for (i, (k, _)) in [(2 * c, b[0]), (2 * c + 1, b[1])] {
                if k == 0 || k + 1 >= m {
                    continue;
                }
                if let Some(score) = predicted_peak(sign_of(i), k, m, at) {
                    kept[i].predict(sign_of(i), value[i], score, steps);
                }
            }
        }
    }

    /// The extremes in two halves, for two threads to refine: every other
    /// tracked channel in each (the other half's untracked there), and
    /// which channels the second half has ([`join_halves`]).
    pub fn split(self) -> (Extremes<N>, Extremes<N>, Vec<bool>) {
        let (mut first, mut second) = (self.clone(), self);
        let mut in_second = vec![false; first.tracked.len()];
        let tracked: Vec<usize> = (0..first.tracked.len())
            .filter(|&c| first.tracked[c])
            .collect();
        for (k, c) in tracked.into_iter().enumerate() {
            in_second[c] = k % 2 == 1;
            first.tracked[c] = !in_second[c];
            second.tracked[c] = in_second[c];
        }
        (first, second, in_second)
    }

    /// Refines every extreme inside its steps, `eval` giving the rows and
    /// channels at t + θ·h of a kept step; then the extremes by channel.
    ///
    /// Each kept step is sampled once at θ = k/[`SAMPLES`] for every
    /// channel at once; each extreme then starts from its best sample and
    /// its two neighbours and is refined by successive parabolic
    /// interpolation (one evaluation of its channel per iteration).
    pub fn finish<V: Evaluate<N>>(mut self, mut eval: V) -> Result<Vec<ChannelSummary>, V::Error> {
        // Each sampled step's SAMPLES + 1 rows, one after the other.
        let mut sampled: Vec<(StepKey, Vec<f64>)> = Vec::new();
        for i in 0..self.value.len() {
            if !self.tracked[i / 2] {
                continue;
            }
            let (c, sign) = (i / 2, sign_of(i));
            let from_state = c < self.from_state;
            for s in &self.kept[i].take_steps(sign, self.value[i]) {
                let at = |j: usize| j as f64 / SAMPLES as f64;
                let samples: Vec<(f64, f64, f64)> = if from_state {
                    // The state's samples from the dense output alone:
                    // the rows' values, without the rows.
                    (0..=SAMPLES)
                        .map(|j| {
                            let (t, x) = state_at(s, at(j));
                            (at(j), t, x.get(c))
                        })
                        .collect()
                } else {
                    let key = (s.t.to_bits(), s.h.to_bits());
                    let k = match sampled.iter().position(|(k, _)| *k == key) {
                        Some(k) => k,
                        None => {
                            let mut rows = Vec::with_capacity((SAMPLES + 1) * self.width);
                            for j in 0..=SAMPLES {
                                eval.append_row(s, at(j), &mut rows)?;
                            }
                            sampled.push((key, rows));
                            sampled.len() - 1
                        }
                    };
                    let rows = &sampled[k].1;
                    let w = rows.len() / (SAMPLES + 1);
                    (0..=SAMPLES)
                        .map(|j| (at(j), rows[j * w], rows[j * w + c + 1]))
                        .collect()
                };
                let (t, v) = parabolic(sign, &samples, |theta| {
                    if from_state {
                        let (t, x) = state_at(s, theta);
                        return Ok((t, x.get(c)));
                    }
                    eval.channel(s, theta, c)
                })?;
                self.offer(i, t, v);
            }
        }
        Ok((0..self.channels())
            .map(|c| ChannelSummary {
                min: self.value[2 * c],
                t_min: self.t[2 * c],
                max: self.value[2 * c + 1],
                t_max: self.t[2 * c + 1],
            })
            .collect())
    }
}

/// What [`Extremes::finish`] evaluates at θ of a kept step. A closure
/// `FnMut(&StepCopy, θ) -> Result<row, E>` is one, each channel taken
/// from its whole row.
pub trait Evaluate<const N: usize> {
    type Error;
    /// The whole row at θ (the time first, then every channel).
    fn row(&mut self, step: &StepCopy<N>, theta: f64) -> Result<Vec<f64>, Self::Error>;
    /// [`Evaluate::row`] appended to `out` (every row as long): an
    /// evaluator that keeps its row in a buffer of its own copies it
    /// there without allocating one.
    fn append_row(
        &mut self,
        step: &StepCopy<N>,
        theta: f64,
        out: &mut Vec<f64>,
    ) -> Result<(), Self::Error> {
        out.extend(self.row(step, theta)?);
        Ok(())
    }
    /// Channel `c` alone at θ: (t, value), the row's `c + 1`th entry.
    fn channel(
        &mut self,
        step: &StepCopy<N>,
        theta: f64,
        c: usize,
    ) -> Result<(f64, f64), Self::Error> {
        let r = self.row(step, theta)?;
        Ok((r[0], r[c + 1]))
    }
}

impl<const N: usize, E, F> Evaluate<N> for F
where
    F: FnMut(&StepCopy<N>, f64) -> Result<Vec<f64>, E>,
{
    type Error = E;
    fn row(&mut self, step: &StepCopy<N>, theta: f64) -> Result<Vec<f64>, E> {
        self(step, theta)
    }
}

/// The summaries of [`Extremes::split`]'s halves, each channel's from the
/// half that refined it (`in_second`).
pub fn join_halves(
    first: Vec<ChannelSummary>,
    second: Vec<ChannelSummary>,
    in_second: &[bool],
) -> Vec<ChannelSummary> {
    first
        .into_iter()
        .zip(second)
        .enumerate()
        .map(|(c, (a, b))| {
            if in_second.get(c) == Some(&true) {
                b
            } else {
                a
            }
        })
        .collect()
}

/// The largest `sign·f` that `n` points (t, value) of a step, in time
/// order (`at(k)`), predict inside it from their best one, `best`: the
/// vertex of the parabola through it and its two neighbours, when it has
/// both. Bounded: for a best point between its neighbours the vertex lies
/// at most 1/8 of the drop to them above it (equal spacing).
fn predicted_peak(
    sign: f64,
    best: usize,
    n: usize,
    at: impl Fn(usize) -> (f64, f64),
) -> Option<f64> {
    if best == 0 || best + 1 >= n {
        return None;
    }
    let p = [best - 1, best, best + 1].map(|k| (at(k).0, sign * at(k).1));
    if !evenly_spread(&p) {
        return None;
    }
    let theta = vertex(p)?;
    Some(sign * parabola_at(p, theta))
}

/// Neither gap between three points' times is below this fraction of
/// the other for a parabola through them to predict a peak: times a
/// rounding apart (a row at a switch, an output at a step's end) would
/// make its vertex shoot off.
const EVEN_SPACING: f64 = 1e-3;

/// Whether three points' times are spread evenly enough to predict from.
fn evenly_spread(p: &[(f64, f64); 3]) -> bool {
    let (d0, d1) = (p[1].0 - p[0].0, p[2].0 - p[1].0);
    d0 > EVEN_SPACING * d1 && d1 > EVEN_SPACING * d0
}

/// The parabola through three points (x, y), at x.
fn parabola_at(p: [(f64, f64); 3], x: f64) -> f64 {
    let [(a, fa), (b, fb), (c, fc)] = p;
    fa * (x - b) * (x - c) / ((a - b) * (a - c))
        + fb * (x - a) * (x - c) / ((b - a) * (b - c))
        + fc * (x - a) * (x - b) / ((c - a) * (c - b))
}

/// The largest `sign·f` of a channel inside a step, from its `samples`
/// (θ, t, value) at evenly spaced θ: the best sample and its neighbours
/// bracket the extreme, and successive parabolic interpolation refines
/// it, `f(θ)` giving (t, value). Returns (t, value) of the best point
/// evaluated, never worse than the best sample.
fn parabolic<E>(
    sign: f64,
    samples: &[(f64, f64, f64)],
    mut f: impl FnMut(f64) -> Result<(f64, f64), E>,
) -> Result<(f64, f64), E> {
    let score = |p: &(f64, f64, f64)| {
        if p.2.is_nan() {
            f64::NEG_INFINITY
        } else {
            sign * p.2
        }
    };
    let Some(best) =
        (0..samples.len()).max_by(|&a, &b| score(&samples[a]).total_cmp(&score(&samples[b])))
    else {
        return Ok((0.0, f64::NAN));
    };
    let mut found = (samples[best].1, samples[best].2);
    if best == 0 || best + 1 == samples.len() {
        // At an end of the step: the extreme is there (a kink at a switch,
        // or the channel monotone into the end) or just inside, between
        // the end and the next sample, where the neighbouring step (whose
        // best sample is the same end) cannot look. A point just inside
        // tells which: only if it beats the end, a golden-section search
        // of that interval.
        let inner = if best == 0 { 1 } else { best - 1 };
        let (end, next) = (samples[best].0, samples[inner].0);
        let (t, v) = f(end + END_PROBE * (next - end))?;
        let inside_beats_end = sign * v > sign * found.1;
        if !inside_beats_end {
            return Ok(found);
        }
        found = (t, v);
        return golden(sign, end.min(next), end.max(next), found, f);
    }
    let mut p = [samples[best - 1], samples[best], samples[best + 1]];
    for _ in 0..PARABOLIC_ITERATIONS {
        let Some(theta) = vertex(p.map(|(th, _, v)| (th, sign * v))) else {
            break;
        };
        let (t, v) = f(theta)?;
        if !(sign * v).is_finite() {
            break;
        }
        let before = found.1;
        if sign * v > sign * found.1 {
            found = (t, v);
        }
        // The vertex's value is the best one's to rounding: converged
        // (on a smooth channel the next vertex gains far less still).
        if (v - before).abs() <= CONVERGED * before.abs() {
            break;
        }
        let new = (theta, t, v);
        p = match (sign * v > sign * p[1].2, theta < p[1].0) {
            (true, true) => [p[0], new, p[1]],
            (true, false) => [p[1], new, p[2]],
            (false, true) => [new, p[1], p[2]],
            (false, false) => [p[0], p[1], new],
        };
    }
    Ok(found)
}

/// The largest `sign·f` on [a, b] by golden-section search, starting
/// from `found` (t, value); never worse than it.
fn golden<E>(
    sign: f64,
    mut a: f64,
    mut b: f64,
    mut found: (f64, f64),
    mut f: impl FnMut(f64) -> Result<(f64, f64), E>,
) -> Result<(f64, f64), E> {
    let mut c = b - INV_PHI * (b - a);
    let mut d = a + INV_PHI * (b - a);
    let (mut fc, mut fd) = (f(c)?, f(d)?);
    for _ in 0..END_ITERATIONS {
        for p in [fc, fd] {
            if sign * p.1 > sign * found.1 {
                found = p;
            }
        }
        if sign * fc.1 >= sign * fd.1 {
            (b, d, fd) = (d, c, fc);
            c = b - INV_PHI * (b - a);
            fc = f(c)?;
        } else {
            (a, c, fc) = (c, d, fd);
            d = a + INV_PHI * (b - a);
            fd = f(d)?;
        }
    }
    for p in [fc, fd] {
        if sign * p.1 > sign * found.1 {
            found = p;
        }
    }
    Ok(found)
}

/// The θ of the vertex of the parabola through three points (θ, score)
/// whose middle one scores highest, if it lies strictly inside them and
/// not on one of them.
fn vertex(p: [(f64, f64); 3]) -> Option<f64> {
    let [(a, fa), (b, fb), (c, fc)] = p;
    let num = (b - a).powi(2) * (fb - fc) - (b - c).powi(2) * (fb - fa);
    let den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
    if den == 0.0 || !den.is_finite() {
        return None;
    }
    let theta = b - 0.5 * num / den;
    let width = c - a;
    (theta > a && theta < c && (theta - b).abs() > VERTEX_TOL * width).then_some(theta)
}

/// The state of a kept step at θ.
pub fn state_at<const N: usize>(step: &StepCopy<N>, theta: f64) -> (f64, State<N>) {
    (step.t + theta * step.h, step.dense.at(theta))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A step [t, t + 1] of one coordinate with the branches `mode`, its
    /// dense output zero (the tests' channels are functions of time).
    fn unit_step(t: f64, mode: Vec<bool>) -> StepCopy<1> {
        StepCopy {
            t,
            h: 1.0,
            dense: Dense::Hermite {
                x0: State::zeros(),
                x1: State::zeros(),
                f0: State::zeros(),
                f1: State::zeros(),
                h: 1.0,
            },
            mode,
        }
    }

    /// A channel `f` of θ sampled as a kept step is, (θ, t, value), over
    /// a step of 10 s from t = 0.
    fn samples(f: &dyn Fn(f64) -> f64) -> Vec<(f64, f64, f64)> {
        (0..=SAMPLES)
            .map(|j| {
                let th = j as f64 / SAMPLES as f64;
                (th, 10.0 * th, f(th))
            })
            .collect()
    }

    #[test]
    fn parabolic_interpolation_stops_once_a_vertex_gains_nothing() {
        // A smooth minimum that no parabola fits exactly: cosh(4(θ − 0.77)),
        // 1 at θ = 0.77. Its vertices converge superlinearly, and the
        // iteration stops before its limit once one is the best value to
        // CONVERGED.
        let g = |th: f64| (4.0 * (th - 0.77f64)).cosh();
        let mut evaluations = Vec::new();
        let (t, v) = parabolic(-1.0, &samples(&g), |th| {
            evaluations.push(g(th));
            Ok::<_, ()>((10.0 * th, g(th)))
        })
        .unwrap();
        assert!(
            (t - 7.7).abs() < 1e-5 && (v - 1.0).abs() <= CONVERGED,
            "{t} {v}"
        );
        let n = evaluations.len();
        assert!(n < PARABOLIC_ITERATIONS, "{n} evaluations: {evaluations:?}");
        assert!(n >= 3, "converged too soon to tell: {evaluations:?}");
        // It stopped on a vertex that gained less than CONVERGED, after
        // ones that gained more (each vertex here improves on the one
        // before, so its gain is over the best so far, as the rule has it).
        let gain = |k: usize| (evaluations[k - 1] - evaluations[k]).abs();
        assert!(gain(n - 1) <= CONVERGED * v, "{evaluations:?}");
        assert!(gain(n - 2) > CONVERGED * v, "{evaluations:?}");
    }

    #[test]
    fn parabolic_interpolation_finds_an_interior_peak() {
        // f(θ) = −(θ − 0.3)², t = 10θ: the peak 0 at θ = 0.3.
        let f = |th: f64| -(th - 0.3f64).powi(2);
        let (t, v) = parabolic(1.0, &samples(&f), |th| Ok::<_, ()>((10.0 * th, f(th)))).unwrap();
        assert!((t - 3.0).abs() < 1e-9 && v > -1e-18, "{t} {v}");
        // A minimum of a non-parabolic channel: cosh(4(θ − 0.77)).
        let g = |th: f64| (4.0 * (th - 0.77f64)).cosh();
        let (t, v) = parabolic(-1.0, &samples(&g), |th| Ok::<_, ()>((10.0 * th, g(th)))).unwrap();
        assert!((t - 7.7).abs() < 1e-4 && (v - 1.0).abs() < 1e-9, "{t} {v}");
        // An extreme at the step's end (monotone) stays the sample there.
        let h = |th: f64| th;
        let (t, v) = parabolic(1.0, &samples(&h), |th| Ok::<_, ()>((10.0 * th, h(th)))).unwrap();
        assert_eq!((t, v), (10.0, 1.0));
        // One just inside, between the end and the next sample, is found:
        // −(θ − 0.05)², the best sample at θ = 0.
        let k = |th: f64| -(th - 0.05f64).powi(2);
        let (t, v) = parabolic(1.0, &samples(&k), |th| Ok::<_, ()>((10.0 * th, k(th)))).unwrap();
        assert!((t - 0.5).abs() < 1e-2 && v > -1e-6, "{t} {v}");
    }

    #[test]
    fn an_extreme_just_before_a_switch_is_found_when_the_new_branch_beats_the_old() {
        // A channel (t − 0.8)² + 0.1 on the step [0, 1] (its minimum 0.1
        // at 0.8, 0.14 at the step's end), which jumps at the switch at
        // t = 1 to 0.12 + (t − 1) on the step [1, 2]: the rows' least value
        // is the new branch's 0.12 at t = 1, the solution's 0.1 before it.
        let step = |t: f64, branch: bool| unit_step(t, vec![branch]);
        let value = |t: f64, branch: bool| match branch {
            false => (t - 0.8).powi(2) + 0.1,
            true => 0.12 + (t - 1.0),
        };
        let mut x = Extremes::<1>::new(2);
        x.observe(&[0.0, value(0.0, false)]);
        let a = step(0.0, false);
        x.observe(&[1.0, value(1.0, false)]);
        x.step(a.t, a.h, &a.dense, &a.mode);
        let b = step(1.0, true);
        x.observe(&[1.0, value(1.0, true)]);
        x.observe(&[2.0, value(2.0, true)]);
        x.step(b.t, b.h, &b.dense, &b.mode);
        let s = x
            .finish(|s: &StepCopy<1>, th: f64| {
                let t = s.t + th * s.h;
                Ok::<_, ()>(vec![t, value(t, s.mode[0])])
            })
            .unwrap();
        assert!((s[0].min - 0.1).abs() < 1e-9, "{:?}", s[0]);
        assert!((s[0].t_min - 0.8).abs() < 1e-4, "{:?}", s[0]);
    }

    #[test]
    fn halves_refined_apart_and_joined_are_the_whole() {
        // Four channels over two steps, peaks inside the steps; the third
        // untracked. Each half refines every other tracked channel; joined,
        // every figure is the unsplit refinement's, bit for bit.
        let f = |c: usize, t: f64| ((c + 1) as f64 * 1.7 * t + c as f64).sin() + 0.1 * c as f64;
        let row = |t: f64| {
            let mut r = vec![t];
            r.extend((0..4).map(|c| f(c, t)));
            r
        };
        let build = || {
            let mut x = Extremes::<1>::new(5).tracking(vec![true, true, false, true]);
            x.observe(&row(0.0));
            for k in 0..2 {
                let s = unit_step(k as f64, vec![]);
                x.observe(&row(k as f64 + 0.5));
                x.observe(&row(k as f64 + 1.0));
                x.step(s.t, s.h, &s.dense, &s.mode);
            }
            x
        };
        let refine = |x: Extremes<1>| {
            x.finish(|s: &StepCopy<1>, th: f64| Ok::<_, ()>(row(s.t + th * s.h)))
                .unwrap()
        };
        let whole = refine(build());
        let (first, second, in_second) = build().split();
        assert_eq!(in_second, vec![false, true, false, false]);
        let joined = join_halves(refine(first), refine(second), &in_second);
        assert_eq!(format!("{joined:?}"), format!("{whole:?}"));
        assert!(whole[2].min.is_nan() && whole[0].max.is_finite() && whole[3].min.is_finite());
    }

    #[test]
    fn state_channels_are_refined_on_the_dense_output_without_rows() {
        // One coordinate: q(θ) the cubic Hermite from q = 0, q̇ = 1 to
        // q = 0.3, q̇ = −1 over the step [0, 1], its maximum inside and
        // off the samples; no row is asked for, the samples too coming
        // from the dense output.
        let st = |q: f64, qd: f64| State {
            q: [q].into(),
            qd: [qd].into(),
        };
        let dense = Dense::Hermite {
            x0: st(0.0, 1.0),
            x1: st(0.3, -1.0),
            f0: st(1.0, 0.0),
            f1: st(-1.0, 0.0),
            h: 1.0,
        };
        let mut x = Extremes::<1>::new(3).state_first();
        let end = dense.at(1.0);
        x.observe(&[0.0, 0.0, 1.0]);
        x.observe(&[1.0, end.q[0], end.qd[0]]);
        x.step(0.0, 1.0, &dense, &[]);
        let mut rows = 0;
        let s = x
            .finish(|s: &StepCopy<1>, th: f64| {
                rows += 1;
                let (t, x) = state_at(s, th);
                Ok::<_, ()>(vec![t, x.q[0], x.qd[0]])
            })
            .unwrap();
        let best = (0..=100_000)
            .map(|k| dense.at(k as f64 / 1e5).q[0])
            .fold(f64::MIN, f64::max);
        assert!((s[0].max - best).abs() < 1e-9, "{} vs {best}", s[0].max);
        assert_eq!(rows, 0);
    }

    #[test]
    fn a_peak_between_a_steps_points_below_another_steps_is_found() {
        // Step A = [0, 1] holds a peak 1 at t = 0.35, seen only at its
        // points t = 0, 0.5, 1 (0.57, 0.895, 0.26); step B = [1, 2] one of
        // 0.9 at t = 1.5, seen there exactly. The points' best is B's;
        // A's parabola predicts 0.92, more than it, so A is refined too.
        let f = |t: f64| {
            if t <= 1.0 {
                0.2 + 0.8 * (-((t - 0.35) / 0.4).powi(2)).exp()
            } else {
                0.9 - 0.7 * (2.0 * (t - 1.5)).powi(2)
            }
        };
        let step = |t: f64| unit_step(t, vec![]);
        let mut x = Extremes::<1>::new(2);
        x.observe(&[0.0, f(0.0)]);
        for k in 0..2 {
            let s = step(k as f64);
            for t in [s.t + 0.5, s.t + 1.0] {
                x.observe(&[t, f(t)]);
            }
            x.step(s.t, s.h, &s.dense, &s.mode);
        }
        let s = x
            .finish(|s: &StepCopy<1>, th: f64| {
                let t = s.t + th * s.h;
                Ok::<_, ()>(vec![t, f(t)])
            })
            .unwrap();
        assert!((s[0].max - 1.0).abs() < 1e-6, "{:?}", s[0]);
        assert!((s[0].t_max - 0.35).abs() < 1e-3, "{:?}", s[0]);
    }

    #[test]
    fn with_only_step_ends_a_peak_inside_a_step_below_another_end_is_found() {
        // Steps of 1 s from 0 to 4; a channel with a peak 1 at t = 1.4,
        // inside the step [1, 2] whose ends (0.92, 0.82) lie below the
        // value 0.95 seen at the end t = 3 of another step. The three ends
        // at 0, 1, 2 predict the peak; the steps beside the middle one are
        // refined.
        let f = |t: f64| {
            let first = 1.0 - 0.5 * (t - 1.4).powi(2);
            let second = 0.95 - 0.5 * (t - 3.0).powi(2);
            first.max(second)
        };
        let run = |steps_only: bool| {
            let mut x = Extremes::<1>::new(2);
            if steps_only {
                x = x.steps_only();
            }
            x.observe(&[0.0, f(0.0)]);
            for k in 0..4 {
                let s = unit_step(k as f64, vec![]);
                x.observe(&[s.t + 1.0, f(s.t + 1.0)]);
                x.step(s.t, s.h, &s.dense, &s.mode);
            }
            x.finish(|s: &StepCopy<1>, th: f64| {
                let t = s.t + th * s.h;
                Ok::<_, ()>(vec![t, f(t)])
            })
            .unwrap()
            .remove(0)
        };
        let found = run(true);
        assert!((found.max - 1.0).abs() < 1e-9, "{found:?}");
        assert!((found.t_max - 1.4).abs() < 1e-4, "{found:?}");
        // Without the prediction across steps only the end's 0.95 and the
        // steps beside it would be looked into.
        let missed = run(false);
        assert!(missed.max < 0.96, "{missed:?}");
    }

    #[test]
    fn with_only_step_ends_a_prediction_across_a_kink_pushes_no_real_one_out() {
        // A channel rising to 1 at t = 1, where the branches switch and it
        // falls steeply (to 0.2 at 1.002); later a peak 1.05 at t = 3.4
        // inside the step [3, 4], whose ends (0.97, 0.87) lie below the 1
        // seen at t = 1. The three ends 0, 1, 1.002 across the kink
        // predict a peak of about 100, far off; the real one is kept and
        // found beside it.
        let g = |t: f64| 1.05 - 0.5 * (t - 3.4).powi(2);
        let value = |t: f64, start: f64| match start {
            s if s < 1.0 => t,
            s if s < 1.001 => 1.0 - 400.0 * (t - 1.0),
            _ => g(t),
        };
        let step = |t: f64, h: f64, branch: bool| StepCopy {
            h,
            ..unit_step(t, vec![branch])
        };
        let mut x = Extremes::<1>::new(2).steps_only();
        x.observe(&[0.0, 0.0]);
        let a = step(0.0, 1.0, false);
        x.observe(&[1.0, 1.0]);
        x.step(a.t, a.h, &a.dense, &a.mode);
        // The switch: the start's row with the new branches, then the end.
        let b = step(1.0, 0.002, true);
        x.observe(&[1.0, 1.0]);
        x.observe(&[1.002, 0.2]);
        x.step(b.t, b.h, &b.dense, &b.mode);
        for (t0, t1) in [(1.002, 2.0), (2.0, 3.0), (3.0, 4.0), (4.0, 5.0)] {
            let s = step(t0, t1 - t0, true);
            x.observe(&[t1, g(t1)]);
            x.step(s.t, s.h, &s.dense, &s.mode);
        }
        let found = x
            .finish(|s: &StepCopy<1>, th: f64| {
                let t = s.t + th * s.h;
                Ok::<_, ()>(vec![t, value(t, s.t)])
            })
            .unwrap()
            .remove(0);
        assert!((found.max - 1.05).abs() < 1e-9, "{found:?}");
        assert!((found.t_max - 3.4).abs() < 1e-4, "{found:?}");
    }

    #[test]
    fn extremes_between_samples_are_found_in_the_kept_steps() {
        // One channel c(t) = sin(t) sampled at t = 0, 1, 2, 3 (step ends),
        // the steps' "dense output" the exact state q = t.
        let step = |t: f64| unit_step(t, vec![]);
        let mut x = Extremes::<1>::new(2);
        x.observe(&[0.0, 0.0]);
        for k in 0..3 {
            let t1 = k as f64 + 1.0;
            x.observe(&[t1, t1.sin()]);
            let s = step(k as f64);
            x.step(s.t, s.h, &s.dense, &s.mode);
        }
        let s = x
            .finish(|s: &StepCopy<1>, th: f64| {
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

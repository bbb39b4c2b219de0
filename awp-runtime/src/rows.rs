//! A run's output rows as the integration passes them, and what is kept
//! from them on the way (extremes, deepest tyre deflections, the least
//! stability margin): on the integration's thread, or on a worker thread
//! beside it, the integration handing the worker the states and steps.
//!
//! Rows are independent of each other and of the integration, which only
//! needs the states: on a machine with two cores the worker computes the
//! output rows and the rows at the steps' ends and keeps the extremes while
//! the integration goes on, the integration's thread keeping the sink and
//! evaluating output rows itself whenever the worker falls behind (its
//! queue full) instead of waiting. Both ways give the same rows, bit for
//! bit, in the same order.

use std::mem;
use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{channel, sync_channel, Receiver, Sender, SyncSender, TrySendError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use crate::extremes::Extremes;
use crate::integrate::{Dense, Monitor, Run, StepSpan};
use crate::pins::{update_pin_reactions, PinScratch, PIN_COMPONENTS};
use crate::results::RowSink;
use crate::stability::Support;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

/// Rows handed to the sink at a time (about 55 kB for the reference
/// machine's 27 channels).
const ROW_BLOCK: usize = 256;

/// Integration calls (outputs and steps) handed to the row worker at a
/// time: enough that the hand-over (a wake-up of the worker, some
/// microseconds) costs little beside the rows, few enough that the worker
/// starts early.
const CALL_BATCH: usize = 128;

/// Batches of calls the integration may be ahead of the row worker: it
/// waits beyond, so the calls in flight stay a few hundred kB.
const CALLS_AHEAD: usize = 8;

/// Batches waiting for the row worker from which on the integration's
/// thread evaluates output rows itself rather than queue more. Waiting
/// for a full queue ([`CALLS_AHEAD`]) left the worker up to a thousand
/// calls to finish alone after the integration: the reference curb's run
/// in process took 8.3–9.1 ms (medians of 60, five rounds; best 5.5–6.0)
/// against 6.2–7.5 ms (best 5.1–5.6) at two.
const HELP_WHEN_QUEUED: usize = 2;

/// Output rows below which a run computes them on its own thread: a
/// worker's start (some tens of microseconds) would cost more than it
/// saves.
const MIN_ROWS_FOR_WORKER: usize = 500;

/// Which thread computes a run's output rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RowThread {
    /// A worker beside the integration when the machine has more than one
    /// core and the run has rows to keep, at least [`MIN_ROWS_FOR_WORKER`]
    /// of them; the integration's thread otherwise.
    #[default]
    Auto,
    /// The integration's own thread.
    Same,
    /// A worker thread beside the integration, whatever the machine.
    Worker,
}

impl RowThread {
    /// Whether a run of `rows` output rows into a sink that keeps them
    /// (`wanted`) computes them on a worker.
    pub fn uses_worker(self, rows: usize, wanted: bool) -> bool {
        match self {
            RowThread::Same => false,
            RowThread::Worker => wanted,
            RowThread::Auto => wanted && rows >= MIN_ROWS_FOR_WORKER && cores() > 1,
        }
    }
}

/// The machine's cores, asked once per process (the standard library
/// reads the cgroup quota files each time).
fn cores() -> usize {
    static CORES: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *CORES.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// One output row at (t, x) with the branches `mode`; returns the largest
/// |axial pin moment| too.
pub fn output_row<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    pins: &mut PinScratch<N>,
    t: f64,
    x: &State<N>,
    mode: &[bool],
    row: &mut Vec<f64>,
) -> Result<f64, DynamicsError> {
    row.clear();
    row.push(t);
    row.extend(x.q.iter());
    row.extend(x.qd.iter());
    update_pin_reactions(sys, ws, pins, t, x, mode)?;
    row.extend(ws.evaluations.iter().map(|e| e.value));
    let mut axial: f64 = 0.0;
    for (j, r) in M::JOINTS.iter().zip(&pins.reactions) {
        row.extend(r.components(j.axis).map(|(_, v)| v));
        axial = axial.max(r.axial_moment(j.axis).abs());
    }
    match sys.support(ws) {
        Some(s) => row.extend([s.cop[0], s.cop[1], s.margin]),
        None => row.extend([f64::NAN; 3]),
    }
    Ok(axial)
}

/// What one column of an output row (`output_row`'s layout: the time,
/// the state, the elements' outputs, the pins' components, the support)
/// needs evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    /// The time.
    Time,
    /// Entry `i` of the state (q, q̇).
    State(usize),
    /// Element `k`'s output: the markers, the road and the forces.
    Element(usize),
    /// Component `k` of the pins' reactions, joint by joint: q̈ too.
    Pin(usize),
    /// Entry `k` of [`crate::simulate::STABILITY_CHANNELS`]: the tyres'
    /// forces and the support polygon.
    Support(usize),
}

/// Which [`Part`] column `column` of a row of `sys` is.
fn part_of<M: Model<N>, const N: usize>(sys: &System<M, N>, column: usize) -> Part {
    let elements = 2 * N + 1;
    let pins = elements + sys.elements.len();
    let support = pins + PIN_COMPONENTS * M::JOINTS.len();
    match column {
        0 => Part::Time,
        c if c < elements => Part::State(c - 1),
        c if c < pins => Part::Element(c - elements),
        c if c < support => Part::Pin(c - pins),
        c => Part::Support(c - support),
    }
}

/// Column `column` of the row at (t, x) with `mode` alone, evaluating only
/// what it needs (a tyre force needs no accelerations, a pin reaction no
/// support polygon); the same value as the whole row's, to the rounding
/// of the markers' own program. Where the pins were evaluated their
/// largest |axial moment| goes into `axial`; the support at the point
/// joins `tightest` (the least margin, the earliest of equal ones), as a
/// whole row's does.
///
/// # Panics
///
/// If `column` is not a column of `sys`'s rows (as indexing the row
/// would).
#[allow(clippy::too_many_arguments)]
pub fn channel_value<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    pins: &mut PinScratch<N>,
    (t, x): (f64, &State<N>),
    mode: &[bool],
    column: usize,
    axial: &mut f64,
    tightest: &mut Option<(f64, Support)>,
) -> Result<f64, DynamicsError> {
    let part = part_of(sys, column);
    let value = match part {
        Part::Time => return Ok(t),
        Part::State(i) => return Ok(x.get(i)),
        Part::Element(k) => {
            sys.generalized_forces(ws, t, x, mode)?;
            ws.evaluations[k].value
        }
        Part::Pin(k) => {
            update_pin_reactions(sys, ws, pins, t, x, mode)?;
            for (j, r) in M::JOINTS.iter().zip(&pins.reactions) {
                *axial = axial.max(r.axial_moment(j.axis).abs());
            }
            let (j, component) = (k / PIN_COMPONENTS, k % PIN_COMPONENTS);
            pins.reactions[j].components(M::JOINTS[j].axis)[component].1
        }
        Part::Support(_) => {
            sys.generalized_forces(ws, t, x, mode)?;
            f64::NAN
        }
    };
    // The tyres' forces are known now: the support costs little beside
    // them, and the least margin stays the least over every point
    // evaluated, as with whole rows.
    let support = sys.support(ws);
    keep_tightest(tightest, support.map(|s| (t, s)));
    Ok(match (part, support) {
        (Part::Support(k), Some(s)) => [s.cop[0], s.cop[1], s.margin][k],
        _ => value,
    })
}

/// Whether `value` at `t` (s) beats `best` at `t_best`: a smaller value,
/// or the same one earlier — whatever order the rows come in (on a row
/// worker, the steps' rows and the outputs' are kept apart). NaN never
/// does.
fn less_or_earlier(value: f64, t: f64, best: f64, t_best: f64) -> bool {
    value < best || (value == best && t < t_best)
}

/// Keeps the support at the row just evaluated at `t` (s) in `ws` as
/// `tightest` if its stability margin (the row's last value) is the
/// least so far (the earliest of equal ones).
pub(crate) fn note_tightest<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    row: &[f64],
    tightest: &mut Option<(f64, Support)>,
) {
    let margin = row[row.len() - 1];
    let (best, t_best) = tightest.map_or((f64::INFINITY, f64::INFINITY), |(t, s)| (s.margin, t));
    if less_or_earlier(margin, t, best, t_best) {
        *tightest = sys.support(ws).map(|s| (t, s));
    }
}

/// Evaluates rows, keeping what each row evaluated tells beyond its
/// values: the largest |axial pin moment|, each wheel's deepest tyre
/// deflection, the least stability margin.
pub(crate) struct RowMaker<'a, M: Model<N>, const N: usize> {
    pub sys: &'a System<M, N>,
    pub pins: PinScratch<N>,
    /// The last row evaluated.
    pub row: Vec<f64>,
    pub axial: f64,
    /// Per wheel, the largest tyre deflection (m) and its time (s).
    pub deepest: Vec<(f64, f64)>,
    deflections: Vec<f64>,
    /// The least stability margin: when (s) and the support then.
    pub tightest: Option<(f64, Support)>,
}

impl<'a, M: Model<N>, const N: usize> RowMaker<'a, M, N> {
    pub fn new(sys: &'a System<M, N>, width: usize) -> Self {
        RowMaker {
            sys,
            pins: PinScratch::default(),
            row: Vec::with_capacity(width),
            axial: 0.0,
            deepest: vec![(f64::NEG_INFINITY, 0.0); sys.wheels.len()],
            deflections: Vec::new(),
            tightest: None,
        }
    }

    /// The row at (t, x) with `mode` into `self.row`.
    fn evaluate(
        &mut self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<(), DynamicsError> {
        let axial = output_row(self.sys, ws, &mut self.pins, t, x, mode, &mut self.row)?;
        self.axial = self.axial.max(axial);
        self.sys.tyre_deflections(ws, t, x, &mut self.deflections);
        for (deepest, &d) in self.deepest.iter_mut().zip(&self.deflections) {
            if less_or_earlier(-d, t, -deepest.0, deepest.1) {
                *deepest = (d, t);
            }
        }
        note_tightest(self.sys, ws, t, &self.row, &mut self.tightest);
        Ok(())
    }

    /// What `other` kept joins this one's, as if one maker had evaluated
    /// both's rows (of equal values the earlier is kept).
    fn merge(&mut self, other: &RowMaker<M, N>) {
        self.axial = self.axial.max(other.axial);
        for (mine, &(d, t)) in self.deepest.iter_mut().zip(&other.deepest) {
            if less_or_earlier(-d, t, -mine.0, mine.1) {
                *mine = (d, t);
            }
        }
        keep_tightest(&mut self.tightest, other.tightest);
    }
}

/// `other`, the least stability margin another evaluation met (when, and
/// the support then), kept in `mine` if it is less (or as little and
/// earlier).
pub(crate) fn keep_tightest(mine: &mut Option<(f64, Support)>, other: Option<(f64, Support)>) {
    if let Some((t, s)) = other {
        let (best, t_best) = mine.map_or((f64::INFINITY, f64::INFINITY), |(t, s)| (s.margin, t));
        if less_or_earlier(s.margin, t, best, t_best) {
            *mine = Some((t, s));
        }
    }
}

/// The rows at a step's end, into `end`, and, where the branches changed
/// at its start (a switch, `last_mode` the branches of the step before),
/// at its start with the new branches, into `maker.row`; returns whether
/// they changed. A channel that jumps at a switch so has both values.
fn step_rows<M: Model<N>, const N: usize>(
    maker: &mut RowMaker<M, N>,
    last_mode: &mut Vec<bool>,
    step: &StepSpan<N>,
    ws: &mut Workspace<N>,
    end: &mut Vec<f64>,
) -> Result<bool, DynamicsError> {
    // On the integration's thread the step's last stage left the
    // workspace at its end: the row reuses it.
    maker.evaluate(ws, step.t + step.h, step.x1, step.mode)?;
    mem::swap(&mut maker.row, end);
    let switched = !last_mode.is_empty() && last_mode != step.mode;
    if switched {
        maker.evaluate(ws, step.t, &step.dense.at(0.0), step.mode)?;
    }
    last_mode.clear();
    last_mode.extend_from_slice(step.mode);
    Ok(switched)
}

/// What a run records as it goes: the output rows, the channels'
/// extremes over outputs and step ends, what the rows evaluated tell.
pub(crate) struct Recorder<'a, M: Model<N>, const N: usize> {
    pub maker: RowMaker<'a, M, N>,
    /// Whether the sink keeps rows: without, none is computed at the
    /// outputs but the first, and the extremes come from the steps' ends.
    pub wants_rows: bool,
    pub rows: usize,
    /// Rows computed but not yet handed to the sink, row-major.
    pub pending: Vec<f64>,
    pub extremes: Extremes<N>,
    /// A row's length: the channels, the time first.
    pub width: usize,
    /// A step's end row, while its start is evaluated.
    end_row: Vec<f64>,
    /// The branches of the step before (empty before the first).
    last_mode: Vec<bool>,
    /// Output rows without a centre of pressure (no tyre load).
    pub unsupported_rows: usize,
    /// Whether the start's row was seen (a run without output rows).
    started: bool,
}

impl<'a, M: Model<N>, const N: usize> Recorder<'a, M, N> {
    /// For rows of `width` channels (the time first), `wants_rows` as the
    /// sink says.
    pub fn new(sys: &'a System<M, N>, width: usize, wants_rows: bool) -> Self {
        Recorder {
            maker: RowMaker::new(sys, width),
            wants_rows,
            rows: 0,
            pending: Vec::new(),
            extremes: match wants_rows {
                true => Extremes::new(width).state_first(),
                // No output rows between the steps' ends: the extremes
                // predict the peaks between them from the ends alone.
                false => Extremes::new(width).state_first().steps_only(),
            },
            width,
            end_row: Vec::with_capacity(width),
            last_mode: Vec::new(),
            unsupported_rows: 0,
            started: false,
        }
    }

    /// Whether a block of rows is pending, ready for the sink.
    fn block_ready(&self) -> bool {
        self.pending.len() >= ROW_BLOCK * self.width
    }

    /// The output row at `t` (s), observed by the extremes and pending for
    /// the sink (none when the sink keeps no rows).
    pub fn output(
        &mut self,
        ws: &mut Workspace<N>,
        t: f64,
        x: &State<N>,
        mode: &[bool],
    ) -> Result<(), DynamicsError> {
        if !self.wants_rows {
            if !self.started {
                // The start's row: the first point the extremes see (and
                // predict the first step's peaks from).
                self.started = true;
                self.maker.evaluate(ws, t, x, mode)?;
                self.extremes.observe(&self.maker.row);
            }
            return Ok(());
        }
        self.maker.evaluate(ws, t, x, mode)?;
        let row = mem::take(&mut self.maker.row);
        self.keep(&row);
        self.maker.row = row;
        Ok(())
    }

    /// An output row evaluated: observed by the extremes and pending for
    /// the sink.
    fn keep(&mut self, row: &[f64]) {
        self.extremes.observe(row);
        self.pending.extend_from_slice(row);
        self.rows += 1;
        if row[row.len() - 1].is_nan() {
            self.unsupported_rows += 1;
        }
    }

    /// The rows of a step's end (and start, at a switch: [`step_rows`])
    /// join the extremes, then the step itself. (These rows are not
    /// counted as right-hand sides of the run.)
    pub fn step(&mut self, step: &StepSpan<N>, ws: &mut Workspace<N>) -> Result<(), DynamicsError> {
        let counted = ws.rhs_evaluations;
        let m = &mut self.maker;
        let switched = step_rows(m, &mut self.last_mode, step, ws, &mut self.end_row)?;
        if switched {
            self.extremes.observe(&m.row);
        }
        self.extremes.observe(&self.end_row);
        ws.rhs_evaluations = counted;
        self.extremes.step(step.t, step.h, step.dense, step.mode);
        Ok(())
    }
}

/// A run's sink, and the time spent in it.
pub(crate) struct Delivery<S> {
    pub series: S,
    pub sink_time: Duration,
    /// A row's length, the time included.
    pub width: usize,
}

impl<S: RowSink> Delivery<S> {
    /// Hands rows (row-major) to the sink, timed; a write error names the
    /// time of the row that failed.
    fn deliver(&mut self, rows: &[f64]) -> Result<(), DynamicsError> {
        let started = Instant::now();
        for row in rows.chunks(self.width.max(1)) {
            self.series.row(row).map_err(|e| DynamicsError::Output {
                t: row[0],
                message: e.to_string(),
            })?;
        }
        self.sink_time += started.elapsed();
        Ok(())
    }

    /// Whether the sink lets the run go on past the step from `t` (s).
    fn keep_going(&mut self, t: f64) -> Result<(), DynamicsError> {
        self.series.keep_going().map_err(|e| DynamicsError::Output {
            t,
            message: e.to_string(),
        })
    }
}

/// What a run recorded: the recorder, the sink, and the right-hand sides
/// its output rows took (on a worker, not in the integration's count).
pub(crate) type Recorded<'a, M, S, const N: usize> = (Run, Recorder<'a, M, N>, Delivery<S>, usize);

/// Integrates with `integrate` (given the monitor to call), recording
/// every output row into `out` on the thread that `place`, a
/// [`RowThread`] and the run's number of output rows, picks.
pub(crate) fn record_rows<'a, M: Model<N>, S: RowSink, const N: usize>(
    rec: Recorder<'a, M, N>,
    out: Delivery<S>,
    progress: &mut dyn FnMut(f64),
    place: (RowThread, usize),
    integrate: impl FnOnce(&mut dyn Monitor<N>) -> Result<Run, DynamicsError>,
) -> Result<Recorded<'a, M, S, N>, DynamicsError> {
    if place.0.uses_worker(place.1, rec.wants_rows) {
        return on_a_worker(rec, out, progress, integrate);
    }
    let mut here = Here { rec, out, progress };
    let run = integrate(&mut here)?;
    let Here {
        mut rec, mut out, ..
    } = here;
    out.deliver(&mem::take(&mut rec.pending))?;
    Ok((run, rec, out, 0))
}

/// Rows on the integration's thread.
struct Here<'r, 'a, M: Model<N>, S, const N: usize> {
    rec: Recorder<'a, M, N>,
    out: Delivery<S>,
    progress: &'r mut dyn FnMut(f64),
}

impl<M: Model<N>, S: RowSink, const N: usize> Monitor<N> for Here<'_, '_, M, S, N> {
    fn output(
        &mut self,
        t: f64,
        x: &State<N>,
        mode: &[bool],
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError> {
        // The integration has reached t: reported before the row, as the
        // worker's forwarder reports it when it queues the row.
        (self.progress)(t);
        self.rec.output(ws, t, x, mode)?;
        if self.rec.block_ready() {
            self.out.deliver(&self.rec.pending)?;
            self.rec.pending.clear();
        }
        Ok(())
    }

    fn step(&mut self, step: &StepSpan<N>, ws: &mut Workspace<N>) -> Result<(), DynamicsError> {
        self.out.keep_going(step.t)?;
        if !self.rec.wants_rows {
            // No outputs between the start and the end (the run observes
            // none): the steps' ends tell how far it is.
            (self.progress)(step.t + step.h);
        }
        self.rec.step(step, ws)
    }
}

/// A monitor call, kept for the row worker: the branches are a range of
/// the batch's `modes`, the rows a range of its `values`.
enum Call<const N: usize> {
    /// An output: the worker evaluates its row, the road's side
    /// (`segment`, see [`Workspace::segment_start`]) as the integration
    /// had it.
    Output {
        t: f64,
        x: State<N>,
        mode: Range<usize>,
        segment: (f64, f64),
    },
    /// An output whose row the integration's thread evaluated, in the
    /// batch's `values`: it does while the worker is behind.
    Row(Range<usize>),
    /// A step: the worker evaluates its rows ([`Recorder::step`]), the
    /// road's side as the integration had it.
    Step {
        t: f64,
        h: f64,
        /// The step's interpolant, in the batch's `denses`.
        dense: usize,
        mode: Range<usize>,
        x1: State<N>,
        segment: (f64, f64),
    },
}

/// Calls handed to the row worker together.
struct Batch<const N: usize> {
    calls: Vec<Call<N>>,
    modes: Vec<bool>,
    denses: Vec<Dense<N>>,
    values: Vec<f64>,
    /// The calls before this one need no help.
    helped: usize,
}

impl<const N: usize> Batch<N> {
    fn new() -> Self {
        Batch {
            calls: Vec::with_capacity(CALL_BATCH),
            modes: Vec::new(),
            denses: Vec::new(),
            values: Vec::new(),
            helped: 0,
        }
    }

    /// `mode` kept, as a range of `modes`.
    fn keep_mode(&mut self, mode: &[bool]) -> Range<usize> {
        let start = self.modes.len();
        self.modes.extend_from_slice(mode);
        start..self.modes.len()
    }

    /// `row` kept, as a range of `values`.
    fn keep_row(&mut self, row: &[f64]) -> Range<usize> {
        let start = self.values.len();
        self.values.extend_from_slice(row);
        start..self.values.len()
    }
}

/// The integration's side of a run whose output rows a worker computes:
/// the calls go to the worker in batches, its row blocks come back to the
/// sink here (the sink, its interrupt check included, stays on the
/// integration's thread); output rows are evaluated here while the
/// worker is behind.
struct Forwarder<'r, 'a, M: Model<N>, S, const N: usize> {
    batch: Batch<N>,
    calls: SyncSender<Batch<N>>,
    blocks: Receiver<Vec<f64>>,
    out: Delivery<S>,
    progress: &'r mut dyn FnMut(f64),
    /// The output rows evaluated here.
    maker: RowMaker<'a, M, N>,
    /// The workspace of the output rows evaluated here (the
    /// integration's own stays as the integration left it).
    ws: Workspace<N>,
    /// The time (s) of the last call.
    last_t: f64,
    /// Batches handed to the worker that it has not taken yet.
    queued: Arc<AtomicUsize>,
}

impl<M: Model<N>, S: RowSink, const N: usize> Forwarder<'_, '_, M, S, N> {
    /// The batch so far to the worker, the rows it has finished to the
    /// sink.
    fn hand_over(&mut self) -> Result<(), DynamicsError> {
        if !self.batch.calls.is_empty() {
            let batch = mem::replace(&mut self.batch, Batch::new());
            let t = self.last_t;
            let (maker, ws) = (&mut self.maker, &mut self.ws);
            send_or_help(
                &self.queued,
                &self.calls,
                batch,
                |b| help(maker, ws, b),
                || worker_stopped(t),
            )?;
        }
        while let Ok(block) = self.blocks.try_recv() {
            self.out.deliver(&block)?;
        }
        Ok(())
    }

    fn queue(&mut self, t: f64, call: Call<N>) -> Result<(), DynamicsError> {
        self.batch.calls.push(call);
        self.last_t = t;
        match self.batch.calls.len() >= CALL_BATCH {
            true => self.hand_over(),
            false => Ok(()),
        }
    }
}

/// Hands `batch` to the worker (`calls`) once fewer than
/// [`HELP_WHEN_QUEUED`] batches wait for it (`queued`, which the worker
/// counts down as it takes them); until then `help` does one piece of
/// the batch's work here at a time (false: nothing left to do, and then
/// it waits for room in the queue). So the worker is never left with a
/// long queue of rows when the integration ends. `gone`: the error once
/// the worker has stopped.
fn send_or_help<B, E>(
    queued: &AtomicUsize,
    calls: &SyncSender<B>,
    mut batch: B,
    mut help: impl FnMut(&mut B) -> Result<bool, E>,
    gone: impl Fn() -> E,
) -> Result<(), E> {
    loop {
        if queued.load(Ordering::Acquire) < HELP_WHEN_QUEUED {
            // Counted before it is sent, so that the worker's count of it
            // taken never comes first.
            queued.fetch_add(1, Ordering::AcqRel);
            batch = match calls.try_send(batch) {
                Ok(()) => return Ok(()),
                Err(TrySendError::Disconnected(_)) => return Err(gone()),
                Err(TrySendError::Full(b)) => {
                    queued.fetch_sub(1, Ordering::AcqRel);
                    b
                }
            };
        }
        if !help(&mut batch)? {
            queued.fetch_add(1, Ordering::AcqRel);
            return calls.send(batch).map_err(|_| gone());
        }
    }
}

/// Evaluates, with `maker` and its workspace `ws`, the row of the
/// batch's first output not yet evaluated, which becomes a
/// [`Call::Row`]; false if there is none.
fn help<M: Model<N>, const N: usize>(
    maker: &mut RowMaker<M, N>,
    ws: &mut Workspace<N>,
    batch: &mut Batch<N>,
) -> Result<bool, DynamicsError> {
    let Some(k) =
        (batch.helped..batch.calls.len()).find(|&k| matches!(batch.calls[k], Call::Output { .. }))
    else {
        batch.helped = batch.calls.len();
        return Ok(false);
    };
    batch.helped = k + 1;
    let Call::Output {
        t,
        x,
        ref mode,
        segment,
    } = batch.calls[k]
    else {
        unreachable!("found as an output");
    };
    (ws.segment_start, ws.segment_end) = segment;
    let mode = &batch.modes[mode.clone()];
    maker.evaluate(ws, t, &x, mode)?;
    batch.calls[k] = Call::Row(batch.keep_row(&maker.row));
    Ok(true)
}

/// The error of a run whose row worker stopped (its own error is the
/// one reported).
fn worker_stopped(t: f64) -> DynamicsError {
    DynamicsError::Output {
        t,
        message: "the output rows' worker thread stopped".into(),
    }
}

impl<M: Model<N>, S: RowSink, const N: usize> Monitor<N> for Forwarder<'_, '_, M, S, N> {
    fn output(
        &mut self,
        t: f64,
        x: &State<N>,
        mode: &[bool],
        ws: &mut Workspace<N>,
    ) -> Result<(), DynamicsError> {
        let call = Call::Output {
            t,
            x: *x,
            mode: self.batch.keep_mode(mode),
            segment: (ws.segment_start, ws.segment_end),
        };
        self.queue(t, call)?;
        (self.progress)(t);
        Ok(())
    }

    fn step(&mut self, step: &StepSpan<N>, ws: &mut Workspace<N>) -> Result<(), DynamicsError> {
        self.out.keep_going(step.t)?;
        let b = &mut self.batch;
        b.denses.push(step.dense.clone());
        let call = Call::Step {
            t: step.t,
            h: step.h,
            dense: b.denses.len() - 1,
            mode: b.keep_mode(step.mode),
            x1: *step.x1,
            segment: (ws.segment_start, ws.segment_end),
        };
        self.queue(step.t, call)
    }
}

/// How the row worker ended: with its recorder and the right-hand sides
/// of its rows, or with an error of its own (`Some`), or because the
/// integration's side hung up (`None`: its error is the run's).
type WorkerEnd<'a, M, const N: usize> = Result<(Recorder<'a, M, N>, usize), Option<DynamicsError>>;

/// The row worker: replays the integration's calls on `rec` with a
/// workspace of its own, sending each block of rows back.
fn work<'a, M: Model<N>, const N: usize>(
    mut rec: Recorder<'a, M, N>,
    calls: Receiver<Batch<N>>,
    blocks: Sender<Vec<f64>>,
    queued: Arc<AtomicUsize>,
) -> WorkerEnd<'a, M, N> {
    let mut ws = rec.maker.sys.workspace();
    for batch in calls {
        queued.fetch_sub(1, Ordering::AcqRel);
        for call in &batch.calls {
            replay(&mut rec, &mut ws, &batch, call).map_err(Some)?;
            if rec.block_ready() {
                blocks.send(mem::take(&mut rec.pending)).map_err(|_| None)?;
            }
        }
    }
    blocks.send(mem::take(&mut rec.pending)).map_err(|_| None)?;
    Ok((rec, ws.rhs_evaluations))
}

/// One call replayed on the recorder, in the order [`Recorder::output`]
/// and [`Recorder::step`] take them.
fn replay<M: Model<N>, const N: usize>(
    rec: &mut Recorder<M, N>,
    ws: &mut Workspace<N>,
    batch: &Batch<N>,
    call: &Call<N>,
) -> Result<(), DynamicsError> {
    match call {
        Call::Output {
            t,
            x,
            mode,
            segment,
        } => {
            (ws.segment_start, ws.segment_end) = *segment;
            rec.output(ws, *t, x, &batch.modes[mode.clone()])
        }
        Call::Row(row) => {
            rec.keep(&batch.values[row.clone()]);
            Ok(())
        }
        Call::Step {
            t,
            h,
            dense,
            mode,
            x1,
            segment,
        } => {
            (ws.segment_start, ws.segment_end) = *segment;
            let step = StepSpan {
                t: *t,
                h: *h,
                dense: &batch.denses[*dense],
                x1,
                mode: &batch.modes[mode.clone()],
            };
            rec.step(&step, ws)
        }
    }
}

/// [`record_rows`] with the output rows on a worker thread.
fn on_a_worker<'a, M: Model<N>, S: RowSink, const N: usize>(
    rec: Recorder<'a, M, N>,
    out: Delivery<S>,
    progress: &mut dyn FnMut(f64),
    integrate: impl FnOnce(&mut dyn Monitor<N>) -> Result<Run, DynamicsError>,
) -> Result<Recorded<'a, M, S, N>, DynamicsError> {
    let sys = rec.maker.sys;
    let width = rec.width;
    std::thread::scope(|scope| {
        let (calls, calls_in) = sync_channel(CALLS_AHEAD);
        let (blocks_out, blocks) = channel();
        let queued = Arc::new(AtomicUsize::new(0));
        let taken = Arc::clone(&queued);
        // Named for profilers and debuggers; it fails to start only where
        // the system has no thread left, as `scope.spawn` would.
        let worker = std::thread::Builder::new()
            .name("awp-row-worker".into())
            .spawn_scoped(scope, move || work(rec, calls_in, blocks_out, taken))
            .expect("the row worker's thread starts");
        let mut fwd = Forwarder {
            batch: Batch::new(),
            calls,
            blocks,
            out,
            progress,
            maker: RowMaker::new(sys, width),
            ws: sys.workspace(),
            last_t: 0.0,
            queued,
        };
        let run = match integrate(&mut fwd) {
            Ok(run) => fwd.hand_over().map(|()| run),
            // The calls queued before the failure go to the worker too
            // (or are evaluated here), so that the error of an earlier
            // row is the one reported, as on one thread.
            Err(e) => Err(fwd.hand_over().err().unwrap_or(e)),
        };
        let Forwarder {
            calls,
            blocks,
            mut out,
            maker,
            ws,
            ..
        } = fwd;
        drop(calls);
        let delivered = match run.is_ok() {
            true => blocks.iter().try_for_each(|b| out.deliver(&b)),
            // The worker replays what it has to the end, so that an error
            // of an earlier row of its own is the one reported.
            false => {
                blocks.iter().for_each(drop);
                Ok(())
            }
        };
        drop(blocks);
        let ended = worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        match ended {
            Err(Some(e)) => Err(e),
            Err(None) => Err(run
                .err()
                .or(delivered.err())
                .unwrap_or_else(|| worker_stopped(0.0))),
            Ok((mut rec, rhs)) => {
                let run = run?;
                delivered?;
                rec.maker.merge(&maker);
                Ok((run, rec, out, rhs + ws.rhs_evaluations))
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A batch of the test: its outputs, true once evaluated.
    type Outputs = Vec<bool>;

    /// Evaluates the first output not evaluated yet, as [`help`] does.
    fn evaluate_one(batch: &mut Outputs) -> Result<bool, ()> {
        Ok(batch
            .iter_mut()
            .find(|done| !**done)
            .map(|d| *d = true)
            .is_some())
    }

    // The test queues HELP_WHEN_QUEUED + 2 batches with no worker taking
    // them: beyond the queue's room it would wait for ever.
    const _: () = assert!(HELP_WHEN_QUEUED + 2 <= CALLS_AHEAD);

    #[test]
    fn the_integration_evaluates_a_batch_itself_while_enough_wait_for_the_worker() {
        const OUTPUTS: usize = 3;
        let queued = AtomicUsize::new(0);
        // A worker that takes nothing until the test says so.
        let (calls, worker) = sync_channel::<Outputs>(CALLS_AHEAD);
        let send = |queued: &AtomicUsize| {
            send_or_help(queued, &calls, vec![false; OUTPUTS], evaluate_one, || ())
        };
        for _ in 0..HELP_WHEN_QUEUED + 2 {
            send(&queued).unwrap();
        }
        let sent: Vec<Outputs> = worker.try_iter().collect();
        assert_eq!(sent.len(), HELP_WHEN_QUEUED + 2);
        // The first ones go as they are; once HELP_WHEN_QUEUED wait, a
        // batch goes only when every output of it has been evaluated here.
        for (k, batch) in sent.iter().enumerate() {
            let evaluated_here = batch.iter().filter(|&&d| d).count();
            let expected = if k < HELP_WHEN_QUEUED { 0 } else { OUTPUTS };
            assert_eq!(evaluated_here, expected, "batch {k}: {batch:?}");
        }
        assert_eq!(queued.load(Ordering::Acquire), HELP_WHEN_QUEUED + 2);
        // The worker has taken them all (counting each down, as `work`
        // does): the next batch goes as it is.
        queued.store(0, Ordering::Release);
        send(&queued).unwrap();
        assert_eq!(worker.try_recv().unwrap(), vec![false; OUTPUTS]);
        // A worker that has stopped is an error, whether the batch would
        // be sent at once or only after being evaluated here.
        drop(worker);
        for waiting in [0, HELP_WHEN_QUEUED] {
            queued.store(waiting, Ordering::Release);
            assert_eq!(send(&queued), Err(()), "{waiting} waiting");
        }
    }
}

//! A whole simulation: the start state, the integration, and every output
//! channel at the output times, with a summary.

use std::time::{Duration, Instant};

use indexmap::IndexMap;
use nalgebra::{Complex, SVector};

use crate::checks::count_text;
use crate::elements::Tyre;
use crate::equilibrium::{static_equilibrium, Equilibrium, EquilibriumError};
use crate::integrate::rk4::{amplification, largest_stable_step, stable};
use crate::integrate::{integrate, Event, Integrator, OutputTimes, Run, Statistics};
use crate::linear::{linearize, modes, DampedMode};
use crate::pins::pin_channels;
use crate::refine::{refine_extremes, Refined, Threads};
use crate::results::{csv_number, ChannelSummary, RowSink, StabilitySummary, Summary, TimeSeries};
pub use crate::rows::{channel_value, output_row, RowThread};
use crate::rows::{record_rows, Delivery, Recorder, RowMaker};
use crate::stability::Support;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Model, State};

/// Where a simulation starts.
#[derive(Clone, Debug, PartialEq)]
pub enum Start<const N: usize> {
    /// Static equilibrium on the road at t = 0, found from q = 0.
    StaticEquilibrium,
    /// A given state.
    State(State<N>),
}

/// What to simulate.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings<const N: usize> {
    pub start: Start<N>,
    /// End time (s); the start is t = 0.
    pub t_end: f64,
    /// Output rate (Hz): outputs at k / rate, both ends included.
    pub output_rate_hz: f64,
    pub integrator: Integrator,
}

/// Everything a simulation produced; its rows went to `series`, a
/// [`RowSink`] (by default kept in memory as a [`TimeSeries`]).
#[derive(Clone, Debug)]
pub struct Simulation<const N: usize, S = TimeSeries> {
    pub series: S,
    /// The number of output rows.
    pub rows: usize,
    pub events: Vec<Event>,
    /// Every switch of a force law's branch, effective or not.
    pub switch_times: Vec<f64>,
    pub statistics: Statistics,
    pub equilibrium: Option<Equilibrium<N>>,
    pub summary: Summary,
    /// Largest |moment along a pin axis| over the run (N·m): ≈ 0 by
    /// construction, a check of the Newton–Euler chain.
    pub max_axial_pin_moment: f64,
}

/// Why a simulation failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimulationError {
    #[error("invalid settings: {0}")]
    Settings(String),
    #[error(transparent)]
    Equilibrium(#[from] EquilibriumError),
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
}

/// Slack on t_end·rate so that an end time that is a whole number of
/// output intervals, up to rounding, gets its last output.
const OUTPUT_COUNT_SLACK: f64 = 1e-9;

/// The most output rows a run may have, refused before any work: rows
/// stream to their sink as they are computed, so memory does not limit
/// them, but 1e8 rows are an 8-hour run at 3.5 kHz and about 50 GB of CSV
/// for the reference machine (a row of its 27 channels is about 0.54 kB).
pub const MAX_OUTPUT_ROWS: f64 = 1e8;

/// The most steps a fixed-step run may take, refused before any work:
/// RK4's steps on the reference machine take about 2 µs each, so 1e8 are
/// several minutes without a row to show for them past the outputs.
pub const MAX_FIXED_STEPS: f64 = 1e8;

/// The bytes of a CSV row per channel, about, for the estimate in the
/// message that refuses too many rows.
const CSV_BYTES_PER_VALUE: f64 = 20.0;

/// The output times of a run: k / rate for k = 0 … t_end·rate, and
/// t_end itself when it is not one of them (both ends are always
/// included), computed one at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OutputGrid {
    rate: f64,
    t_end: f64,
    /// The number of times k / rate.
    on_grid: usize,
    /// Whether t_end follows them.
    end_after: bool,
}

impl OutputGrid {
    /// For a run to `t_end` (s) at `rate` (Hz), both > 0 and finite with
    /// t_end·rate below [`MAX_OUTPUT_ROWS`].
    pub fn new(t_end: f64, rate: f64) -> OutputGrid {
        let n = (t_end * rate + OUTPUT_COUNT_SLACK).floor() as usize;
        OutputGrid {
            rate,
            t_end,
            on_grid: n + 1,
            // With no grid time but 0, t_end (> 0) is a row of its own
            // however small it is against the grid's spacing.
            end_after: n == 0 || (t_end - n as f64 / rate) * rate > OUTPUT_COUNT_SLACK,
        }
    }

    /// Every time, as a list.
    pub fn to_vec(&self) -> Vec<f64> {
        (0..self.count()).map(|k| self.at(k)).collect()
    }
}

impl OutputTimes for OutputGrid {
    fn count(&self) -> usize {
        self.on_grid + usize::from(self.end_after)
    }

    fn at(&self, k: usize) -> f64 {
        if k < self.on_grid {
            k as f64 / self.rate
        } else {
            self.t_end
        }
    }
}

/// The output times k / rate for k = 0 … t_end·rate, and t_end itself
/// when it is not one of them: both ends are always included.
pub fn output_times(t_end: f64, rate: f64) -> Vec<f64> {
    OutputGrid::new(t_end, rate).to_vec()
}

/// The output channels of a system, in order: `t`, the coordinates, their
/// rates (`name_dot`), the elements' channels, the pin reactions.
pub fn channels<M: Model<N>, const N: usize>(sys: &System<M, N>) -> Vec<String> {
    let mut c = vec!["t".to_string()];
    c.extend(M::COORDINATES.iter().map(|s| s.to_string()));
    c.extend(M::COORDINATES.iter().map(|s| format!("{s}_dot")));
    c.extend(sys.element_channels());
    c.extend(pin_channels::<M, N>());
    c.extend(STABILITY_CHANNELS.map(String::from));
    c
}

/// The last channels of a row: the centre of pressure of the tyre forces
/// (m, ground axes) and its margin to the support polygon (m); NaN while
/// no tyre carries load.
pub const STABILITY_CHANNELS: [&str; 3] = ["cop_x", "cop_z", "stability_margin"];

/// Runs a simulation.
pub fn simulate<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    settings: &Settings<N>,
) -> Result<Simulation<N>, SimulationError> {
    simulate_with_progress(sys, settings, &mut |_| {})
}

/// Runs a simulation, reporting the time reached at each output.
pub fn simulate_with_progress<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    settings: &Settings<N>,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation<N>, SimulationError> {
    simulate_into(sys, settings, TimeSeries::new(Vec::new()), progress)
}

/// Runs a simulation, each output row going to `sink` as soon as it is
/// computed (the summary is kept on the fly), reporting the time reached
/// at each output; the sink is returned in the result. A sink's write
/// error stops the run with the time reached. The output rows are
/// computed on a worker thread beside the integration where that pays
/// ([`RowThread::Auto`]).
pub fn simulate_into<M: Model<N>, S: RowSink, const N: usize>(
    sys: &System<M, N>,
    settings: &Settings<N>,
    sink: S,
    progress: &mut dyn FnMut(f64),
) -> Result<Simulation<N, S>, SimulationError> {
    simulate_into_with(sys, settings, sink, progress, RowThread::Auto)
}

/// [`simulate_into`] with the output rows computed on the thread `rows`
/// says: the results are the same, bit for bit, on either (but for the
/// count of right-hand sides: a worker's rows cannot reuse the
/// integration's last evaluation).
pub fn simulate_into_with<M: Model<N>, S: RowSink, const N: usize>(
    sys: &System<M, N>,
    settings: &Settings<N>,
    sink: S,
    progress: &mut dyn FnMut(f64),
    rows: RowThread,
) -> Result<Simulation<N, S>, SimulationError> {
    let wall = Instant::now();
    check_settings(sys, settings)?;
    let (x0, equilibrium) = start_state(sys, &settings.start)?;
    if let Some(eq) = &equilibrium {
        check_rk4_stability(sys, &settings.integrator, eq)?;
    }
    let mut ws = sys.workspace();
    let Recorded {
        series,
        rows,
        sink_time,
        row_rhs,
        deepest,
        run,
        extremes,
        axial,
        tightest,
        unsupported_rows,
    } = record(sys, &mut ws, x0, settings, sink, progress, rows)?;
    let mut statistics = run.statistics;
    statistics.rhs_evaluations = ws.rhs_evaluations + row_rhs;
    let initially_off = tyres_off_the_ground(sys, &mut ws, &x0);
    let tyres: Vec<String> = sys.wheels.iter().map(|w| w.channel.clone()).collect();
    let mut summary = Summary::new(
        extremes,
        &run.events,
        &tyres,
        &initially_off,
        settings.t_end,
        &statistics,
        wall.elapsed().as_secs_f64(),
    );
    summary.write_time_s = sink_time.as_secs_f64();
    summary.compute_time_s = summary.wall_time_s - summary.write_time_s;
    summary.warnings = deflection_warnings(sys, &deepest);
    summary.warnings.extend(pull_warnings(&summary, &tyres));
    summary.warnings.extend(settings.integrator.looseness());
    let weight = equilibrium
        .as_ref()
        .map(|_| static_weight(sys, &mut ws, &x0));
    summary.stability = stability_summary(sys, &summary, tightest, unsupported_rows, weight);
    Ok(Simulation {
        series,
        rows,
        events: run.events,
        switch_times: run.switch_times,
        statistics,
        equilibrium,
        summary,
        max_axial_pin_moment: axial,
    })
}

fn check_settings<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    settings: &Settings<N>,
) -> Result<(), SimulationError> {
    if !(settings.t_end > 0.0 && settings.t_end.is_finite()) {
        return Err(SimulationError::Settings(format!(
            "`t_end` must be > 0, got {}",
            settings.t_end
        )));
    }
    if !(settings.output_rate_hz > 0.0 && settings.output_rate_hz.is_finite()) {
        return Err(SimulationError::Settings(format!(
            "`output_rate_hz` must be > 0, got {}",
            settings.output_rate_hz
        )));
    }
    let rows = settings.t_end * settings.output_rate_hz + 1.0;
    if rows > MAX_OUTPUT_ROWS {
        let gigabytes = rows * channels(sys).len() as f64 * CSV_BYTES_PER_VALUE / 1e9;
        let size = match gigabytes.is_finite() {
            true => format!(" (about {gigabytes:.3e} GB of CSV)"),
            false => String::new(),
        };
        return Err(SimulationError::Settings(format!(
            "`t_end` · `output_rate_hz` asks for {} output rows{size}, more than the {MAX_OUTPUT_ROWS:.0e} a run may write; lower the output rate or split the run",
            count_text(rows),
        )));
    }
    let integrator = &settings.integrator;
    integrator
        .check()
        .and_then(|()| check_fixed_steps(integrator, settings.t_end))
        .map_err(|e| SimulationError::Settings(format!("at `integrator`: {e}")))
}

/// Why a fixed-step `integrator` cannot run to `t_end` (s), if it
/// cannot: more than [`MAX_FIXED_STEPS`] steps.
pub fn check_fixed_steps(integrator: &Integrator, t_end: f64) -> Result<(), String> {
    let Integrator::Rk4 { step } = *integrator else {
        return Ok(());
    };
    let steps = t_end / step;
    if steps > MAX_FIXED_STEPS {
        return Err(format!(
            "`step` {step:e} s takes {} steps over `t_end` {t_end} s, more than the {MAX_FIXED_STEPS:.0e} a run may take; use a larger step or an adaptive method",
            count_text(steps),
        ));
    }
    Ok(())
}

/// The state at t = 0, and the equilibrium when the run starts from it.
fn start_state<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    start: &Start<N>,
) -> Result<(State<N>, Option<Equilibrium<N>>), SimulationError> {
    Ok(match start {
        Start::StaticEquilibrium => {
            let eq = static_equilibrium(sys, 0.0, SVector::zeros())?;
            let x = State {
                q: eq.q,
                qd: SVector::zeros(),
            };
            (x, Some(eq))
        }
        Start::State(x) => (*x, None),
    })
}

/// That RK4's fixed step keeps every mode of the machine at rest from
/// growing: |R(h·λ)| ≤ 1 for each eigenvalue λ of the linearisation at
/// the equilibrium. A step beyond it grows the solution without bound
/// from the first steps on, with no road input (a 0.1 s step on the
/// curb's flat stretch: a front tyre's force 18.8 → 138 kN). Where the
/// modes cannot be found the run goes on unchecked.
fn check_rk4_stability<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    integrator: &Integrator,
    eq: &Equilibrium<N>,
) -> Result<(), SimulationError> {
    let Integrator::Rk4 { step } = *integrator else {
        return Ok(());
    };
    let Ok(found) = linearize(sys, 0.0, &eq.q).map(|l| modes(&l)) else {
        return Ok(());
    };
    let Ok(found) = found else {
        return Ok(());
    };
    // The modes that do not grow by themselves (an unstable rest is the
    // equilibrium's to refuse), with their eigenvalues.
    let decaying: Vec<(&DampedMode, Complex<f64>)> = (found.damped.iter())
        .filter(|m| m.real <= 0.0 && m.imag.is_finite())
        .map(|m| (m, Complex::new(m.real, m.imag)))
        .collect();
    let eigenvalues: Vec<Complex<f64>> = decaying.iter().map(|&(_, l)| l).collect();
    if stable(step, &eigenvalues) {
        return Ok(());
    }
    let growing = (decaying.iter())
        .map(|&(m, l)| (m, amplification(l * step).norm()))
        .fold(
            None,
            |worst: Option<(&DampedMode, f64)>, (m, r)| match worst {
                Some((_, w)) if w >= r => worst,
                _ => Some((m, r)),
            },
        );
    let Some((mode, r)) = growing else {
        return Ok(());
    };
    Err(SimulationError::Settings(format!(
        "at `integrator`: RK4's `step` {step:e} s is unstable for the machine's mode at rest of {:.4} Hz (damping ratio {:.3}): |R(h·λ)| = {r:.4} > 1, so the solution grows without bound; a step of at most {:e} s keeps every mode at rest stable (an adaptive method chooses its own)",
        mode.natural_frequency_hz,
        mode.damping_ratio,
        rounded_down(largest_stable_step(step, &eigenvalues), STEP_DIGITS)
    )))
}

/// Significant digits of the longest stable step a refusal suggests.
const STEP_DIGITS: i32 = 4;

/// `x` (> 0) rounded down to `digits` significant digits: a step
/// suggested as stable stays so when it is copied.
fn rounded_down(x: f64, digits: i32) -> f64 {
    let scale = 10f64.powi(digits - 1 - x.log10().floor() as i32);
    (x * scale).floor() / scale
}

/// Integrates from `x0`, recording every output row; also the extremes of
/// every channel over the solution (by name) and the largest |axial pin
/// moment| over the rows evaluated.
fn record<M: Model<N>, S: RowSink, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    x0: State<N>,
    settings: &Settings<N>,
    mut sink: S,
    progress: &mut dyn FnMut(f64),
    rows: RowThread,
) -> Result<Recorded<S>, SimulationError> {
    let times = OutputGrid::new(settings.t_end, settings.output_rate_hz);
    let names = channels(sys);
    sink.begin(&names).map_err(|e| DynamicsError::Output {
        t: 0.0,
        message: e.to_string(),
    })?;
    let width = names.len();
    let wants_rows = sink.wants_rows();
    let mut rec = Recorder::new(sys, width, wants_rows);
    let tracked = names[1..].iter().map(|c| sink.extremes_of(c)).collect();
    rec.extremes = rec.extremes.tracking(tracked);
    let out = Delivery {
        series: sink,
        sink_time: Duration::ZERO,
        width,
    };
    let place = (rows, OutputTimes::count(&times));
    // A sink without rows sees only the start's: the integration need not
    // interpolate the state at every output time for nothing.
    let start_only = vec![0.0];
    let observed: &dyn OutputTimes = match wants_rows {
        true => &times,
        false => &start_only,
    };
    let (run, rec, out, row_rhs) = record_rows(rec, out, progress, place, |monitor| {
        let (t_end, integrator) = (settings.t_end, settings.integrator);
        integrate(sys, ws, 0.0, x0, t_end, observed, integrator, monitor)
    })?;
    let Recorder {
        rows,
        extremes,
        unsupported_rows,
        maker,
        ..
    } = rec;
    let RowMaker {
        deepest,
        mut pins,
        mut row,
        mut axial,
        mut tightest,
        ..
    } = maker;
    let mut refined = Refined {
        width: names.len(),
        pins: &mut pins,
        row: &mut row,
        axial: &mut axial,
        tightest: &mut tightest,
    };
    // Where the rows had a worker beside the integration, the refinement
    // has two threads too (the worker is done by now).
    let threads = match place.0.uses_worker(place.1, wants_rows) {
        true => Threads::Two,
        false => Threads::One,
    };
    let found = refine_extremes(sys, ws, extremes, &mut refined, threads);
    let extremes = names.into_iter().skip(1).zip(found).collect();
    Ok(Recorded {
        series: out.series,
        rows,
        sink_time: out.sink_time,
        row_rhs,
        deepest,
        run,
        extremes,
        axial,
        tightest,
        unsupported_rows,
    })
}

/// What [`record`] returns.
struct Recorded<S> {
    series: S,
    rows: usize,
    /// Time spent in the sink.
    sink_time: Duration,
    /// The right-hand sides of the output rows computed on a worker.
    row_rhs: usize,
    /// Per wheel, the largest tyre deflection (m) and its time (s).
    deepest: Vec<(f64, f64)>,
    run: Run,
    extremes: IndexMap<String, ChannelSummary>,
    axial: f64,
    tightest: Option<(f64, Support)>,
    unsupported_rows: usize,
}

/// The machine's weight as its tyres carry it at rest in `x0` (N): the
/// sum of the tyre forces (vertical, the only support).
fn static_weight<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    x0: &State<N>,
) -> f64 {
    let mode = sys.mode_at(ws, 0.0, x0, false);
    if sys.generalized_forces(ws, 0.0, x0, &mode).is_err() {
        return f64::NAN;
    }
    ws.evaluations[..sys.wheels.len()]
        .iter()
        .map(|e| e.value)
        .sum()
}

/// The run's least stability margin (when, on which edge), its rows
/// without support, and its least tyre force as a fraction of a quarter
/// of `weight` (N; for a run from a static equilibrium).
fn stability_summary<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    summary: &Summary,
    tightest: Option<(f64, Support)>,
    unsupported_rows: usize,
    weight: Option<f64>,
) -> Option<StabilitySummary> {
    let (t, support) = tightest?;
    let lightest = sys
        .wheels
        .iter()
        .filter_map(|w| summary.channels.get(&w.channel).map(|c| c.min))
        .fold(f64::INFINITY, f64::min);
    Some(StabilitySummary {
        min_margin: support.margin,
        t_min: t,
        edge: support.edge.map(|i| sys.wheels[i].channel.clone()),
        cop: support.cop,
        min_wheel_load_fraction: weight
            .filter(|w| *w > 0.0)
            .map(|w| lightest.max(0.0) / (w / 4.0)),
        unsupported_rows,
    })
}

/// The tyres off the ground at the start: the tyres are the first
/// elements, one per wheel, and their first indicator is contact.
fn tyres_off_the_ground<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    x0: &State<N>,
) -> Vec<String> {
    let mode = sys.mode_at(ws, 0.0, x0, false);
    sys.wheels
        .iter()
        .enumerate()
        .filter(|(e, _)| !sys.element_mode(*e, &mode)[Tyre::CONTACT])
        .map(|(_, w)| w.channel.clone())
        .collect()
}

/// A warning for each tyre whose force went below zero (its channel reads
/// 0 within the pull a switch located to the event tolerance leaves): a
/// tyre only pushes, and such a pull is the frozen branch's past a switch
/// the integrator located only coarsely (a large RK4 step, a road
/// feature far shorter than a step).
fn pull_warnings(summary: &Summary, tyres: &[String]) -> Vec<String> {
    tyres
        .iter()
        .filter_map(|t| Some((t, summary.channels.get(t)?)))
        .filter(|(_, c)| c.min < 0.0)
        .map(|(t, c)| {
            format!(
                "`{t}`: the tyre pulls {} N at t = {:.4} s, where a tyre only pushes: the switch there is located only as closely as the integrator resolves it; a tighter tolerance (or a smaller RK4 step) moves it to zero",
                csv_number(c.min),
                c.t_min
            )
        })
        .collect()
}

/// A warning for each tyre that deflected by more than its unloaded
/// radius R₀ (`deepest`: per wheel, the largest deflection (m) and its
/// time (s)): the rim would be on the road, where the point-contact tyre
/// model does not hold.
fn deflection_warnings<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    deepest: &[(f64, f64)],
) -> Vec<String> {
    sys.wheels
        .iter()
        .zip(deepest)
        .filter(|(w, (d, _))| *d > w.tyre.r0)
        .map(|(w, (d, t))| {
            format!(
                "`{}`: the tyre deflects by {d:.4} m at t = {t:.4} s, more than its unloaded radius R0 = {} m: the rim would be on the road, where the tyre model does not hold",
                w.channel, w.tyre.r0
            )
        })
        .collect()
}

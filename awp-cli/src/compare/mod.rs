//! `awp compare`: a run against a reference (another run, a measurement,
//! an export of another program) channel by channel: peaks, RMSE, NRMSE,
//! R², Sprague–Geers and the ISO/TS 18571 rating.
//!
//! Both are compared over the overlap of their time ranges. The point
//! metrics use the run's times there, the reference interpolated
//! linearly onto them; the ISO rating resamples both linearly onto a
//! uniform grid at its own rate (the standard's 10 kHz by default).

pub mod iso18571;
pub mod metrics;
pub mod overlay;

use std::path::Path;

use awp_runtime::results::csv_number;
use indexmap::IndexMap;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::app_err;
use crate::error::{abbreviated, abbreviated_list, AppError};
use crate::files::load;
pub use crate::table::Table;
use metrics::{Peaks, SpragueGeers};

/// The most uniform samples the ISO rating is computed on per channel:
/// its warping costs 0.2·N² cells (50 000 samples, 5 s at 10 kHz, take
/// about 0.8 s a channel; 100 000 four times as long).
pub const MAX_RATING_SAMPLES: usize = 100_000;

/// How one reference column becomes a run channel.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mapping {
    /// The run channel it is compared with [default: its own name]; not
    /// for the time column.
    #[serde(default)]
    pub channel: Option<String>,
    /// Multiplies the reference values [default 1], e.g. −1000 for a
    /// force in kN along the opposite axis; for the time column, 0.001
    /// turns milliseconds into seconds.
    #[serde(default = "one")]
    pub scale: f64,
    /// Added after scaling [default 0]: a measurement's zero, or a time
    /// offset for the time column.
    #[serde(default)]
    pub offset: f64,
}

fn one() -> f64 {
    1.0
}

/// A map file: reference column name → its mapping.
pub type Map = IndexMap<String, Mapping>;

/// Reads a map file.
pub fn load_map(path: &Path) -> Result<Map, AppError> {
    load::<Map>(path)
}

/// The reference with `map` applied: columns renamed and scaled, the
/// time (the key of the reference's first column) scaled and offset. Every map key must be a reference column,
/// and no two columns may end up with one name.
pub fn mapped(reference: &Table, map: &Map, map_origin: &str) -> Result<Table, AppError> {
    let mut out = reference.clone();
    for (key, m) in map {
        let at = |what: &str| format!("{map_origin}: at `{}.{what}`", abbreviated(key));
        for (what, v) in [("scale", m.scale), ("offset", m.offset)] {
            if !v.is_finite() {
                return Err(app_err!(
                    "{}: expected a finite number, found {v}",
                    at(what)
                ));
            }
        }
        if m.scale == 0.0 {
            return Err(app_err!(
                "{}: 0 would erase the reference's values",
                at("scale")
            ));
        }
        if *key == reference.time_name {
            map_time(&mut out, m, &at)?;
            continue;
        }
        let Some(k) = reference.names.iter().position(|n| n == key) else {
            let names: Vec<&str> = reference.names.iter().map(|s| s.as_str()).collect();
            return Err(app_err!(
                "{map_origin}: `{}` is not a column of {} (its columns: {})",
                abbreviated(key),
                reference.origin,
                abbreviated_list(&names)
            ));
        };
        if let Some(c) = m
            .channel
            .as_deref()
            .filter(|c| *c == reference.time_name || *c == "t")
        {
            return Err(app_err!(
                "{}: `{}` is the time's name, not a channel's",
                at("channel"),
                abbreviated(c)
            ));
        }
        out.columns[k] = reference.columns[k]
            .iter()
            .map(|v| m.scale * v + m.offset)
            .collect();
        if let Some(c) = &m.channel {
            out.names[k] = c.clone();
        }
    }
    if let Some(dup) = out
        .names
        .iter()
        .enumerate()
        .find(|(i, n)| out.names[..*i].contains(n))
    {
        return Err(app_err!(
            "{map_origin}: two reference columns are compared with `{}`",
            abbreviated(dup.1)
        ));
    }
    out.checked(&format!("after the map {map_origin}"))
}

/// The time mapped by `m`; `at(key)` names a key of its entry in messages.
fn map_time(out: &mut Table, m: &Mapping, at: &dyn Fn(&str) -> String) -> Result<(), AppError> {
    if m.channel.is_some() {
        return Err(app_err!(
            "{}: the time column is not compared with a channel",
            at("channel")
        ));
    }
    if m.scale < 0.0 {
        return Err(app_err!(
            "{}: a negative time scale turns time back",
            at("scale")
        ));
    }
    for t in &mut out.time {
        *t = m.scale * *t + m.offset;
    }
    Ok(())
}

/// What to compare and how.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Options {
    /// Only these channels [default: every channel of both].
    pub channels: Option<Vec<String>>,
    /// The ISO rating's uniform sampling rate (Hz) [default: the
    /// standard's 10 kHz, or the highest rate that keeps the overlap
    /// within [`MAX_RATING_SAMPLES`]].
    pub rating_rate_hz: Option<f64>,
}

/// A span a hair short of a whole number of rating steps keeps its last
/// step (relative): rounding of t_end − t_start must not drop one.
const GRID_ROUNDING: f64 = 1e-12;

/// The fewest uniform samples rated: fewer leave the phase no shift to
/// search and the slopes no smoothing.
pub const MIN_RATING_SAMPLES: usize = 10;

/// The rating's rate: the one asked for (refused if it gives more than
/// [`MAX_RATING_SAMPLES`] or fewer than [`MIN_RATING_SAMPLES`]), else the
/// standard's, lowered (to whole Hz) or raised to fit.
fn rating_rate(asked: Option<f64>, interval: [f64; 2]) -> Result<f64, AppError> {
    let span = interval[1] - interval[0];
    let most = (MAX_RATING_SAMPLES - 1) as f64 / span;
    let least = (MIN_RATING_SAMPLES - 1) as f64 / span;
    // Numbers far from 1 with an exponent (1e-300, not 300 digits).
    let (shown, span_shown) = (csv_number, csv_number(span));
    match asked {
        Some(rate) if !(rate.is_finite() && rate > 0.0) => Err(app_err!(
            "the rating's sampling rate must be a positive number of Hz, found {}",
            shown(rate)
        )),
        Some(rate) if rate > most => Err(app_err!(
            "a rating at {} Hz over the {span_shown} s the runs share takes more than {MAX_RATING_SAMPLES} samples; at most {} Hz does",
            shown(rate),
            whole_below(most)
        )),
        _ if !least.is_finite() => Err(app_err!(
            "the runs share {span_shown} s only: too short to rate"
        )),
        Some(rate) if rate * span * (1.0 + GRID_ROUNDING) < least * span => Err(app_err!(
            "a rating at {} Hz over the {span_shown} s the runs share has fewer than {MIN_RATING_SAMPLES} samples; at least {} Hz is needed",
            shown(rate),
            shown(least)
        )),
        Some(rate) => Ok(rate),
        None if iso18571::STANDARD_RATE_HZ > most => Ok(whole_below(most)),
        None => Ok(iso18571::STANDARD_RATE_HZ.max(least)),
    }
}

/// `x` rounded down to whole Hz (above 1 Hz): rates in messages and
/// files stay readable.
fn whole_below(x: f64) -> f64 {
    if x >= 1.0 {
        x.floor()
    } else {
        x
    }
}

/// One channel's comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelComparison {
    /// The common times compared: the run's samples in the overlap.
    pub samples: usize,
    /// The overlap of both time ranges (s).
    pub interval: [f64; 2],
    /// In the channel's unit.
    pub rmse: f64,
    /// RMSE over the reference's range; `null` for a constant reference.
    pub nrmse: Option<f64>,
    /// `null` for a constant reference.
    pub r2: Option<f64>,
    pub peak: Peaks,
    /// `null` when either signal is all zero.
    pub sprague_geers: Option<SpragueGeers>,
    pub iso18571: iso18571::Rating,
    /// Why a metric is `null`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// Every channel's comparison, worst first (lowest ISO rating, then
/// largest NRMSE).
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Comparison {
    pub channels: IndexMap<String, ChannelComparison>,
    /// The channels in both that are not compared, each with why (a row
    /// without its value): said on the terminal, not a part of
    /// compare.json (the compared channels by name).
    #[serde(skip)]
    pub left_out: Vec<String>,
}

impl Comparison {
    /// The ISO rating's sampling rate (Hz), the same for every channel.
    pub fn rating_rate_hz(&self) -> Option<f64> {
        self.channels.values().next().map(|c| c.iso18571.rate_hz)
    }
}

/// `values` (at `times`, non-decreasing) linearly interpolated at `at`
/// (non-decreasing, inside the range of `times`); at a repeated time the
/// later value holds.
fn interpolate(times: &[f64], values: &[f64], at: &[f64]) -> Vec<f64> {
    let mut k = 0;
    at.iter()
        .map(|&t| {
            while k + 1 < times.len() && times[k + 1] <= t {
                k += 1;
            }
            if k + 1 == times.len() || times[k] == t {
                return values[k];
            }
            let w = (t - times[k]) / (times[k + 1] - times[k]);
            values[k] + w * (values[k + 1] - values[k])
        })
        .collect()
}

/// The overlap of both time ranges, or an error naming both.
fn overlap(run: &Table, reference: &Table) -> Result<[f64; 2], AppError> {
    let range = |t: &Table| match (t.time.first(), t.time.last()) {
        (Some(a), Some(b)) => Ok([*a, *b]),
        _ => Err(app_err!("{}: no rows", t.origin)),
    };
    let (a, b) = (range(run)?, range(reference)?);
    let o = [a[0].max(b[0]), a[1].min(b[1])];
    if o[1] <= o[0] {
        return Err(app_err!(
            "the time ranges do not overlap: {} covers {} to {} s, {} covers {} to {} s",
            run.origin,
            a[0],
            a[1],
            reference.origin,
            b[0],
            b[1]
        ));
    }
    Ok(o)
}

/// The channels to compare: those asked for (each in both, with a value
/// at every time), or every channel of the run that the reference has
/// too, but those without a value somewhere, left out with why.
fn selected(
    run: &Table,
    reference: &Table,
    options: &Options,
) -> Result<(Vec<String>, Vec<String>), AppError> {
    let common: Vec<&str> = run
        .names
        .iter()
        .filter(|n| reference.names.contains(n))
        .map(|n| n.as_str())
        .collect();
    let undefined = |c: &str| run.undefined(c).or_else(|| reference.undefined(c));
    let Some(asked) = &options.channels else {
        if common.is_empty() {
            return Err(app_err!(
                "no channel is in both: {} has {}; {} has {} (a map file can rename the reference's columns)",
                run.origin,
                abbreviated_list(&names_of(run)),
                reference.origin,
                abbreviated_list(&names_of(reference))
            ));
        }
        // Every common channel that has a value at every time; the others
        // (a run's centre of pressure while it is off the ground) said.
        let (defined, left_out): (Vec<&str>, Vec<&str>) =
            common.iter().partition(|c| undefined(c).is_none());
        let Some(first) = left_out.first() else {
            return Ok((common.iter().map(|s| s.to_string()).collect(), Vec::new()));
        };
        if defined.is_empty() {
            return Err(app_err!(
                "no channel in both has a value at every time: {}",
                undefined(first).unwrap_or_default()
            ));
        }
        let why = left_out.iter().filter_map(|c| undefined(c)).collect();
        return Ok((defined.iter().map(|s| s.to_string()).collect(), why));
    };
    for c in asked {
        if !common.contains(&c.as_str()) {
            let whose = match (run.column(c).is_some(), reference.column(c).is_some()) {
                (false, false) => "neither",
                (true, false) => "the run but not the reference",
                _ => "the reference but not the run",
            };
            return Err(app_err!(
                "--channels: `{}` is in {whose}; the channels in both are {}",
                abbreviated(c),
                abbreviated_list(&common)
            ));
        }
        if let Some(why) = undefined(c) {
            return Err(app_err!("--channels: {why}"));
        }
    }
    Ok((asked.clone(), Vec::new()))
}

fn names_of(t: &Table) -> Vec<&str> {
    t.names.iter().map(|s| s.as_str()).collect()
}

/// Compares `run` with `reference` after `map` (with the file or dict
/// that names it in messages) has renamed and scaled the reference.
pub fn compare_mapped(
    run: &Table,
    reference: Table,
    map: Option<(&Map, &str)>,
    options: &Options,
) -> Result<(Table, Comparison), AppError> {
    let reference = match map {
        Some((m, origin)) => mapped(&reference, m, origin)?,
        None => reference,
    };
    let result = compare(run, &reference, options)?;
    Ok((reference, result))
}

/// Compares every selected channel of `run` with `reference`.
pub fn compare(run: &Table, reference: &Table, options: &Options) -> Result<Comparison, AppError> {
    let interval = overlap(run, reference)?;
    let rate = rating_rate(options.rating_rate_hz, interval)?;
    let (names, left_out) = selected(run, reference, options)?;
    let inside = |t: &[f64]| {
        t.partition_point(|x| *x < interval[0])..t.partition_point(|x| *x <= interval[1])
    };
    let on = inside(&run.time);
    if on.len() < 2 {
        return Err(app_err!(
            "{}: {} of its samples in the overlap {} to {} s; at least 2 are needed",
            run.origin,
            on.len(),
            interval[0],
            interval[1]
        ));
    }
    let common = Common {
        times: &run.time[on.clone()],
        weights: metrics::trapezoid_weights(&run.time[on.clone()]),
        grid: rating_grid(interval, rate),
        interval,
        rate,
    };
    let mut channels: Vec<(String, ChannelComparison)> = names
        .par_iter()
        .map(|name| {
            let c = run.column(name).expect("selected");
            let m = reference.column(name).expect("selected");
            let own = inside(&reference.time);
            let reference_samples = (&reference.time[own.clone()], &m[own]);
            let compared = channel(
                &common,
                (&run.time, c),
                (&reference.time, m),
                reference_samples,
            );
            (name.clone(), compared)
        })
        .collect();
    channels.sort_by(|a, b| worse_first(&a.1, &b.1));
    Ok(Comparison {
        channels: channels.into_iter().collect(),
        left_out,
    })
}

/// The uniform times of the ISO rating in `interval`, t₀ + k/rate up to
/// its end (a last partial step is not rated; at least 2 times).
fn rating_grid(interval: [f64; 2], rate: f64) -> Vec<f64> {
    let span = (interval[1] - interval[0]) * rate;
    let n = ((span * (1.0 + GRID_ROUNDING)).floor() as usize + 1).max(2);
    let dt = (interval[1] - interval[0]) / (n - 1) as f64;
    let step = if span >= 1.0 { 1.0 / rate } else { dt };
    (0..n)
        .map(|k| (interval[0] + k as f64 * step).min(interval[1]))
        .collect()
}

/// What every channel is compared on.
struct Common<'a> {
    /// The run's times in the overlap.
    times: &'a [f64],
    /// Their trapezoidal weights (s).
    weights: Vec<f64>,
    /// The rating's uniform times.
    grid: Vec<f64>,
    interval: [f64; 2],
    rate: f64,
}

/// A power of two near the largest magnitude of `x` (1 for all zeros):
/// dividing by it is exact, and keeps squares and sums of signals near
/// 1e±300 finite and normal.
fn scale_of(x: &[f64]) -> f64 {
    let a = x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if a > 0.0 {
        power_of_two(a.log2().floor() as i32)
    } else {
        1.0
    }
}

/// 2^e exactly, subnormal ones included (`powi` goes through 1/2^−e,
/// which overflows below 2^−1023).
fn power_of_two(e: i32) -> f64 {
    let e = e.clamp(-1074, 1023);
    if e >= -1022 {
        f64::from_bits(((e + 1023) as u64) << 52)
    } else {
        f64::from_bits(1u64 << (e + 1074))
    }
}

type Samples<'a> = (&'a [f64], &'a [f64]);

/// One channel: the run's and the reference's whole samples (time,
/// value), and the reference's own samples in the overlap for its peaks.
fn channel(
    common: &Common,
    (run_t, run_v): Samples,
    (ref_t, ref_v): Samples,
    (own_t, own_v): Samples,
) -> ChannelComparison {
    let on = run_t.partition_point(|x| *x < common.interval[0]);
    let c = &run_v[on..on + common.times.len()];
    let m = interpolate(ref_t, ref_v, common.times);
    // Both by one power of two: exact, and no overflow in the sums.
    let s = scale_of(c).max(scale_of(&m));
    let (cs, ms): (Vec<f64>, Vec<f64>) = c.iter().zip(&m).map(|(a, b)| (a / s, b / s)).unzip();
    let w = &common.weights;
    let rated = iso18571::rating(
        &scaled(interpolate(run_t, run_v, &common.grid), s),
        &scaled(interpolate(ref_t, ref_v, &common.grid), s),
        1.0 / common.rate,
    );
    let mut peak_t = vec![common.interval[0]];
    peak_t.extend_from_slice(own_t);
    peak_t.push(common.interval[1]);
    let ends = interpolate(ref_t, ref_v, &common.interval);
    let mut peak_v = vec![ends[0]];
    peak_v.extend_from_slice(own_v);
    peak_v.push(ends[1]);
    let compared = ChannelComparison {
        samples: c.len(),
        interval: common.interval,
        rmse: s * metrics::rmse(&cs, &ms, w),
        nrmse: metrics::nrmse(&cs, &ms, w),
        r2: metrics::r_squared(&cs, &ms, w),
        peak: metrics::peaks(common.times, c, &peak_t, &peak_v),
        sprague_geers: metrics::sprague_geers(&cs, &ms, w),
        iso18571: rated,
        notes: Vec::new(),
    };
    noted(compared, &ms)
}

fn scaled(mut v: Vec<f64>, s: f64) -> Vec<f64> {
    for x in &mut v {
        *x /= s;
    }
    v
}

/// `c` with the notes on what is undefined or off the standard.
fn noted(mut c: ChannelComparison, reference: &[f64]) -> ChannelComparison {
    if c.nrmse.is_none() {
        c.notes
            .push("nrmse and r2: the reference is constant".to_string());
    }
    if c.sprague_geers.is_none() {
        c.notes
            .push("sprague_geers: a signal is zero throughout".to_string());
    }
    if reference.iter().all(|x| *x == reference[0]) {
        c.notes.push(
            "iso18571: the reference is constant: no correlation, the phase score takes it as unshifted"
                .to_string(),
        );
    }
    if c.iso18571.rate_hz != iso18571::STANDARD_RATE_HZ {
        c.notes.push(format!(
            "iso18571: rated at {} Hz, not the standard's {} Hz",
            c.iso18571.rate_hz,
            iso18571::STANDARD_RATE_HZ
        ));
    }
    c
}

/// The ordering of the report: the lower ISO rating first, then the
/// larger NRMSE.
fn worse_first(a: &ChannelComparison, b: &ChannelComparison) -> std::cmp::Ordering {
    let nrmse = |x: &ChannelComparison| x.nrmse.unwrap_or(0.0);
    a.iso18571
        .rating
        .total_cmp(&b.iso18571.rating)
        .then(nrmse(b).total_cmp(&nrmse(a)))
}

/// The ISO/TS 18571 grade of a rating: excellent above 0.94, good above
/// 0.80, fair above 0.58, else poor.
pub fn grade(rating: f64) -> &'static str {
    match rating {
        r if r > 0.94 => "excellent",
        r if r > 0.80 => "good",
        r if r > 0.58 => "fair",
        _ => "poor",
    }
}

/// The columns of `compare.csv`, after `channel`.
const CSV_COLUMNS: [&str; 24] = [
    "samples",
    "t_from",
    "t_to",
    "rmse",
    "nrmse",
    "r2",
    "run_max",
    "run_max_t",
    "reference_max",
    "reference_max_t",
    "max_difference",
    "run_min",
    "run_min_t",
    "reference_min",
    "reference_min_t",
    "min_difference",
    "sprague_geers_M",
    "sprague_geers_P",
    "sprague_geers_C",
    "iso18571_corridor",
    "iso18571_phase",
    "iso18571_magnitude",
    "iso18571_slope",
    "iso18571_rating",
];

impl ChannelComparison {
    /// The values of [`CSV_COLUMNS`] (`None`: an empty cell).
    fn csv_values(&self) -> [Option<f64>; 24] {
        let p = &self.peak;
        let sg = self.sprague_geers.as_ref();
        let iso = Some(&self.iso18571);
        [
            Some(self.samples as f64),
            Some(self.interval[0]),
            Some(self.interval[1]),
            Some(self.rmse),
            self.nrmse,
            self.r2,
            Some(p.max.run.value),
            Some(p.max.run.time),
            Some(p.max.reference.value),
            Some(p.max.reference.time),
            Some(p.max.difference),
            Some(p.min.run.value),
            Some(p.min.run.time),
            Some(p.min.reference.value),
            Some(p.min.reference.time),
            Some(p.min.difference),
            sg.map(|s| s.magnitude),
            sg.map(|s| s.phase),
            sg.map(|s| s.combined),
            iso.map(|r| r.corridor),
            iso.map(|r| r.phase),
            iso.map(|r| r.magnitude),
            iso.map(|r| r.slope),
            iso.map(|r| r.rating),
        ]
    }
}

impl Comparison {
    /// `compare.csv`: a row per channel, worst first; an undefined
    /// metric is an empty cell.
    pub fn to_csv(&self) -> String {
        use awp_runtime::results::csv_number;
        let mut s = format!("channel,{}\n", CSV_COLUMNS.join(","));
        for (name, c) in &self.channels {
            s.push_str(&csv_field(name));
            for v in c.csv_values() {
                s.push(',');
                // A metric is finite by construction; an empty cell, as
                // compare.json's null, if one were not.
                let v = v.filter(|x| x.is_finite());
                s.push_str(&v.map(csv_number).unwrap_or_default());
            }
            s.push('\n');
        }
        s
    }
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests;

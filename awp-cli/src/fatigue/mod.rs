//! `awp fatigue`: the rainflow cycles of every channel of a time series
//! (ASTM E1049-85 §5.4.4, see [`rainflow`]), their range histogram and
//! the damage-equivalent loads
//! DEL_m = (Σ nᵢ·Sᵢᵐ / N_eq)^(1/m) for each Wöhler slope m.

pub mod rainflow;

use indexmap::IndexMap;
use serde::Serialize;

use crate::app_err;
use crate::error::{abbreviated, abbreviated_list, AppError};
use crate::table::Table;
use rainflow::Cycle;

/// The Wöhler slopes reported by default.
pub const DEFAULT_SLOPES: [f64; 2] = [3.0, 5.0];
/// The reference number of cycles of a DEL by default.
pub const DEFAULT_EQUIVALENT_CYCLES: f64 = 1e6;
/// Equal-width bins of the range histogram, from 0 to the largest range.
pub const HISTOGRAM_BINS: usize = 32;

/// What to count and how to sum it.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Wöhler slopes m (> 0).
    pub slopes: Vec<f64>,
    /// N_eq (> 0).
    pub equivalent_cycles: f64,
    /// Only these channels [default: every column but the time].
    pub channels: Option<Vec<String>>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            slopes: DEFAULT_SLOPES.to_vec(),
            equivalent_cycles: DEFAULT_EQUIVALENT_CYCLES,
            channels: None,
        }
    }
}

/// The ranges' histogram: `counts[k]` cycles (halves count ½) with a
/// range in [`range_edges[k]`, `range_edges[k + 1]`) (the last bin closed).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Histogram {
    pub range_edges: Vec<f64>,
    pub counts: Vec<f64>,
}

/// One channel's spectrum.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ChannelFatigue {
    /// [range, mean, count] per counted cycle, count 1 or 0.5, in the
    /// order they were counted.
    pub cycles: Vec<[f64; 3]>,
    /// DEL per slope m (the key), in the channel's unit.
    pub del: IndexMap<String, f64>,
    /// The N_eq of the DELs.
    pub n_eq: f64,
    pub histogram: Histogram,
    pub turning_points: usize,
    /// Σ counts.
    pub total_cycles: f64,
    pub max_range: f64,
}

/// Every channel's spectrum, in the series' order.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Spectra {
    pub channels: IndexMap<String, ChannelFatigue>,
    /// The channels not counted, each with why (a row without its value):
    /// said on the terminal, not a part of fatigue.json.
    #[serde(skip)]
    pub left_out: Vec<String>,
}

/// The name of slope `m` in `del`: `3` for 3.0, `3.5` for 3.5.
pub fn slope_key(m: f64) -> String {
    awp_runtime::results::csv_number(m)
}

/// DEL_m of `cycles`.
pub fn damage_equivalent_load(cycles: &[Cycle], m: f64, equivalent_cycles: f64) -> f64 {
    // Ranges relative to the largest keep S^m finite for large m.
    let top = cycles.iter().map(|c| c.range).fold(0.0, f64::max);
    if top == 0.0 {
        return 0.0;
    }
    let sum: f64 = cycles
        .iter()
        .map(|c| c.count * (c.range / top).powf(m))
        .sum();
    let ratio = sum / equivalent_cycles;
    if ratio.is_finite() {
        top * ratio.powf(1.0 / m)
    } else {
        // A tiny equivalent count (1e-320) overflows the ratio, not its
        // m-th root: taken in logarithms.
        top * ((sum.ln() - equivalent_cycles.ln()) / m).exp()
    }
}

fn histogram(cycles: &[Cycle], max_range: f64) -> Histogram {
    let width = max_range / HISTOGRAM_BINS as f64;
    let range_edges = (0..=HISTOGRAM_BINS).map(|k| k as f64 * width).collect();
    let mut counts = vec![0.0; HISTOGRAM_BINS];
    for c in cycles {
        let k = if width > 0.0 {
            ((c.range / width) as usize).min(HISTOGRAM_BINS - 1)
        } else {
            0
        };
        counts[k] += c.count;
    }
    Histogram {
        range_edges,
        counts,
    }
}

/// The spectrum of one history.
pub fn spectrum(history: &[f64], options: &Options) -> ChannelFatigue {
    let (cycles, turning_points) = rainflow::count(history);
    let max_range = cycles.iter().map(|c| c.range).fold(0.0, f64::max);
    let del = options
        .slopes
        .iter()
        .map(|&m| {
            let value = damage_equivalent_load(&cycles, m, options.equivalent_cycles);
            (slope_key(m), value)
        })
        .collect();
    ChannelFatigue {
        histogram: histogram(&cycles, max_range),
        del,
        n_eq: options.equivalent_cycles,
        turning_points,
        total_cycles: cycles.iter().map(|c| c.count).sum(),
        max_range,
        cycles: cycles.iter().map(|c| [c.range, c.mean, c.count]).collect(),
    }
}

/// Wöhler slopes checked: at least one, each positive and finite, none
/// twice.
pub fn check_slopes(slopes: &[f64]) -> Result<(), String> {
    if slopes.is_empty() {
        return Err("expected at least one Wöhler slope".into());
    }
    for (k, &m) in slopes.iter().enumerate() {
        if !(m.is_finite() && m > 0.0) {
            return Err(format!(
                "a Wöhler slope must be a positive number, found {m}"
            ));
        }
        if slopes[..k].contains(&m) {
            return Err(format!("the slope {m} is given twice"));
        }
    }
    Ok(())
}

/// N_eq checked: positive and finite.
pub fn check_equivalent_cycles(n: f64) -> Result<(), String> {
    if n.is_finite() && n > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "the equivalent number of cycles must be a positive number, found {n}"
        ))
    }
}

fn check(options: &Options) -> Result<(), AppError> {
    check_slopes(&options.slopes).map_err(|e| app_err!("--m: {e}"))?;
    check_equivalent_cycles(options.equivalent_cycles).map_err(|e| app_err!("--neq: {e}"))
}

/// Rainflow counters of some channels, fed the rows of a run as they
/// come (a sweep's cases keep no rows): the DELs at the end.
#[derive(Clone, Debug)]
pub struct StreamingSpectra {
    wanted: Vec<String>,
    /// Per wanted channel: its column in the rows and its counter.
    counters: Vec<(usize, rainflow::Rainflow)>,
}

impl StreamingSpectra {
    pub fn new(wanted: Vec<String>) -> StreamingSpectra {
        StreamingSpectra {
            wanted,
            counters: Vec::new(),
        }
    }

    /// `<channel>_del_m<m>` → DEL_m for every counted channel and slope.
    pub fn figures(self, slopes: &[f64], equivalent_cycles: f64) -> IndexMap<String, f64> {
        let mut f = IndexMap::new();
        for ((_, counter), name) in self.counters.into_iter().zip(&self.wanted) {
            let (cycles, _) = counter.finish();
            for &m in slopes {
                let del = damage_equivalent_load(&cycles, m, equivalent_cycles);
                f.insert(format!("{name}_del_m{}", slope_key(m)), del);
            }
        }
        f
    }
}

impl awp_runtime::results::RowSink for StreamingSpectra {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        self.counters =
            self.wanted
                .iter()
                .map(|w| {
                    let k = channels.iter().position(|c| c == w).ok_or_else(|| {
                        std::io::Error::other(format!("no channel `{w}` to count"))
                    })?;
                    Ok((k, rainflow::Rainflow::default()))
                })
                .collect::<std::io::Result<_>>()?;
        Ok(())
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        for (k, counter) in &mut self.counters {
            counter.sample(row[*k]);
        }
        Ok(())
    }
}

/// The spectra of every selected channel of `table`.
pub fn spectra(table: &Table, options: &Options) -> Result<Spectra, AppError> {
    check(options)?;
    let (names, left_out) = match &options.channels {
        None => {
            // Every channel with a value at every time; the others (a
            // run's centre of pressure while it is off the ground) said.
            let (counted, left_out): (Vec<&String>, Vec<&String>) = table
                .names
                .iter()
                .partition(|c| table.undefined(c).is_none());
            if counted.is_empty() {
                if let Some(why) = left_out.first().and_then(|c| table.undefined(c)) {
                    return Err(app_err!("no channel has a value at every time: {why}"));
                }
            }
            let why = left_out.iter().filter_map(|c| table.undefined(c)).collect();
            (counted.into_iter().cloned().collect(), why)
        }
        Some(asked) => {
            for c in asked {
                if table.column(c).is_none() {
                    let names: Vec<&str> = table.names.iter().map(|s| s.as_str()).collect();
                    return Err(app_err!(
                        "--channels: `{}` is not a channel of {} (its channels: {})",
                        abbreviated(c),
                        table.origin,
                        abbreviated_list(&names)
                    ));
                }
                if let Some(why) = table.undefined(c) {
                    return Err(app_err!("--channels: {why}"));
                }
            }
            (asked.clone(), Vec::new())
        }
    };
    let channels = names
        .iter()
        .map(|n| {
            (
                n.clone(),
                spectrum(table.column(n).expect("checked"), options),
            )
        })
        .collect();
    Ok(Spectra { channels, left_out })
}

impl Spectra {
    /// `fatigue.csv`: a row per channel, its turning points, cycles,
    /// largest range and DELs.
    pub fn to_csv(&self, options: &Options) -> String {
        use awp_runtime::results::csv_number;
        let dels: Vec<String> = options
            .slopes
            .iter()
            .map(|m| format!("del_m{}", slope_key(*m)))
            .collect();
        let mut s = format!(
            "channel,turning_points,cycles,max_range,{}\n",
            dels.join(",")
        );
        for (name, f) in &self.channels {
            let mut row = vec![
                crate::compare::csv_field(name),
                f.turning_points.to_string(),
                csv_number(f.total_cycles),
                csv_number(f.max_range),
            ];
            row.extend(f.del.values().map(|v| csv_number(*v)));
            s.push_str(&row.join(","));
            s.push('\n');
        }
        s
    }
}

#[cfg(test)]
mod tests;

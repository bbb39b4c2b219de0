//! Results: the rows of every output channel (kept in memory or streamed
//! to a sink as CSV), and the summary of a run.

use indexmap::IndexMap;
use std::io::Write;

use serde::{Deserialize, Serialize};

use crate::elements::Tyre;
use crate::integrate::{Event, Statistics};

/// Rows of output channels at the output times.
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeries {
    pub channels: Vec<String>,
    /// Row-major values, `channels.len()` per row.
    pub values: Vec<f64>,
}

impl TimeSeries {
    pub fn new(channels: Vec<String>) -> TimeSeries {
        TimeSeries {
            channels,
            values: Vec::new(),
        }
    }

    pub fn push(&mut self, row: &[f64]) {
        assert_eq!(row.len(), self.channels.len(), "one value per channel");
        self.values.extend_from_slice(row);
    }

    pub fn rows(&self) -> usize {
        self.values.len() / self.channels.len().max(1)
    }

    pub fn row(&self, i: usize) -> &[f64] {
        let n = self.channels.len();
        &self.values[i * n..(i + 1) * n]
    }

    /// Index of a channel.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.channels.iter().position(|c| c == name)
    }

    /// All values of one channel.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.index(name)?;
        Some((0..self.rows()).map(|i| self.row(i)[k]).collect())
    }

    /// As CSV text with a header row; numbers in shortest round-trip form
    /// (see [`CsvRows`]).
    pub fn to_csv(&self) -> String {
        let mut csv = CsvRows::new(Vec::new());
        let written = csv
            .begin(&self.channels)
            .and_then(|()| (0..self.rows()).try_for_each(|i| csv.row(self.row(i))));
        written.expect("writing to memory cannot fail");
        String::from_utf8(csv.into_inner()).expect("CSV text is ASCII")
    }
}

/// Where a run's output rows go as they are computed: kept in memory (a
/// [`TimeSeries`]), written out as CSV ([`CsvRows`]), or both (a pair of
/// sinks).
pub trait RowSink {
    /// The channel names, once, before any row.
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()>;
    /// One row: a value per channel, the time (s) first.
    fn row(&mut self, row: &[f64]) -> std::io::Result<()>;
    /// Whether the sink keeps rows at all: a run whose sink does not
    /// skips computing its output rows (its summary comes from the
    /// solution's steps, which it does not need them for).
    fn wants_rows(&self) -> bool {
        true
    }
    /// Whether the run's summary needs the extremes of `channel`: a sink
    /// that keeps only some of them (a sweep's figures) spares the others'
    /// bookkeeping and refinement, their extremes then NaN.
    fn extremes_of(&self, _channel: &str) -> bool {
        true
    }
    /// Asked at every integration step: an error stops the run there
    /// (an interrupt by its caller), as a row's write error does.
    fn keep_going(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}

impl RowSink for TimeSeries {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        self.channels = channels.to_vec();
        self.values.clear();
        Ok(())
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.push(row);
        Ok(())
    }
}

impl<T: RowSink + ?Sized> RowSink for &mut T {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        (**self).begin(channels)
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        (**self).row(row)
    }

    fn wants_rows(&self) -> bool {
        (**self).wants_rows()
    }

    fn extremes_of(&self, channel: &str) -> bool {
        (**self).extremes_of(channel)
    }

    fn keep_going(&mut self) -> std::io::Result<()> {
        (**self).keep_going()
    }
}

/// Rows that go nowhere: a run wanted for its summary alone (a sweep's
/// case), which therefore computes no output rows.
#[derive(Clone, Copy, Debug, Default)]
pub struct Discard;

impl RowSink for Discard {
    fn begin(&mut self, _: &[String]) -> std::io::Result<()> {
        Ok(())
    }

    fn row(&mut self, _: &[f64]) -> std::io::Result<()> {
        Ok(())
    }

    fn wants_rows(&self) -> bool {
        false
    }
}

/// A sink that may be absent (`None` keeps nothing and wants no rows).
impl<T: RowSink> RowSink for Option<T> {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        self.as_mut().map_or(Ok(()), |s| s.begin(channels))
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.as_mut().map_or(Ok(()), |s| s.row(row))
    }

    fn wants_rows(&self) -> bool {
        self.as_ref().is_some_and(|s| s.wants_rows())
    }

    fn extremes_of(&self, channel: &str) -> bool {
        match self {
            Some(s) => s.extremes_of(channel),
            None => true,
        }
    }

    fn keep_going(&mut self) -> std::io::Result<()> {
        self.as_mut().map_or(Ok(()), |s| s.keep_going())
    }
}

impl<A: RowSink, B: RowSink> RowSink for (A, B) {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        self.0.begin(channels)?;
        self.1.begin(channels)
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.0.row(row)?;
        self.1.row(row)
    }

    fn wants_rows(&self) -> bool {
        self.0.wants_rows() || self.1.wants_rows()
    }

    fn extremes_of(&self, channel: &str) -> bool {
        self.0.extremes_of(channel) || self.1.extremes_of(channel)
    }

    fn keep_going(&mut self) -> std::io::Result<()> {
        self.0.keep_going()?;
        self.1.keep_going()
    }
}

/// Rows written as CSV text as they come: a header row of the channel
/// names, then one line per row, each number by [`csv_number`] (an
/// undefined one, NaN, as an empty cell). Nothing
/// is kept but the line being written, so memory stays bounded however
/// long the run.
#[derive(Debug)]
pub struct CsvRows<W: Write> {
    out: W,
    line: Vec<u8>,
}

impl<W: Write> CsvRows<W> {
    pub fn new(out: W) -> Self {
        CsvRows {
            out,
            line: Vec::new(),
        }
    }

    /// The writer, with everything written so far.
    pub fn into_inner(self) -> W {
        self.out
    }
}

impl<W: Write> RowSink for CsvRows<W> {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        self.line.clear();
        self.line.extend_from_slice(channels.join(",").as_bytes());
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.line.clear();
        let mut digits = zmij::Buffer::new();
        for (k, &v) in row.iter().enumerate() {
            if k > 0 {
                self.line.push(b',');
            }
            // An undefined value (NaN: no centre of pressure while no
            // tyre carries load) is an empty cell.
            if !v.is_nan() {
                self.line
                    .extend_from_slice(shortest(&mut digits, v).as_bytes());
            }
        }
        self.line.push(b'\n');
        self.out.write_all(&self.line)
    }
}

/// A number as it is written to CSV: the shortest digits that read back
/// as the same f64 (Schubfach, by the `zmij` crate), plain (`0.125`,
/// `5` rather than `5.0`) from 1e-5 to below 1e16 and with an exponent
/// outside (`1e+308`, not 309 digits; `-1.5e-7`); `NaN`, `inf`, `-inf`.
pub fn csv_number(v: f64) -> String {
    shortest(&mut zmij::Buffer::new(), v).to_string()
}

/// [`csv_number`]'s text in `digits`, without an allocation.
fn shortest(digits: &mut zmij::Buffer, v: f64) -> &str {
    let text = digits.format(v);
    text.strip_suffix(".0").unwrap_or(text)
}

/// Extremes of one channel.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ChannelSummary {
    pub min: f64,
    pub t_min: f64,
    pub max: f64,
    pub t_max: f64,
}

/// The summary of a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Per channel (not `t`).
    pub channels: IndexMap<String, ChannelSummary>,
    /// For each tyre, the intervals [t_off, t_on] it was off the ground.
    pub lift_off: IndexMap<String, Vec<[f64; 2]>>,
    pub events: Vec<Event>,
    pub statistics: Statistics,
    /// Wall time of the run (s): everything from the settings' check to
    /// the summary, the rows' writing included.
    pub wall_time_s: f64,
    /// The part of `wall_time_s` that computed (s): the equilibrium, the
    /// integration, every output row's channels and the extremes; without
    /// handing the rows to their sink (`write_time_s`).
    #[serde(default)]
    pub compute_time_s: f64,
    /// The part of `wall_time_s` spent by the rows' sink (s): formatting
    /// and writing the CSV, keeping the plots' traces.
    #[serde(default)]
    pub write_time_s: f64,
    /// What the run did that its models do not cover (a tyre deflected
    /// beyond its radius), one sentence each.
    #[serde(default)]
    pub warnings: Vec<String>,
    /// How close the machine came to tipping (`None` if no tyre ever
    /// carried load).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stability: Option<StabilitySummary>,
}

/// The least stability margin of a run (see [`crate::stability`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StabilitySummary {
    /// The least distance (m) from the centre of pressure to the support
    /// polygon's nearest edge over the rows evaluated (0: on a tipping
    /// line), and its first time (s).
    pub min_margin: f64,
    pub t_min: f64,
    /// That edge, by the tyres at its ends.
    pub edge: [String; 2],
    /// The centre of pressure then (m, ground axes x and z).
    pub cop: [f64; 2],
    /// The least tyre force of the run over a quarter of the weight the
    /// tyres carry at the static equilibrium it started from (`None` for a
    /// run from a given state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_wheel_load_fraction: Option<f64>,
    /// Output rows without a centre of pressure (no tyre carried load):
    /// their cop and margin cells are empty.
    pub unsupported_rows: usize,
}

impl Summary {
    /// The summary of a run: every channel's extremes (`channels`, see
    /// [`crate::extremes`]), and the lift-off intervals of `tyres` (the
    /// channels of the system's first elements, one per wheel;
    /// `initially_off` those off the ground at t = 0) from the switches
    /// among `events`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        channels: IndexMap<String, ChannelSummary>,
        events: &[Event],
        tyres: &[String],
        initially_off: &[String],
        t_end: f64,
        statistics: &Statistics,
        wall_time_s: f64,
    ) -> Summary {
        let mut lift_off = IndexMap::new();
        for (wheel, tyre) in tyres.iter().enumerate() {
            lift_off.insert(
                tyre.clone(),
                lift_off_intervals(events, wheel, initially_off.contains(tyre), t_end),
            );
        }
        Summary {
            channels,
            lift_off,
            events: events.to_vec(),
            statistics: statistics.clone(),
            wall_time_s,
            compute_time_s: wall_time_s,
            write_time_s: 0.0,
            warnings: Vec::new(),
            stability: None,
        }
    }
}

/// Every channel's extremes over the rows of `series` alone (the samples;
/// a run's summary has the solution's, see [`crate::extremes`]).
pub fn sample_extremes(series: &TimeSeries) -> IndexMap<String, ChannelSummary> {
    let mut channels = IndexMap::new();
    for (k, name) in series.channels.iter().enumerate().skip(1) {
        let mut s = ChannelSummary {
            min: f64::INFINITY,
            t_min: 0.0,
            max: f64::NEG_INFINITY,
            t_max: 0.0,
        };
        for i in 0..series.rows() {
            let r = series.row(i);
            if r[k] < s.min {
                s.min = r[k];
                s.t_min = r[0];
            }
            if r[k] > s.max {
                s.max = r[k];
                s.t_max = r[0];
            }
        }
        channels.insert(name.clone(), s);
    }
    channels
}

/// The intervals [t_off, t_on] (s) in which tyre `wheel` (element `wheel`:
/// the tyres come first) was off the ground, from its contact switches.
fn lift_off_intervals(
    events: &[Event],
    wheel: usize,
    off_at_start: bool,
    t_end: f64,
) -> Vec<[f64; 2]> {
    let mut intervals = Vec::new();
    let mut off = off_at_start.then_some(0.0);
    let contact = events.iter().filter_map(|e| match e.switched {
        Some(s) if s.element == wheel && s.indicator == Tyre::CONTACT => Some((e.t, s.rising)),
        _ => None,
    });
    for (t, touches_down) in contact {
        if !touches_down {
            off = Some(t);
        } else if let Some(t0) = off.take() {
            intervals.push([t0, t]);
        }
    }
    if let Some(t0) = off {
        intervals.push([t0, t_end]);
    }
    intervals
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_extremes_and_lift_off_intervals() {
        let mut s = TimeSeries::new(vec!["t".into(), "F_fl".into()]);
        for (t, f) in [(0.0, 5.0), (0.1, 0.0), (0.2, -1.0), (0.3, 7.0)] {
            s.push(&[t, f]);
        }
        let contact = |t: f64, rising: bool| Event {
            t,
            element: "F_fl".into(),
            what: (if rising { "touch-down" } else { "lift-off" }).into(),
            switched: Some(crate::integrate::Switched {
                element: 0,
                indicator: Tyre::CONTACT,
                rising,
            }),
        };
        // The tyre's clamp switching does not end a lift-off.
        let clamp = Event {
            t: 0.27,
            element: "F_fl".into(),
            what: "force clamp off".into(),
            switched: Some(crate::integrate::Switched {
                element: 0,
                indicator: Tyre::CLAMP,
                rising: true,
            }),
        };
        let events = vec![
            contact(0.05, false),
            contact(0.25, true),
            clamp,
            contact(0.28, false),
        ];
        let sum = Summary::new(
            sample_extremes(&s),
            &events,
            &["F_fl".into()],
            &[],
            0.3,
            &Statistics::default(),
            0.0,
        );
        let c = &sum.channels["F_fl"];
        assert_eq!((c.min, c.t_min, c.max, c.t_max), (-1.0, 0.2, 7.0, 0.3));
        assert_eq!(sum.lift_off["F_fl"], vec![[0.05, 0.25], [0.28, 0.3]]);
        assert_eq!(s.to_csv(), "t,F_fl\n0,5\n0.1,0\n0.2,-1\n0.3,7\n");
        // Shortest digits, plain from 1e-5 to below 1e16, an exponent outside; every number reads back.
        for (v, text) in [
            (1e308, "1e+308"),
            (-1.5e-7, "-1.5e-7"),
            (0.001, "0.001"),
            (1e-4, "0.0001"),
            (1e-5, "0.00001"),
            (-0.0, "-0"),
            (9.5e15, "9500000000000000"),
            (1e16, "1e+16"),
            (123456.75, "123456.75"),
            (f64::MIN_POSITIVE, "2.2250738585072014e-308"),
        ] {
            assert_eq!(csv_number(v), text);
            assert_eq!(text.parse::<f64>().unwrap(), v);
        }
        assert_eq!(s.column("F_fl").unwrap(), vec![5.0, 0.0, -1.0, 7.0]);
        // The summary round-trips through JSON (the events' typed switch is
        // not part of their written form).
        let text = serde_json::to_string(&sum).unwrap();
        let back: Summary = serde_json::from_str(&text).unwrap();
        assert_eq!(serde_json::to_string(&back).unwrap(), text);
        assert_eq!((back.channels, back.lift_off), (sum.channels, sum.lift_off));
    }
}

//! The lines a plot draws, kept in bounded memory however long the run.
//!
//! Rows come in as a run computes them (or as a CSV file is read). Up to
//! [`EXACT_ROWS`] rows are kept as they are; beyond, each channel keeps
//! only its smallest and largest value (with their times) in each of
//! [`BUCKETS`] equal time intervals, whose width doubles whenever the rows
//! go past the last: at three or more intervals per pixel of a figure the
//! drawn line is the same, and memory stays a few megabytes.

use std::io;

use awp_runtime::results::RowSink;

/// Rows kept exactly (a 50 s run at 100 Hz, the reference curb run's
/// 5001 rows, and so on).
pub const EXACT_ROWS: usize = 20_000;

/// Time intervals per channel once the rows are too many to keep.
pub const BUCKETS: usize = 4096;

/// Samples beyond this magnitude are left out of plots: an axis spanning
/// ±1e308 overflows the drawing library's arithmetic.
const PLOT_LIMIT: f64 = 1e150;

/// Whether a value can be drawn: finite, within ±[`PLOT_LIMIT`].
fn plottable(v: f64) -> bool {
    v.abs() <= PLOT_LIMIT
}

/// One channel's first, smallest, largest and last sample (t, value) in
/// one time interval (M4 aggregation: the line drawn through them covers
/// the same pixels as the line through every sample).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cell {
    first: (f64, f64),
    min: (f64, f64),
    max: (f64, f64),
    last: (f64, f64),
}

impl Cell {
    const EMPTY: Cell = Cell {
        first: (0.0, f64::NAN),
        min: (0.0, f64::INFINITY),
        max: (0.0, f64::NEG_INFINITY),
        last: (0.0, f64::NAN),
    };

    fn is_empty(&self) -> bool {
        self.first.1.is_nan()
    }

    fn add(&mut self, t: f64, v: f64) {
        if self.is_empty() {
            self.first = (t, v);
        }
        self.last = (t, v);
        if v < self.min.1 {
            self.min = (t, v);
        }
        if v > self.max.1 {
            self.max = (t, v);
        }
    }

    /// The cell of `a`'s interval followed by `b`'s.
    fn merge(a: Cell, b: Cell) -> Cell {
        if a.is_empty() {
            return b;
        }
        if b.is_empty() {
            return a;
        }
        Cell {
            first: a.first,
            min: if b.min.1 < a.min.1 { b.min } else { a.min },
            max: if b.max.1 > a.max.1 { b.max } else { a.max },
            last: b.last,
        }
    }

    /// Its points in time order, each once (none when empty).
    fn points(&self, out: &mut Vec<(f64, f64)>) {
        if self.is_empty() {
            return;
        }
        let mut p = [self.first, self.min, self.max, self.last];
        p.sort_by(|a, b| a.0.total_cmp(&b.0));
        for q in p {
            if out.last() != Some(&q) {
                out.push(q);
            }
        }
    }
}

/// Per-channel extremes over [`BUCKETS`] intervals of `width` s from `t0`.
#[derive(Clone, Debug)]
struct Buckets {
    t0: f64,
    width: f64,
    /// `BUCKETS` cells per channel after `t`, channel-major.
    cells: Vec<Cell>,
    channels: usize,
}

impl Buckets {
    fn new(t0: f64, span: f64, channels: usize) -> Buckets {
        // The rows so far fill half the intervals, leaving room to grow.
        let width = (2.0 * span / BUCKETS as f64).max(f64::MIN_POSITIVE);
        Buckets {
            t0,
            width,
            cells: vec![Cell::EMPTY; BUCKETS * channels],
            channels,
        }
    }

    /// Halves the resolution: interval pairs merged, the width doubled.
    fn coarsen(&mut self) {
        for c in 0..self.channels {
            let cells = &mut self.cells[c * BUCKETS..(c + 1) * BUCKETS];
            for i in 0..BUCKETS / 2 {
                cells[i] = Cell::merge(cells[2 * i], cells[2 * i + 1]);
            }
            cells[BUCKETS / 2..].fill(Cell::EMPTY);
        }
        self.width *= 2.0;
    }

    /// A row (time first); values that cannot be drawn are NaN already.
    fn add(&mut self, row: &[f64]) {
        let t = row[0];
        let mut k = ((t - self.t0) / self.width).max(0.0);
        while k >= BUCKETS as f64 {
            self.coarsen();
            k = ((t - self.t0) / self.width).max(0.0);
        }
        let k = k as usize;
        for (c, &v) in row[1..].iter().enumerate() {
            if !v.is_nan() {
                self.cells[c * BUCKETS + k].add(t, v);
            }
        }
    }

    fn points(&self, channel: usize) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for cell in &self.cells[channel * BUCKETS..(channel + 1) * BUCKETS] {
            cell.points(&mut out);
        }
        out
    }
}

/// The drawable lines of a set of channels against their time `t`.
#[derive(Clone, Debug, Default)]
pub struct Traces {
    channels: Vec<String>,
    /// Where `t` is among the channels.
    time: usize,
    /// Rows (`t` first, then the other channels), while there are few.
    exact: Vec<f64>,
    /// Instead, once there are many.
    buckets: Option<Buckets>,
    /// Per channel, samples left out as not drawable.
    skipped: Vec<usize>,
    rows: usize,
    /// The time of the last row.
    t_last: f64,
    /// The row being taken in, reordered.
    scratch: Vec<f64>,
    /// The first row (counting from 1) whose time is before the one
    /// before it, if any.
    backwards: Option<usize>,
}

impl Traces {
    /// The rows taken in.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The channel names, as the rows have them.
    pub fn channels(&self) -> &[String] {
        &self.channels
    }

    /// The index of `name` among the values after `t`.
    fn value_index(&self, name: &str) -> Option<usize> {
        let k = self.channels.iter().position(|c| c == name)?;
        (k != self.time).then(|| if k < self.time { k } else { k - 1 })
    }

    /// The first row (counting from 1) whose time goes back, if any.
    pub fn time_goes_back(&self) -> Option<usize> {
        self.backwards
    }

    /// Whether the lines are reduced to interval extremes (many rows).
    pub fn is_reduced(&self) -> bool {
        self.buckets.is_some()
    }

    /// The drawable (t, value) points of `name` in time order, and how
    /// many of its samples were left out (non-finite or beyond ±1e150).
    pub fn line(&self, name: &str) -> Option<(Vec<(f64, f64)>, usize)> {
        let c = self.value_index(name)?;
        let points = match &self.buckets {
            Some(b) => b.points(c),
            None => {
                let width = self.channels.len();
                self.exact
                    .chunks_exact(width)
                    .map(|r| (r[0], r[c + 1]))
                    .filter(|(_, v)| !v.is_nan())
                    .collect()
            }
        };
        Some((points, self.skipped[c]))
    }

    /// Time first, values not drawable as NaN (and counted).
    fn reorder(&mut self, row: &[f64], out: &mut Vec<f64>) {
        out.clear();
        out.push(row[self.time]);
        let values = row
            .iter()
            .enumerate()
            .filter(|(k, _)| *k != self.time)
            .map(|(_, v)| *v);
        for (c, v) in values.enumerate() {
            if plottable(v) {
                out.push(v);
            } else {
                self.skipped[c] += 1;
                out.push(f64::NAN);
            }
        }
    }

    /// From exact rows to intervals, once there are too many.
    fn switch_to_buckets(&mut self) {
        let width = self.channels.len();
        let t0 = self.exact[0];
        let mut b = Buckets::new(t0, self.t_last - t0, width - 1);
        for r in self.exact.chunks_exact(width) {
            b.add(r);
        }
        self.exact = Vec::new();
        self.buckets = Some(b);
    }
}

impl RowSink for Traces {
    /// Needs a `t` channel to draw against.
    fn begin(&mut self, channels: &[String]) -> io::Result<()> {
        let time = channels.iter().position(|c| c == "t").ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidData, "no `t` column to plot against")
        })?;
        *self = Traces {
            channels: channels.to_vec(),
            time,
            skipped: vec![0; channels.len().saturating_sub(1)],
            ..Traces::default()
        };
        Ok(())
    }

    /// A row whose time cannot be drawn is left out whole.
    fn row(&mut self, row: &[f64]) -> io::Result<()> {
        if !plottable(row[self.time]) {
            self.skipped.iter_mut().for_each(|s| *s += 1);
            return Ok(());
        }
        let mut r = std::mem::take(&mut self.scratch);
        self.reorder(row, &mut r);
        self.rows += 1;
        if self.rows > 1 && r[0] < self.t_last && self.backwards.is_none() {
            self.backwards = Some(self.rows);
        }
        self.t_last = r[0];
        match &mut self.buckets {
            Some(b) => b.add(&r),
            None => {
                self.exact.extend_from_slice(&r);
                if self.rows > EXACT_ROWS {
                    self.switch_to_buckets();
                }
            }
        }
        self.scratch = r;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn traces(rows: impl Iterator<Item = [f64; 3]>) -> Traces {
        let mut tr = Traces::default();
        tr.begin(&["x".into(), "t".into(), "y".into()]).unwrap();
        for r in rows {
            tr.row(&r).unwrap();
        }
        tr
    }

    #[test]
    fn few_rows_are_kept_exactly_and_undrawable_ones_counted() {
        let rows = [
            [1.0, 0.0, 5.0],
            [f64::INFINITY, 0.1, 6.0],
            [3.0, 0.2, 1e300],
            [4.0, f64::NAN, 0.0],
        ];
        let tr = traces(rows.into_iter());
        assert_eq!(tr.rows(), 3);
        assert!(!tr.is_reduced());
        assert_eq!(tr.time_goes_back(), None);
        let back = traces([[0.0, 1.0, 0.0], [0.0, 2.0, 0.0], [0.0, 1.5, 0.0]].into_iter());
        assert_eq!(back.time_goes_back(), Some(3));
        assert_eq!(tr.line("x").unwrap(), (vec![(0.0, 1.0), (0.2, 3.0)], 2));
        assert_eq!(tr.line("y").unwrap(), (vec![(0.0, 5.0), (0.1, 6.0)], 2));
        assert!(tr.line("t").is_none() && tr.line("z").is_none());
    }

    #[test]
    fn many_rows_keep_every_interval_extreme_in_bounded_memory() {
        // A million rows of a sine with one spike: the spike and the
        // sine's peaks survive, and far fewer points are kept.
        let n = 1_000_000;
        let spike = 777_777;
        let rows = (0..n).map(|i| {
            let t = i as f64 * 1e-3;
            let y = if i == spike { 50.0 } else { (t * 0.7).sin() };
            [-y, t, y]
        });
        let tr = traces(rows);
        let (pts, skipped) = tr.line("y").unwrap();
        assert_eq!((tr.rows(), skipped), (n, 0));
        assert!(tr.is_reduced() && pts.len() <= 4 * BUCKETS, "{}", pts.len());
        assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
        let top = pts
            .iter()
            .cloned()
            .fold((0.0, f64::MIN), |a, p| if p.1 > a.1 { p } else { a });
        assert_eq!(top, (spike as f64 * 1e-3, 50.0));
        let low = pts.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert!((low + 1.0).abs() < 1e-6, "{low}");
        // The first and last samples are kept: the line spans the run.
        assert_eq!(pts[0], (0.0, 0.0));
        let t_end = (n - 1) as f64 * 1e-3;
        assert_eq!(pts[pts.len() - 1], (t_end, (t_end * 0.7).sin()));
        let (neg, _) = tr.line("x").unwrap();
        assert_eq!(neg.iter().map(|p| p.1).fold(f64::MAX, f64::min), -50.0);
    }

    #[test]
    fn a_header_without_t_is_refused() {
        let mut tr = Traces::default();
        assert!(tr.begin(&["a".into()]).is_err());
    }
}

//! The envelope charts of load cases: per pin component one PNG
//! (`envelope_<channel>.png`) with a bar per case from its least to its
//! largest value, the governing cases coloured and the envelope's bounds
//! drawn across.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::case::CaseResult;
use super::envelope::{Envelope, EnvelopeEntry};
use crate::app_err;
use crate::error::{printable, AppError};
use crate::plot::{encode_png, register_font};

/// The prefix of the charts' file names.
pub const CHART_PREFIX: &str = "envelope_";

/// The components a pin channel's name ends with.
const PIN_COMPONENTS: [&str; 6] = ["Fx", "Fy", "Fz", "Mx", "My", "Mz"];

const HEIGHT: u32 = 720;
/// Width per case (px), within [MIN_WIDTH, MAX_WIDTH].
const CASE_WIDTH: u32 = 20;
const MIN_WIDTH: u32 = 1000;
const MAX_WIDTH: u32 = 4000;
/// Case labels: pixels per character, and the most characters shown.
const LABEL_CHAR: u32 = 7;
const LABEL_CHARS: usize = 40;
/// The least distance between two case labels (px).
const LABEL_PITCH: f64 = 15.0;

const BAR: RGBColor = RGBColor(158, 188, 218);
const MAX_CASE: RGBColor = RGBColor(214, 39, 40);
const MIN_CASE: RGBColor = RGBColor(31, 119, 180);
const BOTH_CASE: RGBColor = RGBColor(148, 103, 189);

/// One chart per pin channel of the envelope: (file name, PNG bytes).
pub fn envelope_charts(
    results: &[CaseResult],
    envelope: &Envelope,
) -> Result<Vec<(String, Vec<u8>)>, AppError> {
    // Every pin of any case (cases may be of different models).
    let mut pins: Vec<&String> = Vec::new();
    for p in results.iter().flat_map(|c| &c.pins) {
        if !pins.contains(&p) {
            pins.push(p);
        }
    }
    let mut files = Vec::new();
    for pin in pins {
        if let Some(entry) = envelope.channels.get(pin) {
            let png = chart(pin, results, entry)?;
            files.push((format!("{CHART_PREFIX}{pin}.png"), png));
        }
    }
    Ok(files)
}

/// The charts of pin components (`envelope_<joint>_<Fx…Mz>.png`) already
/// in `dir` (none if it cannot be read): an earlier run's, not a user's
/// other files.
pub fn existing(dir: &std::path::Path) -> Vec<String> {
    crate::output::file_names_in(dir, |n| {
        let stem = n
            .strip_prefix(CHART_PREFIX)
            .and_then(|n| n.strip_suffix(".png"));
        stem.is_some_and(|s| PIN_COMPONENTS.iter().any(|c| s.ends_with(&format!("_{c}"))))
    })
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Each case's name under its bar, written upwards from the axis at `y`.
fn draw_case_labels(
    root: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    chart: &Chart,
    results: &[CaseResult],
    y: f64,
) -> Result<(), String> {
    let style = TextStyle::from(("sans-serif", 13).into_font())
        .transform(FontTransform::Rotate270)
        .pos(Pos::new(HPos::Right, VPos::Center));
    // Every case's label while they fit, else every k-th.
    let (x0, _) = chart.backend_coord(&(0.0, y));
    let (x1, _) = chart.backend_coord(&(1.0, y));
    let every = (LABEL_PITCH / (x1 - x0).max(1) as f64).ceil().max(1.0) as usize;
    for (i, c) in results.iter().enumerate().step_by(every) {
        let (px, py) = chart.backend_coord(&(i as f64, y));
        root.draw(&Text::new(
            label(&c.name, c.status == "ok"),
            (px, py + 8),
            style.clone(),
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The unit of a pin component channel (`pin_f_Fy` N, `pin_f_Mz` N·m).
fn unit(channel: &str) -> &'static str {
    match channel.rsplit('_').next().and_then(|c| c.chars().next()) {
        Some('M') => "N·m",
        _ => "N",
    }
}

/// A case name as drawn: control characters as spaces, cut after
/// [`LABEL_CHARS`].
fn label(name: &str, ok: bool) -> String {
    let mut s: String = printable(name).chars().take(LABEL_CHARS).collect();
    if name.chars().count() > LABEL_CHARS {
        s.push('…');
    }
    if !ok {
        s.push_str(" (failed)");
    }
    s
}

/// The chart's title: the envelope's bounds with their cases and times.
fn title(channel: &str, entry: &EnvelopeEntry) -> String {
    format!(
        "{channel}: max {:.4e} {u} ({}, t = {:.3} s), min {:.4e} {u} ({}, t = {:.3} s)",
        entry.max.value,
        label(&entry.max.case, true),
        entry.max.t,
        entry.min.value,
        label(&entry.min.case, true),
        entry.min.t,
        u = unit(channel)
    )
}

fn chart(
    channel: &str,
    results: &[CaseResult],
    entry: &EnvelopeEntry,
) -> Result<Vec<u8>, AppError> {
    register_font()?;
    let n = results.len();
    let w = (CASE_WIDTH * n as u32 + 300).clamp(MIN_WIDTH, MAX_WIDTH);
    let longest = results
        .iter()
        .map(|c| label(&c.name, c.status == "ok").chars().count())
        .max()
        .unwrap_or(1) as u32;
    let label_area = (LABEL_CHAR * longest + 30).min(HEIGHT / 2);
    let (lo, hi) = (entry.min.value, entry.max.value);
    let pad = ((hi - lo) * 0.06).max(1e-9 * hi.abs().max(lo.abs()).max(1.0));
    // The thinnest bar: 2 px of the plot's height.
    let plot_height = (HEIGHT - label_area - 80) as f64;
    let min_bar = 2.0 * (hi - lo + 2.0 * pad) / plot_height;
    let mut buf = vec![255u8; (w * HEIGHT * 3) as usize];
    let err =
        |e: &dyn std::fmt::Display| app_err!("cannot draw the envelope chart of {channel}: {e}");
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let title = title(channel, entry);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(label_area)
            .y_label_area_size(100)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), (lo - pad)..(hi + pad))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(format!("{channel} ({})", unit(channel)))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(|e| err(&e))?;
        for (bound, colour) in [(hi, MAX_CASE), (lo, MIN_CASE)] {
            chart
                .draw_series(LineSeries::new(
                    [(-0.5, bound), (n as f64 - 0.5, bound)],
                    colour.stroke_width(1),
                ))
                .map_err(|e| err(&e))?;
        }
        let bars = results.iter().enumerate().filter_map(|(i, c)| {
            let e = c.extremes.get(channel)?;
            let colour = match (c.name == entry.max.case, c.name == entry.min.case) {
                (true, true) => BOTH_CASE,
                (true, false) => MAX_CASE,
                (false, true) => MIN_CASE,
                _ => BAR,
            };
            let x = i as f64;
            // A case of constant load still shows, as a bar of min_bar.
            let half = ((min_bar - (e.max - e.min)) / 2.0).max(0.0);
            Some(Rectangle::new(
                [(x - 0.32, e.min - half), (x + 0.32, e.max + half)],
                colour.filled(),
            ))
        });
        chart.draw_series(bars).map_err(|e| err(&e))?;
        draw_case_labels(&root, &chart, results, lo - pad).map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    encode_png(&buf, w, HEIGHT)
        .map_err(|e| app_err!("cannot encode the envelope chart of {channel}: {e}"))
}

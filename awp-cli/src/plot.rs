//! PNG plots of a run (plotters' bitmap backend with an embedded font, so
//! that they render on a machine without any font library).

use std::sync::OnceLock;

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::FontStyle;

use crate::app_err;
use crate::error::AppError;
use crate::report::{Layout, SweepResults};
use crate::traces::Traces;

/// DejaVu Sans (free licence, see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

pub(crate) fn register_font() -> Result<(), AppError> {
    static DONE: OnceLock<Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "cannot load the embedded font".to_string())
    })
    .clone()
    .map_err(AppError)
}

const WIDTH: u32 = 1400;
const PANEL_HEIGHT: u32 = 360;

/// One panel: channels sharing an axis.
pub struct Panel {
    pub title: String,
    /// Axis label with unit, e.g. `force (N)`.
    pub y_label: String,
    pub channels: Vec<String>,
    /// Intervals to shade per channel (lift-off).
    pub shaded: Vec<(String, Vec<[f64; 2]>)>,
    /// A note per channel for its legend (what an element acts on).
    pub notes: Vec<(String, String)>,
}

/// What to plot: a file name and its panels.
pub struct Figure {
    pub file: String,
    pub title: String,
    pub panels: Vec<Panel>,
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(188, 189, 34),
    RGBColor(127, 127, 127),
];

/// Named lines of (t, value) points.
type Lines = Vec<(String, Vec<(f64, f64)>)>;

/// A panel's chart: time (s) against the panel's quantity.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Turns a drawing error into a message naming what was drawn.
type DrawError<'a> = &'a dyn Fn(&dyn std::fmt::Display) -> AppError;

/// Relative margin above and below the lines of a panel.
const Y_PADDING: f64 = 0.05;

/// Smallest half height of a panel's y range, relative to its values, so
/// that a constant line still gets an axis.
const MIN_RELATIVE_Y_PAD: f64 = 1e-9;

/// Renders one figure to PNG bytes; `compare` is overlaid dashed with
/// its label.
pub fn render(
    figure: &Figure,
    series: &Traces,
    compare: Option<(&Traces, &str)>,
) -> Result<Vec<u8>, AppError> {
    register_font()?;
    let height = PANEL_HEIGHT * figure.panels.len() as u32 + 50;
    let mut buf = vec![255u8; (WIDTH * height * 3) as usize];
    let err = |e: &dyn std::fmt::Display| app_err!("cannot draw {}: {e}", figure.file);
    {
        let root = BitMapBackend::with_buffer(&mut buf, (WIDTH, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (top, body) = root.split_vertically(50);
        top.titled(&figure.title, ("sans-serif", 26))
            .map_err(|e| err(&e))?;
        let areas = body.split_evenly((figure.panels.len(), 1));
        for (panel, area) in figure.panels.iter().zip(areas) {
            draw_panel(&area, panel, series, compare, &err)?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    encode_png(&buf, WIDTH, height).map_err(|e| app_err!("cannot encode {}: {e}", figure.file))
}

/// The panel's channels in `series`, their non-finite samples left out
/// with a warning on stderr.
fn panel_lines(panel: &Panel, series: &Traces) -> Lines {
    let mut skipped = 0;
    let lines = panel
        .channels
        .iter()
        .filter_map(|c| {
            let (points, left_out) = series.line(c)?;
            skipped += left_out;
            Some((c.clone(), points))
        })
        .collect();
    if skipped > 0 {
        eprintln!(
            "warning: {skipped} non-finite or out-of-range (beyond ±1e150) samples of `{}` left out of the plot",
            panel.title
        );
    }
    lines
}

/// The time range and the padded value range of some lines, if they
/// have any point.
fn extent(lines: &Lines, others: &Lines) -> Option<(f64, f64, f64, f64)> {
    let all = lines.iter().chain(others).flat_map(|(_, v)| v.iter());
    let (mut t0, mut t1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(t, y) in all {
        t0 = t0.min(t);
        t1 = t1.max(t);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !t0.is_finite() {
        return None;
    }
    if t1 <= t0 {
        t1 = t0 + 1.0;
    }
    let pad = ((y1 - y0) * Y_PADDING).max(MIN_RELATIVE_Y_PAD * y1.abs().max(1.0));
    Some((t0, t1, y0 - pad, y1 + pad))
}

/// Width (px) of the strip right of each panel that holds its legend, so
/// that the legend never covers the data.
const LEGEND_WIDTH: u32 = 300;
/// Height (px) of one legend entry.
const LEGEND_ROW: i32 = 19;
/// The longest label a legend shows (characters).
const LEGEND_CHARS: usize = 34;

/// One legend entry: its label, colour and whether it is dashed.
type Entry = (String, RGBColor, bool);

fn draw_panel(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    panel: &Panel,
    series: &Traces,
    compare: Option<(&Traces, &str)>,
    err: DrawError,
) -> Result<(), AppError> {
    let lines = panel_lines(panel, series);
    let others = match compare {
        Some((other, _)) => panel_lines(panel, other),
        None => Vec::new(),
    };
    let Some((t0, t1, y0, y1)) = extent(&lines, &others) else {
        return Ok(());
    };
    let width = area.dim_in_pixel().0;
    let (plot_area, legend_area) = area.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(&panel.title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(95)
        .build_cartesian_2d(t0..t1, y0..y1)
        .map_err(|e| err(&e))?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(|e| err(&e))?;
    draw_shaded(&mut chart, panel, &lines, (y0, y1), err)?;
    let mut legend = draw_lines(&mut chart, panel, &lines, series.is_reduced(), err)?;
    if let Some((_, other_label)) = compare {
        legend.extend(draw_compared(
            &mut chart,
            &lines,
            &others,
            other_label,
            err,
        )?);
    }
    draw_legend(&legend_area, &legend, err)
}

/// The legend in its strip: a line sample and the label per entry, in as
/// many entries as fit (the rest counted).
fn draw_legend(
    area: &DrawingArea<BitMapBackend, plotters::coord::Shift>,
    entries: &[Entry],
    err: DrawError,
) -> Result<(), AppError> {
    let top = 40;
    let fit = ((area.dim_in_pixel().1 as i32 - top) / LEGEND_ROW).max(1) as usize;
    let shown = if entries.len() > fit {
        fit - 1
    } else {
        entries.len()
    };
    let font = ("sans-serif", 14).into_font();
    for (k, (label, colour, dashed)) in entries.iter().take(shown).enumerate() {
        let y = top + k as i32 * LEGEND_ROW;
        let style = colour.stroke_width(2);
        let segments: &[(i32, i32)] = if *dashed {
            &[(4, 12), (18, 26)]
        } else {
            &[(4, 26)]
        };
        for &(a, b) in segments {
            area.draw(&PathElement::new(vec![(a, y), (b, y)], style))
                .map_err(|e| err(&e))?;
        }
        let text = shortened(label, LEGEND_CHARS);
        area.draw(&Text::new(text, (32, y - 8), font.clone().color(&BLACK)))
            .map_err(|e| err(&e))?;
    }
    if shown < entries.len() {
        let y = top + shown as i32 * LEGEND_ROW;
        let more = format!("… and {} more", entries.len() - shown);
        area.draw(&Text::new(more, (32, y - 8), font.color(&BLACK)))
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// A label cut to `n` characters.
fn shortened(label: &str, n: usize) -> String {
    match label.char_indices().nth(n) {
        Some((k, _)) => format!("{}…", &label[..k]),
        None => label.to_string(),
    }
}

/// The colour of the `i`-th line of a panel: the ten of the common
/// palette, then colours picked from hues a golden angle apart at three
/// lightness levels, each kept only if it is well apart (in RGB) from all
/// before it, so that any number of lines have distinct colours.
pub fn line_colour(i: usize) -> RGBColor {
    static COLOURS: OnceLock<Vec<RGBColor>> = OnceLock::new();
    let colours = COLOURS.get_or_init(|| distinct_colours(PICKED_COLOURS));
    colours
        .get(i)
        .copied()
        .unwrap_or_else(|| candidate_colour(i))
}

/// How many line colours are picked apart from each other (beyond, the
/// candidates are used as they come).
const PICKED_COLOURS: usize = 256;
/// The RGB distance the picked colours keep at first; it shrinks when no
/// candidate is that far from all picked so far.
const FIRST_COLOUR_DISTANCE: f64 = 70.0;

/// The `k`-th candidate colour.
fn candidate_colour(k: usize) -> RGBColor {
    const GOLDEN_TURN: f64 = 0.381_966_011_250_105;
    const LIGHTNESS: [f64; 3] = [0.35, 0.5, 0.65];
    let hue = (k as f64 * GOLDEN_TURN + 0.05).fract();
    let RGBAColor(r, g, b, _) = HSLColor(hue, 0.75, LIGHTNESS[k % LIGHTNESS.len()]).to_rgba();
    RGBColor(r, g, b)
}

fn colour_distance(a: &RGBColor, b: &RGBColor) -> f64 {
    let d = |x: u8, y: u8| (x as f64 - y as f64).powi(2);
    (d(a.0, b.0) + d(a.1, b.1) + d(a.2, b.2)).sqrt()
}

/// The palette, then candidates at least a distance from all picked
/// before, the distance shrinking as candidates run out: `n` colours.
fn distinct_colours(n: usize) -> Vec<RGBColor> {
    const TRIES_PER_DISTANCE: usize = 500;
    let mut picked = PALETTE.to_vec();
    let (mut k, mut distance, mut tries) = (0, FIRST_COLOUR_DISTANCE, 0);
    while picked.len() < n {
        let c = candidate_colour(k);
        k += 1;
        tries += 1;
        if picked.iter().all(|p| colour_distance(p, &c) >= distance) {
            picked.push(c);
            tries = 0;
        } else if tries >= TRIES_PER_DISTANCE {
            distance *= 0.8;
            tries = 0;
        }
    }
    picked
}

/// Each line's colour: by its place in the panel.
fn colour_of(lines: &Lines, name: &str) -> Option<RGBColor> {
    lines.iter().position(|(c, _)| c == name).map(line_colour)
}

fn draw_shaded(
    chart: &mut Chart,
    panel: &Panel,
    lines: &Lines,
    (y0, y1): (f64, f64),
    err: DrawError,
) -> Result<(), AppError> {
    for (k, (name, intervals)) in panel.shaded.iter().enumerate() {
        let colour = colour_of(lines, name).unwrap_or(line_colour(k));
        chart
            .draw_series(
                intervals
                    .iter()
                    .map(|[a, b]| Rectangle::new([(*a, y0), (*b, y1)], colour.mix(0.15).filled())),
            )
            .map_err(|e| err(&e))?;
    }
    Ok(())
}

/// The panel's lines; returns their legend entries.
fn draw_lines(
    chart: &mut Chart,
    panel: &Panel,
    lines: &Lines,
    reduced: bool,
    err: DrawError,
) -> Result<Vec<Entry>, AppError> {
    let mut legend = Vec::new();
    for (i, (name, pts)) in lines.iter().enumerate() {
        let colour = line_colour(i);
        let mut label = name.clone();
        if let Some((_, note)) = panel.notes.iter().find(|(c, n)| c == name && !n.is_empty()) {
            label = format!("{name} ({note})");
        }
        if panel.shaded.iter().any(|(c, v)| c == name && !v.is_empty()) {
            label.push_str(", shaded: off the ground");
        }
        let style = colour.stroke_width(2);
        // A reduced line zigzags between interval extremes: drawn as one
        // path its sharp joins would be mitred into spikes, so it is
        // drawn segment by segment.
        if reduced {
            chart.draw_series(pts.windows(2).map(|w| PathElement::new(w.to_vec(), style)))
        } else {
            chart.draw_series(LineSeries::new(pts.iter().copied(), style))
        }
        .map_err(|e| err(&e))?;
        legend.push((label, colour, false));
    }
    Ok(legend)
}

/// The compared run's lines, dashed, in the colours of the same channels;
/// returns their legend entries.
fn draw_compared(
    chart: &mut Chart,
    lines: &Lines,
    others: &Lines,
    other_label: &str,
    err: DrawError,
) -> Result<Vec<Entry>, AppError> {
    let mut legend = Vec::new();
    for (name, pts) in others {
        let colour = colour_of(lines, name).unwrap_or(line_colour(0));
        chart
            .draw_series(DashedLineSeries::new(
                pts.iter().copied(),
                8,
                5,
                colour.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        legend.push((format!("{name} ({other_label})"), colour, true));
    }
    Ok(legend)
}

pub(crate) fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut writer = enc.write_header()?;
        writer.write_image_data(rgb)?;
    }
    Ok(out)
}

const COORDINATES_FILE: &str = "coordinates.png";
const TYRES_FILE: &str = "tyre_forces.png";
const PINS_FILE: &str = "pin_reactions.png";
const ELEMENTS_FILE: &str = "element_moments.png";

/// The file of every figure [`figures`] may draw.
pub const FIGURE_FILES: [&str; 4] = [COORDINATES_FILE, TYRES_FILE, PINS_FILE, ELEMENTS_FILE];

/// The standard figures: coordinates (as the study's Figure 12), tyre
/// forces with lift-off shaded (Figure 13), pin reactions, and the force
/// elements' moments.
pub fn figures(layout: &Layout) -> Vec<Figure> {
    let mut out = vec![coordinate_figure(layout)];
    out.extend(tyre_figure(layout));
    out.extend(pin_figure(layout));
    out.extend(element_figure(layout));
    out
}

fn panel(title: &str, y_label: &str, channels: Vec<String>) -> Panel {
    Panel {
        title: title.into(),
        y_label: y_label.into(),
        channels,
        shaded: vec![],
        notes: vec![],
    }
}

/// The coordinates in unit `unit`.
fn coordinates_in(layout: &Layout, unit: &str) -> Vec<String> {
    layout
        .coordinates
        .iter()
        .zip(&layout.coordinate_units)
        .filter(|(_, u)| u.as_str() == unit)
        .map(|(c, _)| c.clone())
        .collect()
}

fn coordinate_figure(layout: &Layout) -> Figure {
    let lin = coordinates_in(layout, "m");
    let ang = coordinates_in(layout, "rad");
    let mut panels = Vec::new();
    if !lin.is_empty() {
        panels.push(panel("Displacements", "displacement (m)", lin));
    }
    if !ang.is_empty() {
        panels.push(panel("Rotations", "angle (rad)", ang));
    }
    Figure {
        file: COORDINATES_FILE.into(),
        title: "Generalised coordinates".into(),
        panels,
    }
}

fn tyre_figure(layout: &Layout) -> Option<Figure> {
    if layout.tyres.is_empty() {
        return None;
    }
    Some(Figure {
        file: TYRES_FILE.into(),
        title: "Tyre forces".into(),
        panels: vec![Panel {
            shaded: layout.lift_off.clone(),
            ..panel(
                "Vertical tyre forces (shaded: off the ground)",
                "force (N)",
                layout.tyres.clone(),
            )
        }],
    })
}

fn pin_figure(layout: &Layout) -> Option<Figure> {
    if layout.pins.is_empty() {
        return None;
    }
    let containing = |part: &str| -> Vec<String> {
        layout
            .pins
            .iter()
            .filter(|c| c.contains(part))
            .cloned()
            .collect()
    };
    Some(Figure {
        file: PINS_FILE.into(),
        title: "Pin reactions (in the parent body's axes)".into(),
        panels: vec![
            panel("Pin forces", "force (N)", containing("_F")),
            panel("Pin bending moments", "moment (N·m)", containing("_M")),
        ],
    })
}

fn element_figure(layout: &Layout) -> Option<Figure> {
    let mut panels = Vec::new();
    for (unit, title, label) in [
        ("N·m", "Element moments", "moment (N·m)"),
        ("N", "Element forces", "force (N)"),
    ] {
        let ch: Vec<String> = layout
            .elements
            .iter()
            .filter(|(_, u)| u == unit)
            .map(|(c, _)| c.clone())
            .collect();
        if !ch.is_empty() {
            panels.push(Panel {
                notes: layout.element_bodies.clone(),
                ..panel(title, label, ch)
            });
        }
    }
    if panels.is_empty() {
        return None;
    }
    Some(Figure {
        file: ELEMENTS_FILE.into(),
        title: "Force elements".into(),
        panels,
    })
}

/// One output of a sweep against one of its parameters (failed cases
/// left out).
pub fn render_sweep(results: &SweepResults, x: &str, y: &str) -> Result<Vec<u8>, AppError> {
    register_font()?;
    let xi = results
        .parameters
        .iter()
        .position(|p| p == x)
        .ok_or_else(|| app_err!("`{x}` is not a varied parameter"))?;
    let pts: Vec<(f64, f64)> = results
        .rows
        .iter()
        .filter(|r| r.is_ok())
        .filter_map(|r| r.figures.get(y).map(|v| (r.values[xi], *v)))
        .collect();
    if pts.is_empty() {
        return Err(app_err!(
            "no successful case has the figure `{y}`; the figures are {}",
            results.figure_names().join(", ")
        ));
    }
    let (w, h) = (1000u32, 650u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let err = |e: &dyn std::fmt::Display| app_err!("cannot draw the sweep plot: {e}");
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (x0, x1) = pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.0), b.max(p.0))
            });
        let (y0, y1) = pts
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let px = ((x1 - x0) * 0.05).max(1e-12 * x1.abs().max(1.0));
        let py = ((y1 - y0) * 0.05).max(1e-12 * y1.abs().max(1.0));
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{y} against {x}"), ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(100)
            .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc(x)
            .y_desc(y)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .draw()
            .map_err(|e| err(&e))?;
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, PALETTE[0].filled())))
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    encode_png(&buf, w, h).map_err(|e| app_err!("cannot encode the sweep plot: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_number_of_lines_have_distinct_colours() {
        // The palette used to repeat after 8: pin_b_Fz drawn as pin_f_Fx.
        // Every two of the first 40 lines (more than any shipped panel
        // has) are well apart in RGB; all of 200 at least differ.
        let colours: Vec<RGBColor> = (0..200).map(line_colour).collect();
        for (i, a) in colours.iter().enumerate() {
            for (j, b) in colours.iter().enumerate().skip(i + 1) {
                assert_ne!((a.0, a.1, a.2), (b.0, b.1, b.2), "lines {i} and {j}");
                if j < 40 {
                    let d = colour_distance(a, b);
                    assert!(d > 25.0, "lines {i} and {j}: {a:?} {b:?} ({d:.1} apart)");
                }
            }
        }
        assert_eq!(line_colour(0), PALETTE[0]);
    }

    #[test]
    fn element_panels_say_what_each_element_acts_on() {
        let layout = Layout {
            elements: vec![("M_b".into(), "N·m".into()), ("F_c".into(), "N".into())],
            element_bodies: vec![
                ("M_b".into(), "pin_b: sm–boom".into()),
                ("F_c".into(), "on sm, boom".into()),
            ],
            ..Layout::default()
        };
        let f = element_figure(&layout).unwrap();
        let titles: Vec<&str> = f.panels.iter().map(|p| p.title.as_str()).collect();
        assert_eq!(titles, ["Element moments", "Element forces"]);
        assert_eq!(f.panels[0].notes[0].1, "pin_b: sm–boom");
    }
}

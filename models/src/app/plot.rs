//! PNG plots of a run (plotters' bitmap backend with an embedded font, so
//! that they render on a machine without any font library).

use std::sync::OnceLock;

use awp_runtime::results::TimeSeries;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::AppError;
use crate::app_err;

/// DejaVu Sans (free licence, see `assets/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn register_font() -> Result<(), AppError> {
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
}

/// What to plot: a file name and its panels.
pub struct Figure {
    pub file: String,
    pub title: String,
    pub panels: Vec<Panel>,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn column(series: &TimeSeries, name: &str) -> Option<Vec<(f64, f64)>> {
    let t = series.column("t")?;
    let v = series.column(name)?;
    Some(t.into_iter().zip(v).collect())
}

/// Renders one figure to PNG bytes; `compare` is overlaid dashed with
/// its label.
pub fn render(
    figure: &Figure,
    series: &TimeSeries,
    compare: Option<(&TimeSeries, &str)>,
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
            let lines: Vec<(String, Vec<(f64, f64)>)> = panel
                .channels
                .iter()
                .filter_map(|c| column(series, c).map(|v| (c.clone(), v)))
                .collect();
            let others: Vec<(String, Vec<(f64, f64)>)> = match compare {
                Some((other, _)) => panel
                    .channels
                    .iter()
                    .filter_map(|c| column(other, c).map(|v| (c.clone(), v)))
                    .collect(),
                None => Vec::new(),
            };
            let all = lines.iter().chain(&others).flat_map(|(_, v)| v.iter());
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
                continue;
            }
            if t1 <= t0 {
                t1 = t0 + 1.0;
            }
            let pad = ((y1 - y0) * 0.05).max(1e-9 * y1.abs().max(1.0));
            let (y0, y1) = (y0 - pad, y1 + pad);
            let mut chart = ChartBuilder::on(&area)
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
            for (k, (name, intervals)) in panel.shaded.iter().enumerate() {
                let colour = lines
                    .iter()
                    .position(|(c, _)| c == name)
                    .map(|i| PALETTE[i % PALETTE.len()])
                    .unwrap_or(PALETTE[k % PALETTE.len()]);
                chart
                    .draw_series(intervals.iter().map(|[a, b]| {
                        Rectangle::new([(*a, y0), (*b, y1)], colour.mix(0.15).filled())
                    }))
                    .map_err(|e| err(&e))?;
            }
            for (i, (name, pts)) in lines.iter().enumerate() {
                let colour = PALETTE[i % PALETTE.len()];
                let label = if panel.shaded.iter().any(|(c, v)| c == name && !v.is_empty()) {
                    format!("{name} (shaded: off the ground)")
                } else {
                    name.clone()
                };
                chart
                    .draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label(label)
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], colour.stroke_width(2))
                    });
            }
            if let Some((_, other_label)) = compare {
                for (name, pts) in &others {
                    let i = lines.iter().position(|(c, _)| c == name).unwrap_or(0);
                    let colour = PALETTE[i % PALETTE.len()];
                    chart
                        .draw_series(DashedLineSeries::new(
                            pts.iter().copied(),
                            8,
                            5,
                            colour.stroke_width(2),
                        ))
                        .map_err(|e| err(&e))?
                        .label(format!("{name} ({other_label})"))
                        .legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 10, y)], colour.stroke_width(2))
                        });
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .label_font(("sans-serif", 15))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    encode_png(&buf, WIDTH, height).map_err(|e| app_err!("cannot encode {}: {e}", figure.file))
}

fn encode_png(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, png::EncodingError> {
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

/// The channel groups of a run, as `summary.json` records them.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct Layout {
    pub coordinates: Vec<String>,
    pub coordinate_units: Vec<String>,
    pub tyres: Vec<String>,
    /// Other elements with their units (`N` or `N·m`).
    pub elements: Vec<(String, String)>,
    pub pins: Vec<String>,
    pub lift_off: Vec<(String, Vec<[f64; 2]>)>,
}

/// The standard figures: coordinates (as the study's Figure 12), tyre
/// forces with lift-off shaded (Figure 13), pin reactions, and the force
/// elements' moments.
pub fn figures(layout: &Layout) -> Vec<Figure> {
    let mut out = Vec::new();
    let lin: Vec<String> = layout
        .coordinates
        .iter()
        .zip(&layout.coordinate_units)
        .filter(|(_, u)| u.as_str() == "m")
        .map(|(c, _)| c.clone())
        .collect();
    let ang: Vec<String> = layout
        .coordinates
        .iter()
        .zip(&layout.coordinate_units)
        .filter(|(_, u)| u.as_str() == "rad")
        .map(|(c, _)| c.clone())
        .collect();
    let mut panels = Vec::new();
    if !lin.is_empty() {
        panels.push(Panel {
            title: "Displacements".into(),
            y_label: "displacement (m)".into(),
            channels: lin,
            shaded: vec![],
        });
    }
    if !ang.is_empty() {
        panels.push(Panel {
            title: "Rotations".into(),
            y_label: "angle (rad)".into(),
            channels: ang,
            shaded: vec![],
        });
    }
    out.push(Figure {
        file: "coordinates.png".into(),
        title: "Generalised coordinates".into(),
        panels,
    });
    if !layout.tyres.is_empty() {
        out.push(Figure {
            file: "tyre_forces.png".into(),
            title: "Tyre forces".into(),
            panels: vec![Panel {
                title: "Vertical tyre forces (shaded: wheel off the ground)".into(),
                y_label: "force (N)".into(),
                channels: layout.tyres.clone(),
                shaded: layout.lift_off.clone(),
            }],
        });
    }
    if !layout.pins.is_empty() {
        let forces: Vec<String> = layout
            .pins
            .iter()
            .filter(|c| c.contains("_F"))
            .cloned()
            .collect();
        let moments: Vec<String> = layout
            .pins
            .iter()
            .filter(|c| c.contains("_M"))
            .cloned()
            .collect();
        out.push(Figure {
            file: "pin_reactions.png".into(),
            title: "Pin reactions (in the parent body's axes)".into(),
            panels: vec![
                Panel {
                    title: "Pin forces".into(),
                    y_label: "force (N)".into(),
                    channels: forces,
                    shaded: vec![],
                },
                Panel {
                    title: "Pin bending moments".into(),
                    y_label: "moment (N·m)".into(),
                    channels: moments,
                    shaded: vec![],
                },
            ],
        });
    }
    let mut panels = Vec::new();
    for unit in ["N·m", "N"] {
        let ch: Vec<String> = layout
            .elements
            .iter()
            .filter(|(_, u)| u == unit)
            .map(|(c, _)| c.clone())
            .collect();
        if !ch.is_empty() {
            let (title, label) = if unit == "N" {
                ("Element forces", "force (N)")
            } else {
                ("Element moments on the axles", "moment (N·m)")
            };
            panels.push(Panel {
                title: title.into(),
                y_label: label.into(),
                channels: ch,
                shaded: vec![],
            });
        }
    }
    if !panels.is_empty() {
        out.push(Figure {
            file: "element_moments.png".into(),
            title: "Force elements".into(),
            panels,
        });
    }
    out
}

/// One output of a sweep against one of its parameters (failed cases
/// left out).
pub fn render_sweep(
    results: &super::sweep::SweepResults,
    x: &str,
    y: &str,
) -> Result<Vec<u8>, AppError> {
    register_font()?;
    let xi = results
        .parameters
        .iter()
        .position(|p| p == x)
        .ok_or_else(|| app_err!("`{x}` is not a varied parameter"))?;
    let pts: Vec<(f64, f64)> = results
        .rows
        .iter()
        .filter(|r| r.status == "ok")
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

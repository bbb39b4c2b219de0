//! The overlay figures of a comparison: per channel, the run and the
//! reference (dashed) over the compared interval, the metrics in the
//! title and the rating in the legend.

use awp_runtime::results::RowSink;

use super::{grade, ChannelComparison, Comparison, Table};
use crate::error::AppError;
use crate::plot::{render, Figure, Panel};
use crate::traces::Traces;

/// A channel's samples of `table` inside `interval`, as plot traces.
fn traces(table: &Table, name: &str, interval: [f64; 2]) -> Traces {
    let mut tr = Traces::default();
    let k = table
        .names
        .iter()
        .position(|n| n == name)
        .expect("compared");
    let names = ["t".to_string(), name.to_string()];
    // Traces in memory cannot fail.
    let _ = tr.begin(&names);
    for (t, v) in table.time.iter().zip(&table.columns[k]) {
        if (interval[0]..=interval[1]).contains(t) {
            let _ = tr.row(&[*t, *v]);
        }
    }
    tr
}

/// The longest channel part of an overlay's file name (characters):
/// file systems refuse names beyond 255 bytes.
const MAX_STEM: usize = 120;

/// A file name for a channel: characters other than letters, digits,
/// `-`, `_` and `.` become `_`, and a long name is cut.
fn file_stem(name: &str) -> String {
    name.chars()
        .take(MAX_STEM)
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The overlay figures already in `dir` (none if it cannot be read).
pub fn existing(dir: &std::path::Path) -> Vec<String> {
    crate::output::file_names_in(dir, |n| n.starts_with("overlay_") && n.ends_with(".png"))
}

fn title(name: &str, c: &ChannelComparison) -> String {
    let nrmse = c.nrmse.map_or("–".to_string(), |x| format!("{x:.2e}"));
    let r = &c.iso18571;
    format!(
            "{name}: ISO/TS 18571 rating {:.3} ({}): corridor {:.2}, phase {:.2}, magnitude {:.2}, slope {:.2}; NRMSE {nrmse}",
            r.rating,
            grade(r.rating),
            r.corridor,
            r.phase,
            r.magnitude,
            r.slope
        )
}

/// One PNG per compared channel: (file name, bytes), the names unique.
pub fn overlays(
    comparison: &Comparison,
    run: &Table,
    reference: &Table,
) -> Result<Vec<(String, Vec<u8>)>, AppError> {
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for (name, c) in &comparison.channels {
        let mut stem = format!("overlay_{}", file_stem(name));
        while files.iter().any(|(f, _)| *f == format!("{stem}.png")) {
            stem.push('_');
        }
        let figure = Figure {
            file: format!("{stem}.png"),
            title: title(name, c),
            panels: vec![Panel {
                title: String::new(),
                y_label: name.clone(),
                channels: vec![name.clone()],
                shaded: Vec::new(),
                notes: Vec::new(),
            }],
        };
        let label = format!("ref., rating {:.3}", c.iso18571.rating);
        let png = render(
            &figure,
            &traces(run, name, c.interval),
            Some((&traces(reference, name, c.interval), &label)),
        )?;
        files.push((figure.file, png));
    }
    Ok(files)
}

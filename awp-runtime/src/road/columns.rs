//! Numeric columns of the CSV files that measured profiles and time
//! histories come in.

use std::path::Path;

/// The most samples a sampled road (measured or ISO 8608) may have, per
/// side: 2e6 is 100 km at the default ISO spacing of 5 cm, and about 50 MB
/// of spline. Refused before any work.
pub const MAX_ROAD_SAMPLES: f64 = 2e6;

/// The largest road or time-history file read (bytes): far above the
/// [`MAX_ROAD_SAMPLES`] rows a road may have, so `/dev/zero` given as one
/// is refused instead of read until memory runs out.
pub const MAX_ROAD_FILE_BYTES: u64 = 256 << 20;

/// A text file of at most [`MAX_ROAD_FILE_BYTES`].
fn read_capped(path: &Path) -> std::io::Result<String> {
    use std::io::Read;
    let too_large = || {
        std::io::Error::other(format!(
            "larger than {} MB, not a road or time-history file",
            MAX_ROAD_FILE_BYTES >> 20
        ))
    };
    let file = std::fs::File::open(path)?;
    // A regular file's size is known without reading it.
    if file.metadata()?.len() > MAX_ROAD_FILE_BYTES {
        return Err(too_large());
    }
    let mut text = String::new();
    file.take(MAX_ROAD_FILE_BYTES + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > MAX_ROAD_FILE_BYTES {
        return Err(too_large());
    }
    Ok(text)
}

/// Two or three numeric columns of a CSV file.
pub type Columns = (Vec<f64>, Vec<f64>, Option<Vec<f64>>);

/// Reads `min..=max` numeric columns of a CSV file (a header row is
/// allowed); a bad line is an error naming the file and the line.
pub fn csv_columns(path: &Path, min: usize, max: usize) -> Result<Columns, String> {
    let name = path.display();
    let text = read_capped(path).map_err(|e| format!("{name}: {e}"))?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .flexible(true)
        .from_reader(text.as_bytes());
    let (mut a, mut b, mut c) = (Vec::new(), Vec::new(), Vec::new());
    let mut width = None;
    for (k, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| format!("{name}: {e}"))?;
        let line = rec.position().map(|p| p.line()).unwrap_or(k as u64 + 1);
        let values: Result<Vec<f64>, _> = rec.iter().map(|f| f.parse::<f64>()).collect();
        let values = match values {
            Ok(v) => v,
            // A header row is allowed as the first record.
            Err(_) if k == 0 => continue,
            Err(_) => {
                let found = rec.iter().collect::<Vec<_>>().join(",");
                return Err(format!(
                    "{name}, line {line}: expected numbers, found `{}`",
                    shortened(&found)
                ));
            }
        };
        if values.len() < min || values.len() > max {
            return Err(format!(
                "{name}, line {line}: expected {} columns, found {}",
                if min == max {
                    min.to_string()
                } else {
                    format!("{min} to {max}")
                },
                values.len()
            ));
        }
        if *width.get_or_insert(values.len()) != values.len() {
            return Err(format!(
                "{name}, line {line}: {} columns where the lines before have {}",
                values.len(),
                width.unwrap_or(0)
            ));
        }
        if let Some(v) = values.iter().find(|v| !v.is_finite()) {
            return Err(format!("{name}, line {line}: {v} is not a finite number"));
        }
        if a.len() as f64 >= MAX_ROAD_SAMPLES {
            return Err(format!(
                "{name}, line {line}: more than the {MAX_ROAD_SAMPLES:.0e} samples a road or time history may have"
            ));
        }
        a.push(values[0]);
        b.push(values[1]);
        if values.len() > 2 {
            c.push(values[2]);
        }
    }
    if a.len() < 2 {
        return Err(format!("{name}: at least two data lines are needed"));
    }
    let c = if c.is_empty() { None } else { Some(c) };
    Ok((a, b, c))
}

/// A found text for a message: at most [`SHOWN_CHARS`] characters.
fn shortened(text: &str) -> String {
    match text.char_indices().nth(SHOWN_CHARS) {
        Some((k, _)) => format!("{}…", &text[..k]),
        None => text.to_string(),
    }
}

/// The characters of a bad line a message shows.
const SHOWN_CHARS: usize = 60;

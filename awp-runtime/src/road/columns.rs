//! Numeric columns of the CSV files that measured profiles and time
//! histories come in.

use std::path::Path;

/// Two or three numeric columns of a CSV file.
pub type Columns = (Vec<f64>, Vec<f64>, Option<Vec<f64>>);

/// Reads `min..=max` numeric columns of a CSV file (a header row is
/// allowed); a bad line is an error naming the file and the line.
pub fn csv_columns(path: &Path, min: usize, max: usize) -> Result<Columns, String> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{name}: {e}"))?;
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
                return Err(format!(
                    "{name}, line {line}: expected numbers, found `{}`",
                    rec.iter().collect::<Vec<_>>().join(",")
                ))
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

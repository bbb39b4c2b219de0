//! Files in and out: JSON read into typed values with errors that name the
//! file and the line and column (malformed JSON) or the JSON path and what
//! was expected; CSV time series read line by line.

use std::path::{Path, PathBuf};

use awp_runtime::results::{RowSink, TimeSeries};
use serde::de::DeserializeOwned;

use crate::app_err;
use crate::error::AppError;

/// The largest input file read (bytes): scenarios, parameter and sweep
/// files are far smaller; `/dev/zero` given as one is refused, not read
/// until memory runs out. (Result series, read line by line, have no cap.)
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

thread_local! {
    /// The files [`read`] on this thread while [`reading`] collects them.
    static READ: std::cell::RefCell<Option<Vec<PathBuf>>> = const { std::cell::RefCell::new(None) };
}

/// `f()`, and every file [`read`] on this thread while it ran: the inputs
/// a command's files name (scenario, parameter files and those they
/// extend, sweep and load-case files), which its results must not replace.
pub fn reading<T>(f: impl FnOnce() -> T) -> (T, Vec<PathBuf>) {
    let before = READ.with(|r| r.borrow_mut().replace(Vec::new()));
    let out = f();
    let read = READ.with(|r| std::mem::replace(&mut *r.borrow_mut(), before));
    (out, read.unwrap_or_default())
}

/// Reads a text file, naming it in the error; a UTF-8 byte-order mark is
/// dropped.
pub fn read(path: &Path) -> Result<String, AppError> {
    use std::io::Read;
    READ.with(|r| {
        if let Some(read) = r.borrow_mut().as_mut() {
            read.push(path.to_path_buf());
        }
    });
    let name = path.display();
    let file = std::fs::File::open(path).map_err(|e| app_err!("cannot read {name}: {e}"))?;
    let too_large = || {
        app_err!(
            "{name}: larger than {} MB, not an input file of awp",
            MAX_INPUT_BYTES >> 20
        )
    };
    // A regular file's size is known without reading it.
    if file.metadata().map(|m| m.len()).unwrap_or(0) > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| app_err!("cannot read {name}: {e}"))?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large());
    }
    let text = String::from_utf8(bytes).map_err(|e| app_err!("{name}: not UTF-8 text: {e}"))?;
    Ok(text
        .strip_prefix('\u{feff}')
        .map(str::to_string)
        .unwrap_or(text))
}

/// Parses JSON text once into a JSON value; a syntax error or a key given
/// twice in one object names the origin, the line and the column.
pub fn parse_json(text: &str, origin: &str) -> Result<serde_json::Value, AppError> {
    serde_json::from_str::<UniqueKeys>(text)
        .map(|v| v.0)
        .map_err(|e| {
            app_err!(
                "{origin}: malformed JSON at line {}, column {}: {}",
                e.line(),
                e.column(),
                strip_position(&e.to_string())
            )
        })
}

/// A JSON value read with every object's keys unique: serde_json's own
/// `Value` keeps the last of two equal keys silently, which would let a
/// misspelt copy of a setting pass unnoticed.
struct UniqueKeys(serde_json::Value);

impl<'de> serde::Deserialize<'de> for UniqueKeys {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(UniqueKeysVisitor).map(UniqueKeys)
    }
}

struct UniqueKeysVisitor;

impl<'de> serde::de::Visitor<'de> for UniqueKeysVisitor {
    type Value = serde_json::Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_bool<E>(self, v: bool) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_i64<E>(self, v: i64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_u64<E>(self, v: u64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_f64<E>(self, v: f64) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_str<E>(self, v: &str) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_string<E>(self, v: String) -> Result<Self::Value, E> {
        Ok(v.into())
    }
    fn visit_unit<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_none<E>(self) -> Result<Self::Value, E> {
        Ok(serde_json::Value::Null)
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<Self::Value, A::Error> {
        let mut out = Vec::new();
        while let Some(UniqueKeys(v)) = seq.next_element()? {
            out.push(v);
        }
        Ok(out.into())
    }
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            if out.contains_key(&key) {
                return Err(serde::de::Error::custom(format!(
                    "the key `{key}` is given twice"
                )));
            }
            let UniqueKeys(v) = map.next_value()?;
            out.insert(key, v);
        }
        Ok(out.into())
    }
}

/// Parses JSON text into `T`: syntax first (line and column), then the
/// JSON path of a wrong or missing key and what was expected.
pub fn parse<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T, AppError> {
    from_value(&parse_json(text, origin)?, origin)
}

/// Reads and parses a JSON file into `T`.
pub fn load<T: DeserializeOwned>(path: &Path) -> Result<T, AppError> {
    parse(&read(path)?, &path.display().to_string())
}

/// Reads the JSON file that `origin` names at its key `key` (a scenario's
/// `parameters`, a sweep's `base`): a file that cannot be read is an
/// error naming `origin` and the key as well; a mistake inside the file
/// names that file.
pub fn load_referenced(
    path: &Path,
    origin: &str,
    key: &str,
) -> Result<serde_json::Value, AppError> {
    let text = read(path).map_err(|e| app_err!("{origin}: at `{key}`: {e}"))?;
    parse_json(&text, &path.display().to_string())
}

/// Deserialises a JSON value into `T`; errors name the JSON path.
pub fn from_value<T: DeserializeOwned>(
    value: &serde_json::Value,
    origin: &str,
) -> Result<T, AppError> {
    serde_path_to_error::deserialize(value).map_err(|e| path_error(origin, &e))
}

fn path_error<E: std::fmt::Display>(origin: &str, e: &serde_path_to_error::Error<E>) -> AppError {
    let path = e.path().to_string();
    let inner = in_plain_words(&strip_position(&e.inner().to_string()));
    if path == "." || path.is_empty() {
        app_err!("{origin}: {inner}")
    } else {
        app_err!("{origin}: at `{path}`: {inner}")
    }
}

/// serde's names of the number types a file's values are read as, and
/// what a user reads instead.
const NUMBER_TYPES: [(&str, &str); 6] = [
    ("expected f64", "expected a number"),
    ("expected f32", "expected a number"),
    ("expected usize", "expected a whole number ≥ 0"),
    ("expected u64", "expected a whole number ≥ 0"),
    ("expected u32", "expected a whole number ≥ 0"),
    ("expected i64", "expected a whole number"),
];

/// A reading error with serde's type names (`expected f64`, `expected
/// struct MediumAwpParamsTyre`) in words.
fn in_plain_words(message: &str) -> String {
    let m = NUMBER_TYPES
        .iter()
        .fold(message.to_string(), |m, (rust, plain)| {
            m.replace(rust, plain)
        });
    without_struct_names(&m)
}

/// `expected struct Name` (a Rust type of awp's) as `expected an object`.
fn without_struct_names(message: &str) -> String {
    const STRUCT: &str = "expected struct ";
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(k) = rest.find(STRUCT) {
        out.push_str(&rest[..k]);
        out.push_str("expected an object");
        let after = &rest[k + STRUCT.len()..];
        // `struct variant Design::LatinHypercube` as well.
        let after = after.strip_prefix("variant ").unwrap_or(after);
        let name_end = after
            .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .unwrap_or(after.len());
        rest = &after[name_end..];
    }
    out.push_str(rest);
    out
}

fn strip_position(s: &str) -> String {
    match s.rfind(" at line ") {
        Some(k) => s[..k].to_string(),
        None => s.to_string(),
    }
}

/// Serialises a result as pretty JSON.
pub fn pretty<T: serde::Serialize>(value: &T) -> Result<String, AppError> {
    serde_json::to_string_pretty(value).map_err(|e| AppError(e.to_string()))
}

/// Reads a CSV file with a header row (which must have a `t` column)
/// into a time series in memory.
pub fn read_series(path: &Path) -> Result<TimeSeries, AppError> {
    let mut series = TimeSeries::new(Vec::new());
    read_rows(path, &mut series)?;
    Ok(series)
}

/// Which column of a CSV file holds the time.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum TimeColumn {
    /// The column named `t`, wherever it is (awp's own files).
    NamedT,
    /// The first column, whatever its name (a measurement, an export of
    /// another program).
    First,
}

/// Reads a CSV file with a header row (which must have a `t` column) line
/// by line into `sink`, so a results file of any size is read in bounded
/// memory; returns the number of rows. A file with no row, a row with
/// too few or too many values (as a truncated file's last line) or a
/// value that is not a number is an error naming the line; an empty cell
/// is NaN (undefined).
pub fn read_rows(path: &Path, sink: &mut dyn RowSink) -> Result<usize, AppError> {
    read_table(path, sink, TimeColumn::NamedT)
}

/// [`read_rows`] with the time in `time`; header names may be quoted
/// (`"JOINT_3.FY"`), the quotes are dropped.
pub fn read_table(
    path: &Path,
    sink: &mut dyn RowSink,
    time: TimeColumn,
) -> Result<usize, AppError> {
    use std::io::BufRead;
    let name = path.display();
    let file = std::fs::File::open(path).map_err(|e| app_err!("cannot read {name}: {e}"))?;
    let mut lines = std::io::BufReader::new(file)
        .lines()
        .enumerate()
        .filter(|(_, l)| l.as_ref().map_or(true, |l| !l.trim().is_empty()));
    let (_, header) = lines.next().ok_or_else(|| app_err!("{name}: empty file"))?;
    let header = header.map_err(|e| app_err!("cannot read {name}: {e}"))?;
    let header = header.strip_prefix('\u{feff}').unwrap_or(&header);
    // A line read keeps no line feed nor the carriage return before one:
    // a carriage return left inside ends lines alone, and the whole file
    // is this one line.
    if header.trim_end().contains('\r') {
        return Err(app_err!("{name}: line 1: {LONE_CARRIAGE_RETURNS}"));
    }
    let channels: Vec<String> = header
        .split(',')
        .map(|s| s.trim().trim_matches('"').trim().to_string())
        .collect();
    match time {
        TimeColumn::NamedT if !channels.iter().any(|c| c == "t") => {
            return Err(app_err!("{name}: line 1: no `t` column in the header"));
        }
        TimeColumn::First if channels.len() < 2 => {
            return Err(app_err!(
                "{name}: line 1: expected the time and at least one channel in the header, found {} column{}",
                channels.len(),
                separator_hint(header)
            ));
        }
        _ => {}
    }
    sink.begin(&channels)
        .map_err(|e| app_err!("{name}: line 1: {e}"))?;
    let mut values = Vec::with_capacity(channels.len());
    let mut rows = 0;
    for (i, line) in lines {
        let line = line.map_err(|e| app_err!("cannot read {name}, line {}: {e}", i + 1))?;
        values.clear();
        for v in line.split(',') {
            // An empty cell is an undefined value (awp writes NaN so).
            if v.trim().is_empty() {
                values.push(f64::NAN);
                continue;
            }
            let x = v.trim().parse::<f64>().map_err(|_| {
                app_err!(
                    "{name}, line {}: expected numbers, found `{}`",
                    i + 1,
                    crate::error::abbreviated(v.trim())
                )
            })?;
            values.push(x);
        }
        if values.len() != channels.len() {
            return Err(app_err!(
                "{name}, line {}: {} values where the header has {} columns (a truncated file?)",
                i + 1,
                values.len(),
                channels.len()
            ));
        }
        sink.row(&values)
            .map_err(|e| app_err!("{name}, line {}: {e}", i + 1))?;
        rows += 1;
    }
    if rows == 0 {
        return Err(app_err!("{name}: a header but no rows of values"));
    }
    Ok(rows)
}

/// What a one-column header suggests went wrong: another separator, or
/// line breaks of a single carriage return.
/// What a file whose lines end with a carriage return alone is told.
const LONE_CARRIAGE_RETURNS: &str =
    "its lines end with a carriage return alone: awp reads lines ended by a line feed (\\n or \\r\\n)";

fn separator_hint(header: &str) -> &'static str {
    if header.contains(';') {
        " (it looks separated by `;`: awp reads comma-separated values)"
    } else if header.contains('\t') {
        " (it looks separated by tabs: awp reads comma-separated values)"
    } else {
        ""
    }
}

/// Whether a file's last byte is a line break (every file awp writes
/// ends with one: one that does not was cut off).
pub fn ends_with_line_break(path: &Path) -> Result<bool, AppError> {
    use std::io::{Read, Seek, SeekFrom};
    let err = |e: std::io::Error| app_err!("cannot read {}: {e}", path.display());
    let mut f = std::fs::File::open(path).map_err(err)?;
    if f.metadata().map_err(err)?.len() == 0 {
        return Ok(false);
    }
    f.seek(SeekFrom::End(-1)).map_err(err)?;
    let mut last = [0u8];
    f.read_exact(&mut last).map_err(err)?;
    Ok(last[0] == b'\n')
}

/// What a JSON value is, for messages.
pub fn json_kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "a boolean",
        serde_json::Value::Number(_) => "a number",
        serde_json::Value::String(_) => "a string",
        serde_json::Value::Array(_) => "an array",
        serde_json::Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serdes_type_names_are_put_in_words() {
        let cases = [
            (
                "invalid type: string \"x\", expected f64",
                "invalid type: string \"x\", expected a number",
            ),
            (
                "invalid type: floating point `2.5`, expected usize",
                "invalid type: floating point `2.5`, expected a whole number ≥ 0",
            ),
            (
                "invalid type: integer `5`, expected struct MediumAwpParamsTyre",
                "invalid type: integer `5`, expected an object",
            ),
            (
                "expected struct A or expected struct B_2!",
                "expected an object or expected an object!",
            ),
            (
                "invalid type: integer `5`, expected struct variant Design::LatinHypercube",
                "invalid type: integer `5`, expected an object",
            ),
            (
                "unknown field `x`, expected one of `a`, `b`",
                "unknown field `x`, expected one of `a`, `b`",
            ),
        ];
        for (serde, plain) in cases {
            assert_eq!(in_plain_words(serde), plain);
        }
    }
}

//! A time series read whole from a results folder or a CSV file whose
//! first column is the time: what `awp compare` and `awp fatigue` read,
//! every value checked finite or undefined (an empty cell: only a channel
//! compared or counted must have a value at every time) and the times
//! increasing.

use std::path::Path;

use awp_runtime::results::RowSink;

use crate::app_err;
use crate::error::{abbreviated, AppError};
use crate::files::{read_table, TimeColumn};
use crate::saved::read_run;

/// Channels against time, read whole: time first, one column per channel.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    /// Names the table in messages.
    pub origin: String,
    /// The time column's name in the header.
    pub time_name: String,
    pub time: Vec<f64>,
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl RowSink for Table {
    fn begin(&mut self, channels: &[String]) -> std::io::Result<()> {
        if let Some((k, name)) = channels
            .iter()
            .enumerate()
            .find(|(k, c)| channels[..*k].contains(c))
        {
            let first = channels.iter().position(|c| c == name).unwrap_or(0);
            return Err(std::io::Error::other(format!(
                "`{}` is the name of columns {} and {}: which one is meant?",
                abbreviated(name),
                first + 1,
                k + 1
            )));
        }
        self.time_name = channels[0].clone();
        self.names = channels[1..].to_vec();
        self.columns = vec![Vec::new(); self.names.len()];
        Ok(())
    }

    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.check_row(row).map_err(std::io::Error::other)?;
        self.push(row);
        Ok(())
    }
}

impl Table {
    /// Every value finite or undefined (NaN: an empty cell, awp's own
    /// centre of pressure while no tyre carries load), the time finite
    /// and after the row before's.
    fn check_row(&self, row: &[f64]) -> Result<(), String> {
        let wrong = |(k, v): &(usize, &f64)| v.is_infinite() || (*k == 0 && v.is_nan());
        if let Some((k, v)) = row.iter().enumerate().find(wrong) {
            let name = if k == 0 {
                "the time"
            } else {
                &self.names[k - 1]
            };
            return Err(format!(
                "{name} is {v}: every value must be a finite number or an empty cell"
            ));
        }
        match self.time.last() {
            Some(&last) if row[0] < last => Err(format!(
                "the time {} is earlier than the row before it ({last}): the rows are not in time order",
                row[0]
            )),
            Some(&last) if row[0] == last => Err(format!(
                "the time {last} repeats the row before's: each time may have one row only"
            )),
            _ => Ok(()),
        }
    }

    /// The same table checked row by row as it is read: after a map has
    /// scaled it, a value may have overflowed or two times merged.
    pub fn checked(self, why: &str) -> Result<Table, AppError> {
        let mut again = Table {
            origin: self.origin.clone(),
            time_name: self.time_name.clone(),
            names: self.names.clone(),
            columns: vec![Vec::new(); self.names.len()],
            time: Vec::new(),
        };
        let mut row = vec![0.0; self.names.len() + 1];
        for i in 0..self.time.len() {
            row[0] = self.time[i];
            for (x, c) in row[1..].iter_mut().zip(&self.columns) {
                *x = c[i];
            }
            again
                .check_row(&row)
                .map_err(|e| app_err!("{}, data row {} {why}: {e}", self.origin, i + 1))?;
            again.push(&row);
        }
        Ok(again)
    }

    fn push(&mut self, row: &[f64]) {
        self.time.push(row[0]);
        for (c, v) in self.columns.iter_mut().zip(&row[1..]) {
            c.push(*v);
        }
    }

    /// A results folder's `timeseries.csv` (checked against its
    /// `summary.json`) or a CSV file whose first column is the time.
    pub fn read(path: &Path) -> Result<Table, AppError> {
        let mut t = Table {
            origin: path.display().to_string(),
            ..Table::default()
        };
        if path.is_dir() {
            t.origin = path.join("timeseries.csv").display().to_string();
            read_run(path, &mut t)?;
            if let Some(k) = t.names.iter().position(|n| n == "t") {
                return Err(app_err!(
                    "{}: `t` is column {} (expected first)",
                    t.origin,
                    k + 2
                ));
            }
        } else {
            read_table(path, &mut t, TimeColumn::First)?;
        }
        Ok(t)
    }

    /// The values of channel `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(&self.columns[k])
    }

    /// Why channel `name` cannot be compared or counted, if it cannot: a
    /// row without its value (an empty cell or NaN), named with how many
    /// such rows there are.
    pub fn undefined(&self, name: &str) -> Option<String> {
        let values = self.column(name)?;
        let first = values.iter().position(|v| v.is_nan())?;
        let rows = values.iter().filter(|v| v.is_nan()).count();
        Some(format!(
            "{}: {} has no value in {rows} of its {} rows (an empty cell or NaN; the first at data row {}, t = {})",
            self.origin,
            abbreviated(name),
            values.len(),
            first + 1,
            self.time[first]
        ))
    }
}

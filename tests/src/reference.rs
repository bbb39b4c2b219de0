//! The independent reference solution of the curb manoeuvre (a copy in
//! models/medium_awp/reference) and a run's deviation from it: what the
//! reference tests and the benchmarks measure accuracy by.

use awp_runtime::results::TimeSeries;

const REFERENCE_CSV: &str = include_str!("../../models/medium_awp/reference/curb_timeseries.csv");
const REFERENCE_JSON: &str = include_str!("../../models/medium_awp/reference/curb_reference.json");

/// Samples this close (s) to a switch of a force law are left out of the
/// comparison: there a channel jumps, and 20 µs of timing is not accuracy.
pub const NEAR_SWITCH: f64 = 20e-6;

/// The reference: its SPEC §6 columns at 1 kHz, the JSON of its
/// equilibrium, frequencies and switch times.
pub struct Reference {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
    pub json: serde_json::Value,
    pub switches: Vec<f64>,
}

/// The reference solution.
pub fn reference() -> Reference {
    let mut lines = REFERENCE_CSV.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let json: serde_json::Value = serde_json::from_str(REFERENCE_JSON).unwrap();
    let switches = json["switch_times_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    Reference {
        header,
        rows,
        json,
        switches,
    }
}

/// The largest deviation of each channel of `series` from the reference
/// over the output times (leaving out those within [`NEAR_SWITCH`] of a
/// switch), relative to the reference channel's range.
pub fn deviations(series: &TimeSeries, r: &Reference) -> Vec<(String, f64)> {
    assert_eq!(series.rows(), r.rows.len(), "one row per reference row");
    let mut out = Vec::new();
    for (k, name) in r.header.iter().enumerate().skip(1) {
        let col = series
            .index(name)
            .unwrap_or_else(|| panic!("channel {name} missing"));
        let (lo, hi) = r
            .rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), row| {
                (a.min(row[k]), b.max(row[k]))
            });
        let mut dev: f64 = 0.0;
        for (i, row) in r.rows.iter().enumerate() {
            assert!((series.row(i)[0] - row[0]).abs() < 1e-12, "output times");
            if r.switches.iter().any(|s| (s - row[0]).abs() < NEAR_SWITCH) {
                continue;
            }
            dev = dev.max((series.row(i)[col] - row[k]).abs());
        }
        out.push((name.clone(), dev / (hi - lo)));
    }
    out
}

/// The worst channel of [`deviations`] and its deviation.
pub fn worst(series: &TimeSeries, r: &Reference) -> (String, f64) {
    deviations(series, r)
        .into_iter()
        .fold((String::new(), 0.0), |w, d| if d.1 > w.1 { d } else { w })
}

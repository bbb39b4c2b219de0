//! `import awp`: the compiled-in models of awp from Python. The same
//! scenario, parameter and sweep files as the command line (or dicts in
//! their format), the same numbers, the same messages: every function is
//! a thin layer over `awp-cli`'s library, results converted at the edge
//! (reports to dicts through their JSON, series to numpy arrays).
//!
//! Errors raise `awp.AwpError` (a `ValueError`) with the command line's
//! message. Simulations, sweeps, equilibria, modes and comparisons
//! release the GIL while they compute.

mod columns;
mod convert;
mod run;

use std::path::PathBuf;

use awp_cli::compare as comparison;
use awp_cli::runner;
use awp_cli::scenario::{
    input_from_json, load_input, load_scenario, scenario_from_json, StateFile,
};
use awp_cli::sweep as sweeps;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use columns::Columns;
use convert::{failed, from_json, source, to_python, AwpError, Source};
use run::{sweep_figures, table_of, Run};

/// The compiled-in models: a dict each with `name`, `description`,
/// `coordinates`, `coordinate_units`, `bodies`, `joints`, `markers` and
/// `parameters`.
#[pyfunction]
fn models(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    runner::all()
        .iter()
        .map(|m| {
            let d = PyDict::new(py);
            d.set_item("name", m.name)?;
            d.set_item("description", m.description)?;
            d.set_item("coordinates", m.coordinates.clone())?;
            d.set_item("coordinate_units", m.coordinate_units.clone())?;
            d.set_item("bodies", m.bodies.to_vec())?;
            d.set_item("joints", m.joints.clone())?;
            d.set_item("markers", m.markers.to_vec())?;
            d.set_item("parameters", m.parameters.to_vec())?;
            Ok(d)
        })
        .collect()
}

/// A scenario (a path, or a dict in the scenario format whose relative
/// paths resolve against `base_dir`, default the working directory).
fn scenario_of(
    obj: &Bound<'_, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<awp_cli::scenario::Scenario> {
    match source(obj, "scenario", base_dir)? {
        Source::File(p) => load_scenario(&p),
        Source::Value(v, p) => scenario_from_json(v, &p),
    }
    .map_err(failed)
}

/// A scenario or a parameter file naming its model.
fn input_of(
    obj: &Bound<'_, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<(awp_cli::scenario::Input, String)> {
    match source(obj, "input", base_dir)? {
        Source::File(p) => load_input(&p).map(|i| (i, p.display().to_string())),
        Source::Value(v, p) => input_from_json(v, &p).map(|i| (i, p.display().to_string())),
    }
    .map_err(failed)
}

/// Runs a scenario: its rows in memory, the same as `awp simulate`
/// writes to timeseries.csv and summary.json; the run's warnings (a loose
/// tolerance, a tyre deflected beyond its radius) as Python warnings.
/// Ctrl-C stops it (KeyboardInterrupt).
#[pyfunction]
#[pyo3(signature = (scenario, *, base_dir = None))]
fn simulate(
    py: Python<'_>,
    scenario: &Bound<'_, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Run> {
    let s = scenario_of(scenario, base_dir)?;
    let runner = runner::named_in(&s.file.model, &s.path.display().to_string()).map_err(failed)?;
    let expected_rows = (s.file.t_end * s.file.output_rate_hz).floor() + 1.0;
    let (result, mut columns) = py.detach(|| {
        let mut columns = Columns::new(expected_rows);
        let result = runner.simulate(
            &s,
            &mut columns,
            &mut |_| {},
            awp_runtime::simulate::RowThread::Auto,
        );
        (result, columns)
    });
    if let Some(interrupt) = columns.interrupted.take() {
        return Err(interrupt);
    }
    let out = result.map_err(failed)?;
    for w in &out.summary.run.warnings {
        user_warning(py, w)?;
    }
    Run::new(py, &out, columns)
}

/// The report `compute` makes of a scenario or parameter file, as
/// Python objects, the GIL released meanwhile.
fn report_of<'py, T: serde::Serialize + Send>(
    py: Python<'py>,
    input: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
    compute: impl FnOnce(&dyn runner::Runner, &awp_cli::scenario::Input) -> Result<T, awp_cli::AppError>
        + Send,
) -> PyResult<Bound<'py, PyAny>> {
    let (i, origin) = input_of(input, base_dir)?;
    let r = runner::named_in(i.model(), &origin).map_err(failed)?;
    let report = py.detach(|| compute(r.as_ref(), &i)).map_err(failed)?;
    to_python(py, &report)
}

/// The static equilibrium of a scenario or a parameter file: the dict
/// `awp equilibrium` prints.
#[pyfunction]
#[pyo3(signature = (input, *, base_dir = None))]
fn equilibrium<'py>(
    py: Python<'py>,
    input: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    report_of(py, input, base_dir, |r, i| r.equilibrium(i))
}

/// The linear modes about the static equilibrium, with the linearised
/// M, C and K: the dict `awp modes` prints.
#[pyfunction]
#[pyo3(signature = (input, *, base_dir = None))]
fn modes<'py>(
    py: Python<'py>,
    input: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    report_of(py, input, base_dir, |r, i| r.modes(i))
}

/// M, h, Q and q̈ at one state (t in s, q and q_dot one value per
/// coordinate): the dict `awp inspect` prints.
#[pyfunction]
#[pyo3(signature = (input, t, q, q_dot = None, *, base_dir = None))]
fn inspect<'py>(
    py: Python<'py>,
    input: &Bound<'py, PyAny>,
    t: f64,
    q: Vec<f64>,
    q_dot: Option<Vec<f64>>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    if !t.is_finite() {
        return Err(AwpError::new_err(format!(
            "inspect(): at `t`: expected a finite time (s), found {t}"
        )));
    }
    let (i, origin) = input_of(input, base_dir)?;
    let r = runner::named_in(i.model(), &origin).map_err(failed)?;
    let state = StateFile { t, q, q_dot };
    let report = r.inspect(&i, &state, "inspect()").map_err(failed)?;
    to_python(py, &report)
}

/// Runs a sweep (a path, or a dict in the sweep format): per figure a
/// numpy array over the cases, NaN where a case failed; `parameters` the
/// varied values per case, `status` "ok" or each case's error.
#[pyfunction]
#[pyo3(signature = (sweep, *, base_dir = None, threads = None))]
fn sweep<'py>(
    py: Python<'py>,
    sweep: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = threads.map(|t| thread_count(&t)).transpose()?;
    let loaded = match source(sweep, "sweep", base_dir)? {
        Source::File(p) => sweeps::load(&p),
        Source::Value(v, p) => sweeps::from_json(v, &p),
    }
    .map_err(failed)?;
    // A loose integrator once for the whole sweep, as the command line.
    for w in loaded.warnings() {
        user_warning(py, w)?;
    }
    let pool = sweeps::pool(threads).map_err(failed)?;
    let results = py.detach(|| pool.install(|| loaded.run((0, 1), &|| {})));
    if let Some(first) = results
        .rows
        .first()
        .filter(|_| results.rows.iter().all(|r| !r.is_ok()))
    {
        return Err(AwpError::new_err(format!(
            "every case of the sweep failed; case {}: {}",
            first.case, first.status
        )));
    }
    sweep_figures(py, &results)
}

/// `text` as a Python `UserWarning` (what the command line prints as
/// `warning:`), raised from the caller's line.
fn user_warning(py: Python<'_>, text: &str) -> PyResult<()> {
    let text = std::ffi::CString::new(text)?;
    PyErr::warn(
        py,
        &py.get_type::<pyo3::exceptions::PyUserWarning>(),
        &text,
        1,
    )
}

/// `threads` as a count of worker threads, 1 to `MAX_THREADS`.
fn thread_count(t: &Bound<'_, PyAny>) -> PyResult<usize> {
    let n = t
        .extract::<i64>()
        .ok()
        .filter(|n| (1..=sweeps::MAX_THREADS as i64).contains(n));
    n.map(|n| n as usize).ok_or_else(|| {
        AwpError::new_err(format!(
            "threads={t}: expected a number of worker threads from 1 to {}",
            sweeps::MAX_THREADS
        ))
    })
}

/// Compares a run (a `Run`, a results folder, a CSV file, or a dict of
/// arrays with `t`) with a reference (the same kinds): the dict of
/// compare.json, per channel NRMSE, R², RMSE, peaks, Sprague–Geers and
/// the ISO/TS 18571 rating. `map` (a dict or a path) renames and scales
/// the reference's columns; `iso_rate` is the rating's sampling rate.
#[pyfunction]
#[pyo3(signature = (run, reference, *, map = None, channels = None, iso_rate = None))]
fn compare<'py>(
    py: Python<'py>,
    run: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    map: Option<&Bound<'py, PyAny>>,
    channels: Option<Vec<String>>,
    iso_rate: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let run = table_of(run, "run")?;
    let reference = table_of(reference, "reference")?;
    let mapping = match map {
        None => None,
        Some(m) => {
            let (value, origin) = match source(m, "map", None)? {
                Source::File(p) => (convert::read_json(&p)?, p.display().to_string()),
                Source::Value(v, p) => (v, p.display().to_string()),
            };
            Some((from_json::<comparison::Map>(&value, &origin)?, origin))
        }
    };
    let options = comparison::Options {
        channels,
        rating_rate_hz: iso_rate,
    };
    let (_, result) = py
        .detach(|| {
            let map = mapping.as_ref().map(|(m, o)| (m, o.as_str()));
            comparison::compare_mapped(&run, reference, map, &options)
        })
        .map_err(failed)?;
    for why in &result.left_out {
        user_warning(py, &format!("not compared: {why}"))?;
    }
    for (name, c) in &result.channels {
        for n in &c.notes {
            user_warning(py, &format!("{name}: {n}"))?;
        }
    }
    to_python(py, &result)
}

/// awp: dynamic loads on aerial work platforms, from Python.
///
/// The compiled-in machine models of awp's command line: simulate a
/// scenario (a path or a dict in the scenario format) into numpy arrays,
/// find its static equilibrium and linear modes, inspect one state, run a
/// parameter sweep, and compare a run with a reference (NRMSE, R²,
/// Sprague–Geers, ISO/TS 18571). Mistakes raise awp.AwpError (a
/// ValueError) with the command line's message.
/// The fatigue spectra of a series (a `Run`, a results folder, a CSV
/// file or a dict of arrays with `t`): per channel its rainflow cycles
/// (ASTM E1049-85), range histogram and damage-equivalent loads for each
/// Wöhler slope `m` at `n_eq` cycles: the dict of fatigue.json.
#[pyfunction]
#[pyo3(signature = (series, *, m = vec![3.0, 5.0], n_eq = 1e6, channels = None))]
fn fatigue<'py>(
    py: Python<'py>,
    series: &Bound<'py, PyAny>,
    m: Vec<f64>,
    n_eq: f64,
    channels: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyAny>> {
    let table = table_of(series, "series")?;
    let options = awp_cli::fatigue::Options {
        slopes: m,
        equivalent_cycles: n_eq,
        channels,
    };
    let spectra = py
        .detach(|| awp_cli::fatigue::spectra(&table, &options))
        .map_err(|e| {
            failed(awp_cli::app_err!(
                "{}",
                e.0.replace("--m: ", "m: ")
                    .replace("--neq: ", "n_eq: ")
                    .replace("--channels: ", "channels: ")
            ))
        })?;
    for why in &spectra.left_out {
        user_warning(py, &format!("not counted: {why}"))?;
    }
    to_python(py, &spectra)
}

/// Every body's and the machine's mass properties at the design pose, in
/// ground axes: the dict `awp mass-properties` prints.
#[pyfunction]
#[pyo3(signature = (input, *, base_dir = None))]
fn mass_properties<'py>(
    py: Python<'py>,
    input: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    report_of(py, input, base_dir, |r, i| r.mass_properties(i))
}

/// Runs a load-case file (a path): `envelope` (the dict of envelope.json:
/// per force and moment channel its max and min with the governing case
/// and time) and `cases` (per case its status, figures and warnings).
#[pyfunction]
#[pyo3(signature = (file, *, threads = None))]
fn loadcases<'py>(
    py: Python<'py>,
    file: PathBuf,
    threads: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = threads.map(|t| thread_count(&t)).transpose()?;
    let pool = sweeps::pool(threads).map_err(failed)?;
    let cases = awp_cli::loadcases::load(&file).map_err(failed)?;
    let results = py.detach(|| pool.install(|| cases.run()));
    let envelope = awp_cli::loadcases::envelope(&results).ok_or_else(|| {
        let first = results
            .first()
            .map(|r| format!("; `{}`: {}", r.name, r.status));
        AwpError::new_err(format!(
            "{}: every case failed{}",
            file.display(),
            first.unwrap_or_default()
        ))
    })?;
    let out = PyDict::new(py);
    out.set_item("envelope", to_python(py, &envelope)?)?;
    out.set_item("cases", to_python(py, &results)?)?;
    Ok(out)
}

#[pymodule]
fn awp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // numpy's API is loaded now, not by the first array a run makes:
    // loading it then fails on a pending Ctrl-C, as a panic.
    let _ = numpy::PyArray1::<f64>::from_vec(m.py(), Vec::new());
    m.add("AwpError", m.py().get_type::<AwpError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_class::<Run>()?;
    m.add_function(wrap_pyfunction!(models, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(equilibrium, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(inspect, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(fatigue, m)?)?;
    m.add_function(wrap_pyfunction!(mass_properties, m)?)?;
    m.add_function(wrap_pyfunction!(loadcases, m)?)?;
    Ok(())
}

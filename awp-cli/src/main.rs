//! `awp`: the command line of the awp toolkit.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use awp_cli::error::AppError;
use awp_cli::error::{abbreviated_list, for_terminal};
use awp_cli::files::{load, pretty, read_rows, reading};
use awp_cli::output::{refuse_inputs, remove_on_signals, write_all, Staging};
use awp_cli::plot::{figures, render, render_sweep, Figure, FIGURE_FILES};
use awp_cli::progress::{SimulationProgress, SweepProgress};
use awp_cli::report::{SavedSummary, SweepResults};
use awp_cli::runner::{self, Runner};
use awp_cli::saved::read_run;
use awp_cli::scenario::{load_input, load_scenario, Input, StateFile};
use awp_cli::traces::Traces;
use awp_cli::{app_err, compare, fatigue, sweep, tables};
use awp_runtime::background::BackgroundSink;
use awp_runtime::results::CsvRows;
use awp_runtime::simulate::RowThread;
use clap::{Parser, Subcommand, ValueEnum};

/// A run whose every case failed shows this many of the other cases'
/// errors beside the first's.
const FAILURES_SHOWN: usize = 10;

/// Dynamic loads on aerial work platforms: models, equations, simulations.
#[derive(Parser)]
#[command(name = "awp", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the compiled-in models: coordinates, bodies, markers, parameters.
    Models,
    /// Simulate a scenario; write timeseries.csv, summary.json and plots.
    Simulate {
        /// The scenario file (JSON).
        scenario: PathBuf,
        /// Output directory [default: results/<model>/<scenario name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not draw the plots.
        #[arg(long)]
        no_plots: bool,
    },
    /// Static equilibrium: q*, element forces, pin reactions (JSON).
    Equilibrium {
        /// A parameter file (with its "model") or a scenario.
        input: PathBuf,
        /// A readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// Mass properties at the design pose (q = 0): every body's, combined
    /// from its parts, and the machine's; CoG and inertia in ground axes
    /// (JSON).
    MassProperties {
        /// A parameter file (with its "model") or a scenario.
        input: PathBuf,
        /// A readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// Linear modes about the static equilibrium (JSON).
    Modes {
        /// A parameter file (with its "model") or a scenario.
        input: PathBuf,
        /// A readable table instead of JSON.
        #[arg(long)]
        table: bool,
    },
    /// Print the derived equations of motion of a model.
    Equations {
        /// Model name, e.g. medium_awp.
        model: String,
        /// Output format.
        #[arg(long, value_enum, default_value_t = Format::Text)]
        format: Format,
    },
    /// M, h, Q and q̈ at one state, to check a model by hand (JSON).
    Inspect {
        /// A parameter file (with its "model") or a scenario.
        input: PathBuf,
        /// A state file: {"t": …, "q": […], "q_dot": […]}.
        #[arg(long)]
        state: PathBuf,
    },
    /// Run a parameter sweep: every case of a base scenario in parallel,
    /// one row of summary figures per case (sweep.csv, sweep.json).
    Sweep {
        /// The sweep file (JSON).
        sweep: PathBuf,
        /// Output directory [default: results/<base's model>/<sweep name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only every N-th case starting at K (0-based): `K/N`.
        #[arg(long)]
        shard: Option<String>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Compare a run with a reference (another run, a measurement, an
    /// export of another program): peaks, RMSE, NRMSE, R², Sprague–Geers
    /// and the ISO/TS 18571 rating per channel (compare.json,
    /// compare.csv, overlay figures).
    Compare {
        /// A results directory written by `awp simulate`, or a CSV file
        /// whose first column is the time (s).
        run: PathBuf,
        /// A CSV file whose first column is the time, or a results
        /// directory.
        reference: PathBuf,
        /// A JSON file renaming and scaling reference columns:
        /// {"JOINT_3.FY": {"channel": "pin_f_Fy", "scale": -1000.0}}.
        #[arg(long)]
        map: Option<PathBuf>,
        /// Only these channels, comma-separated [default: every channel
        /// in both].
        #[arg(long, value_delimiter = ',')]
        channels: Option<Vec<String>>,
        /// Output directory [default: RUN/compare for a results
        /// directory, else <RUN without .csv>_compare].
        #[arg(long)]
        out: Option<PathBuf>,
        /// The ISO/TS 18571 rating's uniform sampling rate (Hz) [default:
        /// the standard's 10000, lowered to keep 100 000 samples at most].
        #[arg(long)]
        iso_rate: Option<f64>,
        /// Do not draw the overlay figures.
        #[arg(long)]
        no_plots: bool,
    },
    /// Fatigue spectra of a time series: rainflow cycles (ASTM E1049-85),
    /// range histograms and damage-equivalent loads per channel
    /// (fatigue.json, fatigue.csv).
    Fatigue {
        /// A results directory written by `awp simulate`, or a CSV file
        /// whose first column is the time (s).
        input: PathBuf,
        /// Wöhler slopes, comma-separated.
        #[arg(long, value_delimiter = ',', default_values_t = fatigue::DEFAULT_SLOPES)]
        m: Vec<f64>,
        /// The reference number of cycles of the damage-equivalent loads.
        #[arg(long, default_value_t = fatigue::DEFAULT_EQUIVALENT_CYCLES)]
        neq: f64,
        /// Only these channels, comma-separated [default: every channel].
        #[arg(long, value_delimiter = ',')]
        channels: Option<Vec<String>>,
        /// Output directory [default: INPUT/fatigue for a results
        /// directory, else <INPUT without .csv>_fatigue].
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Run load cases in parallel — a `matrix` of factors whose levels
    /// combine into cases named `level/level/…`, and named `cases`, each a
    /// set of overrides of a base scenario — and write their envelope:
    /// every force and moment channel's largest and least value with the
    /// governing case and time (envelope.csv, envelope.json), each case's
    /// figures and warnings (cases.csv) and a chart of each pin
    /// component's envelope by case (envelope_<channel>.png).
    Loadcases {
        /// The load-case file (JSON).
        file: PathBuf,
        /// Output directory [default: results/<base's model>/<file name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
        /// Skip the envelope charts.
        #[arg(long)]
        no_plots: bool,
    },
    /// Join the outputs of a sweep's shards into one.
    SweepMerge {
        /// The shards' output directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Where to write the merged sweep.csv and sweep.json.
        #[arg(long)]
        out: PathBuf,
    },
    /// Redraw the plots of a results directory, optionally over another
    /// run or a measurement CSV with the same column names.
    Plot {
        /// A results directory written by `awp simulate`.
        dir: PathBuf,
        /// Another results directory, or a CSV file, to overlay (dashed).
        #[arg(long)]
        compare: Option<PathBuf>,
        /// Where to write the PNGs [default: DIR].
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

#[derive(Copy, Clone, ValueEnum)]
enum Format {
    Text,
    Latex,
}

/// `results/<model>/<file stem>` (`<fallback>` for a file without a
/// stem): two machines' scenarios of the same name do not overwrite each
/// other's results.
fn default_out(model: &str, path: &Path, fallback: &str) -> PathBuf {
    // The stem as it is (not made UTF-8): names that differ only in bytes
    // that are not UTF-8 stay apart.
    let stem = path.file_stem().unwrap_or(fallback.as_ref());
    PathBuf::from("results").join(model).join(stem)
}

/// Set once standard output's reader has gone away.
static STDOUT_GONE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Writes `text` to standard output. A reader that has gone away (a
/// closed pipe, as in `awp equations medium_awp | head -1`) silences the
/// rest quietly while the command finishes its work (files are still
/// written, the exit status still tells); any other failure (a full disk)
/// is an error.
fn say(text: &str) -> Result<(), AppError> {
    use std::sync::atomic::Ordering;
    if STDOUT_GONE.load(Ordering::Relaxed) {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {
            STDOUT_GONE.store(true, Ordering::Relaxed);
            Ok(())
        }
        Err(e) => Err(app_err!("cannot write to standard output: {e}")),
    }
}

/// Prints every path written.
fn print_written(files: &[PathBuf]) -> Result<(), AppError> {
    for p in files {
        say(&format!("wrote {}\n", p.display()))?;
    }
    Ok(())
}

/// Prints the paths removed as stale.
fn print_removed(files: &[PathBuf]) -> Result<(), AppError> {
    for p in files {
        say(&format!("removed {} (from an earlier run)\n", p.display()))?;
    }
    Ok(())
}

/// The name of a figure overlaid with a compared run.
fn compare_name(file: &str) -> String {
    format!("compare_{file}")
}

/// Runs a scenario into `out`: the rows stream to timeseries.csv (staged)
/// and to the plots' traces as they are computed, then summary.json and
/// the figures are staged, and all are moved into place or none. Figures
/// of an earlier run in `out` that this one does not replace (all of
/// them with `--no-plots`) are removed, so no stale figure stays beside
/// new results.
fn simulate(scenario: &Path, out: Option<PathBuf>, no_plots: bool) -> Result<(), AppError> {
    let (s, mut inputs) = reading(|| load_scenario(scenario));
    let s = s?;
    inputs.extend(s.file.road.files(&s.base));
    let runner = runner::named_in(&s.file.model, &scenario.display().to_string())?;
    let out = out.unwrap_or_else(|| default_out(&s.file.model, scenario, "run"));
    let mut targets = vec!["timeseries.csv".to_string(), "summary.json".to_string()];
    if !no_plots {
        targets.extend(FIGURE_FILES.iter().map(|f| f.to_string()));
    }
    // Every file the run writes or removes (figures of an earlier run).
    let touched: Vec<String> = (targets.iter().cloned())
        .chain(FIGURE_FILES.iter().map(|f| f.to_string()))
        .chain(FIGURE_FILES.iter().map(|f| compare_name(f)))
        .collect();
    refuse_inputs(&out, &touched, &inputs)?;
    let mut staging = Staging::new(&out, &targets)?;
    // The plots' traces only when there are plots to draw.
    // The CSV text is written on a thread of its own, beside the run.
    let csv = BackgroundSink::new(CsvRows::new(staging.create("timeseries.csv")?))
        .map_err(|e| app_err!("cannot start the thread that writes timeseries.csv: {e}"))?;
    let mut rows = (csv, (!no_plots).then(Traces::default));
    // Loose settings are said before the run (a loose atol can make it
    // grind), and not again after it; summary.json keeps them.
    let said_before = s.file.integrator.unwrap_or_default().looseness();
    for w in &said_before {
        eprintln!("warning: {}", for_terminal(w));
    }
    let progress = SimulationProgress::new(s.file.t_end);
    let result = runner.simulate(&s, &mut rows, &mut |t| progress.at(t), RowThread::Auto);
    progress.finish();
    let sim = result?;
    let (csv, traces) = rows;
    let csv = csv
        .finish()
        .map_err(|e| app_err!("{}: {e}", out.join("timeseries.csv").display()))?;
    staging.close(csv.into_inner())?;
    staging.write("summary.json", pretty(&sim.summary)?.as_bytes())?;
    let drawn: Vec<Figure> = if no_plots {
        Vec::new()
    } else {
        figures(&sim.summary.layout)
    };
    if let Some(traces) = &traces {
        for f in &drawn {
            staging.write(&f.file, &render(f, traces, None)?)?;
        }
    }
    for f in FIGURE_FILES {
        if !drawn.iter().any(|d| d.file == f) {
            staging.remove(f);
        }
        staging.remove(&compare_name(f));
    }
    let done = staging.commit()?;
    for w in sim
        .summary
        .run
        .warnings
        .iter()
        .filter(|w| !said_before.contains(w))
    {
        eprintln!("warning: {}", for_terminal(w));
    }
    for (p, e) in &done.not_removed {
        eprintln!(
            "warning: {} (from an earlier run) could not be removed: {e}; it is not of this run",
            p.display()
        );
    }
    say(&tables::run(&sim))?;
    print_written(&done.written)?;
    print_removed(&done.removed)
}

/// Reads a results folder's timeseries.csv into plot traces, checked
/// against the row count its summary.json records.
fn saved_run(dir: &Path) -> Result<(Traces, SavedSummary), AppError> {
    let mut traces = Traces::default();
    let saved = read_run(dir, &mut traces)?;
    time_goes_forward(&traces, &dir.join("timeseries.csv"))?;
    Ok((traces, saved))
}

/// A series whose time goes back somewhere is refused, naming the row.
fn time_goes_forward(traces: &Traces, csv: &Path) -> Result<(), AppError> {
    match traces.time_goes_back() {
        Some(row) => Err(app_err!(
            "{}: the time of data row {row} is earlier than the row before it: the rows are not in time order",
            csv.display()
        )),
        None => Ok(()),
    }
}

/// Reads the run or measurement to compare with (a results folder or a
/// CSV file), and says which of the plotted channels it has: none is an
/// error.
fn compared(path: &Path, layout_figures: &[Figure]) -> Result<Traces, AppError> {
    // A results folder is checked as the run plotted is.
    let (csv, other) = if path.is_dir() {
        (path.join("timeseries.csv"), saved_run(path)?.0)
    } else {
        let mut other = Traces::default();
        read_rows(path, &mut other)?;
        time_goes_forward(&other, path)?;
        (path.to_path_buf(), other)
    };
    let plotted: Vec<&String> = layout_figures
        .iter()
        .flat_map(|f| f.panels.iter().flat_map(|p| p.channels.iter()))
        .collect();
    let matched: Vec<&str> = plotted
        .iter()
        .filter(|c| other.channels().contains(c))
        .map(|c| c.as_str())
        .collect();
    if matched.is_empty() {
        let columns: Vec<&str> = other.channels().iter().map(|c| c.as_str()).collect();
        return Err(app_err!(
            "{}: no column matches a plotted channel of the run (its columns: {}; expected names such as {})",
            csv.display(),
            abbreviated_list(&columns),
            abbreviated_list(&plotted.iter().map(|c| c.as_str()).collect::<Vec<_>>())
        ));
    }
    say(&format!(
        "compared {} of the {} plotted channels with {}: {}\n",
        matched.len(),
        plotted.len(),
        csv.display(),
        abbreviated_list(&matched)
    ))?;
    Ok(other)
}

fn plot(dir: &Path, compare: Option<PathBuf>, out: Option<PathBuf>) -> Result<(), AppError> {
    let (series, saved) = saved_run(dir)?;
    let figs = figures(&saved.layout);
    let other = compare.as_deref().map(|p| compared(p, &figs)).transpose()?;
    let label = compare
        .as_ref()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let mut files = Vec::new();
    for f in &figs {
        let png = render(f, &series, other.as_ref().map(|o| (o, label.as_str())))?;
        let name = if other.is_some() {
            compare_name(&f.file)
        } else {
            f.file.clone()
        };
        files.push((name, png));
    }
    let out = out.unwrap_or_else(|| dir.to_path_buf());
    print_written(&write_all(&out, &files)?)
}

/// `awp compare`: reads both, applies the map, compares, writes
/// compare.json, compare.csv and the overlays all or nothing, prints the
/// table.
fn compare_runs(
    run: &Path,
    reference: &Path,
    map: Option<&Path>,
    options: &compare::Options,
    out: Option<PathBuf>,
    no_plots: bool,
) -> Result<(), AppError> {
    let run_table = compare::Table::read(run)?;
    let mapping = map.map(compare::load_map).transpose()?;
    let map_origin = map.map(|m| m.display().to_string()).unwrap_or_default();
    let (reference_table, result) = compare::compare_mapped(
        &run_table,
        compare::Table::read(reference)?,
        mapping.as_ref().map(|m| (m, map_origin.as_str())),
        options,
    )?;
    let mut files = vec![
        ("compare.json".to_string(), pretty(&result)?.into_bytes()),
        ("compare.csv".to_string(), result.to_csv().into_bytes()),
    ];
    if !no_plots {
        files.extend(compare::overlay::overlays(
            &result,
            &run_table,
            &reference_table,
        )?);
    }
    let out = match out {
        Some(o) => o,
        None => default_out_beside(run, "compare")?,
    };
    let inputs: Vec<PathBuf> = [Some(run), Some(reference), map]
        .into_iter()
        .flatten()
        .map(Path::to_path_buf)
        .collect();
    refuse_inputs(&out, &names_of(&files), &inputs)?;
    // Overlays of an earlier comparison in `out` that this one does not
    // replace would sit beside results they are not part of.
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    let staging = Staging::new(&out, &names)?;
    let done = write_replacing(staging, &files, &compare::overlay::existing(&out))?;
    for why in &result.left_out {
        eprintln!("note: not compared: {}", for_terminal(why));
    }
    for (name, c) in &result.channels {
        for n in &c.notes {
            eprintln!("note: {name}: {n}");
        }
    }
    say(&tables::comparison(
        &result,
        &run_table.origin,
        &reference_table.origin,
    ))?;
    print_written(&done.written)?;
    print_removed(&done.removed)
}

/// What `load` gives, with every file it read and those its result names
/// (`also`: road files): the inputs no result may replace.
fn with_inputs<T>(
    load: impl FnOnce() -> Result<T, AppError>,
    also: impl Fn(&T) -> Vec<PathBuf>,
) -> Result<(T, Vec<PathBuf>), AppError> {
    let (loaded, mut inputs) = reading(load);
    let loaded = loaded?;
    inputs.extend(also(&loaded));
    Ok((loaded, inputs))
}

/// That `names` can be written into `out` before any work: none is an
/// input, and the folder takes new files.
fn writable_beside(out: &Path, names: &[String], inputs: &[PathBuf]) -> Result<(), AppError> {
    refuse_inputs(out, names, inputs)?;
    drop(Staging::new(out, names)?);
    Ok(())
}

/// The names of files to write.
fn names_of(files: &[(String, Vec<u8>)]) -> Vec<String> {
    files.iter().map(|(n, _)| n.clone()).collect()
}

/// Writes `files` through `staging` all or nothing, removing those of `stale`
/// (figures of an earlier run) that this one does not replace.
fn write_replacing(
    mut staging: Staging,
    files: &[(String, Vec<u8>)],
    stale: &[String],
) -> Result<awp_cli::output::Committed, AppError> {
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    for (name, contents) in files {
        staging.write(name, contents)?;
    }
    for s in stale.iter().filter(|s| !names.contains(s)) {
        staging.remove(s);
    }
    staging.commit()
}

/// `awp loadcases`: runs every case, writes the envelope and the cases'
/// figures all or nothing, prints the envelope; every case failing is an
/// error naming their errors, and writes nothing.
fn run_loadcases(
    file: &Path,
    out: Option<PathBuf>,
    threads: Option<usize>,
    no_plots: bool,
) -> Result<(), AppError> {
    let pool = sweep::pool(threads)?;
    let (cases, inputs) = with_inputs(|| awp_cli::loadcases::load(file), |c| c.road_files())?;
    let model = cases.model();
    let out = out
        .unwrap_or_else(|| default_out(model.as_deref().unwrap_or("loadcases"), file, "loadcases"));
    // The output folder is checked before the cases run, not after.
    let fixed: Vec<String> = ["cases.csv", "envelope.json", "envelope.csv"]
        .map(String::from)
        .to_vec();
    let mut stale = awp_cli::loadcases::chart::existing(&out);
    refuse_inputs(&out, &[&fixed[..], &stale[..]].concat(), &inputs)?;
    let staging = Staging::new(&out, &fixed)?;
    let results = pool.install(|| cases.run());
    let Some(envelope) = awp_cli::loadcases::envelope(&results) else {
        // Nothing to show but the errors: an earlier run's envelope in
        // `out` is not replaced by a table of them.
        return Err(every_case_failed(file, &out, &results));
    };
    let mut files = vec![(
        "cases.csv".to_string(),
        awp_cli::loadcases::cases_csv(&results).into_bytes(),
    )];
    files.push(("envelope.json".to_string(), pretty(&envelope)?.into_bytes()));
    files.push(("envelope.csv".to_string(), envelope.to_csv().into_bytes()));
    if !no_plots {
        files.extend(awp_cli::loadcases::chart::envelope_charts(
            &results, &envelope,
        )?);
    }
    // An earlier run's envelope and charts that this one does not replace
    // would sit beside results they are not part of.
    stale.extend(fixed);
    refuse_inputs(&out, &names_of(&files), &inputs)?;
    let done = write_replacing(staging, &files, &stale)?;
    print_written(&done.written)?;
    print_removed(&done.removed)?;
    // A warning many cases share (a loose integrator of the base) once,
    // with the cases it is of.
    let mut shared: Vec<(&String, Vec<&str>)> = Vec::new();
    for r in &results {
        for w in &r.warnings {
            match shared.iter_mut().find(|(s, _)| *s == w) {
                Some((_, cases)) => cases.push(&r.name),
                None => shared.push((w, vec![&r.name])),
            }
        }
    }
    for (w, cases) in shared {
        let which = match cases.len() {
            1 => "case",
            _ => "cases",
        };
        let w = for_terminal(w);
        eprintln!("warning: {which} {}: {w}", abbreviated_list(&cases));
    }
    let failed: Vec<_> = results.iter().filter(|r| r.status != "ok").collect();
    for r in &failed {
        let status = for_terminal(&r.status.to_string());
        eprintln!("warning: case `{}` failed: {status}", r.name);
    }
    say(&tables::envelope(&envelope, results.len(), failed.len()))
}

/// The error of load cases that all failed: the first one's, then the
/// others'.
fn every_case_failed(
    file: &Path,
    out: &Path,
    results: &[awp_cli::loadcases::CaseResult],
) -> AppError {
    let failures: Vec<String> = results
        .iter()
        .map(|r| format!("case `{}` failed: {}", r.name, r.status))
        .collect();
    let first = results
        .first()
        .map(|r| format!("; `{}`: {}", r.name, r.status));
    app_err!(
        "{}: every case failed{}; nothing was written ({} keeps what it had){}",
        file.display(),
        first.unwrap_or_default(),
        out.display(),
        other_failures(failures.get(1..).unwrap_or_default())
    )
}

/// The failures beyond the first of a run whose every case failed, as
/// lines to follow the error that names the first: up to
/// [`FAILURES_SHOWN`], then how many more; nothing without others.
fn other_failures(others: &[String]) -> String {
    if others.is_empty() {
        return String::new();
    }
    let mut text = String::from("; the other cases:");
    for f in others.iter().take(FAILURES_SHOWN) {
        text.push_str("\n  ");
        text.push_str(f);
    }
    if others.len() > FAILURES_SHOWN {
        let more = others.len() - FAILURES_SHOWN;
        text.push_str(&format!("\n  … and {more} more"));
    }
    text
}

/// `awp fatigue`: reads the series, counts every channel, writes
/// fatigue.json and fatigue.csv all or nothing, prints the table.
fn fatigue_spectra(
    input: &Path,
    options: &fatigue::Options,
    out: Option<PathBuf>,
) -> Result<(), AppError> {
    let table = compare::Table::read(input)?;
    let spectra = fatigue::spectra(&table, options)?;
    let files = vec![
        ("fatigue.json".to_string(), pretty(&spectra)?.into_bytes()),
        (
            "fatigue.csv".to_string(),
            spectra.to_csv(options).into_bytes(),
        ),
    ];
    let out = match out {
        Some(o) => o,
        None => default_out_beside(input, "fatigue")?,
    };
    refuse_inputs(&out, &names_of(&files), &[input.to_path_buf()])?;
    let written = write_all(&out, &files)?;
    for why in &spectra.left_out {
        eprintln!("note: not counted: {}", for_terminal(why));
    }
    say(&tables::fatigue(&spectra, &table.origin, options))?;
    print_written(&written)
}

/// `INPUT/<what>` for a results directory, `<INPUT's stem>_<what>`
/// beside a file; an input that is neither (a pipe) needs `--out`.
fn default_out_beside(input: &Path, what: &str) -> Result<PathBuf, AppError> {
    if input.is_dir() {
        return Ok(input.join(what));
    }
    match (input.is_file(), input.file_stem()) {
        (true, Some(stem)) => {
            let mut name = stem.to_os_string();
            name.push(format!("_{what}"));
            Ok(input.with_file_name(name))
        }
        _ => Err(app_err!(
            "{} is not a regular file nor a results directory: give the output directory with --out",
            input.display()
        )),
    }
}

fn parse_shard(s: &str) -> Result<(usize, usize), AppError> {
    let bad = || app_err!("--shard {s}: expected K/N with 0 <= K < N, e.g. 0/4");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if n == 0 || k >= n {
        return Err(bad());
    }
    Ok((k, n))
}

/// The files a sweep writes.
const SWEEP_FILES: [&str; 3] = ["sweep.csv", "sweep.json", "sweep.png"];

/// sweep.csv and sweep.json of some results.
fn sweep_files(results: &SweepResults) -> Result<Vec<(String, Vec<u8>)>, AppError> {
    Ok(vec![
        ("sweep.csv".to_string(), results.to_csv().into_bytes()),
        ("sweep.json".to_string(), pretty(results)?.into_bytes()),
    ])
}

fn run_sweep(
    path: &Path,
    out: Option<PathBuf>,
    shard: Option<String>,
    threads: Option<usize>,
) -> Result<(), AppError> {
    let shard = match shard {
        Some(s) => parse_shard(&s)?,
        None => (0, 1),
    };
    let pool = sweep::pool(threads)?;
    let (sweep, inputs) = with_inputs(|| sweep::load(path), |s| s.road_files())?;
    for w in sweep.warnings() {
        eprintln!("warning: {}", for_terminal(w));
    }
    let model = sweep.base.get("model").and_then(|m| m.as_str());
    // A known model's name only: the folder name is then a plain one.
    let model = model.filter(|m| runner::find(m).is_ok());
    let out = out.unwrap_or_else(|| default_out(model.unwrap_or("sweeps"), path, "sweep"));
    // The output folder is checked before the cases run, not after.
    let names: Vec<String> = SWEEP_FILES.map(String::from).to_vec();
    writable_beside(&out, &names, &inputs)?;
    let progress = SweepProgress::new(sweep.shard(shard).len());
    let started = std::time::Instant::now();
    let results = pool.install(|| sweep.run(shard, &|| progress.case_done()));
    progress.finish();
    let wall = started.elapsed().as_secs_f64();
    let failed = results.rows.iter().filter(|r| !r.is_ok()).count();
    let all_failed = results
        .rows
        .first()
        .filter(|_| failed == results.rows.len());
    // A whole sweep with nothing to show but its errors writes nothing: an
    // earlier sweep's results in `out` are not replaced by a table of
    // them. A shard writes its rows whatever they are, for the merge.
    if let Some(first) = all_failed.filter(|_| shard == (0, 1)) {
        let others: Vec<String> = results.rows[1..]
            .iter()
            .map(|r| format!("case {}: {}", r.case, r.status))
            .collect();
        return Err(app_err!(
            "{}: every case failed (case {}: {}); nothing was written ({} keeps what it had){}",
            path.display(),
            first.case,
            first.status,
            out.display(),
            other_failures(&others)
        ));
    }
    // The results first: a plot that cannot be drawn loses nothing else.
    print_written(&write_all(&out, &sweep_files(&results)?)?)?;
    let counts = format!(
        "{} cases ({} failed) of {} in {:.2} s on {} threads: {:.1} cases/s\n",
        results.rows.len(),
        failed,
        results.total_cases,
        wall,
        pool.current_num_threads(),
        results.rows.len() as f64 / wall
    );
    if let Some(first) = all_failed {
        // No plot to draw: the cases' error is the news.
        say(&counts)?;
        return Err(app_err!(
            "{}: every case of shard {}/{} failed (case {}: {}); its sweep.csv gives each one's error",
            path.display(),
            shard.0,
            shard.1,
            first.case,
            first.status
        ));
    }
    if let Some(p) = &sweep.file.plot {
        let png = render_sweep(&results, &p.x, &p.y)?;
        print_written(&write_all(&out, &[("sweep.png".to_string(), png)])?)?;
    }
    say(&counts)
}

fn sweep_merge(dirs: &[PathBuf], out: &Path) -> Result<(), AppError> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some(d) = dirs.iter().find(|d| same(d, out)) {
        return Err(app_err!(
            "--out {}: is one of the shards being merged ({}); merge into another folder",
            out.display(),
            d.display()
        ));
    }
    let parts = dirs
        .iter()
        .map(|d| load::<SweepResults>(&d.join("sweep.json")))
        .collect::<Result<Vec<_>, _>>()?;
    let merged = SweepResults::merge(parts)?;
    print_written(&write_all(out, &sweep_files(&merged)?)?)?;
    say(&format!(
        "{} of {} cases\n",
        merged.rows.len(),
        merged.total_cases
    ))
}

/// A parameter file or scenario, and the runner of the model it names.
fn input_and_runner(input: &Path) -> Result<(Input, Box<dyn Runner>), AppError> {
    let i = load_input(input)?;
    let r = runner::named_in(i.model(), &input.display().to_string())?;
    Ok((i, r))
}

/// Prints a report as a table, or as pretty JSON.
fn print_report<T: serde::Serialize>(
    report: &T,
    table: Option<fn(&T) -> String>,
) -> Result<(), AppError> {
    match table {
        Some(table) => say(&table(report)),
        None => say(&format!("{}\n", pretty(report)?)),
    }
}

fn equations(model: &str, format: Format) -> Result<(), AppError> {
    let m = runner::find(model)?.info();
    match format {
        Format::Text => say(&tables::equations(&m)),
        Format::Latex => say(m.equations_latex),
    }
}

fn inspect(input: &Path, state: &Path) -> Result<(), AppError> {
    let (i, r) = input_and_runner(input)?;
    let sf: StateFile = load(state)?;
    print_report(&r.inspect(&i, &sf, &state.display().to_string())?, None)
}

fn run(cli: Cli) -> Result<(), AppError> {
    match cli.command {
        Command::Models => say(&tables::models(&runner::all()))?,
        Command::Simulate {
            scenario,
            out,
            no_plots,
        } => simulate(&scenario, out, no_plots)?,
        Command::Equilibrium { input, table } => {
            let (i, r) = input_and_runner(&input)?;
            let table = table.then_some(tables::equilibrium as fn(&_) -> String);
            print_report(&r.equilibrium(&i)?, table)?
        }
        Command::MassProperties { input, table } => {
            let (i, r) = input_and_runner(&input)?;
            let table = table.then_some(tables::mass_properties as fn(&_) -> String);
            print_report(&r.mass_properties(&i)?, table)?
        }
        Command::Modes { input, table } => {
            let (i, r) = input_and_runner(&input)?;
            let table = table.then_some(tables::modes as fn(&_) -> String);
            print_report(&r.modes(&i)?, table)?
        }
        Command::Equations { model, format } => equations(&model, format)?,
        Command::Inspect { input, state } => inspect(&input, &state)?,
        Command::Plot { dir, compare, out } => plot(&dir, compare, out)?,
        Command::Sweep {
            sweep,
            out,
            shard,
            threads,
        } => run_sweep(&sweep, out, shard, threads)?,
        Command::SweepMerge { dirs, out } => sweep_merge(&dirs, &out)?,
        Command::Loadcases {
            file,
            out,
            threads,
            no_plots,
        } => run_loadcases(&file, out, threads, no_plots)?,
        Command::Fatigue {
            input,
            m,
            neq,
            channels,
            out,
        } => {
            let options = fatigue::Options {
                slopes: m,
                equivalent_cycles: neq,
                channels,
            };
            fatigue_spectra(&input, &options, out)?
        }
        Command::Compare {
            run,
            reference,
            map,
            channels,
            out,
            iso_rate,
            no_plots,
        } => {
            let options = compare::Options {
                channels,
                rating_rate_hz: iso_rate,
            };
            compare_runs(&run, &reference, map.as_deref(), &options, out, no_plots)?
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    if let Err(e) = remove_on_signals() {
        eprintln!("warning: {e}");
    }
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", for_terminal(&e.to_string()));
            ExitCode::FAILURE
        }
    }
}

//! `awp`: the command line of the awp toolkit.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use awp_runtime::results::TimeSeries;
use clap::{Parser, Subcommand, ValueEnum};
use models::app::plot::{figures, render, Layout};
use models::app::scenario::{load_input, load_scenario, parse, read, Input};
use models::app::{output, AppError};
use models::{app_err, registry};
use serde_json::Value;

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
        /// Output directory [default: results/<scenario name>].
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
        /// Output directory [default: results/<sweep name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only every N-th case starting at K (0-based): `K/N`.
        #[arg(long)]
        shard: Option<String>,
        /// Worker threads [default: all cores].
        #[arg(long)]
        threads: Option<usize>,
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

fn model_of(input: &Input) -> &str {
    match input {
        Input::Scenario(s) => &s.file.model,
        Input::Parameters { model, .. } => model,
    }
}

fn json_out(v: &Value) -> Result<(), AppError> {
    println!(
        "{}",
        serde_json::to_string_pretty(v).map_err(|e| AppError(e.to_string()))?
    );
    Ok(())
}

/// Reads a CSV file with a header row into a time series.
fn read_series(path: &Path) -> Result<TimeSeries, AppError> {
    let text = read(path)?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| app_err!("{}: empty file", path.display()))?;
    let channels: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    if !channels.iter().any(|c| c == "t") {
        return Err(app_err!(
            "{}: line 1: no `t` column in the header",
            path.display()
        ));
    }
    let mut series = TimeSeries::new(channels.clone());
    for (i, line) in lines {
        let values: Result<Vec<f64>, _> =
            line.split(',').map(|v| v.trim().parse::<f64>()).collect();
        match values {
            Ok(v) if v.len() == channels.len() => series.push(&v),
            Ok(v) => {
                return Err(app_err!(
                    "{}, line {}: {} values where the header has {} columns",
                    path.display(),
                    i + 1,
                    v.len(),
                    channels.len()
                ))
            }
            Err(_) => {
                return Err(app_err!(
                    "{}, line {}: expected numbers",
                    path.display(),
                    i + 1
                ))
            }
        }
    }
    Ok(series)
}

fn progress_bar(t_end: f64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} simulating [{bar:40}] t = {msg} s ({eta} left)",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_message(format!("0 / {t_end}"));
    Some(bar)
}

fn simulate(scenario: &Path, out: Option<PathBuf>, no_plots: bool) -> Result<(), AppError> {
    let s = load_scenario(scenario)?;
    let runner = registry::find(&s.file.model)
        .map_err(|e| app_err!("{}: at `model`: {e}", scenario.display()))?;
    let out = out.unwrap_or_else(|| {
        let stem = scenario
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or("run".into());
        PathBuf::from("results").join(stem)
    });
    let t_end = s.file.t_end;
    let bar = progress_bar(t_end);
    let mut progress = |t: f64| {
        if let Some(b) = &bar {
            b.set_position(((t / t_end) * 1000.0) as u64);
            b.set_message(format!("{t:.3} / {t_end}"));
        }
    };
    let result = runner.simulate(&s, &mut progress);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let sim = result?;
    let mut files = vec![
        (
            "timeseries.csv".to_string(),
            sim.series.to_csv().into_bytes(),
        ),
        (
            "summary.json".to_string(),
            serde_json::to_string_pretty(&sim.summary)
                .map_err(|e| AppError(e.to_string()))?
                .into_bytes(),
        ),
    ];
    if !no_plots {
        for f in figures(&sim.layout) {
            let png = render(&f, &sim.series, None)?;
            files.push((f.file.clone(), png));
        }
    }
    let written = output::write_all(&out, &files)?;
    let stats = &sim.summary["statistics"];
    println!(
        "{}: {} rows, {} steps ({} rejected), {} right-hand-side evaluations, {} events, {:.3} s wall",
        s.file.model,
        sim.series.rows(),
        stats["steps"],
        stats["rejected_steps"],
        stats["rhs_evaluations"],
        stats["events"],
        sim.summary["wall_time_s"].as_f64().unwrap_or(0.0)
    );
    for tyre in &sim.layout.tyres {
        let c = &sim.summary["channels"][tyre];
        println!(
            "  {tyre}: min {:.1} N at {:.4} s, max {:.1} N at {:.4} s",
            c["min"].as_f64().unwrap_or(f64::NAN),
            c["t_min"].as_f64().unwrap_or(f64::NAN),
            c["max"].as_f64().unwrap_or(f64::NAN),
            c["t_max"].as_f64().unwrap_or(f64::NAN)
        );
    }
    for p in written {
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn plot(dir: &Path, compare: Option<PathBuf>, out: Option<PathBuf>) -> Result<(), AppError> {
    let series = read_series(&dir.join("timeseries.csv"))?;
    let summary_path = dir.join("summary.json");
    let summary: Value = parse(&read(&summary_path)?, &summary_path.display().to_string())?;
    let layout: Layout = models::app::scenario::from_value(
        &summary["layout"],
        &format!("{} (layout)", summary_path.display()),
    )?;
    let other = match &compare {
        Some(p) if p.is_dir() => Some(read_series(&p.join("timeseries.csv"))?),
        Some(p) => Some(read_series(p)?),
        None => None,
    };
    let label = compare
        .as_ref()
        .map(|p| {
            p.file_name()
                .map(|n| n.to_string_lossy().to_string())
                .unwrap_or_default()
        })
        .unwrap_or_default();
    let mut files = Vec::new();
    for f in figures(&layout) {
        let png = render(&f, &series, other.as_ref().map(|o| (o, label.as_str())))?;
        let name = if other.is_some() {
            format!("compare_{}", f.file)
        } else {
            f.file.clone()
        };
        files.push((name, png));
    }
    let out = out.unwrap_or_else(|| dir.to_path_buf());
    for p in output::write_all(&out, &files)? {
        println!("wrote {}", p.display());
    }
    Ok(())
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

fn run_sweep(
    path: &Path,
    out: Option<PathBuf>,
    shard: Option<String>,
    threads: Option<usize>,
) -> Result<(), AppError> {
    use models::app::sweep;
    let shard = match shard {
        Some(s) => parse_shard(&s)?,
        None => (0, 1),
    };
    let (spec, base, cases) = sweep::load(path)?;
    let mine = (0..cases.len()).filter(|i| i % shard.1 == shard.0).count();
    let out = out.unwrap_or_else(|| {
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().to_string())
            .unwrap_or("sweep".into());
        PathBuf::from("results").join(stem)
    });
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(mine as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} sweep [{bar:40}] {pos}/{len} cases, {per_sec}, ETA {eta}",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
        );
        Some(b)
    } else {
        None
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| AppError(e.to_string()))?;
    let started = std::time::Instant::now();
    let results = pool.install(|| {
        sweep::run(path, &spec, &base, &cases, shard, &|| {
            if let Some(b) = &bar {
                b.inc(1);
            }
        })
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let wall = started.elapsed().as_secs_f64();
    let failed = results.rows.iter().filter(|r| r.status != "ok").count();
    let mut files = vec![
        ("sweep.csv".to_string(), results.to_csv().into_bytes()),
        (
            "sweep.json".to_string(),
            serde_json::to_string_pretty(&results)
                .map_err(|e| AppError(e.to_string()))?
                .into_bytes(),
        ),
    ];
    if let Some(p) = &spec.plot {
        files.push((
            "sweep.png".to_string(),
            models::app::plot::render_sweep(&results, &p.x, &p.y)?,
        ));
    }
    for p in output::write_all(&out, &files)? {
        println!("wrote {}", p.display());
    }
    println!(
        "{} cases ({} failed) of {} in {:.2} s on {} threads: {:.1} cases/s",
        results.rows.len(),
        failed,
        results.total_cases,
        wall,
        pool.current_num_threads(),
        results.rows.len() as f64 / wall
    );
    Ok(())
}

fn equilibrium_table(v: &Value) {
    println!(
        "Static equilibrium of `{}` ({} Newton iterations, residual {:.2e})",
        v["model"].as_str().unwrap_or(""),
        v["iterations"],
        v["residual"].as_f64().unwrap_or(0.0)
    );
    println!("\n  coordinate        value");
    for (k, x) in v["q"].as_object().into_iter().flatten() {
        println!("  {k:12} {:>14.6e}", x.as_f64().unwrap_or(f64::NAN));
    }
    println!("\n  element           value");
    for (k, x) in v["elements"].as_object().into_iter().flatten() {
        println!("  {k:12} {:>14.3}", x.as_f64().unwrap_or(f64::NAN));
    }
    for (j, comps) in v["pin_reactions"].as_object().into_iter().flatten() {
        println!("\n  pin {j} (parent axes)");
        for (k, x) in comps.as_object().into_iter().flatten() {
            println!("    {k:4} {:>14.3}", x.as_f64().unwrap_or(f64::NAN));
        }
    }
}

fn modes_table(v: &Value) {
    println!(
        "Linear modes of `{}` about its static equilibrium",
        v["model"].as_str().unwrap_or("")
    );
    println!("\n  undamped   f (Hz)     shape");
    for (i, m) in v["undamped"].as_array().into_iter().flatten().enumerate() {
        let shape: Vec<String> = m["shape"]
            .as_object()
            .into_iter()
            .flatten()
            .map(|(k, x)| format!("{k} {:+.3}", x.as_f64().unwrap_or(0.0)))
            .collect();
        let f = if m["zero_stiffness"].as_bool() == Some(true) {
            "  zero stiffness".to_string()
        } else {
            format!("{:>10.4}", m["frequency_hz"].as_f64().unwrap_or(0.0))
        };
        println!("  {:>4}  {f}   {}", i + 1, shape.join(", "));
    }
    println!("\n  damped    f_n (Hz)   f_d (Hz)   zeta");
    for (i, m) in v["damped"].as_array().into_iter().flatten().enumerate() {
        println!(
            "  {:>4}  {:>10.4} {:>10.4} {:>8.4}",
            i + 1,
            m["natural_frequency_hz"].as_f64().unwrap_or(0.0),
            m["damped_frequency_hz"].as_f64().unwrap_or(0.0),
            m["damping_ratio"].as_f64().unwrap_or(0.0)
        );
    }
}

fn run(cli: Cli) -> Result<(), AppError> {
    match cli.command {
        Command::Models => {
            for m in registry::all() {
                println!("{}", m.name);
                for line in m.description.lines() {
                    println!("    {line}");
                }
                let coords: Vec<String> = m
                    .coordinates
                    .iter()
                    .zip(&m.coordinate_units)
                    .map(|(c, u)| format!("{c} ({u})"))
                    .collect();
                println!("  coordinates: {}", coords.join(", "));
                println!("  bodies:      {}", m.bodies.join(", "));
                println!("  joints:      {}", m.joints.join(", "));
                println!("  markers:     {}", m.markers.join(", "));
                println!("  parameters:  {}", m.parameters.join(", "));
            }
        }
        Command::Simulate {
            scenario,
            out,
            no_plots,
        } => simulate(&scenario, out, no_plots)?,
        Command::Equilibrium { input, table } => {
            let i = load_input(&input)?;
            let r = registry::find(model_of(&i))
                .map_err(|e| app_err!("{}: at `model`: {e}", input.display()))?;
            let v = r.equilibrium(&i)?;
            if table {
                equilibrium_table(&v)
            } else {
                json_out(&v)?
            }
        }
        Command::Modes { input, table } => {
            let i = load_input(&input)?;
            let r = registry::find(model_of(&i))
                .map_err(|e| app_err!("{}: at `model`: {e}", input.display()))?;
            let v = r.modes(&i)?;
            if table {
                modes_table(&v)
            } else {
                json_out(&v)?
            }
        }
        Command::Equations { model, format } => {
            let m = registry::find(&model)?.info();
            match format {
                Format::Text => {
                    print!("{}", m.equations_text);
                    println!("\nOperation counts of the generated functions:");
                    for o in m.op_counts {
                        println!(
                            "  {:36} {:5} ops ({} add, {} mul, {} div, {} trig)",
                            o.function,
                            o.ops.total(),
                            o.ops.add,
                            o.ops.mul,
                            o.ops.div,
                            o.ops.trig
                        );
                    }
                }
                Format::Latex => print!("{}", m.equations_latex),
            }
        }
        Command::Inspect { input, state } => {
            let i = load_input(&input)?;
            let r = registry::find(model_of(&i))
                .map_err(|e| app_err!("{}: at `model`: {e}", input.display()))?;
            let origin = state.display().to_string();
            let sv: Value = parse(&read(&state)?, &origin)?;
            json_out(&r.inspect(&i, &sv, &origin)?)?;
        }
        Command::Plot { dir, compare, out } => plot(&dir, compare, out)?,
        Command::Sweep {
            sweep,
            out,
            shard,
            threads,
        } => run_sweep(&sweep, out, shard, threads)?,
        Command::SweepMerge { dirs, out } => {
            let mut parts = Vec::new();
            for d in &dirs {
                let p = d.join("sweep.json");
                parts.push(parse::<models::app::sweep::SweepResults>(
                    &read(&p)?,
                    &p.display().to_string(),
                )?);
            }
            let merged = models::app::sweep::SweepResults::merge(parts)?;
            let files = vec![
                ("sweep.csv".to_string(), merged.to_csv().into_bytes()),
                (
                    "sweep.json".to_string(),
                    serde_json::to_string_pretty(&merged)
                        .map_err(|e| AppError(e.to_string()))?
                        .into_bytes(),
                ),
            ];
            for p in output::write_all(&out, &files)? {
                println!("wrote {}", p.display());
            }
            println!("{} of {} cases", merged.rows.len(), merged.total_cases);
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

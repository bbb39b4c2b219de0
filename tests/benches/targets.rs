//! Issue 10's targets, each as a ratio measured in this one run:
//!
//! 1. the reference curb run at awp's default settings, every SPEC §6
//!    channel at 1 kHz with the pin reactions (the rows computed, not
//!    written), against the fastest honest Python pipeline's equilibrium +
//!    integration + post-processing (`tests/benches/baseline/fast_pipeline.py`
//!    at its fastest settings that keep every channel within the same
//!    fraction of its range of the reference); target ≥ 100×; the run's
//!    rows on a worker thread (the default where there are cores) and all
//!    on one thread, as the Python pipeline runs;
//! 2. one sweep case (the curb at the sweep's settings, no rows: the
//!    summary from the solution's steps), as cases per minute on the
//!    machine's cores; target ≥ 100,000 a minute on 2 cores;
//!
//! each beside its integration alone (the steps with their events, no
//! rows, no summary): the least a run can take however its rows and
//! summary are computed or spread over cores;
//!
//! and the model compiler's time for 5 (the reference) and 16 (a chain)
//! coordinates beside them. The Python side runs only if its environment
//! is installed (`tests/benches/baseline/install.sh`); otherwise the
//! ratios are not printed, and say why.

use std::hint::black_box;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use awp_runtime::equilibrium::static_equilibrium;
use awp_runtime::integrate::{integrate, Integrator};
use awp_runtime::results::{Discard, RowSink, TimeSeries};
use awp_runtime::simulate::{simulate_into_with, RowThread};
use awp_runtime::system::Workspace;
use awp_runtime::State;
use awp_runtime::System;
use criterion::{criterion_group, criterion_main, Criterion};
use models::MediumAwp;
use nalgebra::SVector;
use tests::CountRows;

/// Every channel within this fraction of its range of the reference, on
/// both sides of the comparison (issue 10).
const ACCURACY: f64 = 1e-4;
/// The Python pipeline's fastest settings that meet [`ACCURACY`], as its
/// own search (`fast_pipeline.py --accuracy 1e-4`) found them.
const PYTHON_SETTINGS: [&str; 6] = ["--method", "LSODA", "--rtol", "1e-5", "--atol", "1e-7"];

/// The best of `n` timings of `f`.
fn best_of(n: usize, mut f: impl FnMut()) -> Duration {
    (0..n)
        .map(|_| {
            let t0 = Instant::now();
            f();
            t0.elapsed()
        })
        .min()
        .unwrap()
}

/// `a` and `b` timed `n` times each, one after the other (so that both
/// meet the same load of a shared machine): the best of each, and the
/// median of the ratios b / a.
fn paired(n: usize, mut a: impl FnMut(), mut b: impl FnMut()) -> (Duration, Duration, f64) {
    let time = |f: &mut dyn FnMut()| {
        let t0 = Instant::now();
        f();
        t0.elapsed()
    };
    let pairs: Vec<(Duration, Duration)> = (0..n).map(|_| (time(&mut a), time(&mut b))).collect();
    let mut ratios: Vec<f64> = pairs
        .iter()
        .map(|(x, y)| y.as_secs_f64() / x.as_secs_f64())
        .collect();
    ratios.sort_by(f64::total_cmp);
    let best = |pick: fn(&(Duration, Duration)) -> Duration| pairs.iter().map(pick).min().unwrap();
    (best(|p| p.0), best(|p| p.1), ratios[n / 2])
}

/// The Python pipeline's JSON report, or why there is none.
fn python() -> Result<serde_json::Value, String> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/baseline");
    let py = dir.join(".venv/bin/python");
    if !py.exists() {
        return Err(format!(
            "the Python baseline is not installed (run {})",
            dir.join("install.sh").display()
        ));
    }
    let out = Command::new(py)
        .arg(dir.join("fast_pipeline.py"))
        .args(PYTHON_SETTINGS)
        .args(["--no-process", "--accuracy", &ACCURACY.to_string()])
        .output()
        .map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).into_owned());
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let last = text.lines().last().unwrap_or_default();
    serde_json::from_str(last).map_err(|e| format!("{e}: {last}"))
}

fn derivation_times() {
    let (_, reference) =
        tests::model_invocations(include_str!("../../models/medium_awp/medium_awp.rs"))
            .pop()
            .expect("the reference model file");
    let chain = tests::chain_model(16);
    for (label, tokens) in [
        ("5 coordinates (medium_awp)", reference),
        ("16 coordinates (chain)", chain),
    ] {
        let t = best_of(5, || {
            black_box(awp_derive_internals::compile(tokens.clone()).unwrap());
        });
        println!("model compiler, {label}: {:.1} ms", t.as_secs_f64() * 1e3);
    }
}

/// The targets' lines: the default run (best, on one thread, their
/// ratio run by run) and its worst channel, the floors and the sweep
/// case, with the Python pipeline's ratios where it is installed.
fn report(
    (awp_run, one_thread, worker_gain): (Duration, Duration, f64),
    (channel, awp_deviation): (&str, f64),
    (run_floor, case, case_floor): (Duration, Duration, Duration),
) {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let per_minute = 60.0 / case.as_secs_f64() * cores as f64;
    println!("\nissue 10 targets (accuracy: every channel within {ACCURACY:e} of its range of the reference)");
    println!(
        "  awp default run: {:.2} ms (the rows on a worker thread beside the integration; {:.2} ms all on one thread; run by run, one thread takes {worker_gain:.2}x as long), worst channel {channel} {awp_deviation:.2e} of range",
        awp_run.as_secs_f64() * 1e3,
        one_thread.as_secs_f64() * 1e3
    );
    println!(
        "  of which the integration alone (no rows, no summary): {:.2} ms, the least a run can take however its rows are spread",
        run_floor.as_secs_f64() * 1e3
    );
    match python() {
        Ok(p) => {
            let total = p["total_s"].as_f64().unwrap_or(f64::NAN);
            let integration = p["integration_s"].as_f64().unwrap_or(f64::NAN);
            println!(
                "  Python {} rtol {} atol {}: equilibrium + integration + post-processing {:.1} ms (integration {:.1} ms), worst channel {} {:.2e} of range",
                p["method"], p["rtol"], p["atol"],
                total * 1e3,
                integration * 1e3,
                p["worst_channel"],
                p["worst_deviation"].as_f64().unwrap_or(f64::NAN)
            );
            println!(
                "  target 1: awp is {:.1}x the Python pipeline ({:.1}x on one thread, as Python runs; target 100x); the integration alone is {:.1}x",
                total / awp_run.as_secs_f64(),
                total / one_thread.as_secs_f64(),
                total / run_floor.as_secs_f64()
            );
        }
        Err(why) => println!("  target 1: no ratio: {why}"),
    }
    println!(
        "  target 2: one sweep case {:.2} ms: {:.0} cases a minute on {cores} cores (target 100,000 on 2); its integration alone {:.2} ms, {:.0} a minute",
        case.as_secs_f64() * 1e3,
        per_minute,
        case_floor.as_secs_f64() * 1e3,
        60.0 / case_floor.as_secs_f64() * cores as f64
    );
}

/// The least a run of the reference curb with `integrator` can take: its
/// integration alone (the steps and their events, no rows, no summary),
/// from the static equilibrium; best of 30.
fn integration_alone(sys: &System<MediumAwp, 5>, integrator: Integrator) -> Duration {
    let eq = static_equilibrium(sys, 0.0, SVector::zeros()).unwrap();
    let x0 = State {
        q: eq.q,
        qd: SVector::zeros(),
    };
    let t_end = tests::reference_settings(integrator).t_end;
    best_of(30, || {
        let mut ws = sys.workspace();
        let mut nothing = |_: f64, _: &State<5>, _: &[bool], _: &mut Workspace<5>| Ok(());
        let start_only = vec![0.0];
        let run = integrate(
            sys,
            &mut ws,
            0.0,
            x0,
            t_end,
            &start_only,
            integrator,
            &mut nothing,
        );
        black_box(run.unwrap());
    })
}

fn targets(c: &mut Criterion) {
    let sys = tests::reference_system();
    let reference = tests::reference::reference();
    let sweep = tests::sweep_settings();
    let run_on = |integrator, sink: &mut dyn RowSink, rows: RowThread| {
        black_box(
            simulate_into_with(
                &sys,
                &tests::reference_settings(integrator),
                sink,
                &mut |_| {},
                rows,
            )
            .unwrap()
            .rows,
        );
    };
    let run = |integrator, sink: &mut dyn RowSink| run_on(integrator, sink, RowThread::Auto);

    // Target 1: accuracy first, then time.
    let mut series = TimeSeries::new(Vec::new());
    run(Integrator::default(), &mut series);
    let (channel, awp_deviation) = tests::reference::worst(&series, &reference);
    let (awp_run, one_thread, worker_gain) = paired(
        40,
        || run(Integrator::default(), &mut CountRows(0)),
        || run_on(Integrator::default(), &mut CountRows(0), RowThread::Same),
    );
    let run_floor = integration_alone(&sys, Integrator::default());
    let case_floor = integration_alone(&sys, sweep);
    // Target 2: one sweep case, no rows.
    let case = best_of(30, || {
        run(sweep, &mut Discard);
    });
    report(
        (awp_run, one_thread, worker_gain),
        (&channel, awp_deviation),
        (run_floor, case, case_floor),
    );
    derivation_times();
    println!();

    let mut g = c.benchmark_group("targets");
    g.sample_size(30);
    g.bench_function(
        "curb run, default settings, rows computed not written",
        |b| b.iter(|| run(Integrator::default(), &mut CountRows(0))),
    );
    g.bench_function(
        "curb run, default settings, rows computed not written, one thread",
        |b| b.iter(|| run_on(Integrator::default(), &mut CountRows(0), RowThread::Same)),
    );
    g.bench_function("sweep case (the shipped sweep's settings, no rows)", |b| {
        b.iter(|| run(sweep, &mut Discard))
    });
    g.finish();
}

criterion_group!(benches, targets);
criterion_main!(benches);

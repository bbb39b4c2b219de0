//! A workload to profile (`perf record` or `valgrind --tool=callgrind`):
//! issue 10's targets, each `N` times (default 20) in one process.
//!
//! `cargo run --release -p tests --example profile -- WHAT [N]`, WHAT one of
//! - `integration`: the reference curb at the default settings, its
//!   integration alone (the steps and their events, no rows);
//! - `run`: the same run with its rows, all on one thread;
//! - `case`: one sweep case (the shipped sweep's settings, no rows).

use std::hint::black_box;
use std::path::Path;

use awp_runtime::equilibrium::static_equilibrium;
use awp_runtime::integrate::{integrate, Integrator};
use awp_runtime::results::Discard;
use awp_runtime::simulate::{simulate_into_with, RowThread};
use awp_runtime::system::Workspace;
use awp_runtime::State;
use nalgebra::SVector;
use tests::CountRows;

/// The shipped sweep's integrator settings (their one home is the file).
fn sweep_settings() -> Integrator {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp/sweep_10k.json");
    let text = std::fs::read_to_string(&path).expect("the shipped sweep");
    let sweep: serde_json::Value = serde_json::from_str(&text).expect("the shipped sweep's JSON");
    serde_json::from_value(sweep["integrator"].clone()).expect("the shipped sweep's integrator")
}

fn main() {
    let mut args = std::env::args().skip(1);
    let what = args.next().unwrap_or_else(|| "integration".into());
    let n: usize = args.next().map_or(20, |s| s.parse().expect("N, a count"));
    let sys = tests::reference_system();
    match what.as_str() {
        "integration" => {
            let eq = static_equilibrium(&sys, 0.0, SVector::zeros()).unwrap();
            let x0 = State {
                q: eq.q,
                qd: SVector::zeros(),
            };
            let integrator = Integrator::default();
            let t_end = tests::reference_settings(integrator).t_end;
            for _ in 0..n {
                let mut ws = sys.workspace();
                let mut nothing = |_: f64, _: &State<5>, _: &[bool], _: &mut Workspace<5>| Ok(());
                let run = integrate(
                    &sys,
                    &mut ws,
                    0.0,
                    x0,
                    t_end,
                    &vec![0.0],
                    integrator,
                    &mut nothing,
                );
                black_box(run.unwrap());
            }
        }
        "run" | "case" => {
            let (integrator, rows) = if what == "run" {
                (Integrator::default(), RowThread::Same)
            } else {
                (sweep_settings(), RowThread::Auto)
            };
            let settings = tests::reference_settings(integrator);
            for _ in 0..n {
                if what == "run" {
                    let mut sink = CountRows(0);
                    let out = simulate_into_with(&sys, &settings, &mut sink, &mut |_| {}, rows);
                    black_box(out.unwrap().rows);
                } else {
                    let mut sink = Discard;
                    let out = simulate_into_with(&sys, &settings, &mut sink, &mut |_| {}, rows);
                    black_box(out.unwrap().rows);
                }
            }
        }
        other => panic!("unknown workload `{other}`: integration, run or case"),
    }
}

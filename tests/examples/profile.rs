//! A workload to profile (`perf record` or `valgrind --tool=callgrind`):
//! issue 10's targets, each `N` times (default 20) in one process.
//!
//! `cargo run --release -p tests --example profile -- WHAT [N]`, WHAT one of
//! - `integration`: the reference curb at the default settings, its
//!   integration alone (the steps and their events, no rows);
//! - `run`: the same run with its rows, all on one thread;
//! - `default`: the same run with its rows as a run computes them by
//!   default (on a worker thread where there are cores);
//! - `case`: one sweep case (the shipped sweep's settings, no rows).

use std::hint::black_box;

use awp_runtime::equilibrium::static_equilibrium;
use awp_runtime::integrate::{integrate, Integrator};
use awp_runtime::results::Discard;
use awp_runtime::simulate::{simulate_into_with, RowThread};
use awp_runtime::system::Workspace;
use awp_runtime::State;
use nalgebra::SVector;
use tests::CountRows;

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
        "run" | "default" | "case" => {
            let (integrator, rows) = match what.as_str() {
                "run" => (Integrator::default(), RowThread::Same),
                "default" => (Integrator::default(), RowThread::Auto),
                _ => (tests::sweep_settings(), RowThread::Auto),
            };
            let settings = tests::reference_settings(integrator);
            for _ in 0..n {
                if what != "case" {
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
        other => panic!("unknown workload `{other}`: integration, run, default or case"),
    }
}

//! Timings for the Python baseline comparison (tests/benches/baseline/compare.py):
//! one right-hand-side evaluation of the reference machine, the whole curb
//! manoeuvre, and the derivation of its equations. Prints one JSON line.
//! (Criterion benchmarks of the same are in `cargo bench -p tests`.)

use std::hint::black_box;
use std::time::Instant;

use awp_runtime::simulate::{simulate, Settings, Start};
use awp_runtime::State;
use nalgebra::SVector;

fn main() {
    let sys = tests::reference_system();
    let mut ws = sys.workspace();
    let x = State {
        q: SVector::from_element(0.01),
        qd: SVector::from_element(0.1),
    };
    let mode = vec![true; sys.n_indicators()];
    let n = 200_000;
    let t0 = Instant::now();
    for _ in 0..n {
        black_box(
            sys.derivative(&mut ws, black_box(0.0), black_box(&x), &mode)
                .unwrap(),
        );
    }
    let rhs = t0.elapsed().as_secs_f64() / n as f64;

    let settings = Settings {
        start: Start::StaticEquilibrium,
        t_end: 5.0,
        output_rate_hz: 1000.0,
        integrator: Default::default(),
    };
    let mut best = f64::INFINITY;
    let mut evals = 0;
    for _ in 0..20 {
        let t0 = Instant::now();
        let s = black_box(simulate(&sys, &settings).unwrap());
        best = best.min(t0.elapsed().as_secs_f64());
        evals = s.statistics.rhs_evaluations;
    }

    let (_, tokens) =
        tests::model_invocations(include_str!("../../models/medium_awp/medium_awp.rs"))
            .pop()
            .unwrap();
    let mut derive = f64::INFINITY;
    for _ in 0..20 {
        let t0 = Instant::now();
        black_box(awp_derive_internals::compile(tokens.clone()).unwrap());
        derive = derive.min(t0.elapsed().as_secs_f64());
    }
    println!(
        "{{\"rhs_s\": {rhs:e}, \"manoeuvre_s\": {best:e}, \"rhs_evaluations\": {evals}, \"derivation_s\": {derive:e}}}"
    );
}

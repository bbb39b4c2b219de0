//! The reference curb run in process at several Dormand–Prince
//! tolerances: each one's worst channel against the independent reference
//! solution and its right-hand sides, then its best and median time over
//! interleaved runs (the rows computed on their worker and counted, not
//! written, as the `targets` bench runs the default). How a default
//! tolerance is chosen (README, "Choosing the tolerance").
//!
//! ```sh
//! cargo run --release -p tests --example tolerances -- RTOL ATOL ATOL_RATE [RTOL ATOL ATOL_RATE …]
//! ```

use std::hint::black_box;
use std::process::ExitCode;
use std::time::Instant;

use awp_runtime::integrate::Integrator;
use awp_runtime::results::{RowSink, TimeSeries};
use awp_runtime::simulate::{simulate_into_with, RowThread};
use tests::CountRows;

/// Interleaved rounds of timing.
const ROUNDS: usize = 30;

/// The integrators of the command line's triples, or why there are none.
fn integrators() -> Result<Vec<Integrator>, String> {
    let numbers = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>().map_err(|e| format!("`{a}`: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    if numbers.is_empty() || numbers.len() % 3 != 0 {
        return Err("give triples RTOL ATOL ATOL_RATE".into());
    }
    let all: Vec<Integrator> = numbers
        .chunks(3)
        .map(|c| Integrator::DormandPrince {
            rtol: c[0],
            atol: c[1],
            atol_rate: Some(c[2]),
        })
        .collect();
    all.iter().try_for_each(Integrator::check)?;
    Ok(all)
}

fn main() -> ExitCode {
    let all = match integrators() {
        Ok(all) => all,
        Err(why) => {
            eprintln!("error: {why}");
            return ExitCode::FAILURE;
        }
    };
    let sys = tests::reference_system();
    let reference = tests::reference::reference();
    // The run's right-hand sides, or its error.
    let run = |i: Integrator, sink: &mut dyn RowSink| {
        simulate_into_with(
            &sys,
            &tests::reference_settings(i),
            sink,
            &mut |_| {},
            RowThread::Auto,
        )
        .map(|s| s.statistics.rhs_evaluations)
        .map_err(|e| e.to_string())
    };
    for (k, &i) in all.iter().enumerate() {
        let mut series = TimeSeries::new(Vec::new());
        let rhs = match run(i, &mut series) {
            Ok(rhs) => rhs,
            Err(e) => {
                eprintln!("error: {i:?}: {e}");
                return ExitCode::FAILURE;
            }
        };
        let (channel, d) = tests::reference::worst(&series, &reference);
        println!("{k}: {i:?}: worst {channel} {d:.2e} of range, {rhs} right-hand sides");
    }
    let mut times = vec![Vec::with_capacity(ROUNDS); all.len()];
    for _ in 0..ROUNDS {
        for (t, &i) in times.iter_mut().zip(&all) {
            let t0 = Instant::now();
            // Each setting ran once above.
            black_box(run(i, &mut CountRows(0)).ok());
            t.push(t0.elapsed().as_secs_f64());
        }
    }
    for (k, t) in times.iter_mut().enumerate() {
        t.sort_by(f64::total_cmp);
        let (best, median) = (t[0] * 1e3, t[t.len() / 2] * 1e3);
        println!("{k}: best {best:.2} ms, median {median:.2} ms");
    }
    ExitCode::SUCCESS
}

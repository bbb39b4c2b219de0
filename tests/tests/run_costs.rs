//! What a run spends, as its summary reports it: the wall time split into
//! computing and writing rows, no rows computed for a sink that keeps
//! none, and few rejected steps at the default settings.

use awp_runtime::integrate::Integrator;
use awp_runtime::results::{Discard, RowSink};
use awp_runtime::simulate::{simulate_into, simulate_into_with, RowThread, Settings};

fn settings() -> Settings<5> {
    tests::reference_settings(Integrator::default())
}

/// A sink that keeps rows and spends a known time on each.
struct Slow(usize);

impl RowSink for Slow {
    fn begin(&mut self, _: &[String]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _: &[f64]) -> std::io::Result<()> {
        self.0 += 1;
        std::thread::sleep(std::time::Duration::from_micros(20));
        Ok(())
    }
}

#[test]
fn the_wall_time_splits_into_computing_and_writing_rows() {
    let sys = tests::reference_system();
    let sim = simulate_into(&sys, &settings(), Slow(0), &mut |_| {}).unwrap();
    let s = &sim.summary;
    assert_eq!(sim.series.0, 5001);
    // 5001 rows of at least 20 µs each went to the sink.
    assert!(s.write_time_s >= 5001.0 * 20e-6, "{}", s.write_time_s);
    assert!(s.compute_time_s > 0.0);
    assert!((s.compute_time_s + s.write_time_s - s.wall_time_s).abs() < 1e-9);
}

#[test]
fn a_sink_that_keeps_no_rows_gets_none_computed() {
    let sys = tests::reference_system();
    // On one thread, where a row at a step's end reuses its last stage.
    let kept =
        simulate_into_with(&sys, &settings(), Slow(0), &mut |_| {}, RowThread::Same).unwrap();
    let discarded = simulate_into(&sys, &settings(), Discard, &mut |_| {}).unwrap();
    assert_eq!(discarded.rows, 0);
    assert_eq!(discarded.statistics.steps, kept.statistics.steps);
    // The rows' right-hand sides are not evaluated: one per row but the
    // last, at t_end, the last step's end, whose last stage the row
    // reuses.
    assert_eq!(
        kept.statistics.rhs_evaluations - discarded.statistics.rhs_evaluations,
        5000
    );
    // The summary still has every channel's extremes, of the solution.
    assert_eq!(
        discarded.summary.channels.len(),
        kept.summary.channels.len()
    );
    tests::assert_same_extremes(&discarded.summary, &kept.summary, "without rows vs with");
}

#[test]
fn the_default_run_rejects_few_steps() {
    // The PI step-size controller and the restart after each switch: the
    // reference curb rejects 8.4 % of its steps at the default rtol 1e-6
    // (87 of 1038, most of them after its 27 switches; 5.2 % at rtol
    // 1e-7, where the elementary controller rejected 12 %; 11 % at rtol
    // 1e-5, where it rejected 23 %).
    let sys = tests::reference_system();
    let sim = simulate_into(&sys, &settings(), Discard, &mut |_| {}).unwrap();
    let st = &sim.statistics;
    assert!(
        (st.rejected_steps as f64) < 0.1 * st.steps as f64,
        "{} of {} steps rejected",
        st.rejected_steps,
        st.steps
    );
}

/// A sink that stops the run at its `n`-th step (an interrupt).
struct StopAt(usize);

impl RowSink for StopAt {
    fn begin(&mut self, _: &[String]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _: &[f64]) -> std::io::Result<()> {
        Ok(())
    }
    fn keep_going(&mut self) -> std::io::Result<()> {
        self.0 -= 1;
        if self.0 == 0 {
            Err(std::io::Error::other("interrupted"))
        } else {
            Ok(())
        }
    }
}

#[test]
fn a_sink_can_stop_a_run_between_steps() {
    let sys = tests::reference_system();
    let e = simulate_into(&sys, &settings(), StopAt(100), &mut |_| {})
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("interrupted"), "{e}");
    // Asked at every step: the 100th of the ~1600 of the run.
    let t: f64 = e
        .split("t = ")
        .nth(1)
        .and_then(|s| s.split([' ', 's', ':']).next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no time in {e}"));
    assert!(t > 0.0 && t < 5.0, "{e}");
}

#[test]
fn a_switch_ends_its_step_on_the_interpolant_without_a_step_again() {
    // Dormand–Prince's quartic locates the switch and gives the state
    // there: the step that found it is not repeated to end on it. Each
    // attempted step is 6 right-hand sides (the first stage is the last
    // one's); each switch and breakpoint restarts with ẋ afresh and the
    // starting-step estimate (2 more). A repeated step would be 6 more
    // per switch.
    let sys = tests::reference_system();
    let sim = simulate_into(&sys, &settings(), Discard, &mut |_| {}).unwrap();
    let st = &sim.statistics;
    let switches = sim.summary.events.iter().filter(|e| e.is_switch()).count();
    let restarts = sim.summary.events.len();
    let attempts = st.steps + st.rejected_steps;
    assert!(switches >= 20, "{switches} switches");
    let bound = 6 * attempts + 3 * restarts + EQUILIBRIUM_RHS;
    assert!(
        st.rhs_evaluations <= bound,
        "{} right-hand sides, {bound} at most without repeated steps",
        st.rhs_evaluations
    );
}

/// The right-hand sides of the static equilibrium and the start, at
/// most.
const EQUILIBRIUM_RHS: usize = 60;

//! Output rows computed on a worker thread beside the integration are
//! those of one thread, bit for bit and in the same order, with the same
//! summary; errors (the sink's, the integration's) stop a run the same
//! way on either.

use std::path::Path;
use std::sync::Arc;

use awp_runtime::elements::{Element, ExternalForce};
use awp_runtime::integrate::Integrator;
use awp_runtime::results::{RowSink, Summary, TimeSeries};
use awp_runtime::road::Road;
use awp_runtime::simulate::{simulate_into_with, RowThread, Settings, Start};
use awp_runtime::{State, System};
use nalgebra::Vector3;
use tests::test_models::{PointMass, PointMassParams};

fn settings(rate: f64) -> Settings<5> {
    Settings {
        start: Start::StaticEquilibrium,
        t_end: 5.0,
        output_rate_hz: rate,
        integrator: Default::default(),
    }
}

/// A summary without what differs from run to run (the times) or by
/// thread (the right-hand sides: a worker's rows cannot reuse the
/// integration's last evaluation), as text: NaN equals NaN there.
fn comparable(summary: &Summary) -> String {
    let mut s = summary.clone();
    (s.wall_time_s, s.compute_time_s, s.write_time_s) = (0.0, 0.0, 0.0);
    s.statistics.rhs_evaluations = 0;
    format!("{s:?}")
}

/// Panics unless the two runs' rows are the same bits in the same order.
fn assert_same_rows(a: &TimeSeries, b: &TimeSeries, label: &str) {
    assert_eq!(a.channels, b.channels, "{label}");
    assert_eq!(a.values.len(), b.values.len(), "{label}");
    let differ = a
        .values
        .iter()
        .zip(&b.values)
        .position(|(x, y)| x.to_bits() != y.to_bits());
    assert_eq!(differ, None, "{label}: the first value that differs");
}

#[test]
fn the_reference_curb_gives_the_same_rows_and_summary_on_a_worker() {
    let sys = tests::reference_system();
    // 10 kHz (the worker falls behind the integration, whose thread then
    // evaluates about a quarter of the output rows itself), 1 kHz (rows
    // between the steps), 20 Hz and 1 Hz (fewer rows than steps: what the
    // rows tell, as the least stability margin, comes mostly from the
    // steps' rows).
    for rate in [10_000.0, 1000.0, 20.0, 1.0] {
        let run = |place| {
            let mut times = Vec::new();
            let sim = simulate_into_with(
                &sys,
                &settings(rate),
                TimeSeries::new(Vec::new()),
                &mut |t| times.push(t),
                place,
            )
            .unwrap();
            (sim, times)
        };
        let ((one, one_progress), (two, two_progress)) =
            (run(RowThread::Same), run(RowThread::Worker));
        let label = format!("{rate} Hz");
        assert_same_rows(&one.series, &two.series, &label);
        assert_eq!(one.rows, two.rows, "{label}");
        assert_eq!(
            comparable(&one.summary),
            comparable(&two.summary),
            "{label}"
        );
        assert_eq!(one_progress, two_progress, "{label}: the progress reported");
        assert_eq!(
            one.max_axial_pin_moment.to_bits(),
            two.max_axial_pin_moment.to_bits()
        );
        assert_eq!(one.switch_times, two.switch_times, "{label}");
        // The worker's rows evaluate their right-hand sides afresh: the
        // rows at a step's end (a road breakpoint, the end time, both on
        // the output grid), whose last stage the integration's thread
        // reuses, are more — a few.
        let (r1, r2) = (
            one.statistics.rhs_evaluations,
            two.statistics.rhs_evaluations,
        );
        assert!(r2 >= r1 && r2 - r1 <= 10, "{label}: {r1} vs {r2}");
    }
}

/// A shipped scenario of `model`, as JSON.
fn shipped(model: &str, scenario: &str) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(model)
        .join(scenario);
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_other_machines_give_the_same_rows_and_summary_on_a_worker() {
    // Free-play stops struck (compact_awp), a boom on a slewing
    // superstructure (boom_awp), a luffing boom.
    for (model, scenario) in [
        ("compact_awp", "pothole.json"),
        ("boom_awp", "curb.json"),
        ("luffing_awp", "curb.json"),
    ] {
        let json = shipped(model, scenario);
        let (rows_one, one) = tests::simulate_in_on(model, json.clone(), RowThread::Same);
        let (rows_two, two) = tests::simulate_in_on(model, json, RowThread::Worker);
        assert_same_rows(&rows_one, &rows_two, model);
        assert_eq!(
            comparable(&one.summary.run),
            comparable(&two.summary.run),
            "{model}"
        );
        assert_eq!(one.summary.output_rows, two.summary.output_rows);
    }
}

#[test]
fn what_the_steps_rows_tell_joins_the_outputs_on_a_worker() {
    // A curb of 0.8 m at 1 Hz output: the front left tyre deflects by more
    // than its radius (a warning that names the deepest deflection and its
    // time) between the outputs, so that the steps' rows hold it, not the
    // output rows.
    let mut json = shipped("medium_awp", "curb.json");
    json["road"]["left"]["H"] = 0.8.into();
    json["output_rate_hz"] = 1.0.into();
    let run = |place| tests::simulate_in_on("medium_awp", json.clone(), place);
    let ((rows_one, one), (rows_two, two)) = (run(RowThread::Same), run(RowThread::Worker));
    assert!(
        one.summary
            .run
            .warnings
            .iter()
            .any(|w| w.contains("more than its unloaded radius")),
        "{:?}",
        one.summary.run.warnings
    );
    assert_same_rows(&rows_one, &rows_two, "1 Hz");
    assert_eq!(comparable(&one.summary.run), comparable(&two.summary.run));
}

/// A sink that fails on its `n`-th row, or stops the run at its `n`-th
/// step (an interrupt).
struct FailAt {
    row: usize,
    step: usize,
}

impl RowSink for FailAt {
    fn begin(&mut self, _: &[String]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _: &[f64]) -> std::io::Result<()> {
        self.row -= 1;
        match self.row {
            0 => Err(std::io::Error::other("disk full")),
            _ => Ok(()),
        }
    }
    fn keep_going(&mut self) -> std::io::Result<()> {
        self.step -= 1;
        match self.step {
            0 => Err(std::io::Error::other("interrupted")),
            _ => Ok(()),
        }
    }
}

#[test]
fn a_sink_error_stops_a_run_the_same_way_on_a_worker() {
    let sys = tests::reference_system();
    for (row, step, says) in [
        (1234, usize::MAX, "disk full"),
        (usize::MAX, 700, "interrupted"),
    ] {
        let stop = |place| {
            let sink = FailAt { row, step };
            simulate_into_with(&sys, &settings(1000.0), sink, &mut |_| {}, place)
                .map(|_| ())
                .unwrap_err()
                .to_string()
        };
        let (one, two) = (stop(RowThread::Same), stop(RowThread::Worker));
        assert!(one.contains(says), "{one}");
        // The same message, the time of the failing row or step included.
        assert_eq!(one, two);
    }
}

#[test]
fn a_diverging_run_stops_the_same_way_on_a_worker() {
    // A point mass pushed by a force that grows without bound as t → 1 s.
    let push: Element<1> = Arc::new(ExternalForce {
        channel: "P".into(),
        marker: 0,
        force: Arc::new(|t| Vector3::new(0.0, 1.0 / (1.0 - t).powi(3), 0.0)),
    });
    let params = PointMassParams {
        model: None,
        m: 1.0,
        g: 0.0,
    };
    let sys = System::<PointMass, 1>::new(params, vec![], vec![push], Road::default()).unwrap();
    // At rtol 1e-6 a step ends within half a picosecond of t = 1 s and
    // its output row there is the first to fail (on the worker, queued
    // but not yet handed over when the integration failed later: it used
    // to be lost, and the integration's error reported); at rtol 1e-7
    // the integration's own step size fails first.
    let at = |rtol: f64| Integrator::DormandPrince {
        rtol,
        atol: rtol / 100.0,
        atol_rate: None,
    };
    for (integrator, first) in [
        (at(1e-6), "the output of element `P` is not finite"),
        (at(1e-7), "the step size fell"),
    ] {
        let (one, two) = diverging_runs(&sys, integrator);
        assert!(one.0.contains(first), "{integrator:?}: {}", one.0);
        assert!(
            one.0.starts_with("at t = 0.99") || one.0.starts_with("at t = 1"),
            "{}",
            one.0
        );
        assert_eq!(one, two, "{integrator:?}");
    }
}

/// A diverging run's error and the outputs it reported as reached, with
/// the rows on the integration's thread and on a worker.
fn diverging_runs(
    sys: &System<PointMass, 1>,
    integrator: Integrator,
) -> ((String, usize), (String, usize)) {
    let settings = Settings {
        start: Start::State(State::zeros()),
        t_end: 2.0,
        output_rate_hz: 1000.0,
        integrator,
    };
    let run = |place| {
        let mut rows = 0;
        let e = simulate_into_with(
            sys,
            &settings,
            TimeSeries::new(Vec::new()),
            &mut |_| rows += 1,
            place,
        )
        .map(|_| ())
        .unwrap_err()
        .to_string();
        (e, rows)
    };
    (run(RowThread::Same), run(RowThread::Worker))
}

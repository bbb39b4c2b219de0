//! The summary's extremes are those of the solution, found from the steps
//! and their dense output, not only from the output samples: the same at
//! any output rate, and never inside the samples' range.

use awp_runtime::integrate::Integrator;
use awp_runtime::results::sample_extremes;
use awp_runtime::simulate::{simulate, Settings, Simulation, Start};
use awp_runtime::System;
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};

/// The reference curb run with rear stops stiffer by 10⁶ (k_c = 5e12
/// N·m/rad): contacts of tens of microseconds, which 1 kHz outputs miss.
fn stiff_run(output_rate_hz: f64) -> Simulation<5> {
    let mut p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    p.rear_stops.k_c *= 1e6;
    let road = tests::reference_system().road;
    let sys = System::<MediumAwp, 5>::for_machine(p)
        .unwrap()
        .with_road(road)
        .unwrap();
    let settings = Settings {
        start: Start::StaticEquilibrium,
        t_end: 3.0,
        output_rate_hz,
        integrator: Integrator::default(),
    };
    simulate(&sys, &settings).unwrap()
}

#[test]
fn extremes_do_not_depend_on_the_output_rate() {
    let coarse = stiff_run(200.0);
    let fine = stiff_run(10_000.0);
    tests::assert_same_extremes(&coarse.summary, &fine.summary, "200 Hz vs 10 kHz");
    // The samples alone would have missed the rear stops' peak by far.
    let m_r = &coarse.summary.channels["M_r"];
    let sampled = &sample_extremes(&coarse.series)["M_r"];
    assert!(
        sampled.min - m_r.min > 0.5 * (m_r.max - m_r.min),
        "{sampled:?} vs {m_r:?}"
    );
}

#[test]
fn every_sample_lies_within_the_extremes() {
    let run = stiff_run(10_000.0);
    for (k, name) in run.series.channels.iter().enumerate().skip(1) {
        let c = &run.summary.channels[name];
        for i in 0..run.series.rows() {
            let v = run.series.row(i)[k];
            assert!(c.min <= v && v <= c.max, "{name}: {v} outside {c:?}");
        }
    }
}

#[test]
fn the_end_time_is_always_an_output() {
    use awp_runtime::simulate::output_times;
    // A whole number of intervals: k / rate only.
    assert_eq!(output_times(0.5, 4.0), vec![0.0, 0.25, 0.5]);
    // Not one: t_end is added (t_end · rate < 1 used to give t = 0 alone).
    assert_eq!(output_times(0.0005, 1000.0), vec![0.0, 0.0005]);
    assert_eq!(output_times(0.6, 4.0), vec![0.0, 0.25, 0.5, 0.6]);
    // However small t_end · rate is (it was dropped below 1e-9).
    assert_eq!(output_times(1e-12, 100.0), vec![0.0, 1e-12]);
    assert_eq!(output_times(1.0, 1e-10), vec![0.0, 1.0]);
    // Rounding does not add a near-duplicate.
    assert_eq!(output_times(0.3, 10.0).len(), 4);
}

#[test]
fn extremes_of_the_reference_run_do_not_depend_on_the_output_rate() {
    // The reference curb run as it is, at a loose tolerance (long steps):
    // its steps do not depend on the output rate, so neither may its
    // extremes. (A peak just inside a step, before its first interior
    // sample, was once missed at 1 Hz: alpha_f_dot's maximum at 1.0209 s.)
    let sys = tests::reference_system();
    let run = |rate| {
        let settings = Settings {
            start: Start::StaticEquilibrium,
            t_end: 3.0,
            output_rate_hz: rate,
            integrator: Integrator::DormandPrince {
                rtol: 3e-6,
                atol: 3e-8,
                atol_rate: None,
            },
        };
        simulate(&sys, &settings).unwrap()
    };
    let (coarse, fine) = (run(1.0), run(10_000.0));
    tests::assert_same_extremes(&coarse.summary, &fine.summary, "1 Hz vs 10 kHz");
}

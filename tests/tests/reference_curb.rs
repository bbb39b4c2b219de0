//! The whole chain against the independent reference solution of the curb
//! manoeuvre (a copy in models/medium_awp/reference): every SPEC §6 channel
//! within 0.1 % of its range, with every integrator; the equilibrium, the
//! natural frequencies and the switch times too.

use awp_runtime::integrate::Integrator;
use awp_runtime::simulate::{simulate, Simulation};
use awp_runtime::{equilibrium, linear, System};
use models::MediumAwp;

use tests::reference::{deviations, reference};

fn system() -> System<MediumAwp, 5> {
    tests::reference_system()
}

fn run(integrator: Integrator) -> Simulation<5> {
    simulate(&system(), &tests::reference_settings(integrator)).unwrap()
}

/// Every channel within this fraction of its range of the reference at
/// the default settings (issue 10's accuracy target; 0.1 % for others).
const DEFAULT_ACCURACY: f64 = 1e-4;

fn check(integrator: Integrator) -> Simulation<5> {
    check_within(integrator, 1e-3)
}

fn check_within(integrator: Integrator, limit: f64) -> Simulation<5> {
    let r = reference();
    let sim = run(integrator);
    // The SPEC §6 columns first, in order.
    assert_eq!(sim.series.channels[..r.header.len()], r.header[..]);
    let dev = deviations(&sim.series, &r);
    for (name, d) in &dev {
        println!("{integrator:?} {name:12} {:.2e} % of range", d * 100.0);
        assert!(
            *d < limit,
            "{integrator:?}: {name} deviates {:.4} % of its range (limit {:.4} %)",
            d * 100.0,
            limit * 100.0
        );
    }
    // Every switch of the reference is found, and no other.
    assert_eq!(
        sim.switch_times.len(),
        r.switches.len(),
        "{:?}",
        sim.switch_times
    );
    for (a, b) in sim.switch_times.iter().zip(&r.switches) {
        assert!((a - b).abs() < 1e-6, "switch at {a} vs reference {b}");
    }
    // A tyre never pulls, not even at a switch of its clamp: a step ends
    // on the switching surface (SDIRK4's repeated step once ended past
    // it by its own error, and reported F_fl −0.145 N at rtol 1e-4).
    for tyre in ["F_fl", "F_fr", "F_rl", "F_rr"] {
        let min = sim.summary.channels[tyre].min;
        assert!(min >= 0.0, "{integrator:?}: {tyre} min {min} N");
    }
    // The pins carry no moment about their own axes.
    assert!(
        sim.max_axial_pin_moment < 1e-6,
        "{}",
        sim.max_axial_pin_moment
    );
    sim
}

#[test]
fn curb_manoeuvre_with_dormand_prince_at_the_default_settings() {
    check_within(Integrator::default(), DEFAULT_ACCURACY);
}

#[test]
fn curb_manoeuvre_with_sdirk4() {
    check(Integrator::Sdirk4 {
        rtol: 1e-7,
        atol: 1e-9,
        atol_rate: None,
    });
}

#[test]
fn curb_manoeuvre_with_sdirk4_at_a_loose_tolerance_ends_its_steps_on_the_switches() {
    // Loose, so that a step repeated to end on a switch misses the
    // switching surface by more than rounding (−0.145 N before).
    let sim = run(Integrator::Sdirk4 {
        rtol: 1e-4,
        atol: 1e-6,
        atol_rate: None,
    });
    for tyre in ["F_fl", "F_fr", "F_rl", "F_rr"] {
        let min = sim.summary.channels[tyre].min;
        assert!(min >= 0.0, "{tyre} min {min} N");
    }
}

#[test]
fn curb_manoeuvre_with_rk4() {
    check(Integrator::Rk4 { step: 2e-4 });
}

#[test]
fn both_adaptive_integrators_agree() {
    let a = run(Integrator::default());
    let b = run(Integrator::Sdirk4 {
        rtol: 1e-7,
        atol: 1e-9,
        atol_rate: None,
    });
    for (k, name) in a.series.channels.iter().enumerate().skip(1) {
        let col_a = a.series.column(name).unwrap();
        let col_b = b.series.column(name).unwrap();
        let range = col_a.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - col_a.iter().cloned().fold(f64::INFINITY, f64::min);
        let d = col_a
            .iter()
            .zip(&col_b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            d <= 1e-3 * range.max(1e-12),
            "channel {k} {name}: {d} of range {range}"
        );
    }
}

#[test]
fn equilibrium_and_frequencies_match_the_reference() {
    let r = reference();
    let sys = system();
    let eq = equilibrium::static_equilibrium(&sys, 0.0, Default::default()).unwrap();
    for (i, name) in ["y", "phi", "theta", "alpha_f", "alpha_r"]
        .iter()
        .enumerate()
    {
        let want = r.json["equilibrium"]["q"][name].as_f64().unwrap();
        assert!(
            (eq.q[i] - want).abs() <= 1e-9 * want.abs().max(1e-3),
            "{name}: {} vs {want}",
            eq.q[i]
        );
    }
    let lin = linear::linearize(&sys, 0.0, &eq.q).unwrap();
    let modes = linear::modes(&lin).unwrap();
    let want: Vec<f64> = r.json["undamped_natural_frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (m, w) in modes.undamped.iter().zip(&want) {
        assert!(
            (m.frequency_hz - w).abs() < 1e-6 * w,
            "{} Hz vs {w} Hz",
            m.frequency_hz
        );
        assert!(!m.zero_stiffness);
    }
}

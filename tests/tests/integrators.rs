//! The integrators against closed forms: their orders, dense output,
//! tolerances, exact outputs and event times, and how they stop on a
//! diverging or singular system.

use std::sync::Arc;

use nalgebra::{SVector, Vector3};

use awp_runtime::elements::{Element, ExternalForce, TorsionalSpring, TyreLaw};
use awp_runtime::integrate::*;
use awp_runtime::road::{Road, Side};
use awp_runtime::{DynamicsError, State, System, Wheel, Workspace};
use tests::test_models::{PointMass, PointMassParams};

/// x'' = −ω²·x with ω = 2π: m = 1, k = 4π², no gravity.
fn oscillator() -> System<PointMass, 1> {
    let k = 4.0 * std::f64::consts::PI.powi(2);
    let spring: Element<1> = Arc::new(TorsionalSpring {
        channel: "F".into(),
        coordinate: 0,
        free_angle: 0.0,
        stiffness: k,
        damping: 0.0,
    });
    System::new(
        PointMassParams {
            model: None,
            m: 1.0,
            g: 0.0,
        },
        vec![],
        vec![spring],
        Road::default(),
    )
    .unwrap()
}

fn start() -> State<1> {
    State {
        q: SVector::<f64, 1>::new(1.0),
        qd: SVector::<f64, 1>::new(0.0),
    }
}

/// Global error at t = 1 of n fixed steps of a method.
fn fixed_step_error(n: usize, method: &str) -> f64 {
    let sys = oscillator();
    let mut ws = sys.workspace();
    let h = 1.0 / n as f64;
    let x = start();
    let f = sys.derivative(&mut ws, 0.0, &x, &[]).unwrap();
    let mut at = Point {
        t: 0.0,
        x,
        f,
        mode: vec![],
    };
    let mut stepper: Box<dyn Stepper<PointMass, 1>> = match method {
        "dopri5" => Box::new(DormandPrince::new(Tolerances {
            rtol: 1e-6,
            atol: 1e-9,
            atol_rate: 1e-9,
        })),
        "rk4" => Box::new(Rk4 { step: h }),
        _ => Box::new(Sdirk4::new(Tolerances {
            rtol: 1e-12,
            atol: 1e-14,
            atol_rate: 1e-14,
        })),
    };
    for _ in 0..n {
        // A Jacobian at every step's start.
        stepper.refresh();
        let s = match stepper.step(&sys, &mut ws, &at, h).unwrap() {
            Attempt::Done(s) => s,
            Attempt::NewtonFailed => panic!("Newton failed"),
        };
        at.x = s.x1;
        at.f = s.f1;
        at.t += h;
    }
    let x = at.x;
    // Exact: (cos 2πt, −2π sin 2πt) = (1, 0) at t = 1; the rate's error
    // carries the phase error, which the amplitude alone would hide.
    (x.q[0] - 1.0)
        .abs()
        .max(x.qd[0].abs() / (2.0 * std::f64::consts::PI))
}

#[test]
fn integrators_converge_with_their_order() {
    for (method, order) in [("dopri5", 5.0), ("rk4", 4.0), ("sdirk4", 4.0)] {
        let e1 = fixed_step_error(50, method);
        let e2 = fixed_step_error(100, method);
        let observed = (e1 / e2).log2();
        assert!(
            (observed - order).abs() < 0.35,
            "{method}: errors {e1:e}, {e2:e}, observed order {observed:.2}"
        );
    }
}

#[test]
fn dense_output_is_accurate_inside_the_step() {
    // Dormand–Prince's continuous extension is of order 4: its error at a
    // midpoint falls ~ h⁵ locally.
    let sys = oscillator();
    let mut ws = sys.workspace();
    let x = start();
    let f = sys.derivative(&mut ws, 0.0, &x, &[]).unwrap();
    let at = Point {
        t: 0.0,
        x,
        f,
        mode: vec![],
    };
    let mut errs = Vec::new();
    for h in [0.02, 0.01] {
        let Attempt::Done(s) = Stepper::<PointMass, 1>::step(
            &mut DormandPrince::new(Tolerances {
                rtol: 1e-6,
                atol: 1e-9,
                atol_rate: 1e-9,
            }),
            &sys,
            &mut ws,
            &at,
            h,
        )
        .unwrap() else {
            unreachable!("an explicit step always completes")
        };
        let mid = s.dense.at(0.5);
        errs.push((mid.q[0] - (2.0 * std::f64::consts::PI * h / 2.0).cos()).abs());
        let end = s.dense.at(1.0);
        assert!((end.q[0] - s.x1.q[0]).abs() < 1e-15);
    }
    let order = (errs[0] / errs[1]).log2();
    assert!(order > 4.5, "local dense error order {order}");
}

fn outputs(t_end: f64, rate: f64) -> Vec<f64> {
    let n = (t_end * rate).round() as usize;
    (0..=n).map(|k| k as f64 / rate).collect()
}

#[test]
fn adaptive_integrators_meet_their_tolerance_and_output_exactly() {
    for integrator in [
        Integrator::DormandPrince {
            rtol: 1e-9,
            atol: 1e-12,
            atol_rate: None,
        },
        Integrator::Sdirk4 {
            rtol: 1e-8,
            atol: 1e-11,
            atol_rate: None,
        },
        Integrator::Rk4 { step: 1e-3 },
    ] {
        let sys = oscillator();
        let mut ws = sys.workspace();
        let times = outputs(2.0, 100.0);
        let mut seen = Vec::new();
        let mut worst: f64 = 0.0;
        let mut obs = |t: f64, x: &State<1>, _: &[bool], _: &mut Workspace<1>| {
            seen.push(t);
            worst = worst.max((x.q[0] - (2.0 * std::f64::consts::PI * t).cos()).abs());
            Ok(())
        };
        let run = integrate(
            &sys,
            &mut ws,
            0.0,
            start(),
            2.0,
            &times,
            integrator,
            &mut obs,
        )
        .unwrap();
        assert_eq!(
            seen, times,
            "{integrator:?}: outputs exactly at the requested times"
        );
        assert!(worst < 2e-6, "{integrator:?}: max error {worst:e}");
        assert!(run.statistics.steps > 0 && run.statistics.rhs_evaluations > run.statistics.steps);
    }
}

fn drop_onto_tyre(integrator: Integrator) -> (Run, Vec<(f64, f64)>) {
    // A 500 kg mass released 5 cm above touching a tyre (R_0 = 0.5).
    let tyre = Wheel {
        channel: "F".into(),
        marker: 0,
        side: Side::Left,
        x: 0.0,
        tyre: TyreLaw {
            k: 2.0e5,
            c: 2.0e3,
            r0: 0.5,
        },
    };
    let sys = System::<PointMass, 1>::new(
        PointMassParams {
            model: None,
            m: 500.0,
            g: 9.81,
        },
        vec![tyre],
        vec![],
        Road::flat(1),
    )
    .unwrap();
    let mut ws = sys.workspace();
    let x0 = State {
        q: SVector::<f64, 1>::new(0.55),
        qd: SVector::zeros(),
    };
    let mut forces = Vec::new();
    let mut obs = |t: f64, x: &State<1>, mode: &[bool], ws: &mut Workspace<1>| {
        sys.generalized_forces(ws, t, x, mode)?;
        forces.push((t, ws.evaluations[0].value));
        Ok(())
    };
    let run = integrate(
        &sys,
        &mut ws,
        0.0,
        x0,
        6.0,
        &outputs(6.0, 1000.0),
        integrator,
        &mut obs,
    )
    .unwrap();
    (run, forces)
}

#[test]
fn events_are_located_exactly() {
    let (run, forces) = drop_onto_tyre(Integrator::DormandPrince {
        rtol: 1e-9,
        atol: 1e-12,
        atol_rate: None,
    });
    // Free fall to touch-down: ½·g·t² = 0.05 m.
    let touch = (2.0f64 * 0.05 / 9.81).sqrt();
    let first = &run.events[0];
    assert_eq!(
        (first.element.as_str(), first.what.as_str()),
        ("F", "touch-down")
    );
    assert!(
        (first.t - touch).abs() < 1e-9,
        "touch-down at {}, expected {touch}",
        first.t
    );
    // The tyre never pulls: every output force ≥ 0; it bounces (lifts off
    // and lands again) and comes to rest carrying the weight.
    assert!(forces.iter().all(|&(_, f)| f >= 0.0));
    assert!(run
        .events
        .iter()
        .any(|e| e.what == "lift-off" || e.what == "force clamp on"));
    let last = forces.last().unwrap().1;
    assert!((last - 500.0 * 9.81).abs() < 1.0, "static load {last}");
    // Same events with the implicit integrator.
    let (run2, _) = drop_onto_tyre(Integrator::Sdirk4 {
        rtol: 1e-9,
        atol: 1e-12,
        atol_rate: None,
    });
    assert_eq!(run2.events.len(), run.events.len());
    for (a, b) in run.events.iter().zip(&run2.events) {
        assert_eq!(a.what, b.what);
        assert!((a.t - b.t).abs() < 1e-6, "{a:?} vs {b:?}");
    }
}

/// A point mass at rest on a spring, pushed by a prescribed force
/// F = t² (N), nothing at the start: a stretch at rest is not skipped over
/// when a force reads the time itself (the driver would otherwise take
/// the whole run, road level and start at rest, as one step).
#[test]
fn a_prescribed_force_moves_a_machine_at_rest() {
    let spring = oscillator().elements[0].clone();
    let push: Element<1> = Arc::new(ExternalForce {
        channel: "P".into(),
        marker: 0,
        force: Arc::new(|t| Vector3::new(0.0, t * t, 0.0)),
    });
    let params = PointMassParams {
        model: None,
        m: 1.0,
        g: 0.0,
    };
    let sys =
        System::<PointMass, 1>::new(params, vec![], vec![spring, push], Road::default()).unwrap();
    let mut ws = sys.workspace();
    let mut moved: f64 = 0.0;
    let mut obs = |_: f64, x: &State<1>, _: &[bool], _: &mut Workspace<1>| {
        moved = moved.max(x.q[0].abs());
        Ok(())
    };
    let times: Vec<f64> = (0..=100).map(|k| k as f64 * 0.01).collect();
    integrate(
        &sys,
        &mut ws,
        0.0,
        State::zeros(),
        1.0,
        &times,
        Integrator::default(),
        &mut obs,
    )
    .unwrap();
    // x = t²/ω² − 2·(1 − cos ωt)/ω⁴ with ω = 2π: 1/(4π²) ≈ 0.025 m at 1 s.
    assert!(moved > 0.02, "moved {moved} m");
}

#[test]
fn divergence_stops_with_time_and_state() {
    // A force that grows without bound as t → 1 s.
    let push: Element<1> = Arc::new(ExternalForce {
        channel: "P".into(),
        marker: 0,
        force: Arc::new(|t| Vector3::new(0.0, 1.0 / (1.0 - t).powi(3), 0.0)),
    });
    let sys = System::<PointMass, 1>::new(
        PointMassParams {
            model: None,
            m: 1.0,
            g: 0.0,
        },
        vec![],
        vec![push],
        Road::default(),
    )
    .unwrap();
    let mut ws = sys.workspace();
    let mut obs = |_: f64, _: &State<1>, _: &[bool], _: &mut Workspace<1>| Ok(());
    let e = integrate(
        &sys,
        &mut ws,
        0.0,
        State::zeros(),
        2.0,
        &Vec::new(),
        Integrator::default(),
        &mut obs,
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(
        text.starts_with("at t = 0.99") || text.starts_with("at t = 1"),
        "{text}"
    );
    assert!(text.contains("q = ["), "{text}");
}

#[test]
fn a_singular_mass_matrix_stops_with_time_and_state() {
    use tests::test_models::{Crank, CrankParams};
    let sys = System::<Crank, 1>::new(
        CrankParams {
            model: None,
            m: 1.0,
            l: 1.0,
        },
        vec![],
        vec![],
        Road::default(),
    )
    .unwrap();
    let mut ws = sys.workspace();
    // Exactly at the singular configuration.
    let x = State {
        q: SVector::<f64, 1>::new(std::f64::consts::FRAC_PI_2),
        qd: SVector::zeros(),
    };
    let e = sys.derivative(&mut ws, 0.5, &x, &[]).unwrap_err();
    let text = e.to_string();
    assert!(
        matches!(e, DynamicsError::MassMatrixNotPositiveDefinite { .. })
            || text.contains("not finite"),
        "{text}"
    );
    assert!(
        text.starts_with("at t = 0.5 s") && text.contains("q = [1.570796e0]"),
        "{text}"
    );
}

#[test]
fn settings_keep_their_json_form_and_select_their_stepper() {
    let cases = [
        (
            r#"{"method":"dormand_prince","rtol":1e-6,"atol":1e-8}"#,
            Integrator::default(),
            5.0,
            true,
        ),
        (
            r#"{"method":"rk4","step":0.0002}"#,
            Integrator::Rk4 { step: 2e-4 },
            4.0,
            false,
        ),
        (
            r#"{"method":"sdirk4","rtol":1e-6,"atol":1e-8}"#,
            Integrator::Sdirk4 {
                rtol: 1e-6,
                atol: 1e-8,
                atol_rate: None,
            },
            4.0,
            true,
        ),
        (
            r#"{"method":"dormand_prince","rtol":0.0001,"atol":1e-6,"atol_rate":0.00003}"#,
            Integrator::DormandPrince {
                rtol: 1e-4,
                atol: 1e-6,
                atol_rate: Some(3e-5),
            },
            5.0,
            true,
        ),
    ];
    for (json, integrator, order, adapts) in cases {
        assert_eq!(
            serde_json::from_str::<Integrator>(json).unwrap(),
            integrator
        );
        assert_eq!(serde_json::to_string(&integrator).unwrap(), json);
        let stepper = integrator.stepper::<PointMass, 1>();
        assert_eq!(
            (stepper.order(), stepper.adapts()),
            (order, adapts),
            "{json}"
        );
    }
    let unknown = r#"{"method":"rk4","step":0.001,"rtol":1e-6}"#;
    assert!(serde_json::from_str::<Integrator>(unknown).is_err());
}

#[test]
fn tolerances_no_step_can_meet_are_refused_up_front() {
    // rtol 1e-14 used to end in "step size fell to 0" after the run began.
    for tol in [1e-14, 1e-20] {
        for i in [
            Integrator::DormandPrince {
                rtol: tol,
                atol: 1e-9,
                atol_rate: None,
            },
            Integrator::Sdirk4 {
                rtol: tol,
                atol: 1e-9,
                atol_rate: None,
            },
        ] {
            let e = i.check().unwrap_err();
            assert!(e.contains("below 1e-13"), "{e}");
        }
    }
    assert!(Integrator::DormandPrince {
        rtol: 1e-13,
        atol: 1e-9,
        atol_rate: None
    }
    .check()
    .is_ok());
}

#[test]
fn the_rates_tolerance_is_their_own_or_the_coordinates_and_refused_when_not_positive() {
    let own = Integrator::Sdirk4 {
        rtol: 1e-6,
        atol: 1e-8,
        atol_rate: Some(2e-7),
    };
    let (r, a, ar) = (1e-6, 1e-8, 2e-7);
    assert_eq!(
        own.tolerances(),
        Some(Tolerances {
            rtol: r,
            atol: a,
            atol_rate: ar
        })
    );
    let default = Integrator::default().tolerances().unwrap();
    assert_eq!(default.atol_rate, RATE_ATOL_PER_ATOL * default.atol);
    assert_eq!(Integrator::Rk4 { step: 1e-3 }.tolerances(), None);
    // What a run's record states: the rates' tolerance written out.
    assert_eq!(
        Integrator::default().resolved(),
        Integrator::DormandPrince {
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            atol_rate: Some(RATE_ATOL_PER_ATOL * DEFAULT_ATOL),
        }
    );
    assert_eq!(own.resolved(), own);
    let rk4 = Integrator::Rk4 { step: 1e-3 };
    assert_eq!(rk4.resolved(), rk4);
    for bad in [0.0, -1e-6, f64::NAN, f64::INFINITY] {
        let e = Integrator::DormandPrince {
            rtol: 1e-6,
            atol: 1e-8,
            atol_rate: Some(bad),
        }
        .check()
        .unwrap_err();
        assert!(e.starts_with("`atol_rate` must be > 0"), "{e}");
    }
    // Below the rounding of any state: refused by name, with the floor.
    let at = |atol, atol_rate| Integrator::DormandPrince {
        rtol: 1e-6,
        atol,
        atol_rate: Some(atol_rate),
    };
    for (i, name) in [(at(1e-8, 1e-25), "atol_rate"), (at(1e-320, 1e-8), "atol")] {
        let e = i.check().unwrap_err();
        assert!(e.starts_with(&format!("`{name}`")), "{e}");
        assert!(e.contains("below 1e-16"), "{e}");
    }
    assert!(at(MIN_ATOL, MIN_ATOL).check().is_ok());
}

#[test]
fn the_error_norm_weighs_coordinates_by_atol_and_rates_by_atol_rate() {
    // By hand, N = 2: one coordinate's error of 3e-6 at q = 0.5 against
    // atol 1e-6 + rtol 1e-5 · 0.5 = 6e-6 is 0.5; one rate's of 4e-4 at
    // q̇ = 2 against atol_rate 1e-4 + 1e-5 · 2 = 1.2e-4 is 10/3; the norm
    // is their root mean square over the 2N = 4 components.
    let tol = Tolerances {
        rtol: 1e-5,
        atol: 1e-6,
        atol_rate: 1e-4,
    };
    let x = State::<2> {
        q: SVector::from([0.5, 0.0]),
        qd: SVector::from([0.0, 2.0]),
    };
    let e = State::<2> {
        q: SVector::from([3e-6, 0.0]),
        qd: SVector::from([0.0, 4e-4]),
    };
    let by_hand = ((0.5f64.powi(2) + (10.0f64 / 3.0).powi(2)) / 4.0).sqrt();
    assert!((e.scaled_rms(&x, &x, &tol) - by_hand).abs() < 1e-14 * by_hand);
    // The larger of the two states' magnitudes scales each component.
    let x0 = State::<2>::zeros();
    assert!((e.scaled_rms(&x0, &x, &tol) - by_hand).abs() < 1e-14 * by_hand);
    // The same errors swapped between q and q̇ weigh differently.
    let swapped = State::<2> { q: e.qd, qd: e.q };
    let x_swapped = State::<2> { q: x.qd, qd: x.q };
    let by_hand_swapped =
        (((4e-4f64 / (1e-6 + 2e-5)).powi(2) + (3e-6f64 / (1e-4 + 5e-6)).powi(2)) / 4.0).sqrt();
    let got = swapped.scaled_rms(&x_swapped, &x_swapped, &tol);
    assert!(
        (got - by_hand_swapped).abs() < 1e-14 * by_hand_swapped,
        "{got}"
    );
}

#[test]
fn a_fixed_step_too_large_for_the_machine_is_named_as_such() {
    // RK4 with 1 s steps on the curb: the state runs away and a force law
    // flips at one instant; this used to be reported as chattering.
    use awp_runtime::simulate::{simulate, Settings, SimulationError, Start};
    let sys = tests::reference_system();
    let mut settings = Settings {
        start: Start::StaticEquilibrium,
        t_end: 5.0,
        output_rate_hz: 10.0,
        integrator: Integrator::Rk4 { step: 1.0 },
    };
    // From rest, refused before the run: the step against the modes at rest
    // (the 36 Hz axle mode, ζ = 0.18, allows 13 ms).
    let suggested = match simulate(&sys, &settings) {
        Err(SimulationError::Settings(text)) => {
            assert!(
                text.contains(
                    "RK4's `step` 1e0 s is unstable for the machine's mode at rest of 35.98"
                ),
                "{text}"
            );
            assert!(
                text.contains("a step of at most 1.305e-2 s keeps every mode at rest stable"),
                "{text}"
            );
            let at_most = text.split("at most ").nth(1).unwrap();
            at_most.split(' ').next().unwrap().parse::<f64>().unwrap()
        }
        other => panic!("{:?}", other.map(|s| s.statistics)),
    };
    // The step suggested, as printed, is accepted and runs; a hair more
    // than the longest stable one is not.
    let at = |step: f64| Settings {
        integrator: Integrator::Rk4 { step },
        t_end: 0.5,
        ..settings.clone()
    };
    assert!(simulate(&sys, &at(suggested)).is_ok());
    assert!(matches!(
        simulate(&sys, &at(1.306e-2)),
        Err(SimulationError::Settings(_))
    ));
    // From a state the modes are not looked for: the run finds it out.
    let eq = awp_runtime::equilibrium::static_equilibrium(&sys, 0.0, nalgebra::SVector::zeros())
        .unwrap();
    settings.start = Start::State(awp_runtime::State {
        q: eq.q,
        qd: nalgebra::SVector::zeros(),
    });
    match simulate(&sys, &settings) {
        // Whether a law flips at one instant first or the state overflows
        // first depends on rounding; either is named as the step's fault.
        Err(SimulationError::Dynamics(
            e @ (DynamicsError::FixedStepTooLarge { .. } | DynamicsError::FixedStepDiverged { .. }),
        )) => {
            let text = e.to_string();
            assert!(
                text.contains("the fixed step of 1e0 s does not resolve the motion"),
                "{text}"
            );
            assert!(
                text.contains("use a smaller `step` or an adaptive integrator"),
                "{text}"
            );
        }
        other => panic!("{:?}", other.map(|s| s.statistics)),
    }
}

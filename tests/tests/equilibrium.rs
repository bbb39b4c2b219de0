//! The static equilibrium is the stable rest a machine lowered gently onto
//! its road settles into, on any ground the wheels can reach; a state that
//! is not a stable rest is refused.

use std::path::Path;
use std::sync::Arc;

use awp_runtime::equilibrium::{static_equilibrium, Equilibrium, EquilibriumError};
use awp_runtime::linear::{linearize, modes};
use awp_runtime::road::{ProfileSpec, Road};
use awp_runtime::System;
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};
use nalgebra::SVector;
use tests::test_models::{Pendulum, PendulumParams};

/// The reference machine with its left and right road profiles as written
/// in a scenario file, standing still at t = 0.
fn on_road(left: serde_json::Value, right: serde_json::Value) -> System<MediumAwp, 5> {
    let p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    let sys = System::for_machine(p).unwrap();
    let profile = |v: serde_json::Value| {
        let spec: ProfileSpec = serde_json::from_value(v).unwrap();
        Arc::new(spec.load(Path::new(".")).unwrap())
    };
    let stations = sys.wheels.iter().map(|w| (w.side, w.x));
    let road = Road::driven(stations, profile(left), profile(right), 1.0);
    sys.with_road(road).unwrap()
}

fn rest(sys: &System<MediumAwp, 5>) -> Equilibrium<5> {
    static_equilibrium(sys, 0.0, SVector::zeros()).unwrap()
}

fn flat() -> serde_json::Value {
    serde_json::json!({"type": "flat"})
}

/// Tyre forces at the equilibrium, by wheel.
fn tyre_forces(sys: &System<MediumAwp, 5>, eq: &Equilibrium<5>) -> Vec<f64> {
    let mut ws = sys.workspace();
    let x = awp_runtime::State {
        q: eq.q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(&mut ws, 0.0, &x, true);
    sys.generalized_forces(&mut ws, 0.0, &x, &mode).unwrap();
    ws.evaluations[..sys.wheels.len()]
        .iter()
        .map(|e| e.value)
        .collect()
}

#[test]
fn on_ground_1_mm_lower_the_machine_rests_1_mm_lower() {
    // Newton from q = 0 straight on this road used to end balanced on one
    // tyre at y = +0.90 m, phi = -1.0 rad.
    let level = rest(&on_road(flat(), flat()));
    let step = serde_json::json!({"type": "step", "H": -0.001, "xi_0": -5.0});
    let lower = rest(&on_road(step.clone(), step));
    let expected = level.q - SVector::<f64, 5>::new(0.001, 0.0, 0.0, 0.0, 0.0);
    assert!(
        (lower.q - expected).abs().max() < 1e-7,
        "{:?} vs {:?}",
        lower.q,
        expected
    );
    assert!(lower.off_ground.is_empty());
}

#[test]
fn on_a_plateau_far_up_or_a_road_lower_on_one_side_the_rest_is_the_level_one_moved() {
    // Raised evenly, the machine rises by as much (a 1000 m plateau used
    // to take 200 000 continuation steps of 5 mm; now a few dozen).
    let level = rest(&on_road(flat(), flat()));
    let up = |h: f64| serde_json::json!({"type": "step", "H": h, "xi_0": -5.0});
    let plateau = rest(&on_road(up(1000.0), up(1000.0)));
    let shift = SVector::<f64, 5>::new(1000.0, 0.0, 0.0, 0.0, 0.0);
    assert!(
        (plateau.q - level.q - shift).abs().max() < 1e-7,
        "{:?}",
        plateau.q
    );
    // The iterations count every solve of the continuation (the last one
    // alone, already converged, took none).
    assert!(
        plateau.iterations > level.iterations,
        "{}",
        plateau.iterations
    );
    // Both sides up, one more: as both 0.3 m down, one more, plus 0.6 m.
    let high = rest(&on_road(up(0.3), up(0.35)));
    let low = rest(&on_road(up(-0.3), up(-0.25)));
    let lift = SVector::<f64, 5>::new(0.6, 0.0, 0.0, 0.0, 0.0);
    assert!(
        (high.q - low.q - lift).abs().max() < 1e-7,
        "{:?} vs {:?}",
        high.q,
        low.q
    );
    assert!(high.off_ground.is_empty() && low.off_ground.is_empty());
    assert!(
        high.q[1].abs() < 0.05 && high.q[2].abs() < 0.05,
        "{:?}",
        high.q
    );
}

#[test]
fn with_smaller_tyres_than_the_design_pose_assumes_the_machine_is_lowered_onto_them() {
    // R_0 = 0.1 m instead of 0.5: at q = 0 every wheel is 0.4 m up, and
    // Newton there had no contact to stand on ("no static equilibrium").
    let level = rest(&on_road(flat(), flat()));
    let mut p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    p.tyre.R_0 = 0.1;
    let small = rest(&System::for_machine(p).unwrap());
    let drop = SVector::<f64, 5>::new(0.4, 0.0, 0.0, 0.0, 0.0);
    assert!(
        (small.q - (level.q - drop)).abs().max() < 1e-7,
        "{:?}",
        small.q
    );
    assert!(small.off_ground.is_empty());
}

#[test]
fn on_iso_8608_roads_the_machine_rests_on_every_wheel() {
    let level = rest(&on_road(flat(), flat()));
    for class in ["A", "B", "C"] {
        for (left, right) in [(1, 3), (3, 1)] {
            let road = |seed: u64| serde_json::json!({"type": "iso8608", "class": class, "seed": seed, "length": 50.0});
            let sys = on_road(road(left), road(right));
            let eq = rest(&sys);
            let what = format!("class {class}, seeds {left}/{right}: q = {:?}", eq.q);
            assert!(eq.off_ground.is_empty(), "{what}");
            assert!((eq.q[0] - level.q[0]).abs() < 0.05, "{what}");
            assert!(eq.q[1].abs() < 0.05 && eq.q[2].abs() < 0.05, "{what}");
            assert!(tyre_forces(&sys, &eq).iter().all(|&f| f > 0.0), "{what}");
        }
    }
}

#[test]
fn a_wheel_over_a_deep_hole_is_named_as_off_the_ground() {
    // A 30 cm pothole under the front left wheel (front axle at x = 1.25 m).
    let hole = serde_json::json!({"type": "pothole", "D": 0.3, "L": 0.6, "xi_0": 0.95});
    let sys = on_road(hole, flat());
    let eq = rest(&sys);
    assert!(!eq.off_ground.is_empty());
    for (w, f) in tyre_forces(&sys, &eq).iter().enumerate() {
        assert_eq!(
            eq.off_ground.contains(&w),
            *f == 0.0,
            "wheel {w}: force {f}, off the ground {:?}",
            eq.off_ground
        );
    }
    // And it is a rest: no unstable direction.
    let lin = linearize(&sys, 0.0, &eq.q).unwrap();
    assert!(modes(&lin).unwrap().undamped.iter().all(|m| !m.unstable));
}

#[test]
fn an_unstable_equilibrium_is_refused_and_its_modes_say_so() {
    let p = PendulumParams {
        model: None,
        m: 2.0,
        l: 1.0,
        J: 0.0,
        g: 9.81,
    };
    let sys = System::<Pendulum, 1>::new(p, vec![], vec![], Road::default()).unwrap();
    // Hanging: stable.
    let down = static_equilibrium(&sys, 0.0, SVector::<f64, 1>::new(0.1)).unwrap();
    assert!(down.q[0].abs() < 1e-9);
    // Upright: an equilibrium, but no rest.
    let up = SVector::<f64, 1>::new(std::f64::consts::PI);
    match static_equilibrium(&sys, 0.0, up) {
        Err(e @ EquilibriumError::Unstable { omega_squared, .. }) => {
            // ω² = −g/l.
            assert!((omega_squared + 9.81).abs() < 1e-5, "{e}");
            assert!(e.to_string().contains("unstable"), "{e}");
        }
        other => panic!("{other:?}"),
    }
    let lin = linearize(&sys, 0.0, &up).unwrap();
    let m = &modes(&lin).unwrap().undamped[0];
    assert!(m.unstable && !m.zero_stiffness, "{m:?}");
}

#[test]
fn a_stiffness_beyond_double_precision_is_refused_not_taken_for_rest() {
    // k_t 1e18 N/m: the rounding floor (eps · k · 1 m) was the whole
    // weight, and a residual of the weight was accepted as converged;
    // 1e30 floated the machine with every tyre unloaded; 1e308 hung in
    // the SVD of an infinite Jacobian.
    for k_t in [1e16, 1e18, 1e30, 1e308] {
        let mut p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
        p.tyre.k_t = k_t;
        let sys = System::<MediumAwp, 5>::for_machine(p).unwrap();
        match static_equilibrium(&sys, 0.0, SVector::zeros()) {
            Err(e @ EquilibriumError::TooStiff { .. }) => {
                assert!(e.to_string().contains("is so stiff that"), "{e}")
            }
            other => panic!("k_t {k_t}: {other:?}"),
        }
    }
}

#[test]
fn tyres_too_soft_to_carry_the_machine_are_named_not_called_unstable() {
    // Each tyre carries about 21.8 kN: at k_t 3e4 N/m it would deflect by
    // 0.73 m (less the cylinders' share), more than R0 = 0.5 m; at 1 N/m
    // the machine "rested" 21 km down and was then called unstable.
    for k_t in [1.0, 3e4] {
        let mut p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
        p.tyre.k_t = k_t;
        let sys = System::<MediumAwp, 5>::for_machine(p).unwrap();
        match static_equilibrium(&sys, 0.0, SVector::zeros()) {
            Err(e @ EquilibriumError::Bottomed { .. }) => {
                let text = e.to_string();
                assert!(
                    text.contains("more than its unloaded radius R0 = 0.5 m"),
                    "{text}"
                );
            }
            other => panic!("k_t {k_t}: {other:?}"),
        }
    }
}

#[test]
fn very_stiff_but_valid_laws_still_have_an_equilibrium() {
    // k_t 1e11 N/m used to be refused: its residual of rounding (eps · k ·
    // 1 m ≈ 2e-5 N) is above a tolerance scaled by the weight alone.
    for (k_t, beta) in [(1e11, None), (1e13, None), (6e5, Some(1e15))] {
        let mut p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
        p.tyre.k_t = k_t;
        if let Some(b) = beta {
            p.front_cylinders.beta = b;
        }
        let sys = System::<MediumAwp, 5>::for_machine(p).unwrap();
        let eq = static_equilibrium(&sys, 0.0, SVector::zeros())
            .unwrap_or_else(|e| panic!("k_t {k_t}, beta {beta:?}: {e}"));
        assert!(eq.off_ground.is_empty());
        assert!(tyre_forces(&sys, &eq).iter().all(|&f| f > 0.0));
    }
}

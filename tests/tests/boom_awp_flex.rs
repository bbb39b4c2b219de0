//! `boom_awp_flex`: the bending springs give the boom on a fixed
//! turntable its target frequencies (checked by finite differences of the
//! equations, not by the generated Jacobian the machine file uses), and a
//! stiff boom is `boom_awp`'s rigid one.

use std::f64::consts::TAU;
use std::path::Path;

use awp_cli::scenario::{input_from_json, load_scenario, scenario_from_json, Input, Scenario};
use awp_runtime::results::Summary;
use models::boom_awp_flex::{bending_spring, BoomAwpFlex, BoomAwpFlexParams};
use nalgebra::SVector;
use serde_json::json;

/// Finite-difference step on a bending angle (rad).
const STEP: f64 = 1e-5;
/// The frequencies from the finite-difference stiffness, relative.
const SAME_FREQUENCY: f64 = 1e-6;
/// A boom at 40 Hz against the rigid one: every channel's extremes within
/// this fraction of its range (the rigid limit is approached as 1/f²).
const RIGID_LIMIT: f64 = 1e-2;

fn models_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../models"))
}

/// The flexible machine in a pose of `boom_awp/poses`, as the command
/// line reads a list of bases.
fn flex_in(pose: &str) -> BoomAwpFlexParams {
    let dir = models_dir().join("boom_awp_flex");
    let value = json!({
        "extends": ["boom_awp_flex.json", format!("../boom_awp/poses/{pose}.json")],
        "model": "boom_awp_flex",
    });
    let Input::Parameters { mut parameters, .. } =
        input_from_json(value, &dir.join("(test).json")).unwrap()
    else {
        panic!("not parameters");
    };
    parameters.as_object_mut().unwrap().remove("model");
    serde_json::from_value(parameters).unwrap()
}

/// ∂h_j/∂q_j at q = 0 by central differences, the other coordinates held.
fn gravity_stiffness(p: &BoomAwpFlexParams, j: usize) -> f64 {
    let (mut up, mut down) = (SVector::<f64, 7>::zeros(), SVector::<f64, 7>::zeros());
    up[j] = STEP;
    down[j] = -STEP;
    let qd = SVector::zeros();
    (BoomAwpFlex::bias(p, &up, &qd)[j] - BoomAwpFlex::bias(p, &down, &qd)[j]) / (2.0 * STEP)
}

#[test]
fn the_bending_springs_give_the_target_frequencies_on_a_fixed_turntable() {
    for pose in ["stowed", "front", "side", "rear", "front_empty"] {
        let p = flex_in(pose);
        let f = &p.boom_flex;
        for (j, target, zeta) in [
            (BoomAwpFlex::BEND_V, f.f_vertical, f.zeta_vertical),
            (BoomAwpFlex::BEND_L, f.f_lateral, f.zeta_lateral),
        ] {
            let spring = bending_spring(&p, "M", j, target, zeta).unwrap();
            let inertia = BoomAwpFlex::mass_matrix(&p, &SVector::zeros())[(j, j)];
            let stiffness = spring.stiffness + gravity_stiffness(&p, j);
            let got = (stiffness / inertia).sqrt() / TAU;
            assert!(
                (got - target).abs() <= SAME_FREQUENCY * target,
                "{pose} {j}: {got} Hz, not {target}"
            );
            let ratio = spring.damping / (2.0 * (stiffness * inertia).sqrt());
            assert!(
                (ratio - zeta).abs() <= SAME_FREQUENCY,
                "{pose} {j}: ζ {ratio}"
            );
        }
        // Gravity softens a raised boom's bending (both ways: turned about
        // a tilted axis the boom's weight comes down), stiffens a lowered one.
        for j in [BoomAwpFlex::BEND_V, BoomAwpFlex::BEND_L] {
            let soft = gravity_stiffness(&p, j);
            if p.pose.luff > 0.0 {
                assert!(soft < 0.0, "{pose} {j}: {soft}");
            }
        }
    }
}

#[test]
fn the_boom_rests_in_its_pose_and_absurd_frequencies_are_refused() {
    // Preloaded: at rest the bending is what the machine's own sag gives
    // (well under a milliradian), not the boom's weight on its spring
    // (0.0155 rad over the front without the preload).
    let dir = models_dir().join("boom_awp_flex");
    let input = input_from_json(
        json!({"extends": ["boom_awp_flex.json", "../boom_awp/poses/front.json"], "model": "boom_awp_flex"}),
        &dir.join("(test).json"),
    )
    .unwrap();
    let runner = awp_cli::runner::find("boom_awp_flex").unwrap();
    let rest = serde_json::to_value(runner.equilibrium(&input).unwrap()).unwrap();
    for j in ["bend_v", "bend_l"] {
        let bend = rest["q"][j].as_f64().unwrap();
        assert!(bend.abs() < 1e-3, "{j}: {bend} rad at rest");
    }
    let p = flex_in("front");
    let e = bending_spring(&p, "M", BoomAwpFlex::BEND_V, 60.0, 0.0).unwrap_err();
    assert!(e.contains("must be at most 50 Hz, got 60"), "{e}");
    // Stowed, the platform hangs below the boom's axis: its weight alone
    // stiffens the vertical bending, so a lower target cannot be had.
    let stowed = flex_in("stowed");
    assert!(gravity_stiffness(&stowed, BoomAwpFlex::BEND_V) > 0.0);
    let e = bending_spring(&stowed, "M", BoomAwpFlex::BEND_V, 1e-3, 0.0).unwrap_err();
    assert!(
        e.contains("below the") && e.contains("Hz the boom's weight alone gives"),
        "{e}"
    );
}

fn summary(s: &Scenario) -> Summary {
    awp_cli::runner::find(&s.file.model)
        .unwrap()
        .simulate(
            s,
            &mut awp_runtime::results::Discard,
            &mut |_| {},
            awp_runtime::simulate::RowThread::Auto,
        )
        .unwrap()
        .summary
        .run
}

/// The worst difference between the extremes of `a` and `b` over `a`'s
/// channels, as a fraction of each channel's range in `a`, and how many
/// were compared.
fn worst_difference(a: &Summary, b: &Summary) -> (f64, usize) {
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for (name, r) in &a.channels {
        let range = r.max - r.min;
        if range.is_nan()
            || range <= 0.0
            || name.starts_with("stability")
            || name.starts_with("cop")
        {
            continue;
        }
        let s = &b.channels[name];
        worst = worst.max((s.max - r.max).abs().max((s.min - r.min).abs()) / range);
        compared += 1;
    }
    (worst, compared)
}

#[test]
fn a_stiff_boom_is_the_rigid_boom_of_boom_awp() {
    let rigid = summary(&load_scenario(&models_dir().join("boom_awp/curb_front.json")).unwrap());
    let flex_path = models_dir().join("boom_awp_flex/curb_front.json");
    let at = |f: f64| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&flex_path).unwrap()).unwrap();
        v["parameters"]["boom_flex"] = json!({
            "f_vertical": f, "f_lateral": f, "zeta_vertical": 0.05, "zeta_lateral": 0.05
        });
        worst_difference(
            &rigid,
            &summary(&scenario_from_json(v, &flex_path).unwrap()),
        )
    };
    let ((stiff, compared), (softer, _)) = (at(40.0), at(20.0));
    assert!(compared >= 20, "{compared}");
    assert!(stiff <= RIGID_LIMIT, "{stiff} of range at 40 Hz");
    // Approached as 1/f²: a quarter of the difference at twice the frequency.
    assert!(stiff < softer / 3.0, "{stiff} at 40 Hz, {softer} at 20 Hz");
}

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
const RIGID_LIMIT: f64 = 5e-3;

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
            let spring = bending_spring(&p, "M", j, target, zeta);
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
        // Gravity softens a raised boom's vertical bending, not the lateral.
        let soft = gravity_stiffness(&p, BoomAwpFlex::BEND_V);
        if p.pose.luff > 0.0 {
            assert!(soft < 0.0, "{pose}: {soft}");
        }
        assert!(gravity_stiffness(&p, BoomAwpFlex::BEND_L).abs() < 1e-3 * soft.abs().max(1.0));
    }
}

fn summary(s: &Scenario) -> Summary {
    awp_cli::runner::find(&s.file.model)
        .unwrap()
        .simulate(s, &mut awp_runtime::results::Discard, &mut |_| {})
        .unwrap()
        .summary
        .run
}

#[test]
fn a_stiff_boom_is_the_rigid_boom_of_boom_awp() {
    let rigid = summary(&load_scenario(&models_dir().join("boom_awp/curb_front.json")).unwrap());
    let flex_path = models_dir().join("boom_awp_flex/curb_front.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&flex_path).unwrap()).unwrap();
    v["parameters"]["boom_flex"] = json!({
        "f_vertical": 40.0, "f_lateral": 40.0, "zeta_vertical": 0.05, "zeta_lateral": 0.05
    });
    let stiff = summary(&scenario_from_json(v, &flex_path).unwrap());
    let mut compared = 0;
    for (name, r) in &rigid.channels {
        let range = r.max - r.min;
        if range.is_nan()
            || range <= 0.0
            || name.starts_with("stability")
            || name.starts_with("cop")
        {
            continue;
        }
        let s = &stiff.channels[name];
        let worst = (s.max - r.max).abs().max((s.min - r.min).abs());
        assert!(
            worst <= RIGID_LIMIT * range,
            "{name}: {worst} of range {range}"
        );
        compared += 1;
    }
    assert!(compared >= 20, "{compared}");
}

//! A switch that happens and is undone inside one step: the driver's
//! probes of the dense output between a step's ends find it, on a textbook
//! case with a closed form and on the sweep's case where a brief lift-off
//! was once missed.

use std::sync::Arc;

use nalgebra::{SVector, Vector3};

use awp_runtime::elements::{Element, ExternalForce, TyreLaw};
use awp_runtime::integrate::*;
use awp_runtime::results::Discard;
use awp_runtime::road::{Road, Side};
use awp_runtime::simulate::{simulate_into_with, RowThread};
use awp_runtime::{State, System, Wheel};
use models::MediumAwp;
use tests::test_models::{PointMass, PointMassParams};

/// A 500 kg mass off the ground (no gravity) driven up by 5000 N while it
/// moves down at 1 m/s: y = 0.545 − t + 5·t² dips 5 mm into a tyre of
/// R_0 = 0.5 m between t = 0.068 and 0.132 s and leaves it again, the
/// tyre's branches frozen off, within a step of 0.3 s whose end is clear
/// of the ground. The probe at θ = 1/3 (t = 0.1 s) sees the dip; the
/// switch is located on the dense output (exact here: the motion is
/// quadratic) at the tyre law's first sign change, where k·d + c·ḋ = 0:
/// t² − 0.18·t + 0.007 = 0.
#[test]
fn a_dip_inside_one_step_is_found_and_located_on_the_dense_output() {
    let (k, c) = (2.0e5, 2.0e3);
    let tyre = Wheel {
        channel: "F".into(),
        marker: 0,
        side: Side::Left,
        x: 0.0,
        tyre: TyreLaw { k, c, r0: 0.5 },
    };
    let push: Element<1> = Arc::new(ExternalForce {
        channel: "P".into(),
        marker: 0,
        force: Arc::new(|_| Vector3::new(0.0, 5000.0, 0.0)),
    });
    let params = PointMassParams {
        model: None,
        m: 500.0,
        g: 0.0,
    };
    let sys = System::<PointMass, 1>::new(params, vec![tyre], vec![push], Road::flat(1)).unwrap();
    let mut ws = sys.workspace();
    let x = State {
        q: SVector::<f64, 1>::new(0.545),
        qd: SVector::<f64, 1>::new(-1.0),
    };
    let mode = sys.mode_at(&mut ws, 0.0, &x, false);
    assert!(
        mode.iter().all(|&m| !m),
        "off the ground at the start: {mode:?}"
    );
    let f = sys.derivative(&mut ws, 0.0, &x, &mode).unwrap();
    let at = Point {
        t: 0.0,
        x,
        f,
        mode: mode.clone(),
    };
    let h = 0.3;
    let mut dp = DormandPrince::new(Tolerances {
        rtol: 1e-6,
        atol: 1e-8,
        atol_rate: 1e-8,
    });
    let Attempt::Done(step) =
        Stepper::<PointMass, 1>::step(&mut dp, &sys, &mut ws, &at, h).unwrap()
    else {
        panic!("an explicit step has no Newton iteration to fail");
    };
    // Both ends are off the ground: only a probe inside sees the dip.
    sys.indicators(&mut ws, h, &step.x1);
    assert!(
        ws.indicators.iter().all(|&v| v < 0.0),
        "{:?}",
        ws.indicators
    );
    let switch =
        events::find(&sys, &mut ws, (0.0, h), &step, &mode, &[]).expect("the dip is found");
    let t = switch.theta * h;
    let clamp_on = (0.18 - (0.18f64 * 0.18 - 4.0 * 0.007).sqrt()) / 2.0;
    assert!(
        (t - clamp_on).abs() < 1e-9,
        "switch at {t} s, expected {clamp_on} s"
    );
}

/// `sweep_10k.json`'s case 3234 at the sweep's settings, no rows (as a
/// sweep runs it): its rear-left tyre leaves the road for 4 ms (2.4439 to
/// 2.4479 s at rtol 1e-9) inside a step of about 10 ms. Probes at a
/// step's stages (θ = 0.3 and 0.8) missed it, and put the case's least
/// stability margin 5.3e-3 of its scale off; the dense output's at 1/3
/// and 2/3 find it.
#[test]
fn a_lift_off_of_4_ms_inside_a_sweep_step_is_found() {
    let dir = std::env::temp_dir().join(format!("awp-probes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let models = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp");
    let mut params: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(models.join("medium_awp.json")).unwrap())
            .unwrap();
    params["tyre"]["k_t"] = 482112.29350175365.into();
    params["tyre"]["c_t"] = 1701.7287819412843.into();
    params["rear_stops"]["A_S"] = 0.06476698534732817.into();
    let mut scenario: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(models.join("curb.json")).unwrap()).unwrap();
    scenario["parameters"] = params;
    scenario["road"]["left"]["H"] = 0.07162107538490929.into();
    scenario["speed"] = 1.7448943773852759.into();
    let path = dir.join("case_3234.json");
    std::fs::write(&path, scenario.to_string()).unwrap();
    let s = awp_cli::scenario::load_scenario(&path).unwrap();
    let sys = awp_cli::machine::scenario_system::<MediumAwp, 5>(&s).unwrap();
    let sweep = Integrator::DormandPrince {
        rtol: 1e-4,
        atol: 1e-6,
        atol_rate: Some(3e-5),
    };
    let settings = tests::reference_settings(sweep);
    let sim = simulate_into_with(&sys, &settings, Discard, &mut |_| {}, RowThread::Auto).unwrap();
    let lift_off = sim
        .events
        .iter()
        .find(|e| e.element == "F_rl" && e.what == "lift-off")
        .unwrap_or_else(|| panic!("no rear-left lift-off: {:#?}", sim.events));
    assert!((lift_off.t - 2.4439).abs() < 1e-3, "{lift_off:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

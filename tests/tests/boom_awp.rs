//! `boom_awp`, the boom lift of parts: its equivalent configuration is the
//! reference machine (the same suspended mass, the same time series), and
//! its poses move the parts as rigid bodies about the slew axis.

use std::path::Path;

use awp_cli::scenario::{load_input, load_scenario, Input};
use awp_runtime::integrate::Integrator;
use awp_runtime::mass::in_ground_axes;
use awp_runtime::results::TimeSeries;
use models::boom_awp::{BoomAwp, BoomAwpParams};
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};
use nalgebra::{Matrix3, Rotation3, SVector, Vector3};

/// Mass properties computed two ways agree to this, relative.
const SAME: f64 = 1e-9;
/// The equivalent machine's time series against medium_awp's, per channel
/// of its range (the bound).
const SAME_SERIES: f64 = 1e-7;

fn models_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../models"))
}

/// A boom_awp parameter file, read as the command line reads it.
fn params(file: &str) -> BoomAwpParams {
    let Input::Parameters { mut parameters, .. } =
        load_input(&models_dir().join("boom_awp").join(file)).unwrap()
    else {
        panic!("{file} is not a parameter file");
    };
    parameters.as_object_mut().unwrap().remove("model");
    serde_json::from_value(parameters).unwrap()
}

/// A scenario's rows, integrated tightly enough that two equivalent
/// machines differ by their models' rounding, not by the step sequences
/// their rounding leads the adaptive integrator to (at the default rtol
/// that alone is up to a few 1e-7 of a channel's range next to a switch).
fn series(scenario: &str) -> TimeSeries {
    let mut s = load_scenario(&models_dir().join(scenario)).unwrap();
    s.file.integrator = Some(Integrator::DormandPrince {
        rtol: 1e-10,
        atol: 1e-12,
        atol_rate: None,
    });
    let mut rows = TimeSeries::new(Vec::new());
    awp_cli::runner::find(&s.file.model)
        .unwrap()
        .simulate(
            &s,
            &mut rows,
            &mut |_| {},
            awp_runtime::simulate::RowThread::Auto,
        )
        .unwrap();
    rows
}

#[test]
fn the_equivalent_parts_make_the_reference_suspended_mass() {
    let q = SVector::<f64, 5>::zeros();
    let parts = in_ground_axes::<BoomAwp, 5>(&params("equivalent.json"), &q);
    let medium: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    let lumped = in_ground_axes::<MediumAwp, 5>(&medium, &q);
    let (a, b) = (&parts.bodies[0].combined, &lumped.bodies[0].combined);
    assert!(
        (a.mass - b.mass).abs() <= SAME * b.mass,
        "{} vs {}",
        a.mass,
        b.mass
    );
    assert!((a.cog - b.cog).norm() <= SAME, "{} vs {}", a.cog, b.cog);
    assert!(
        (a.inertia - b.inertia).norm() <= SAME * b.inertia.norm(),
        "{} vs {}",
        a.inertia,
        b.inertia
    );
    // Six parts, none of them dominant enough to be the whole.
    assert_eq!(parts.bodies[0].parts.len(), 6);
    assert!(parts.bodies[0]
        .parts
        .iter()
        .all(|(_, p)| p.mass < 0.75 * b.mass));
}

#[test]
fn the_equivalent_machine_runs_the_reference_curb_as_medium_awp() {
    let (parts, lumped) = (series("boom_awp/curb.json"), series("medium_awp/curb.json"));
    assert_eq!(parts.channels, lumped.channels);
    assert_eq!(parts.rows(), lumped.rows());
    for name in &parts.channels {
        let (a, b) = (parts.column(name).unwrap(), lumped.column(name).unwrap());
        let finite = b.iter().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((f64::MAX, f64::MIN), |(l, h), v| (l.min(*v), h.max(*v)));
        let range = (hi - lo).max(f64::MIN_POSITIVE);
        let worst = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| x.is_finite() || y.is_finite())
            .map(|(x, y)| {
                // Undefined on one side only is a difference too.
                assert_eq!(x.is_finite(), y.is_finite(), "{name}: {x} against {y}");
                (x - y).abs()
            })
            .fold(0.0, f64::max);
        assert!(
            worst <= SAME_SERIES * range,
            "{name}: {worst} of range {range}"
        );
    }
}

/// Ry(a): a slew about the vertical.
fn slew(a: f64) -> Matrix3<f64> {
    Rotation3::from_axis_angle(&Vector3::y_axis(), a).into_inner()
}

#[test]
fn slewing_turns_every_superstructure_part_about_the_slew_axis() {
    let q = SVector::<f64, 5>::zeros();
    let front = in_ground_axes::<BoomAwp, 5>(&params("poses/front.json"), &q);
    for (pose, angle) in [
        ("side", std::f64::consts::FRAC_PI_2),
        ("rear", std::f64::consts::PI),
    ] {
        let turned = in_ground_axes::<BoomAwp, 5>(&params(&format!("poses/{pose}.json")), &q);
        let p = params(&format!("poses/{pose}.json"));
        // The slew axis in ground axes at q = 0: O at H_ref, then slew_axis.
        let axis = Vector3::new(0.0, p.chassis.H_ref, 0.0) + Vector3::from(p.turntable.slew_axis);
        let r = slew(angle);
        for ((name, a), (_, b)) in front.bodies[0].parts.iter().zip(&turned.bodies[0].parts) {
            let (cog, inertia) = match *name {
                "chassis" => (a.cog, a.inertia),
                _ => (axis + r * (a.cog - axis), r * a.inertia * r.transpose()),
            };
            assert!(
                (b.cog - cog).norm() <= SAME,
                "{pose} {name}: {} vs {cog}",
                b.cog
            );
            assert!(
                (b.inertia - inertia).norm() <= SAME * inertia.norm().max(1.0),
                "{pose} {name}"
            );
        }
    }
}

#[test]
fn the_payload_adds_its_mass_at_the_platform() {
    let q = SVector::<f64, 5>::zeros();
    for pose in ["stowed", "front", "side", "rear"] {
        let rated = in_ground_axes::<BoomAwp, 5>(&params(&format!("poses/{pose}.json")), &q);
        let empty = in_ground_axes::<BoomAwp, 5>(&params(&format!("poses/{pose}_empty.json")), &q);
        let p = params(&format!("poses/{pose}.json"));
        let load = p.payload.mass;
        assert!(load > 0.0);
        let (r, e) = (&rated.machine, &empty.machine);
        assert!((r.mass - e.mass - load).abs() <= SAME * r.mass, "{pose}");
        // By hand: the tip pin at O + slew_axis + Ry(slew)·(foot +
        // (length + extension)·(cos l, sin l, 0)), the payload at its CoG
        // offset in the level platform's axes, Ry(slew)·cog.
        let turn = slew(p.pose.slew);
        let (l, reach) = (p.pose.luff, p.boom.length + p.pose.extension);
        let tip = Vector3::new(0.0, p.chassis.H_ref, 0.0)
            + Vector3::from(p.turntable.slew_axis)
            + turn * (Vector3::from(p.boom.foot) + reach * Vector3::new(l.cos(), l.sin(), 0.0));
        let at = tip + turn * Vector3::from(p.payload.cog);
        let cog = (e.mass * e.cog + load * at) / r.mass;
        assert!((r.cog - cog).norm() <= SAME, "{pose}: {} vs {cog}", r.cog);
    }
}

#[test]
fn a_raised_boom_puts_the_platform_at_its_reach() {
    // By hand: the tip pin at slew_axis + foot + (length + extension)·(cos l, sin l).
    let p = params("poses/front.json");
    let l = p.pose.luff;
    let reach = p.boom.length + p.pose.extension;
    let tip = Vector3::new(0.0, p.chassis.H_ref, 0.0)
        + Vector3::from(p.turntable.slew_axis)
        + Vector3::from(p.boom.foot)
        + reach * Vector3::new(l.cos(), l.sin(), 0.0);
    let m = in_ground_axes::<BoomAwp, 5>(&p, &SVector::zeros());
    let platform = m.bodies[0]
        .parts
        .iter()
        .find(|(n, _)| *n == "platform")
        .unwrap()
        .1;
    // Kept level: its CoG offset is in ground axes, its tensor unturned.
    let want = tip + Vector3::from(p.platform.cog);
    assert!(
        (platform.cog - want).norm() <= SAME,
        "{} vs {want}",
        platform.cog
    );
    assert!((platform.inertia - Matrix3::from(p.platform.inertia)).norm() <= SAME * 1e3);
}

/// The front pose luffed to `luff` (rad): its parameters, and why the
/// command line finds no equilibrium for it.
fn equilibrium_failure(luff: f64) -> (BoomAwpParams, String) {
    let value = serde_json::json!({
        "extends": "poses/front.json", "model": "boom_awp", "pose": {"luff": luff}
    });
    let dir = models_dir().join("boom_awp");
    let input = awp_cli::scenario::input_from_json(value, &dir.join("(test).json")).unwrap();
    let Input::Parameters { parameters, .. } = &input else {
        panic!("parameters");
    };
    let mut p = parameters.clone();
    p.as_object_mut().unwrap().remove("model");
    let runner = awp_cli::runner::find("boom_awp").unwrap();
    let e = runner.equilibrium(&input).unwrap_err().0;
    (serde_json::from_value(p).unwrap(), e)
}

#[test]
fn a_pose_whose_centre_of_gravity_is_behind_the_rear_axle_is_said_to_tip() {
    // Luffed past the vertical, 2.5 rad: the platform hangs behind.
    let (p, e) = equilibrium_failure(2.5);
    let cog = in_ground_axes::<BoomAwp, 5>(&p, &SVector::zeros())
        .machine
        .cog;
    // The rear wheels' line is at the rear pivot's x.
    let beyond = p.ra.pivot[0] - cog.x;
    assert!(beyond > 0.0, "{cog}");
    assert!(
        e.contains(&format!("lies {beyond:.3} m outside the support polygon"))
            && e.contains("F_rr–F_rl"),
        "{e}"
    );
}

#[test]
fn a_pose_that_pitches_over_on_its_tyres_is_said_to_be_tipping() {
    // Luffed to 2.2 rad the centre of gravity is still inside the wheels
    // at the design pose, but the machine pitches back on its tyres until
    // a front wheel lifts and no equilibrium is found.
    let (_, e) = equilibrium_failure(2.2);
    assert!(
        e.contains("wheels off the ground: F_fl")
            && e.contains(
                "the machine may be tipping over: where the search stopped its centre of gravity"
            )
            && e.contains("m inside the support polygon of its wheels, from the edge F_rr–F_rl"),
        "{e}"
    );
}

//! A run that starts at rest on a level road stays at rest until the
//! road's first breakpoint, and the driver takes that stretch as one
//! step: explicit steps would cross it at their stability limit (about
//! 13 ms for medium_awp's axle modes), nothing moving. Where the start is
//! not at rest, the road not level or the step fixed, the stretch is
//! integrated as any other.

use awp_cli::report::SimOutput;
use awp_runtime::results::TimeSeries;
use serde_json::{json, Value};
use tests::simulate_in;

/// The reference curb to just past its first contact, from `start`, with
/// `integrator` (the default when null) on road `left`.
fn curb(start: Value, integrator: Value, left: Value) -> (TimeSeries, SimOutput) {
    let mut scenario = json!({
        "model": "medium_awp",
        "parameters": "medium_awp.json",
        "speed": 1.5,
        "road": { "left": left, "right": { "type": "flat" } },
        "start": start,
        "t_end": 1.3,
        "output_rate_hz": 1000
    });
    if !integrator.is_null() {
        scenario["integrator"] = integrator;
    }
    simulate_in("medium_awp", scenario)
}

fn curb_road() -> Value {
    json!({ "type": "curb", "H": 0.1, "L": 0.1, "W": 0.5, "xi_0": 2.75 })
}

/// The time of the run's first road breakpoint (s).
fn first_breakpoint(run: &SimOutput) -> f64 {
    let road = run.summary.run.events.iter().find(|e| !e.is_switch());
    road.expect("a road breakpoint").t
}

/// The largest change of any coordinate or rate (m, rad, m/s, rad/s)
/// from the first row over the rows before `t` (s).
fn largest_motion_before(rows: &TimeSeries, t: f64) -> f64 {
    let names = ["y", "phi", "theta", "alpha_f", "alpha_r"];
    let channels = names
        .iter()
        .map(|n| n.to_string())
        .chain(names.iter().map(|n| format!("{n}_dot")));
    let time = rows.column("t").unwrap();
    let mut largest: f64 = 0.0;
    for name in channels {
        let v = rows.column(&name).unwrap();
        for (k, _) in time.iter().enumerate().filter(|(_, &s)| s < t) {
            largest = largest.max((v[k] - v[0]).abs());
        }
    }
    largest
}

#[test]
fn a_static_equilibrium_stays_exactly_at_rest_until_the_road_changes() {
    let (rows, run) = curb(json!("static_equilibrium"), Value::Null, curb_road());
    let t = first_breakpoint(&run);
    assert!(t > 0.5, "the curb is reached at {t} s");
    // Exactly: integrated step by step, rounding moves it by about 1e-14.
    assert_eq!(largest_motion_before(&rows, t), 0.0);
    // And the curb moves it.
    assert!(largest_motion_before(&rows, 1.3) > 1e-3);
}

#[test]
fn the_stretch_is_integrated_when_it_is_not_at_rest_or_not_level() {
    let (rest, _) = curb(json!("static_equilibrium"), Value::Null, curb_road());
    // Lifted by 1 mm from its static equilibrium, at rest: it falls onto
    // its tyres before the curb.
    let mut lifted: Vec<f64> = ["y", "phi", "theta", "alpha_f", "alpha_r"]
        .iter()
        .map(|n| rest.column(n).unwrap()[0])
        .collect();
    lifted[0] += 1e-3;
    let start = json!({ "q": lifted, "q_dot": vec![0.0; 5] });
    let (rows, run) = curb(start, Value::Null, curb_road());
    assert!(largest_motion_before(&rows, first_breakpoint(&run)) > 1e-4);
    // At rest but a fixed step: every step of its size.
    let rk4 = json!({ "method": "rk4", "step": 1e-3 });
    let (_, fixed) = curb(json!("static_equilibrium"), rk4, curb_road());
    assert!(fixed.summary.run.statistics.steps >= 1300);
    // At rest on a road that is not level under the wheels (a measured
    // profile never counts as level): no stretch at rest.
    let ramp = json!({ "type": "ramp", "H": 0.02, "L": 100.0, "xi_0": -50.0 });
    let (rows, _) = curb(json!("static_equilibrium"), Value::Null, ramp);
    assert!(largest_motion_before(&rows, 1.3) > 1e-6);
}

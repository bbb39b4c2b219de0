//! A step that ends on a kink of the road sees the road of its own side:
//! where a pothole starts under a wheel, the rate of the road jumps, and
//! the row at that instant (an output time here) belongs to the step
//! before it, with its branches. Evaluated with the road from after the
//! kink, the tyre force there jumped by c_t·Δḣ (about 2.8 kN) and went
//! negative on a lightly loaded tyre.

use serde_json::json;
use tests::simulate_in;

/// Per wheel, the force at the kink against its extrapolation from the
/// two rows before it (N): the solution is smooth up to the kink.
const SMOOTH_UP_TO_THE_KINK: f64 = 50.0;

#[test]
fn the_row_on_a_pothole_edge_belongs_to_the_step_before_it() {
    // The rear axle (pivot x = −1.15 m) reaches the pothole at 2.75 m
    // after (2.75 + 1.15)/1.5 = 2.6 s: output row 2600 at 1 kHz.
    let scenario = json!({
        "model": "boom_awp",
        "parameters": "poses/stowed_empty.json",
        "speed": 1.5,
        "road": {
            "left": {"type": "pothole", "D": 0.08, "L": 0.40, "xi_0": 2.75},
            "right": {"type": "flat"}
        },
        "start": "static_equilibrium",
        "t_end": 2.7,
        "output_rate_hz": 1000
    });
    let (rows, run) = simulate_in("boom_awp", scenario);
    let t = rows.column("t").unwrap();
    let k = t.iter().position(|&x| (x - 2.6).abs() < 1e-9).unwrap();
    // The rear wheel's breakpoint is that row's time, exactly enough.
    let breakpoints: Vec<f64> = run
        .summary
        .run
        .events
        .iter()
        .filter(|e| !e.is_switch())
        .map(|e| e.t)
        .collect();
    assert!(
        breakpoints.iter().any(|b| (b - t[k]).abs() < 1e-12),
        "{breakpoints:?}"
    );
    let f = rows.column("F_rl").unwrap();
    let extrapolated = 2.0 * f[k - 1] - f[k - 2];
    assert!(
        (f[k] - extrapolated).abs() < SMOOTH_UP_TO_THE_KINK,
        "F_rl {} at the kink, {} extrapolated",
        f[k],
        extrapolated
    );
    // And after it the road's rate has jumped: the force leaves that line.
    let after = 2.0 * f[k] - f[k - 1];
    assert!(
        (f[k + 1] - after).abs() > 10.0 * SMOOTH_UP_TO_THE_KINK,
        "{} vs {after}",
        f[k + 1]
    );
}

/// The summary's extremes against dense rows: within this fraction of
/// each channel's range of the rows' own.
const EXTREMES_NEAR_ROWS: f64 = 1e-2;

#[test]
fn a_step_starting_on_a_kink_sees_the_road_after_it() {
    // A bump's end under the front left wheel at (2.75 + 0.05 − 1.2)/1.5
    // ≈ 1.0333 s: the road's rate jumps there from −π·H/L·v to 0, and the
    // tyre's clamp (on while the wheel could not follow the road down)
    // comes off. The road distance of that time rounds to the bump's own
    // side: the steps from it, their rows and the extremes' refinement
    // read the road from after it, not the falling road before it (which
    // gave a tyre −14.6 kN and pin_f_Fy's maximum 17 % of its range off).
    let scenario = json!({
        "model": "medium_awp",
        "parameters": "medium_awp.json",
        "speed": 1.5,
        "road": {
            "left": {"type": "bump", "H": 0.1, "L": 0.05, "xi_0": 2.75},
            "right": {"type": "flat"}
        },
        "start": "static_equilibrium",
        "t_end": 1.2,
        "output_rate_hz": 20000,
        "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7}
    });
    let (rows, run) = simulate_in("medium_awp", scenario);
    let summary = &run.summary.run;
    assert!(
        summary.channels["F_fl"].min > -1.0,
        "{:?}",
        summary.channels["F_fl"]
    );
    for (name, c) in &summary.channels {
        let col = rows.column(name).unwrap();
        let lo = col.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = col.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let slack = EXTREMES_NEAR_ROWS * (hi - lo).max(f64::MIN_POSITIVE);
        assert!(
            c.min >= lo - slack && c.max <= hi + slack,
            "{name}: summary [{}, {}], rows [{lo}, {hi}]",
            c.min,
            c.max
        );
    }
}

//! A workspace reuses an acceleration asked for again at the point it was
//! computed (a step's end: the step's last stage, then the row there),
//! also after indicator probes elsewhere (which have markers of their
//! own), and never one that other evaluations have since overwritten:
//! every interleaving of evaluations gives the pin reactions, forces and
//! q̈ of a fresh workspace.

use awp_runtime::pins::update_pin_reactions;
use awp_runtime::pins::PinScratch;
use awp_runtime::State;

/// The pin reactions' components, the element values and q̈ at (t, x)
/// with `mode`, evaluated in `ws`.
fn outputs(
    sys: &awp_runtime::System<models::MediumAwp, 5>,
    ws: &mut awp_runtime::Workspace<5>,
    t: f64,
    x: &State<5>,
    mode: &[bool],
) -> Vec<f64> {
    let mut pins = PinScratch::default();
    update_pin_reactions(sys, ws, &mut pins, t, x, mode).unwrap();
    let mut out: Vec<f64> = pins
        .reactions
        .iter()
        .flat_map(|r| {
            r.force
                .iter()
                .chain(r.moment.iter())
                .copied()
                .collect::<Vec<_>>()
        })
        .collect();
    out.extend(ws.evaluations.iter().map(|e| e.value));
    out.extend(sys.acceleration(ws, t, x, mode).unwrap().iter());
    out
}

/// Equal to rounding: the markers of the fused dynamics and of the
/// markers alone may differ in the last bits.
fn assert_same(got: &[f64], fresh: &[f64], what: &str) {
    assert_eq!(got.len(), fresh.len());
    for (k, (g, f)) in got.iter().zip(fresh).enumerate() {
        assert!(
            (g - f).abs() <= ROUNDING * f.abs().max(1.0),
            "{what}: output {k}: {g} vs {f}"
        );
    }
}

/// Relative agreement of two evaluations of the same point.
const ROUNDING: f64 = 1e-12;

#[test]
fn a_reused_acceleration_is_that_of_a_fresh_workspace_whatever_came_between() {
    let sys = tests::reference_system();
    let mut a = State::zeros();
    a.q[0] = -0.036;
    a.qd[1] = 0.2;
    let mut b = a;
    b.q[3] = 0.01;
    b.qd[0] = -0.3;
    let (ta, tb) = (1.7, 1.9);
    let mode = sys.mode_at(&mut sys.workspace(), ta, &a, false);
    let fresh = outputs(&sys, &mut sys.workspace(), ta, &a, &mode);

    let mut ws = sys.workspace();
    // The same point again: reused, no right-hand side counted.
    sys.acceleration(&mut ws, ta, &a, &mode).unwrap();
    let counted = ws.rhs_evaluations;
    assert_same(&outputs(&sys, &mut ws, ta, &a, &mode), &fresh, "again");
    assert_eq!(ws.rhs_evaluations, counted, "reused, not recomputed");

    // Indicators elsewhere (a switch probe inside the step) leave the
    // evaluation in place: still reused, the markers the pins read those
    // at a.
    sys.indicators(&mut ws, tb, &b);
    let probed = ws.indicators.clone();
    assert_same(
        &outputs(&sys, &mut ws, ta, &a, &mode),
        &fresh,
        "after indicators elsewhere",
    );
    assert_eq!(ws.rhs_evaluations, counted, "not disturbed by a probe");
    // Indicators at the evaluated point read its markers, elsewhere
    // their own: either way those of a fresh workspace.
    sys.indicators(&mut ws, ta, &a);
    let mut new = sys.workspace();
    sys.indicators(&mut new, ta, &a);
    assert_same(&ws.indicators, &new.indicators, "indicators at a");
    sys.indicators(&mut new, tb, &b);
    assert_same(&probed, &new.indicators, "indicators at b");
    assert_same(
        &outputs(&sys, &mut ws, ta, &a, &mode),
        &fresh,
        "after indicators",
    );
    assert_eq!(ws.rhs_evaluations, counted);

    // Forces elsewhere overwrite the evaluations: recomputed.
    sys.generalized_forces(&mut ws, tb, &b, &mode).unwrap();
    assert_same(
        &outputs(&sys, &mut ws, ta, &a, &mode),
        &fresh,
        "after forces",
    );
    assert_eq!(
        ws.rhs_evaluations,
        counted + 1,
        "recomputed after other forces"
    );

    // Another state, time, branch or road side: recomputed each time.
    let mut other_mode = mode.clone();
    other_mode[0] = !other_mode[0];
    let before = ws.rhs_evaluations;
    sys.acceleration(&mut ws, ta, &a, &other_mode).unwrap();
    sys.acceleration(&mut ws, tb, &a, &mode).unwrap();
    sys.acceleration(&mut ws, ta, &b, &mode).unwrap();
    ws.segment_end = ta;
    sys.acceleration(&mut ws, ta, &a, &mode).unwrap();
    assert_eq!(ws.rhs_evaluations, before + 4);
    ws.segment_end = f64::INFINITY;
    assert_same(
        &outputs(&sys, &mut ws, ta, &a, &mode),
        &fresh,
        "after others",
    );
}

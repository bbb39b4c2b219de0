//! A tyre's force clamp that grazes zero: the damper's pull at a lift-off
//! meets the spring's push at one instant, each branch carrying the
//! state across to the other. The run goes on past it (it used to stop as
//! chattering: 50 switches at one time) and agrees with a tight run.

mod common;

use common::{awp, scratch, stderr};

/// The rear right tyre's clamp grazes at t ≈ 2.3883 s at rtol 1e-4
/// (case 881 of `models/medium_awp/sweep_10k.json`).
fn scenario(rtol: f64) -> String {
    format!(
        r#"{{
  "model": "medium_awp",
  "parameters": {{
    "extends": "medium_awp.json",
    "tyre": {{ "k_t": 786349.6000821479, "c_t": 1756.7406449878615 }},
    "rear_stops": {{ "A_S": 0.03323090682831118 }}
  }},
  "speed": 1.7831621995075757,
  "road": {{
    "left": {{ "type": "curb", "H": 0.05200961865392745, "L": 0.10, "W": 0.50, "xi_0": 2.75 }},
    "right": {{ "type": "flat" }}
  }},
  "start": "static_equilibrium",
  "t_end": 5.0,
  "output_rate_hz": 1,
  "integrator": {{ "method": "dormand_prince", "rtol": {rtol:e}, "atol": {:e} }}
}}"#,
        rtol / 100.0
    )
}

/// The summary's extremes of every channel, by name: (min, max).
fn extremes(d: &std::path::Path, out: &str) -> Vec<(String, f64, f64)> {
    let text = std::fs::read_to_string(d.join(out).join("summary.json")).unwrap();
    let summary: serde_json::Value = serde_json::from_str(&text).unwrap();
    let channels = summary["channels"].as_object().unwrap();
    channels
        .iter()
        .map(|(name, c)| {
            let v = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
            (name.clone(), v("min"), v("max"))
        })
        .collect()
}

#[test]
fn a_grazing_force_clamp_is_passed_and_the_run_agrees_with_a_tight_one() {
    let d = scratch("grazing");
    for (rtol, out) in [(1e-4, "loose"), (1e-10, "tight")] {
        std::fs::write(d.join(format!("{out}.json")), scenario(rtol)).unwrap();
        let o = awp(
            &[
                "simulate",
                &format!("{out}.json"),
                "--out",
                out,
                "--no-plots",
            ],
            &d,
        );
        assert!(o.status.success(), "rtol {rtol:e}: {}", stderr(&o));
    }
    let (loose, tight) = (extremes(&d, "loose"), extremes(&d, "tight"));
    for ((name, lo, hi), (_, tlo, thi)) in loose.iter().zip(&tight) {
        let range = (thi - tlo).abs().max(f64::MIN_POSITIVE);
        for (a, b) in [(lo, tlo), (hi, thi)] {
            let err = (a - b).abs() / range;
            assert!(
                err < 2e-3,
                "{name}: {a} at rtol 1e-4 vs {b}: {err:.2e} of its range"
            );
        }
    }
}

use awp_runtime::{
    integrate::Integrator,
    road::{ProfileSpec, Road},
    simulate, Machine, System,
};
use models::*;
use std::sync::Arc;
fn main() {
    let p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    let el = MediumAwp::elements(&p).unwrap();
    let curb: serde_json::Value = serde_json::from_str(MEDIUM_AWP_CURB_JSON).unwrap();
    let left: ProfileSpec = serde_json::from_value(curb["road"]["left"].clone()).unwrap();
    let right: ProfileSpec = serde_json::from_value(curb["road"]["right"].clone()).unwrap();
    let base = std::path::Path::new(".");
    let road = Road::for_tyres(
        &el,
        Arc::new(left.load(base).unwrap()),
        Arc::new(right.load(base).unwrap()),
        1.5,
    );
    let sys = System::<MediumAwp, 5>::new(p, el, road).unwrap();
    let reference =
        std::fs::read_to_string("models/medium_awp/reference/curb_timeseries.csv").unwrap();
    let mut lines = reference.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let refj: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string("models/medium_awp/reference/curb_reference.json").unwrap(),
    )
    .unwrap();
    let switches: Vec<f64> = refj["switch_times_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for integ in [
        Integrator::DormandPrince {
            rtol: 1e-7,
            atol: 1e-9,
        },
        Integrator::DormandPrince {
            rtol: 1e-5,
            atol: 1e-7,
        },
        Integrator::Sdirk4 {
            rtol: 1e-7,
            atol: 1e-9,
        },
        Integrator::Rk4 { step: 2e-4 },
    ] {
        let t0 = std::time::Instant::now();
        let s = simulate::simulate(
            &sys,
            &simulate::Settings {
                start: simulate::Start::StaticEquilibrium,
                t_end: 5.0,
                output_rate_hz: 1000.0,
                integrator: integ,
            },
        )
        .unwrap();
        let el = t0.elapsed();
        let mut worst = 0.0f64;
        let mut worst_ch = "";
        for (k, name) in header.iter().enumerate().skip(1) {
            let col = s.series.index(name).unwrap();
            let r: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            let range = r.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                - r.iter().cloned().fold(f64::INFINITY, f64::min);
            let mut dev = 0.0f64;
            for (i, row) in rows.iter().enumerate() {
                let t = row[0];
                if switches.iter().any(|&s| (s - t).abs() < 20e-6) {
                    continue;
                }
                dev = dev.max((s.series.row(i)[col] - row[k]).abs());
            }
            let rel = dev / range;
            if rel > worst {
                worst = rel;
                worst_ch = name;
            }
        }
        println!(
            "{:?}: worst {:.3e} % ({}) steps {} rej {} rhs {} events {} wall {:?} axial {:e}",
            integ,
            worst * 100.0,
            worst_ch,
            s.statistics.steps,
            s.statistics.rejected_steps,
            s.statistics.rhs_evaluations,
            s.events.len(),
            el,
            s.max_axial_pin_moment
        );
        let ev: Vec<f64> = s
            .events
            .iter()
            .filter(|e| e.element != "road")
            .map(|e| e.t)
            .collect();
        println!(
            "  events {} vs ref {}; first few {:?}",
            ev.len(),
            switches.len(),
            &ev[..ev.len().min(4)]
        );
        if matches!(integ, Integrator::Rk4 { .. }) {
            for e in &s.events {
                println!("    {:.9} {} {}", e.t, e.element, e.what);
            }
            for t in &switches {
                let m = s.events.iter().any(|e| (e.t - t).abs() < 1e-6);
                if !m {
                    println!("   missing ref switch {t}");
                }
            }
        }
    }
}
#[allow(dead_code)]
fn unused() {}

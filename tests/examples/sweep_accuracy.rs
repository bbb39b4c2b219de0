//! Every case of the shipped sweep (`models/medium_awp/sweep_10k.json`)
//! at its own settings against the same cases at rtol 1e-9: each figure's
//! largest deviation as a fraction of its scale (issue 10 allows 2e-3),
//! worst first, and the time of both sweeps. Run it before changing
//! anything in the steps, the events or the extremes: the CI's test of
//! the same measure runs 6 cases, which a missed brief lift-off can pass.
//!
//! ```sh
//! cargo run --release -p tests --example sweep_accuracy [-- CASES]
//! ```
//!
//! CASES (default: the shipped 10,000) samples the design's Latin
//! hypercube with so many instead. The tight sweep of all takes about
//! 90 s on two cores; the exit status is 1 when a figure is beyond the
//! limit.

use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use awp_cli::report::SweepResults;
use awp_cli::sweep;

/// Issue 10's limit on a sweep figure's deviation, of its scale.
const LIMIT: f64 = 2e-3;
/// Figures listed, worst first.
const SHOWN: usize = 12;

fn main() -> ExitCode {
    match audit() {
        Ok(true) => ExitCode::SUCCESS,
        Ok(false) => ExitCode::FAILURE,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Whether every figure is within [`LIMIT`].
fn audit() -> Result<bool, String> {
    let cases: Option<usize> = match std::env::args().nth(1) {
        Some(a) => Some(a.parse().map_err(|e| format!("CASES `{a}`: {e}"))?),
        None => None,
    };
    let models = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp");
    let shipped = models.join("sweep_10k.json");
    let text = std::fs::read_to_string(&shipped).map_err(|e| e.to_string())?;
    let mut file: serde_json::Value = serde_json::from_str(&text).map_err(|e| e.to_string())?;
    file["base"] = models.join("curb.json").display().to_string().into();
    if let Some(n) = cases {
        file["design"]["latin_hypercube"]["samples"] = n.into();
    }
    let curb = std::fs::read_to_string(models.join("curb.json")).map_err(|e| e.to_string())?;
    let curb: serde_json::Value = serde_json::from_str(&curb).map_err(|e| e.to_string())?;
    let t_end = curb["t_end"].as_f64().ok_or("curb.json has no `t_end`")?;
    let pool = sweep::pool(None).map_err(|e| e.0)?;
    let settings = file["integrator"].clone();
    let mut run = |integrator: serde_json::Value| -> Result<(SweepResults, f64), String> {
        file["integrator"] = integrator;
        let dir = std::env::temp_dir().join(format!("awp-sweep-accuracy-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let path = dir.join("sweep.json");
        std::fs::write(&path, file.to_string()).map_err(|e| e.to_string())?;
        let s = sweep::load(&path).map_err(|e| e.0)?;
        let started = Instant::now();
        let results = pool.install(|| s.run((0, 1), &|| {}));
        let seconds = started.elapsed().as_secs_f64();
        let _ = std::fs::remove_dir_all(&dir);
        Ok((results, seconds))
    };
    let (mine, t_mine) = run(settings.clone())?;
    let tight = serde_json::json!({"method": "dormand_prince", "rtol": 1e-9, "atol": 1e-11});
    let (reference, t_tight) = run(tight)?;
    let found = awp_cli::sweep_accuracy::deviations(&mine, &reference, t_end)?;
    println!(
        "{} cases at {settings} ({t_mine:.1} s) against rtol 1e-9 ({t_tight:.1} s); limit {LIMIT:e} of each figure's scale",
        mine.rows.len()
    );
    for f in found.iter().take(SHOWN) {
        println!("  {:<28} {:.2e}  case {}", f.figure, f.deviation, f.case);
    }
    let over = found.iter().filter(|f| f.deviation > LIMIT).count();
    println!("figures beyond the limit: {over}");
    Ok(over == 0)
}

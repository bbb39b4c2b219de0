//! The further machine variants, each one model file: they build, stand,
//! and drive; the cylinder variant stays close to the reference machine.

use std::path::Path;

use awp_cli::report::SimOutput;
use awp_cli::runner;
use awp_cli::scenario::{load_input, load_scenario};
use awp_runtime::results::TimeSeries;

fn models_dir() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../models"))
}

/// A scenario's run: its summary and its rows (kept in memory).
struct Run {
    summary: awp_cli::report::SimSummary,
    series: TimeSeries,
}

fn run(scenario: &str) -> Run {
    let s = load_scenario(&models_dir().join(scenario)).unwrap();
    let mut series = TimeSeries::new(Vec::new());
    let SimOutput { summary } = runner::find(&s.file.model)
        .unwrap()
        .simulate(
            &s,
            &mut series,
            &mut |_| {},
            awp_runtime::simulate::RowThread::Auto,
        )
        .unwrap();
    Run { summary, series }
}

#[test]
fn every_machine_folder_is_a_registered_variant_named_as_its_folder() {
    // The list comes from the folders (the build script's discovery), the
    // names from the compiled models: no hand-written list to keep.
    let names: Vec<&str> = runner::all().iter().map(|m| m.name).collect();
    assert_eq!(names, models::registry::FOLDERS);
    let on_disk: Vec<String> = std::fs::read_dir(models_dir())
        .unwrap()
        .flatten()
        .filter(|e| {
            let name = e.file_name().to_string_lossy().to_string();
            e.path().join(format!("{name}.rs")).is_file()
        })
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    let mut on_disk = on_disk;
    on_disk.sort();
    assert_eq!(on_disk, names);
    let e = runner::find("nope").err().unwrap().0;
    assert!(
        e.contains(&format!("the known models are: {}", names.join(", "))),
        "{e}"
    );
}

/// Every scenario (a JSON file with `t_end`) in a machine's folder.
fn scenarios_of(folder: &str) -> Vec<String> {
    let mut found: Vec<String> = std::fs::read_dir(models_dir().join(folder))
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .filter(|p| {
            let v: serde_json::Value =
                serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap();
            v.get("t_end").is_some()
        })
        .map(|p| format!("{folder}/{}", p.file_name().unwrap().to_string_lossy()))
        .collect();
    found.sort();
    found
}

#[test]
fn every_variant_stands_and_runs_every_scenario_of_its_folder() {
    for folder in models::registry::FOLDERS {
        let scenarios = scenarios_of(folder);
        assert!(!scenarios.is_empty(), "{folder} has no scenario");
        for scenario in &scenarios {
            let out = run(scenario);
            assert_eq!(out.summary.model, *folder, "{scenario}");
            assert!(out.series.rows() > 1, "{scenario}");
            let first = out.series.row(0).to_vec();
            assert!(first.iter().all(|v| v.is_finite()), "{scenario}");
            // It starts at rest on its tyres (every start shipped is the
            // static equilibrium): the tyres carry the weight.
            let r = runner::find(folder).unwrap();
            let input = load_input(&models_dir().join(scenario)).unwrap();
            let eq = r.equilibrium(&input).unwrap();
            assert!(eq.residual < 1e-6, "{scenario}: {}", eq.residual);
            assert!(r.modes(&input).is_ok(), "{scenario}");
        }
    }
}

/// Every shipped scenario at the default integrator settings stays within
/// this fraction of each channel's range of its own run at rtol 1e-10
/// (the worst: compact_awp's stop moment at an impact, 1.1e-4).
const DEFAULT_AGAINST_TIGHT: f64 = 2e-4;

#[test]
fn the_default_settings_are_accurate_on_every_shipped_scenario() {
    use awp_runtime::integrate::Integrator;
    for folder in models::registry::FOLDERS {
        for scenario in scenarios_of(folder) {
            let mut s = load_scenario(&models_dir().join(&scenario)).unwrap();
            if s.file.integrator.is_some() {
                continue; // a scenario that chooses its own settings
            }
            let run_with = |s: &awp_cli::scenario::Scenario| {
                let mut series = TimeSeries::new(Vec::new());
                let out = runner::find(&s.file.model)
                    .unwrap()
                    .simulate(
                        s,
                        &mut series,
                        &mut |_| {},
                        awp_runtime::simulate::RowThread::Auto,
                    )
                    .unwrap();
                (series, out.summary.switch_times)
            };
            let (default, switches) = run_with(&s);
            s.file.integrator = Some(Integrator::DormandPrince {
                rtol: 1e-10,
                atol: 1e-12,
                atol_rate: None,
            });
            let (tight, _) = run_with(&s);
            for (k, name) in tight.channels.iter().enumerate().skip(1) {
                let col: Vec<f64> = (0..tight.rows()).map(|i| tight.row(i)[k]).collect();
                let range = col.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
                    - col.iter().cloned().fold(f64::INFINITY, f64::min);
                if range == 0.0 {
                    continue;
                }
                let worst = (0..tight.rows())
                    .filter(|&i| {
                        let t = tight.row(i)[0];
                        !switches
                            .iter()
                            .any(|s| (s - t).abs() < tests::reference::NEAR_SWITCH)
                    })
                    .map(|i| (default.row(i)[k] - tight.row(i)[k]).abs())
                    .fold(0.0, f64::max)
                    / range;
                assert!(
                    worst < DEFAULT_AGAINST_TIGHT,
                    "{scenario}: {name} at the default settings is {worst:.2e} of its range from the tight run"
                );
            }
        }
    }
}

#[test]
fn individual_cylinders_give_nearly_the_reference_results() {
    let reference = run("medium_awp/curb.json");
    let cylinders = run("medium_awp_cylinders/curb.json");
    let diff = |name: &str, b: &[f64]| {
        let a = reference.series.column(name).unwrap();
        let range = a.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - a.iter().cloned().fold(f64::INFINITY, f64::min);
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / range
    };
    // The motion, the tyre forces and the rear pin: the same to 0.01 % of
    // range. With equal lever arms the pair's K_txx = (K_c + K_t)·b²
    // either way; only the cylinders' finite length differs.
    for name in [
        "y", "phi", "theta", "alpha_f", "alpha_r", "F_fl", "F_fr", "F_rl", "F_rr", "pin_r_Fx",
        "pin_r_Fy", "pin_r_Fz", "pin_f_My", "pin_f_Mz",
    ] {
        let d = diff(name, &cylinders.series.column(name).unwrap());
        println!("{name:10} differs by {:.5} % of its range", 100.0 * d);
        assert!(d < 1e-4, "{name}: {:.4} %", 100.0 * d);
    }
    // The front pin's vertical force differs: with K_c ≠ K_t the two
    // cylinders carry a net vertical force (K_c − K_t)·b·α between chassis
    // and axle, which the torsional-spring model puts through the pin.
    let fy = cylinders.series.column("pin_f_Fy").unwrap();
    let d = diff("pin_f_Fy", &fy);
    println!("pin_f_Fy   differs by {:.2} % of its range", 100.0 * d);
    assert!(d > 0.05, "the cylinders should share the vertical load");
    let ab = cylinders.series.column("F_cyl_AB").unwrap();
    let cd = cylinders.series.column("F_cyl_CD").unwrap();
    // A cylinder in compression (> 0) pushes the axle eye down, so the pin
    // carries that much more: pin − F_AB − F_CD is the reference pin force.
    let shared: Vec<f64> = fy
        .iter()
        .zip(ab.iter().zip(&cd))
        .map(|(f, (a, c))| f - a - c)
        .collect();
    let d = diff("pin_f_Fy", &shared);
    println!(
        "pin_f_Fy − cylinder forces differs by {:.4} % of the reference range",
        100.0 * d
    );
    assert!(
        d < 1e-2,
        "pin + cylinders = the reference pin force ({:.3} %)",
        100.0 * d
    );
    // Each cylinder switches between compression and tension.
    let events = &cylinders.summary.run.events;
    assert!(events
        .iter()
        .any(|e| e.element == "F_cyl_AB" && e.what == "tension"));
    assert!(events
        .iter()
        .any(|e| e.element == "F_cyl_CD" && e.what == "compression"));
}

#[test]
fn compact_machine_stands_and_crosses_a_pothole() {
    let input = load_input(&models_dir().join("compact_awp/compact_awp.json")).unwrap();
    let eq = runner::find("compact_awp")
        .unwrap()
        .equilibrium(&input)
        .unwrap();
    let sum: f64 = ["F_fl", "F_fr", "F_rl", "F_rr"]
        .iter()
        .map(|t| eq.elements[*t])
        .sum();
    let weight = (4200.0 + 260.0) * 9.81;
    assert!((sum - weight).abs() < 1e-9 * weight, "{sum} vs {weight}");
    let out = run("compact_awp/pothole.json");
    assert_eq!(out.series.rows(), 5001);
    assert_eq!(out.summary.output_rows, 5001);
    // The right front wheel drops into the pothole (at ξ = 2 m, t ≈ 0.85 s)
    // and the diagonal left front tyre unloads.
    let lift = &out.summary.run.lift_off;
    let any_lift = ["F_fl", "F_fr", "F_rl", "F_rr"]
        .iter()
        .any(|t| !lift[*t].is_empty());
    assert!(any_lift, "{lift:?}");
    assert_eq!(
        out.summary.layout.coordinates,
        ["y", "phi", "theta", "alpha_f"]
    );
}

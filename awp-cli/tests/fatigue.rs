//! `awp fatigue` from the command line: the standard's example, the
//! invariants on a curb run, a sweep's DELs equal to those of its cases
//! run alone, and mistakes as clean errors.

mod common;

use std::path::Path;

use common::{assert_clean_error, awp, scratch, stderr};
use serde_json::Value;

fn fatigue(d: &Path, args: &[&str], out: &str) -> Value {
    let mut all = vec!["fatigue"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out]);
    let o = awp(&all, d);
    assert!(o.status.success(), "{}", stderr(&o));
    serde_json::from_str(&std::fs::read_to_string(d.join(out).join("fatigue.json")).unwrap())
        .unwrap()
}

#[test]
fn the_standards_example_from_a_csv() {
    let d = scratch("fat-astm");
    let h = [-2, 1, -3, 5, -1, 3, -4, 4, -2];
    let mut csv = "time,load\n".to_string();
    for (i, x) in h.iter().enumerate() {
        csv += &format!("{i},{x}\n");
    }
    std::fs::write(d.join("astm.csv"), csv).unwrap();
    let f = fatigue(&d, &["astm.csv", "--m", "3,4.5", "--neq", "10"], "f");
    let load = &f["load"];
    assert_eq!(load["turning_points"], 9);
    assert_eq!(load["total_cycles"], 4.0);
    assert_eq!(load["n_eq"], 10.0);
    // Σ n·S³ = 1094 (ASTM E1049 Table 4's counts): DEL₃ = (1094/10)^(1/3).
    let del3 = load["del"]["3"].as_f64().unwrap();
    assert!((del3 - (1094.0f64 / 10.0).cbrt()).abs() < 1e-12, "{del3}");
    assert!(load["del"]["4.5"].as_f64().is_some());
    let cycles = load["cycles"].as_array().unwrap();
    assert!(
        cycles.contains(&serde_json::json!([4.0, 1.0, 1.0])),
        "{cycles:?}"
    );
    let table = std::fs::read_to_string(d.join("f/fatigue.csv")).unwrap();
    assert!(
        table.starts_with("channel,turning_points,cycles,max_range,del_m3,del_m4.5\nload,9,4,9,"),
        "{table}"
    );
}

#[test]
fn a_curb_runs_spectra_hold_the_invariants() {
    let d = scratch("fat-curb");
    let o = awp(&["simulate", "curb.json", "--out", "run", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = fatigue(&d, &["run"], "f");
    let text = std::fs::read_to_string(d.join("run/timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let channels = f.as_object().unwrap();
    assert_eq!(channels.len(), header.len() - 1);
    for (k, name) in header.iter().enumerate().skip(1) {
        let c = &f[*name];
        let hi = rows.iter().map(|r| r[k]).fold(f64::NEG_INFINITY, f64::max);
        let lo = rows.iter().map(|r| r[k]).fold(f64::INFINITY, f64::min);
        // The largest range counted is the series' peak-to-valley span.
        assert_eq!(c["max_range"].as_f64().unwrap(), hi - lo, "{name}");
        let (mut full, mut half) = (0, 0);
        for cy in c["cycles"].as_array().unwrap() {
            if cy[2] == 1.0 {
                full += 1
            } else {
                half += 1
            }
        }
        // 2 × full cycles + half cycles = turning points − 1 (a channel
        // that never moves has one turning point and no cycle).
        let turning = c["turning_points"].as_u64().unwrap() as usize;
        assert_eq!(2 * full + half, turning.max(1) - 1, "{name}");
        let counts: f64 = c["histogram"]["counts"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .sum();
        assert_eq!(counts, c["total_cycles"].as_f64().unwrap(), "{name}");
    }
}

#[test]
fn a_sweeps_dels_are_those_of_its_cases_run_alone() {
    let d = scratch("fat-sweep");
    let s = std::fs::read_to_string(d.join("curb.json"))
        .unwrap()
        .replace("\"t_end\": 5.0", "\"t_end\": 2.0");
    std::fs::write(d.join("run.json"), s).unwrap();
    std::fs::write(
        d.join("sweep.json"),
        r#"{"base": "run.json", "vary": {"speed": {"values": [1.5]}}, "fatigue": {"m": [3, 5]}}"#,
    )
    .unwrap();
    let o = awp(&["sweep", "sweep.json", "--out", "s"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let sweep: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("s/sweep.json")).unwrap()).unwrap();
    let row = &sweep["rows"][0]["figures"];
    let o = awp(&["simulate", "run.json", "--out", "run", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let f = fatigue(&d, &["run", "--channels", "pin_f_Fy,pin_r_Mz"], "f");
    for pin in ["pin_f_Fy", "pin_r_Mz"] {
        for m in ["3", "5"] {
            let swept = row[format!("{pin}_del_m{m}")].as_f64().unwrap();
            let alone = f[pin]["del"][m].as_f64().unwrap();
            assert_eq!(swept, alone, "{pin} m={m}");
        }
    }
    let csv = std::fs::read_to_string(d.join("s/sweep.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .contains("pin_f_Fx_del_m3,pin_f_Fx_del_m5"),
        "{csv}"
    );
    std::fs::write(
        d.join("bad.json"),
        r#"{"base": "run.json", "vary": {"speed": {"values": [1.5]}}, "fatigue": {"m": [0]}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["sweep", "bad.json", "--out", "b"], &d),
        &["bad.json: at `fatigue.m`: a Wöhler slope must be a positive number, found 0"],
    );
}

#[test]
fn mistakes_are_clean_errors() {
    let d = scratch("fat-bad");
    std::fs::write(d.join("a.csv"), "t,x\n0,1\n1,2\n2,0\n").unwrap();
    let bad = |args: &[&str], says: &[&str]| {
        let mut all = vec!["fatigue"];
        all.extend_from_slice(args);
        all.extend_from_slice(&["--out", "x"]);
        assert_clean_error(&awp(&all, &d), says);
        assert!(!d.join("x").exists());
    };
    bad(
        &["a.csv", "--m", "0"],
        &["--m: a Wöhler slope must be a positive number, found 0"],
    );
    bad(
        &["a.csv", "--m", "3,3"],
        &["--m: the slope 3 is given twice"],
    );
    bad(
        &["a.csv", "--neq", "0"],
        &["--neq: the equivalent number of cycles must be a positive number, found 0"],
    );
    bad(
        &["a.csv", "--channels", "y"],
        &["`y` is not a channel of a.csv (its channels: `x`)"],
    );
    bad(&["missing.csv"], &["cannot read missing.csv"]);
    std::fs::write(d.join("nan.csv"), "t,x\n0,1\n1,nan\n").unwrap();
    bad(
        &["nan.csv"],
        &["no channel has a value at every time: nan.csv: x has no value in 1 of its 2 rows"],
    );
    bad(
        &["nan.csv", "--channels", "x"],
        &["--channels: nan.csv: x has no value in 1 of its 2 rows (an empty cell or NaN; the first at data row 2, t = 1)"],
    );
    std::fs::write(d.join("inf.csv"), "t,x\n0,1\n1,-inf\n").unwrap();
    bad(&["inf.csv"], &["inf.csv, line 3: x is -inf"]);
    // Never over an input.
    std::fs::create_dir_all(d.join("o")).unwrap();
    std::fs::copy(d.join("a.csv"), d.join("o/fatigue.csv")).unwrap();
    assert_clean_error(
        &awp(&["fatigue", "o/fatigue.csv", "--out", "o"], &d),
        &["is one of the inputs"],
    );
}

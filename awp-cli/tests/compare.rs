//! `awp compare` from the command line: a run against itself, a scaled,
//! a shifted and a coarser copy, the reference curb solution, a map file
//! in an export's names and units, and every mistake a clean error.

mod common;

use std::path::Path;

use common::{assert_clean_error, awp, models, scratch, stderr};
use serde_json::Value;

/// Runs `awp compare ARGS` in `d` and reads the compare.json it wrote
/// into `out`.
fn compared(d: &Path, args: &[&str], out: &str) -> Value {
    let mut all = vec!["compare"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", out, "--iso-rate", "1000"]);
    let o = awp(&all, d);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join(out).join("compare.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// A curb run of `t_end` s into `d/run`.
fn curb_run(d: &Path, t_end: &str) {
    let s = std::fs::read_to_string(d.join("curb.json"))
        .unwrap()
        .replace("\"t_end\": 5.0", &format!("\"t_end\": {t_end}"));
    std::fs::write(d.join("run.json"), s).unwrap();
    let o = awp(&["simulate", "run.json", "--out", "run", "--no-plots"], d);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// `d/run/timeseries.csv` with every value of the columns other than
/// `t` mapped by `f(t, column, value)` and rows kept by `keep(row)`.
fn rewritten(
    d: &Path,
    name: &str,
    f: impl Fn(f64, &str, f64) -> f64,
    keep: impl Fn(usize) -> bool,
) {
    let text = std::fs::read_to_string(d.join("run/timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut out = header.join(",") + "\n";
    for (_, line) in lines.enumerate().filter(|(i, _)| keep(*i)) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let row: Vec<String> = v
            .iter()
            .zip(&header)
            .map(|(x, h)| if *h == "t" { *x } else { f(v[0], h, *x) }.to_string())
            .collect();
        out += &(row.join(",") + "\n");
    }
    std::fs::write(d.join(name), out).unwrap();
}

#[test]
fn a_run_against_itself_has_no_error_and_rates_one() {
    let d = scratch("cmp-self");
    curb_run(&d, "1.5");
    let c = compared(&d, &["run", "run/timeseries.csv"], "self");
    let f = &c["F_fl"];
    assert_eq!(f["rmse"], 0.0);
    assert_eq!(f["nrmse"], 0.0);
    assert_eq!(f["r2"], 1.0);
    assert_eq!(f["sprague_geers"]["M"], 0.0);
    assert_eq!(f["sprague_geers"]["P"], 0.0);
    for k in ["corridor", "phase", "magnitude", "slope", "rating"] {
        assert_eq!(f["iso18571"][k], 1.0, "{k}");
    }
    assert_eq!(f["samples"], 1501);
    // Every channel of the run but the time, and the overlays.
    let names: Vec<&String> = c.as_object().unwrap().keys().collect();
    assert!(
        names.len() > 20 && !names.iter().any(|n| *n == "t"),
        "{names:?}"
    );
    assert!(d.join("self/overlay_F_fl.png").is_file());
    let csv = std::fs::read_to_string(d.join("self/compare.csv")).unwrap();
    assert_eq!(csv.lines().count(), names.len() + 1);
}

#[test]
fn a_run_off_the_ground_is_compared_and_counted_without_its_undefined_channels() {
    let d = scratch("cmp-drop");
    // Dropped from 0.3 m: no tyre carries load at first, so the centre of
    // pressure and the stability margin are empty cells there.
    let s = std::fs::read_to_string(d.join("curb.json"))
        .unwrap()
        .replace("\"t_end\": 5.0", "\"t_end\": 1.0")
        .replace(
            "\"start\": \"static_equilibrium\"",
            r#""start": {"q": [0.3, 0, 0, 0, 0], "q_dot": [0, 0, 0, 0, 0]}"#,
        );
    std::fs::write(d.join("drop.json"), s).unwrap();
    let o = awp(
        &["simulate", "drop.json", "--out", "drop", "--no-plots"],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let c = compared(&d, &["drop", "drop/timeseries.csv"], "c");
    assert!(
        c.get("F_fl").is_some() && c.get("pin_f_Fy").is_some(),
        "{c}"
    );
    assert!(
        c.get("cop_x").is_none() && c.get("stability_margin").is_none(),
        "{c}"
    );
    let o = awp(
        &["compare", "drop", "drop/timeseries.csv", "--out", "c2"],
        &d,
    );
    assert!(
        stderr(&o).contains("note: not compared: drop/timeseries.csv: cop_x has no value in"),
        "{}",
        stderr(&o)
    );
    let o = awp(&["fatigue", "drop", "--out", "f"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o)
        .contains("note: not counted: drop/timeseries.csv: stability_margin has no value in"));
    let f: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("f/fatigue.json")).unwrap()).unwrap();
    assert!(f.get("F_fl").is_some() && f.get("cop_z").is_none(), "{f}");
    // Asked for by name, such a channel is an error that says why.
    refused(
        &d,
        &["drop", "drop/timeseries.csv", "--channels", "cop_x"],
        &["--channels: drop/timeseries.csv: cop_x has no value in"],
    );
}

#[test]
fn a_scaled_copy_has_sprague_geers_m_of_a_tenth_and_no_phase_error() {
    let d = scratch("cmp-scaled");
    curb_run(&d, "1.5");
    // The run is 1.1 × the reference: the reference is the run / 1.1.
    rewritten(&d, "scaled.csv", |_, _, x| x / 1.1, |_| true);
    let c = compared(
        &d,
        &["run", "scaled.csv", "--channels", "F_fl,M_f", "--no-plots"],
        "s",
    );
    for ch in ["F_fl", "M_f"] {
        let sg = &c[ch]["sprague_geers"];
        assert!(
            (sg["M"].as_f64().unwrap() - 0.1).abs() < 1e-12,
            "{ch}: {sg}"
        );
        assert!(sg["P"].as_f64().unwrap() < 1e-7, "{ch}: {sg}");
    }
    assert_eq!(c.as_object().unwrap().len(), 2);
    assert!(!d.join("s/overlay_F_fl.png").exists());
}

#[test]
fn a_time_shifted_copy_gets_the_phase_score_its_formula_gives() {
    let d = scratch("cmp-shift");
    curb_run(&d, "2");
    // The reference leads by 40 ms: its row i is the run's row i + 40.
    let text = std::fs::read_to_string(d.join("run/timeseries.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut out = lines[0].to_string() + "\n";
    for i in 1..lines.len() - 40 {
        let (t, _) = lines[i].split_once(',').unwrap();
        let (_, rest) = lines[i + 40].split_once(',').unwrap();
        out += &format!("{t},{rest}\n");
    }
    std::fs::write(d.join("lead.csv"), out).unwrap();
    let c = compared(
        &d,
        &["run", "lead.csv", "--channels", "F_fl", "--no-plots"],
        "p",
    );
    let iso = &c["F_fl"]["iso18571"];
    // 1961 common samples at 1 kHz (0 to 1.960 s): shift 40, limit 0.2·1961.
    assert_eq!(c["F_fl"]["samples"], 1961);
    assert!(
        (iso["shift_s"].as_f64().unwrap() - 0.040).abs() < 1e-12,
        "{iso}"
    );
    let limit = 0.2 * 1961.0;
    let expected = (limit - 40.0) / limit;
    assert!(
        (iso["phase"].as_f64().unwrap() - expected).abs() < 1e-12,
        "{iso}"
    );
}

#[test]
fn a_reference_at_100_hz_against_a_run_at_1_khz() {
    let d = scratch("cmp-100hz");
    curb_run(&d, "1.5");
    rewritten(&d, "coarse.csv", |_, _, x| x, |i| i % 10 == 0);
    let c = compared(&d, &["run", "coarse.csv", "--no-plots"], "c");
    let y = &c["y"];
    assert_eq!(y["samples"], 1501);
    // Interpolating a 100 Hz copy: a small error, not none; peaks of the
    // copy at its own samples.
    let nrmse = y["nrmse"].as_f64().unwrap();
    assert!(nrmse > 0.0 && nrmse < 1e-2, "{y}");
    assert!(y["iso18571"]["rating"].as_f64().unwrap() > 0.9, "{y}");
}

#[test]
fn awps_curb_run_against_the_reference_solution() {
    let d = scratch("cmp-ref");
    let o = awp(&["simulate", "curb.json", "--out", "run", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = models().join("medium_awp/reference/curb_timeseries.csv");
    let c = compared(&d, &["run", reference.to_str().unwrap(), "--no-plots"], "r");
    let channels = c.as_object().unwrap();
    assert_eq!(channels.len(), 26, "{:?}", channels.keys());
    for (name, x) in channels {
        assert!(x["nrmse"].as_f64().unwrap() < 1e-6, "{name}: {x}");
        assert!(x["r2"].as_f64().unwrap() > 1.0 - 1e-9, "{name}: {x}");
        assert!(
            x["iso18571"]["rating"].as_f64().unwrap() > 0.999,
            "{name}: {x}"
        );
    }
}

#[test]
fn a_map_renames_and_scales_an_exports_columns() {
    let d = scratch("cmp-map");
    // Past the curb's first contact (t ≈ 1.1 s): before it the machine is
    // at rest and every channel constant, with no range to scale by.
    curb_run(&d, "1.5");
    // An export in ms and kN, the force along the opposite axis.
    let text = std::fs::read_to_string(d.join("run/timeseries.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let (kt, kf) = (0, header.iter().position(|h| *h == "pin_f_Fy").unwrap());
    let mut out = "\"TIME\",\"JOINT_3.FY\"\n".to_string();
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        out += &format!("{},{}\n", v[kt] * 1000.0, -v[kf] / 1000.0);
    }
    std::fs::write(d.join("adams.csv"), out).unwrap();
    std::fs::write(
        d.join("map.json"),
        r#"{"JOINT_3.FY": {"channel": "pin_f_Fy", "scale": -1000.0}, "TIME": {"scale": 0.001}}"#,
    )
    .unwrap();
    let c = compared(&d, &["run", "adams.csv", "--map", "map.json"], "m");
    let f = &c["pin_f_Fy"];
    assert!(f["nrmse"].as_f64().unwrap() < 1e-12, "{f}");
    assert_eq!(f["samples"], 1501);
    assert!(d.join("m/overlay_pin_f_Fy.png").is_file());
    // Without the map nothing matches, and the message says so.
    assert_clean_error(
        &awp(&["compare", "run", "adams.csv", "--out", "n"], &d),
        &[
            "no channel is in both",
            "adams.csv has `JOINT_3.FY`",
            "a map file can rename",
        ],
    );
}

/// `awp compare ARGS --out x` in `d` is a clean error saying `says`, and
/// writes nothing.
fn refused(d: &Path, args: &[&str], says: &[&str]) {
    let mut all = vec!["compare"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--out", "x"]);
    assert_clean_error(&awp(&all, d), says);
    assert!(!d.join("x").exists(), "{args:?} wrote x");
}

#[test]
fn every_mistake_in_a_file_is_a_clean_error_and_writes_nothing() {
    let d = scratch("cmp-bad");
    curb_run(&d, "0.5");
    let bad = |args: &[&str], says: &[&str]| refused(&d, args, says);
    bad(&["run", "missing.csv"], &["cannot read missing.csv"]);
    std::fs::write(d.join("nan.csv"), "t,F_fl\n0,1\n0.1,NaN\n").unwrap();
    bad(
        &["run", "nan.csv"],
        &["no channel in both has a value at every time: nan.csv: F_fl has no value in 1 of its 2 rows (an empty cell or NaN; the first at data row 2, t = 0.1)"],
    );
    std::fs::write(d.join("inf.csv"), "t,F_fl\n0,1\n0.1,inf\n").unwrap();
    bad(
        &["run", "inf.csv"],
        &["inf.csv, line 3: F_fl is inf: every value must be a finite number or an empty cell"],
    );
    std::fs::write(d.join("back.csv"), "t,F_fl\n0,1\n0.2,1\n0.1,1\n").unwrap();
    bad(
        &["run", "back.csv"],
        &["back.csv, line 4: the time 0.1 is earlier than the row before it (0.2)"],
    );
    std::fs::write(d.join("later.csv"), "t,F_fl\n7,1\n8,1\n").unwrap();
    bad(
        &["run", "later.csv"],
        &["do not overlap", "later.csv covers 7 to 8 s"],
    );
    std::fs::write(d.join("one.csv"), "t\n0\n").unwrap();
    bad(
        &["run", "one.csv"],
        &["one.csv: line 1: expected the time and at least one channel"],
    );
}

#[test]
fn every_mistake_in_the_options_or_the_map_is_a_clean_error_and_writes_nothing() {
    let d = scratch("cmp-bad-options");
    curb_run(&d, "0.5");
    let bad = |args: &[&str], says: &[&str]| refused(&d, args, says);
    std::fs::write(d.join("ok.csv"), "t,F_fl\n0,1\n0.5,1\n").unwrap();
    bad(
        &["run", "ok.csv", "--channels", "M_f"],
        &["`M_f` is in the run but not the reference"],
    );
    bad(
        &["run", "ok.csv", "--iso-rate", "0"],
        &["positive number of Hz, found 0"],
    );
    bad(
        &["run", "ok.csv", "--iso-rate", "1e9"],
        &["takes more than 100000 samples; at most 199998 Hz does"],
    );
    std::fs::write(d.join("map.json"), r#"{"F_fl": {"scale": "big"}}"#).unwrap();
    bad(
        &["run", "ok.csv", "--map", "map.json"],
        &["map.json: at `F_fl.scale`"],
    );
    std::fs::write(d.join("map.json"), r#"{"F_fl": {"sclae": 2}}"#).unwrap();
    bad(&["run", "ok.csv", "--map", "map.json"], &["map.json: at `F_fl.sclae`: unknown field `sclae`, expected one of `channel`, `scale`, `offset`"]);
    // The time's own keys are named by their paths.
    std::fs::write(d.join("map.json"), r#"{"t": {"scale": -0.001}}"#).unwrap();
    bad(
        &["run", "ok.csv", "--map", "map.json"],
        &["map.json: at `t.scale`: a negative time scale turns time back"],
    );
    std::fs::write(d.join("map.json"), r#"{"t": {"channel": "F_fl"}}"#).unwrap();
    bad(
        &["run", "ok.csv", "--map", "map.json"],
        &["map.json: at `t.channel`: the time column is not compared with a channel"],
    );
    std::fs::write(d.join("dup.csv"), "t,F_fl\n0,1\n0.2,1\n0.2,2\n").unwrap();
    bad(
        &["run", "dup.csv"],
        &["dup.csv, line 4: the time 0.2 repeats the row before's"],
    );
    std::fs::write(d.join("twice.csv"), "t,F_fl,F_fl\n0,1,1\n").unwrap();
    bad(
        &["run", "twice.csv"],
        &["twice.csv: line 1: `F_fl` is the name of columns 2 and 3"],
    );
    // Lines ended by a carriage return alone read as one line.
    std::fs::write(d.join("cr.csv"), "t,F_fl\r0,1\r0.5,1\r").unwrap();
    bad(
        &["run", "cr.csv"],
        &["cr.csv: line 1: its lines end with a carriage return alone: awp reads lines ended by a line feed (\\n or \\r\\n)"],
    );
    std::fs::write(d.join("crlf.csv"), "t,F_fl\r\n0,1\r\n0.5,1\r\n").unwrap();
    let o = awp(&["compare", "run", "crlf.csv", "--out", "crlf"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::write(d.join("semi.csv"), "t;F_fl\n0;1\n").unwrap();
    bad(&["run", "semi.csv"], &["it looks separated by `;`"]);
    std::fs::write(d.join("map.json"), r#"{"F_fl": {"scale": 1e308}}"#).unwrap();
    std::fs::write(d.join("big.csv"), "t,F_fl\n0,10\n0.5,1\n").unwrap();
    bad(
        &["run", "big.csv", "--map", "map.json"],
        &["big.csv, data row 1 after the map map.json: F_fl is inf"],
    );
    // A truncated results folder is refused as `awp plot` refuses it.
    let csv = std::fs::read_to_string(d.join("run/timeseries.csv")).unwrap();
    let cut: Vec<&str> = csv.lines().take(100).collect();
    std::fs::write(d.join("run/timeseries.csv"), cut.join("\n") + "\n").unwrap();
    bad(
        &["run", "ok.csv"],
        &["99 rows, but its summary.json says the run wrote 501"],
    );
    // A target in the way: nothing written.
    std::fs::write(d.join("run/timeseries.csv"), &csv).unwrap();
    std::fs::create_dir_all(d.join("y/compare.json")).unwrap();
    assert_clean_error(
        &awp(&["compare", "run", "ok.csv", "--out", "y"], &d),
        &["compare.json"],
    );
    assert!(!d.join("y/compare.csv").exists());
}

#[test]
fn results_never_replace_an_input_and_stale_overlays_go() {
    let d = scratch("cmp-inputs");
    curb_run(&d, "0.5");
    std::fs::create_dir_all(d.join("o")).unwrap();
    std::fs::copy(d.join("run/timeseries.csv"), d.join("o/compare.csv")).unwrap();
    let before = std::fs::read(d.join("o/compare.csv")).unwrap();
    assert_clean_error(
        &awp(
            &[
                "compare",
                "run",
                "o/compare.csv",
                "--out",
                "o",
                "--iso-rate",
                "1000",
            ],
            &d,
        ),
        &["o/compare.csv is one of the inputs", "choose another --out"],
    );
    assert_eq!(std::fs::read(d.join("o/compare.csv")).unwrap(), before);
    // A second comparison of fewer channels removes the first's overlays.
    let args = |ch: &'static str| {
        [
            "compare",
            "run",
            "run/timeseries.csv",
            "--out",
            "p",
            "--iso-rate",
            "1000",
            "--channels",
            ch,
        ]
    };
    let o = awp(&args("F_fl,M_f"), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("p/overlay_M_f.png").is_file());
    let o = awp(&args("F_fl"), &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!d.join("p/overlay_M_f.png").exists());
    assert!(d.join("p/overlay_F_fl.png").is_file());
    assert!(String::from_utf8_lossy(&o.stdout).contains("removed p/overlay_M_f.png"));
}

#[test]
fn a_long_channel_name_gets_a_short_figure_name() {
    let d = scratch("cmp-long");
    let long = "x".repeat(300);
    std::fs::write(d.join("a.csv"), format!("t,{long}\n0,1\n0.5,2\n1,0\n")).unwrap();
    let o = awp(&["compare", "a.csv", "a.csv", "--iso-rate", "1000"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let figure = d.join(format!("a_compare/overlay_{}.png", "x".repeat(120)));
    assert!(figure.is_file());
}

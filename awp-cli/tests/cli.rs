//! The `awp` binary end to end: the happy paths, and every kind of bad
//! input giving one clear message on stderr, a non-zero exit, no panic
//! and nothing half-written.

mod common;

use std::process::Command;

use common::{assert_clean_error, awp, scratch, stderr};

#[test]
fn simulate_writes_results_and_plots() {
    let d = scratch("ok");
    let o = awp(&["simulate", "curb.json", "--out", "out"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    for f in [
        "timeseries.csv",
        "summary.json",
        "coordinates.png",
        "tyre_forces.png",
        "pin_reactions.png",
        "element_moments.png",
    ] {
        assert!(d.join("out").join(f).exists(), "{f}");
    }
    let csv = std::fs::read_to_string(d.join("out/timeseries.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(header.starts_with("t,y,phi,theta,alpha_f,alpha_r,y_dot,phi_dot,theta_dot,alpha_f_dot,alpha_r_dot,F_fl,F_fr,F_rl,F_rr,M_f,M_r,pin_f_Fx,pin_f_Fy,pin_f_Fz,pin_f_My,pin_f_Mz,pin_r_Fx,pin_r_Fy,pin_r_Fz,pin_r_My,pin_r_Mz"));
    assert_eq!(csv.lines().count(), 5002);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
            .unwrap();
    assert!(s["statistics"]["steps"].as_u64().unwrap() > 100);
    assert!(s["lift_off"]["F_fl"].as_array().unwrap().len() >= 2);
    assert!(s["channels"]["F_fl"]["max"].as_f64().unwrap() > 60000.0);
    // What each element acts on, from the model, for the legends.
    assert_eq!(
        s["layout"]["element_bodies"],
        serde_json::json!([["M_f", "pin_f: sm–fa"], ["M_r", "pin_r: sm–ra"]])
    );
    // PNGs are PNGs.
    let png = std::fs::read(d.join("out/tyre_forces.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // Redraw, and compare with itself.
    let o = awp(&["plot", "out", "--compare", "out/timeseries.csv"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("out/compare_tyre_forces.png").exists());
}

#[test]
fn equilibrium_modes_inspect_equations_models() {
    let d = scratch("analyses");
    let o = awp(&["equilibrium", "medium_awp.json"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["q"]["y"].as_f64().unwrap() + 0.036517001593772).abs() < 1e-12);
    assert!((v["pin_reactions"]["pin_f"]["Fy"].as_f64().unwrap() + 37580.0845801).abs() < 1e-3);
    let o = awp(&["equilibrium", "curb.json", "--table"], &d);
    assert!(String::from_utf8_lossy(&o.stdout).contains("F_fl"));
    let o = awp(&["modes", "medium_awp.json"], &d);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!((v["undamped"][0]["frequency_hz"].as_f64().unwrap() - 1.93257972).abs() < 1e-6);
    assert_eq!(v["damped"].as_array().unwrap().len(), 5);
    // The linearised M, C, K: M the total mass first, K symmetric here
    // (the tyres' and the cylinders' forces derive from a potential),
    // K_yy the four tyres' stiffness 4·6e5 N/m.
    let lin = &v["linearized"];
    assert_eq!(lin["coordinates"][0], "y");
    assert_eq!(lin["M"][0][0].as_f64().unwrap(), 8870.0);
    let k = |i: usize, j: usize| lin["K"][i][j].as_f64().unwrap();
    assert!((k(0, 0) - 2.4e6).abs() < 1e-6, "{}", k(0, 0));
    assert!((k(1, 3) - k(3, 1)).abs() <= 1e-9 * k(1, 3).abs());
    assert_eq!(lin["C"].as_array().unwrap().len(), 5);
    let o = awp(&["modes", "medium_awp.json", "--table"], &d);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("35.99"));
    assert!(
        table.contains("[M]{x''} + [C]{x'} + [K]{x} = {F}"),
        "{table}"
    );
    // inspect at the design pose: M(0)[0][0] is the total mass.
    std::fs::write(
        d.join("state.json"),
        r#"{"t": 0.0, "q": [0, 0, 0, 0, 0], "q_dot": [0, 0, 0, 0, 0]}"#,
    )
    .unwrap();
    let o = awp(&["inspect", "medium_awp.json", "--state", "state.json"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["M"][0][0].as_f64().unwrap(), 8870.0);
    assert!((v["h"][0].as_f64().unwrap() - 8870.0 * 9.81).abs() < 1e-6);
    // Tyres exactly touching: no force; the machine starts to fall at g.
    assert!((v["q_ddot"][0].as_f64().unwrap() + 9.81).abs() < 0.5);
    let o = awp(&["equations", "medium_awp", "--format", "latex"], &d);
    assert!(String::from_utf8_lossy(&o.stdout).contains("\\begin{align*}"));
    let o = awp(&["models"], &d);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("medium_awp")
            && text.contains("compact_awp")
            && text.contains("alpha_f (rad)")
    );
}

#[test]
fn missing_file() {
    let d = scratch("missing");
    assert_clean_error(
        &awp(&["simulate", "nope.json"], &d),
        &["cannot read nope.json"],
    );
    std::fs::write(
        d.join("s.json"),
        std::fs::read_to_string(d.join("curb.json"))
            .unwrap()
            .replace("medium_awp.json", "gone.json"),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "s.json"], &d),
        &["cannot read gone.json"],
    );
}

#[test]
fn a_key_given_twice_names_line_and_column() {
    // Inside the scenario and inside the parameter file it names.
    let d = scratch("twice");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    std::fs::write(
        d.join("twice.json"),
        curb.replace("\"speed\": 1.5,", "\"speed\": 1.5,\n  \"speed\": 15,"),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "twice.json", "--out", "out"], &d),
        &["twice.json: malformed JSON at line 5, column 9: the key `speed` is given twice"],
    );
    assert!(!d.join("out").exists());
    // The integrator's settings are read by key, not as one buffered
    // enum: a wrong value names its own key.
    let integrator =
        r#""integrator": { "method": "dormand_prince", "rtol": 1e-6, "atol": "tight" },"#;
    std::fs::write(
        d.join("i.json"),
        curb.replace("\"t_end\": 5.0,", &format!("\"t_end\": 5.0, {integrator}")),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "i.json"], &d),
        &["i.json: at `integrator.atol`: invalid type: string \"tight\", expected a number"],
    );
    // An array of the values is not the object of settings.
    let array = r#""integrator": ["rk4", null, null, null, 1e-3],"#;
    std::fs::write(
        d.join("a.json"),
        curb.replace("\"t_end\": 5.0,", &format!("\"t_end\": 5.0, {array}")),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "a.json"], &d),
        &["a.json: at `integrator`: invalid type: sequence, expected an object of settings"],
    );
    // A fixed step that would take billions of steps is refused up front.
    let tiny = r#""integrator": {"method": "rk4", "step": 1e-9},"#;
    std::fs::write(
        d.join("k.json"),
        curb.replace("\"t_end\": 5.0,", &format!("\"t_end\": 5.0, {tiny}")),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "k.json"], &d),
        &["k.json: invalid settings: at `integrator`: `step` 1e-9 s takes 5000000000 steps over `t_end` 5 s, more than the 1e8 a run may take"],
    );
    let params = std::fs::read_to_string(d.join("medium_awp.json")).unwrap();
    std::fs::write(
        d.join("medium_awp.json"),
        params.replacen("\"g\":", "\"g\": 9.81, \"g\":", 1),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["equilibrium", "medium_awp.json"], &d),
        &[
            "medium_awp.json: malformed JSON at line",
            "the key `g` is given twice",
        ],
    );
}

#[test]
fn a_bad_start_says_what_a_start_is() {
    let d = scratch("start");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    std::fs::write(
        d.join("s.json"),
        curb.replace("\"static_equilibrium\"", "{\"q\": [0, \"x\"]}"),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "s.json"], &d),
        &["s.json: at `start`: \"static_equilibrium\" or a state {\"q\": [numbers, one per coordinate]"],
    );
}

#[test]
fn malformed_json_names_line_and_column() {
    let d = scratch("malformed");
    std::fs::write(
        d.join("bad.json"),
        "{\n  \"model\": \"medium_awp\",\n  \"speed\" 1.5\n}\n",
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "bad.json"], &d),
        &["bad.json: malformed JSON at line 3, column 11"],
    );
}

#[test]
fn wrong_or_missing_keys_name_the_json_path() {
    let d = scratch("keys");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    std::fs::write(
        d.join("a.json"),
        curb.replace("\"H\": 0.10", "\"H\": \"high\""),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "a.json"], &d),
        &["a.json: at `road.left`: `H`: invalid type: string \"high\", expected a number"],
    );
    std::fs::write(
        d.join("k.json"),
        curb.replace("\"type\": \"curb\"", "\"type\": \"kerb\""),
    )
    .unwrap();
    assert_clean_error(&awp(&["simulate", "k.json"], &d), &["k.json: at `road.left`: `type`: unknown road profile `kerb`, expected one of flat, curb"]);
    std::fs::write(d.join("w.json"), curb.replace(", \"W\": 0.50", "")).unwrap();
    assert_clean_error(
        &awp(&["simulate", "w.json"], &d),
        &["w.json: at `road.left`: missing field `W` of a `curb` profile"],
    );
    std::fs::write(d.join("b.json"), curb.replace("\"t_end\": 5.0,", "")).unwrap();
    assert_clean_error(
        &awp(&["simulate", "b.json"], &d),
        &["b.json", "missing field `t_end`"],
    );
    std::fs::write(d.join("c.json"), curb.replace("\"speed\"", "\"sped\"")).unwrap();
    assert_clean_error(
        &awp(&["simulate", "c.json"], &d),
        &["c.json", "unknown field `sped`"],
    );
    let params = std::fs::read_to_string(d.join("medium_awp.json")).unwrap();
    std::fs::write(
        d.join("medium_awp.json"),
        params.replace("\"k_t\": 6.0e5", "\"k_t\": [6.0e5]"),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "curb.json"], &d),
        &["medium_awp.json: at `tyre.k_t`", "expected a number"],
    );
}

#[test]
fn unknown_model_lists_the_known_ones() {
    let d = scratch("model");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    std::fs::write(
        d.join("s.json"),
        curb.replace("\"model\": \"medium_awp\"", "\"model\": \"big_awp\""),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "s.json"], &d),
        &[
            "unknown model `big_awp`",
            "boom_awp, boom_awp_flex, compact_awp, luffing_awp, medium_awp, medium_awp_cylinders",
        ],
    );
    assert_clean_error(
        &awp(&["equations", "big_awp"], &d),
        &["unknown model `big_awp`"],
    );
}

#[test]
fn non_physical_values_name_the_parameter() {
    let d = scratch("physics");
    let params = std::fs::read_to_string(d.join("medium_awp.json")).unwrap();
    std::fs::write(
        d.join("medium_awp.json"),
        params
            .replace("\"R_0\": 0.50", "\"R_0\": -0.5")
            .replace("\"mass\": 450.0", "\"mass\": -450.0"),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "curb.json", "--out", "out"], &d),
        &[
            "parameter `fa.mass`: must be > 0, got -450",
            "parameter `tyre.R_0`: must be > 0, got -0.5",
        ],
    );
    assert!(!d.join("out").exists(), "nothing written");
    std::fs::write(
        d.join("medium_awp.json"),
        params.replace(
            "[[6000.0, -800.0, 0.0], [-800.0, 14000.0, 0.0], [0.0, 0.0, 12000.0]]",
            "[[6000.0, -800.0, 0.0], [-800.0, -14000.0, 0.0], [0.0, 0.0, 12000.0]]",
        ),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["equilibrium", "medium_awp.json"], &d),
        &["parameter `sm.inertia`", "positive definite"],
    );
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    std::fs::write(d.join("medium_awp.json"), &params).unwrap();
    std::fs::write(d.join("s.json"), curb.replace("\"L\": 0.10", "\"L\": 0.0")).unwrap();
    assert_clean_error(
        &awp(&["simulate", "s.json"], &d),
        &["s.json: at `road.left`", "`L`"],
    );
    std::fs::write(
        d.join("s.json"),
        curb.replace("\"t_end\": 5.0", "\"t_end\": -1"),
    )
    .unwrap();
    assert_clean_error(&awp(&["simulate", "s.json"], &d), &["`t_end` must be > 0"]);
}

#[test]
fn bad_road_csv_names_file_and_line() {
    let d = scratch("csv");
    std::fs::write(d.join("road.csv"), "distance,height\n0,0\n1,0.01\n2,abc\n").unwrap();
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let s = curb.replace(
        "{ \"type\": \"curb\", \"H\": 0.10, \"L\": 0.10, \"W\": 0.50, \"xi_0\": 2.75 }",
        "{ \"type\": \"measured\", \"file\": \"road.csv\" }",
    );
    assert!(s.contains("measured"));
    std::fs::write(d.join("s.json"), s).unwrap();
    assert_clean_error(
        &awp(&["simulate", "s.json"], &d),
        &["road.csv, line 4: expected numbers"],
    );
    // A per-wheel time history with a bad line.
    std::fs::write(d.join("fl.csv"), "t,h\n0,0\n1,x\n").unwrap();
    let s = curb.replace("\"right\": { \"type\": \"flat\" }", "\"right\": { \"type\": \"flat\" },\n    \"wheels\": { \"F_fl\": { \"type\": \"time_history\", \"file\": \"fl.csv\" } }");
    std::fs::write(d.join("t.json"), s).unwrap();
    assert_clean_error(
        &awp(&["simulate", "t.json"], &d),
        &["t.json: at `road.wheels.F_fl`: fl.csv, line 3: expected numbers"],
    );
    // A missing one is named with the scenario and the key that names it.
    std::fs::remove_file(d.join("fl.csv")).unwrap();
    assert_clean_error(
        &awp(&["simulate", "t.json"], &d),
        &["t.json: at `road.wheels.F_fl`: fl.csv: No such file"],
    );
}

#[test]
fn unwritable_output_directory() {
    let d = scratch("unwritable");
    std::fs::write(d.join("blocker"), "a file where a directory should be").unwrap();
    assert_clean_error(
        &awp(&["simulate", "curb.json", "--out", "blocker/out"], &d),
        &["cannot create the output directory blocker/out"],
    );
}

#[test]
fn results_never_replace_the_files_a_run_reads() {
    let d = scratch("inputs");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let short = curb.replace("\"t_end\": 5.0", "\"t_end\": 0.2");
    // A scenario named as a result, a road file named as one, a sweep
    // and a load-case file in their own output folder.
    std::fs::write(d.join("summary.json"), &short).unwrap();
    let mut measured: serde_json::Value = serde_json::from_str(&short).unwrap();
    measured["road"]["right"] = serde_json::json!({"type": "measured", "file": "timeseries.csv"});
    std::fs::write(d.join("m.json"), measured.to_string()).unwrap();
    std::fs::write(d.join("timeseries.csv"), "x,h\n-50,0\n0,0\n50,0.01\n").unwrap();
    std::fs::write(d.join("short.json"), &short).unwrap();
    std::fs::write(
        d.join("sweep.json"),
        r#"{"base": "short.json", "vary": {"speed": {"values": [1.0]}}}"#,
    )
    .unwrap();
    std::fs::write(
        d.join("cases.csv"),
        r#"{"base": "short.json", "cases": {"a": {}}}"#,
    )
    .unwrap();
    let before = |f: &str| std::fs::read(d.join(f)).unwrap();
    let kept: Vec<(&str, Vec<u8>)> = ["summary.json", "timeseries.csv", "sweep.json", "cases.csv"]
        .into_iter()
        .map(|f| (f, before(f)))
        .collect();
    for (args, input) in [
        (
            &["simulate", "summary.json", "--out", "."][..],
            "summary.json",
        ),
        (
            &["simulate", "m.json", "--out", ".", "--no-plots"][..],
            "timeseries.csv",
        ),
        (&["sweep", "sweep.json", "--out", "."][..], "sweep.json"),
        (&["loadcases", "cases.csv", "--out", "."][..], "cases.csv"),
    ] {
        assert_clean_error(
            &awp(args, &d),
            &[&format!("./{input} is one of the inputs: writing the results there would replace it; choose another --out")],
        );
    }
    for (f, contents) in kept {
        assert_eq!(before(f), contents, "{f}");
    }
    // Elsewhere the same runs write their results.
    let o = awp(&["simulate", "m.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[cfg(unix)]
#[test]
fn a_folder_that_cannot_be_written_is_refused_before_any_case_runs() {
    let d = scratch("read-only");
    let ro = d.join("ro");
    std::fs::create_dir(&ro).unwrap();
    let mut perms = std::fs::metadata(&ro).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perms, 0o555);
    std::fs::set_permissions(&ro, perms).unwrap();
    // Root writes into a read-only folder: sysfs's top refuses even root.
    let out = match std::fs::write(ro.join("x"), "").is_ok() {
        false => "ro",
        true if std::path::Path::new("/sys").is_dir() => "/sys",
        true => {
            eprintln!("skipped: this user writes into a read-only folder, and there is no /sys");
            return;
        }
    };
    std::fs::write(
        d.join("s.json"),
        r#"{"base": "curb.json", "vary": {"speed": {"values": [150.0, 200.0]}}}"#,
    )
    .unwrap();
    // Refused by the folder's check before the cases run: every case
    // would fail (no machine drives at 150 m/s), and that would be the
    // error had they run first.
    let o = awp(&["sweep", "s.json", "--out", out], &d);
    assert_clean_error(&o, &[&format!("cannot write into {out}: ")]);
    assert!(!stderr(&o).contains("every case failed"), "{}", stderr(&o));
}

#[test]
fn inspect_state_with_the_wrong_size() {
    let d = scratch("state");
    std::fs::write(d.join("state.json"), r#"{"t": 0.0, "q": [0, 0, 0]}"#).unwrap();
    assert_clean_error(
        &awp(&["inspect", "medium_awp.json", "--state", "state.json"], &d),
        &["state.json: at `q`: expected 5 values"],
    );
}

#[test]
fn random_roads_bumps_and_time_histories_through_the_command_line() {
    let d = scratch("roads");
    let mut rr = String::from("t,h,hdot\n");
    for k in 0..=300 {
        let t = k as f64 * 0.01;
        let w = 2.0 * std::f64::consts::PI;
        rr.push_str(&format!(
            "{t},{},{}\n",
            0.02 * (w * t).sin(),
            0.02 * w * (w * t).cos()
        ));
    }
    std::fs::write(d.join("rr.csv"), rr).unwrap();
    std::fs::write(
        d.join("roads.json"),
        r#"{"model": "medium_awp", "parameters": "medium_awp.json", "speed": 2.0,
            "road": {"left": {"type": "iso8608", "class": "C", "seed": 4, "length": 20.0, "xi_0": 2.0},
                     "right": {"type": "bump", "H": 0.05, "L": 0.5, "xi_0": 3.0},
                     "wheels": {"F_rr": {"type": "time_history", "file": "rr.csv"}}},
            "start": "static_equilibrium", "t_end": 3.0, "output_rate_hz": 200,
            "integrator": {"method": "sdirk4", "rtol": 1e-6, "atol": 1e-8}}"#,
    )
    .unwrap();
    let o = awp(
        &["simulate", "roads.json", "--out", "out", "--no-plots"],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("out/summary.json")).unwrap())
            .unwrap();
    // The rear right wheel follows its 2 cm, 1 Hz time history from t = 0.
    let rr = &s["channels"]["F_rr"];
    assert!(
        rr["max"].as_f64().unwrap() - rr["min"].as_f64().unwrap() > 5000.0,
        "{rr}"
    );
    // The bump reaches the front right wheel at (3.0 − 1.25)/2 s.
    assert!(s["channels"]["F_fr"]["t_max"].as_f64().unwrap() > 0.87);
    assert_eq!(s["integrator"]["method"], "sdirk4");
    // The rates' tolerance the run used is written out, left to its
    // default (the same number as atol) in the scenario.
    assert_eq!(s["integrator"]["atol_rate"], s["integrator"]["atol"]);
    // An unknown tyre in `road.wheels` is named with the known ones.
    let bad = std::fs::read_to_string(d.join("roads.json"))
        .unwrap()
        .replace("\"F_rr\"", "\"F_xx\"");
    std::fs::write(d.join("bad.json"), bad).unwrap();
    assert_clean_error(
        &awp(&["simulate", "bad.json"], &d),
        &["at `road.wheels.F_xx`: no tyre `F_xx`; the tyres are F_fl, F_fr, F_rl, F_rr"],
    );
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    let d = scratch("pipe");
    for args in [
        &["equations", "medium_awp"][..],
        &["models"],
        &["equilibrium", "medium_awp.json"],
    ] {
        // A pipe whose reader has gone away, as in `awp models | head -1`.
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let o = Command::new(env!("CARGO_BIN_EXE_awp"))
            .args(args)
            .current_dir(&d)
            .stdout(writer)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).is_empty(), "{args:?}: {}", stderr(&o));
        // Standard output on a full disk.
        let full = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/full")
            .unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_awp"))
            .args(args)
            .current_dir(&d)
            .stdout(full)
            .output()
            .unwrap();
        assert_clean_error(&o, &["cannot write to standard output"]);
    }
}

#[test]
fn plots_leave_out_non_finite_samples_and_keep_finite_axes() {
    let d = scratch("nonfinite");
    let o = awp(&["simulate", "curb.json", "--out", "r", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    // An infinite tyre force and a huge moment in the saved series (this
    // used to hang `awp plot` at full CPU).
    let csv = std::fs::read_to_string(d.join("r/timeseries.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let header: Vec<&str> = lines[0].split(',').collect();
    let (f_fl, m_f) = (
        header.iter().position(|c| *c == "F_fl").unwrap(),
        header.iter().position(|c| *c == "M_f").unwrap(),
    );
    for (row, col, value) in [
        (100, f_fl, "inf"),
        (200, m_f, "1e308"),
        (300, m_f, "-1e308"),
    ] {
        let mut cells: Vec<String> = lines[row].split(',').map(String::from).collect();
        cells[col] = value.into();
        lines[row] = cells.join(",");
    }
    std::fs::write(d.join("r/timeseries.csv"), lines.join("\n") + "\n").unwrap();
    let o = awp(&["plot", "r", "--out", "p"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("warning: 1 non-finite or out-of-range"), "{e}");
    assert!(e.contains("warning: 2 non-finite or out-of-range"), "{e}");
    for f in [
        "coordinates.png",
        "tyre_forces.png",
        "pin_reactions.png",
        "element_moments.png",
    ] {
        assert!(d.join("p").join(f).is_file(), "{f}");
    }
}

#[test]
fn a_run_too_long_to_keep_is_refused_before_any_work() {
    // t_end · rate of 1e600 used to panic with "capacity overflow"; 1e21
    // aborted with "memory allocation failed".
    let d = scratch("rows");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    for (t_end, rate, asks) in [
        (
            "1e300",
            "1e300",
            "asks for more than 1e308 output rows, more than the 1e8",
        ),
        (
            "1e9",
            "1e12",
            "asks for 1.000e21 output rows (about 6.000e14 GB of CSV), more than the 1e8",
        ),
        (
            "100000",
            "1000.00001",
            "asks for 100000002 output rows (about 6.000e1 GB of CSV), more than the 1e8",
        ),
    ] {
        let s = curb
            .replace("\"t_end\": 5.0", &format!("\"t_end\": {t_end}"))
            .replace(
                "\"output_rate_hz\": 1000",
                &format!("\"output_rate_hz\": {rate}"),
            );
        std::fs::write(d.join("long.json"), s).unwrap();
        let o = awp(&["simulate", "long.json", "--out", "out"], &d);
        assert_clean_error(
            &o,
            &["long.json: invalid settings", asks, "a run may write"],
        );
        assert!(!d.join("out").exists());
    }
}

#[test]
fn inputs_that_are_not_what_they_seem_get_a_message_that_says_so() {
    let d = scratch("seem");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    // A top-level array.
    std::fs::write(d.join("arr.json"), "[1, 2]").unwrap();
    for cmd in ["simulate", "equilibrium"] {
        assert_clean_error(
            &awp(&[cmd, "arr.json"], &d),
            &["arr.json: expected a JSON object (a scenario or a parameter file), found an array"],
        );
    }
    // A UTF-8 byte-order mark is no mistake.
    std::fs::write(
        d.join("bom.json"),
        format!("\u{feff}{curb}").replace("5.0", "0.2"),
    )
    .unwrap();
    let o = awp(&["equilibrium", "bom.json"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    // Another model's parameter file.
    std::fs::write(
        d.join("mis.json"),
        curb.replace("\"model\": \"medium_awp\"", "\"model\": \"compact_awp\""),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "mis.json"], &d),
        &["medium_awp.json: parameters of model `medium_awp`, but mis.json simulates `compact_awp`"],
    );
    // A huge model name is not echoed whole.
    let long = "x".repeat(100_000);
    std::fs::write(
        d.join("long.json"),
        format!("{{\"model\": \"{long}\", \"g\": 9.81}}"),
    )
    .unwrap();
    let o = awp(&["equilibrium", "long.json"], &d);
    assert_clean_error(&o, &["unknown model `xxxx", "… (100000 characters)"]);
    assert!(stderr(&o).len() < 1000, "{} bytes", stderr(&o).len());
    // A device that never ends is not read until memory runs out.
    assert_clean_error(
        &awp(&["equilibrium", "/dev/zero"], &d),
        &["/dev/zero: larger than 256 MB"],
    );
}

#[test]
fn roads_that_end_before_the_run_does_are_refused() {
    let d = scratch("short-roads");
    // A time history of 1 s for a 3 s run; an ISO road of 2 m from ξ = 0
    // that the front wheels (x = 1.25 m) outrun at 2 m/s.
    let mut th = String::from("t,h\n");
    for k in 0..=100 {
        th.push_str(&format!("{},0\n", k as f64 * 0.01));
    }
    std::fs::write(d.join("th.csv"), th).unwrap();
    let scenario = |road: &str| {
        format!(
            r#"{{"model": "medium_awp", "parameters": "medium_awp.json", "speed": 2.0, "road": {road},
                "start": "static_equilibrium", "t_end": 3.0, "output_rate_hz": 100}}"#
        )
    };
    std::fs::write(
        d.join("th.json"),
        scenario(r#"{"wheels": {"F_rr": {"type": "time_history", "file": "th.csv"}}}"#),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "th.json", "--out", "o1"], &d),
        &["th.json: at `road.wheels.F_rr`: th.csv ends at t = 1 s, before the run's end t_end = 3 s"],
    );
    std::fs::write(
        d.join("iso.json"),
        scenario(r#"{"left": {"type": "iso8608", "class": "B", "seed": 1, "length": 2.0}}"#),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "iso.json", "--out", "o2"], &d),
        &["iso.json: at `road.left`: the profile ends at ξ = 2 m, but the wheels on this side reach ξ = 7.25 m by t_end = 3 s"],
    );
    assert!(!d.join("o1").exists() && !d.join("o2").exists());
    // Wheels on their own time histories do not need the side's profile.
    let mut long = String::from("t,h\n");
    for k in 0..=400 {
        long.push_str(&format!("{},0\n", k as f64 * 0.01));
    }
    std::fs::write(d.join("long.csv"), long).unwrap();
    std::fs::write(
        d.join("own.json"),
        scenario(
            r#"{"left": {"type": "iso8608", "class": "B", "seed": 1, "length": 2.0},
                "wheels": {"F_fl": {"type": "time_history", "file": "long.csv"},
                           "F_rl": {"type": "time_history", "file": "long.csv"}}}"#,
        ),
    )
    .unwrap();
    let o = awp(&["simulate", "own.json", "--out", "o3", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn a_tyre_deflected_beyond_its_radius_is_warned_of() {
    let d = scratch("deflection");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let short = curb.replace("\"t_end\": 5.0", "\"t_end\": 1.2");
    // The reference curb: no warning.
    std::fs::write(d.join("low.json"), &short).unwrap();
    let o = awp(&["simulate", "low.json", "--out", "low", "--no-plots"], &d);
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
    let low: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("low/summary.json")).unwrap())
            .unwrap();
    assert_eq!(low["warnings"], serde_json::json!([]));
    // A curb of 0.8 m: the front left tyre (R0 = 0.5 m) deflects by about
    // 0.69 m (its peak force 4.2e5 N over k_t = 6e5 N/m, less damping).
    std::fs::write(
        d.join("high.json"),
        short.replace("\"H\": 0.10", "\"H\": 0.8"),
    )
    .unwrap();
    let o = awp(
        &["simulate", "high.json", "--out", "high", "--no-plots"],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: `F_fl`: the tyre deflects by 0.68")
            && e.contains("more than its unloaded radius R0 = 0.5 m"),
        "{e}"
    );
    assert!(!e.contains("`F_fr`"), "{e}");
    let high: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("high/summary.json")).unwrap())
            .unwrap();
    assert_eq!(high["warnings"].as_array().unwrap().len(), 1);
}

#[test]
fn a_tyre_force_below_zero_is_warned_of() {
    let d = scratch("pull");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    // A coarse RK4 step locates the front left tyre's clamp only to its
    // own accuracy: the frozen branch pulls about 6 N at the switch.
    let coarse = curb.replace(
        "\"t_end\": 5.0",
        r#""t_end": 2.0, "integrator": {"method": "rk4", "step": 0.01}"#,
    );
    std::fs::write(d.join("rk.json"), coarse).unwrap();
    let o = awp(&["simulate", "rk.json", "--out", "rk", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("warning: `F_fl`: the tyre pulls -5.9")
            && e.contains("where a tyre only pushes"),
        "{e}"
    );
    // A step beyond RK4's stability for the modes at rest is refused
    // before the run, naming the mode and the longest stable step.
    let unstable = curb.replace(
        "\"t_end\": 5.0",
        r#""t_end": 2.0, "integrator": {"method": "rk4", "step": 0.05}"#,
    );
    std::fs::write(d.join("rk5.json"), unstable).unwrap();
    assert_clean_error(
        &awp(&["simulate", "rk5.json", "--out", "rk5"], &d),
        &["rk5.json: invalid settings: at `integrator`: RK4's `step` 5e-2 s is unstable for the machine's mode at rest of 35.9888 Hz (damping ratio 0.180)", "a step of at most 1.305e-2 s keeps every mode at rest stable"],
    );
    // At the default settings the same curb leaves no pull to warn of.
    let fine = curb.replace("\"t_end\": 5.0", "\"t_end\": 2.0");
    std::fs::write(d.join("dp.json"), fine).unwrap();
    let o = awp(&["simulate", "dp.json", "--out", "dp", "--no-plots"], &d);
    assert!(!stderr(&o).contains("pulls"), "{}", stderr(&o));
}

#[test]
fn a_loose_tolerance_is_warned_of() {
    let d = scratch("loose");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let short = curb.replace("\"t_end\": 5.0", "\"t_end\": 1.2");
    let with = |rtol: &str| {
        short.replace(
            "\"t_end\"",
            &format!("\"integrator\": {{\"method\": \"dormand_prince\", \"rtol\": {rtol}, \"atol\": 1e-6}}, \"t_end\""),
        )
    };
    std::fs::write(d.join("loose.json"), with("0.1")).unwrap();
    let o = awp(
        &["simulate", "loose.json", "--out", "loose", "--no-plots"],
        &d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("warning: `rtol` 0.1 is loose (above 1e-3)"),
        "{}",
        stderr(&o)
    );
    // Said once (before the run), not again after it.
    let e = stderr(&o);
    assert_eq!(e.matches("is loose").count(), 1, "{e}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("loose/summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["warnings"].as_array().unwrap().len(), 1);
    // At the limit itself: no warning.
    std::fs::write(d.join("edge.json"), with("1e-3")).unwrap();
    let o = awp(
        &["simulate", "edge.json", "--out", "edge", "--no-plots"],
        &d,
    );
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
    // Loose absolute tolerances too, each named with its unit.
    let abs = short.replace(
        "\"t_end\"",
        r#""integrator": {"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-4, "atol_rate": 2}, "t_end""#,
    );
    std::fs::write(d.join("abs.json"), abs).unwrap();
    let o = awp(&["simulate", "abs.json", "--out", "abs", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    for expected in [
        "warning: `atol` 1e-4 m or rad is loose (above 1e-5)",
        "warning: `atol_rate` 2e0 m/s or rad/s is loose (above 1e0)",
    ] {
        assert!(stderr(&o).contains(expected), "{expected}: {}", stderr(&o));
    }
    assert!(!stderr(&o).contains("`rtol`"), "{}", stderr(&o));
}

#[test]
fn a_parameter_file_may_extend_another() {
    let d = scratch("extends");
    std::fs::create_dir_all(d.join("stiff")).unwrap();
    // Only what differs: a stiffer tyre, one value of its group.
    std::fs::write(
        d.join("stiff/stiff.json"),
        r#"{"extends": "../medium_awp.json", "tyre": {"k_t": 1.2e6}}"#,
    )
    .unwrap();
    let q_y = |file: &str| -> f64 {
        let o = awp(&["equilibrium", file], &d);
        assert!(o.status.success(), "{}", stderr(&o));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        v["q"]["y"].as_f64().unwrap()
    };
    // Twice the tyre stiffness: the static sink of the tyres halves.
    let (soft, stiff) = (q_y("medium_awp.json"), q_y("stiff/stiff.json"));
    assert!(
        (stiff - soft / 2.0).abs() < 0.05 * soft.abs(),
        "{soft} vs {stiff}"
    );
    // A scenario using it.
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let s = curb
        .replace("\"medium_awp.json\"", "\"stiff/stiff.json\"")
        .replace("\"t_end\": 5.0", "\"t_end\": 0.1");
    std::fs::write(d.join("s.json"), s).unwrap();
    let o = awp(&["simulate", "s.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    // A mistake in the extending file names both files and the JSON path.
    std::fs::write(
        d.join("stiff/stiff.json"),
        r#"{"extends": "../medium_awp.json", "tyre": {"k_t": "stiff"}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["equilibrium", "stiff/stiff.json"], &d),
        &[
            "stiff/stiff.json (extending stiff/../medium_awp.json)",
            "tyre.k_t",
        ],
    );
    // Files extending each other.
    std::fs::write(d.join("a.json"), r#"{"extends": "b.json"}"#).unwrap();
    std::fs::write(d.join("b.json"), r#"{"extends": "a.json"}"#).unwrap();
    assert_clean_error(
        &awp(&["equilibrium", "a.json"], &d),
        &["at `extends`", "a cycle"],
    );
}

#[test]
fn each_mode_names_the_coordinate_and_body_that_carry_it() {
    let d = scratch("mode_energy");
    let o = awp(&["modes", "medium_awp.json"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let modes = v["undamped"].as_array().unwrap();
    let dominant: Vec<(&str, &str)> = modes
        .iter()
        .map(|m| {
            (
                m["dominant_coordinate"].as_str().unwrap(),
                m["dominant_body"].as_str().unwrap(),
            )
        })
        .collect();
    // Roll, pitch and bounce of the suspended mass, then each axle.
    assert_eq!(
        dominant,
        [
            ("phi", "sm"),
            ("theta", "sm"),
            ("y", "sm"),
            ("alpha_r", "ra"),
            ("alpha_f", "fa")
        ]
    );
    for m in modes {
        for key in [
            "kinetic_energy_share",
            "potential_energy_share",
            "kinetic_energy_share_by_body",
        ] {
            let sum: f64 = m[key]
                .as_object()
                .unwrap()
                .values()
                .map(|x| x.as_f64().unwrap())
                .sum();
            assert!((sum - 1.0).abs() < 1e-9, "{key}: {sum}");
        }
    }
    let o = awp(&["modes", "medium_awp.json", "--table"], &d);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(table.contains("alpha_f 100 %, fa 95 %"), "{table}");
}

#[test]
fn mass_properties_prints_bodies_parts_and_the_machine() {
    let d = scratch("mass");
    let o = awp(&["mass-properties", "medium_awp.json"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["bodies"]["sm"]["mass"], 8000.0);
    // Within rounding: the generated kinematics sum in their own order.
    let cog: Vec<f64> = v["bodies"]["fa"]["cog"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    for (got, want) in cog.iter().zip([1.25, 0.65, -0.05]) {
        assert!((got - want).abs() <= 1e-12, "fa cog {cog:?}");
    }
    assert_eq!(cog.len(), 3);
    assert_eq!(v["machine"]["mass"], 8870.0);
    assert_eq!(v["machine"]["inertia"].as_array().unwrap().len(), 3);
    let o = awp(&["mass-properties", "medium_awp.json", "--table"], &d);
    let table = String::from_utf8_lossy(&o.stdout);
    assert!(
        table.contains("machine") && table.contains("8870.000"),
        "{table}"
    );
    assert_clean_error(
        &awp(&["mass-properties", "missing.json"], &d),
        &["cannot read missing.json"],
    );
}

#[test]
fn a_speed_no_machine_drives_is_refused_by_name() {
    let d = scratch("speed");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    std::fs::write(
        d.join("fast.json"),
        curb.replace("\"speed\": 1.5", "\"speed\": 1e15"),
    )
    .unwrap();
    assert_clean_error(
        &awp(&["simulate", "fast.json", "--no-plots"], &d),
        &["fast.json: at `speed`: 1000000000000000 m/s is faster than the 100 m/s"],
    );
}

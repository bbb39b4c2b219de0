//! `awp loadcases`: the envelope over the cases equals the extremes of
//! the cases run alone, with the governing case and time; a failing case
//! is recorded and named; mistakes are clean errors.

mod common;

use common::{assert_clean_error, awp, models, scratch, stderr};
use serde_json::Value;

fn read_json(path: &std::path::Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn the_envelope_is_the_extremes_of_the_cases_run_alone() {
    let d = scratch("lc-envelope");
    let file = models().join("medium_awp/loadcases.json");
    let o = awp(&["loadcases", file.to_str().unwrap(), "--out", "lc"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let envelope = read_json(&d.join("lc/envelope.json"));
    let cases: Value = read_json(&file);
    let base = read_json(&models().join("medium_awp/curb.json"));
    // Every case alone, from a scenario file of its own.
    let mut alone = serde_json::Map::new();
    for (name, overrides) in cases["cases"].as_object().unwrap() {
        let mut s = base.clone();
        merge(&mut s, overrides);
        s["parameters"] = read_json(&models().join("medium_awp/medium_awp.json"));
        if let Some(p) = overrides.get("parameters") {
            merge(&mut s["parameters"], p);
        }
        let path = d.join(format!("{name}.json"));
        std::fs::write(&path, s.to_string()).unwrap();
        let o = awp(
            &[
                "simulate",
                path.to_str().unwrap(),
                "--out",
                name,
                "--no-plots",
            ],
            &d,
        );
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        alone.insert(name.clone(), read_json(&d.join(name).join("summary.json")));
    }
    for (channel, e) in envelope.as_object().unwrap() {
        let max_of = |s: &Value| s["channels"][channel]["max"].as_f64().unwrap();
        let min_of = |s: &Value| s["channels"][channel]["min"].as_f64().unwrap();
        let largest = alone.values().map(max_of).fold(f64::NEG_INFINITY, f64::max);
        let least = alone.values().map(min_of).fold(f64::INFINITY, f64::min);
        assert_eq!(e["max"]["value"].as_f64().unwrap(), largest, "{channel}");
        assert_eq!(e["min"]["value"].as_f64().unwrap(), least, "{channel}");
        let governing = &alone[e["max"]["case"].as_str().unwrap()];
        assert_eq!(max_of(governing), largest, "{channel}");
        assert_eq!(
            governing["channels"][channel]["t_max"], e["max"]["t"],
            "{channel}"
        );
    }
    // Tyres, elements and pins: 4 + 2 + 10 channels.
    assert_eq!(envelope.as_object().unwrap().len(), 16);
    let csv = std::fs::read_to_string(d.join("lc/cases.csv")).unwrap();
    assert_eq!(csv.lines().count(), 8);
    assert!(csv.lines().next().unwrap().contains("pin_f_Fy_del_m3"));
}

/// `top` into `base`, objects key by key, a road profile (`type`) whole.
fn merge(base: &mut Value, top: &Value) {
    match (base, top) {
        (Value::Object(b), Value::Object(t)) if !t.contains_key("type") => {
            for (k, v) in t {
                if k == "parameters" {
                    continue;
                }
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (slot, v) => *slot = v.clone(),
    }
}

#[test]
fn a_case_may_switch_the_integrators_method_or_change_one_setting() {
    let d = scratch("lc-method");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let with = r#""t_end": 0.5, "integrator": {"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-8, "atol_rate": 1e-7},"#;
    std::fs::write(d.join("dp.json"), curb.replace("\"t_end\": 5.0,", with)).unwrap();
    // A `method` replaces the base's integrator whole (its `atol_rate`
    // does not carry over to RK4); without one the keys merge.
    std::fs::write(
        d.join("lc.json"),
        r#"{"base": "dp.json", "cases": {"rk4": {"integrator": {"method": "rk4", "step": 1e-3}},
            "sdirk4": {"integrator": {"method": "sdirk4", "rtol": 1e-5, "atol": 1e-7}},
            "tight": {"integrator": {"rtol": 1e-7}},
            "nulled": {"integrator": {"method": "rk4", "step": 1e-3, "rtol": null, "atol": null, "atol_rate": null}}}}"#,
    )
    .unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("failed"), "{}", stderr(&o));
    // Over a base without an integrator, one setting changes the default's.
    // (Over the front wheels' curb: at rest before it, every setting gives
    // the same figures.)
    let short = curb.replace("\"t_end\": 5.0,", "\"t_end\": 2.5,");
    std::fs::write(d.join("plain.json"), short).unwrap();
    std::fs::write(
        d.join("lc2.json"),
        r#"{"base": "plain.json", "cases": {"tight": {"integrator": {"rtol": 1e-8}}, "default": {}}}"#,
    )
    .unwrap();
    let o = awp(&["loadcases", "lc2.json", "--out", "o2", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("failed"), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("o2/cases.csv")).unwrap();
    let figures = |case: &str| {
        let row = csv
            .lines()
            .find(|l| l.starts_with(&format!("{case},")))
            .unwrap();
        row[case.len()..].to_string()
    };
    // The tighter run's figures differ from the default's in their digits.
    assert_ne!(figures("tight"), figures("default"), "{csv}");
    // The nulls that switched the method while it merged key by key
    // remove nothing from a whole integrator.
    let csv = std::fs::read_to_string(d.join("o/cases.csv")).unwrap();
    assert_eq!(
        csv.lines().filter(|l| l.contains(",ok,")).count(),
        4,
        "{csv}"
    );
}

#[test]
fn a_null_kind_is_refused_at_its_path_and_the_bases_mistakes_name_the_base() {
    let d = scratch("lc-null-kind");
    // `"method": null` would leave the integrator as it was, unseen; a
    // null road `type` would merge the profile key by key.
    std::fs::write(
        d.join("lc.json"),
        r#"{"base": "curb.json", "cases": {"ok": {"t_end": 0.2},
            "m": {"integrator": {"method": null}},
            "r": {"road": {"left": {"type": null, "H": 0.2}}}}}"#,
    )
    .unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("case `m` failed: lc.json: case `m`: at `cases.m.integrator.method`: expected the integration method (one of `dormand_prince`, `rk4`, `sdirk4`), found null"),
        "{e}"
    );
    assert!(
        e.contains("case `r` failed: lc.json: case `r`: at `cases.r.road.left.type`: expected the road profile's type, found null"),
        "{e}"
    );
    // A mistake of the base scenario is its file's, before any case runs.
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let typo = curb.replace("\"speed\"", "\"sped\"");
    assert_ne!(typo, curb);
    std::fs::write(d.join("typo.json"), typo).unwrap();
    std::fs::write(
        d.join("lc2.json"),
        r#"{"base": "typo.json", "cases": {"a": {"t_end": 0.2}}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["loadcases", "lc2.json", "--out", "o2"], &d),
        &["typo.json: at `sped`: unknown field `sped`"],
    );
    let loose = curb.replace(
        "\"t_end\": 5.0,",
        r#""t_end": 5.0, "integrator": {"method": "rk4", "step": -1},"#,
    );
    assert_ne!(loose, curb);
    std::fs::write(d.join("neg.json"), loose).unwrap();
    std::fs::write(
        d.join("lc3.json"),
        r#"{"base": "neg.json", "cases": {"a": {"integrator": {"method": "rk4", "step": 1e-3}}}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["loadcases", "lc3.json", "--out", "o3"], &d),
        &["neg.json: at `integrator`: `step` must be > 0, got -1"],
    );
    assert!(!d.join("o2").exists() && !d.join("o3").exists());
}

#[test]
fn a_cases_road_file_is_found_beside_the_load_case_file_as_its_parameter_files_are() {
    let d = scratch("lc-road-file");
    std::fs::create_dir_all(d.join("sub")).unwrap();
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let base = curb
        .replace("\"t_end\": 5.0,", "\"t_end\": 0.5,")
        .replace("\"medium_awp.json\"", "\"../medium_awp.json\"");
    std::fs::write(d.join("sub/base.json"), base).unwrap();
    std::fs::write(d.join("prof.csv"), "x,h\n-50,0\n0,0\n50,0.02\n").unwrap();
    std::fs::write(
        d.join("lc.json"),
        r#"{"base": "sub/base.json", "cases": {"measured": {"road": {"left": {"type": "measured", "file": "prof.csv"}}}}}"#,
    )
    .unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("failed"), "{}", stderr(&o));
    // Named beside the base instead, it is not found, and the case says so.
    std::fs::rename(d.join("prof.csv"), d.join("sub/prof.csv")).unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o2", "--no-plots"], &d);
    assert!(
        stderr(&o).contains("prof.csv: No such file"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_failing_case_is_recorded_and_every_case_failing_is_an_error() {
    let d = scratch("lc-fail");
    std::fs::write(
        d.join("lc.json"),
        r#"{"base": "curb.json", "cases": {"ok": {"t_end": 0.5}, "typo": {"sped": 1.0}, "neg": {"t_end": -1},
            "tol": {"integrator": {"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-8, "atol_rate": 0}}}}"#,
    )
    .unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("case `typo` failed: lc.json: case `typo`: at `sped`: unknown field `sped`"),
        "{e}"
    );
    assert!(e.contains("case `neg` failed: lc.json: case `neg`: curb.json: invalid settings: `t_end` must be > 0"), "{e}");
    // A case's own integrator is named as the case's, not the base's.
    assert!(
        e.contains("case `tol` failed: lc.json: case `tol`: at `integrator`: `atol_rate` must be > 0, got 0"),
        "{e}"
    );
    let csv = std::fs::read_to_string(d.join("o/cases.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("ok,ok,"), "{csv}");
    let envelope = read_json(&d.join("o/envelope.json"));
    assert_eq!(envelope["F_fl"]["max"]["case"], "ok");
    std::fs::write(
        d.join("bad.json"),
        r#"{"base": "curb.json", "cases": {"neg": {"t_end": -1}}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["loadcases", "bad.json", "--out", "b"], &d),
        &["bad.json: every case failed"],
    );
    std::fs::write(d.join("none.json"), r#"{"base": "curb.json", "cases": {}}"#).unwrap();
    assert_clean_error(
        &awp(&["loadcases", "none.json"], &d),
        &["none.json: expected at least one case: in `cases`, or levels in `matrix`"],
    );
    std::fs::write(
        d.join("nobase.json"),
        r#"{"base": "missing.json", "cases": {"a": {}}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["loadcases", "nobase.json"], &d),
        &["nobase.json: at `base`: cannot read"],
    );
    std::fs::write(
        d.join("list.json"),
        r#"{"base": "curb.json", "cases": {"a": [1]}}"#,
    )
    .unwrap();
    assert_clean_error(
        &awp(&["loadcases", "list.json", "--out", "l"], &d),
        &["list.json: every case failed; `a`: list.json: case `a`: at `cases.a`: expected an object of overrides, found an array"],
    );
}

#[test]
fn a_matrix_combines_levels_in_order_and_a_level_may_name_a_parameter_file() {
    let d = scratch("lc-matrix");
    let medium = models().join("medium_awp");
    let soft = serde_json::json!({
        "extends": medium.join("medium_awp.json"), "tyre": {"k_t": 5.0e5}
    });
    std::fs::write(d.join("soft.json"), soft.to_string()).unwrap();
    let file = serde_json::json!({
        "base": medium.join("curb.json"),
        "matrix": {
            "tyres": {"soft": {"parameters": "soft.json"}, "reference": {}},
            "damping": {"low": {"parameters": {"tyre": {"c_t": 1000.0}}}, "reference": {}},
            "length": {"short": {"t_end": 3.5}}
        },
        "cases": {"alone": {"t_end": 3.0}}
    });
    std::fs::write(d.join("lc.json"), file.to_string()).unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("o/cases.csv")).unwrap();
    let names: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "soft/low/short",
            "soft/reference/short",
            "reference/low/short",
            "reference/reference/short",
            "alone"
        ]
    );
    // soft/low/short alone: the soft file, then the damping, then t_end.
    let mut s = read_json(&medium.join("curb.json"));
    s["parameters"] = serde_json::json!({"extends": d.join("soft.json"), "tyre": {"c_t": 1000.0}});
    s["t_end"] = 3.5.into();
    std::fs::write(d.join("one.json"), s.to_string()).unwrap();
    let o = awp(&["simulate", "one.json", "--out", "one", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    let alone = read_json(&d.join("one/summary.json"));
    let envelope = read_json(&d.join("o/envelope.json"));
    let row = csv.lines().nth(1).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let cell = |name: &str| -> f64 {
        let k = header.iter().position(|h| *h == name).unwrap();
        row.split(',').nth(k).unwrap().parse().unwrap()
    };
    assert_eq!(
        cell("F_fl_max"),
        alone["channels"]["F_fl"]["max"].as_f64().unwrap()
    );
    let pin = &alone["channels"]["pin_f_Fy"];
    let absmax = pin["max"]
        .as_f64()
        .unwrap()
        .abs()
        .max(pin["min"].as_f64().unwrap().abs());
    assert_eq!(cell("pin_f_Fy_absmax"), absmax);
    assert!(envelope["F_fl"]["max"]["case"].is_string());
    // A level that is not an object, and a parameter file that is missing,
    // are named by their JSON path.
    let bad = serde_json::json!({
        "base": medium.join("curb.json"),
        "matrix": {"a": {"x": 3, "y": {"parameters": "gone.json"}}}
    });
    std::fs::write(d.join("bad.json"), bad.to_string()).unwrap();
    // Every case fails: nothing is written, and the error names each.
    assert_clean_error(
        &awp(&["loadcases", "bad.json", "--out", "b", "--no-plots"], &d),
        &[
            "bad.json: every case failed; `x`: bad.json: case `x`: at `matrix.a.x`: expected an object of overrides, found a number; nothing was written (b keeps what it had); the other cases:",
            "\n  case `y` failed: bad.json: case `y`: at `matrix.a.y`: at `parameters`: cannot read",
        ],
    );
    assert!(!d.join("b").exists());
}

#[test]
fn a_parameter_file_replaces_the_base_parameters_and_stale_results_go() {
    let d = scratch("lc-replace");
    let models = models();
    let file = serde_json::json!({
        "base": models.join("medium_awp/curb.json"),
        "matrix": {
            "machine": {
                "boom": {"model": "boom_awp", "parameters": models.join("boom_awp/poses/front.json")},
                "inline": {"model": "boom_awp", "parameters": {"extends": models.join("boom_awp/poses/front.json"), "payload": {"mass": 0.0}}}
            },
            "length": {"short": {"t_end": 1.5, "output_rate_hz": 100}}
        }
    });
    std::fs::write(d.join("lc.json"), file.to_string()).unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o"], &d);
    // medium_awp's `sm` does not leak into boom_awp's parameters.
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(d.join("o/cases.csv")).unwrap();
    assert!(
        csv.lines().nth(1).unwrap().starts_with("boom/short,ok,"),
        "{csv}"
    );
    assert!(
        csv.lines().nth(2).unwrap().starts_with("inline/short,ok,"),
        "{csv}"
    );
    assert!(csv.lines().next().unwrap().ends_with(",warnings"), "{csv}");
    // The inline extends is the front pose, less the payload: lighter.
    let figure = |line: usize| -> f64 {
        csv.lines()
            .nth(line)
            .unwrap()
            .split(',')
            .nth(2)
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(figure(2) < figure(1), "{csv}");
    assert!(d.join("o/envelope_pin_f_Fy.png").is_file());
    // Every case failing now (a one-key typo): the earlier results stay,
    // byte for byte.
    let before: Vec<(String, Vec<u8>)> = folder_contents(&d.join("o"));
    let bad = serde_json::json!({
        "base": models.join("medium_awp/curb.json"),
        "cases": {"neg": {"t_end": -1}}
    });
    std::fs::write(d.join("bad.json"), bad.to_string()).unwrap();
    assert_clean_error(
        &awp(&["loadcases", "bad.json", "--out", "o"], &d),
        &[
            "every case failed",
            "nothing was written (o keeps what it had)",
        ],
    );
    assert_eq!(folder_contents(&d.join("o")), before);
    // An output that is a file is refused before any case runs.
    std::fs::write(d.join("taken"), "x").unwrap();
    assert_clean_error(
        &awp(&["loadcases", "lc.json", "--out", "taken"], &d),
        &["cannot write into", "it is not a folder"],
    );
    // A value changed before a parameter file replaces the parameters
    // would be lost unseen: refused, naming both levels.
    let lost = serde_json::json!({
        "base": models.join("boom_awp/curb_front.json"),
        "matrix": {
            "payload": {"heavy": {"parameters": {"payload": {"mass": 2000.0}}}},
            "pose": {"front": {"parameters": models.join("boom_awp/poses/front.json")}}
        }
    });
    std::fs::write(d.join("lost.json"), lost.to_string()).unwrap();
    assert_clean_error(
        &awp(&["loadcases", "lost.json", "--out", "l", "--no-plots"], &d),
        &["case `heavy/front`: at `matrix.pose.front`: its parameter file would replace the parameters `matrix.payload.heavy` changes"],
    );
    // A user's own file beside the charts stays.
    std::fs::write(d.join("o/envelope_notes.png"), "mine").unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o", "--no-plots"], &d);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("o/envelope_notes.png").is_file());
    // A base that is a parameter file is no scenario.
    let p =
        serde_json::json!({"base": models.join("medium_awp/medium_awp.json"), "cases": {"a": {}}});
    std::fs::write(d.join("p.json"), p.to_string()).unwrap();
    assert_clean_error(
        &awp(&["loadcases", "p.json"], &d),
        &["at `base`:", "is not a scenario"],
    );
}

/// Every file of `dir` by name with its bytes, in name order.
fn folder_contents(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.display().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    files.sort();
    files
}

#[test]
fn a_warning_the_cases_share_is_given_once_with_their_names() {
    let d = scratch("lc-shared-warning");
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let loose =
        r#""t_end": 0.5, "integrator": {"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-4},"#;
    std::fs::write(d.join("loose.json"), curb.replace("\"t_end\": 5.0,", loose)).unwrap();
    std::fs::write(
        d.join("lc.json"),
        r#"{"base": "loose.json", "cases": {"slow": {"speed": 1.0}, "fast": {"speed": 2.0},
            "tight": {"integrator": {"atol": 1e-8}}}}"#,
    )
    .unwrap();
    let o = awp(&["loadcases", "lc.json", "--out", "o", "--no-plots"], &d);
    let e = stderr(&o);
    assert!(o.status.success(), "{e}");
    assert_eq!(e.matches("is loose").count(), 1, "{e}");
    assert!(
        e.contains("warning: cases `slow`, `fast`: `atol` 1e-4 m or rad is loose"),
        "{e}"
    );
}

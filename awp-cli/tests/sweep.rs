//! Parameter sweeps: the case designs, failing cases, shards and merging.

use std::path::{Path, PathBuf};
use std::process::Command;

use awp_cli::report::SweepResults;
use awp_cli::sweep;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("awp-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let m = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp");
    std::fs::copy(m.join("medium_awp.json"), d.join("medium_awp.json")).unwrap();
    // A short manoeuvre: the front wheels' curb only.
    let curb = std::fs::read_to_string(m.join("curb.json"))
        .unwrap()
        .replace("\"t_end\": 5.0", "\"t_end\": 1.5");
    std::fs::write(d.join("curb.json"), curb).unwrap();
    d
}

/// `awp sweep SWEEP --shard K/N --out partK` in `d`.
fn shard(d: &Path, sweep: &str, k: usize, n: usize) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_awp"))
        .args([
            "sweep",
            sweep,
            "--shard",
            &format!("{k}/{n}"),
            "--out",
            &format!("part{k}"),
        ])
        .current_dir(d)
        .output()
        .unwrap()
}

/// The error of loading the sweep `text`, written as `name` in `d`.
fn refused(d: &Path, name: &str, text: &str) -> String {
    sweep::load(&write(d, name, text)).unwrap_err().0
}

/// `d/name`: the short curb of [`dir`] with `integrator` (JSON) in it.
fn base_with(d: &Path, name: &str, integrator: &str) -> PathBuf {
    let curb = std::fs::read_to_string(d.join("curb.json")).unwrap();
    let text = curb.replace(
        "\"t_end\": 1.5,",
        &format!("\"t_end\": 1.5, \"integrator\": {integrator},"),
    );
    assert_ne!(text, curb);
    write(d, name, &text)
}

fn write(d: &Path, name: &str, text: &str) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn grid_and_latin_hypercube_designs() {
    let d = dir("designs");
    let p = write(
        &d,
        "g.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.k_t": {"range": [4e5, 8e5], "steps": 5}, "speed": {"values": [1.0, 2.0, 3.0]}}}"#,
    );
    let sweep::Sweep {
        file: spec, cases, ..
    } = sweep::load(&p).unwrap();
    assert_eq!(cases.len(), 15);
    assert_eq!(cases[0], vec![4e5, 1.0]);
    assert_eq!(cases[14], vec![8e5, 3.0]);
    assert_eq!(
        spec.vary.keys().collect::<Vec<_>>(),
        ["parameters.tyre.k_t", "speed"]
    );
    let p = write(
        &d,
        "l.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.k_t": {"range": [4e5, 8e5]}, "road.left.H": {"range": [0.05, 0.15]}}, "design": {"latin_hypercube": {"samples": 20, "seed": 3}}}"#,
    );
    let cases = sweep::load(&p).unwrap().cases;
    assert_eq!(cases.len(), 20);
    // One sample in each of the 20 strata of every parameter.
    for (k, (lo, hi)) in [(4e5, 8e5), (0.05, 0.15)].into_iter().enumerate() {
        let mut strata: Vec<usize> = cases
            .iter()
            .map(|c| ((c[k] - lo) / (hi - lo) * 20.0) as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..20).collect::<Vec<_>>());
    }
    let again = sweep::load(&p).unwrap().cases;
    assert_eq!(cases, again, "reproducible from the seed");
}

#[test]
fn mistakes_in_a_sweep_file_are_named() {
    let d = dir("mistakes");
    let e = refused(
        &d,
        "a.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.kt": {"values": [1.0]}}}"#,
    );
    assert!(
        e.contains(
            "at `vary.parameters.tyre.kt`: no key `parameters.tyre.kt` in the base scenario"
        ),
        "{e}"
    );
    let p = write(
        &d,
        "b.json",
        r#"{"base": "curb.json", "vary": {"speed": {"range": [1.0, 2.0]}}, "design": {"latin_hypercube": {"samples": 0, "seed": 1}}}"#,
    );
    assert!(sweep::load(&p).unwrap_err().0.contains("samples"));
    let p = write(
        &d,
        "c.json",
        r#"{"base": "curb.json", "vary": {"speed": {}}}"#,
    );
    assert!(sweep::load(&p)
        .unwrap_err()
        .0
        .contains("give either `values`"));
}

#[test]
fn absurd_case_counts_are_refused_before_any_work() {
    // 2^64 grid cases used to abort with "memory allocation failed".
    let d = dir("absurd");
    let axis = r#"{"range": [1.0, 2.0], "steps": 65536}"#;
    let e = refused(
        &d,
        "grid.json",
        &format!(
            r#"{{"base": "curb.json", "vary": {{"speed": {axis}, "parameters.tyre.k_t": {axis}, "parameters.tyre.c_t": {axis}, "parameters.tyre.R0": {axis}}}}}"#
        ),
    );
    assert!(
        e.contains(
            "grid.json: at `vary`: the grid has 1.845e19 cases, more than the 1e6 a sweep may have"
        ),
        "{e}"
    );
    let e = refused(
        &d,
        "steps.json",
        r#"{"base": "curb.json", "vary": {"speed": {"range": [1.0, 2.0], "steps": 18446744073709551615}}}"#,
    );
    assert!(
        e.contains("at `vary.speed.steps`: 18446744073709551615 steps, more than the 1e6"),
        "{e}"
    );
    let e = refused(
        &d,
        "lhs.json",
        r#"{"base": "curb.json", "vary": {"speed": {"range": [1.0, 2.0]}}, "design": {"latin_hypercube": {"samples": 1000000000, "seed": 1}}}"#,
    );
    assert!(
        e.contains("samples`: must be from 1 to 1e6, got 1000000000"),
        "{e}"
    );
    // serde's type names in words a designer reads.
    let e = refused(
        &d,
        "half.json",
        r#"{"base": "curb.json", "vary": {"speed": {"range": [1.0, 2.0], "steps": 2.5}}}"#,
    );
    assert!(
        e.contains("at `vary.speed.steps`: invalid type: floating point `2.5`, expected a whole number ≥ 0"),
        "{e}"
    );
    // At the limit itself a grid is fine.
    assert_eq!(
        sweep::cases(
            &serde_json::from_str(r#"{"base": "x", "vary": {"a": {"range": [0, 1], "steps": 1000}, "b": {"range": [0, 1], "steps": 1000}}}"#).unwrap(),
            "s"
        )
        .unwrap()
        .len(),
        1_000_000
    );
}

#[test]
fn a_failing_case_is_recorded_and_the_others_run() {
    let d = dir("failing");
    let p = write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.R_0": {"values": [0.5, -0.5, 0.52]}}}"#,
    );
    let r = sweep::load(&p).unwrap().run((0, 1), &|| {});
    assert_eq!(r.rows.len(), 3);
    assert_eq!(r.rows[0].status, "ok");
    assert!(
        r.rows[1]
            .status
            .contains("parameter `tyre.R_0`: must be > 0"),
        "{}",
        r.rows[1].status
    );
    assert!(r.rows[1].figures.is_empty());
    assert_eq!(r.rows[2].status, "ok");
    assert!(r.rows[0].figures["F_fl_max"] > 5e4);
    let csv = r.to_csv();
    assert!(csv
        .lines()
        .next()
        .unwrap()
        .starts_with("case,parameters.tyre.R_0,status,F_fl_max,F_fl_min,F_fl_lift_off_s"));
}

#[test]
fn the_sweeps_integrator_replaces_the_bases_and_can_itself_be_varied() {
    let d = dir("integrator");
    // The base scenario names no integrator: the sweep's is the one varied.
    let p = write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
            "vary": {"integrator.rtol": {"values": [1e-4, -1.0]}}}"#,
    );
    // A value out of range is refused before any case runs, naming it.
    let e = sweep::load(&p).unwrap_err().0;
    assert!(
        e.ends_with("s.json: at `vary`: case 1 (`integrator.rtol` -1) cannot run: at `integrator`: `rtol` must be between 0 and 1, got -1"),
        "{e}"
    );
    let p = write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
            "vary": {"integrator.rtol": {"values": [1e-3, 1e-7]}}}"#,
    );
    let r = sweep::load(&p).unwrap().run((0, 1), &|| {});
    assert!(r.rows.iter().all(|r| r.is_ok()), "{:?}", r.rows);
    // The varied tolerance is the one each case runs at.
    assert_ne!(r.rows[0].figures["F_fl_max"], r.rows[1].figures["F_fl_max"]);
    // Without a sweep integrator, a base without one has no such key.
    let e = refused(
        &d,
        "t.json",
        r#"{"base": "curb.json", "vary": {"integrator.rtol": {"values": [1e-4]}}}"#,
    );
    assert!(e.contains("vary.integrator.rtol"), "{e}");
    // The sweep's integrator replaces the base's whole: a key it lacks is
    // looked for there, and said so.
    let e = refused(
        &d,
        "u.json",
        r#"{"base": "curb.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
            "vary": {"integrator.atol_rate": {"values": [1e-6]}}}"#,
    );
    assert!(
        e.contains("at `vary.integrator.atol_rate`: no key `integrator.atol_rate` in the sweep's `integrator`"),
        "{e}"
    );
    // A range is two numbers; `steps` goes with a grid's range only.
    for (text, says) in [
        (
            r#"{"base": "curb.json", "vary": {"speed": {"range": [1, 2, 3]}}}"#,
            "at `vary.speed.range`: expected [low, high], found 3 numbers",
        ),
        (
            r#"{"base": "curb.json", "vary": {"speed": {"range": [1]}}}"#,
            "at `vary.speed.range`: expected [low, high], found 1 number",
        ),
        (
            r#"{"base": "curb.json", "vary": {"speed": {"values": [1, 2], "steps": 3}}}"#,
            "at `vary.speed.steps`: `steps` divides a `range`; `values` are the points themselves",
        ),
        (
            r#"{"base": "curb.json", "vary": {"speed": {"range": [1, 2], "steps": 3}}, "design": {"latin_hypercube": {"samples": 4, "seed": 1}}}"#,
            "at `vary.speed.steps`: a Latin hypercube draws `samples` points in the range; `steps` is a grid's",
        ),
        (
            r#"{"base": "curb.json", "vary": {"speed": {"range": [1, 2], "values": [1.5]}}, "design": {"latin_hypercube": {"samples": 4, "seed": 1}}}"#,
            "at `vary.speed.values`: a Latin hypercube draws its points in the `range`; `values` are a grid's",
        ),
    ] {
        let e = refused(&d, "axis.json", text);
        assert!(e.contains(says), "{e}");
    }
    // A path with an empty key is refused as such.
    let e = refused(
        &d,
        "dots.json",
        r#"{"base": "curb.json", "vary": {"road..left.H": {"values": [0.1]}}}"#,
    );
    assert!(
        e.contains("at `vary.road..left.H`: `road..left.H` has an empty key (a dot at an end, or two together)"),
        "{e}"
    );
    // The base's integrator that the sweep's replaces is still checked,
    // named by the base's file.
    base_with(
        &d,
        "broken.json",
        r#"{"method": "dormand_prince", "rtol": 2, "atol": 1e-8}"#,
    );
    let e = refused(
        &d,
        "w.json",
        r#"{"base": "broken.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
            "vary": {"speed": {"values": [1.5]}}}"#,
    );
    assert!(
        e.contains("broken.json: at `integrator`: `rtol` must be between 0 and 1, got 2"),
        "{e}"
    );
    // Settings every case would fail on are refused before any runs.
    let e = refused(
        &d,
        "v.json",
        r#"{"base": "curb.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7, "atol_rate": 0},
            "vary": {"speed": {"values": [1.0]}}}"#,
    );
    assert!(
        e.ends_with("v.json: at `integrator`: `atol_rate` must be > 0, got 0 (or a number below 2.47e-324, which reads as 0)"),
        "{e}"
    );
}

#[test]
fn every_cases_integrator_is_checked_before_any_runs() {
    let d = dir("integrators");
    let base_with = |name: &str, integrator: &str| base_with(&d, name, integrator);
    // So are the base's, named by the base's file and the key's path.
    base_with(
        "bad_base.json",
        r#"{"method": "dormand_prince", "rtol": "tight", "atol": 1e-7}"#,
    );
    let e = refused(
        &d,
        "w.json",
        r#"{"base": "bad_base.json", "vary": {"speed": {"values": [1.0]}}}"#,
    );
    assert!(
        e.ends_with(
            "bad_base.json: at `integrator.rtol`: invalid type: string \"tight\", expected a number"
        ),
        "{e}"
    );
    // A varied setting out of range for some cases: named with the case.
    let e = refused(
        &d,
        "x.json",
        r#"{"base": "curb.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
            "vary": {"integrator.rtol": {"values": [1e-5, -1e-5]}}}"#,
    );
    assert!(
        e.ends_with("x.json: at `vary`: case 1 (`integrator.rtol` -0.00001) cannot run: at `integrator`: `rtol` must be between 0 and 1, got -0.00001"),
        "{e}"
    );
    // Varying the method, which is not a number, says so of the sweep's.
    let e = refused(
        &d,
        "y.json",
        r#"{"base": "curb.json", "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7},
            "vary": {"integrator.method": {"values": [1.0]}}}"#,
    );
    assert!(
        e.ends_with("at `vary.integrator.method`: `integrator.method` is not a number in the sweep's `integrator`, which replaces the base scenario's"),
        "{e}"
    );
    // The base's own mistake is the base's even where a key is varied.
    base_with(
        "typo_base.json",
        r#"{"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7, "atl": 1e-7}"#,
    );
    let e = refused(
        &d,
        "z.json",
        r#"{"base": "typo_base.json", "vary": {"integrator.rtol": {"values": [1e-5]}}}"#,
    );
    assert!(
        e.contains("typo_base.json: at `integrator.atl`: unknown field `atl`"),
        "{e}"
    );
    // A null integrator is the default, as for a single run.
    base_with("null_base.json", "null");
    let p = write(
        &d,
        "n.json",
        r#"{"base": "null_base.json", "vary": {"speed": {"values": [1.0]}}}"#,
    );
    assert!(sweep::load(&p).unwrap().warnings().is_empty());
    // A fixed step too fine for its case's run, `t_end` varied too.
    base_with("rk4_base.json", r#"{"method": "rk4", "step": 1e-3}"#);
    let e = refused(
        &d,
        "k.json",
        r#"{"base": "rk4_base.json", "vary": {"integrator.step": {"values": [1e-3, 1e-9]}, "t_end": {"values": [1.5, 2.0]}}}"#,
    );
    assert!(
        e.contains("k.json: at `vary`: case 2 (`integrator.step` 1e-9, `t_end` 1.5) cannot run: at `integrator`: `step` 1e-9 s takes 1500000000 steps over `t_end` 1.5 s"),
        "{e}"
    );
}

#[test]
fn shards_merge_into_the_whole_sweep() {
    let d = dir("shards");
    let p = write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.k_t": {"range": [4e5, 8e5], "steps": 3}, "speed": {"values": [1.0, 1.5]}}}"#,
    );
    let s = sweep::load(&p).unwrap();
    let whole = s.run((0, 1), &|| {});
    let parts: Vec<SweepResults> = (0..4).map(|k| s.run((k, 4), &|| {})).collect();
    assert_eq!(
        parts[0].rows.iter().map(|r| r.case).collect::<Vec<_>>(),
        [0, 4]
    );
    let merged = SweepResults::merge(parts.clone()).unwrap();
    assert_eq!(merged, whole);
    assert!(
        SweepResults::merge(vec![parts[0].clone(), parts[0].clone()])
            .unwrap_err()
            .0
            .contains("appears in two shards")
    );
    // The same through the command line.
    let awp = env!("CARGO_BIN_EXE_awp");
    for k in 0..2 {
        let o = shard(&d, "s.json", k, 2);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let o = Command::new(awp)
        .args(["sweep-merge", "part0", "part1", "--out", "all"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = Command::new(awp)
        .args(["sweep", "s.json", "--out", "whole"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success());
    let merged = std::fs::read_to_string(d.join("all/sweep.csv")).unwrap();
    assert_eq!(
        merged,
        std::fs::read_to_string(d.join("whole/sweep.csv")).unwrap()
    );
    assert_eq!(merged.lines().count(), 7);
    let o = Command::new(awp)
        .args(["sweep", "s.json", "--shard", "2/2"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected K/N with 0 <= K < N"));
    // Worker threads: from 1 to the limit, refused at once otherwise.
    for t in ["0", "100000"] {
        let o = Command::new(awp)
            .args(["sweep", "s.json", "--threads", t, "--out", "threads"])
            .current_dir(&d)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1));
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(
            e.contains(&format!(
                "--threads {t}: expected a number of worker threads from 1 to 1024"
            )),
            "{e}"
        );
        assert!(!d.join("threads").exists());
    }
}

#[test]
fn merging_checks_every_case_once_from_one_sweep_and_spares_the_shards() {
    let d = dir("merge-checks");
    let text = r#"{"base": "curb.json", "vary": {"speed": {"values": [1.0, 1.5, 2.0]}}, "integrator": {"method": "dormand_prince", "rtol": 1e-5, "atol": 1e-7}}"#;
    let p = write(&d, "s.json", text);
    let s = sweep::load(&p).unwrap();
    let parts: Vec<SweepResults> = (0..3).map(|k| s.run((k, 3), &|| {})).collect();
    // Shards 0 and 1 of 3: case 2 is missing.
    let e = SweepResults::merge(parts[..2].to_vec()).unwrap_err().0;
    assert!(
        e.contains("the shards hold 2 of the sweep's 3 cases; missing are cases 2"),
        "{e}"
    );
    // A shard of the same sweep at another tolerance is another sweep.
    let q = write(&d, "t.json", &text.replace("1e-5", "1e-6"));
    let other = sweep::load(&q).unwrap().run((2, 3), &|| {});
    let e = SweepResults::merge(vec![parts[0].clone(), parts[1].clone(), other])
        .unwrap_err()
        .0;
    assert!(e.contains("the shards are of different sweeps"), "{e}");
    assert_eq!(SweepResults::merge(parts.clone()).unwrap().rows.len(), 3);
    // So is a shard run on another measured road: same files, new data.
    let measured = std::fs::read_to_string(d.join("curb.json"))
        .unwrap()
        .replace(
            r#""right": { "type": "flat" }"#,
            r#""right": { "type": "measured", "file": "road.csv" }"#,
        );
    write(&d, "m.json", &measured);
    let on_road = |heights: &str| {
        write(&d, "road.csv", &format!("x,h\n-50,0\n0,0\n50,{heights}\n"));
        let m = write(&d, "ms.json", &text.replace("curb.json", "m.json"));
        sweep::load(&m).unwrap().run((0, 3), &|| {})
    };
    let (a, b) = (on_road("0.01"), on_road("0.02"));
    assert_ne!(a.fingerprint, b.fingerprint);
    // --out naming a shard would overwrite it: refused, the shard intact.
    let awp = env!("CARGO_BIN_EXE_awp");
    for k in 0..3 {
        let o = Command::new(awp)
            .args([
                "sweep",
                "s.json",
                "--shard",
                &format!("{k}/3"),
                "--out",
                &format!("p{k}"),
            ])
            .current_dir(&d)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let before = std::fs::read_to_string(d.join("p0/sweep.json")).unwrap();
    let o = Command::new(awp)
        .args(["sweep-merge", "p0", "p1", "p2", "--out", "p0"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is one of the shards being merged"));
    assert_eq!(
        std::fs::read_to_string(d.join("p0/sweep.json")).unwrap(),
        before
    );
}

#[test]
fn a_plot_of_no_figure_is_refused_before_any_case_and_a_sweep_of_failures_fails() {
    let d = dir("plot-check");
    let awp = env!("CARGO_BIN_EXE_awp");
    write(
        &d,
        "typo.json",
        r#"{"base": "curb.json", "vary": {"speed": {"values": [1.0, 2.0]}}, "plot": {"x": "speed", "y": "F_fl_mx"}}"#,
    );
    let o = Command::new(awp)
        .args(["sweep", "typo.json", "--out", "typo"])
        .current_dir(&d)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("at `plot.y`: `F_fl_mx` is not a figure of this sweep; the figures are F_fl_max, F_fl_min"), "{e}");
    assert!(!d.join("typo").exists());
    // Every case fails: nothing is written, and the command fails naming
    // each case's error.
    write(
        &d,
        "bad.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.R_0": {"values": [-1.0, -2.0]}}}"#,
    );
    let o = Command::new(awp)
        .args(["sweep", "bad.json", "--out", "bad"])
        .current_dir(&d)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(e.contains("every case failed (case 0: "), "{e}");
    assert!(
        e.contains("nothing was written (bad keeps what it had); the other cases:\n  case 1: "),
        "{e}"
    );
    assert!(!d.join("bad").exists());
    // With a plot too: the cases' error is the message, not the plot's
    // want of a successful case.
    write(
        &d,
        "bad_plot.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.R_0": {"values": [-1.0, -2.0]}},
            "plot": {"x": "parameters.tyre.R_0", "y": "F_fl_max"}}"#,
    );
    let o = Command::new(awp)
        .args(["sweep", "bad_plot.json", "--out", "bad_plot"])
        .current_dir(&d)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("bad_plot.json: every case failed (case 0: ") && e.contains("R_0"),
        "{e}"
    );
    assert!(!e.contains("no successful case"), "{e}");
    assert!(!d.join("bad_plot").exists());
}

#[test]
fn the_figure_names_known_before_a_run_are_those_it_gives() {
    let d = dir("names");
    let p = write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "vary": {"speed": {"values": [1.5]}}}"#,
    );
    let s = sweep::load(&p).unwrap();
    let r = s.run((0, 1), &|| {});
    let given: Vec<String> = r.rows[0].figures.keys().cloned().collect();
    let scenario = awp_cli::scenario::load_scenario(&d.join("curb.json")).unwrap();
    let layout = awp_cli::runner::find("medium_awp")
        .unwrap()
        .layout(&scenario)
        .unwrap();
    assert_eq!(sweep::figure_names(&layout, None), given);
}

#[test]
fn a_plot_is_checked_on_a_case_that_builds_and_a_closed_pipe_loses_no_file() {
    let d = dir("plot-first-bad");
    write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.k_t": {"values": [-1.0, 6e5]}}, "plot": {"x": "parameters.tyre.k_t", "y": "F_fl_max"}}"#,
    );
    // Standard output a pipe whose reader has gone: the files are all
    // written all the same.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let o = Command::new(env!("CARGO_BIN_EXE_awp"))
        .args(["sweep", "s.json", "--out", "out"])
        .current_dir(&d)
        .stdout(writer)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["sweep.csv", "sweep.json", "sweep.png"] {
        assert!(d.join("out").join(f).is_file(), "{f}");
    }
    let csv = std::fs::read_to_string(d.join("out/sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert!(rows[1].contains("must be >= 0"), "{}", rows[1]);
    assert!(rows[2].contains(",ok,"), "{}", rows[2]);
}

#[test]
fn a_sweep_cases_figures_are_those_of_the_case_run_alone_at_a_tight_tolerance() {
    // Issue 10's accuracy for sweeps: at the settings of the shipped
    // sweep (`sweep_10k.json`: its integrator and its parameters, the
    // whole curb run), with no output rows (the extremes from the steps
    // and mid-step probes), every figure within 2e-3 of its scale of the
    // same cases at rtol 1e-10 — the peaks the solution's, not samples'. A
    // figure's scale is its channel's size: the largest |figure| of that
    // channel over the cases (a tyre's minimum, 0 where it lifts off, is
    // measured by its forces); for a time off the ground, the run's
    // length.
    const LIMIT: f64 = 2e-3;
    const CASES: usize = 6;
    let d = dir("accuracy");
    let m = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp");
    std::fs::copy(m.join("curb.json"), d.join("curb_full.json")).unwrap();
    let shipped: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m.join("sweep_10k.json")).unwrap()).unwrap();
    let curb: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m.join("curb.json")).unwrap()).unwrap();
    let t_end = curb["t_end"].as_f64().unwrap();
    let sweep_at = |integrator: &serde_json::Value| {
        let text = serde_json::json!({
            "base": "curb_full.json",
            "integrator": integrator,
            "vary": shipped["vary"],
            "design": {"latin_hypercube": {"samples": CASES, "seed": 1}},
        });
        let p = write(&d, "s.json", &text.to_string());
        sweep::load(&p).unwrap().run((0, 1), &|| {})
    };
    let tight_settings =
        serde_json::json!({"method": "dormand_prince", "rtol": 1e-10, "atol": 1e-12});
    let (loose, tight) = (sweep_at(&shipped["integrator"]), sweep_at(&tight_settings));
    assert_eq!(loose.rows.len(), CASES);
    let found = awp_cli::sweep_accuracy::deviations(&loose, &tight, t_end).unwrap();
    assert!(found.len() > 20, "{found:?}");
    for f in &found {
        assert!(
            f.deviation <= LIMIT,
            "case {}: {} at the sweep's settings is {:.2e} of its scale off rtol 1e-10",
            f.case,
            f.figure,
            f.deviation
        );
    }
}

#[test]
fn a_loose_integrator_is_warned_of_once_for_the_whole_sweep() {
    let d = dir("loose");
    let p = write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "vary": {"speed": {"values": [1.5, 1.6]}},
            "integrator": {"method": "dormand_prince", "rtol": 1e-2, "atol": 1e-6}}"#,
    );
    assert_eq!(sweep::load(&p).unwrap().warnings().len(), 1);
    let o = Command::new(env!("CARGO_BIN_EXE_awp"))
        .args(["sweep", "s.json", "--out", "o"])
        .current_dir(&d)
        .output()
        .unwrap();
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(o.status.success(), "{e}");
    assert_eq!(
        e.matches("warning: s.json: `rtol` 0.01 is loose").count(),
        1,
        "{e}"
    );
    // The base's own integrator when the sweep gives none.
    base_with(
        &d,
        "loose_base.json",
        r#"{"method": "sdirk4", "rtol": 1e-6, "atol": 1e-3}"#,
    );
    let p = write(
        &d,
        "b.json",
        r#"{"base": "loose_base.json", "vary": {"speed": {"values": [1.5]}}}"#,
    );
    let s = sweep::load(&p).unwrap();
    let w = s.warnings();
    assert!(
        w.len() == 1 && w[0].ends_with("loose_base.json: `atol` 1e-3 m or rad is loose (above 1e-5): the results may be far from converged; the default is 1e-8, and a run at half the tolerance shows how far"),
        "{w:?}"
    );
    // Varied: each case's own settings count, a loose placeholder that
    // every case replaces does not.
    let varied = |values: &str| {
        let text = format!(
            r#"{{"base": "curb.json", "integrator": {{"method": "dormand_prince", "rtol": 0.5, "atol": 1e-6}},
                "vary": {{"integrator.rtol": {{"values": {values}}}}}}}"#
        );
        let p = write(&d, "v.json", &text);
        sweep::load(&p).unwrap().warnings().to_vec()
    };
    assert!(varied("[1e-5, 1e-6]").is_empty());
    let w = varied("[1e-2, 2e-2, 1e-2, 1e-5]");
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[1].contains("v.json: in 1 case: `rtol` 0.02 is loose"),
        "{w:?}"
    );
    assert!(w[0].ends_with("v.json: in 2 cases: `rtol` 0.01 is loose (above 1e-3): the results may be far from converged; the default is 1e-6, and a run at half the tolerance shows how far"), "{w:?}");
}

#[test]
fn a_shard_whose_cases_all_fail_still_writes_them_for_the_merge() {
    let d = dir("failed-shard");
    // Case 0 fails (a negative radius), case 1 runs: shard 0/2 holds only
    // the failure.
    write(
        &d,
        "s.json",
        r#"{"base": "curb.json", "vary": {"parameters.tyre.R_0": {"values": [-1.0, 0.5]}}}"#,
    );
    let awp = env!("CARGO_BIN_EXE_awp");
    let o = shard(&d, "s.json", 0, 2);
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains("s.json: every case of shard 0/2 failed (case 0: "),
        "{e}"
    );
    assert!(d.join("part0/sweep.json").is_file());
    assert!(shard(&d, "s.json", 1, 2).status.success());
    let o = Command::new(awp)
        .args(["sweep-merge", "part0", "part1", "--out", "all"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(d.join("all/sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
}

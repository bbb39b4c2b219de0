use std::f64::consts::PI;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use super::*;

fn analytic(spec: ProfileSpec) -> Profile {
    spec.load(Path::new(".")).unwrap()
}

fn curb() -> Profile {
    analytic(ProfileSpec::Analytic(AnalyticProfile::Curb(Curb {
        H: 0.10,
        L: 0.10,
        W: 0.50,
        xi_0: 2.75,
    })))
}

#[test]
fn curb_against_spec_formula() {
    let p = curb();
    let (h, l, w, x0) = (0.10, 0.10, 0.50, 2.75);
    let cases = [
        (2.74, 0.0),
        (2.75, 0.0),
        (2.75 + 0.05, h * (1.0 - (PI * 0.5).cos()) / 2.0),
        (2.75 + l, h),
        (2.75 + 0.3, h),
        (2.75 + l + w, h),
        (2.75 + l + w + 0.025, h * (1.0 + (PI * 0.25).cos()) / 2.0),
        (2.75 + 2.0 * l + w, 0.0),
        (5.0, 0.0),
    ];
    for (xi, want) in cases {
        let got = p.eval(xi).0;
        assert!((got - want).abs() < 1e-15, "h({xi}) = {got}, want {want}");
    }
    // Continuous height and slope at the breakpoints; slope = FD.
    let bps = p.breakpoints();
    assert_eq!(bps.len(), 4);
    assert!((bps[0] - x0).abs() < 1e-15 && (bps[3] - (x0 + 2.0 * l + w)).abs() < 1e-15);
    for b in bps {
        let (a, sa) = p.eval(b - 1e-12);
        let (c, sc) = p.eval(b + 1e-12);
        assert!((a - c).abs() < 1e-10 && (sa - sc).abs() < 1e-9);
    }
    for xi in [2.76, 2.8, 2.83, 3.36, 3.4] {
        let e = 1e-7;
        let fd = (p.eval(xi + e).0 - p.eval(xi - e).0) / (2.0 * e);
        assert!((fd - p.eval(xi).1).abs() < 1e-6, "slope at {xi}");
    }
}

#[test]
fn bump_pothole_step_ramp_against_formulas() {
    let b = analytic(ProfileSpec::Analytic(AnalyticProfile::Bump(Bump {
        H: 0.05,
        L: 0.4,
        xi_0: 1.0,
    })));
    assert_eq!(b.eval(0.99), (0.0, 0.0));
    assert!((b.eval(1.2).0 - 0.05).abs() < 1e-15);
    assert!((b.eval(1.1).0 - 0.05 * (PI * 0.25).sin()).abs() < 1e-15);
    assert!((b.eval(1.0).1 - 0.05 * PI / 0.4).abs() < 1e-12);
    assert_eq!(b.eval(1.400001), (0.0, 0.0));
    assert_eq!(b.breakpoints(), vec![1.0, 1.4]);
    let p = analytic(ProfileSpec::Analytic(AnalyticProfile::Pothole(Pothole {
        D: 0.05,
        L: 0.4,
        xi_0: 1.0,
    })));
    assert!((p.eval(1.2).0 + 0.05).abs() < 1e-15);
    let s = analytic(ProfileSpec::Analytic(AnalyticProfile::Step(Step {
        H: -0.03,
        xi_0: 2.0,
    })));
    assert_eq!(s.eval(1.999999), (0.0, 0.0));
    assert_eq!(s.eval(2.0), (-0.03, 0.0));
    let r = analytic(ProfileSpec::Analytic(AnalyticProfile::Ramp(Ramp {
        H: 0.2,
        L: 2.0,
        xi_0: 1.0,
    })));
    assert_eq!(r.eval(0.5), (0.0, 0.0));
    assert!((r.eval(1.5).0 - 0.05).abs() < 1e-15 && (r.eval(1.5).1 - 0.1).abs() < 1e-15);
    assert_eq!(r.eval(3.5), (0.2, 0.0));
    assert_eq!(
        analytic(ProfileSpec::Analytic(AnalyticProfile::Flat)).eval(7.0),
        (0.0, 0.0)
    );
}

/// Level exactly where the formulas are constant: sampled over each
/// stretch between breakpoints, a level stretch has one height and no
/// slope, any other does not.
#[test]
fn level_stretches_are_those_of_constant_height() {
    let spec = |a| analytic(ProfileSpec::Analytic(a));
    let profiles = [
        curb(),
        spec(AnalyticProfile::Bump(Bump {
            H: 0.05,
            L: 0.4,
            xi_0: 1.0,
        })),
        spec(AnalyticProfile::Pothole(Pothole {
            D: 0.05,
            L: 0.4,
            xi_0: 1.0,
        })),
        spec(AnalyticProfile::Step(Step { H: -0.1, xi_0: 1.0 })),
        spec(AnalyticProfile::Ramp(Ramp {
            H: 0.2,
            L: 2.0,
            xi_0: 1.0,
        })),
        spec(AnalyticProfile::Flat),
    ];
    for p in &profiles {
        let mut edges = vec![-10.0];
        edges.extend(p.breakpoints());
        edges.push(10.0);
        for w in edges.windows(2) {
            let inside = (1..20).map(|k| w[0] + (w[1] - w[0]) * k as f64 / 20.0);
            let values: Vec<(f64, f64)> = inside.map(|xi| p.eval(xi)).collect();
            let constant = values.iter().all(|v| v.1 == 0.0 && v.0 == values[0].0);
            let middle = 0.5 * (w[0] + w[1]);
            assert_eq!(p.level_at(middle), constant, "{p:?} on {w:?}");
            // The stretch starts at its breakpoint.
            assert_eq!(p.level_at(w[0]), constant, "{p:?} at {}", w[0]);
        }
    }
    let sampled =
        Profile::Sampled(spline::CubicSpline::new(vec![0.0, 1.0, 2.0], vec![0.0; 3]).unwrap());
    assert!(
        !sampled.level_at(1.0),
        "a measured profile is never taken as level"
    );
    // A wheel not driven over its profile, or on level ground, stays put.
    let parked = WheelInput::Profile {
        profile: Arc::new(sampled),
        x: 0.5,
        speed: 0.0,
    };
    assert!(parked.level_after(3.0));
    assert!(WheelInput::Level { height: 0.2 }.level_after(0.0));
    // The front wheel at the curb's foot (t = 1 s): the stretch after it
    // is the rising flank, the stretch before it level.
    let w = WheelInput::Profile {
        profile: Arc::new(curb()),
        x: 1.25,
        speed: 1.5,
    };
    assert!(w.level_after(0.999) && !w.level_after(1.0));
}

#[test]
fn bad_profile_values_are_refused_by_name() {
    let e = ProfileSpec::Analytic(AnalyticProfile::Curb(Curb {
        H: 0.1,
        L: 0.0,
        W: 0.5,
        xi_0: 0.0,
    }))
    .load(Path::new("."))
    .unwrap_err();
    assert!(e.contains("`L`"), "{e}");
    let e = ProfileSpec::Analytic(AnalyticProfile::Bump(Bump {
        H: f64::NAN,
        L: 1.0,
        xi_0: 0.0,
    }))
    .load(Path::new("."))
    .unwrap_err();
    assert!(e.contains("`H` must be a finite number"), "{e}");
}

#[test]
fn wheel_input_maps_time_to_road_distance() {
    let w = WheelInput::Profile {
        profile: Arc::new(curb()),
        x: 1.25,
        speed: 1.5,
    };
    // The front wheel reaches ξ_0 = 2.75 at t = (2.75 − 1.25)/1.5 = 1 s.
    assert_eq!(w.eval(0.999).0, 0.0);
    let (h, hd) = w.eval(1.0 + 0.05 / 1.5);
    let p = curb().eval(2.8);
    assert!((h - p.0).abs() < 1e-15 && (hd - 1.5 * p.1).abs() < 1e-12);
    let t = w.breakpoint_times();
    assert!((t[0] - 1.0).abs() < 1e-15);
    let road = Road {
        wheels: vec![w.clone(), w],
    };
    assert_eq!(road.breakpoint_times(0.0).len(), 4);
}

#[test]
fn iso8608_roads_have_the_class_roughness() {
    // Variance of h equals ∫ G(n) dn over the generated band.
    let spec = ProfileSpec::Iso8608(Iso8608 {
        class: IsoClass::C,
        seed: 7,
        length: 200.0,
        xi_0: 0.0,
        dx: None,
    });
    let p = spec.load(Path::new(".")).unwrap();
    let again = spec.load(Path::new(".")).unwrap();
    assert_eq!(p, again, "a seed gives the same road");
    let n0 = 0.1;
    let g0 = IsoClass::C.psd_at_n0();
    assert_eq!(g0, 256e-6);
    let (n_lo, n_hi) = (1.0 / 200.0, 10.0);
    let variance_theory = g0 * n0 * n0 * (1.0 / n_lo - 1.0 / n_hi);
    let samples: Vec<f64> = (0..40000)
        .map(|k| p.eval(1.0 + k as f64 * 0.004975).0)
        .collect();
    let mean = samples.iter().sum::<f64>() / samples.len() as f64;
    let var = samples.iter().map(|h| (h - mean).powi(2)).sum::<f64>() / samples.len() as f64;
    // One random realisation: within a factor of two.
    assert!(
        var > 0.5 * variance_theory && var < 2.0 * variance_theory,
        "{var} vs {variance_theory}"
    );
    let other = ProfileSpec::Iso8608(Iso8608 {
        class: IsoClass::C,
        seed: 8,
        length: 200.0,
        xi_0: 0.0,
        dx: None,
    })
    .load(Path::new("."))
    .unwrap();
    assert_ne!(p, other);
    // Starts level.
    assert_eq!(p.eval(0.0).0, 0.0);
}

fn temp_file(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("awp-road-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::File::create(&path)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    path
}

#[test]
fn measured_profiles_and_time_histories_from_csv() {
    let path = temp_file(
        "road.csv",
        "distance,height\n0,0\n1,0.01\n2,0.0\n3,-0.01\n4,0\n",
    );
    let spec = ProfileSpec::Measured(Measured {
        file: path.file_name().unwrap().into(),
    });
    let p = spec.load(path.parent().unwrap()).unwrap();
    assert!((p.eval(1.0).0 - 0.01).abs() < 1e-15);
    assert!((p.eval(3.0).0 + 0.01).abs() < 1e-15);
    let path = temp_file("fl.csv", "t,h,hdot\n0,0,0\n0.5,0.01,0.02\n1.0,0.02,0\n");
    let h = TimeHistory::load(&path).unwrap();
    assert_eq!(h.eval(0.5), (0.01, 0.02));
}

#[test]
fn bad_csv_lines_name_the_file_and_line() {
    let path = temp_file("bad.csv", "distance,height\n0,0\n1,0.01\n2,oops\n");
    let e = ProfileSpec::Measured(Measured { file: path.clone() })
        .load(Path::new("/"))
        .unwrap_err();
    assert!(e.contains("bad.csv, line 4: expected numbers"), "{e}");
    let path = temp_file("short.csv", "0,0\n1\n");
    let e = TimeHistory::load(&path).unwrap_err();
    assert!(
        e.contains("short.csv, line 2: expected 2 to 3 columns, found 1"),
        "{e}"
    );
    let path = temp_file("order.csv", "0,0\n1,1\n0.5,2\n");
    let e = TimeHistory::load(&path).unwrap_err();
    assert!(
        e.contains("order.csv") && e.contains("increase strictly"),
        "{e}"
    );
    let e = TimeHistory::load(Path::new("/nonexistent/x.csv")).unwrap_err();
    assert!(e.contains("/nonexistent/x.csv"), "{e}");
}

#[test]
fn profiles_are_read_by_type_with_errors_naming_the_key() {
    let read = |s: &str| serde_json::from_str::<ProfileSpec>(s).map_err(|e| e.to_string());
    assert_eq!(
        read(r#"{"type": "step", "H": 0.1, "xi_0": 2.0}"#).unwrap(),
        ProfileSpec::Analytic(AnalyticProfile::Step(Step { H: 0.1, xi_0: 2.0 }))
    );
    let e =
        read(r#"{"type": "curb", "H": 0.1, "L": 0.1, "W": 0.5, "xi_0": 1, "Q": 2}"#).unwrap_err();
    assert!(
        e.starts_with("`Q`: unknown field for a `curb` profile, expected H, L, W, xi_0"),
        "{e}"
    );
    let e = read(r#"{"type": "flat", "H": 0.1}"#).unwrap_err();
    assert!(
        e.starts_with("`H`: unknown field for a `flat` profile, expected none"),
        "{e}"
    );
    let e = read(r#"{"type": "iso8608", "class": "Z", "seed": 1, "length": 10}"#).unwrap_err();
    assert!(
        e.starts_with("`class`: invalid value: string \"Z\", expected a road class, one of the letters A to H"),
        "{e}"
    );
    let e = read(r#"{"type": "iso8608", "class": 5, "seed": 1, "length": 10}"#).unwrap_err();
    assert!(
        e.contains("expected a road class, one of the letters A to H"),
        "{e}"
    );
    // A seed is a whole number, also when written as 3.0.
    let iso = |seed: &str| {
        read(&format!(
            r#"{{"type": "iso8608", "class": "C", "seed": {seed}, "length": 10}}"#
        ))
    };
    match iso("3.0").unwrap() {
        ProfileSpec::Iso8608(s) => assert_eq!((s.class, s.seed), (IsoClass::C, 3)),
        other => panic!("{other:?}"),
    }
    for bad in ["-1", "1.5", "1e20", "\"x\""] {
        let e = iso(bad).unwrap_err();
        assert!(
            e.contains("expected a whole number from 0 to 2^64 - 1"),
            "{bad}: {e}"
        );
    }
    let e = read(r#"{"type": "bump", "H": 0.1, "L": 1}"#).unwrap_err();
    assert!(
        e.starts_with("missing field `xi_0` of a `bump` profile"),
        "{e}"
    );
    let e = read(r#"{"H": 0.1}"#).unwrap_err();
    assert!(
        e.starts_with(
            "missing field `type`: one of flat, curb, bump, pothole, step, ramp, measured, iso8608"
        ),
        "{e}"
    );
    let e = read(r#"[1]"#).unwrap_err();
    assert!(
        e.starts_with("invalid type: an array, expected a road profile object"),
        "{e}"
    );
    assert_eq!(profile::read::PROFILE_TYPES.len(), 8);
}

#[test]
fn iso8608_heights_by_fft_equal_the_direct_sum_of_waves() {
    // A second formulation: Σ a·cos(2π·n·s + φ) summed directly.
    for (samples, dx) in [(200, 0.05), (257, 0.03), (1001, 0.01)] {
        let waves = profile::iso8608_waves(IsoClass::D, 3, samples, dx);
        assert_eq!(waves.len(), samples / 2);
        let fast = profile::sum_of_waves(&waves, samples);
        assert_eq!(fast.len(), samples + 1);
        let peak = fast.iter().fold(0.0f64, |m, h| m.max(h.abs()));
        for (i, h) in fast.iter().enumerate() {
            let s = i as f64 * dx;
            let direct: f64 = waves
                .iter()
                .map(|&(n, a, phase)| a * (2.0 * PI * n * s + phase).cos())
                .sum();
            assert!(
                (h - direct).abs() < 1e-12 * peak,
                "{samples} {i}: {h} vs {direct}"
            );
        }
    }
}

#[test]
fn roads_with_too_many_samples_are_refused_before_any_work() {
    for (length, dx) in [(1e9, 0.05), (1000.0, 1e-9)] {
        let spec = ProfileSpec::Iso8608(Iso8608 {
            class: IsoClass::C,
            seed: 1,
            length,
            xi_0: 0.0,
            dx: Some(dx),
        });
        let e = spec.load(Path::new(".")).unwrap_err();
        assert!(
            e.contains("samples, more than the 2e6 a road may have"),
            "{e}"
        );
    }
    // A 10 km road at the default spacing is fine, and fast (one FFT).
    let long = ProfileSpec::Iso8608(Iso8608 {
        class: IsoClass::C,
        seed: 1,
        length: 1e4,
        xi_0: 0.0,
        dx: None,
    });
    assert!(long.load(Path::new(".")).is_ok());
}

#[test]
fn a_road_file_too_large_or_too_long_is_refused() {
    let rows: String = (0..2_000_001).map(|i| format!("{i},0\n")).collect();
    let path = temp_file("too_long.csv", &rows);
    let e = csv_columns(&path, 2, 2).unwrap_err();
    assert!(e.contains("line 2000001: more than the 2e6 samples"), "{e}");
    let bad = temp_file("bad_line.csv", &format!("0,0\n1,{}\n", "x".repeat(10_000)));
    let e = csv_columns(&bad, 2, 2).unwrap_err();
    assert!(
        e.len() < 200 && e.contains("expected numbers, found `1,xxx"),
        "{e}"
    );
    #[cfg(unix)]
    {
        let e = csv_columns(Path::new("/dev/zero"), 2, 2).unwrap_err();
        assert!(
            e.contains("larger than 256 MB, not a road or time-history file"),
            "{e}"
        );
        // A sparse file of 300 MB is refused by its size, unread.
        let sparse = std::env::temp_dir().join(format!("awp-sparse-{}.csv", std::process::id()));
        std::fs::File::create(&sparse)
            .unwrap()
            .set_len(300 << 20)
            .unwrap();
        let e = csv_columns(&sparse, 2, 2).unwrap_err();
        assert!(e.contains("larger than 256 MB"), "{e}");
        let _ = std::fs::remove_file(&sparse);
    }
}

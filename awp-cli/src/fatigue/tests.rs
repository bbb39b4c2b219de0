use super::*;

const EXACT: f64 = 1e-12;

#[test]
fn the_damage_equivalent_load_by_hand() {
    // Ranges 2 (one cycle) and 4 (half a cycle), m = 3, N_eq = 10:
    // (1·8 + 0.5·64)/10 = 4, DEL = 4^(1/3).
    let cycles = [
        Cycle {
            range: 2.0,
            mean: 0.0,
            count: 1.0,
        },
        Cycle {
            range: 4.0,
            mean: 1.0,
            count: 0.5,
        },
    ];
    let del = damage_equivalent_load(&cycles, 3.0, 10.0);
    assert!((del - 4f64.powf(1.0 / 3.0)).abs() < EXACT, "{del}");
    // N_eq equal to the cycles of one range: the DEL is that range.
    let same = [Cycle {
        range: 7.0,
        mean: 0.0,
        count: 1.0,
    }; 5];
    assert!((damage_equivalent_load(&same, 5.0, 5.0) - 7.0).abs() < EXACT);
    assert_eq!(damage_equivalent_load(&[], 3.0, 1e6), 0.0);
    // A large slope does not overflow: the largest range dominates.
    let big = damage_equivalent_load(&cycles, 400.0, 0.5);
    assert!((big - 4.0).abs() < 1e-9, "{big}");
    // Nor a tiny equivalent count: 4·(0.625 / n)^(1/3) with n = 1e-320
    // (0.625 = 1·(2/4)³ + 0.5·1), about 3.4e106, taken in decimal logs.
    let n = 1e-320;
    let tiny = damage_equivalent_load(&cycles, 3.0, n);
    let want = 4.0 * 10f64.powf((0.625f64.log10() - n.log10()) / 3.0);
    assert!(
        ((tiny - want) / want).abs() < 1e-12,
        "{tiny} against {want}"
    );
}

#[test]
fn a_spectrum_of_the_standards_example() {
    let h = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
    let f = spectrum(&h, &Options::default());
    assert_eq!(f.turning_points, 9);
    assert_eq!(f.total_cycles, 4.0);
    assert_eq!(f.max_range, 9.0);
    assert_eq!(f.cycles.len(), 7);
    assert_eq!(f.n_eq, 1e6);
    assert_eq!(f.del.keys().collect::<Vec<_>>(), vec!["3", "5"]);
    // Σ n·S³ = ½·27 + 1½·64 + ½·216 + 1·512 + ½·729 = 1094.
    let expected = (1094.0f64 / 1e6).powf(1.0 / 3.0);
    assert!((f.del["3"] - expected).abs() < EXACT, "{}", f.del["3"]);
    // 32 bins of 9/32: every count in its bin, the largest in the last.
    assert_eq!(f.histogram.counts.iter().sum::<f64>(), 4.0);
    assert_eq!(f.histogram.counts[31], 0.5);
    assert_eq!(f.histogram.range_edges.len(), 33);
    assert_eq!(f.histogram.range_edges[32], 9.0);
}

fn table(names: &[&str], columns: Vec<Vec<f64>>) -> Table {
    Table {
        origin: "t.csv".into(),
        time_name: "t".into(),
        time: (0..columns[0].len()).map(|i| i as f64).collect(),
        names: names.iter().map(|s| s.to_string()).collect(),
        columns,
    }
}

#[test]
fn options_and_channels_are_checked() {
    let t = table(&["a", "b"], vec![vec![0.0, 1.0, 0.0], vec![1.0, 1.0, 1.0]]);
    let s = spectra(&t, &Options::default()).unwrap();
    assert_eq!(s.channels.keys().collect::<Vec<_>>(), vec!["a", "b"]);
    // A constant channel: no cycle, DEL 0.
    assert_eq!(
        (s.channels["b"].total_cycles, s.channels["b"].del["3"]),
        (0.0, 0.0)
    );
    let bad = |o: Options| spectra(&t, &o).unwrap_err().0;
    let with = |slopes: Vec<f64>, n: f64| Options {
        slopes,
        equivalent_cycles: n,
        channels: None,
    };
    assert!(bad(with(vec![0.0], 1e6))
        .contains("--m: a Wöhler slope must be a positive number, found 0"));
    assert!(bad(with(vec![f64::NAN], 1e6)).contains("found NaN"));
    assert!(bad(with(vec![3.0, 3.0], 1e6)).contains("the slope 3 is given twice"));
    assert!(bad(with(vec![], 1e6)).contains("at least one"));
    assert!(bad(with(vec![3.0], -1.0)).contains("--neq"));
    let o = Options {
        channels: Some(vec!["c".into()]),
        ..Options::default()
    };
    assert!(bad(o).contains("`c` is not a channel of t.csv (its channels: `a`, `b`)"));
    let csv = s.to_csv(&Options::default());
    assert_eq!(
        csv.lines().next().unwrap(),
        "channel,turning_points,cycles,max_range,del_m3,del_m5"
    );
    assert!(csv.contains("\na,3,1,1,"), "{csv}");
}

#[test]
fn streaming_counts_equal_whole_history_counts() {
    use awp_runtime::results::RowSink;
    let h = [-2.0, 1.0, -3.0, 5.0, -1.0, 3.0, -4.0, 4.0, -2.0];
    let mut s = StreamingSpectra::new(vec!["b".into()]);
    s.begin(&["t".into(), "a".into(), "b".into()]).unwrap();
    for (i, x) in h.iter().enumerate() {
        s.row(&[i as f64, 0.0, *x]).unwrap();
    }
    let f = s.figures(&[3.0], 1e6);
    let whole = spectrum(&h, &Options::default());
    assert_eq!(f["b_del_m3"], whole.del["3"]);
    let mut missing = StreamingSpectra::new(vec!["c".into()]);
    let e = missing.begin(&["t".into()]).unwrap_err().to_string();
    assert!(e.contains("no channel `c` to count"), "{e}");
}

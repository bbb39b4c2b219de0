//! How far a sweep's figures are from the same cases run at a tight
//! tolerance: issue 10's measure of a sweep's accuracy, each figure's
//! largest deviation as a fraction of its scale.
//!
//! A figure's scale is its channel's size: the largest |figure| of that
//! channel over the reference's cases (its `_min`, `_max` and `_absmax`
//! together: a tyre's minimum, 0 where it lifts off, is measured by its
//! forces); for a time off the ground (`_lift_off_s`), the run's length.

use crate::report::SweepResults;

/// The endings of a channel's figures.
const CHANNEL_FIGURES: [&str; 3] = ["_min", "_max", "_absmax"];
/// The ending of a tyre's time off the ground (s).
const TIME_OFF: &str = "_lift_off_s";

/// One figure's largest deviation over the cases.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureDeviation {
    pub figure: String,
    /// max |figure − reference| / scale over the cases.
    pub deviation: f64,
    /// The case where it is largest.
    pub case: usize,
}

/// The channel a figure is of (`F_fl` of `F_fl_max`).
fn channel(figure: &str) -> &str {
    CHANNEL_FIGURES
        .iter()
        .find_map(|s| figure.strip_suffix(s))
        .unwrap_or(figure)
}

/// |a − b|, 0 where both are NaN (no value either way), infinite where
/// one alone is.
fn gap(a: f64, b: f64) -> f64 {
    match (a.is_nan(), b.is_nan()) {
        (true, true) => 0.0,
        (false, false) => (a - b).abs(),
        _ => f64::INFINITY,
    }
}

/// Each figure of `run` against the same cases of `reference` (the same
/// sweep at a tight tolerance), largest first; figures of scale 0 are
/// left out. `t_end` (s) scales the times off the ground. Cases are
/// matched by number; a case that failed in either is an error.
pub fn deviations(
    run: &SweepResults,
    reference: &SweepResults,
    t_end: f64,
) -> Result<Vec<FigureDeviation>, String> {
    if run.rows.len() != reference.rows.len() {
        return Err(format!(
            "{} cases against {} in the reference",
            run.rows.len(),
            reference.rows.len()
        ));
    }
    if let Some((a, b)) = run
        .rows
        .iter()
        .zip(&reference.rows)
        .find(|(a, b)| a.case != b.case || a.values != b.values || !a.is_ok() || !b.is_ok())
    {
        return Err(format!(
            "case {} ({}) does not match the reference's case {} ({}), or one failed",
            a.case, a.status, b.case, b.status
        ));
    }
    let names = reference.figure_names();
    if let Some((r, name)) = reference.rows.iter().find_map(|r| {
        names
            .iter()
            .find(|n| !r.figures.contains_key(*n))
            .map(|n| (r, n))
    }) {
        return Err(format!(
            "the reference's case {} has no figure `{name}`",
            r.case
        ));
    }
    let scale = |name: &str| {
        if name.ends_with(TIME_OFF) {
            return t_end;
        }
        let of = |n: &&String| channel(n) == channel(name);
        let same: Vec<&String> = names.iter().filter(of).collect();
        let rows = reference.rows.iter();
        rows.flat_map(|r| same.iter().map(move |n| r.figures[*n].abs()))
            .fold(0.0, f64::max)
    };
    let mut found = Vec::new();
    for name in &names {
        let s = scale(name);
        if s == 0.0 {
            continue;
        }
        let mut worst = (0.0, 0);
        for (a, b) in run.rows.iter().zip(&reference.rows) {
            let Some(&value) = a.figures.get(name) else {
                return Err(format!("case {} has no figure `{name}`", a.case));
            };
            let d = gap(value, b.figures[name]) / s;
            if d > worst.0 {
                worst = (d, a.case);
            }
        }
        let (deviation, case) = worst;
        found.push(FigureDeviation {
            figure: name.clone(),
            deviation,
            case,
        });
    }
    found.sort_by(|a, b| b.deviation.total_cmp(&a.deviation));
    Ok(found)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::CaseRow;
    use indexmap::IndexMap;

    /// A sweep of cases with these figures.
    fn sweep(figures: &[&[(&str, f64)]]) -> SweepResults {
        let rows = figures
            .iter()
            .enumerate()
            .map(|(case, f)| CaseRow {
                case,
                values: vec![case as f64],
                status: CaseRow::OK.into(),
                figures: f
                    .iter()
                    .map(|&(n, v)| (n.to_string(), v))
                    .collect::<IndexMap<_, _>>(),
            })
            .collect();
        SweepResults {
            parameters: vec!["p".into()],
            total_cases: figures.len(),
            fingerprint: String::new(),
            rows,
        }
    }

    #[test]
    fn a_figure_is_scaled_by_its_channel_and_a_time_off_the_ground_by_the_run() {
        let reference = sweep(&[
            &[
                ("F_min", 0.0),
                ("F_max", 100.0),
                ("F_lift_off_s", 0.0),
                ("m_min", f64::NAN),
            ],
            &[
                ("F_min", 10.0),
                ("F_max", 200.0),
                ("F_lift_off_s", 0.1),
                ("m_min", 0.5),
            ],
        ]);
        let run = sweep(&[
            &[
                ("F_min", 1.0),
                ("F_max", 100.0),
                ("F_lift_off_s", 0.0),
                ("m_min", f64::NAN),
            ],
            &[
                ("F_min", 10.0),
                ("F_max", 198.0),
                ("F_lift_off_s", 0.2),
                ("m_min", 0.5),
            ],
        ]);
        let found = deviations(&run, &reference, 5.0).unwrap();
        let of = |n: &str| {
            found
                .iter()
                .find(|f| f.figure == n)
                .map(|f| (f.deviation, f.case))
        };
        // F's minimum by F's size (200), not by its own largest (10).
        assert_eq!(of("F_min"), Some((1.0 / 200.0, 0)));
        assert_eq!(of("F_max"), Some((2.0 / 200.0, 1)));
        assert_eq!(
            of("F_lift_off_s").map(|(d, c)| ((d - 0.02).abs() < 1e-15, c)),
            Some((true, 1))
        );
        // NaN in both is no deviation; largest first.
        assert_eq!(of("m_min"), Some((0.0, 0)));
        assert_eq!(found[0].figure, "F_lift_off_s");
        // NaN in one alone is as far off as can be.
        let lost = sweep(&[
            &[
                ("F_min", 1.0),
                ("F_max", 100.0),
                ("F_lift_off_s", 0.0),
                ("m_min", 0.1),
            ],
            &[
                ("F_min", 10.0),
                ("F_max", 198.0),
                ("F_lift_off_s", 0.15),
                ("m_min", f64::NAN),
            ],
        ]);
        let found = deviations(&lost, &reference, 5.0).unwrap();
        assert_eq!(
            (found[0].figure.as_str(), found[0].deviation),
            ("m_min", f64::INFINITY)
        );
    }

    #[test]
    fn cases_that_do_not_match_are_refused() {
        let one = sweep(&[&[("F_max", 1.0)]]);
        let two = sweep(&[&[("F_max", 1.0)], &[("F_max", 2.0)]]);
        assert!(deviations(&one, &two, 5.0)
            .unwrap_err()
            .contains("1 cases against 2"));
        let mut failed = one.clone();
        failed.rows[0].status = "error".into();
        assert!(deviations(&failed, &one, 5.0)
            .unwrap_err()
            .contains("one failed"));
        let mut other = one.clone();
        other.rows[0].values = vec![7.0];
        assert!(deviations(&other, &one, 5.0).is_err());
    }
}

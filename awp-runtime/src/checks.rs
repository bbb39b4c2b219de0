//! Checks of parameter values that generated `validate` functions call,
//! and the form of a count in the messages that refuse a limit.

use nalgebra::{Matrix3, SymmetricEigen};

/// Relative rounding allowed in an inertia tensor's symmetry and in the
/// triangle inequality of its principal moments (a flat plate meets it
/// with equality).
const INERTIA_ROUNDING: f64 = 1e-12;

/// One parameter with a value that cannot be right.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParameterIssue {
    /// Dotted name of the parameter, e.g. `sm.inertia`.
    pub parameter: String,
    /// What is wrong with it.
    pub problem: String,
}

/// All the refused parameters of one parameter set.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", render(.0))]
pub struct InvalidParameters(pub Vec<ParameterIssue>);

fn render(issues: &[ParameterIssue]) -> String {
    let lines: Vec<String> = issues
        .iter()
        .map(|i| format!("parameter `{}`: {}", i.parameter, i.problem))
        .collect();
    lines.join("\n")
}

/// Collects issues, for generated `validate` functions.
#[derive(Default, Debug)]
pub struct Issues(Vec<ParameterIssue>);

impl Issues {
    /// No issue yet.
    pub fn new() -> Issues {
        Issues::default()
    }

    /// Whether no issue was recorded.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Records an issue.
    pub fn push(&mut self, parameter: &str, problem: String) {
        self.0.push(ParameterIssue {
            parameter: parameter.to_string(),
            problem,
        });
    }

    /// A number must be finite.
    pub fn finite(&mut self, parameter: &str, v: f64) {
        if !v.is_finite() {
            self.push(parameter, format!("must be a finite number, got {v}"));
        }
    }

    /// `v > bound`.
    pub fn greater(&mut self, parameter: &str, v: f64, bound: f64) {
        if v.is_finite() && v <= bound {
            self.push(parameter, format!("must be > {bound}, got {v}"));
        }
    }

    /// `v ≥ bound`.
    pub fn at_least(&mut self, parameter: &str, v: f64, bound: f64) {
        if v.is_finite() && v < bound {
            self.push(parameter, format!("must be >= {bound}, got {v}"));
        }
    }

    /// A body's inertia tensor about its CoG: symmetric, positive definite,
    /// and physically realisable (each principal moment at most the sum of
    /// the other two).
    pub fn inertia(&mut self, parameter: &str, i: &[[f64; 3]; 3]) {
        if i.iter().flatten().any(|v| !v.is_finite()) {
            self.push(parameter, "every entry must be a finite number".into());
            return;
        }
        let m = Matrix3::from_fn(|r, c| i[r][c]);
        let scale = m.abs().max();
        if (m - m.transpose()).abs().max() > INERTIA_ROUNDING * scale {
            self.push(
                parameter,
                format!("an inertia tensor must be symmetric, got {i:?}"),
            );
            return;
        }
        let eig = SymmetricEigen::new(m).eigenvalues;
        let mut l = [eig[0], eig[1], eig[2]];
        l.sort_by(f64::total_cmp);
        if l[0] <= 0.0 {
            self.push(
                parameter,
                format!(
                    "an inertia tensor must be positive definite; its principal moments are {:.6e}, {:.6e}, {:.6e}",
                    l[0], l[1], l[2]
                ),
            );
        } else if l[2] > (l[0] + l[1]) * (1.0 + INERTIA_ROUNDING) {
            self.push(
                parameter,
                format!(
                    "no rigid body has these principal moments ({:.6e}, {:.6e}, {:.6e}): the largest exceeds the sum of the other two",
                    l[0], l[1], l[2]
                ),
            );
        }
    }

    /// Ends the checks.
    pub fn finish(self) -> Result<(), InvalidParameters> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(InvalidParameters(self.0))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_checks() {
        let mut i = Issues::new();
        i.inertia(
            "a",
            &[
                [6000.0, -800.0, 0.0],
                [-800.0, 14000.0, 0.0],
                [0.0, 0.0, 12000.0],
            ],
        );
        assert!(i.0.is_empty());
        i.inertia("b", &[[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]);
        i.inertia("c", &[[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        i.inertia("d", &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 5.0]]);
        let e = i.finish().unwrap_err();
        let names: Vec<&str> = e.0.iter().map(|x| x.parameter.as_str()).collect();
        assert_eq!(names, ["b", "c", "d"]);
        assert!(e.0[0].problem.contains("positive definite"));
        assert!(e.0[1].problem.contains("symmetric"));
        assert!(e.0[2].problem.contains("largest exceeds"));
    }

    #[test]
    fn bounds() {
        let mut i = Issues::new();
        i.greater("m", 0.0, 0.0);
        i.greater("ok", 1.0, 0.0);
        i.at_least("c", -1.0, 0.0);
        i.finite("f", f64::NAN);
        let e = i.finish().unwrap_err();
        assert_eq!(e.0.len(), 3);
        assert_eq!(
            e.to_string().lines().next().unwrap(),
            "parameter `m`: must be > 0, got 0"
        );
    }
}

/// Counts from here up are written with an exponent in messages.
const EXACT_COUNT_BELOW: f64 = 1e15;

/// A count for a message that refuses a limit: every digit below 1e15
/// (`100000001`, so that it never reads as equal to the limit), four
/// significant digits with an exponent above, and "more than 1e308"
/// when it overflowed.
pub fn count_text(x: f64) -> String {
    if !x.is_finite() {
        "more than 1e308".to_string()
    } else if x < EXACT_COUNT_BELOW {
        format!("{x:.0}")
    } else {
        format!("{x:.3e}")
    }
}

#[cfg(test)]
mod count_tests {
    #[test]
    fn counts_are_exact_where_they_can_be() {
        use super::count_text;
        assert_eq!(count_text(100_000_001.0), "100000001");
        assert_eq!(count_text(1.8446744073709552e19), "1.845e19");
        assert_eq!(count_text(f64::INFINITY), "more than 1e308");
    }
}

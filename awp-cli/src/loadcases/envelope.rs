//! The envelope of load cases: every force and moment channel's largest
//! and least value over the cases with the case and time that govern it,
//! and the cases' figures, as CSV.

use indexmap::IndexMap;
use serde::Serialize;

use super::case::CaseResult;

/// One channel's envelope over the cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Bound {
    pub value: f64,
    /// The governing case and the time (s) in it.
    pub case: String,
    pub t: f64,
}

/// A channel's largest and least values over all cases.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EnvelopeEntry {
    pub max: Bound,
    pub min: Bound,
}

/// Every force and moment channel's envelope, in the first case's order.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(transparent)]
pub struct Envelope {
    pub channels: IndexMap<String, EnvelopeEntry>,
}

/// The envelope of the successful cases (`None` if none succeeded).
pub fn envelope(cases: &[CaseResult]) -> Option<Envelope> {
    let mut channels: IndexMap<String, EnvelopeEntry> = IndexMap::new();
    for case in cases.iter().filter(|c| c.status == "ok") {
        for (name, e) in &case.extremes {
            let bound = |value: f64, t: f64| Bound {
                value,
                case: case.name.clone(),
                t,
            };
            let entry = channels
                .entry(name.clone())
                .or_insert_with(|| EnvelopeEntry {
                    max: bound(e.max, e.t_max),
                    min: bound(e.min, e.t_min),
                });
            if e.max > entry.max.value {
                entry.max = bound(e.max, e.t_max);
            }
            if e.min < entry.min.value {
                entry.min = bound(e.min, e.t_min);
            }
        }
    }
    (!channels.is_empty()).then_some(Envelope { channels })
}

impl Envelope {
    /// `envelope.csv`: per channel its max, governing case and time, and
    /// its min, governing case and time.
    pub fn to_csv(&self) -> String {
        use awp_runtime::results::csv_number;
        let mut s = String::from("channel,max,max_case,max_t,min,min_case,min_t\n");
        for (name, e) in &self.channels {
            let cells = [
                crate::compare::csv_field(name),
                csv_number(e.max.value),
                crate::compare::csv_field(&e.max.case),
                csv_number(e.max.t),
                csv_number(e.min.value),
                crate::compare::csv_field(&e.min.case),
                csv_number(e.min.t),
            ];
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }
}

/// `cases.csv`: per case its status, its figures (every figure of any
/// case, in the order first met; empty where a case has none or failed)
/// and its run's warnings.
pub fn cases_csv(cases: &[CaseResult]) -> String {
    use awp_runtime::results::csv_number;
    let mut names: IndexMap<&str, ()> = IndexMap::new();
    for c in cases {
        names.extend(c.figures.keys().map(|k| (k.as_str(), ())));
    }
    let mut header = vec!["case", "status"];
    header.extend(names.keys());
    header.push("warnings");
    let mut s = header.join(",");
    s.push('\n');
    for c in cases {
        let mut cells = vec![
            crate::compare::csv_field(&c.name),
            crate::compare::csv_field(&c.status),
        ];
        cells.extend(names.keys().map(|n| {
            c.figures
                .get(*n)
                .map(|v| csv_number(*v))
                .unwrap_or_default()
        }));
        cells.push(crate::compare::csv_field(&c.warnings.join("; ")));
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use awp_runtime::results::ChannelSummary;
    use indexmap::IndexMap;

    fn case(name: &str, status: &str, f_max: (f64, f64), f_min: (f64, f64)) -> CaseResult {
        let mut extremes = IndexMap::new();
        extremes.insert(
            "F_fl".to_string(),
            ChannelSummary {
                max: f_max.0,
                t_max: f_max.1,
                min: f_min.0,
                t_min: f_min.1,
            },
        );
        CaseResult {
            name: name.into(),
            status: status.into(),
            figures: IndexMap::new(),
            extremes,
            pins: vec!["F_fl".into()],
            warnings: Vec::new(),
        }
    }

    #[test]
    fn the_envelope_names_the_governing_cases_and_skips_failed_ones() {
        let cases = [
            case("a", "ok", (10.0, 1.0), (-1.0, 2.0)),
            case("b", "ok", (12.0, 1.5), (0.0, 0.5)),
            case("c", "failed", (99.0, 0.0), (-99.0, 0.0)),
            case("d", "ok", (11.0, 3.0), (-2.0, 4.0)),
        ];
        let e = envelope(&cases).unwrap();
        let f = &e.channels["F_fl"];
        assert_eq!(
            (f.max.value, f.max.case.as_str(), f.max.t),
            (12.0, "b", 1.5)
        );
        assert_eq!(
            (f.min.value, f.min.case.as_str(), f.min.t),
            (-2.0, "d", 4.0)
        );
        assert!(
            e.to_csv().contains("\nF_fl,12,b,1.5,-2,d,4\n"),
            "{}",
            e.to_csv()
        );
        assert_eq!(envelope(&cases[2..3]), None);
    }
}

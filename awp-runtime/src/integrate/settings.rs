//! An integrator's settings ([`Integrator`]): the defaults, what is
//! refused and what is warned of, and how a scenario writes them.
//!
//! They are read as one plain map of every key any method takes, so that
//! a value of the wrong type is named by its own path
//! (`integrator.atol_rate`). A key the method does not take is refused at
//! the key (named by its path, the method's keys listed) once the method
//! has been read; keys written before the method are checked against it
//! when the object is whole. (Read directly as an internally tagged enum,
//! the settings are buffered before the method is known, and a wrong
//! value is named only as `integrator`.)

use std::fmt;

use serde::de::{self, DeserializeSeed, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

use crate::state::Tolerances;

/// Which integrator, with its settings.
#[derive(Copy, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case")]
#[serde(try_from = "Written")]
pub enum Integrator {
    /// Adaptive explicit Dormand–Prince 5(4).
    DormandPrince {
        rtol: f64,
        /// Absolute tolerance of the coordinates (m or rad).
        atol: f64,
        /// Absolute tolerance of the rates (m/s or rad/s); absent,
        /// [`RATE_ATOL_PER_ATOL`] × `atol`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        atol_rate: Option<f64>,
    },
    /// Classic RK4 with a fixed step (s).
    Rk4 { step: f64 },
    /// Adaptive implicit SDIRK4 (L-stable), for stiff settings.
    Sdirk4 {
        rtol: f64,
        /// As Dormand–Prince's.
        atol: f64,
        /// As Dormand–Prince's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        atol_rate: Option<f64>,
    },
}

/// The tightest relative tolerance an adaptive method accepts: a few
/// hundred ulps, below which rounding alone exceeds the error estimate.
pub const MIN_RTOL: f64 = 1e-13;

/// The tightest absolute tolerance (m or rad, m/s or rad/s) an adaptive
/// method accepts: a component near zero carries rounding noise of about
/// 1e-16 of the state's size. On the reference curb SDIRK4, whose Newton
/// iteration converges in the same norm, takes 1.6 times as long with
/// `atol_rate` 1e-16 as with 1e-8, 6 times at 1e-18 and 1000 times at
/// 1e-20; Dormand–Prince's step size falls to 0 at 1e-25.
pub const MIN_ATOL: f64 = 1e-16;

/// Above this rtol a run is warned of as loose: on the reference curb,
/// rtol 1e-3 already puts a channel a few tenths of a percent of its
/// range off, rtol 1e-1 several times its range.
pub const LOOSE_RTOL: f64 = 1e-3;

/// Above this atol (m or rad) a run is warned of as loose: on the
/// reference curb at rtol 1e-6, atol 1e-5 puts the front axle's roll rate
/// 3e-3 of its range off (as rtol 1e-3 does), 1e-4 3e-2, 1e-3 half its
/// range.
pub const LOOSE_ATOL: f64 = 1e-5;

/// Above this atol_rate (m/s or rad/s) a run is warned of as loose: on
/// the reference curb at rtol 1e-6 and atol 1e-8, atol_rate 1e-2 puts the
/// front axle's roll rate 7.5e-4 of its range off, 1 1.7e-3.
pub const LOOSE_ATOL_RATE: f64 = 1.0;

/// The default relative tolerance: every channel of the reference curb
/// run within 2.3e-6 of its range of the reference solution (issue 10
/// asks 1e-4), and every output row of every shipped scenario within
/// 4.4e-6 of its range of its own rtol-1e-10 run (the README's table).
/// Tighten it per scenario for more digits, loosen it where speed
/// matters more (the shipped sweep's rtol 1e-4).
pub const DEFAULT_RTOL: f64 = 1e-6;
/// The default absolute tolerance of the coordinates (m or rad):
/// rtol/100.
pub const DEFAULT_ATOL: f64 = 1e-8;
/// The rates' absolute tolerance (m/s or rad/s) per unit of the
/// coordinates' (m or rad) where a scenario gives none (1/s).
pub const RATE_ATOL_PER_ATOL: f64 = 1.0;

impl Default for Integrator {
    fn default() -> Integrator {
        Integrator::DormandPrince {
            rtol: DEFAULT_RTOL,
            atol: DEFAULT_ATOL,
            atol_rate: None,
        }
    }
}

impl Integrator {
    /// Why these settings cannot work, if they cannot.
    pub fn check(&self) -> Result<(), String> {
        let Some(tol) = self.tolerances() else {
            return match *self {
                Integrator::Rk4 { step } if !(step > 0.0 && step.is_finite()) => {
                    Err(format!("`step` must be > 0, got {}", as_read(step)))
                }
                _ => Ok(()),
            };
        };
        let rtol = tol.rtol;
        if !(rtol > 0.0 && rtol < 1.0) {
            return Err(format!(
                "`rtol` must be between 0 and 1, got {}",
                as_read(rtol)
            ));
        }
        if rtol < MIN_RTOL {
            return Err(format!(
                "`rtol` {rtol:e} is below {MIN_RTOL:e}: no step can meet it in double precision (the step size would fall to 0)"
            ));
        }
        check_absolute("atol", tol.atol, "m or rad")?;
        // Left out, it is atol's (checked just above).
        check_absolute("atol_rate", tol.atol_rate, "m/s or rad/s")
    }

    /// Warnings for settings that are allowed but loose enough to give
    /// numbers far from converged: an adaptive method's rtol above
    /// [`LOOSE_RTOL`], atol above [`LOOSE_ATOL`], a given atol_rate above
    /// [`LOOSE_ATOL_RATE`] (one left out follows atol, whose warning says
    /// it).
    pub fn looseness(&self) -> Vec<String> {
        let Some(tol) = self.tolerances() else {
            return Vec::new();
        };
        let hint = "a run at half the tolerance shows how far";
        let mut warnings = Vec::new();
        if tol.rtol > LOOSE_RTOL {
            warnings.push(format!(
                "`rtol` {} is loose (above {LOOSE_RTOL:e}): the results may be far from converged; the default is {DEFAULT_RTOL:e}, and {hint}",
                tol.rtol
            ));
        }
        // Left out, atol_rate follows atol: the warning of atol says it.
        let given_rate = match *self {
            Integrator::DormandPrince { atol_rate, .. } | Integrator::Sdirk4 { atol_rate, .. } => {
                atol_rate
            }
            Integrator::Rk4 { .. } => None,
        };
        let default_rate = RATE_ATOL_PER_ATOL * DEFAULT_ATOL;
        for (name, value, limit, unit, default) in [
            ("atol", Some(tol.atol), LOOSE_ATOL, "m or rad", DEFAULT_ATOL),
            (
                "atol_rate",
                given_rate,
                LOOSE_ATOL_RATE,
                "m/s or rad/s",
                default_rate,
            ),
        ] {
            if let Some(value) = value.filter(|&v| v > limit) {
                warnings.push(format!(
                    "`{name}` {value:e} {unit} is loose (above {limit:e}): the results may be far from converged; the default is {default:e}, and {hint}"
                ));
            }
        }
        warnings
    }
}

impl Integrator {
    /// An adaptive method's tolerances, the rates' filled in where the
    /// settings leave it out; `None` for a fixed step.
    pub fn tolerances(&self) -> Option<Tolerances> {
        match *self {
            Integrator::DormandPrince {
                rtol,
                atol,
                atol_rate,
            }
            | Integrator::Sdirk4 {
                rtol,
                atol,
                atol_rate,
            } => Some(tolerances(rtol, atol, atol_rate)),
            Integrator::Rk4 { .. } => None,
        }
    }

    /// These settings with the rates' tolerance written out where they
    /// leave it to its default: what a run's record states.
    pub fn resolved(&self) -> Integrator {
        let mut out = *self;
        if let (
            Integrator::DormandPrince { atol_rate, .. } | Integrator::Sdirk4 { atol_rate, .. },
            Some(tol),
        ) = (&mut out, self.tolerances())
        {
            *atol_rate = Some(tol.atol_rate);
        }
        out
    }
}

/// A number as it was read, for an error: with an exponent outside
/// 1e-5 to 1e16 (`1e308`, not 309 digits); and a zero may have been
/// written as a number too small for a double (`1e-400` reads as 0),
/// which the message says, lest "got 0" contradict what the file shows.
fn as_read(value: f64) -> String {
    if value == 0.0 {
        format!("{value} (or a number below {SMALLEST_READ}, which reads as 0)")
    } else if (1e-5..1e16).contains(&value.abs()) {
        value.to_string()
    } else {
        format!("{value:e}")
    }
}

/// Half the smallest positive double (4.94e-324), below which a number
/// written reads as 0 (as text: it is no double itself).
const SMALLEST_READ: &str = "2.47e-324";

/// Why the absolute tolerance `name` = `value` (in `unit`) cannot work, if
/// it cannot.
fn check_absolute(name: &str, value: f64, unit: &str) -> Result<(), String> {
    if !(value > 0.0 && value.is_finite()) {
        return Err(format!("`{name}` must be > 0, got {}", as_read(value)));
    }
    if value < MIN_ATOL {
        return Err(format!(
            "`{name}` {value:e} is below {MIN_ATOL:e} {unit}: below the rounding of a machine's states, steps fail it until their size falls to 0, or the run grinds"
        ));
    }
    Ok(())
}

/// The tolerances of a scenario's settings, the rates' filled in where
/// they leave it out.
pub(super) fn tolerances(rtol: f64, atol: f64, atol_rate: Option<f64>) -> Tolerances {
    Tolerances {
        rtol,
        atol,
        atol_rate: atol_rate.unwrap_or(RATE_ATOL_PER_ATOL * atol),
    }
}

/// The methods by their written names.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
enum Method {
    DormandPrince,
    Rk4,
    Sdirk4,
}

/// Every method's written name (a scenario's `integrator.method`).
pub const METHOD_NAMES: [&str; 3] = ["dormand_prince", "rk4", "sdirk4"];

impl Method {
    /// The written name.
    fn name(self) -> &'static str {
        match self {
            Method::DormandPrince => METHOD_NAMES[0],
            Method::Rk4 => METHOD_NAMES[1],
            Method::Sdirk4 => METHOD_NAMES[2],
        }
    }

    /// The keys the method takes beside `method`.
    fn keys(self) -> &'static [&'static str] {
        match self {
            Method::DormandPrince | Method::Sdirk4 => &["rtol", "atol", "atol_rate"],
            Method::Rk4 => &["step"],
        }
    }
}

/// A method is written as its name, a string (nothing else: serde's
/// derive would take `{"rk4": null}` too).
impl<'de> Deserialize<'de> for Method {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Method, D::Error> {
        let name = String::deserialize(d)?;
        [Method::DormandPrince, Method::Rk4, Method::Sdirk4]
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| de::Error::unknown_variant(&name, &METHOD_NAMES))
    }
}

/// The keys that take a number, in [`Keys::given`]'s order.
const VALUE_KEYS: [&str; 4] = ["rtol", "atol", "atol_rate", "step"];

/// Every key of the written form, while its method is not known yet.
const ALL_KEYS: [&str; 5] = ["method", "rtol", "atol", "atol_rate", "step"];

/// The keys of the written form of [`Integrator`]: the method and every
/// key any method takes.
struct Keys {
    method: Method,
    rtol: Option<f64>,
    atol: Option<f64>,
    atol_rate: Option<f64>,
    step: Option<f64>,
}

/// The written form of [`Integrator`]: an object of [`Keys`] (serde's
/// derive would take an array of their values too).
struct Written(Keys);

impl<'de> Deserialize<'de> for Written {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Written, D::Error> {
        d.deserialize_map(AnObject)
    }
}

/// Reads [`Written`] from an object only.
struct AnObject;

/// A key as read: `method`, or the index of one of [`VALUE_KEYS`].
enum Key {
    Method,
    Value(usize),
}

/// Reads a key, refused at the key itself (so named by its path,
/// `integrator.step`) when it is not one of the method's, once the method
/// has been read (every method's keys are taken before: the method's own
/// are then checked when the object is whole, [`Integrator::try_from`]).
struct KeyOf(Option<Method>);

impl<'de> DeserializeSeed<'de> for KeyOf {
    type Value = Key;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<Key, D::Error> {
        let name = String::deserialize(d)?;
        if name == "method" {
            return Ok(Key::Method);
        }
        match self.0 {
            Some(method) if !method.keys().contains(&name.as_str()) => {
                Err(de::Error::custom(not_the_methods(&name, method)))
            }
            _ => VALUE_KEYS
                .iter()
                .position(|k| *k == name)
                .map(Key::Value)
                .ok_or_else(|| de::Error::unknown_field(&name, &ALL_KEYS)),
        }
    }
}

/// The error of a key `name` that `method` does not take.
fn not_the_methods(name: &str, method: Method) -> String {
    let expected: Vec<String> = method.keys().iter().map(|k| format!("`{k}`")).collect();
    format!(
        "unknown field `{name}` for method `{}`, expected one of {}",
        method.name(),
        expected.join(", ")
    )
}

impl<'de> Visitor<'de> for AnObject {
    type Value = Written;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str(
            r#"an object of settings, e.g. {"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-8}"#,
        )
    }

    /// Each value read as its key says: the method a string, the others
    /// numbers (`null` is not one: absent is the way to leave a key out).
    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Written, A::Error> {
        let mut method = None;
        let mut values = [None; VALUE_KEYS.len()];
        while let Some(key) = map.next_key_seed(KeyOf(method))? {
            match key {
                Key::Method if method.is_some() => {
                    return Err(de::Error::duplicate_field("method"))
                }
                Key::Method => method = Some(map.next_value::<Method>()?),
                Key::Value(k) if values[k].is_some() => {
                    return Err(de::Error::duplicate_field(VALUE_KEYS[k]))
                }
                Key::Value(k) => values[k] = Some(map.next_value::<f64>()?),
            }
        }
        let method = method.ok_or_else(|| {
            de::Error::custom(format!(
                "missing field `method`, one of `{}`",
                METHOD_NAMES.join("`, `")
            ))
        })?;
        let [rtol, atol, atol_rate, step] = values;
        Ok(Written(Keys {
            method,
            rtol,
            atol,
            atol_rate,
            step,
        }))
    }
}

impl Keys {
    /// The keys given, with their values.
    fn given(&self) -> [(&'static str, Option<f64>); 4] {
        let values = [self.rtol, self.atol, self.atol_rate, self.step];
        let mut given = VALUE_KEYS.map(|k| (k, None));
        for (g, v) in given.iter_mut().zip(values) {
            g.1 = v;
        }
        given
    }
}

/// `value` of the key `name`, which the method needs.
fn required(value: Option<f64>, name: &str) -> Result<f64, String> {
    value.ok_or_else(|| format!("missing field `{name}`"))
}

impl TryFrom<Written> for Integrator {
    type Error = String;

    fn try_from(Written(w): Written) -> Result<Integrator, String> {
        // Keys written before the method, which were not checked then.
        let keys = w.method.keys();
        if let Some((name, _)) = w
            .given()
            .into_iter()
            .find(|(name, v)| v.is_some() && !keys.contains(name))
        {
            return Err(not_the_methods(name, w.method));
        }
        Ok(match w.method {
            Method::DormandPrince => Integrator::DormandPrince {
                rtol: required(w.rtol, "rtol")?,
                atol: required(w.atol, "atol")?,
                atol_rate: w.atol_rate,
            },
            Method::Sdirk4 => Integrator::Sdirk4 {
                rtol: required(w.rtol, "rtol")?,
                atol: required(w.atol, "atol")?,
                atol_rate: w.atol_rate,
            },
            Method::Rk4 => Integrator::Rk4 {
                step: required(w.step, "step")?,
            },
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The error of reading `json` as an integrator, with its path.
    fn error(json: &str) -> String {
        let de = &mut serde_json::Deserializer::from_str(json);
        let e = serde_path_to_error::deserialize::<_, Integrator>(de).unwrap_err();
        format!("at `{}`: {}", e.path(), e.inner())
    }

    #[test]
    fn every_mistake_is_named_by_its_key() {
        let cases = [
            (
                r#"{"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-8, "atol_rate": "abc"}"#,
                "at `atol_rate`: invalid type: string \"abc\", expected f64",
            ),
            (
                r#"{"method": "rk4", "step": true}"#,
                "at `step`: invalid type: boolean `true`, expected f64",
            ),
            (
                r#"{"method": "dormand_prince", "rtol": 1e-6}"#,
                "missing field `atol`",
            ),
            (
                r#"{"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-8, "step": 1e-3}"#,
                "at `step`: unknown field `step` for method `dormand_prince`, expected one of `rtol`, `atol`, `atol_rate`",
            ),
            (
                r#"{"method": "rk4", "step": 1e-3, "rtol": 1e-6}"#,
                "at `rtol`: unknown field `rtol` for method `rk4`, expected one of `step`",
            ),
            (r#"{"method": "dopri"}"#, "at `method`: unknown variant `dopri`, expected one of `dormand_prince`, `rk4`, `sdirk4`"),
            (r#"{"method": 4}"#, "at `method`: invalid type: integer `4`, expected a string"),
            (r#"{"method": {"rk4": null}, "step": 1e-3}"#, "at `method`: invalid type: map, expected a string"),
            (r#"["rk4", null, null, null, 1e-3]"#, "invalid type: sequence, expected an object of settings"),
            (r#""rk4""#, "invalid type: string \"rk4\", expected an object of settings"),
            (r#"{"method": "dormand_prince", "rtol": null, "atol": 1e-8}"#, "at `rtol`: invalid type: null, expected f64"),
            (r#"{"method": "rk4", "step": 1e-3, "atol_rate": null}"#, "at `atol_rate`: unknown field `atol_rate` for method `rk4`, expected one of `step`"),
            // Once the method is read, a key it does not take is refused
            // at the key, listing the method's own keys.
            (
                r#"{"method": "sdirk4", "rtol": 1e-6, "atol": 1e-8, "atl": 1e-8}"#,
                "at `atl`: unknown field `atl` for method `sdirk4`, expected one of `rtol`, `atol`, `atol_rate`",
            ),
            // Before the method, every method's keys are taken, and one
            // the method turns out not to take is refused with the object.
            (
                r#"{"step": 1e-3, "method": "dormand_prince", "rtol": 1e-6, "atol": 1e-8}"#,
                "at `.`: unknown field `step` for method `dormand_prince`, expected one of `rtol`, `atol`, `atol_rate`",
            ),
            (
                r#"{"atl": 1e-8, "method": "sdirk4"}"#,
                "at `atl`: unknown field `atl`, expected one of `method`, `rtol`, `atol`, `atol_rate`, `step`",
            ),
            (r#"{"method": "rk4", "step": 1e-3, "step": 2e-3}"#, "duplicate field `step`"),
            (r#"{"method": "rk4", "method": "rk4", "step": 1e-3}"#, "duplicate field `method`"),
            (
                r#"{"rtol": 1e-6, "atol": 1e-8}"#,
                "missing field `method`, one of `dormand_prince`, `rk4`, `sdirk4`",
            ),
        ];
        for (json, expected) in cases {
            let got = error(json);
            assert!(
                got.contains(expected),
                "{json}: got {got}, expected {expected}"
            );
        }
    }

    #[test]
    fn loose_settings_are_warned_of_by_key() {
        let dp = |rtol, atol, atol_rate| Integrator::DormandPrince {
            rtol,
            atol,
            atol_rate,
        };
        let keys = |i: Integrator| -> Vec<String> {
            let warnings = i.looseness();
            warnings
                .iter()
                .map(|w| w.split(' ').next().unwrap().to_string())
                .collect()
        };
        let cases = [
            (dp(1e-6, 1e-8, None), vec![]),
            (dp(1e-6, 1e-5, Some(1.0)), vec![]),
            (dp(2e-3, 1e-8, None), vec!["`rtol`"]),
            (dp(1e-6, 2e-5, None), vec!["`atol`"]),
            // Left out, atol_rate follows atol and is not warned of again.
            (dp(1e-6, 2.0, None), vec!["`atol`"]),
            (dp(1e-6, 1e-8, Some(2.0)), vec!["`atol_rate`"]),
            (
                dp(0.5, 1e-3, Some(5.0)),
                vec!["`rtol`", "`atol`", "`atol_rate`"],
            ),
            (Integrator::Rk4 { step: 1.0 }, vec![]),
        ];
        for (i, expected) in cases {
            assert_eq!(keys(i), expected, "{i:?}");
        }
    }

    #[test]
    fn a_zero_says_it_may_have_been_written_too_small() {
        for (json, key) in [
            (
                r#"{"method": "dormand_prince", "rtol": 1e-6, "atol": 1e-400}"#,
                "`atol`",
            ),
            (
                r#"{"method": "sdirk4", "rtol": 1e-999, "atol": 1e-8}"#,
                "`rtol`",
            ),
            (r#"{"method": "rk4", "step": 0}"#, "`step`"),
        ] {
            let i: Integrator = serde_json::from_str(json).unwrap();
            let e = i.check().unwrap_err();
            assert!(e.starts_with(key), "{json}: {e}");
            assert!(
                e.contains("got 0 (or a number below 2.47e-324, which reads as 0)"),
                "{json}: {e}"
            );
        }
        let e = Integrator::Rk4 { step: -1.0 }.check().unwrap_err();
        assert_eq!(e, "`step` must be > 0, got -1");
        // Far from 1, with an exponent rather than hundreds of digits.
        let dp = |rtol| Integrator::DormandPrince {
            rtol,
            atol: 1e-8,
            atol_rate: None,
        };
        assert_eq!(
            dp(1e308).check().unwrap_err(),
            "`rtol` must be between 0 and 1, got 1e308"
        );
        assert_eq!(
            dp(-2.5e-7).check().unwrap_err(),
            "`rtol` must be between 0 and 1, got -2.5e-7"
        );
    }

    #[test]
    fn the_written_form_reads_back_what_is_written() {
        for integrator in [
            Integrator::default(),
            Integrator::DormandPrince {
                rtol: 1e-4,
                atol: 1e-6,
                atol_rate: Some(3e-5),
            },
            Integrator::Rk4 { step: 1e-3 },
            Integrator::Sdirk4 {
                rtol: 1e-5,
                atol: 1e-7,
                atol_rate: None,
            },
        ] {
            let text = serde_json::to_string(&integrator).unwrap();
            assert_eq!(
                serde_json::from_str::<Integrator>(&text).unwrap(),
                integrator,
                "{text}"
            );
        }
    }
}

//! Road profiles h(ξ) along the road distance ξ (m), for one side of the
//! machine (SPEC §4), and time histories h(t) for one wheel.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::columns::MAX_ROAD_SAMPLES;
use super::spline::{CubicSpline, Hermite};

pub mod read;

/// ISO 8608 road classes, A (very good) to H (very poor).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize)]
pub enum IsoClass {
    A,
    B,
    C,
    D,
    E,
    F,
    G,
    H,
}

/// ISO 8608's reference spatial frequency n₀ (cycle/m).
const ISO8608_N0: f64 = 0.1;
/// The displacement PSD of class A at n₀, geometric mean (m³).
const ISO8608_PSD_A: f64 = 16e-6;
/// The PSD's factor from one class to the next.
const ISO8608_CLASS_STEP: f64 = 4.0;
/// A generated ISO 8608 road fades in over this length (m) from its start,
/// so that it starts level at 0; a road must be longer.
const ISO8608_FADE_IN: f64 = 1.0;
/// The sample spacing must be below this fraction of the road's length.
const ISO8608_MAX_DX_FRACTION: f64 = 0.1;

impl IsoClass {
    /// Geometric mean of the class' displacement PSD at n₀ = 0.1 cycle/m
    /// (m³): 16·10⁻⁶ for A, ×4 per class.
    pub fn psd_at_n0(self) -> f64 {
        ISO8608_PSD_A * ISO8608_CLASS_STEP.powi(self as i32)
    }
}

/// SPEC §4: cosine ramp up over `L`, plateau `W` at height `H`, cosine
/// ramp down over `L`, starting at `xi_0` (all m).
#[allow(non_snake_case)]
#[derive(Copy, Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Curb {
    pub H: f64,
    pub L: f64,
    pub W: f64,
    pub xi_0: f64,
}

/// Half-sine bump of height `H` and length `L` from `xi_0` (m).
#[allow(non_snake_case)]
#[derive(Copy, Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bump {
    pub H: f64,
    pub L: f64,
    pub xi_0: f64,
}

/// Half-sine pothole of depth `D` (> 0 is down) and length `L` from
/// `xi_0` (m).
#[allow(non_snake_case)]
#[derive(Copy, Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pothole {
    pub D: f64,
    pub L: f64,
    pub xi_0: f64,
}

/// A step of height `H` (negative: down) at `xi_0` (m).
#[allow(non_snake_case)]
#[derive(Copy, Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Step {
    pub H: f64,
    pub xi_0: f64,
}

/// A linear ramp rising by `H` over `L` from `xi_0`, then level (m).
#[allow(non_snake_case)]
#[derive(Copy, Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ramp {
    pub H: f64,
    pub L: f64,
    pub xi_0: f64,
}

/// A measured profile: CSV with columns distance (m), height (m),
/// interpolated by a natural cubic spline. Path relative to the scenario
/// file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Measured {
    pub file: PathBuf,
}

/// A random road of an ISO 8608 class over `length` m from `xi_0`,
/// reproducible from `seed`; faded in over its first metre.
#[derive(Copy, Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Iso8608 {
    pub class: IsoClass,
    #[serde(deserialize_with = "whole_number")]
    pub seed: u64,
    pub length: f64,
    #[serde(default)]
    pub xi_0: f64,
    /// Sample spacing (m); default 0.05.
    #[serde(default)]
    pub dx: Option<f64>,
}

/// The classes by their letters.
const ISO_CLASSES: [(&str, IsoClass); 8] = [
    ("A", IsoClass::A),
    ("B", IsoClass::B),
    ("C", IsoClass::C),
    ("D", IsoClass::D),
    ("E", IsoClass::E),
    ("F", IsoClass::F),
    ("G", IsoClass::G),
    ("H", IsoClass::H),
];

impl<'de> Deserialize<'de> for IsoClass {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Letter;
        impl serde::de::Visitor<'_> for Letter {
            type Value = IsoClass;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a road class, one of the letters A to H")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<IsoClass, E> {
                ISO_CLASSES
                    .iter()
                    .find(|(l, _)| *l == v)
                    .map(|(_, c)| *c)
                    .ok_or_else(|| E::invalid_value(serde::de::Unexpected::Str(v), &self))
            }
        }
        d.deserialize_str(Letter)
    }
}

/// A non-negative whole number, also when written as a float (`3.0`).
fn whole_number<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    struct Whole;
    impl serde::de::Visitor<'_> for Whole {
        type Value = u64;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a whole number from 0 to 2^64 - 1")
        }
        fn visit_u64<E>(self, v: u64) -> Result<u64, E> {
            Ok(v)
        }
        fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<u64, E> {
            u64::try_from(v).map_err(|_| E::invalid_value(serde::de::Unexpected::Signed(v), &self))
        }
        fn visit_f64<E: serde::de::Error>(self, v: f64) -> Result<u64, E> {
            // Below 2^64 and whole: exactly representable as u64.
            if (0.0..18_446_744_073_709_551_616.0).contains(&v) && v.fract() == 0.0 {
                Ok(v as u64)
            } else {
                Err(E::invalid_value(serde::de::Unexpected::Float(v), &self))
            }
        }
    }
    d.deserialize_any(Whole)
}

/// Default sample spacing of an ISO 8608 road (m).
const ISO8608_DX: f64 = 0.05;

/// A closed-form profile.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum AnalyticProfile {
    /// h = 0.
    Flat,
    Curb(Curb),
    Bump(Bump),
    Pothole(Pothole),
    Step(Step),
    Ramp(Ramp),
}

/// A road profile as written in a scenario file (`"type": "curb", …`),
/// read by its `type` tag ([`read::PROFILE_TYPES`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ProfileSpec {
    Analytic(AnalyticProfile),
    Measured(Measured),
    Iso8608(Iso8608),
}

impl Default for ProfileSpec {
    fn default() -> ProfileSpec {
        ProfileSpec::Analytic(AnalyticProfile::Flat)
    }
}

/// A profile ready for evaluation.
#[derive(Clone, Debug, PartialEq)]
pub enum Profile {
    /// Closed-form profiles.
    Analytic(AnalyticProfile),
    /// Measured or generated: a spline through samples.
    Sampled(CubicSpline),
}

impl Profile {
    /// The road distances (m) a sampled profile covers (it holds its end
    /// heights outside them); none for a closed form, defined everywhere.
    pub fn domain(&self) -> Option<(f64, f64)> {
        match self {
            Profile::Analytic(_) => None,
            Profile::Sampled(s) => Some(s.domain()),
        }
    }
}

fn check(cond: bool, what: &str, msg: &str) -> Result<(), String> {
    if cond {
        Ok(())
    } else {
        Err(format!("`{what}` {msg}"))
    }
}

fn finite(v: f64, name: &str) -> Result<(), String> {
    check(v.is_finite(), name, "must be a finite number")
}

fn positive_length(l: f64, msg: &str) -> Result<(), String> {
    check(l > 0.0 && l.is_finite(), "L", msg)
}

/// A height (named `name`) over a length `L` from `xi_0`.
fn height_over_length(h: f64, name: &str, l: f64, xi_0: f64) -> Result<(), String> {
    finite(h, name)?;
    finite(xi_0, "xi_0")?;
    positive_length(l, "must be > 0")
}

impl AnalyticProfile {
    /// Why these values make no road, if they do not.
    pub fn check(&self) -> Result<(), String> {
        match *self {
            AnalyticProfile::Flat => Ok(()),
            AnalyticProfile::Curb(Curb { H, L, W, xi_0 }) => {
                finite(H, "H")?;
                finite(xi_0, "xi_0")?;
                positive_length(L, "(ramp length) must be > 0")?;
                check(
                    W >= 0.0 && W.is_finite(),
                    "W",
                    "(plateau length) must be >= 0",
                )
            }
            AnalyticProfile::Bump(Bump { H, L, xi_0 })
            | AnalyticProfile::Ramp(Ramp { H, L, xi_0 }) => height_over_length(H, "H", L, xi_0),
            AnalyticProfile::Pothole(Pothole { D, L, xi_0 }) => height_over_length(D, "D", L, xi_0),
            AnalyticProfile::Step(Step { H, xi_0 }) => {
                finite(H, "H")?;
                finite(xi_0, "xi_0")
            }
        }
    }
}

impl ProfileSpec {
    /// Checks the values, loads files (relative to `base`) and generates
    /// random roads.
    pub fn load(&self, base: &Path) -> Result<Profile, String> {
        match self {
            ProfileSpec::Analytic(a) => {
                a.check()?;
                Ok(Profile::Analytic(*a))
            }
            ProfileSpec::Measured(Measured { file }) => {
                let path = base.join(file);
                let (x, y, _) = super::columns::csv_columns(&path, 2, 2)?;
                let s = CubicSpline::new(x, y).map_err(|e| format!("{}: {e}", path.display()))?;
                Ok(Profile::Sampled(s))
            }
            ProfileSpec::Iso8608(spec) => {
                let Iso8608 { length, xi_0, .. } = *spec;
                check(
                    length > ISO8608_FADE_IN && length.is_finite(),
                    "length",
                    "must be > 1 m",
                )?;
                finite(xi_0, "xi_0")?;
                let dx = spec.dx.unwrap_or(ISO8608_DX);
                check(
                    dx > 0.0 && dx < length * ISO8608_MAX_DX_FRACTION,
                    "dx",
                    "must be > 0 and well below the length",
                )?;
                Ok(Profile::Sampled(iso8608(spec, dx)?))
            }
        }
    }
}

/// The samples of an ISO 8608 road of `length` (m) at spacing `dx` (m),
/// refused (with the count) beyond [`MAX_ROAD_SAMPLES`].
fn iso8608_samples(length: f64, dx: f64) -> Result<usize, String> {
    let samples = (length / dx).round();
    if samples > MAX_ROAD_SAMPLES {
        return Err(format!(
            "at `length` / `dx`: {length:e} m at {dx:e} m asks for {} samples, more than the {MAX_ROAD_SAMPLES:.0e} a road may have; use a larger `dx` or a shorter road",
            crate::checks::count_text(samples)
        ));
    }
    Ok(samples as usize)
}

/// The waves of an ISO 8608 road of `samples` spacings of `dx` (m): for
/// k = 1 … samples/2 (up to the Nyquist frequency of `dx`), the spatial
/// frequency n_k = k/(samples·dx) (cycle/m), the amplitude √(2·G(n_k)·Δn)
/// (m) of the class' PSD G(n) = G(n₀)·(n/n₀)⁻², and a random phase (rad)
/// from `seed`.
pub(super) fn iso8608_waves(
    class: IsoClass,
    seed: u64,
    samples: usize,
    dx: f64,
) -> Vec<(f64, f64, f64)> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let dn = 1.0 / (samples as f64 * dx);
    let g0 = class.psd_at_n0();
    (1..=samples / 2)
        .map(|k| {
            let n = k as f64 * dn;
            let g = g0 * (n / ISO8608_N0).powi(-2);
            (n, (2.0 * g * dn).sqrt(), rng.gen_range(0.0..2.0 * PI))
        })
        .collect()
}

/// The sum of the waves Σ a·cos(2π·n·s + φ) at s = i·dx for i = 0 …
/// samples, by one inverse FFT: the frequencies are the harmonics of the
/// road's length samples·dx, so the sum is periodic over the samples
/// (O(N log N), where the direct sum is O(N²)).
pub(super) fn sum_of_waves(waves: &[(f64, f64, f64)], samples: usize) -> Vec<f64> {
    use rustfft::num_complex::Complex;
    let mut spectrum = vec![Complex::new(0.0, 0.0); samples];
    for (k, &(_, a, phase)) in waves.iter().enumerate() {
        spectrum[k + 1] = Complex::from_polar(a, phase);
    }
    rustfft::FftPlanner::new()
        .plan_fft_inverse(samples)
        .process(&mut spectrum);
    let mut h: Vec<f64> = spectrum.iter().map(|c| c.re).collect();
    h.push(h[0]);
    h
}

/// Samples of an ISO 8608 road (see [`iso8608_waves`]), faded in over its
/// first metre so that it starts level at 0, as a spline from `xi_0`.
fn iso8608(spec: &Iso8608, dx: f64) -> Result<CubicSpline, String> {
    let Iso8608 {
        class,
        seed,
        length,
        xi_0,
        ..
    } = *spec;
    let samples = iso8608_samples(length, dx)?;
    let waves = iso8608_waves(class, seed, samples, dx);
    let heights = sum_of_waves(&waves, samples);
    let mut x = Vec::with_capacity(samples + 1);
    let mut y = Vec::with_capacity(samples + 1);
    for (i, h) in heights.into_iter().enumerate() {
        let s = i as f64 * dx;
        let w = if s < ISO8608_FADE_IN {
            0.5 * (1.0 - (PI * s / ISO8608_FADE_IN).cos())
        } else {
            1.0
        };
        x.push(xi_0 + s);
        y.push(w * h);
    }
    Ok(CubicSpline::new(x, y).expect("increasing samples"))
}

impl Profile {
    /// Height h(ξ) (m) and slope dh/dξ.
    pub fn eval(&self, xi: f64) -> (f64, f64) {
        match self {
            Profile::Sampled(s) => s.eval(xi),
            Profile::Analytic(a) => a.eval(xi),
        }
    }

    /// Road distances where the profile is not smooth (its height, slope
    /// or curvature jumps): the integrator steps exactly onto them.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Profile::Sampled(_) => Vec::new(),
            Profile::Analytic(a) => a.breakpoints(),
        }
    }

    /// Whether the profile is level (one constant height) over the whole
    /// stretch between [`Profile::breakpoints`] that holds `xi` (m). A
    /// sampled profile never is.
    pub fn level_at(&self, xi: f64) -> bool {
        match self {
            Profile::Sampled(_) => false,
            Profile::Analytic(a) => a.level_at(xi),
        }
    }
}

impl AnalyticProfile {
    /// Height h(ξ) (m) and slope dh/dξ.
    pub fn eval(&self, xi: f64) -> (f64, f64) {
        match *self {
            AnalyticProfile::Flat => (0.0, 0.0),
            AnalyticProfile::Curb(Curb { H, L, W, xi_0 }) => {
                let u = xi - xi_0;
                if u < 0.0 || u >= 2.0 * L + W {
                    (0.0, 0.0)
                } else if u < L {
                    let a = PI * u / L;
                    (H * (1.0 - a.cos()) / 2.0, H * PI / (2.0 * L) * a.sin())
                } else if u < L + W {
                    (H, 0.0)
                } else {
                    let a = PI * (u - L - W) / L;
                    (H * (1.0 + a.cos()) / 2.0, -H * PI / (2.0 * L) * a.sin())
                }
            }
            AnalyticProfile::Bump(Bump { H, L, xi_0 }) => half_sine(H, L, xi - xi_0),
            AnalyticProfile::Pothole(Pothole { D, L, xi_0 }) => half_sine(-D, L, xi - xi_0),
            AnalyticProfile::Step(Step { H, xi_0 }) => (if xi >= xi_0 { H } else { 0.0 }, 0.0),
            AnalyticProfile::Ramp(Ramp { H, L, xi_0 }) => {
                let u = xi - xi_0;
                if u < 0.0 {
                    (0.0, 0.0)
                } else if u < L {
                    (H * u / L, H / L)
                } else {
                    (H, 0.0)
                }
            }
        }
    }

    /// Whether the stretch between breakpoints that holds `xi` (m) is
    /// level: before and after a feature, a curb's top, either side of a
    /// step.
    pub fn level_at(&self, xi: f64) -> bool {
        let outside = |xi_0: f64, length: f64| xi < xi_0 || xi >= xi_0 + length;
        match *self {
            AnalyticProfile::Flat | AnalyticProfile::Step(_) => true,
            AnalyticProfile::Curb(Curb { L, W, xi_0, .. }) => {
                outside(xi_0, 2.0 * L + W) || (xi >= xi_0 + L && xi < xi_0 + L + W)
            }
            AnalyticProfile::Bump(Bump { L, xi_0, .. })
            | AnalyticProfile::Pothole(Pothole { L, xi_0, .. })
            | AnalyticProfile::Ramp(Ramp { L, xi_0, .. }) => outside(xi_0, L),
        }
    }

    /// Road distances (m) where the height, slope or curvature jumps.
    pub fn breakpoints(&self) -> Vec<f64> {
        match *self {
            AnalyticProfile::Flat => Vec::new(),
            AnalyticProfile::Curb(Curb { L, W, xi_0, .. }) => {
                vec![xi_0, xi_0 + L, xi_0 + L + W, xi_0 + 2.0 * L + W]
            }
            AnalyticProfile::Bump(Bump { L, xi_0, .. })
            | AnalyticProfile::Pothole(Pothole { L, xi_0, .. })
            | AnalyticProfile::Ramp(Ramp { L, xi_0, .. }) => vec![xi_0, xi_0 + L],
            AnalyticProfile::Step(Step { xi_0, .. }) => vec![xi_0],
        }
    }
}

fn half_sine(h: f64, l: f64, u: f64) -> (f64, f64) {
    if (0.0..l).contains(&u) {
        let a = PI * u / l;
        (h * a.sin(), h * PI / l * a.cos())
    } else {
        (0.0, 0.0)
    }
}

/// A measured time history of one wheel's road input.
#[derive(Clone, Debug, PartialEq)]
pub enum TimeHistory {
    /// Height only: its rate is the slope of a natural cubic spline.
    Height(CubicSpline),
    /// Height and rate, as the study's input: cubic Hermite through both.
    HeightAndRate(Hermite),
}

impl TimeHistory {
    /// The first and last time (s) it has; outside them it holds its end
    /// heights.
    pub fn span(&self) -> (f64, f64) {
        match self {
            TimeHistory::Height(s) => s.domain(),
            TimeHistory::HeightAndRate(h) => h.domain(),
        }
    }

    /// Loads a CSV file with columns time (s), height (m) and optionally
    /// rate (m/s).
    pub fn load(path: &Path) -> Result<TimeHistory, String> {
        let (t, h, rate) = super::columns::csv_columns(path, 2, 3)?;
        match rate {
            None => CubicSpline::new(t, h)
                .map(TimeHistory::Height)
                .map_err(|e| format!("{}: {e}", path.display())),
            Some(r) => Hermite::new(t, h, r)
                .map(TimeHistory::HeightAndRate)
                .map_err(|e| format!("{}: {e}", path.display())),
        }
    }

    /// Height (m) and rate (m/s) at time `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            TimeHistory::Height(s) => s.eval(t),
            TimeHistory::HeightAndRate(h) => h.eval(t),
        }
    }
}

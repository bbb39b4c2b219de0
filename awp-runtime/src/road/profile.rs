//! Road profiles h(ξ) along the road distance ξ (m), for one side of the
//! machine (SPEC §4), and time histories h(t) for one wheel.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::spline::{CubicSpline, Hermite};

/// ISO 8608 road classes, A (very good) to H (very poor).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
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

impl IsoClass {
    /// Geometric mean of the class' displacement PSD at n₀ = 0.1 cycle/m
    /// (m³): 16·10⁻⁶ for A, ×4 per class.
    pub fn psd_at_n0(self) -> f64 {
        16e-6 * 4f64.powi(self as i32)
    }
}

/// A road profile as written in a scenario file (`"type": "curb", …`).
///
/// All lengths in m; `xi_0` is where the obstacle starts along the road.
#[allow(non_snake_case)]
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProfileSpec {
    /// h = 0.
    Flat,
    /// SPEC §4: cosine ramp up over `L`, plateau `W` at height `H`, cosine
    /// ramp down over `L`.
    Curb { H: f64, L: f64, W: f64, xi_0: f64 },
    /// Half-sine bump of height `H` and length `L`.
    Bump { H: f64, L: f64, xi_0: f64 },
    /// Half-sine pothole of depth `D` (> 0 is down) and length `L`.
    Pothole { D: f64, L: f64, xi_0: f64 },
    /// A step of height `H` (negative: down).
    Step { H: f64, xi_0: f64 },
    /// A linear ramp rising by `H` over `L`, then level.
    Ramp { H: f64, L: f64, xi_0: f64 },
    /// A measured profile: CSV with columns distance (m), height (m),
    /// interpolated by a natural cubic spline. Path relative to the
    /// scenario file.
    Measured { file: PathBuf },
    /// A random road of an ISO 8608 class over `length` m from `xi_0`,
    /// reproducible from `seed`; faded in over its first metre.
    Iso8608 {
        class: IsoClass,
        seed: u64,
        length: f64,
        #[serde(default)]
        xi_0: f64,
        /// Sample spacing (m); default 0.05.
        #[serde(default)]
        dx: Option<f64>,
    },
}

/// A profile ready for evaluation.
#[derive(Clone, Debug, PartialEq)]
pub enum Profile {
    /// Closed-form profiles.
    Analytic(ProfileSpec),
    /// Measured or generated: a spline through samples.
    Sampled(CubicSpline),
}

fn check(cond: bool, what: &str, msg: &str) -> Result<(), String> {
    if cond {
        Ok(())
    } else {
        Err(format!("`{what}` {msg}"))
    }
}

impl ProfileSpec {
    /// Loads files (relative to `base`) and generates random roads.
    pub fn load(&self, base: &Path) -> Result<Profile, String> {
        let finite = |v: f64, name: &str| check(v.is_finite(), name, "must be a finite number");
        match *self {
            ProfileSpec::Flat => {}
            ProfileSpec::Curb { H, L, W, xi_0 } => {
                finite(H, "H")?;
                finite(xi_0, "xi_0")?;
                check(L > 0.0 && L.is_finite(), "L", "(ramp length) must be > 0")?;
                check(
                    W >= 0.0 && W.is_finite(),
                    "W",
                    "(plateau length) must be >= 0",
                )?;
            }
            ProfileSpec::Bump { H, L, xi_0 } | ProfileSpec::Ramp { H, L, xi_0 } => {
                finite(H, "H")?;
                finite(xi_0, "xi_0")?;
                check(L > 0.0 && L.is_finite(), "L", "must be > 0")?;
            }
            ProfileSpec::Pothole { D, L, xi_0 } => {
                finite(D, "D")?;
                finite(xi_0, "xi_0")?;
                check(L > 0.0 && L.is_finite(), "L", "must be > 0")?;
            }
            ProfileSpec::Step { H, xi_0 } => {
                finite(H, "H")?;
                finite(xi_0, "xi_0")?;
            }
            ProfileSpec::Measured { ref file } => {
                let path = base.join(file);
                let (x, y, _) = super::csv_columns(&path, 2, 2)?;
                let s = CubicSpline::new(x, y).map_err(|e| format!("{}: {e}", path.display()))?;
                return Ok(Profile::Sampled(s));
            }
            ProfileSpec::Iso8608 {
                class,
                seed,
                length,
                xi_0,
                dx,
            } => {
                check(
                    length > 1.0 && length.is_finite(),
                    "length",
                    "must be > 1 m",
                )?;
                finite(xi_0, "xi_0")?;
                let dx = dx.unwrap_or(0.05);
                check(
                    dx > 0.0 && dx < length / 10.0,
                    "dx",
                    "must be > 0 and well below the length",
                )?;
                return Ok(Profile::Sampled(iso8608(class, seed, length, xi_0, dx)));
            }
        }
        Ok(Profile::Analytic(self.clone()))
    }
}

/// Samples of an ISO 8608 road: a sum of cosines with the class' PSD
/// G(n) = G(n₀)·(n/n₀)⁻² at spatial frequencies k/length up to the
/// Nyquist frequency of `dx`, random phases from `seed`.
fn iso8608(class: IsoClass, seed: u64, length: f64, xi_0: f64, dx: f64) -> CubicSpline {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let dn = 1.0 / length;
    let n_max = 0.5 / dx;
    let g0 = class.psd_at_n0();
    let mut waves = Vec::new();
    let mut k = 1;
    while k as f64 * dn <= n_max {
        let n = k as f64 * dn;
        let g = g0 * (n / 0.1).powi(-2);
        let amplitude = (2.0 * g * dn).sqrt();
        waves.push((n, amplitude, rng.gen_range(0.0..2.0 * PI)));
        k += 1;
    }
    let samples = (length / dx).round() as usize;
    let mut x = Vec::with_capacity(samples + 1);
    let mut y = Vec::with_capacity(samples + 1);
    for i in 0..=samples {
        let s = i as f64 * dx;
        let h: f64 = waves
            .iter()
            .map(|&(n, a, phase)| a * (2.0 * PI * n * s + phase).cos())
            .sum();
        // Fade in over the first metre so the road starts level at 0.
        let w = if s < 1.0 {
            0.5 * (1.0 - (PI * s).cos())
        } else {
            1.0
        };
        x.push(xi_0 + s);
        y.push(w * h);
    }
    CubicSpline::new(x, y).expect("increasing samples")
}

impl Profile {
    /// Height h(ξ) (m) and slope dh/dξ.
    pub fn eval(&self, xi: f64) -> (f64, f64) {
        match self {
            Profile::Sampled(s) => s.eval(xi),
            Profile::Analytic(spec) => match *spec {
                ProfileSpec::Flat => (0.0, 0.0),
                ProfileSpec::Curb { H, L, W, xi_0 } => {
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
                ProfileSpec::Bump { H, L, xi_0 } => half_sine(H, L, xi - xi_0),
                ProfileSpec::Pothole { D, L, xi_0 } => half_sine(-D, L, xi - xi_0),
                ProfileSpec::Step { H, xi_0 } => (if xi >= xi_0 { H } else { 0.0 }, 0.0),
                ProfileSpec::Ramp { H, L, xi_0 } => {
                    let u = xi - xi_0;
                    if u < 0.0 {
                        (0.0, 0.0)
                    } else if u < L {
                        (H * u / L, H / L)
                    } else {
                        (H, 0.0)
                    }
                }
                ProfileSpec::Measured { .. } | ProfileSpec::Iso8608 { .. } => {
                    unreachable!("loaded into a spline")
                }
            },
        }
    }

    /// Road distances where the profile is not smooth (its height, slope
    /// or curvature jumps): the integrator steps exactly onto them.
    pub fn breakpoints(&self) -> Vec<f64> {
        match self {
            Profile::Sampled(_) => Vec::new(),
            Profile::Analytic(spec) => match *spec {
                ProfileSpec::Curb { L, W, xi_0, .. } => {
                    vec![xi_0, xi_0 + L, xi_0 + L + W, xi_0 + 2.0 * L + W]
                }
                ProfileSpec::Bump { L, xi_0, .. }
                | ProfileSpec::Pothole { L, xi_0, .. }
                | ProfileSpec::Ramp { L, xi_0, .. } => vec![xi_0, xi_0 + L],
                ProfileSpec::Step { xi_0, .. } => vec![xi_0],
                _ => Vec::new(),
            },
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
    /// Loads a CSV file with columns time (s), height (m) and optionally
    /// rate (m/s).
    pub fn load(path: &Path) -> Result<TimeHistory, String> {
        let (t, h, rate) = super::csv_columns(path, 2, 3)?;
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

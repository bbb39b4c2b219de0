//! Road input: each wheel's road height h_i(t) and rate ḣ_i(t) (SPEC §4).

mod columns;
mod profile;
pub mod spline;

use std::sync::Arc;

pub use columns::{csv_columns, Columns, MAX_ROAD_FILE_BYTES, MAX_ROAD_SAMPLES};
pub use profile::{
    AnalyticProfile, Bump, Curb, Iso8608, IsoClass, Measured, Pothole, Profile, ProfileSpec, Ramp,
    Step, TimeHistory,
};

/// Which side of the machine a wheel is on (left = −z, right = +z).
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    Left,
    Right,
}

/// What drives one wheel.
#[derive(Clone, Debug)]
pub enum WheelInput {
    /// A side profile at road distance ξ = x + v·t.
    Profile {
        profile: Arc<Profile>,
        /// Nominal longitudinal position of the wheel (m).
        x: f64,
        /// Driving speed (m/s).
        speed: f64,
    },
    /// A measured time history.
    History(Arc<TimeHistory>),
    /// Level ground at a fixed height (m): what the static equilibrium
    /// lowers a machine onto before it moves the road to its true height.
    Level { height: f64 },
}

impl WheelInput {
    /// h(t) (m) and ḣ(t) (m/s).
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64) {
        match self {
            WheelInput::Profile { profile, x, speed } => {
                let (h, slope) = profile.eval(x + speed * t);
                (h, speed * slope)
            }
            WheelInput::History(h) => h.eval(t),
            WheelInput::Level { height } => (*height, 0.0),
        }
    }

    /// The input at t (s) approached from before: its left limit where t is
    /// a breakpoint, as (height (m), rate (m/s)) like [`WheelInput::eval`].
    /// A profile is evaluated [`LIMIT_NUDGE`] of road before (the height
    /// then errs by at most that times the slope, the slope by that times
    /// the curvature); other inputs have no breakpoints.
    pub fn eval_before(&self, t: f64) -> (f64, f64) {
        self.eval_nudged(t, -LIMIT_NUDGE)
    }

    /// The input at t (s) approached from after: its right limit where t
    /// is a breakpoint (evaluated at t exactly, the road distance of a
    /// breakpoint time may round to either side of it), as
    /// [`WheelInput::eval_before`] from the other side.
    pub fn eval_after(&self, t: f64) -> (f64, f64) {
        self.eval_nudged(t, LIMIT_NUDGE)
    }

    /// A profile evaluated `nudge` (m) of road further along the travel.
    fn eval_nudged(&self, t: f64, nudge: f64) -> (f64, f64) {
        match self {
            WheelInput::Profile { profile, x, speed } => {
                let xi = x + speed * t + nudge * speed.signum();
                let (h, slope) = profile.eval(xi);
                (h, speed * slope)
            }
            _ => self.eval(t),
        }
    }

    /// Whether the input stays constant from t (s) to this wheel's next
    /// breakpoint: a profile level over the stretch just after t (or not
    /// driven over), a level ground. A time history never is.
    pub fn level_after(&self, t: f64) -> bool {
        match self {
            WheelInput::Profile { profile, x, speed } => {
                *speed == 0.0 || profile.level_at(x + speed * t + LIMIT_NUDGE * speed.signum())
            }
            WheelInput::History(_) => false,
            WheelInput::Level { .. } => true,
        }
    }

    /// Times at which this wheel's input is not smooth.
    pub fn breakpoint_times(&self) -> Vec<f64> {
        match self {
            WheelInput::Profile { profile, x, speed } if *speed != 0.0 => profile
                .breakpoints()
                .into_iter()
                .map(|xi| (xi - x) / speed)
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// How far before or after a point of the road (m) its left or right
/// limit is evaluated.
pub const LIMIT_NUDGE: f64 = 1e-9;

/// The road under every wheel, in the order of the machine's wheels.
#[derive(Clone, Debug, Default)]
pub struct Road {
    pub wheels: Vec<WheelInput>,
}

impl Road {
    /// Every wheel on flat ground.
    pub fn flat(n_wheels: usize) -> Road {
        let flat = Arc::new(Profile::Analytic(AnalyticProfile::Flat));
        Road {
            wheels: (0..n_wheels)
                .map(|_| WheelInput::Profile {
                    profile: flat.clone(),
                    x: 0.0,
                    speed: 0.0,
                })
                .collect(),
        }
    }

    /// Whether every wheel's input stays constant from t (s) to the next
    /// breakpoint of any wheel (see [`WheelInput::level_after`]).
    pub fn level_after(&self, t: f64) -> bool {
        self.wheels.iter().all(|w| w.level_after(t))
    }

    /// Sorted breakpoint times of all wheels after `t0`.
    pub fn breakpoint_times(&self, t0: f64) -> Vec<f64> {
        let mut t: Vec<f64> = self
            .wheels
            .iter()
            .flat_map(|w| w.breakpoint_times())
            .filter(|&t| t > t0)
            .collect();
        t.sort_by(f64::total_cmp);
        t.dedup();
        t
    }
}

impl Road {
    /// One input per wheel station (its side and nominal longitudinal
    /// position x, m): the profile of its side at x, driven at `speed`
    /// (m/s).
    pub fn driven(
        stations: impl IntoIterator<Item = (Side, f64)>,
        left: Arc<Profile>,
        right: Arc<Profile>,
        speed: f64,
    ) -> Road {
        Road {
            wheels: stations
                .into_iter()
                .map(|(side, x)| WheelInput::Profile {
                    profile: match side {
                        Side::Left => left.clone(),
                        Side::Right => right.clone(),
                    },
                    x,
                    speed,
                })
                .collect(),
        }
    }
}

#[cfg(test)]
mod tests;

//! Continuous output of one step: the state anywhere inside it.

use crate::State;

/// Interpolant of one accepted step from t to t + h.
#[derive(Clone, Debug)]
pub enum Dense<const N: usize> {
    /// Dormand–Prince's 4th-order continuous extension.
    DormandPrince([State<N>; 5]),
    /// A state at rest over the step: the same at every θ.
    Rest(State<N>),
    /// Cubic Hermite through both ends' values and derivatives (3rd order).
    Hermite {
        x0: State<N>,
        x1: State<N>,
        f0: State<N>,
        f1: State<N>,
        h: f64,
    },
}

impl<const N: usize> Dense<N> {
    /// The state at t + θ·h, θ ∈ [0, 1].
    pub fn at(&self, theta: f64) -> State<N> {
        match self {
            Dense::DormandPrince(r) => {
                let u = 1.0 - theta;
                r[0] + (r[1] + (r[2] + (r[3] + r[4] * u) * theta) * u) * theta
            }
            Dense::Rest(x) => *x,
            Dense::Hermite { x0, x1, f0, f1, h } => {
                let t = theta;
                let h00 = 2.0 * t * t * t - 3.0 * t * t + 1.0;
                let h10 = t * t * t - 2.0 * t * t + t;
                let h01 = -2.0 * t * t * t + 3.0 * t * t;
                let h11 = t * t * t - t * t;
                *x0 * h00 + *f0 * (h10 * h) + *x1 * h01 + *f1 * (h11 * h)
            }
        }
    }
}

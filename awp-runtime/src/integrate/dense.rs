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

    /// The interpolant of the part of the step from its start to θ = `a`
    /// (0 < a ≤ 1), as a step of its own (θ' = θ/a), if it is as accurate
    /// there as the step's method: Dormand–Prince's quartic is one quartic
    /// on every part; a cubic Hermite (3rd order) is not offered, its
    /// methods being of the 4th.
    pub fn part(&self, a: f64) -> Option<Dense<N>> {
        match self {
            Dense::DormandPrince(r) => Some(Dense::DormandPrince(quartic_part(r, a))),
            Dense::Rest(x) => Some(Dense::Rest(*x)),
            Dense::Hermite { .. } => None,
        }
    }
}

/// Dormand–Prince's quartic r0 + (r1 + (r2 + (r3 + r4·u)·θ)·u)·θ
/// (u = 1 − θ) of θ = a·s, in the same form in s. In powers of θ it is
/// m0 + m1·θ + … + m4·θ⁴ with m0 = r0, m1 = r1 + r2, m2 = r3 + r4 − r2,
/// m3 = −r3 − 2·r4, m4 = r4; θ = a·s scales m_k by a^k, and the same
/// relations, inverted, give the form back.
fn quartic_part<const N: usize>(r: &[State<N>; 5], a: f64) -> [State<N>; 5] {
    let m1 = (r[1] + r[2]) * a;
    let m2 = (r[3] + r[4] - r[2]) * (a * a);
    let m3 = (r[3] * -1.0 - r[4] * 2.0) * (a * a * a);
    let m4 = r[4] * (a * a * a * a);
    let r4 = m4;
    let r3 = m3 * -1.0 - r4 * 2.0;
    let r2 = r3 + r4 - m2;
    let r1 = m1 - r2;
    [r[0], r1, r2, r3, r4]
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::SVector;

    #[test]
    fn a_part_of_a_dormand_prince_step_is_the_same_quartic() {
        let v = |k: f64| State {
            q: SVector::<f64, 2>::new(0.3 * k - 1.0, k * k - 0.5),
            qd: SVector::<f64, 2>::new(-0.7 * k, 0.2 + k),
        };
        let dense = Dense::DormandPrince([v(0.4), v(1.3), v(-2.1), v(0.9), v(3.7)]);
        for a in [1.0, 0.73, 0.2, 1e-3] {
            let part = dense.part(a).unwrap();
            for s in [0.0, 0.1, 0.5, 0.9, 1.0] {
                let (want, got) = (dense.at(a * s), part.at(s));
                let d = (want.q - got.q).norm() + (want.qd - got.qd).norm();
                assert!(d <= 1e-13, "a = {a}, s = {s}: {d:e}");
            }
        }
        let hermite = Dense::Hermite {
            x0: v(0.0),
            x1: v(1.0),
            f0: v(2.0),
            f1: v(3.0),
            h: 0.1,
        };
        assert!(hermite.part(0.5).is_none());
    }
}

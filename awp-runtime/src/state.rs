//! The first-order state x = (q, q̇) that the integrators advance.

use std::ops::{Add, Mul, Sub};

use nalgebra::SVector;

/// The tolerances of an adaptive method: what its error norm
/// ([`State::scaled_rms`]) weighs each state component's error by.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Tolerances {
    pub rtol: f64,
    /// Absolute tolerance of the coordinates q (m or rad).
    pub atol: f64,
    /// Absolute tolerance of the rates q̇ (m/s or rad/s).
    pub atol_rate: f64,
}

/// Generalised coordinates and their rates.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct State<const N: usize> {
    pub q: SVector<f64, N>,
    pub qd: SVector<f64, N>,
}

impl<const N: usize> State<N> {
    /// q = 0, q̇ = 0.
    pub fn zeros() -> State<N> {
        State {
            q: SVector::zeros(),
            qd: SVector::zeros(),
        }
    }

    /// Whether every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().chain(self.qd.iter()).all(|v| v.is_finite())
    }

    /// Entry `i` of the stacked vector (q, q̇).
    pub fn get(&self, i: usize) -> f64 {
        if i < N {
            self.q[i]
        } else {
            self.qd[i - N]
        }
    }

    /// Sets entry `i` of the stacked vector (q, q̇).
    pub fn set(&mut self, i: usize, v: f64) {
        if i < N {
            self.q[i] = v
        } else {
            self.qd[i - N] = v
        }
    }

    /// Root mean square of eᵢ / (atolᵢ + rtol·max(|aᵢ|, |bᵢ|)), atolᵢ the
    /// coordinates' `atol` (m or rad) for q and the rates' `atol_rate`
    /// (m/s or rad/s) for q̇: the error norm of step-size control.
    pub fn scaled_rms(&self, a: &State<N>, b: &State<N>, tol: &Tolerances) -> f64 {
        let mut sum = 0.0;
        let parts = [
            (&self.q, &a.q, &b.q, tol.atol),
            (&self.qd, &a.qd, &b.qd, tol.atol_rate),
        ];
        for (e, a, b, atol) in parts {
            for i in 0..N {
                let r = e[i] / (atol + tol.rtol * a[i].abs().max(b[i].abs()));
                sum += r * r;
            }
        }
        (sum / (2 * N) as f64).sqrt()
    }
}

impl<const N: usize> Add for State<N> {
    type Output = State<N>;
    fn add(self, o: State<N>) -> State<N> {
        State {
            q: self.q + o.q,
            qd: self.qd + o.qd,
        }
    }
}

impl<const N: usize> Sub for State<N> {
    type Output = State<N>;
    fn sub(self, o: State<N>) -> State<N> {
        State {
            q: self.q - o.q,
            qd: self.qd - o.qd,
        }
    }
}

impl<const N: usize> Mul<f64> for State<N> {
    type Output = State<N>;
    fn mul(self, s: f64) -> State<N> {
        State {
            q: self.q * s,
            qd: self.qd * s,
        }
    }
}

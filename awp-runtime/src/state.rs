//! The first-order state x = (q, q̇) that the integrators advance.

use std::ops::{Add, Mul, Sub};

use nalgebra::SVector;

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

    /// Root mean square of eᵢ / (atol + rtol·max(|aᵢ|, |bᵢ|)): the error
    /// norm of step-size control.
    pub fn scaled_rms(&self, a: &State<N>, b: &State<N>, rtol: f64, atol: f64) -> f64 {
        let mut sum = 0.0;
        for i in 0..2 * N {
            let sc = atol + rtol * a.get(i).abs().max(b.get(i).abs());
            let e = self.get(i) / sc;
            sum += e * e;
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

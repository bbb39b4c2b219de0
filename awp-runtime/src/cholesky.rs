//! M·a = b for the symmetric positive definite mass matrix, by the
//! square-root-free Cholesky factorisation M = L·D·Lᵀ (L unit lower
//! triangular, D diagonal) written for a fixed size: loops over the const
//! `N` that the compiler unrolls, no pivoting, no allocation. Without the
//! square roots one division per row is left on the factorisation's
//! critical path: about half the time of the L·Lᵀ form for N = 5.

// The index loops mirror the textbook formulas
// L_ji·d_i = M_ji − Σ_k L_jk·d_k·L_ik and d_j = M_jj − Σ_k L_jk²·d_k.
#![allow(clippy::needless_range_loop)]

use nalgebra::{SMatrix, SVector};

/// The factors of M = L·D·Lᵀ: the strict lower triangle of L (its
/// diagonal is 1) and 1/D.
pub struct Factor<const N: usize> {
    /// L_ij for j < i, by rows.
    l: [[f64; N]; N],
    /// 1/d_i: the solution multiplies rather than divides.
    inv_d: [f64; N],
    /// The smallest pivot d_i (the square of Cholesky's L_ii), to judge
    /// how near to singular M is.
    pub smallest_pivot: f64,
}

/// The factors of M, or `None` when a pivot is not positive (M is not
/// positive definite, or not finite).
pub fn factor<const N: usize>(m: &SMatrix<f64, N, N>) -> Option<Factor<N>> {
    let mut l = [[0.0f64; N]; N];
    let mut inv_d = [0.0f64; N];
    let mut smallest = f64::INFINITY;
    for j in 0..N {
        // w_i = L_ji·d_i, from the rows above.
        let mut w = [0.0f64; N];
        let mut d = m[(j, j)];
        for i in 0..j {
            let mut s = m[(j, i)];
            for k in 0..i {
                s -= w[k] * l[i][k];
            }
            w[i] = s;
            l[j][i] = s * inv_d[i];
            d -= s * l[j][i];
        }
        if d.is_nan() || d <= 0.0 {
            return None;
        }
        smallest = smallest.min(d);
        inv_d[j] = 1.0 / d;
    }
    Some(Factor {
        l,
        inv_d,
        smallest_pivot: smallest,
    })
}

impl<const N: usize> Factor<N> {
    /// a with M·a = b: L·y = b, then Lᵀ·a = D⁻¹·y.
    pub fn solve(&self, b: &SVector<f64, N>) -> SVector<f64, N> {
        let l = &self.l;
        let mut y = [0.0f64; N];
        for i in 0..N {
            let mut s = b[i];
            for k in 0..i {
                s -= l[i][k] * y[k];
            }
            y[i] = s;
        }
        let mut a = SVector::<f64, N>::zeros();
        for i in (0..N).rev() {
            let mut s = y[i] * self.inv_d[i];
            for k in i + 1..N {
                s -= l[k][i] * a[k];
            }
            a[i] = s;
        }
        a
    }

    /// M⁻¹·B, column by column.
    pub fn solve_columns(&self, b: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
        let mut x = SMatrix::<f64, N, N>::zeros();
        for c in 0..N {
            x.set_column(c, &self.solve(&b.column(c).into_owned()));
        }
        x
    }
}

/// The solution `a` of M·a = b and the smallest squared pivot L_ii²
/// (to judge how near to singular M is), or `None` when a pivot is not
/// positive (M is not positive definite, or not finite).
pub fn solve<const N: usize>(
    m: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Option<(SVector<f64, N>, f64)> {
    let f = factor(m)?;
    Some((f.solve(b), f.smallest_pivot))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn solves_as_nalgebra_does_and_refuses_what_is_not_positive_definite() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..200 {
            let a = SMatrix::<f64, 5, 5>::from_fn(|_, _| rng.gen_range(-1.0..1.0));
            let m = a * a.transpose() + SMatrix::<f64, 5, 5>::identity() * 0.1;
            let b = SVector::<f64, 5>::from_fn(|_, _| rng.gen_range(-10.0..10.0));
            let (x, pivot) = solve(&m, &b).expect("positive definite");
            let reference = m.cholesky().unwrap();
            assert!((m * x - b).norm() <= 1e-10 * b.norm(), "residual");
            assert!((x - reference.solve(&b)).norm() <= 1e-10 * x.norm().max(1.0));
            let smallest = reference.l().diagonal().map(|v| v * v).min();
            assert!((pivot - smallest).abs() <= 1e-12 * smallest.max(1.0));
        }
        let singular = SMatrix::<f64, 2, 2>::new(1.0, 1.0, 1.0, 1.0);
        assert_eq!(solve(&singular, &SVector::<f64, 2>::zeros()), None);
        let indefinite = SMatrix::<f64, 2, 2>::new(1.0, 2.0, 2.0, 1.0);
        assert_eq!(solve(&indefinite, &SVector::<f64, 2>::zeros()), None);
        let nan = SMatrix::<f64, 1, 1>::new(f64::NAN);
        assert_eq!(solve(&nan, &SVector::<f64, 1>::zeros()), None);
    }
}

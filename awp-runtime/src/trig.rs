//! sin and cos together for the generated code, fast where the models'
//! angles are: for |x| ≤ π/4 by their Taylor polynomials to x¹⁷ and x¹⁸
//! (the first omitted terms, x¹⁹/19! and x²⁰/20!, are below 1e-19 there,
//! far under the rounding of a double), sharing x²; elsewhere by the
//! standard library. About a third of the cost of `f64::sin_cos`, whose
//! range reduction the models' small angles never need.

use std::f64::consts::FRAC_PI_4;

/// Taylor coefficients (−1)^k/(2k+1)! of sin, k = 1 … 8.
const SIN: [f64; 8] = {
    let mut c = [0.0; 8];
    let mut f = 1.0; // (2k+1)!
    let mut k = 1;
    while k <= 8 {
        f *= ((2 * k) * (2 * k + 1)) as f64;
        c[k - 1] = if k % 2 == 1 { -1.0 / f } else { 1.0 / f };
        k += 1;
    }
    c
};

/// Taylor coefficients (−1)^k/(2k)! of cos, k = 1 … 9.
const COS: [f64; 9] = {
    let mut c = [0.0; 9];
    let mut f = 1.0; // (2k)!
    let mut k = 1;
    while k <= 9 {
        f *= ((2 * k - 1) * (2 * k)) as f64;
        c[k - 1] = if k % 2 == 1 { -1.0 / f } else { 1.0 / f };
        k += 1;
    }
    c
};

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.abs() > FRAC_PI_4 {
        return x.sin_cos();
    }
    if x == 0.0 {
        // ±0 keeps its sign, as in the standard library.
        return (x, 1.0);
    }
    let x2 = x * x;
    let mut s = SIN[7];
    for c in SIN[..7].iter().rev() {
        s = s * x2 + c;
    }
    let mut co = COS[8];
    for c in COS[..8].iter().rev() {
        co = co * x2 + c;
    }
    (x + x * x2 * s, 1.0 + x2 * co)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Units in the last place between a and b.
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE))
    }

    #[test]
    fn within_two_ulps_of_the_standard_library_and_equal_outside_the_fast_range() {
        let mut worst: f64 = 0.0;
        let n = 200_000;
        for i in 0..=n {
            let x = FRAC_PI_4 * (2.0 * i as f64 / n as f64 - 1.0);
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            if x != 0.0 {
                worst = worst.max(ulps(s, rs));
            }
            worst = worst.max(ulps(c, rc));
        }
        assert!(worst <= 2.0, "{worst} ulps");
        for x in [1e-300, -1e-12, 0.0, -0.0] {
            let (s, c) = sin_cos(x);
            assert!(s.to_bits() == x.to_bits() && c == 1.0, "{x}");
        }
        for x in [0.786, -2.0, 10.0, 1e6, f64::NAN, f64::INFINITY] {
            let (s, c) = sin_cos(x);
            let (rs, rc) = x.sin_cos();
            assert!(
                s.to_bits() == rs.to_bits() && c.to_bits() == rc.to_bits(),
                "{x}"
            );
        }
    }
}

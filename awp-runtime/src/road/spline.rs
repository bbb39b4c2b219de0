//! Natural cubic splines: the smooth interpolant behind measured road
//! profiles, time histories and ISO 8608 roads. (A few lines of standard
//! numerics; no crate offers value and slope of a natural spline without
//! pulling in far more.)

/// At least two points with strictly increasing abscissae.
fn check_abscissae(x: &[f64]) -> Result<(), String> {
    if x.len() < 2 {
        return Err("at least two points are needed".into());
    }
    if let Some(k) = (1..x.len()).find(|&k| x[k] <= x[k - 1]) {
        return Err(format!(
            "the abscissae must increase strictly; point {} ({}) does not exceed point {} ({})",
            k + 1,
            x[k],
            k,
            x[k - 1]
        ));
    }
    Ok(())
}

/// A natural cubic spline through `(x_k, y_k)`, C² inside, with zero
/// curvature at both ends; constant (the end value) outside the data.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// The first and last abscissa: outside them the spline holds its end
    /// values.
    pub fn domain(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// Needs at least two points with strictly increasing `x`.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<CubicSpline, String> {
        if x.len() != y.len() {
            return Err("as many x values as y values are needed".into());
        }
        check_abscissae(&x)?;
        let n = x.len();
        let mut m = vec![0.0; n];
        if n > 2 {
            // Tridiagonal system for the interior second derivatives
            // (Thomas algorithm).
            let mut c_prime = vec![0.0; n];
            let mut d_prime = vec![0.0; n];
            for i in 1..n - 1 {
                let h0 = x[i] - x[i - 1];
                let h1 = x[i + 1] - x[i];
                let a = h0 / 6.0;
                let b = (h0 + h1) / 3.0;
                let c = h1 / 6.0;
                let d = (y[i + 1] - y[i]) / h1 - (y[i] - y[i - 1]) / h0;
                let denom = b - a * c_prime[i - 1];
                c_prime[i] = c / denom;
                d_prime[i] = (d - a * d_prime[i - 1]) / denom;
            }
            for i in (1..n - 1).rev() {
                m[i] = d_prime[i] - c_prime[i] * m[i + 1];
            }
        }
        Ok(CubicSpline { x, y, m })
    }

    /// Value and slope at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let n = self.x.len();
        if t <= self.x[0] {
            return (self.y[0], 0.0);
        }
        if t >= self.x[n - 1] {
            return (self.y[n - 1], 0.0);
        }
        let k = self.x.partition_point(|&v| v <= t) - 1;
        let (x0, x1) = (self.x[k], self.x[k + 1]);
        let h = x1 - x0;
        let a = (x1 - t) / h;
        let b = (t - x0) / h;
        let (m0, m1) = (self.m[k], self.m[k + 1]);
        let value = a * self.y[k]
            + b * self.y[k + 1]
            + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope = (self.y[k + 1] - self.y[k]) / h
            + (-(3.0 * a * a - 1.0) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        (value, slope)
    }

    /// First and last abscissa.
    pub fn range(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }
}

/// Cubic Hermite interpolation through values and given slopes: for time
/// histories that come with their own rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Hermite {
    x: Vec<f64>,
    y: Vec<f64>,
    s: Vec<f64>,
}

impl Hermite {
    /// The first and last abscissa: outside them it holds its end values.
    pub fn domain(&self) -> (f64, f64) {
        (self.x[0], self.x[self.x.len() - 1])
    }

    /// Needs at least two points with strictly increasing `x`.
    pub fn new(x: Vec<f64>, y: Vec<f64>, s: Vec<f64>) -> Result<Hermite, String> {
        if x.len() != y.len() || x.len() != s.len() {
            return Err("as many values and slopes as abscissae are needed".into());
        }
        check_abscissae(&x)?;
        Ok(Hermite { x, y, s })
    }

    /// Value and slope at `t`; the end values (slope 0) outside the data.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        let n = self.x.len();
        if t <= self.x[0] {
            return (self.y[0], 0.0);
        }
        if t >= self.x[n - 1] {
            return (self.y[n - 1], 0.0);
        }
        let k = self.x.partition_point(|&v| v <= t) - 1;
        let h = self.x[k + 1] - self.x[k];
        let u = (t - self.x[k]) / h;
        let (y0, y1, s0, s1) = (self.y[k], self.y[k + 1], self.s[k] * h, self.s[k + 1] * h);
        let h00 = 2.0 * u * u * u - 3.0 * u * u + 1.0;
        let h10 = u * u * u - 2.0 * u * u + u;
        let h01 = -2.0 * u * u * u + 3.0 * u * u;
        let h11 = u * u * u - u * u;
        let value = h00 * y0 + h10 * s0 + h01 * y1 + h11 * s1;
        let d00 = 6.0 * u * u - 6.0 * u;
        let d10 = 3.0 * u * u - 4.0 * u + 1.0;
        let d01 = -6.0 * u * u + 6.0 * u;
        let d11 = 3.0 * u * u - 2.0 * u;
        let slope = (d00 * y0 + d10 * s0 + d01 * y1 + d11 * s1) / h;
        (value, slope)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_reproduces_a_cubic_inside_and_interpolates() {
        // A natural spline through points of a straight line is that line.
        let x: Vec<f64> = (0..11).map(|k| k as f64 * 0.3).collect();
        let y: Vec<f64> = x.iter().map(|v| 2.0 * v - 1.0).collect();
        let s = CubicSpline::new(x.clone(), y).unwrap();
        for t in [0.05, 0.7, 1.33, 2.99] {
            let (v, d) = s.eval(t);
            assert!((v - (2.0 * t - 1.0)).abs() < 1e-14 && (d - 2.0).abs() < 1e-12);
        }
        // Through sin: interpolates the knots, slope close to cos.
        let x: Vec<f64> = (0..201).map(|k| k as f64 * 0.05).collect();
        let y: Vec<f64> = x.iter().map(|v| v.sin()).collect();
        let s = CubicSpline::new(x.clone(), y.clone()).unwrap();
        for k in 0..x.len() {
            assert!((s.eval(x[k]).0 - y[k]).abs() < 1e-14);
        }
        for t in [1.01, 3.333, 7.77] {
            let (v, d) = s.eval(t);
            assert!((v - t.sin()).abs() < 1e-6, "{v}");
            assert!((d - t.cos()).abs() < 1e-4, "{d}");
        }
        assert!(CubicSpline::new(vec![0.0, 0.0], vec![1.0, 2.0]).is_err());
    }

    #[test]
    fn hermite_matches_values_and_slopes() {
        let x: Vec<f64> = (0..101).map(|k| k as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|v| (3.0 * v).sin()).collect();
        let s: Vec<f64> = x.iter().map(|v| 3.0 * (3.0 * v).cos()).collect();
        let h = Hermite::new(x, y, s).unwrap();
        for t in [0.005, 0.5, 0.777] {
            let (v, d) = h.eval(t);
            assert!((v - (3.0 * t).sin()).abs() < 1e-8);
            assert!((d - 3.0 * (3.0 * t).cos()).abs() < 1e-5);
        }
    }
}

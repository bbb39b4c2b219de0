//! Linearisation about an equilibrium and the linear modes.
//!
//! M·δq̈ + C·δq̇ + K·δq = 0 with K = ∂(h − Q)/∂q and C = ∂(h − Q)/∂q̇ at
//! (q*, 0), exact (the generated derivatives of h and the elements'
//! analytic ones) with the force laws' branches frozen as at the
//! equilibrium.
//!
//! * Undamped modes: K·φ = ω²·M·φ, solved as the symmetric problem
//!   L⁻¹·K·L⁻ᵀ·y = ω²·y with M = L·Lᵀ (Cholesky), φ = L⁻ᵀ·y. A direction
//!   without stiffness (free play, an unrestrained coordinate) has ω² ≈ 0
//!   and is reported as such, not hidden.
//! * Damped modes: the eigenvalues λ of the first-order system matrix
//!   [[0, I], [−M⁻¹K, −M⁻¹C]] (real Schur form); each eigenvector by
//!   inverse iteration on (A − λI) in complex arithmetic (nalgebra has no
//!   general eigenvector solver). Damping ratio ζ = −Re λ / |λ|.

use nalgebra::{Complex, DMatrix, DVector, SVector};
use serde::{Deserialize, Serialize};

use crate::system::{DynamicsError, System};
use crate::{Model, State};

/// M, C and K about a state of rest.
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    pub mass: DMatrix<f64>,
    pub damping: DMatrix<f64>,
    pub stiffness: DMatrix<f64>,
}

/// Linearises about (q*, q̇ = 0) at time `t`: M(q*), and the exact K and
/// C of [`System::stiffness_and_damping`] (q̈ = 0) with the branches of the
/// state of rest.
pub fn linearize<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    t: f64,
    q: &SVector<f64, N>,
) -> Result<Linearization, DynamicsError> {
    let mut ws = sys.workspace();
    let x0 = State {
        q: *q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(&mut ws, t, &x0, true);
    let (k, c) = sys.stiffness_and_damping(&mut ws, t, &x0, &SVector::zeros(), &mode);
    let dense = |a: &nalgebra::SMatrix<f64, N, N>| DMatrix::from_iterator(N, N, a.iter().copied());
    Ok(Linearization {
        mass: dense(&M::mass_matrix(&sys.params, q)),
        damping: dense(&c),
        stiffness: dense(&k),
    })
}

/// An undamped natural mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UndampedMode {
    /// Natural frequency (Hz); 0 for a zero-stiffness direction and for an
    /// unstable one (see `unstable`).
    pub frequency_hz: f64,
    /// ω² (1/s²).
    pub omega_squared: f64,
    /// Whether the mode has no stiffness (ω² ≈ 0: free play or an
    /// unrestrained coordinate).
    pub zero_stiffness: bool,
    /// Whether the direction is unstable (ω² < 0 beyond the zero-stiffness
    /// band): a displacement along it grows; the state is no rest.
    pub unstable: bool,
    /// Mode shape over the coordinates, largest entry +1.
    pub shape: Vec<f64>,
}

/// A damped mode of the first-order system.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DampedMode {
    /// Re λ (1/s).
    pub real: f64,
    /// Im λ (rad/s), ≥ 0.
    pub imag: f64,
    /// Undamped natural frequency |λ|/2π (Hz).
    pub natural_frequency_hz: f64,
    /// Damped frequency Im λ/2π (Hz).
    pub damped_frequency_hz: f64,
    /// ζ = −Re λ/|λ|.
    pub damping_ratio: f64,
    /// Displacement part of the eigenvector, (re, im) per coordinate,
    /// scaled so the largest entry is 1.
    pub shape: Vec<(f64, f64)>,
}

/// Both sets of modes.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Modes {
    /// Sorted by frequency.
    pub undamped: Vec<UndampedMode>,
    /// Sorted by natural frequency; one of each complex-conjugate pair.
    pub damped: Vec<DampedMode>,
    /// max |K − Kᵀ| / max |K|: how far K is from symmetric (non-conservative
    /// forces); the undamped modes use (K + Kᵀ)/2.
    pub stiffness_asymmetry: f64,
}

/// An eigenvalue ω² within this fraction of the largest |ω²| is a
/// direction without stiffness.
const ZERO_STIFFNESS: f64 = 1e-9;

/// The smallest scale divided by, so that an all-zero matrix divides
/// safely.
const TINY: f64 = 1e-300;

/// Undamped and damped modes of a linearisation.
pub fn modes(lin: &Linearization) -> Result<Modes, String> {
    let chol = lin
        .mass
        .clone()
        .cholesky()
        .ok_or("the mass matrix is not positive definite")?;
    let k = &lin.stiffness;
    let asym = (k - k.transpose()).abs().max() / k.abs().max().max(TINY);
    Ok(Modes {
        undamped: undamped_modes(lin, &chol)?,
        damped: damped_modes(lin, &chol.inverse()),
        stiffness_asymmetry: asym,
    })
}

/// The undamped modes alone (K·φ = ω²·M·φ), sorted by ω².
pub fn undamped(lin: &Linearization) -> Result<Vec<UndampedMode>, String> {
    let chol = lin
        .mass
        .clone()
        .cholesky()
        .ok_or("the mass matrix is not positive definite")?;
    undamped_modes(lin, &chol)
}

/// K·φ = ω²·M·φ as the symmetric L⁻¹·K_sym·L⁻ᵀ·y = ω²·y, φ = L⁻ᵀ·y; sorted
/// by ω².
fn undamped_modes(
    lin: &Linearization,
    chol: &nalgebra::Cholesky<f64, nalgebra::Dyn>,
) -> Result<Vec<UndampedMode>, String> {
    let l_inv = chol.l().try_inverse().ok_or("singular mass matrix")?;
    let k = &lin.stiffness;
    let k_sym = (k + k.transpose()) * 0.5;
    let a = &l_inv * &k_sym * l_inv.transpose();
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let lam_max = eig.eigenvalues.abs().max().max(TINY);
    let mut undamped: Vec<UndampedMode> = (0..lin.mass.nrows())
        .map(|i| {
            let w2 = eig.eigenvalues[i];
            let zero = w2.abs() <= ZERO_STIFFNESS * lam_max;
            let unstable = !zero && w2 < 0.0;
            let phi = l_inv.transpose() * eig.eigenvectors.column(i);
            UndampedMode {
                frequency_hz: if zero || w2 < 0.0 {
                    0.0
                } else {
                    w2.sqrt() / (2.0 * std::f64::consts::PI)
                },
                omega_squared: w2,
                zero_stiffness: zero,
                unstable,
                shape: normalise(phi.iter().copied().collect()),
            }
        })
        .collect();
    undamped.sort_by(|a, b| a.omega_squared.total_cmp(&b.omega_squared));
    Ok(undamped)
}

/// Where a mode's energy is: shares (summing to 1) of its kinetic energy
/// ½·φᵀMφ and potential energy ½·φᵀKφ over the coordinates (φ_i·(Mφ)_i /
/// φᵀMφ, the modal energy distribution; a share can be slightly negative
/// where coordinates are coupled) and of its kinetic energy over the
/// bodies (½·m·|v|² + ½·ωᵀIω of each body moving with q̇ = φ; ≥ 0).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeEnergy {
    pub kinetic_by_coordinate: Vec<f64>,
    /// All 0 where the mode has no stiffness.
    pub potential_by_coordinate: Vec<f64>,
    pub kinetic_by_body: Vec<f64>,
    /// The coordinate and the body with the largest kinetic share.
    pub dominant_coordinate: usize,
    pub dominant_body: usize,
}

/// The energy distribution of the mode `shape` of `lin`, linearised at
/// `q` (rest).
pub fn mode_energy<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    lin: &Linearization,
    q: &SVector<f64, N>,
    shape: &[f64],
) -> ModeEnergy {
    let phi = DVector::from_column_slice(shape);
    let shares = |a: &DMatrix<f64>| -> Vec<f64> {
        let a_sym = (a + a.transpose()) * 0.5;
        let a_phi = &a_sym * &phi;
        let total = phi.dot(&a_phi);
        let scale = a_sym.abs().max().max(TINY) * phi.norm_squared();
        if total.abs() <= ZERO_STIFFNESS * scale {
            return vec![0.0; shape.len()];
        }
        phi.iter()
            .zip(a_phi.iter())
            .map(|(p, ap)| p * ap / total)
            .collect()
    };
    let qd = SVector::<f64, N>::from_column_slice(shape);
    let body_energy: Vec<f64> = (0..M::BODIES.len())
        .map(|b| {
            let k = M::body(&sys.params, b, q, &qd);
            0.5 * k.mass * k.velocity.norm_squared() + 0.5 * k.omega.dot(&(k.inertia * k.omega))
        })
        .collect();
    let total: f64 = body_energy.iter().sum::<f64>().max(TINY);
    let kinetic_by_body: Vec<f64> = body_energy.iter().map(|e| e / total).collect();
    let kinetic_by_coordinate = shares(&lin.mass);
    let largest = |v: &[f64]| {
        (0..v.len())
            .max_by(|&i, &j| v[i].total_cmp(&v[j]))
            .unwrap_or(0)
    };
    ModeEnergy {
        dominant_coordinate: largest(&kinetic_by_coordinate),
        dominant_body: largest(&kinetic_by_body),
        potential_by_coordinate: shares(&lin.stiffness),
        kinetic_by_coordinate,
        kinetic_by_body,
    }
}

/// The first-order system matrix [[0, I], [−M⁻¹K, −M⁻¹C]].
fn state_matrix(lin: &Linearization, m_inv: &DMatrix<f64>) -> DMatrix<f64> {
    let n = lin.mass.nrows();
    let mut sys = DMatrix::zeros(2 * n, 2 * n);
    for i in 0..n {
        sys[(i, n + i)] = 1.0;
    }
    let mk = -(m_inv * &lin.stiffness);
    let mc = -(m_inv * &lin.damping);
    for i in 0..n {
        for j in 0..n {
            sys[(n + i, j)] = mk[(i, j)];
            sys[(n + i, n + j)] = mc[(i, j)];
        }
    }
    sys
}

/// One mode per complex-conjugate pair (Im λ ≥ 0), sorted by natural
/// frequency; shapes of the displacements scaled to their largest entry.
fn damped_modes(lin: &Linearization, m_inv: &DMatrix<f64>) -> Vec<DampedMode> {
    let n = lin.mass.nrows();
    let sys = state_matrix(lin, m_inv);
    let lambdas = sys.clone().complex_eigenvalues();
    let sys_c: DMatrix<Complex<f64>> = sys.map(|v| Complex::new(v, 0.0));
    let mut damped: Vec<DampedMode> = lambdas
        .iter()
        .filter(|lam| lam.im >= 0.0)
        .map(|lam| {
            let shape = eigenvector(&sys_c, *lam)
                .map(|v| displacement_shape(&v, n))
                .unwrap_or_default();
            let modulus = lam.norm();
            DampedMode {
                real: lam.re,
                imag: lam.im,
                natural_frequency_hz: modulus / (2.0 * std::f64::consts::PI),
                damped_frequency_hz: lam.im / (2.0 * std::f64::consts::PI),
                damping_ratio: if modulus > 0.0 {
                    -lam.re / modulus
                } else {
                    0.0
                },
                shape,
            }
        })
        .collect();
    damped.sort_by(|a, b| a.natural_frequency_hz.total_cmp(&b.natural_frequency_hz));
    damped
}

/// The first `n` entries (the displacements) of a first-order eigenvector,
/// scaled to the largest, as (re, im).
fn displacement_shape(v: &DVector<Complex<f64>>, n: usize) -> Vec<(f64, f64)> {
    let disp: Vec<Complex<f64>> = v.iter().take(n).copied().collect();
    let big = disp
        .iter()
        .copied()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap_or(Complex::new(1.0, 0.0));
    disp.iter()
        .map(|z| {
            let w = if big.norm() > 0.0 { z / big } else { *z };
            (w.re, w.im)
        })
        .collect()
}

/// The shift off the eigenvalue of the inverse iteration, relative to
/// max(|λ|, 1), so that A − shift·I is regular.
const INVERSE_ITERATION_SHIFT: f64 = 1e-10;
/// Inverse iterations: each multiplies the other components by about the
/// relative shift, so a few suffice.
const INVERSE_ITERATIONS: usize = 4;

/// Inverse iteration for the eigenvector of `a` at eigenvalue `lam`.
fn eigenvector(a: &DMatrix<Complex<f64>>, lam: Complex<f64>) -> Option<DVector<Complex<f64>>> {
    let n = a.nrows();
    let shift = lam + Complex::new(INVERSE_ITERATION_SHIFT * lam.norm().max(1.0), 0.0);
    let m = a - DMatrix::<Complex<f64>>::identity(n, n) * shift;
    let lu = m.lu();
    // A start vector with a component along every eigenvector in practice.
    let mut v = DVector::<Complex<f64>>::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.3));
    for _ in 0..INVERSE_ITERATIONS {
        let w = lu.solve(&v)?;
        let norm = w.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        v = w / Complex::new(norm, 0.0);
    }
    Some(v)
}

fn normalise(v: Vec<f64>) -> Vec<f64> {
    let big = v
        .iter()
        .copied()
        .max_by(|a, b| a.abs().total_cmp(&b.abs()))
        .unwrap_or(1.0);
    if big == 0.0 {
        v
    } else {
        v.iter().map(|x| x / big).collect()
    }
}

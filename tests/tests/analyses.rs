//! Equilibrium, modes and pin reactions against closed forms and hand
//! calculations.

use std::f64::consts::PI;

use nalgebra::{Matrix2, SVector};

use awp_runtime::elements::TyreLaw;
use awp_runtime::equilibrium::static_equilibrium;
use awp_runtime::linear::{linearize, mode_energy, modes};
use awp_runtime::road::{Road, Side};
use awp_runtime::{System, Wheel};
use tests::test_models::{
    BounceBar, BounceBarParams, BounceBarParamsBar, PointMass, PointMassParams,
};

/// A wheel at `marker` with a tyre of stiffness `k`, damping `c` and
/// radius `r0`.
fn tyre(channel: &str, marker: usize, k: f64, c: f64, r0: f64) -> Wheel {
    Wheel {
        channel: channel.into(),
        marker,
        side: Side::Left,
        x: 0.0,
        tyre: TyreLaw { k, c, r0 },
    }
}

#[test]
fn one_dof_mass_on_a_tyre() {
    let (m, k, c, g) = (800.0, 3.0e5, 4.0e3, 9.81);
    let sys = System::<PointMass, 1>::new(
        PointMassParams { model: None, m, g },
        vec![tyre("F", 0, k, c, 0.5)],
        vec![],
        Road::flat(1),
    )
    .unwrap();
    // Equilibrium: the tyre carries the weight, δ = m·g/k.
    let eq = static_equilibrium(&sys, 0.0, SVector::zeros()).unwrap();
    assert!((eq.q[0] - (0.5 - m * g / k)).abs() < 1e-12);
    let lin = linearize(&sys, 0.0, &eq.q).unwrap();
    let md = modes(&lin).unwrap();
    let w = (k / m).sqrt();
    assert!((md.undamped[0].frequency_hz - w / (2.0 * PI)).abs() < 1e-9 * w);
    let zeta = c / (2.0 * (k * m).sqrt());
    let d = &md.damped[0];
    assert!(
        (d.damping_ratio - zeta).abs() < 1e-9,
        "{} vs {zeta}",
        d.damping_ratio
    );
    assert!((d.imag - w * (1.0 - zeta * zeta).sqrt()).abs() < 1e-7 * w);
    assert!((d.real + zeta * w).abs() < 1e-7 * w);
}

#[test]
fn two_dof_bounce_pitch_closed_form() {
    // Without gravity the tyres just touch at q = 0: K and C are those of
    // two springs at a and b.
    let (m, j, a, b) = (1200.0, 1800.0, 1.1, 1.6);
    let (k1, k2, c1, c2) = (2.0e5, 2.6e5, 1.0e3, 1.5e3);
    let sys = System::<BounceBar, 2>::new(
        BounceBarParams {
            model: None,
            bar: BounceBarParamsBar { m, J: j, a, b },
            g: 0.0,
        },
        vec![tyre("F_f", 0, k1, c1, 0.0), tyre("F_r", 1, k2, c2, 0.0)],
        vec![],
        Road::flat(2),
    )
    .unwrap();
    let eq = static_equilibrium(&sys, 0.0, SVector::zeros()).unwrap();
    assert!(eq.q.abs().max() < 1e-12);
    let lin = linearize(&sys, 0.0, &eq.q).unwrap();
    let kk = Matrix2::new(
        k1 + k2,
        k1 * a - k2 * b,
        k1 * a - k2 * b,
        k1 * a * a + k2 * b * b,
    );
    for r in 0..2 {
        for c in 0..2 {
            assert!((lin.stiffness[(r, c)] - kk[(r, c)]).abs() < 1e-6 * kk.abs().max());
        }
    }
    // det(K − ω²M) = 0: m·J·ω⁴ − (m·K22 + J·K11)·ω² + det K = 0.
    let (k11, k12, k22) = (kk[(0, 0)], kk[(0, 1)], kk[(1, 1)]);
    let bq = m * k22 + j * k11;
    let disc = (bq * bq - 4.0 * m * j * (k11 * k22 - k12 * k12)).sqrt();
    let w2 = [(bq - disc) / (2.0 * m * j), (bq + disc) / (2.0 * m * j)];
    let md = modes(&lin).unwrap();
    for (mode, w2) in md.undamped.iter().zip(w2) {
        let f = w2.sqrt() / (2.0 * PI);
        assert!(
            (mode.frequency_hz - f).abs() < 1e-8 * f,
            "{} vs {f}",
            mode.frequency_hz
        );
        // The shape solves (K − ω²M)·φ = 0.
        let phi = nalgebra::Vector2::new(mode.shape[0], mode.shape[1]);
        let r = (kk - Matrix2::new(m, 0.0, 0.0, j) * w2) * phi;
        assert!(r.norm() < 1e-6 * kk.norm());
        // Its kinetic energy by hand: ½·m·φ_z² in bounce, ½·J·φ_θ² in
        // pitch; its potential energy ½·φᵀKφ split as φ_i·(Kφ)_i.
        let e = mode_energy(&sys, &lin, &eq.q, &mode.shape);
        let (tz, tt) = (m * phi[0] * phi[0], j * phi[1] * phi[1]);
        let kinetic = [tz / (tz + tt), tt / (tz + tt)];
        let kphi = kk * phi;
        let v = phi.dot(&kphi);
        let potential = [phi[0] * kphi[0] / v, phi[1] * kphi[1] / v];
        for i in 0..2 {
            assert!(
                (e.kinetic_by_coordinate[i] - kinetic[i]).abs() < 1e-6,
                "{e:?}"
            );
            assert!(
                (e.potential_by_coordinate[i] - potential[i]).abs() < 1e-6,
                "{e:?}"
            );
        }
        // One body: all of the kinetic energy is the bar's.
        assert_eq!(e.kinetic_by_body, [1.0]);
        let dominant = if kinetic[0] > kinetic[1] { 0 } else { 1 };
        assert_eq!(e.dominant_coordinate, dominant);
    }
    // Damped eigenvalues satisfy det(λ²M + λC + K) = 0.
    let cc = Matrix2::new(
        c1 + c2,
        c1 * a - c2 * b,
        c1 * a - c2 * b,
        c1 * a * a + c2 * b * b,
    );
    for d in &md.damped {
        let l = nalgebra::Complex::new(d.real, d.imag);
        let e = |r: usize, c: usize| {
            let mm = if r == c { [m, j][r] } else { 0.0 };
            l * l * mm + l * cc[(r, c)] + kk[(r, c)]
        };
        let det = e(0, 0) * e(1, 1) - e(0, 1) * e(1, 0);
        assert!(det.norm() < 1e-6 * (k11 * k22), "det {det}");
    }
}

#[test]
fn an_unrestrained_direction_is_reported_as_zero_stiffness() {
    // A bar on one tyre under its CoG: pitch has no stiffness.
    let sys = System::<BounceBar, 2>::new(
        BounceBarParams {
            model: None,
            bar: BounceBarParamsBar {
                m: 1000.0,
                J: 1000.0,
                a: 0.0,
                b: 1.0,
            },
            g: 0.0,
        },
        vec![tyre("F", 0, 1.0e5, 0.0, 0.0)],
        vec![],
        Road::flat(1),
    )
    .unwrap();
    let lin = linearize(&sys, 0.0, &SVector::zeros()).unwrap();
    let md = modes(&lin).unwrap();
    assert!(md.undamped[0].zero_stiffness);
    assert_eq!(md.undamped[0].frequency_hz, 0.0);
    assert!(
        md.undamped[0].shape[1].abs() > 0.99,
        "{:?}",
        md.undamped[0].shape
    );
    assert!(!md.undamped[1].zero_stiffness);
}

//! The generated equations against second formulations: Newton–Euler,
//! the definition skew(ω) = Rᵀ·Ṙ, finite differences of the kinematics,
//! and T = ½·q̇ᵀ·M·q̇.

use awp_runtime::Model;
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};
use nalgebra::{Matrix3, SVector, Vector3};
use rand_chacha::ChaCha8Rng;
use tests::test_models::*;
use tests::{random_vector, rng};

fn medium_awp() -> MediumAwpParams {
    serde_json::from_str(MEDIUM_AWP_JSON).unwrap()
}

fn tumbling() -> TumblingBodyParams {
    TumblingBodyParams {
        model: None,
        m: 3.0,
        inertia: [[2.0, -0.3, 0.2], [-0.3, 1.5, 0.1], [0.2, 0.1, 1.8]],
        c: [0.2, -0.4, 0.3],
        g: 9.81,
    }
}

fn chain12() -> Chain12Params {
    Chain12Params {
        model: None,
        m: 1.3,
        l: 0.7,
        J: 0.05,
        g: 9.81,
    }
}

fn double_pendulum() -> DoublePendulumParams {
    DoublePendulumParams {
        model: None,
        m1: 1.0,
        m2: 2.5,
        l1: 0.8,
        l2: 1.3,
        g: 9.81,
    }
}

/// Σ_b J_vᵀ·m·(a − g) + J_ωᵀ·(I·α + ω × I·ω): the generalised inertia and
/// gravity forces by Newton–Euler, from the body kinematics alone.
fn newton_euler<M: Model<N>, const N: usize>(
    p: &M::Params,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
) -> SVector<f64, N> {
    let g = M::gravity(p);
    let mut out = SVector::<f64, N>::zeros();
    for b in 0..M::BODIES.len() {
        let k = M::body(p, b, q, qd);
        let a = k.acceleration(qdd);
        let alpha = k.angular_acceleration(qdd);
        let f = (a - g) * k.mass;
        let iw = k.inertia * k.omega;
        let t = k.inertia * alpha + k.omega.cross(&iw);
        out += k.jac_velocity.transpose() * f + k.jac_omega.transpose() * t;
    }
    out
}

fn check_newton_euler<M: Model<N>, const N: usize>(p: &M::Params, r: &mut ChaCha8Rng, amp: f64) {
    for _ in 0..200 {
        let q: SVector<f64, N> = random_vector(r, amp);
        let qd: SVector<f64, N> = random_vector(r, 3.0);
        let qdd: SVector<f64, N> = random_vector(r, 10.0);
        let lagrange = M::mass_matrix(p, &q) * qdd + M::bias(p, &q, &qd);
        let ne = newton_euler::<M, N>(p, &q, &qd, &qdd);
        let scale = lagrange.abs().max().max(1.0);
        let e = (lagrange - ne).abs().max() / scale;
        assert!(
            e < 1e-11,
            "{}: Lagrange {lagrange} vs Newton–Euler {ne} (rel {e:e})",
            M::NAME
        );
    }
}

#[test]
fn lagrange_equals_newton_euler() {
    let mut r = rng(10);
    check_newton_euler::<MediumAwp, 5>(&medium_awp(), &mut r, 0.5);
    check_newton_euler::<TumblingBody, 2>(&tumbling(), &mut r, 5.0);
    check_newton_euler::<Chain12, 12>(&chain12(), &mut r, 3.0);
    check_newton_euler::<DoublePendulum, 2>(&double_pendulum(), &mut r, 5.0);
}

fn skew(w: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)
}

/// skew(ω) = Rᵀ·Ṙ, with Ṙ from a central difference along q̇; and the CoG
/// and marker Jacobians and J̇·q̇ terms against finite differences.
fn check_kinematics<M: Model<N>, const N: usize>(p: &M::Params, r: &mut ChaCha8Rng, amp: f64) {
    let eps = 1e-6;
    for _ in 0..50 {
        let q: SVector<f64, N> = random_vector(r, amp);
        let qd: SVector<f64, N> = random_vector(r, 2.0);
        let (qp, qm) = (q + qd * eps, q - qd * eps);
        for b in 0..M::BODIES.len() {
            let k = M::body(p, b, &q, &qd);
            let kp = M::body(p, b, &qp, &qd);
            let km = M::body(p, b, &qm, &qd);
            let rdot = (kp.rotation - km.rotation) / (2.0 * eps);
            let w = k.rotation.transpose() * rdot;
            let e = (w - skew(&k.omega)).abs().max();
            assert!(
                e < 1e-7,
                "{} body {}: RᵀṘ = {w} but ω = {}",
                M::NAME,
                M::BODIES[b],
                k.omega
            );
            let v = (kp.cog - km.cog) / (2.0 * eps);
            assert!((v - k.velocity).norm() < 1e-7 * (1.0 + v.norm()));
            assert!((k.jac_velocity * qd - k.velocity).norm() < 1e-12 * (1.0 + v.norm()));
            assert!((k.jac_omega * qd - k.omega).norm() < 1e-12 * (1.0 + k.omega.norm()));
            // J̇·q̇ = d/dt v at q̈ = 0.
            let a = (kp.velocity - km.velocity) / (2.0 * eps);
            assert!((a - k.acceleration_bias).norm() < 1e-6 * (1.0 + a.norm()));
            let al = (kp.omega - km.omega) / (2.0 * eps);
            assert!((al - k.angular_acceleration_bias).norm() < 1e-6 * (1.0 + al.norm()));
        }
        for m in 0..M::MARKERS.len() {
            let k = M::marker(p, m, &q, &qd);
            for j in 0..N {
                let mut dq = SVector::<f64, N>::zeros();
                dq[j] = eps;
                let col = (M::marker(p, m, &(q + dq), &qd).position
                    - M::marker(p, m, &(q - dq), &qd).position)
                    / (2.0 * eps);
                let e = (col - k.jacobian.column(j)).norm();
                assert!(
                    e < 1e-8 * (1.0 + col.norm()),
                    "{} marker {} ∂r/∂q{j}",
                    M::NAME,
                    M::MARKERS[m]
                );
            }
            assert!((k.jacobian * qd - k.velocity).norm() < 1e-12 * (1.0 + k.velocity.norm()));
            let a = (M::marker(p, m, &qp, &qd).velocity - M::marker(p, m, &qm, &qd).velocity)
                / (2.0 * eps);
            let bias = M::marker_acceleration_bias(p, m, &q, &qd);
            assert!(
                (a - bias).norm() < 1e-6 * (1.0 + a.norm()),
                "{} marker {} J̇q̇",
                M::NAME,
                M::MARKERS[m]
            );
        }
    }
}

#[test]
fn kinematics_against_definitions_and_finite_differences() {
    let mut r = rng(11);
    check_kinematics::<MediumAwp, 5>(&medium_awp(), &mut r, 0.5);
    check_kinematics::<TumblingBody, 2>(&tumbling(), &mut r, 5.0);
    check_kinematics::<Chain12, 12>(&chain12(), &mut r, 3.0);
}

/// T = ½·q̇ᵀ·M·q̇ and h(q, 0) = ∂V/∂q.
fn check_energies<M: Model<N>, const N: usize>(p: &M::Params, r: &mut ChaCha8Rng, amp: f64) {
    let eps = 1e-6;
    for _ in 0..100 {
        let q: SVector<f64, N> = random_vector(r, amp);
        let qd: SVector<f64, N> = random_vector(r, 3.0);
        let t = M::kinetic_energy(p, &q, &qd);
        let quad = 0.5 * (qd.transpose() * M::mass_matrix(p, &q) * qd)[0];
        assert!(
            (t - quad).abs() <= 1e-12 * t.abs().max(1.0),
            "{}: T {t} vs ½q̇ᵀMq̇ {quad}",
            M::NAME
        );
        let h0 = M::bias(p, &q, &SVector::zeros());
        for j in 0..N {
            let mut dq = SVector::<f64, N>::zeros();
            dq[j] = eps;
            let v = M::potential_energy(p, &q);
            let dv = (M::potential_energy(p, &(q + dq)) - M::potential_energy(p, &(q - dq)))
                / (2.0 * eps);
            // Truncation O(eps²) plus the rounding of V over eps.
            let tol = 1e-6 * (1.0 + dv.abs()) + 8.0 * f64::EPSILON * v.abs() / eps;
            assert!(
                (dv - h0[j]).abs() <= tol,
                "{}: ∂V/∂q{j} {dv} vs h {}",
                M::NAME,
                h0[j]
            );
        }
    }
}

#[test]
fn energies_consistent_with_mass_matrix_and_gravity_terms() {
    let mut r = rng(12);
    check_energies::<MediumAwp, 5>(&medium_awp(), &mut r, 0.5);
    check_energies::<TumblingBody, 2>(&tumbling(), &mut r, 5.0);
    check_energies::<Chain12, 12>(&chain12(), &mut r, 3.0);
}

#[test]
fn joint_frames_of_the_reference_machine() {
    // Pivot = r_sm + R_sm·p, axis = R_sm·x (SPEC §2); the axle's origin is
    // at the pivot, so its CoG is pivot + R_axle·c.
    let p = medium_awp();
    let mut r = rng(13);
    for _ in 0..50 {
        let q: SVector<f64, 5> = random_vector(&mut r, 0.5);
        let qd: SVector<f64, 5> = random_vector(&mut r, 1.0);
        let sm = MediumAwp::body_sm(&p, &q, &qd);
        for (j, (axle, pivot, cog)) in [
            (MediumAwp::body_fa(&p, &q, &qd), p.fa.pivot, p.fa.cog),
            (MediumAwp::body_ra(&p, &q, &qd), p.ra.pivot, p.ra.cog),
        ]
        .into_iter()
        .enumerate()
        {
            let f = MediumAwp::joint(&p, j, &q);
            let want = sm.cog + sm.rotation * Vector3::from(pivot);
            assert!((f.pivot - want).norm() < 1e-14);
            assert!((f.axis - sm.rotation.column(0)).norm() < 1e-14);
            assert!((f.parent_rotation - sm.rotation).norm() < 1e-14);
            let c = f.pivot + axle.rotation * Vector3::from(cog);
            assert!((c - axle.cog).norm() < 1e-14);
            // Rotation about the pin axis only: R_smᵀ·R_axle = Rx(alpha).
            let rel = sm.rotation.transpose() * axle.rotation;
            let a = q[3 + j];
            let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos());
            assert!((rel - rx).norm() < 1e-14);
        }
    }
}

/// The fused `dynamics` function computes what the separate ones do.
fn check_fused<M: Model<N>, const N: usize>(p: &M::Params, r: &mut ChaCha8Rng) {
    for _ in 0..50 {
        let q: SVector<f64, N> = random_vector(r, 1.0);
        let qd: SVector<f64, N> = random_vector(r, 2.0);
        let mut markers: Vec<_> = (0..M::MARKERS.len())
            .map(|m| M::marker(p, m, &q, &qd))
            .collect();
        let separate = markers.clone();
        let (m, h) = M::dynamics(p, &q, &qd, &mut markers);
        assert!((m - M::mass_matrix(p, &q)).abs().max() <= 1e-12 * m.abs().max());
        assert!((h - M::bias(p, &q, &qd)).abs().max() <= 1e-12 * h.abs().max().max(1.0));
        for (a, b) in markers.iter().zip(&separate) {
            assert!((a.position - b.position).norm() <= 1e-14 * (1.0 + b.position.norm()));
            assert!((a.velocity - b.velocity).norm() <= 1e-13 * (1.0 + b.velocity.norm()));
            assert!(
                (a.jacobian - b.jacobian).abs().max() <= 1e-14 * (1.0 + b.jacobian.abs().max())
            );
        }
    }
}

#[test]
fn fused_dynamics_matches_the_separate_functions() {
    let mut r = rng(14);
    check_fused::<MediumAwp, 5>(&medium_awp(), &mut r);
    check_fused::<Chain12, 12>(&chain12(), &mut r);
    check_fused::<TumblingBody, 2>(&tumbling(), &mut r);
}

//! Properties every model must have: a symmetric positive definite mass
//! matrix at every state, and conservation of T + V without forces.

use awp_runtime::Model;
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};
use nalgebra::{SMatrix, SVector, Vector3};
use proptest::prelude::*;
use tests::test_models::*;
use tests::{free_acceleration, random_vector, rk4_step, rng};

fn spd<const N: usize>(m: &SMatrix<f64, N, N>) -> Result<(), String> {
    if m != &m.transpose() {
        return Err(format!("not symmetric: {m}"));
    }
    // Cholesky succeeds exactly for symmetric positive definite matrices;
    // also ask for a pivot that is not negligible.
    let l = m
        .cholesky()
        .ok_or_else(|| format!("not positive definite: {m}"))?
        .unpack();
    let d = l.diagonal();
    if d.min() <= 1e-8 * d.max() {
        return Err(format!("nearly singular: Cholesky diagonal {d}"));
    }
    Ok(())
}

fn params_medium() -> MediumAwpParams {
    serde_json::from_str(MEDIUM_AWP_JSON).unwrap()
}

fn vec_strategy<const N: usize>(a: f64) -> impl Strategy<Value = SVector<f64, N>> {
    prop::collection::vec(-a..a, N).prop_map(|v| SVector::<f64, N>::from_column_slice(&v))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn mass_matrix_spd_medium_awp(q in vec_strategy::<5>(1.5)) {
        prop_assert!(spd(&MediumAwp::mass_matrix(&params_medium(), &q)).is_ok());
    }

    #[test]
    fn mass_matrix_spd_pendulums(q in vec_strategy::<2>(10.0), m in 0.01..10.0f64, l in 0.01..5.0f64) {
        let p = PendulumParams { model: None, m, l, J: 0.0, g: 9.81 };
        prop_assert!(spd(&Pendulum::mass_matrix(&p, &SVector::<f64, 1>::new(q[0]))).is_ok());
        let p = DoublePendulumParams { model: None, m1: m, m2: 2.0 * m, l1: l, l2: 0.5 * l, g: 9.81 };
        prop_assert!(spd(&DoublePendulum::mass_matrix(&p, &q)).is_ok());
        let p = CartPendulumParams { model: None, cart_mass: 3.0 * m, m, l, g: 9.81 };
        prop_assert!(spd(&CartPendulum::mass_matrix(&p, &q)).is_ok());
    }

    #[test]
    fn mass_matrix_spd_bar_and_body(q in vec_strategy::<2>(10.0)) {
        let p = BounceBarParams {
            model: None,
            bar: BounceBarParamsBar { m: 900.0, J: 1200.0, a: 1.2, b: 1.5 },
            g: 9.81,
        };
        prop_assert!(spd(&BounceBar::mass_matrix(&p, &q)).is_ok());
        let p = TumblingBodyParams {
            model: None,
            m: 3.0,
            inertia: [[2.0, -0.3, 0.2], [-0.3, 1.5, 0.1], [0.2, 0.1, 1.8]],
            c: [0.2, -0.4, 0.3],
            g: 9.81,
        };
        prop_assert!(spd(&TumblingBody::mass_matrix(&p, &q)).is_ok());
    }

    #[test]
    fn mass_matrix_spd_chain12(q in vec_strategy::<12>(3.2)) {
        let p = Chain12Params { model: None, m: 1.0, l: 0.5, J: 0.02, g: 9.81 };
        prop_assert!(spd(&Chain12::mass_matrix(&p, &q)).is_ok());
    }
}

/// Integrates with RK4 and returns the largest |ΔE| relative to the
/// energies' scale, for generalised forces `force(q, q̇)` that derive from
/// the extra potential `extra_v(q)`.
fn energy_drift<M: Model<N>, const N: usize>(
    p: &M::Params,
    mut q: SVector<f64, N>,
    mut qd: SVector<f64, N>,
    t_end: f64,
    dt: f64,
    force: impl Fn(&SVector<f64, N>) -> SVector<f64, N>,
    extra_v: impl Fn(&SVector<f64, N>) -> f64,
) -> f64 {
    let energy = |q: &SVector<f64, N>, qd: &SVector<f64, N>| {
        let t = M::kinetic_energy(p, q, qd);
        let v = M::potential_energy(p, q) + extra_v(q);
        (t + v, t.abs() + v.abs())
    };
    let (e0, mut scale) = energy(&q, &qd);
    let mut worst: f64 = 0.0;
    let steps = (t_end / dt).round() as usize;
    for _ in 0..steps {
        rk4_step(&mut q, &mut qd, dt, |q, qd| {
            free_acceleration::<M, N>(p, q, qd, &force(q))
        });
        let (e, s) = energy(&q, &qd);
        scale = scale.max(s);
        worst = worst.max((e - e0).abs());
    }
    worst / scale
}

const DRIFT: f64 = 1e-9;

#[test]
fn energy_is_conserved_pendulums() {
    let mut r = rng(20);
    let none2 = |_: &SVector<f64, 2>| SVector::<f64, 2>::zeros();
    let p = PendulumParams {
        model: None,
        m: 2.0,
        l: 1.1,
        J: 0.3,
        g: 9.81,
    };
    let d = energy_drift::<Pendulum, 1>(
        &p,
        SVector::<f64, 1>::new(2.5),
        SVector::<f64, 1>::new(1.0),
        1.0,
        1e-4,
        |_| SVector::zeros(),
        |_| 0.0,
    );
    assert!(d < DRIFT, "pendulum drift {d:e}");
    let p = DoublePendulumParams {
        model: None,
        m1: 1.0,
        m2: 2.0,
        l1: 1.0,
        l2: 0.7,
        g: 9.81,
    };
    let d = energy_drift::<DoublePendulum, 2>(
        &p,
        random_vector(&mut r, 2.0),
        random_vector(&mut r, 2.0),
        1.0,
        1e-4,
        none2,
        |_| 0.0,
    );
    assert!(d < DRIFT, "double pendulum drift {d:e}");
    let p = CartPendulumParams {
        model: None,
        cart_mass: 5.0,
        m: 1.0,
        l: 0.8,
        g: 9.81,
    };
    let d = energy_drift::<CartPendulum, 2>(
        &p,
        random_vector(&mut r, 2.0),
        random_vector(&mut r, 2.0),
        1.0,
        1e-4,
        none2,
        |_| 0.0,
    );
    assert!(d < DRIFT, "cart-pendulum drift {d:e}");
}

#[test]
fn energy_is_conserved_bar_on_two_springs() {
    // Springs of stiffness k under the front and rear points, acting
    // through the marker Jacobians: Q = Jᵀ·F, F = (0, −k·y, 0).
    let p = BounceBarParams {
        model: None,
        bar: BounceBarParamsBar {
            m: 900.0,
            J: 1200.0,
            a: 1.2,
            b: 1.5,
        },
        g: 9.81,
    };
    let (kf, kr) = (4.0e4, 5.5e4);
    let force = |q: &SVector<f64, 2>| {
        let z = SVector::<f64, 2>::zeros();
        let f = BounceBar::marker_front(&p, q, &z);
        let r = BounceBar::marker_rear(&p, q, &z);
        f.jacobian.transpose() * Vector3::new(0.0, -kf * f.position[1], 0.0)
            + r.jacobian.transpose() * Vector3::new(0.0, -kr * r.position[1], 0.0)
    };
    let extra_v = |q: &SVector<f64, 2>| {
        let z = SVector::<f64, 2>::zeros();
        let yf = BounceBar::marker_front(&p, q, &z).position[1];
        let yr = BounceBar::marker_rear(&p, q, &z).position[1];
        0.5 * kf * yf * yf + 0.5 * kr * yr * yr
    };
    let d = energy_drift::<BounceBar, 2>(
        &p,
        SVector::<f64, 2>::new(0.05, 0.02),
        SVector::<f64, 2>::new(-0.3, 0.1),
        2.0,
        1e-4,
        force,
        extra_v,
    );
    assert!(d < DRIFT, "bounce–pitch bar drift {d:e}");
}

#[test]
fn energy_is_conserved_rigid_bodies() {
    let mut r = rng(21);
    let p = TumblingBodyParams {
        model: None,
        m: 3.0,
        inertia: [[2.0, -0.3, 0.2], [-0.3, 1.5, 0.1], [0.2, 0.1, 1.8]],
        c: [0.2, -0.4, 0.3],
        g: 9.81,
    };
    let d = energy_drift::<TumblingBody, 2>(
        &p,
        random_vector(&mut r, 2.0),
        random_vector(&mut r, 2.0),
        1.0,
        1e-4,
        |_| SVector::zeros(),
        |_| 0.0,
    );
    assert!(d < DRIFT, "tumbling body drift {d:e}");
    // The reference machine without tyres: a free fall with the axles
    // swinging on their pins.
    let d = energy_drift::<MediumAwp, 5>(
        &params_medium(),
        random_vector(&mut r, 0.3),
        random_vector(&mut r, 1.0),
        0.5,
        1e-4,
        |_| SVector::zeros(),
        |_| 0.0,
    );
    assert!(d < DRIFT, "medium_awp drift {d:e}");
    let p = Chain12Params {
        model: None,
        m: 1.0,
        l: 0.5,
        J: 0.02,
        g: 9.81,
    };
    let d = energy_drift::<Chain12, 12>(
        &p,
        random_vector(&mut r, 0.5),
        random_vector(&mut r, 0.5),
        0.1,
        1e-4,
        |_| SVector::zeros(),
        |_| 0.0,
    );
    assert!(d < DRIFT, "12-link chain drift {d:e}");
}

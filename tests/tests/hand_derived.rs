//! Generated M(q) and h(q, q̇) against hand derivations, at many seeded
//! random states (relative error ≤ 1e-12).

use nalgebra::{Matrix2, Matrix3, SMatrix, SVector, Vector2, Vector3};
use rand::Rng;
use tests::test_models::*;
use tests::{random_vector, relative_error, rng};

const STATES: usize = 500;
const TOL: f64 = 1e-12;

fn check<const N: usize>(
    what: &str,
    got_m: SMatrix<f64, N, N>,
    want_m: SMatrix<f64, N, N>,
    got_h: SVector<f64, N>,
    want_h: SVector<f64, N>,
) {
    let em = relative_error(&got_m, &want_m);
    let eh = relative_error(&got_h, &want_h);
    assert!(
        em <= TOL,
        "{what}: M relative error {em:e}\n got {got_m}\nwant {want_m}"
    );
    assert!(
        eh <= TOL,
        "{what}: h relative error {eh:e}\n got {got_h}\nwant {want_h}"
    );
}

#[test]
fn planar_pendulum() {
    let mut r = rng(1);
    for _ in 0..STATES {
        let p = PendulumParams {
            model: None,
            m: r.gen_range(0.1..10.0),
            l: r.gen_range(0.1..3.0),
            J: r.gen_range(0.0..2.0),
            g: 9.81,
        };
        let q: SVector<f64, 1> = random_vector(&mut r, 7.0);
        let qd: SVector<f64, 1> = random_vector(&mut r, 5.0);
        // T = ½ (m l² + J) θ̇², V = −m g l cos θ.
        let m = SMatrix::<f64, 1, 1>::new(p.m * p.l * p.l + p.J);
        let h = SVector::<f64, 1>::new(p.m * p.g * p.l * q[0].sin());
        check(
            "pendulum",
            Pendulum::mass_matrix(&p, &q),
            m,
            Pendulum::bias(&p, &q, &qd),
            h,
        );
    }
}

#[test]
fn double_pendulum() {
    let mut r = rng(2);
    for _ in 0..STATES {
        let p = DoublePendulumParams {
            model: None,
            m1: r.gen_range(0.1..10.0),
            m2: r.gen_range(0.1..10.0),
            l1: r.gen_range(0.1..3.0),
            l2: r.gen_range(0.1..3.0),
            g: 9.81,
        };
        let q: SVector<f64, 2> = random_vector(&mut r, 7.0);
        let qd: SVector<f64, 2> = random_vector(&mut r, 5.0);
        let (t1, t2) = (q[0], q[1]);
        let (w1, w2) = (qd[0], qd[1]);
        let (m1, m2, l1, l2, g) = (p.m1, p.m2, p.l1, p.l2, p.g);
        // Relative second angle: the textbook result.
        let m = Matrix2::new(
            (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * t2.cos(),
            m2 * l2 * l2 + m2 * l1 * l2 * t2.cos(),
            m2 * l2 * l2 + m2 * l1 * l2 * t2.cos(),
            m2 * l2 * l2,
        );
        let h = Vector2::new(
            -m2 * l1 * l2 * t2.sin() * (2.0 * w1 * w2 + w2 * w2)
                + (m1 + m2) * g * l1 * t1.sin()
                + m2 * g * l2 * (t1 + t2).sin(),
            m2 * l1 * l2 * t2.sin() * w1 * w1 + m2 * g * l2 * (t1 + t2).sin(),
        );
        check(
            "double pendulum",
            DoublePendulum::mass_matrix(&p, &q),
            m,
            DoublePendulum::bias(&p, &q, &qd),
            h,
        );
    }
}

#[test]
fn cart_pendulum() {
    let mut r = rng(3);
    for _ in 0..STATES {
        let p = CartPendulumParams {
            model: None,
            cart_mass: r.gen_range(0.1..50.0),
            m: r.gen_range(0.1..10.0),
            l: r.gen_range(0.1..3.0),
            g: 9.81,
        };
        let q: SVector<f64, 2> = random_vector(&mut r, 7.0);
        let qd: SVector<f64, 2> = random_vector(&mut r, 5.0);
        let (th, w) = (q[1], qd[1]);
        let (mc, m, l, g) = (p.cart_mass, p.m, p.l, p.g);
        let mm = Matrix2::new(mc + m, m * l * th.cos(), m * l * th.cos(), m * l * l);
        let h = Vector2::new(-m * l * th.sin() * w * w, m * g * l * th.sin());
        check(
            "cart-pendulum",
            CartPendulum::mass_matrix(&p, &q),
            mm,
            CartPendulum::bias(&p, &q, &qd),
            h,
        );
    }
}

#[test]
fn bounce_pitch_bar() {
    let mut r = rng(4);
    for _ in 0..STATES {
        let p = BounceBarParams {
            model: None,
            bar: BounceBarParamsBar {
                m: r.gen_range(1.0..1000.0),
                J: r.gen_range(1.0..1000.0),
                a: r.gen_range(0.1..3.0),
                b: r.gen_range(0.1..3.0),
            },
            g: 9.81,
        };
        let q: SVector<f64, 2> = random_vector(&mut r, 1.0);
        let qd: SVector<f64, 2> = random_vector(&mut r, 5.0);
        let m = Matrix2::new(p.bar.m, 0.0, 0.0, p.bar.J);
        let h = Vector2::new(p.bar.m * p.g, 0.0);
        check(
            "bounce-pitch bar",
            BounceBar::mass_matrix(&p, &q),
            m,
            BounceBar::bias(&p, &q, &qd),
            h,
        );
        // The spring attachment points: y = z ± a·sin θ, ∂y/∂(z, θ) = (1, ±a cos θ).
        let f = BounceBar::marker_front(&p, &q, &qd);
        let want = Vector3::new(p.bar.a * q[1].cos(), q[0] + p.bar.a * q[1].sin(), 0.0);
        assert!((f.position - want).norm() <= 1e-14 * (1.0 + want.norm()));
        let jy = Vector2::new(f.jacobian[(1, 0)], f.jacobian[(1, 1)]);
        assert!((jy - Vector2::new(1.0, p.bar.a * q[1].cos())).norm() <= 1e-14);
        let rr = BounceBar::marker_rear(&p, &q, &qd);
        assert!((rr.jacobian[(1, 1)] + p.bar.b * q[1].cos()).abs() <= 1e-14);
    }
}

/// Rz(a)·Rx(b), as SPEC §1 writes the elementary rotations.
fn rz(a: f64) -> Matrix3<f64> {
    Matrix3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0)
}
fn rx(a: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos())
}
fn drz(a: f64) -> Matrix3<f64> {
    Matrix3::new(
        -a.sin(),
        -a.cos(),
        0.0,
        a.cos(),
        -a.sin(),
        0.0,
        0.0,
        0.0,
        0.0,
    )
}
fn drx(a: f64) -> Matrix3<f64> {
    Matrix3::new(
        0.0,
        0.0,
        0.0,
        0.0,
        -a.sin(),
        -a.cos(),
        0.0,
        a.cos(),
        -a.sin(),
    )
}

#[test]
fn rigid_body_with_full_inertia_turned_twice() {
    let mut r = rng(5);
    for _ in 0..STATES {
        // A random symmetric positive definite inertia with products.
        let a = Matrix3::from_fn(|_, _| r.gen_range(-1.0..1.0));
        let i = a * a.transpose() + Matrix3::identity() * 0.5;
        let c = Vector3::new(
            r.gen_range(-1.0..1.0),
            r.gen_range(-1.0..1.0),
            r.gen_range(-1.0..1.0),
        );
        let p = TumblingBodyParams {
            model: None,
            m: r.gen_range(0.5..20.0),
            inertia: [
                [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
                [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
                [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
            ],
            c: [c[0], c[1], c[2]],
            g: 9.81,
        };
        let q: SVector<f64, 2> = random_vector(&mut r, 7.0);
        let qd: SVector<f64, 2> = random_vector(&mut r, 5.0);
        let (ya, xb) = (q[0], q[1]);
        // Translational Jacobian of r = Rz(a)·Rx(b)·c.
        let mut jv = SMatrix::<f64, 3, 2>::zeros();
        jv.set_column(0, &(drz(ya) * rx(xb) * c));
        jv.set_column(1, &(rz(ya) * drx(xb) * c));
        // Angular velocity in body axes: ω = Rx(b)ᵀ·(0, 0, ȧ) + (ḃ, 0, 0).
        let mut jw = SMatrix::<f64, 3, 2>::zeros();
        jw.set_column(0, &(rx(xb).transpose() * Vector3::z()));
        jw.set_column(1, &Vector3::x());
        let want = jv.transpose() * jv * p.m + jw.transpose() * i * jw;
        let got = TumblingBody::mass_matrix(&p, &q);
        let e = relative_error(&got, &want);
        assert!(e <= TOL, "M relative error {e:e}\n got {got}\nwant {want}");
        let _ = qd;
    }
}

//! The exact Jacobians against central finite differences of the
//! non-linear model, for every shipped machine at random states: the
//! generated ∂M/∂q, ∂h/∂q, ∂h/∂q̇ and ∂J/∂q of the markers, each element's
//! analytic ∂Q/∂q, ∂Q/∂q̇ (in the branch the state is in), and the
//! assembled ∂q̈/∂q, ∂q̈/∂q̇. Finite differences are only this oracle.

use awp_runtime::{Machine, Model, State, System};
use nalgebra::{SMatrix, SVector};

/// Central differences with this step (relative to max(1, |x|)).
const STEP: f64 = 1e-6;
/// Agreement of a Jacobian with its differences, relative to the largest
/// entry of the matrix (the differences' truncation and rounding).
const AGREEMENT: f64 = 1e-5;
/// States checked per machine.
const STATES: usize = 6;

/// d f(x)/dx by central differences, column k for x_k.
fn differences<const N: usize, const R: usize>(
    x: &SVector<f64, N>,
    mut f: impl FnMut(&SVector<f64, N>) -> SVector<f64, R>,
) -> SMatrix<f64, R, N> {
    let mut d = SMatrix::<f64, R, N>::zeros();
    for k in 0..N {
        let h = STEP * x[k].abs().max(1.0);
        let (mut a, mut b) = (*x, *x);
        a[k] += h;
        b[k] -= h;
        d.set_column(k, &((f(&a) - f(&b)) / (2.0 * h)));
    }
    d
}

fn assert_close<const R: usize, const C: usize>(
    what: &str,
    exact: &SMatrix<f64, R, C>,
    fd: &SMatrix<f64, R, C>,
) {
    let scale = fd.abs().max().max(exact.abs().max()).max(1e-9);
    let err = (exact - fd).abs().max() / scale;
    assert!(
        err < AGREEMENT,
        "{what}: exact and central differences differ by {err:e} of the largest entry\nexact {exact}\ndifferences {fd}"
    );
}

/// Checks one machine at states around its design pose.
fn check<M: Machine<N>, const N: usize>() {
    check_system(&System::<M, N>::for_machine(tests::machine_params::<M, N>()).unwrap());
}

/// Checks one system (its model and its elements) at states around the
/// design pose.
fn check_system<M: Model<N>, const N: usize>(sys: &System<M, N>) {
    let p = &sys.params;
    let mut rng = tests::rng(11);
    let mut ws = sys.workspace();
    for s in 0..STATES {
        // Small and large excursions: tyres off and on the road, the
        // stops in their free play and pressed.
        let q = tests::random_vector::<N>(&mut rng, if s % 2 == 0 { 0.05 } else { 0.2 });
        let qd = tests::random_vector::<N>(&mut rng, 0.5);
        let x = State { q, qd };
        let t = 1.0 + 0.3 * s as f64;
        let mode = sys.mode_at(&mut ws, t, &x, false);
        let name = |what: &str| format!("{} state {s}: {what}", M::NAME);

        // The generated derivatives of M, h and the markers' Jacobians.
        let d = M::equation_jacobians(p, &q, &qd);
        for k in 0..N {
            let h = STEP * q[k].abs().max(1.0);
            let (mut a, mut b) = (q, q);
            a[k] += h;
            b[k] -= h;
            let fd = (M::mass_matrix(p, &a) - M::mass_matrix(p, &b)) / (2.0 * h);
            assert_close(&name(&format!("∂M/∂q_{k}")), &d.mass_matrix[k], &fd);
        }
        let fd = differences(&q, |q| M::bias(p, q, &qd));
        assert_close(&name("∂h/∂q"), &d.bias_q, &fd);
        let fd = differences(&qd, |qd| M::bias(p, &q, qd));
        assert_close(&name("∂h/∂q̇"), &d.bias_qd, &fd);
        let mut dj = vec![[SMatrix::<f64, 3, N>::zeros(); N]; M::MARKERS.len()];
        M::marker_jacobian_derivatives(p, &q, &mut dj);
        for (m, djm) in dj.iter().enumerate() {
            for k in 0..N {
                let h = STEP * q[k].abs().max(1.0);
                let (mut a, mut b) = (q, q);
                a[k] += h;
                b[k] -= h;
                let fd = (M::marker(p, m, &a, &qd).jacobian - M::marker(p, m, &b, &qd).jacobian)
                    / (2.0 * h);
                assert_close(&name(&format!("∂J/∂q_{k} of marker {m}")), &djm[k], &fd);
            }
        }

        // The elements' ∂Q/∂q, ∂Q/∂q̇ in the branches `mode`.
        let (dq, dqd) = sys.force_jacobians(&mut ws, t, &x, &mode);
        let mut forces = |x: &State<N>| sys.generalized_forces(&mut ws, t, x, &mode).unwrap();
        let fd = differences(&q, |q| forces(&State { q: *q, qd }));
        assert_close(&name("∂Q/∂q"), &dq, &fd);
        let fd = differences(&qd, |qd| forces(&State { q, qd: *qd }));
        assert_close(&name("∂Q/∂q̇"), &dqd, &fd);

        // The assembled ∂q̈/∂q, ∂q̈/∂q̇.
        let (aq, aqd) = sys.acceleration_jacobians(&mut ws, t, &x, &mode).unwrap();
        let mut accel = |x: &State<N>| sys.acceleration(&mut ws, t, x, &mode).unwrap();
        let fd = differences(&q, |q| accel(&State { q: *q, qd }));
        assert_close(&name("∂q̈/∂q"), &aq, &fd);
        let fd = differences(&qd, |qd| accel(&State { q, qd: *qd }));
        assert_close(&name("∂q̈/∂q̇"), &aqd, &fd);
    }
}

#[test]
fn exact_jacobians_of_every_machine_match_central_differences() {
    tests::check_every_machine!(check);
}

#[test]
fn the_linearisation_is_that_of_the_non_linear_model_at_its_equilibrium() {
    // K = ∂(h − Q)/∂q and C = ∂(h − Q)/∂q̇ at the reference machine's
    // static equilibrium, against central differences with the branches of
    // the state of rest frozen.
    use awp_runtime::equilibrium::static_equilibrium;
    use awp_runtime::linear::linearize;
    let sys = tests::reference_system();
    let eq = static_equilibrium(&sys, 0.0, SVector::zeros()).unwrap();
    let lin = linearize(&sys, 0.0, &eq.q).unwrap();
    let mut ws = sys.workspace();
    let rest = State {
        q: eq.q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(&mut ws, 0.0, &rest, true);
    let p = sys.params.clone();
    let mut h_minus_q = |x: &State<5>| {
        models::MediumAwp::bias(&p, &x.q, &x.qd)
            - sys.generalized_forces(&mut ws, 0.0, x, &mode).unwrap()
    };
    let k = differences(&eq.q, |q| {
        h_minus_q(&State {
            q: *q,
            qd: SVector::zeros(),
        })
    });
    let c = differences(&SVector::<f64, 5>::zeros(), |qd| {
        h_minus_q(&State { q: eq.q, qd: *qd })
    });
    let fixed = |d: &nalgebra::DMatrix<f64>| SMatrix::<f64, 5, 5>::from_iterator(d.iter().copied());
    assert_close("K", &fixed(&lin.stiffness), &k);
    assert_close("C", &fixed(&lin.damping), &c);
    assert_eq!(fixed(&lin.mass), models::MediumAwp::mass_matrix(&p, &eq.q));
}

#[test]
fn every_kind_of_force_law_has_exact_derivatives() {
    // The reference machine with one of each element the shipped machines
    // do not use: a spring between an axle's wheel centre and the other
    // axle's, a tension/compression cylinder across the axles, a torsional
    // spring on the roll, and a time-varying external force.
    use awp_runtime::elements::{Cylinder, Element, ExternalForce, Spring, TorsionalSpring};
    use models::MediumAwp;
    use std::sync::Arc;
    let base = tests::reference_system();
    let mut elements: Vec<Element<5>> = base.other_elements().to_vec();
    elements.push(Arc::new(Spring {
        channel: "F_spring".into(),
        marker_a: MediumAwp::W_FL,
        marker_b: MediumAwp::W_RR,
        free_length: 3.0,
        stiffness: 2e5,
        damping: 3e3,
    }));
    elements.push(Arc::new(Cylinder {
        channel: "F_cyl".into(),
        marker_a: MediumAwp::W_FR,
        marker_b: MediumAwp::W_RL,
        free_length: 3.2,
        compression_stiffness: 4e6,
        tension_stiffness: 1e6,
        damping: 5e3,
    }));
    elements.push(Arc::new(TorsionalSpring {
        channel: "M_roll".into(),
        coordinate: MediumAwp::PHI,
        free_angle: 0.01,
        stiffness: 1e5,
        damping: 2e3,
    }));
    elements.push(Arc::new(ExternalForce {
        channel: "F_push".into(),
        marker: MediumAwp::W_FL,
        force: Arc::new(|t: f64| nalgebra::Vector3::new(1e3 * t.sin(), -2e3, 5e2 * t)),
    }));
    let sys = System::<MediumAwp, 5>::new(
        base.params.clone(),
        base.wheels.clone(),
        elements,
        base.road.clone(),
    )
    .unwrap();
    check_system(&sys);
}

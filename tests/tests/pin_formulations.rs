//! The generated pin reactions (Newton–Euler derived once, the bodies'
//! accelerations as expressions of q̈) against the recursion at run time
//! over the bodies' kinematics: two formulations of the same equations,
//! for every machine and a chain of twelve links (whose joints hang on
//! one another, so that a joint's moment on its parent shows) at random
//! states, accelerations and loads: the identity holds for any of them,
//! not only those of the equations of motion.

use awp_runtime::pins::recursive_pin_reactions;
use awp_runtime::{ElementLoads, Machine, Model, PinReaction};
use nalgebra::{SVector, Vector3};
use tests::test_models::{Chain12, Chain12Params};

/// States checked per machine.
const STATES: usize = 50;
/// Coordinates (m, rad), rates and accelerations up to this: far from
/// the design pose as well as near it.
const EXCURSION: f64 = 0.5;
/// Loads up to this many N (forces) and N·m (moments about the origin,
/// and about the joints' axes).
const LOAD: f64 = 5e4;
/// Agreement relative to the largest component of the case: only
/// rounding separates the formulations.
const AGREEMENT: f64 = 1e-11;

/// `k` random vectors of loads.
fn loads(rng: &mut rand_chacha::ChaCha8Rng, k: usize) -> Vec<Vector3<f64>> {
    (0..k).map(|_| tests::random_vector(rng, LOAD)).collect()
}

fn check_machine<M: Machine<N>, const N: usize>() {
    check::<M, N>(&tests::machine_params::<M, N>());
}

fn check<M: Model<N>, const N: usize>(p: &M::Params) {
    let mut rng = tests::rng(0x91e5);
    let (nb, nj) = (M::BODIES.len(), M::JOINTS.len());
    for k in 0..STATES {
        let q: SVector<f64, N> = tests::random_vector(&mut rng, EXCURSION);
        let qd: SVector<f64, N> = tests::random_vector(&mut rng, EXCURSION);
        let qdd: SVector<f64, N> = tests::random_vector(&mut rng, 10.0 * EXCURSION);
        let force = loads(&mut rng, nb);
        let moment = loads(&mut rng, nb);
        let joint_moment: Vec<f64> = (0..nj)
            .map(|_| tests::random_vector::<1>(&mut rng, LOAD)[0])
            .collect();
        let zero = PinReaction {
            force: Vector3::zeros(),
            moment: Vector3::zeros(),
        };
        let mut generated = vec![zero; nj];
        let loads = ElementLoads {
            force: &force,
            moment: &moment,
            joint_moment: &joint_moment,
        };
        M::pin_reactions(p, &q, &qd, &qdd, &loads, &mut generated);
        let mut portable = vec![zero; nj];
        M::pin_reactions_portable(p, &q, &qd, &qdd, &loads, &mut portable);
        assert_eq!(
            format!("{generated:?}"),
            format!("{portable:?}"),
            "{} at state {k}: the dispatched build against the portable one, bit for bit",
            M::NAME
        );
        let recursive = recursive_pin_reactions::<M, N>(p, &q, &qd, &qdd, &loads);
        let components = |r: &[PinReaction]| -> Vec<f64> {
            r.iter()
                .flat_map(|x| x.force.iter().chain(x.moment.iter()).copied())
                .collect()
        };
        let (a, b) = (components(&generated), components(&recursive));
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert!(
                (x - y).abs() <= AGREEMENT * scale,
                "{} at state {k}, component {i} (joint {}): generated {x}, recursion {y}, scale {scale}",
                M::NAME,
                i / 6
            );
        }
    }
}

#[test]
fn every_machines_generated_pin_reactions_equal_the_recursion() {
    tests::check_every_machine!(check_machine);
}

#[test]
fn a_chains_generated_pin_reactions_equal_the_recursion() {
    let p = Chain12Params {
        model: None,
        m: 3.0,
        l: 0.7,
        J: 0.4,
        g: 9.81,
    };
    check::<Chain12, 12>(&p);
}

/// The loads enter with their physical sign, independently of the
/// recursion: at rest, 1 kN up on the front axle takes 1 kN off the
/// upward force the front pin gives it, and nothing off the rear pin.
#[test]
fn the_loads_enter_the_generated_reactions() {
    type M = models::MediumAwp;
    let p = tests::machine_params::<M, 5>();
    let z = SVector::<f64, 5>::zeros();
    let nb = <M as awp_runtime::Model<5>>::BODIES.len();
    let zero = PinReaction {
        force: Vector3::zeros(),
        moment: Vector3::zeros(),
    };
    let run = |force: &[Vector3<f64>], moment: &[Vector3<f64>], tau: &[f64]| {
        let mut out = vec![zero; 2];
        let loads = ElementLoads {
            force,
            moment,
            joint_moment: tau,
        };
        <M as awp_runtime::Model<5>>::pin_reactions(&p, &z, &z, &z, &loads, &mut out);
        out
    };
    let none = run(
        &vec![Vector3::zeros(); nb],
        &vec![Vector3::zeros(); nb],
        &[0.0, 0.0],
    );
    // A vertical force of 1 kN on the front axle (body 1) at its CoG's
    // height above the origin: the front pin carries it, the rear not.
    let mut force = vec![Vector3::zeros(); nb];
    force[1] = Vector3::new(0.0, 1e3, 0.0);
    let loaded = run(&force, &vec![Vector3::zeros(); nb], &[0.0, 0.0]);
    let df = loaded[0].force - none[0].force;
    assert!((df.y + 1e3).abs() < 1e-6, "front pin force change {df}");
    assert!((loaded[1].force - none[1].force).norm() < 1e-6);
}

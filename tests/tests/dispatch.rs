//! The generated functions that run a version compiled for the processor
//! at hand (AVX on x86-64: `dynamics`, `markers`; `pin_reactions` in
//! `pin_formulations.rs`) give the results of the
//! version built for every processor, bit for bit, for every machine at
//! random states: the same operations in the same order, only encoded
//! differently.

use awp_runtime::{Machine, MarkerKinematics};
use nalgebra::SVector;

/// States checked per machine.
const STATES: usize = 50;
/// Coordinates (m, rad) and rates (m/s, rad/s) of the states up to this:
/// far from the design pose as well as near it.
const EXCURSION: f64 = 0.5;

fn check<M: Machine<N>, const N: usize>() {
    let p = tests::machine_params::<M, N>();
    let mut rng = tests::rng(0x5eed_d15a);
    let zero = MarkerKinematics {
        position: nalgebra::Vector3::zeros(),
        velocity: nalgebra::Vector3::zeros(),
        jacobian: nalgebra::SMatrix::zeros(),
    };
    let markers = || vec![zero; M::MARKERS.len()];
    for k in 0..STATES {
        let q: SVector<f64, N> = tests::random_vector(&mut rng, EXCURSION);
        let qd: SVector<f64, N> = tests::random_vector(&mut rng, EXCURSION);
        let at = format!("{} at state {k}", M::NAME);

        let (mut dispatched, mut portable) = (markers(), markers());
        let a = M::dynamics(&p, &q, &qd, &mut dispatched);
        let b = M::dynamics_portable(&p, &q, &qd, &mut portable);
        assert!(same_bits(a.0.as_slice(), b.0.as_slice()), "M, {at}");
        assert!(same_bits(a.1.as_slice(), b.1.as_slice()), "h, {at}");
        assert_same(&dispatched, &portable, &format!("dynamics' markers, {at}"));

        M::markers(&p, &q, &qd, &mut dispatched);
        M::markers_portable(&p, &q, &qd, &mut portable);
        assert_same(&dispatched, &portable, &format!("markers, {at}"));
    }
}

/// Equal in every digit of each number's shortest round-trip form (its
/// `Debug`): bit for bit, −0 told from 0, for structs of them.
fn assert_same<T: std::fmt::Debug>(a: &T, b: &T, what: &str) {
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "{what}");
}

/// Equal bit for bit (so a NaN equals itself, and 0 differs from −0).
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn every_machines_generated_functions_agree_bit_for_bit_with_their_portable_build() {
    #[cfg(target_arch = "x86_64")]
    eprintln!(
        "this processor {} AVX: the dispatched functions run {}",
        if std::is_x86_feature_detected!("avx") {
            "has"
        } else {
            "lacks"
        },
        if std::is_x86_feature_detected!("avx") {
            "their AVX build"
        } else {
            "the portable one (the test is then trivial)"
        },
    );
    tests::check_every_machine!(check);
}

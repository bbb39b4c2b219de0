//! The generated mass matrix and bias (each body's Newton–Euler equations
//! projected onto the coordinates) against Lagrange's equations derived
//! from the same model's energies: two formulations in the symbolic core,
//! compared numerically at random points, for every machine file and
//! test model.

use awp_derive_internals::mechanics::lagrange_equations;
use rand::Rng;

/// Relative agreement of the two formulations: both are exact, so only
/// rounding separates them.
const AGREEMENT: f64 = 1e-9;
/// Random points per model.
const POINTS: usize = 20;

/// Every model file the crates build and the test models.
fn sources() -> Vec<(String, proc_macro2::TokenStream)> {
    let files = [
        include_str!("../../models/medium_awp/medium_awp.rs"),
        include_str!("../../models/medium_awp_cylinders/medium_awp_cylinders.rs"),
        include_str!("../../models/compact_awp/compact_awp.rs"),
        include_str!("../../models/luffing_awp/luffing_awp.rs"),
        include_str!("../../models/boom_awp/boom_awp.rs"),
        include_str!("../../models/boom_awp_flex/boom_awp_flex.rs"),
        include_str!("../src/test_models.rs"),
    ];
    let mut out: Vec<_> = files
        .iter()
        .flat_map(|f| tests::model_invocations(f))
        .collect();
    out.push(("Chain16".into(), tests::chain_model(16)));
    out
}

#[test]
fn projected_newton_euler_equals_lagrange_for_every_model() {
    let mut rng = tests::rng(11);
    let mut checked = 0;
    for (name, tokens) in sources() {
        let (mut model, eq) = awp_derive_internals::derive_model(tokens).expect(&name);
        let (mass, bias) = lagrange_equations(&mut model, &eq);
        let n = eq.bias.len();
        let symbols = model.graph.symbols().len();
        for _ in 0..POINTS {
            // Any values: the identity is algebraic (masses and inertias
            // need not be physical for it to hold).
            let values: Vec<f64> = (0..symbols).map(|_| rng.gen_range(-1.5..1.5)).collect();
            let all = model.graph.eval_all(&values);
            let at = |id: awp_sym::Id| all[id.index()];
            // Pairs (Lagrange, projected): the bias, then M by rows.
            let pairs: Vec<(String, f64, f64)> = (0..n)
                .map(|i| (format!("h[{i}]"), at(bias[i]), at(eq.bias[i])))
                .chain((0..n * n).map(|k| {
                    let (i, j) = (k / n, k % n);
                    let (l, p) = (at(mass[i][j]), at(eq.mass_matrix[i][j]));
                    (format!("M[{i}][{j}]"), l, p)
                }))
                .collect();
            let scale = pairs
                .iter()
                .fold(1.0f64, |s, (_, l, p)| s.max(l.abs()).max(p.abs()));
            for (what, lagrange, projected) in &pairs {
                assert!(
                    (lagrange - projected).abs() <= AGREEMENT * scale,
                    "{name}: {what} Lagrange {lagrange} vs projected {projected}"
                );
            }
        }
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} models checked");
}

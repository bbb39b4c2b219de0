//! The model compiler on the project's own model files and on n-link
//! chains: it must succeed, and the generated code must stay small enough
//! (operation counts grow polynomially with the number of coordinates, not
//! exponentially). Times are measured in `cargo bench`, not here.

use awp_derive_internals::{compile, derive_model};
use awp_sym::Program;
use rand::{Rng, SeedableRng};

#[test]
fn every_model_file_compiles() {
    for src in [
        include_str!("../../models/medium_awp/medium_awp.rs"),
        include_str!("../src/test_models.rs"),
    ] {
        for (name, tokens) in tests::model_invocations(src) {
            let (_, report) = compile(tokens).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(report.ops("mass_matrix").is_some() && report.ops("bias").is_some());
        }
    }
}

#[test]
fn reference_model_op_counts() {
    let (_, tokens) =
        tests::model_invocations(include_str!("../../models/medium_awp/medium_awp.rs"))
            .pop()
            .unwrap();
    let (_, r) = compile(tokens).unwrap();
    let m = r.ops("mass_matrix").unwrap();
    let h = r.ops("bias").unwrap();
    // sin/cos of phi, theta and the two summed roll angles, each once.
    assert!(m.trig <= 4, "{m}");
    // Sums factored (Horner): 256 and 490 operations before.
    assert!(m.total() < 200, "{m}");
    assert!(h.total() < 360, "{h}");
    let d = r.ops("dynamics").unwrap();
    assert!(d.total() < 650, "{d}");
}

#[test]
fn twelve_link_chain_does_not_blow_up() {
    let mut last = 0usize;
    for n in [4usize, 8, 12] {
        let (_, r) = compile(tests::chain_model(n)).unwrap();
        let h = r.ops("bias").unwrap().total();
        let m = r.ops("mass_matrix").unwrap().total();
        // O(n³)-ish: at most (n/4)³·1000 for the bias, (n/4)³·400 for M.
        let cube = (n as f64 / 4.0).powi(3);
        assert!((h as f64) < 1000.0 * cube, "n = {n}: bias {h} ops");
        assert!((m as f64) < 400.0 * cube, "n = {n}: mass matrix {m} ops");
        assert!(h > last);
        last = h;
    }
}

/// The factored programs compute what the graph does: the mass matrix,
/// the bias and every marker's kinematics of each model file, at random
/// states, against the graph's own evaluation.
#[test]
fn factored_programs_equal_the_expressions() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for src in [
        include_str!("../../models/medium_awp/medium_awp.rs"),
        include_str!("../src/test_models.rs"),
    ] {
        for (name, tokens) in tests::model_invocations(src) {
            let (model, eq) = derive_model(tokens).unwrap_or_else(|e| panic!("{name}: {e}"));
            let mut roots: Vec<_> = eq.mass_matrix.iter().flatten().copied().collect();
            roots.extend(&eq.bias);
            for m in &eq.markers {
                roots.extend(
                    m.position
                        .iter()
                        .chain(&m.velocity)
                        .chain(m.jacobian.iter().flatten()),
                );
            }
            let (factored, factored_roots) = model.graph.factored(&roots);
            let program = Program::compile(&factored, &factored_roots);
            for _ in 0..20 {
                let point: Vec<f64> = (0..model.graph.symbols().len())
                    .map(|_| rng.gen_range(-1.5..1.5))
                    .collect();
                let all = model.graph.eval_all(&point);
                for (k, (r, got)) in roots.iter().zip(program.run(&point)).enumerate() {
                    let want = all[r.index()];
                    assert!(
                        (got - want).abs() <= 1e-11 * want.abs().max(1.0),
                        "{name}: output {k}: {got} against {want}"
                    );
                }
            }
        }
    }
}

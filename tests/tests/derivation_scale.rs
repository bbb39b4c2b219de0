//! The model compiler on the project's own model files and on n-link
//! chains: it must succeed, and the generated code must stay small enough
//! (operation counts grow polynomially with the number of coordinates, not
//! exponentially). Times are measured in `cargo bench`, not here.

use awp_derive_internals::compile;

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
    assert!(m.total() < 400, "{m}");
    assert!(h.total() < 1000, "{h}");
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

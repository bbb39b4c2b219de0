//! Mistakes in model files fail to compile with an error at the offending
//! token (trybuild; the expected messages are the `.stderr` files beside
//! the cases in `tests/ui`).

#[test]
fn model_file_mistakes() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}

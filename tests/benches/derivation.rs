//! Macro time: the whole model compiler (parse, check, derive, generate)
//! on the reference model and on n-link chains, n = 4, 8, 12, 16. Prints
//! the operation count of the generated mass matrix and bias beside.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

fn derivation(c: &mut Criterion) {
    let (_, reference) =
        tests::model_invocations(include_str!("../../models/medium_awp/medium_awp.rs"))
            .pop()
            .expect("the reference model file");
    let (_, report) = awp_derive_internals::compile(reference.clone()).unwrap();
    println!("medium_awp: {} graph nodes", report.graph_nodes);
    for f in &report.functions {
        println!("  {:32} {}", f.function, f.ops);
    }
    let mut g = c.benchmark_group("derivation");
    g.sample_size(10);
    g.bench_function("medium_awp", |b| {
        b.iter(|| awp_derive_internals::compile(reference.clone()).unwrap())
    });
    for n in [4usize, 8, 12, 16] {
        let tokens = tests::chain_model(n);
        let (_, r) = awp_derive_internals::compile(tokens.clone()).unwrap();
        println!(
            "chain n = {n}: {} graph nodes; mass_matrix {}; bias {}",
            r.graph_nodes,
            r.ops("mass_matrix").unwrap(),
            r.ops("bias").unwrap()
        );
        g.bench_with_input(BenchmarkId::new("chain", n), &tokens, |b, t| {
            b.iter(|| awp_derive_internals::compile(t.clone()).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, derivation);
criterion_main!(benches);

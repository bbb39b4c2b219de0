fn main() {
    for (name, src) in [("medium_awp", include_str!("../../models/src/medium_awp.rs"))] {
        for (_, t) in tests::model_invocations(src) {
            let (_, r) = awp_derive_internals::compile(t).unwrap();
            println!("{name}: nodes={} time={:?}", r.graph_nodes, r.total_time());
            for f in &r.functions {
                println!("   {:36} {}", f.function, f.ops);
            }
        }
    }
    for n in [4usize, 8, 12, 16] {
        let (_, r) = awp_derive_internals::compile(tests::chain_model(n)).unwrap();
        println!(
            "n={n} nodes={} time={:?} (derive {:?}, gen {:?})",
            r.graph_nodes,
            r.total_time(),
            r.derive_time,
            r.generate_time
        );
        for f in &r.functions {
            if f.function == "mass_matrix" || f.function == "bias" {
                println!("   {} {}", f.function, f.ops);
            }
        }
    }
}

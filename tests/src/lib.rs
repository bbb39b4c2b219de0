//! Test models with hand-derivable equations, and helpers shared by the
//! integration tests in `tests/tests`.

pub mod reference;
pub mod test_models;

use awp_runtime::Model;
use nalgebra::SVector;
use quote::quote;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seeded random number generator, so every failure is reproducible.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random vector with entries uniform in `[-a, a]`.
pub fn random_vector<const N: usize>(rng: &mut ChaCha8Rng, a: f64) -> SVector<f64, N> {
    SVector::from_fn(|_, _| rng.gen_range(-a..a))
}

/// Largest |x − y| over the entries, relative to the largest |y| (or 1).
pub fn relative_error<const R: usize, const C: usize>(
    x: &nalgebra::SMatrix<f64, R, C>,
    y: &nalgebra::SMatrix<f64, R, C>,
) -> f64 {
    let scale = y.abs().max().max(1e-300);
    (x - y).abs().max() / scale
}

/// q̈ of the free system (Q = 0): M·q̈ = −h.
pub fn free_acceleration<M: Model<N>, const N: usize>(
    p: &M::Params,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    q_force: &SVector<f64, N>,
) -> SVector<f64, N> {
    let m = M::mass_matrix(p, q);
    let h = M::bias(p, q, qd);
    m.cholesky()
        .expect("mass matrix positive definite")
        .solve(&(q_force - h))
}

/// One classic RK4 step of `ẋ = f(x)` for the state `(q, q̇)`.
pub fn rk4_step<const N: usize>(
    q: &mut SVector<f64, N>,
    qd: &mut SVector<f64, N>,
    dt: f64,
    acc: impl Fn(&SVector<f64, N>, &SVector<f64, N>) -> SVector<f64, N>,
) {
    let (q0, v0) = (*q, *qd);
    let k1q = v0;
    let k1v = acc(&q0, &v0);
    let k2q = v0 + k1v * (dt / 2.0);
    let k2v = acc(&(q0 + k1q * (dt / 2.0)), &k2q);
    let k3q = v0 + k2v * (dt / 2.0);
    let k3v = acc(&(q0 + k2q * (dt / 2.0)), &k3q);
    let k4q = v0 + k3v * dt;
    let k4v = acc(&(q0 + k3q * dt), &k4q);
    *q = q0 + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (dt / 6.0);
    *qd = v0 + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (dt / 6.0);
}

/// The `model! { … }` invocations of a source file, as token streams, with
/// the name of each model struct: lets tests run the model compiler on the
/// very model files the crates build.
pub fn model_invocations(source: &str) -> Vec<(String, proc_macro2::TokenStream)> {
    let file = syn::parse_file(source).expect("source parses");
    let mut out = Vec::new();
    for item in file.items {
        if let syn::Item::Macro(m) = item {
            if m.mac
                .path
                .segments
                .last()
                .is_some_and(|s| s.ident == "model")
            {
                let tokens = m.mac.tokens.clone();
                let parsed: awp_derive_internals::ast::ModelFile =
                    syn::parse2(tokens.clone()).expect("model parses");
                out.push((parsed.ident.to_string(), tokens));
            }
        }
    }
    out
}

/// The model file of an n-link chain of rigid links on revolute joints.
pub fn chain_model(n: usize) -> proc_macro2::TokenStream {
    let coords: Vec<proc_macro2::Ident> = (1..=n).map(|i| quote::format_ident!("a{}", i)).collect();
    let mut bodies = Vec::new();
    for i in 1..=n {
        let name = quote::format_ident!("l{}", i);
        let a = &coords[i - 1];
        let place = if i == 1 {
            quote! { ground.rotate_z(#a) }
        } else {
            let parent = quote::format_ident!("l{}", i - 1);
            quote! { revolute(#parent, at: [0, -l, 0], axis: z, angle: #a) }
        };
        bodies.push(quote! {
            body #name { mass: m, inertia: diag(J, J, J), cog: [0, -l / 2, 0], place: #place }
        });
    }
    let ident = quote::format_ident!("Chain{}", n);
    quote::quote! {
        pub struct #ident;
        coordinates { #(#coords),* }
        parameters { m > 0, l > 0, J > 0, g }
        gravity [0, -g, 0];
        #(#bodies)*
    }
}

/// The reference machine on the reference curb (SPEC §5), as the
/// validation tests and the benchmarks use it: the shipped scenario,
/// read as the command line reads it.
pub fn reference_system() -> awp_runtime::System<models::MediumAwp, 5> {
    let curb =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../models/medium_awp/curb.json");
    let scenario = awp_cli::scenario::load_scenario(&curb).unwrap();
    awp_cli::machine::scenario_system(&scenario).unwrap()
}

/// The reference curb manoeuvre's settings (SPEC §5: from the static
/// equilibrium, 5 s, outputs at 1 kHz) with `integrator`.
pub fn reference_settings(
    integrator: awp_runtime::integrate::Integrator,
) -> awp_runtime::simulate::Settings<5> {
    awp_runtime::simulate::Settings {
        start: awp_runtime::simulate::Start::StaticEquilibrium,
        t_end: 5.0,
        output_rate_hz: 1000.0,
        integrator,
    }
}

/// The shipped sweep's integrator settings, read from
/// `models/medium_awp/sweep_10k.json` (their one home).
pub fn sweep_settings() -> awp_runtime::integrate::Integrator {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models/medium_awp/sweep_10k.json");
    let text = std::fs::read_to_string(&path).expect("the shipped sweep");
    let sweep: serde_json::Value = serde_json::from_str(&text).expect("the shipped sweep's JSON");
    serde_json::from_value(sweep["integrator"].clone()).expect("the shipped sweep's integrator")
}

/// Channels whose largest value lies on a kink or a plateau: the
/// stability margin is the least of the distances to the support
/// polygon's edges, flat at half the track while the centre of pressure
/// stays near the middle. The summary refines smooth peaks inside the
/// steps; these maxima it finds to the steps' sampling only (about 1e-6
/// of their range), so the tests of rate-independent extremes hold their
/// minima alone.
pub const KINKED_MAXIMA: [&str; 1] = ["stability_margin"];

/// Panics unless every channel's extremes in summary `got` are within
/// 1e-6 of the channel's range of those in `want` (the maxima of
/// [`KINKED_MAXIMA`] aside); `label` says what was compared.
pub fn assert_same_extremes(
    got: &awp_runtime::results::Summary,
    want: &awp_runtime::results::Summary,
    label: &str,
) {
    for (name, g) in &got.channels {
        let w = &want.channels[name];
        let range = (w.max - w.min).max(1e-12);
        assert!(
            (g.min - w.min).abs() <= 1e-6 * range
                && (KINKED_MAXIMA.contains(&name.as_str())
                    || (g.max - w.max).abs() <= 1e-6 * range),
            "{name}: {g:?} vs {w:?} ({label})"
        );
    }
}

/// A scenario of `model` given as JSON, its paths relative to the model's
/// folder, run with its rows kept.
pub fn simulate_in(
    model: &str,
    scenario: serde_json::Value,
) -> (awp_runtime::results::TimeSeries, awp_cli::report::SimOutput) {
    simulate_in_on(model, scenario, awp_runtime::simulate::RowThread::Auto)
}

/// As [`simulate_in`], the rows computed on the thread `place` says.
pub fn simulate_in_on(
    model: &str,
    scenario: serde_json::Value,
    place: awp_runtime::simulate::RowThread,
) -> (awp_runtime::results::TimeSeries, awp_cli::report::SimOutput) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../models")
        .join(model);
    let s = awp_cli::scenario::scenario_from_json(scenario, &dir.join("(test).json")).unwrap();
    let mut rows = awp_runtime::results::TimeSeries::new(Vec::new());
    let run = awp_cli::runner::find(model)
        .unwrap()
        .simulate(&s, &mut rows, &mut |_| {}, place)
        .unwrap();
    (rows, run)
}

/// A machine's shipped parameters (`models/NAME/NAME.json`, its
/// `extends` resolved), as the command line reads them.
pub fn machine_params<M: Model<N>, const N: usize>() -> M::Params {
    let dir = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../models")).join(M::NAME);
    let path = dir.join(format!("{}.json", M::NAME));
    let text = std::fs::read_to_string(&path).unwrap();
    let value = serde_json::from_str(&text).unwrap();
    let extended = awp_cli::extends::resolve(value, &path.display().to_string(), &dir).unwrap();
    serde_json::from_value(extended.value).unwrap()
}

/// Calls `$check::<M, N>()` for every machine compiled in
/// (`models::registry::visit`) and asserts that each machine folder was
/// checked: a test over all variants, a new one included.
#[macro_export]
macro_rules! check_every_machine {
    ($check:ident) => {{
        struct CheckAll(Vec<&'static str>);
        impl models::registry::MachineVisitor for CheckAll {
            fn visit<M: awp_runtime::Machine<N>, const N: usize>(&mut self) {
                $check::<M, N>();
                self.0.push(M::NAME);
            }
        }
        let mut checked = CheckAll(Vec::new());
        models::registry::visit(&mut checked);
        assert_eq!(
            checked.0,
            models::registry::FOLDERS,
            "every machine checked"
        );
    }};
}

/// Rows computed and counted, kept nowhere: a run's work without the CSV
/// text (which the Python baseline does not write either), for timing.
pub struct CountRows(pub usize);

impl awp_runtime::results::RowSink for CountRows {
    fn begin(&mut self, _: &[String]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.0 += std::hint::black_box(row).len();
        Ok(())
    }
}

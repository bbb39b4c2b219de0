//! The generated functions of the reference machine, one right-hand-side
//! evaluation, and the whole curb manoeuvre with each integrator.
//!
//! Each integrator runs at settings that keep every SPEC §6 channel within
//! 0.1 % of its range of a tight-tolerance run (Dormand–Prince at rtol
//! 1e-11); the setup prints the measured deviation beside the settings.

use std::hint::black_box;

use awp_runtime::integrate::Integrator;
use awp_runtime::pins::PinScratch;
use awp_runtime::simulate::{output_row, simulate, Settings, Simulation, Start};
use awp_runtime::{Model, State};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use models::MediumAwp;
use nalgebra::SVector;

fn ops(name: &str) -> String {
    MediumAwp::OP_COUNTS
        .iter()
        .filter(|o| {
            o.function == name
                || (name == "markers"
                    && o.function.starts_with("marker ")
                    && !o.function.ends_with("bias"))
        })
        .map(|o| o.ops.total())
        .sum::<usize>()
        .to_string()
}

fn generated_functions(c: &mut Criterion) {
    let sys = tests::reference_system();
    let p = sys.params.clone();
    let q = SVector::<f64, 5>::from_column_slice(&[-0.03, 0.02, 0.01, -0.005, 0.03]);
    let qd = SVector::<f64, 5>::from_column_slice(&[0.1, -0.2, 0.05, 0.3, -0.1]);
    let mut g = c.benchmark_group("generated");
    println!(
        "operation counts: mass_matrix {}, bias {}, four markers {}, dynamics (fused) {}",
        ops("mass_matrix"),
        ops("bias"),
        ops("markers"),
        ops("dynamics")
    );
    g.bench_function(format!("mass_matrix ({} ops)", ops("mass_matrix")), |b| {
        b.iter(|| MediumAwp::mass_matrix(black_box(&p), black_box(&q)))
    });
    g.bench_function(format!("bias ({} ops)", ops("bias")), |b| {
        b.iter(|| MediumAwp::bias(black_box(&p), black_box(&q), black_box(&qd)))
    });
    g.bench_function(
        format!("four marker Jacobians ({} ops)", ops("markers")),
        |b| {
            b.iter(|| {
                for m in 0..4 {
                    black_box(MediumAwp::marker(
                        black_box(&p),
                        m,
                        black_box(&q),
                        black_box(&qd),
                    ));
                }
            })
        },
    );
    let mut markers = vec![MediumAwp::marker(&p, 0, &q, &qd); 4];
    g.bench_function(
        format!("dynamics: M, h and markers fused ({} ops)", ops("dynamics")),
        |b| {
            b.iter(|| {
                MediumAwp::dynamics(black_box(&p), black_box(&q), black_box(&qd), &mut markers)
            })
        },
    );
    let mut ws = sys.workspace();
    let x = State { q, qd };
    let mode = vec![true; sys.n_indicators()];
    // Two points in turn: the workspace remembers the last point it was
    // evaluated at, and the same point again would be a lookup.
    let points = [(1.2, x), (1.3, State { q: -q, qd: -qd })];
    let mut k = 0;
    g.bench_function("right-hand side (dynamics + forces + Cholesky)", |b| {
        b.iter(|| {
            k ^= 1;
            let (t, x) = &points[k];
            sys.derivative(&mut ws, black_box(*t), black_box(x), &mode)
                .unwrap()
        })
    });
    // An output row: the state, q̈, every element's force, the pin
    // reactions and the support, at a new point each time.
    let mut pins = PinScratch::default();
    let mut row = Vec::new();
    g.bench_function("output row (right-hand side, pins, support)", |b| {
        b.iter(|| {
            k ^= 1;
            let (t, x) = &points[k];
            output_row(&sys, &mut ws, &mut pins, black_box(*t), x, &mode, &mut row).unwrap()
        })
    });
    g.finish();
}

fn deviation(a: &Simulation<5>, reference: &Simulation<5>) -> (f64, String) {
    let mut worst = (0.0, String::new());
    for name in reference.series.channels.iter().skip(1).take(26) {
        let r = reference.series.column(name).unwrap();
        let x = a.series.column(name).unwrap();
        let range = r.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
            - r.iter().cloned().fold(f64::INFINITY, f64::min);
        let t = reference.series.column("t").unwrap();
        let d = (0..r.len())
            .filter(|&i| {
                !reference
                    .switch_times
                    .iter()
                    .any(|s| (s - t[i]).abs() < 20e-6)
            })
            .map(|i| (x[i] - r[i]).abs())
            .fold(0.0, f64::max)
            / range;
        if d > worst.0 {
            worst = (d, name.clone());
        }
    }
    worst
}

fn manoeuvre(c: &mut Criterion) {
    let sys = tests::reference_system();
    let settings = |integrator| Settings {
        start: Start::StaticEquilibrium,
        t_end: 5.0,
        output_rate_hz: 1000.0,
        integrator,
    };
    let tight = simulate(
        &sys,
        &settings(Integrator::DormandPrince {
            rtol: 1e-11,
            atol: 1e-13,
            atol_rate: None,
        }),
    )
    .unwrap();
    let mut g = c.benchmark_group("curb manoeuvre");
    g.sample_size(20);
    for (label, integrator) in [
        (
            "dormand_prince rtol 1e-5 atol 1e-7",
            Integrator::DormandPrince {
                rtol: 1e-5,
                atol: 1e-7,
                atol_rate: None,
            },
        ),
        (
            "dormand_prince rtol 1e-7 atol 1e-9 (default)",
            Integrator::DormandPrince {
                rtol: 1e-7,
                atol: 1e-9,
                atol_rate: None,
            },
        ),
        (
            "sdirk4 rtol 1e-5 atol 1e-7",
            Integrator::Sdirk4 {
                rtol: 1e-5,
                atol: 1e-7,
                atol_rate: None,
            },
        ),
        ("rk4 step 5e-4", Integrator::Rk4 { step: 5e-4 }),
    ] {
        let s = simulate(&sys, &settings(integrator)).unwrap();
        let (d, ch) = deviation(&s, &tight);
        println!(
            "{label}: worst channel {ch} within {:.2e} % of its range of the rtol-1e-11 run; {} steps, {} rejected, {} rhs",
            100.0 * d,
            s.statistics.steps,
            s.statistics.rejected_steps,
            s.statistics.rhs_evaluations
        );
        assert!(d < 1e-3, "{label} misses the 0.1 % target");
        g.bench_with_input(BenchmarkId::from_parameter(label), &integrator, |b, &i| {
            b.iter(|| simulate(&sys, &settings(i)).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, generated_functions, manoeuvre);
criterion_main!(benches);

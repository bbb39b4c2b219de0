//! Property tests of the symbolic core against direct numeric evaluation of
//! randomly generated expression trees.

use awp_sym::{Factored, Graph, Id, Program};
use proptest::prelude::*;

/// An expression as written, before any simplification.
#[derive(Clone, Debug)]
enum Raw {
    Const(f64),
    Var(usize),
    Add(Box<Raw>, Box<Raw>),
    Sub(Box<Raw>, Box<Raw>),
    Mul(Box<Raw>, Box<Raw>),
    /// `a / (1 + b²)`: a division that never divides by zero.
    SafeDiv(Box<Raw>, Box<Raw>),
    Pow(Box<Raw>, i32),
    Neg(Box<Raw>),
    Sin(Box<Raw>),
    Cos(Box<Raw>),
}

const VARS: usize = 3;
/// The finite differences' step.
const FD_STEP: f64 = 1e-5;

fn raw() -> impl Strategy<Value = Raw> {
    let leaf = prop_oneof![
        prop_oneof![Just(0.0), Just(1.0), Just(-1.0), Just(2.0), -3.0..3.0f64].prop_map(Raw::Const),
        (0..VARS).prop_map(Raw::Var),
    ];
    leaf.prop_recursive(5, 48, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Add(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Sub(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::Mul(a.into(), b.into())),
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Raw::SafeDiv(a.into(), b.into())),
            (inner.clone(), 0..4i32).prop_map(|(a, n)| Raw::Pow(a.into(), n)),
            inner.clone().prop_map(|a| Raw::Neg(a.into())),
            inner.clone().prop_map(|a| Raw::Sin(a.into())),
            inner.prop_map(|a| Raw::Cos(a.into())),
        ]
    })
}

fn eval(r: &Raw, x: &[f64]) -> f64 {
    match r {
        Raw::Const(c) => *c,
        Raw::Var(i) => x[*i],
        Raw::Add(a, b) => eval(a, x) + eval(b, x),
        Raw::Sub(a, b) => eval(a, x) - eval(b, x),
        Raw::Mul(a, b) => eval(a, x) * eval(b, x),
        Raw::SafeDiv(a, b) => eval(a, x) / (1.0 + eval(b, x).powi(2)),
        Raw::Pow(a, n) => eval(a, x).powi(*n),
        Raw::Neg(a) => -eval(a, x),
        Raw::Sin(a) => eval(a, x).sin(),
        Raw::Cos(a) => eval(a, x).cos(),
    }
}

/// Builds `r` in the graph through the simplifying constructors.
fn build(g: &mut Graph, r: &Raw, vars: &[Id]) -> Id {
    match r {
        Raw::Const(c) => g.constant(*c),
        Raw::Var(i) => vars[*i],
        Raw::Add(a, b) => {
            let (a, b) = (build(g, a, vars), build(g, b, vars));
            g.add(a, b)
        }
        Raw::Sub(a, b) => {
            let (a, b) = (build(g, a, vars), build(g, b, vars));
            g.sub(a, b)
        }
        Raw::Mul(a, b) => {
            let (a, b) = (build(g, a, vars), build(g, b, vars));
            g.mul(a, b)
        }
        Raw::SafeDiv(a, b) => {
            let (a, b) = (build(g, a, vars), build(g, b, vars));
            let b2 = g.pow(b, 2);
            let one = g.one();
            let den = g.add(one, b2);
            g.div(a, den)
        }
        Raw::Pow(a, n) => {
            let a = build(g, a, vars);
            g.pow(a, *n)
        }
        Raw::Neg(a) => {
            let a = build(g, a, vars);
            g.neg(a)
        }
        Raw::Sin(a) => {
            let a = build(g, a, vars);
            g.sin(a)
        }
        Raw::Cos(a) => {
            let a = build(g, a, vars);
            g.cos(a)
        }
    }
}

/// A scale for rounding errors: the value computed with every operation's
/// result replaced by its magnitude bound, where sin and cos pass on their
/// argument's (an argument's rounding error δ moves sin(a) by up to δ:
/// sin(u⁹) at u ≈ 3 is off by 1e-11 from two exact formulas of u⁹).
fn magnitude(r: &Raw, x: &[f64]) -> f64 {
    match r {
        Raw::Const(c) => c.abs(),
        Raw::Var(i) => x[*i].abs(),
        Raw::Add(a, b) | Raw::Sub(a, b) => magnitude(a, x) + magnitude(b, x),
        Raw::Mul(a, b) => magnitude(a, x) * magnitude(b, x),
        Raw::SafeDiv(a, _) => magnitude(a, x),
        Raw::Pow(a, n) => magnitude(a, x).powi(*n),
        Raw::Neg(a) => magnitude(a, x),
        Raw::Sin(a) | Raw::Cos(a) => 1.0 + magnitude(a, x),
    }
}

fn setup(r: &Raw) -> (Graph, Id, Vec<Id>) {
    let mut g = Graph::new();
    let vars: Vec<Id> = (0..VARS).map(|i| g.new_symbol(format!("x{i}"))).collect();
    let e = build(&mut g, r, &vars);
    (g, e, vars)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Simplification on construction never changes an expression's value.
    #[test]
    fn simplification_preserves_value(r in raw(), x in prop::array::uniform3(-2.0..2.0f64)) {
        let (g, e, _) = setup(&r);
        let want = eval(&r, &x);
        let got = g.eval(e, &x);
        let tol = 1e-12 * (1.0 + magnitude(&r, &x));
        prop_assert!((got - want).abs() <= tol, "got {got}, want {want}, tol {tol}");
    }

    /// The straight-line program computes what the DAG means.
    #[test]
    fn program_matches_graph(r in raw(), x in prop::array::uniform3(-2.0..2.0f64)) {
        let (mut g, e, _) = setup(&r);
        let d = g.diff(e, 0);
        let p = Program::compile(&g, &[e, d]);
        let out = p.run(&x);
        let all = g.eval_all(&x);
        for (o, id) in out.iter().zip([e, d]) {
            let want = all[id.index()];
            prop_assert!((o - want).abs() <= 1e-12 * (1.0 + want.abs()), "{o} vs {want}");
        }
    }

    /// Factored sums compute what the DAG means: the expression and its
    /// derivative, from one shared factored copy.
    #[test]
    fn factoring_preserves_value(r in raw(), x in prop::array::uniform3(-2.0..2.0f64)) {
        let (mut g, e, _) = setup(&r);
        let d = g.diff(e, 0);
        let mut f = Factored::new(&g);
        let roots = f.roots(&g, &[e]);
        let more = f.roots(&g, &[d, e]);
        prop_assert_eq!(roots[0], more[1], "a node is rebuilt once");
        let p = Program::compile(f.graph(), &more);
        let out = p.run(&x);
        let all = g.eval_all(&x);
        // Distributivity changes the rounding: the terms' sizes bound it.
        let scale = 1.0 + magnitude(&r, &x);
        for (o, id) in out.iter().zip([d, e]) {
            let want = all[id.index()];
            let tol = 1e-12 * scale * scale * (1.0 + want.abs());
            prop_assert!((o - want).abs() <= tol, "{o} vs {want}");
        }
    }

    /// Symbolic derivatives agree with central finite differences.
    #[test]
    fn derivative_matches_finite_difference(
        r in raw(),
        x in prop::array::uniform3(-2.0..2.0f64),
        var in 0..VARS,
    ) {
        let (mut g, e, _) = setup(&r);
        let d = g.diff(e, var as u32);
        let got = g.eval(d, &x);
        let central = |h: f64| {
            let mut xp = x;
            let mut xm = x;
            xp[var] += h;
            xm[var] -= h;
            (eval(&r, &xp) - eval(&r, &xm)) / (2.0 * h)
        };
        // Central differences at h and h/2, extrapolated (Richardson):
        // O(h⁴) truncation, which the two differences' disagreement (their
        // O(h²) terms) bounds from above, plus rounding/h. The
        // disagreement is what a steep composition such as sin(u⁹) needs:
        // its third derivative grows as the cube of the inner slope.
        let (coarse, fine) = (central(FD_STEP), central(FD_STEP / 2.0));
        let fd = (4.0 * fine - coarse) / 3.0;
        let scale = 1.0 + magnitude(&r, &x);
        let tol = 1e-5 * scale * scale + (fine - coarse).abs();
        prop_assert!((got - fd).abs() <= tol, "symbolic {got}, finite difference {fd}, tol {tol}");
    }
}

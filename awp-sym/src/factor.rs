//! Common factors pulled out of sums, for cheaper straight-line code.
//!
//! The canonical form keeps sums of products as they were built: the
//! kinematics of a chain of rotations, `Rz(θ)·Rx(φ)·r`, come out as
//! `a·sin θ·cos φ + b·sin θ·sin φ + c·cos θ + …`, one product per term.
//! Pulling the factor shared by the most terms out of each sum, again
//! within what remains (Horner's scheme, greedily), recovers the nested
//! form `sin θ·(a·cos φ + b·sin φ) + c·cos θ`; hash-consing then shares the
//! inner sums between the expressions that contain them (the same vector
//! in the body's axes, rotated into ground axes once per component).
//!
//! The rewrite is exact in real arithmetic; in floating point it changes
//! rounding only (distributivity), never the value beyond a few ulps of
//! the terms.

use std::collections::BTreeMap;

use crate::graph::{Graph, Id, Node};

/// A term of a sum as coefficient · Π base^exponent.
type Term = (f64, Vec<(Id, i32)>);

/// The factored copy of a graph, built as roots are asked for: every node
/// of the source is rebuilt once, however many of the roots asked for
/// (the functions generated from one model) reach it, and the inner sums
/// are shared between them all.
pub struct Factored {
    graph: Graph,
    /// Per source node, its rebuilt node.
    map: Vec<Option<Id>>,
}

impl Factored {
    /// An empty copy of `source`'s symbols (they keep their indices).
    pub fn new(source: &Graph) -> Factored {
        let mut graph = Graph::new();
        for name in source.symbols() {
            graph.new_symbol(name.clone());
        }
        Factored {
            graph,
            map: vec![None; source.len()],
        }
    }

    /// The factored graph built so far.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }

    /// The factored nodes of `roots` of `source` (the graph this copy
    /// was made from, or that graph grown since).
    pub fn roots(&mut self, source: &Graph, roots: &[Id]) -> Vec<Id> {
        self.map.resize(source.len(), None);
        for id in source.reachable(roots) {
            if self.map[id.index()].is_none() {
                let rebuilt = self.rebuild(source, id);
                self.map[id.index()] = Some(rebuilt);
            }
        }
        roots.iter().map(|r| self.new_id(*r)).collect()
    }

    /// The rebuilt node of source node `id`, whose children are rebuilt.
    fn rebuild(&mut self, source: &Graph, id: Id) -> Id {
        let out = &mut self.graph;
        let map = &self.map;
        let new = |i: Id| map[i.index()].expect("children come first");
        match source.node(id) {
            Node::Const(c) => out.constant(c.get()),
            Node::Sym(s) => out.symbol(*s),
            Node::Add { terms, constant } => {
                let terms: Vec<(Id, f64)> = terms.iter().map(|&(t, c)| (new(t), c.get())).collect();
                out.factored_sum(&terms, constant.get())
            }
            Node::Mul(f) => out.power_product(f.iter().map(|&(b, e)| (new(b), e))),
            Node::Sin(a) => out.sin(new(*a)),
            Node::Cos(a) => out.cos(new(*a)),
        }
    }

    fn new_id(&self, id: Id) -> Id {
        self.map[id.index()].expect("reached")
    }
}

impl Graph {
    /// A graph holding only what `roots` reach, with every sum factored
    /// (see the module's doc), and the roots' ids in it ([`Factored`] for
    /// several sets of roots).
    pub fn factored(&self, roots: &[Id]) -> (Graph, Vec<Id>) {
        let mut f = Factored::new(self);
        let roots = f.roots(self, roots);
        (f.graph, roots)
    }

    /// `constant + Σ c·t` with common factors pulled out.
    fn factored_sum(&mut self, terms: &[(Id, f64)], constant: f64) -> Id {
        let terms: Vec<Term> = terms
            .iter()
            .map(|&(t, c)| (c, self.factors_of(t)))
            .collect();
        let sum = self.factor_terms(terms);
        let k = self.constant(constant);
        self.linear_combination([(sum, 1.0), (k, 1.0)])
    }

    /// The factors of a term: a product's, or the term itself.
    fn factors_of(&self, t: Id) -> Vec<(Id, i32)> {
        match self.node(t) {
            Node::Mul(f) => f.to_vec(),
            _ => vec![(t, 1)],
        }
    }

    /// `Σ terms`, the base shared by the most terms pulled out first (of
    /// equal counts the smallest id, so that the result is deterministic),
    /// recursively within the terms that shared it and among the others.
    fn factor_terms(&mut self, terms: Vec<Term>) -> Id {
        let Some(base) = most_shared_base(&terms) else {
            let items: Vec<(Id, f64)> = terms
                .into_iter()
                .map(|(c, f)| (self.power_product(f), c))
                .collect();
            return self.linear_combination(items);
        };
        let (with, without): (Vec<Term>, Vec<Term>) = terms
            .into_iter()
            .partition(|(_, f)| f.iter().any(|&(b, e)| b == base && e > 0));
        let inner: Vec<Term> = with
            .into_iter()
            .map(|(c, f)| (c, divide_once(f, base)))
            .collect();
        let inner = self.factor_terms(inner);
        let pulled = self.power_product([(base, 1), (inner, 1)]);
        let rest = self.factor_terms(without);
        self.linear_combination([(pulled, 1.0), (rest, 1.0)])
    }
}

/// The base with a positive exponent in the most terms, if two or more
/// share one.
fn most_shared_base(terms: &[Term]) -> Option<Id> {
    let mut count: BTreeMap<Id, usize> = BTreeMap::new();
    for (_, f) in terms {
        for &(b, e) in f {
            if e > 0 {
                *count.entry(b).or_default() += 1;
            }
        }
    }
    let mut best: Option<(Id, usize)> = None;
    for (b, n) in count {
        let beats = match best {
            Some((_, m)) => n > m,
            None => n >= 2,
        };
        if beats {
            best = Some((b, n));
        }
    }
    best.map(|(b, _)| b)
}

/// The factors with one power of `base` fewer.
fn divide_once(mut f: Vec<(Id, i32)>, base: Id) -> Vec<(Id, i32)> {
    if let Some(k) = f.iter().position(|&(b, _)| b == base) {
        f[k].1 -= 1;
        if f[k].1 == 0 {
            f.remove(k);
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Program;

    /// Symbols a, b, c, x, y and a deterministic point.
    fn graph() -> (Graph, [Id; 5], Vec<f64>) {
        let mut g = Graph::new();
        let ids = ["a", "b", "c", "x", "y"].map(|n| g.new_symbol(n));
        (g, ids, vec![0.3, -1.7, 2.9, 0.61, -0.23])
    }

    /// Each case: an expression, and the operations of its program before
    /// and after factoring.
    #[test]
    fn factors_come_out_of_sums() {
        type Build = fn(&mut Graph, [Id; 5]) -> Id;
        let cases: &[(&str, Build, usize, usize)] = &[
            // a·x + b·x → x·(a + b): 2 mul + 1 add → 1 mul + 1 add.
            (
                "a·x + b·x",
                |g, [a, b, _, x, _]| {
                    let (ax, bx) = (g.mul(a, x), g.mul(b, x));
                    g.add(ax, bx)
                },
                3,
                2,
            ),
            // Horner: a·x·y + b·x·y + c·x → x·(y·(a + b) + c).
            (
                "a·x·y + b·x·y + c·x",
                |g, [a, b, c, x, y]| {
                    let axy = g.product([a, x, y]);
                    let bxy = g.product([b, x, y]);
                    let cx = g.mul(c, x);
                    g.sum([axy, bxy, cx])
                },
                7,
                4,
            ),
            // Nothing shared: unchanged.
            (
                "a·x + b·y",
                |g, [a, b, _, x, y]| {
                    let (ax, by) = (g.mul(a, x), g.mul(b, y));
                    g.add(ax, by)
                },
                3,
                3,
            ),
            // Powers: a·x² + b·x → x·(a·x + b).
            (
                "a·x² + b·x",
                |g, [a, b, _, x, _]| {
                    let x2 = g.pow(x, 2);
                    let (ax2, bx) = (g.mul(a, x2), g.mul(b, x));
                    g.add(ax2, bx)
                },
                4,
                3,
            ),
            // Coefficients stay with their terms: 2·a·x − 3·b·x + 1.
            (
                "2·a·x − 3·b·x + 1",
                |g, [a, b, _, x, _]| {
                    let (ax, bx) = (g.mul(a, x), g.mul(b, x));
                    let one = g.one();
                    g.linear_combination([(ax, 2.0), (bx, -3.0), (one, 1.0)])
                },
                6,
                5,
            ),
        ];
        for &(name, build, before, after) in cases {
            let (mut g, ids, point) = graph();
            let e = build(&mut g, ids);
            let (f, roots) = g.factored(&[e]);
            let p0 = Program::compile(&g, &[e]);
            let p1 = Program::compile(&f, &roots);
            assert_eq!(p0.op_count().total(), before, "{name}: before");
            assert_eq!(p1.op_count().total(), after, "{name}: after");
            let (v0, v1) = (p0.run(&point)[0], p1.run(&point)[0]);
            assert!(
                (v0 - v1).abs() <= 1e-14 * v0.abs().max(1.0),
                "{name}: {v0} vs {v1}"
            );
        }
    }

    #[test]
    fn a_rotated_vector_shares_its_inner_sums() {
        // Rz(θ)·Rx(φ)·(p, q, r), expanded: the components' inner sums in
        // the rotated axes are shared after factoring.
        let mut g = Graph::new();
        let [p, q, r, th, ph] = ["p", "q", "r", "th", "ph"].map(|n| g.new_symbol(n));
        let (st, ct, sp, cp) = (g.sin(th), g.cos(th), g.sin(ph), g.cos(ph));
        // v = Rx(φ)·(p, q, r) = (p, q·cφ − r·sφ, q·sφ + r·cφ), expanded in
        // w = Rz(θ)·v: w_x = p·cθ − sθ·(q·cφ − r·sφ), w_y = p·sθ + cθ·(…).
        let term = |g: &mut Graph, a: Id, b: Id, c: Id| g.product([a, b, c]);
        let (sqc, src) = (term(&mut g, st, q, cp), term(&mut g, st, r, sp));
        let (cqc, crs) = (term(&mut g, ct, q, cp), term(&mut g, ct, r, sp));
        let (pc, ps) = (g.mul(p, ct), g.mul(p, st));
        let wx = g.linear_combination([(pc, 1.0), (sqc, -1.0), (src, 1.0)]);
        let wy = g.linear_combination([(ps, 1.0), (cqc, 1.0), (crs, -1.0)]);
        let (f, roots) = g.factored(&[wx, wy]);
        let before = Program::compile(&g, &[wx, wy]).op_count().total();
        let program = Program::compile(&f, &roots);
        let after = program.op_count().total();
        // The shared q·cφ − r·sφ is computed once.
        assert!(after < before, "{after} ops after, {before} before");
        let point = [0.4, -0.8, 1.3, 0.7, -0.35];
        let (v0, v1) = (
            Program::compile(&g, &[wx, wy]).run(&point),
            program.run(&point),
        );
        for (a, b) in v0.iter().zip(&v1) {
            assert!((a - b).abs() <= 1e-14, "{a} vs {b}");
        }
    }
}

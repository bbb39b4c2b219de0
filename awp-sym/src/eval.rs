//! Numeric evaluation of expressions, for tests and cross-checks.

use crate::graph::{Graph, Id, Node};

impl Graph {
    /// Values of every node, given the value of every symbol (by index).
    ///
    /// One forward pass: children precede parents in the node vector.
    pub fn eval_all(&self, symbols: &[f64]) -> Vec<f64> {
        assert_eq!(symbols.len(), self.symbols().len(), "one value per symbol");
        let mut v = Vec::with_capacity(self.len());
        for node in self.nodes() {
            let x = match node {
                Node::Const(c) => c.get(),
                Node::Sym(s) => symbols[*s as usize],
                Node::Add { terms, constant } => terms
                    .iter()
                    .fold(constant.get(), |acc, &(t, c)| acc + c.get() * v[t.index()]),
                Node::Mul(f) => f
                    .iter()
                    .fold(1.0, |acc, &(b, e)| acc * f64::powi(v[b.index()], e)),
                Node::Sin(a) => f64::sin(v[a.index()]),
                Node::Cos(a) => f64::cos(v[a.index()]),
            };
            v.push(x);
        }
        v
    }

    /// Value of one expression.
    pub fn eval(&self, e: Id, symbols: &[f64]) -> f64 {
        self.eval_all(symbols)[e.index()]
    }
}

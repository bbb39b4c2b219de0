//! Exact symbolic differentiation, memoised per (node, symbol).

use crate::graph::{Graph, Id, Node};

impl Graph {
    /// `∂e/∂s` for the symbol with index `s`.
    ///
    /// Results are cached, so differentiating many expressions that share
    /// sub-expressions costs each shared node once.
    pub fn diff(&mut self, e: Id, s: u32) -> Id {
        if let Some(&d) = self.derivatives.get(&(e, s)) {
            return d;
        }
        let d = match self.node(e).clone() {
            Node::Const(_) => self.zero(),
            Node::Sym(t) => self.constant(if t == s { 1.0 } else { 0.0 }),
            Node::Add { terms, .. } => {
                let items: Vec<(Id, f64)> = terms
                    .iter()
                    .map(|&(t, c)| (self.diff(t, s), c.get()))
                    .collect();
                self.linear_combination(items)
            }
            Node::Mul(factors) => {
                let mut items = Vec::new();
                for (k, &(b, e)) in factors.iter().enumerate() {
                    let db = self.diff(b, s);
                    if self.is_const(db, 0.0) {
                        continue;
                    }
                    let mut f: Vec<(Id, i32)> = factors.to_vec();
                    f[k] = (b, e - 1);
                    f.push((db, 1));
                    let term = self.power_product(f);
                    items.push((term, e as f64));
                }
                self.linear_combination(items)
            }
            Node::Sin(a) => {
                let da = self.diff(a, s);
                let c = self.cos(a);
                self.mul(c, da)
            }
            Node::Cos(a) => {
                let da = self.diff(a, s);
                let sn = self.sin(a);
                let p = self.mul(sn, da);
                self.neg(p)
            }
        };
        self.derivatives.insert((e, s), d);
        d
    }

    /// Total time derivative `Σ ∂e/∂xᵢ · ẋᵢ` for the pairs
    /// `(symbol of xᵢ, node of ẋᵢ)` in `chain`.
    pub fn time_derivative(&mut self, e: Id, chain: &[(u32, Id)]) -> Id {
        let mut terms = Vec::with_capacity(chain.len());
        for &(s, rate) in chain {
            let d = self.diff(e, s);
            terms.push(self.mul(d, rate));
        }
        self.sum(terms)
    }
}

#[cfg(test)]
mod tests {
    use crate::graph::Graph;

    #[test]
    fn derivatives_of_elementary_functions() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let y = g.new_symbol("y");
        // d/dx (x³·y) = 3x²·y
        let x3 = g.pow(x, 3);
        let e = g.mul(x3, y);
        let d = g.diff(e, 0);
        let x2 = g.pow(x, 2);
        let x2y = g.mul(x2, y);
        assert_eq!(d, g.scale(3.0, x2y));
        // d/dx sin(x) = cos(x), d/dx cos(x) = −sin(x)
        let s = g.sin(x);
        let c = g.cos(x);
        assert_eq!(g.diff(s, 0), c);
        let ds = g.diff(c, 0);
        assert_eq!(ds, g.neg(s));
        // d/dy sin(x) = 0
        let z = g.diff(s, 1);
        assert!(g.is_const(z, 0.0));
        // d/dx 1/x = −1/x²
        let inv = g.pow(x, -1);
        let dinv = g.diff(inv, 0);
        let xm2 = g.pow(x, -2);
        assert_eq!(dinv, g.neg(xm2));
    }
}

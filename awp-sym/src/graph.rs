//! The expression DAG: hash-consed nodes in canonical form.
//!
//! Every node is interned once ([`Graph::intern`]): two structurally equal
//! expressions are the same [`Id`], which is what makes common-subexpression
//! elimination free later on. Nodes are built only through the smart
//! constructors ([`Graph::add`], [`Graph::mul`], …), which keep them in a
//! canonical form and simplify on the way:
//!
//! * constants are folded;
//! * `0` and `1` vanish from sums and products (`x + 0 = x`, `x·1 = x`,
//!   `x·0 = 0`);
//! * sums are flat linear combinations `c₀ + Σ cᵢ·tᵢ` with like terms
//!   collected (`2x + 3x = 5x`);
//! * products are flat `Π bᵢ^eᵢ` with integer exponents merged
//!   (`x·x² = x³`, `x/x = 1`), their numeric factor moved into a sum node;
//! * `c·X·sin²a + c·X·cos²a = c·X` inside a sum.
//!
//! A child always has a smaller [`Id`] than its parent, so the node vector is
//! a topological order: evaluating all nodes is one forward pass.

use std::collections::HashMap;

/// Index of a node in its [`Graph`].
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Id(pub u32);

impl Id {
    /// Position of the node in [`Graph::nodes`].
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// An `f64` that can be hashed and compared bit for bit (`-0.0` is stored
/// as `0.0`), so constants can live in hash-consed nodes.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct Real(u64);

impl Real {
    /// Wraps a value, normalising `-0.0` to `0.0`.
    pub fn new(v: f64) -> Real {
        Real(if v == 0.0 {
            0.0f64.to_bits()
        } else {
            v.to_bits()
        })
    }
    /// The wrapped value.
    pub fn get(self) -> f64 {
        f64::from_bits(self.0)
    }
}

/// One node of the expression DAG, in canonical form.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum Node {
    /// A numeric constant.
    Const(Real),
    /// A symbol (parameter, coordinate, rate …), by its index in
    /// [`Graph::symbols`].
    Sym(u32),
    /// `constant + Σ coefficient·term`. Terms are sorted by id, distinct,
    /// never constants nor sums, and their coefficients are non-zero.
    Add {
        terms: Box<[(Id, Real)]>,
        constant: Real,
    },
    /// `Π base^exponent`. Factors are sorted by id, distinct, never
    /// constants nor products, exponents non-zero; never a single factor
    /// with exponent 1.
    Mul(Box<[(Id, i32)]>),
    /// `sin(arg)`.
    Sin(Id),
    /// `cos(arg)`.
    Cos(Id),
}

/// An expression DAG with its symbol table.
#[derive(Clone, Debug, Default)]
pub struct Graph {
    nodes: Vec<Node>,
    index: HashMap<Node, Id>,
    symbols: Vec<String>,
    pub(crate) derivatives: HashMap<(Id, u32), Id>,
}

impl Graph {
    /// An empty graph.
    pub fn new() -> Graph {
        Graph::default()
    }

    /// All nodes; a node's children come before it.
    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    /// The node behind `id`.
    pub fn node(&self, id: Id) -> &Node {
        &self.nodes[id.index()]
    }

    /// Number of nodes interned so far.
    pub fn len(&self) -> usize {
        self.nodes.len()
    }

    /// Whether the graph holds no node.
    pub fn is_empty(&self) -> bool {
        self.nodes.is_empty()
    }

    /// Names of the symbols, by symbol index.
    pub fn symbols(&self) -> &[String] {
        &self.symbols
    }

    /// Name of symbol `s`.
    pub fn symbol_name(&self, s: u32) -> &str {
        &self.symbols[s as usize]
    }

    /// Declares a new symbol and returns its node.
    pub fn new_symbol(&mut self, name: impl Into<String>) -> Id {
        let s = self.symbols.len() as u32;
        self.symbols.push(name.into());
        self.intern(Node::Sym(s))
    }

    /// The node of an already declared symbol.
    pub fn symbol(&mut self, s: u32) -> Id {
        assert!((s as usize) < self.symbols.len(), "undeclared symbol {s}");
        self.intern(Node::Sym(s))
    }

    /// Interns a node that is already in canonical form.
    fn intern(&mut self, node: Node) -> Id {
        if let Some(&id) = self.index.get(&node) {
            return id;
        }
        let id = Id(self.nodes.len() as u32);
        self.nodes.push(node.clone());
        self.index.insert(node, id);
        id
    }

    /// The value of `id` if it is a constant.
    pub fn as_const(&self, id: Id) -> Option<f64> {
        match self.node(id) {
            Node::Const(c) => Some(c.get()),
            _ => None,
        }
    }

    /// Whether `id` is the constant `v`.
    pub fn is_const(&self, id: Id, v: f64) -> bool {
        self.as_const(id) == Some(v)
    }

    /// A constant.
    pub fn constant(&mut self, v: f64) -> Id {
        self.intern(Node::Const(Real::new(v)))
    }

    /// The constant 0.
    pub fn zero(&mut self) -> Id {
        self.constant(0.0)
    }

    /// The constant 1.
    pub fn one(&mut self) -> Id {
        self.constant(1.0)
    }

    /// `a + b`.
    pub fn add(&mut self, a: Id, b: Id) -> Id {
        self.linear_combination([(a, 1.0), (b, 1.0)])
    }

    /// `a − b`.
    pub fn sub(&mut self, a: Id, b: Id) -> Id {
        self.linear_combination([(a, 1.0), (b, -1.0)])
    }

    /// `−a`.
    pub fn neg(&mut self, a: Id) -> Id {
        self.linear_combination([(a, -1.0)])
    }

    /// `c·a` for a number `c`.
    pub fn scale(&mut self, c: f64, a: Id) -> Id {
        self.linear_combination([(a, c)])
    }

    /// `Σ items`.
    pub fn sum(&mut self, items: impl IntoIterator<Item = Id>) -> Id {
        let items: Vec<(Id, f64)> = items.into_iter().map(|i| (i, 1.0)).collect();
        self.linear_combination(items)
    }

    /// `a · b`.
    pub fn mul(&mut self, a: Id, b: Id) -> Id {
        self.power_product([(a, 1), (b, 1)])
    }

    /// `Π items`.
    pub fn product(&mut self, items: impl IntoIterator<Item = Id>) -> Id {
        let items: Vec<(Id, i32)> = items.into_iter().map(|i| (i, 1)).collect();
        self.power_product(items)
    }

    /// `a / b`.
    pub fn div(&mut self, a: Id, b: Id) -> Id {
        self.power_product([(a, 1), (b, -1)])
    }

    /// `a^n` for an integer `n`.
    pub fn pow(&mut self, a: Id, n: i32) -> Id {
        self.power_product([(a, n)])
    }

    /// `sin(a)`.
    pub fn sin(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(c) => self.constant(c.get().sin()),
            _ => self.intern(Node::Sin(a)),
        }
    }

    /// `cos(a)`.
    pub fn cos(&mut self, a: Id) -> Id {
        match self.node(a) {
            Node::Const(c) => self.constant(c.get().cos()),
            _ => self.intern(Node::Cos(a)),
        }
    }

    /// `Σ cᵢ·aᵢ + 0`: the canonical sum constructor.
    pub fn linear_combination(&mut self, items: impl IntoIterator<Item = (Id, f64)>) -> Id {
        let mut constant = 0.0;
        let mut terms: Vec<(Id, f64)> = Vec::new();
        for (id, c) in items {
            if c == 0.0 {
                continue;
            }
            match self.node(id) {
                Node::Const(v) => constant += c * v.get(),
                Node::Add {
                    terms: inner,
                    constant: k,
                } => {
                    constant += c * k.get();
                    terms.extend(inner.iter().map(|&(t, ct)| (t, c * ct.get())));
                }
                _ => terms.push((id, c)),
            }
        }
        terms.sort_by_key(|&(t, _)| t);
        let mut merged: Vec<(Id, f64)> = Vec::with_capacity(terms.len());
        for (t, c) in terms {
            match merged.last_mut() {
                Some((last, lc)) if *last == t => *lc += c,
                _ => merged.push((t, c)),
            }
        }
        merged.retain(|&(_, c)| c != 0.0);
        if let Some(reduced) = self
            .pythagorean(&merged)
            .or_else(|| self.angle_sum(&merged))
        {
            let mut items = reduced;
            items.push((self.constant(constant), 1.0));
            return self.linear_combination(items);
        }
        match merged.as_slice() {
            [] => self.constant(constant),
            [(t, c)] if *c == 1.0 && constant == 0.0 => *t,
            _ => {
                let terms = merged.iter().map(|&(t, c)| (t, Real::new(c))).collect();
                self.intern(Node::Add {
                    terms,
                    constant: Real::new(constant),
                })
            }
        }
    }

    /// Finds one pair `c·X·cos²a`, `c·X·sin²a` among `terms` and returns the
    /// terms with that pair replaced by `c·X`; `None` if there is none.
    fn pythagorean(&mut self, terms: &[(Id, f64)]) -> Option<Vec<(Id, f64)>> {
        for (i, &(t, c)) in terms.iter().enumerate() {
            let factors: Vec<(Id, i32)> = match self.node(t) {
                Node::Mul(f) => f.to_vec(),
                _ => vec![(t, 1)],
            };
            for (k, &(b, e)) in factors.iter().enumerate() {
                let Node::Cos(arg) = *self.node(b) else {
                    continue;
                };
                if e != 2 {
                    continue;
                }
                let Some(&sin_id) = self.index.get(&Node::Sin(arg)) else {
                    continue;
                };
                let mut partner = factors.clone();
                partner[k] = (sin_id, 2);
                partner.sort_by_key(|&(f, _)| f);
                let partner_id = if partner.len() == 1 && partner[0].1 == 1 {
                    Some(partner[0].0)
                } else {
                    self.index
                        .get(&Node::Mul(partner.into_boxed_slice()))
                        .copied()
                };
                let Some(partner_id) = partner_id else {
                    continue;
                };
                let Some(j) = terms.iter().position(|&(u, cu)| u == partner_id && cu == c) else {
                    continue;
                };
                let mut rest = factors.clone();
                rest.remove(k);
                let rest_id = self.power_product(rest);
                return Some(replace_pair(terms, i, j, (rest_id, c)));
            }
        }
        None
    }

    /// Finds one pair of terms that is an angle-sum formula and returns the
    /// terms with that pair replaced:
    /// `c·X·cos a·cos b ∓ c·X·sin a·sin b = c·X·cos(a ± b)`,
    /// `c·X·sin a·cos b ± c·X·cos a·sin b = c·X·sin(a ± b)`.
    fn angle_sum(&mut self, terms: &[(Id, f64)]) -> Option<Vec<(Id, f64)>> {
        for (i, &(t, _)) in terms.iter().enumerate() {
            let Node::Mul(f) = self.node(t) else {
                continue;
            };
            let factors = f.to_vec();
            // Trigonometric factors with exponent 1: (position, is_cos, arg).
            let trig: Vec<(usize, bool, Id)> = factors
                .iter()
                .enumerate()
                .filter_map(|(k, &(b, e))| match (self.node(b), e) {
                    (&Node::Cos(a), 1) => Some((k, true, a)),
                    (&Node::Sin(a), 1) => Some((k, false, a)),
                    _ => None,
                })
                .collect();
            for x in 0..trig.len() {
                for y in 0..trig.len() {
                    if x == y || trig[x].2 == trig[y].2 {
                        continue;
                    }
                    if let Some(out) =
                        self.angle_sum_pair(terms, i, &factors, trig[x], trig[y], x < y)
                    {
                        return Some(out);
                    }
                }
            }
        }
        None
    }

    /// Term `i` is `c·X·f_x·f_y` with `factors` its factors and `f_x`,
    /// `f_y` the trigonometric factors at `(position, is_cos, arg)`: if its
    /// partner term is among `terms`, the terms with both replaced by
    /// `c·X·cos(a ± b)` or `c·X·sin(a ± b)`. `ordered`: x comes before y.
    fn angle_sum_pair(
        &mut self,
        terms: &[(Id, f64)],
        i: usize,
        factors: &[(Id, i32)],
        (kx, cos_x, a): (usize, bool, Id),
        (ky, cos_y, b): (usize, bool, Id),
        ordered: bool,
    ) -> Option<Vec<(Id, f64)>> {
        let c = terms[i].1;
        // Each pattern is found from its first term:
        // cos a·cos b (x < y) pairs with sin a·sin b;
        // sin a·cos b pairs with cos a·sin b.
        let (partner_x, partner_y) = match (cos_x, cos_y) {
            (true, true) if ordered => (Node::Sin(a), Node::Sin(b)),
            (false, true) => (Node::Cos(a), Node::Sin(b)),
            _ => return None,
        };
        let px = *self.index.get(&partner_x)?;
        let py = *self.index.get(&partner_y)?;
        let mut partner = factors.to_vec();
        partner[kx] = (px, 1);
        partner[ky] = (py, 1);
        partner.sort_by_key(|&(f, _)| f);
        let partner_id = *self.index.get(&Node::Mul(partner.into_boxed_slice()))?;
        let j = terms
            .iter()
            .position(|&(u, cu)| u == partner_id && cu.abs() == c.abs())?;
        let same_sign = terms[j].1 == c;
        let mut rest = factors.to_vec();
        let (lo, hi) = if kx < ky { (kx, ky) } else { (ky, kx) };
        rest.remove(hi);
        rest.remove(lo);
        let angle = if cos_x {
            // cos a cos b − sin a sin b = cos(a + b); + → cos(a − b)
            if same_sign {
                self.sub(a, b)
            } else {
                self.add(a, b)
            }
        } else if same_sign {
            // sin a cos b + cos a sin b = sin(a + b); − → sin(a − b)
            self.add(a, b)
        } else {
            self.sub(a, b)
        };
        let f = if cos_x {
            self.cos(angle)
        } else {
            self.sin(angle)
        };
        rest.push((f, 1));
        let rest_id = self.power_product(rest);
        Some(replace_pair(terms, i, j, (rest_id, c)))
    }

    /// `Π aᵢ^eᵢ`: the canonical product constructor.
    pub fn power_product(&mut self, items: impl IntoIterator<Item = (Id, i32)>) -> Id {
        let mut coef = 1.0f64;
        let mut factors: Vec<(Id, i32)> = Vec::new();
        for (id, e) in items {
            if e == 0 {
                continue;
            }
            match self.node(id) {
                Node::Const(v) => coef *= v.get().powi(e),
                Node::Mul(inner) => factors.extend(inner.iter().map(|&(b, eb)| (b, eb * e))),
                Node::Add { terms, constant } if terms.len() == 1 && constant.get() == 0.0 => {
                    let (t, ct) = terms[0];
                    coef *= ct.get().powi(e);
                    match self.node(t) {
                        Node::Mul(inner) => {
                            factors.extend(inner.iter().map(|&(b, eb)| (b, eb * e)))
                        }
                        _ => factors.push((t, e)),
                    }
                }
                Node::Add { terms, .. } => {
                    // Normalise a sum used as a factor so that its first
                    // coefficient is 1: 2a + 2b → 2·(a + b), −a + b → −(a − b).
                    // Only for powers of two, where the division is exact.
                    let k = terms[0].1.get();
                    if k != 1.0 && is_power_of_two(k.abs()) {
                        let inner = self.linear_combination([(id, 1.0 / k)]);
                        coef *= k.powi(e);
                        factors.push((inner, e));
                    } else {
                        factors.push((id, e));
                    }
                }
                _ => factors.push((id, e)),
            }
        }
        if coef == 0.0 {
            return self.zero();
        }
        factors.sort_by_key(|&(b, _)| b);
        let mut merged: Vec<(Id, i32)> = Vec::with_capacity(factors.len());
        for (b, e) in factors {
            match merged.last_mut() {
                Some((last, le)) if *last == b => *le += e,
                _ => merged.push((b, e)),
            }
        }
        merged.retain(|&(_, e)| e != 0);
        let product = match merged.as_slice() {
            [] => return self.constant(coef),
            [(b, 1)] => *b,
            _ => self.intern(Node::Mul(merged.into_boxed_slice())),
        };
        if coef == 1.0 {
            product
        } else {
            self.linear_combination([(product, coef)])
        }
    }

    /// The ids reachable from `roots`, in increasing (topological) order.
    pub fn reachable(&self, roots: &[Id]) -> Vec<Id> {
        let mut mark = vec![false; self.nodes.len()];
        for r in roots {
            mark[r.index()] = true;
        }
        for i in (0..self.nodes.len()).rev() {
            if !mark[i] {
                continue;
            }
            for c in self.children(Id(i as u32)) {
                mark[c.index()] = true;
            }
        }
        (0..self.nodes.len())
            .filter(|&i| mark[i])
            .map(|i| Id(i as u32))
            .collect()
    }

    /// The direct children of a node.
    pub fn children(&self, id: Id) -> Vec<Id> {
        match self.node(id) {
            Node::Const(_) | Node::Sym(_) => vec![],
            Node::Add { terms, .. } => terms.iter().map(|&(t, _)| t).collect(),
            Node::Mul(f) => f.iter().map(|&(b, _)| b).collect(),
            Node::Sin(a) | Node::Cos(a) => vec![*a],
        }
    }

    /// Number of distinct non-leaf nodes reachable from `roots`: the size of
    /// the expression as a DAG.
    pub fn dag_size(&self, roots: &[Id]) -> usize {
        self.reachable(roots)
            .into_iter()
            .filter(|&i| !matches!(self.node(i), Node::Const(_) | Node::Sym(_)))
            .count()
    }

    /// Whether the expression `id` depends on symbol `s`.
    pub fn depends_on(&self, id: Id, s: u32) -> bool {
        self.reachable(&[id])
            .into_iter()
            .any(|i| *self.node(i) == Node::Sym(s))
    }
}

fn is_power_of_two(x: f64) -> bool {
    x.is_normal() && x.to_bits() & ((1u64 << 52) - 1) == 0
}

/// `terms` without terms `i` and `j`, and `merged` in their place (at the
/// end).
fn replace_pair(terms: &[(Id, f64)], i: usize, j: usize, merged: (Id, f64)) -> Vec<(Id, f64)> {
    let mut out: Vec<(Id, f64)> = terms
        .iter()
        .enumerate()
        .filter(|&(n, _)| n != i && n != j)
        .map(|(_, &x)| x)
        .collect();
    out.push(merged);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identities_with_zero_and_one() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let zero = g.zero();
        let one = g.one();
        assert_eq!(g.add(x, zero), x);
        assert_eq!(g.mul(x, one), x);
        assert_eq!(g.mul(x, zero), zero);
        assert_eq!(g.pow(x, 1), x);
        assert_eq!(g.pow(x, 0), one);
        let d = g.div(x, x);
        assert_eq!(d, one);
    }

    #[test]
    fn constants_fold() {
        let mut g = Graph::new();
        let a = g.constant(2.0);
        let b = g.constant(3.5);
        let s = g.add(a, b);
        assert_eq!(g.as_const(s), Some(5.5));
        let p = g.mul(a, b);
        assert_eq!(g.as_const(p), Some(7.0));
        let z = g.zero();
        let c = g.cos(z);
        assert_eq!(g.as_const(c), Some(1.0));
    }

    #[test]
    fn like_terms_collect() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let y = g.new_symbol("y");
        let two_x = g.scale(2.0, x);
        let three_x = g.scale(3.0, x);
        let s = g.add(two_x, three_x);
        assert_eq!(s, g.clone().scale(5.0, x));
        let xy = g.mul(x, y);
        let yx = g.mul(y, x);
        assert_eq!(xy, yx, "products are commutative by construction");
        let d = g.sub(xy, yx);
        assert!(g.is_const(d, 0.0));
        let x2 = g.mul(x, x);
        assert_eq!(x2, g.pow(x, 2));
        let x3 = g.mul(x2, x);
        assert_eq!(x3, g.pow(x, 3));
    }

    #[test]
    fn hash_consing_shares_nodes() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let a = g.sin(x);
        let b = g.sin(x);
        assert_eq!(a, b);
        let n = g.len();
        let _ = g.sin(x);
        assert_eq!(g.len(), n);
    }

    #[test]
    fn pythagorean_identity() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let m = g.new_symbol("m");
        let s = g.sin(x);
        let c = g.cos(x);
        let s2 = g.pow(s, 2);
        let c2 = g.pow(c, 2);
        let one = g.add(s2, c2);
        assert!(g.is_const(one, 1.0));
        // With a common factor and coefficient: 3·m·sin² + 3·m·cos² = 3·m.
        let ms2 = g.mul(m, s2);
        let ms2 = g.scale(3.0, ms2);
        let mc2 = g.mul(m, c2);
        let mc2 = g.scale(3.0, mc2);
        let total = g.add(ms2, mc2);
        assert_eq!(total, g.clone().scale(3.0, m));
    }

    #[test]
    fn angle_sums() {
        let mut g = Graph::new();
        let a = g.new_symbol("a");
        let b = g.new_symbol("b");
        let m = g.new_symbol("m");
        let (ca, sa, cb, sb) = (g.cos(a), g.sin(a), g.cos(b), g.sin(b));
        let cc = g.product([m, ca, cb]);
        let ss = g.product([m, sa, sb]);
        let e = g.sub(cc, ss);
        let apb = g.add(a, b);
        let cos_apb = g.cos(apb);
        assert_eq!(e, g.mul(m, cos_apb));
        let sc = g.product([sa, cb]);
        let cs = g.product([ca, sb]);
        let e = g.sub(sc, cs);
        let amb = g.sub(a, b);
        assert_eq!(e, g.sin(amb));
        let cc = g.product([ca, cb]);
        let ss = g.product([sa, sb]);
        let e = g.add(cc, ss);
        let amb = g.sub(a, b);
        let c = g.cos(amb);
        assert_eq!(e, c);
        // Chained: Rz(a)·Rz(b) entries square-sum to one.
        let s_apb = g.sin(apb);
        let c2 = g.pow(cos_apb, 2);
        let s2 = g.pow(s_apb, 2);
        let one = g.add(c2, s2);
        assert!(g.is_const(one, 1.0));
    }

    #[test]
    fn sums_as_factors_are_normalised() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let y = g.new_symbol("y");
        let m = g.new_symbol("m");
        let x2 = g.scale(2.0, x);
        let y2 = g.scale(2.0, y);
        let s = g.add(x2, y2);
        let half = g.constant(0.5);
        let e = g.product([half, m, s]);
        let xy = g.add(x, y);
        assert_eq!(e, g.mul(m, xy), "0.5·m·(2x + 2y) = m·(x + y)");
    }

    #[test]
    fn children_come_first() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let y = g.new_symbol("y");
        let s = g.sin(x);
        let p = g.mul(s, y);
        let q = g.add(p, x);
        for (i, _) in g.nodes().iter().enumerate() {
            for c in g.children(Id(i as u32)) {
                assert!(c.index() < i);
            }
        }
        assert!(g.depends_on(q, 1));
        let c = g.cos(y);
        assert!(!g.depends_on(c, 0));
    }
}

//! Human-readable printing of expressions, as plain text or LaTeX.
//!
//! Large shared sub-expressions can be named once ([`Printer::plan_temps`])
//! so that printed equations stay readable and match the generated code.

use std::collections::HashMap;

use crate::graph::{Graph, Id, Node, Real};

/// Output language.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Style {
    /// `m*l^2*sin(theta)`.
    Text,
    /// `m l^{2} \sin\theta`.
    Latex,
}

/// Prints expressions of one graph.
pub struct Printer<'a> {
    graph: &'a Graph,
    style: Style,
    /// Display name of every symbol, in the printer's style.
    symbol_names: Vec<String>,
    /// Nodes printed by a name instead of their expression.
    pub temps: HashMap<Id, String>,
}

const PREC_SUM: u8 = 0;
const PREC_PRODUCT: u8 = 1;
const PREC_POWER: u8 = 2;
const PREC_ATOM: u8 = 3;

impl<'a> Printer<'a> {
    /// A printer using `symbol_names[s]` for symbol `s`.
    pub fn new(graph: &'a Graph, style: Style, symbol_names: Vec<String>) -> Printer<'a> {
        assert_eq!(symbol_names.len(), graph.symbols().len());
        Printer {
            graph,
            style,
            symbol_names,
            temps: HashMap::new(),
        }
    }

    /// Chooses the compound nodes reachable from `roots` that are used more
    /// than once and have at least `min_size` operations (counted as a tree): printing
    /// them once by name keeps the equations short. Returns them in
    /// dependency order; the caller names them in `temps`.
    pub fn plan_temps(graph: &Graph, roots: &[Id], min_size: usize) -> Vec<Id> {
        let order = graph.reachable(roots);
        let mut uses: HashMap<Id, usize> = HashMap::new();
        // Size of each node as a tree, capped at `min_size`: one pass.
        let mut size: HashMap<Id, usize> = HashMap::new();
        for &id in &order {
            let mut s = usize::from(!matches!(graph.node(id), Node::Const(_) | Node::Sym(_)));
            for c in graph.children(id) {
                *uses.entry(c).or_default() += 1;
                s = (s + size[&c]).min(min_size);
            }
            size.insert(id, s);
        }
        for r in roots {
            *uses.entry(*r).or_default() += 1;
        }
        order
            .into_iter()
            .filter(|&id| {
                matches!(graph.node(id), Node::Add { .. } | Node::Mul(_))
                    && uses.get(&id).copied().unwrap_or(0) >= 2
                    && size[&id] >= min_size
            })
            .collect()
    }

    /// The expression `id`, not substituting `id` itself even if it is a temp.
    pub fn definition(&self, id: Id) -> String {
        self.print(id, PREC_SUM, true)
    }

    /// The expression `id`.
    pub fn expr(&self, id: Id) -> String {
        self.print(id, PREC_SUM, false)
    }

    fn number(&self, v: f64) -> String {
        if v.fract() == 0.0 && v.abs() < 1e15 {
            format!("{}", v as i64)
        } else {
            format!("{v}")
        }
    }

    fn print(&self, id: Id, ctx: u8, top: bool) -> String {
        if !top {
            if let Some(name) = self.temps.get(&id) {
                return name.clone();
            }
        }
        let (s, prec) = match self.graph.node(id) {
            Node::Const(c) => {
                let v = c.get();
                let p = if v < 0.0 { PREC_SUM } else { PREC_ATOM };
                (self.number(v), p)
            }
            Node::Sym(s) => (self.symbol_names[*s as usize].clone(), PREC_ATOM),
            Node::Add { terms, constant } => (self.sum(terms, constant.get()), PREC_SUM),
            Node::Mul(factors) => (self.product(factors), PREC_PRODUCT),
            Node::Sin(a) | Node::Cos(a) => {
                let f = if matches!(self.graph.node(id), Node::Sin(_)) {
                    "sin"
                } else {
                    "cos"
                };
                let arg = self.print(*a, PREC_SUM, false);
                let s = match self.style {
                    Style::Text => format!("{f}({arg})"),
                    Style::Latex => format!("\\{f}\\left({arg}\\right)"),
                };
                (s, PREC_ATOM)
            }
        };
        if prec < ctx {
            match self.style {
                Style::Text => format!("({s})"),
                Style::Latex => format!("\\left({s}\\right)"),
            }
        } else {
            s
        }
    }

    /// `Σ c_k·t_k + constant`, signs folded into the operators.
    fn sum(&self, terms: &[(Id, Real)], constant: f64) -> String {
        let mut out = String::new();
        for (k, &(t, c)) in terms.iter().enumerate() {
            let c = c.get();
            let body = self.print(t, PREC_PRODUCT, false);
            let mag = c.abs();
            let term = if mag == 1.0 {
                body
            } else {
                match self.style {
                    Style::Text => format!("{}*{}", self.number(mag), body),
                    Style::Latex => format!("{}\\,{}", self.number(mag), body),
                }
            };
            match (k, c < 0.0) {
                (0, false) => out.push_str(&term),
                (0, true) => {
                    out.push('-');
                    out.push_str(&term)
                }
                (_, false) => {
                    out.push_str(" + ");
                    out.push_str(&term)
                }
                (_, true) => {
                    out.push_str(" - ");
                    out.push_str(&term)
                }
            }
        }
        if constant > 0.0 {
            out.push_str(&format!(" + {}", self.number(constant)));
        } else if constant < 0.0 {
            out.push_str(&format!(" - {}", self.number(-constant)));
        }
        out
    }

    /// `Π b_k^e_k`, negative powers in a denominator.
    fn product(&self, factors: &[(Id, i32)]) -> String {
        let mut num = Vec::new();
        let mut den = Vec::new();
        for &(b, e) in factors.iter() {
            let f = self.power(b, e.unsigned_abs());
            if e > 0 {
                num.push(f)
            } else {
                den.push(f)
            }
        }
        let join = match self.style {
            Style::Text => "*",
            Style::Latex => "\\,",
        };
        let n = if num.is_empty() {
            "1".to_string()
        } else {
            num.join(join)
        };
        if den.is_empty() {
            n
        } else {
            match self.style {
                Style::Text if den.len() == 1 => format!("{n}/{}", den[0]),
                Style::Text => format!("{n}/({})", den.join("*")),
                Style::Latex => format!("\\frac{{{n}}}{{{}}}", den.join("\\,")),
            }
        }
    }

    fn power(&self, b: Id, e: u32) -> String {
        if e == 1 {
            return self.print(b, PREC_PRODUCT + 1, false);
        }
        let base = self.print(b, PREC_POWER + 1, false);
        match self.style {
            Style::Text => format!("{base}^{e}"),
            Style::Latex => format!("{base}^{{{e}}}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prints_text_and_latex() {
        let mut g = Graph::new();
        let m = g.new_symbol("m");
        let l = g.new_symbol("l");
        let th = g.new_symbol("theta");
        let l2 = g.pow(l, 2);
        let s = g.sin(th);
        let e = g.product([m, l2, s]);
        let e = g.scale(-0.5, e);
        let one = g.one();
        let e = g.add(e, one);
        let t = Printer::new(
            &g,
            Style::Text,
            vec!["m".into(), "l".into(), "theta".into()],
        );
        assert_eq!(t.expr(e), "-0.5*m*l^2*sin(theta) + 1");
        let x = Printer::new(
            &g,
            Style::Latex,
            vec!["m".into(), "l".into(), "\\theta".into()],
        );
        assert_eq!(
            x.expr(e),
            "-0.5\\,m\\,l^{2}\\,\\sin\\left(\\theta\\right) + 1"
        );
        let d = g.div(m, l2);
        let t = Printer::new(
            &g,
            Style::Text,
            vec!["m".into(), "l".into(), "theta".into()],
        );
        assert_eq!(t.expr(d), "m/l^2");
    }
}

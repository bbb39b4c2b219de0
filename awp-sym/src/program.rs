//! Straight-line programs: common-subexpression elimination and operation
//! counts.
//!
//! Because the DAG is hash-consed, every distinct sub-expression is one node;
//! scheduling the nodes reachable from a set of outputs in topological order,
//! one assignment each, computes each shared term exactly once. On top of
//! that the scheduler pairs `sin a` and `cos a` into one `sin_cos`, and
//! gives every integer power `bⁿ` (|n| ≥ 2) its own slot, so that a power
//! used by several products is computed once.

use std::collections::HashMap;

use crate::graph::{Graph, Id, Node};

/// A value an instruction reads.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum Operand {
    /// A slot assigned by an earlier instruction.
    Slot(usize),
    /// An input symbol.
    Sym(u32),
    /// A literal constant.
    Const(f64),
}

/// One assignment of a straight-line program.
#[derive(Clone, Debug, PartialEq)]
pub enum Instr {
    /// `dest = constant + Σ coefficient·term`.
    Sum {
        dest: usize,
        constant: f64,
        terms: Vec<(Operand, f64)>,
    },
    /// `dest = Π numerator / Π denominator`.
    Product {
        dest: usize,
        numerator: Vec<Operand>,
        denominator: Vec<Operand>,
    },
    /// `dest = baseⁿ` for `n ≥ 2`, by repeated squaring.
    Power {
        dest: usize,
        base: Operand,
        exponent: u32,
    },
    /// `dest = sin(arg)`.
    Sin { dest: usize, arg: Operand },
    /// `dest = cos(arg)`.
    Cos { dest: usize, arg: Operand },
    /// `(sin_dest, cos_dest) = arg.sin_cos()`.
    SinCos {
        sin_dest: usize,
        cos_dest: usize,
        arg: Operand,
    },
}

/// Arithmetic operation counts of a program.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct OpCount {
    /// Additions and subtractions.
    pub add: usize,
    /// Multiplications.
    pub mul: usize,
    /// Divisions.
    pub div: usize,
    /// Calls of `sin`, `cos` or `sin_cos` (a `sin_cos` counts once).
    pub trig: usize,
}

impl OpCount {
    /// All operations together.
    pub fn total(&self) -> usize {
        self.add + self.mul + self.div + self.trig
    }
}

impl std::fmt::Display for OpCount {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ops ({} add, {} mul, {} div, {} trig)",
            self.total(),
            self.add,
            self.mul,
            self.div,
            self.trig
        )
    }
}

/// The operation count of one named function. `S` is `&'static str` in
/// generated code (`awp_runtime::Model::OP_COUNTS`) and `String` in the
/// model compiler's report.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct FunctionOps<S = &'static str> {
    /// Name of the function (and, for markers and bodies, the item).
    pub function: S,
    /// Its operations.
    pub ops: OpCount,
}

/// A straight-line program computing a set of outputs.
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    /// Number of slots assigned.
    pub slots: usize,
    /// The assignments, in execution order.
    pub instrs: Vec<Instr>,
    /// Where each output is found.
    pub outputs: Vec<Operand>,
}

impl Program {
    /// Schedules the nodes reachable from `roots` as a straight-line program.
    pub fn compile(g: &Graph, roots: &[Id]) -> Program {
        let order = g.reachable(roots);
        let mut b = Builder {
            operand: HashMap::new(),
            powers: HashMap::new(),
            instrs: Vec::new(),
            slots: 0,
        };
        let trig = TrigPairs::of(g, &order);
        for &id in &order {
            match g.node(id) {
                Node::Const(c) => {
                    b.operand.insert(id, Operand::Const(c.get()));
                }
                Node::Sym(s) => {
                    b.operand.insert(id, Operand::Sym(*s));
                }
                Node::Add { terms, constant } => {
                    let terms = terms
                        .iter()
                        .map(|&(t, c)| (b.operand[&t], c.get()))
                        .collect();
                    let dest = b.slot(id);
                    b.instrs.push(Instr::Sum {
                        dest,
                        constant: constant.get(),
                        terms,
                    });
                }
                Node::Mul(factors) => b.product(id, factors),
                &Node::Sin(a) | &Node::Cos(a) => {
                    let is_sin = matches!(g.node(id), Node::Sin(_));
                    b.trig(id, a, is_sin, &trig);
                }
            }
        }
        let outputs = roots.iter().map(|r| b.operand[r]).collect();
        Program {
            slots: b.slots,
            instrs: b.instrs,
            outputs,
        }
    }

    /// Counts the arithmetic operations of one execution.
    pub fn op_count(&self) -> OpCount {
        let mut n = OpCount::default();
        for i in &self.instrs {
            match i {
                Instr::Sum {
                    constant, terms, ..
                } => {
                    n.add += terms.len().saturating_sub(1) + usize::from(*constant != 0.0);
                    n.mul += terms.iter().filter(|(_, c)| c.abs() != 1.0).count();
                }
                Instr::Product {
                    numerator,
                    denominator,
                    ..
                } => {
                    n.mul += numerator.len().saturating_sub(1);
                    n.mul += denominator.len().saturating_sub(1);
                    n.div += usize::from(!denominator.is_empty());
                }
                Instr::Power { exponent, .. } => n.mul += power_muls(*exponent),
                Instr::Sin { .. } | Instr::Cos { .. } | Instr::SinCos { .. } => n.trig += 1,
            }
        }
        n
    }

    /// Runs the program: the reference interpreter for the code generator.
    pub fn run(&self, symbols: &[f64]) -> Vec<f64> {
        let mut slot = vec![f64::NAN; self.slots];
        let get = |slot: &[f64], o: &Operand| match *o {
            Operand::Slot(i) => slot[i],
            Operand::Sym(s) => symbols[s as usize],
            Operand::Const(c) => c,
        };
        for i in &self.instrs {
            match i {
                Instr::Sum {
                    dest,
                    constant,
                    terms,
                } => {
                    slot[*dest] = terms
                        .iter()
                        .fold(*constant, |acc, (t, c)| acc + c * get(&slot, t));
                }
                Instr::Product {
                    dest,
                    numerator,
                    denominator,
                } => {
                    let n: f64 = numerator.iter().map(|o| get(&slot, o)).product();
                    let d: f64 = denominator.iter().map(|o| get(&slot, o)).product();
                    slot[*dest] = if denominator.is_empty() { n } else { n / d };
                }
                Instr::Power {
                    dest,
                    base,
                    exponent,
                } => slot[*dest] = power_by_squaring(get(&slot, base), *exponent),
                Instr::Sin { dest, arg } => slot[*dest] = get(&slot, arg).sin(),
                Instr::Cos { dest, arg } => slot[*dest] = get(&slot, arg).cos(),
                Instr::SinCos {
                    sin_dest,
                    cos_dest,
                    arg,
                } => {
                    let (s, c) = get(&slot, arg).sin_cos();
                    slot[*sin_dest] = s;
                    slot[*cos_dest] = c;
                }
            }
        }
        self.outputs.iter().map(|o| get(&slot, o)).collect()
    }
}

/// Multiplications needed for `xⁿ` by repeated squaring.
pub fn power_muls(n: u32) -> usize {
    if n < 2 {
        return 0;
    }
    (31 - n.leading_zeros()) as usize + n.count_ones() as usize - 1
}

/// `xⁿ` by repeated squaring, the way generated code computes it.
pub fn power_by_squaring(x: f64, n: u32) -> f64 {
    let mut result = 1.0;
    let mut base = x;
    let mut n = n;
    let mut first = true;
    while n > 0 {
        if n & 1 == 1 {
            result = if first { base } else { result * base };
            first = false;
        }
        n >>= 1;
        if n > 0 {
            base *= base;
        }
    }
    result
}

/// The sine and cosine nodes of each argument, to compute both with one
/// `sin_cos` where both are needed.
struct TrigPairs {
    sin_of: HashMap<Id, Id>,
    cos_of: HashMap<Id, Id>,
}

impl TrigPairs {
    fn of(g: &Graph, order: &[Id]) -> Self {
        let mut sin_of = HashMap::new();
        let mut cos_of = HashMap::new();
        for &id in order {
            match *g.node(id) {
                Node::Sin(a) => {
                    sin_of.insert(a, id);
                }
                Node::Cos(a) => {
                    cos_of.insert(a, id);
                }
                _ => {}
            }
        }
        TrigPairs { sin_of, cos_of }
    }
}

struct Builder {
    operand: HashMap<Id, Operand>,
    powers: HashMap<(usize, u32), Operand>,
    instrs: Vec<Instr>,
    slots: usize,
}

impl Builder {
    fn slot(&mut self, id: Id) -> usize {
        let s = self.slots;
        self.slots += 1;
        self.operand.insert(id, Operand::Slot(s));
        s
    }

    /// A product, negative powers in its denominator.
    fn product(&mut self, id: Id, factors: &[(Id, i32)]) {
        let mut numerator = Vec::new();
        let mut denominator = Vec::new();
        for &(base, e) in factors.iter() {
            let x = self.power(self.operand[&base], e.unsigned_abs());
            if e > 0 {
                numerator.push(x);
            } else {
                denominator.push(x);
            }
        }
        let dest = self.slot(id);
        self.instrs.push(Instr::Product {
            dest,
            numerator,
            denominator,
        });
    }

    /// `sin(a)` or `cos(a)` (node `id`); both at once if both are needed.
    fn trig(&mut self, id: Id, a: Id, is_sin: bool, pairs: &TrigPairs) {
        if self.operand.contains_key(&id) {
            return;
        }
        let arg = self.operand[&a];
        match (pairs.sin_of.get(&a), pairs.cos_of.get(&a)) {
            (Some(&s), Some(&c)) => {
                let sin_dest = self.slot(s);
                let cos_dest = self.slot(c);
                self.instrs.push(Instr::SinCos {
                    sin_dest,
                    cos_dest,
                    arg,
                });
            }
            _ => {
                let dest = self.slot(id);
                self.instrs.push(if is_sin {
                    Instr::Sin { dest, arg }
                } else {
                    Instr::Cos { dest, arg }
                });
            }
        }
    }

    /// `xⁿ` as an operand, sharing one slot per (base, n).
    fn power(&mut self, x: Operand, n: u32) -> Operand {
        if n == 1 {
            return x;
        }
        let key = match x {
            Operand::Slot(i) => (i, n),
            Operand::Sym(s) => (usize::MAX - s as usize, n),
            Operand::Const(c) => return Operand::Const(c.powi(n as i32)),
        };
        if let Some(&o) = self.powers.get(&key) {
            return o;
        }
        let dest = self.slots;
        self.slots += 1;
        self.instrs.push(Instr::Power {
            dest,
            base: x,
            exponent: n,
        });
        let o = Operand::Slot(dest);
        self.powers.insert(key, o);
        o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shared_terms_are_computed_once() {
        let mut g = Graph::new();
        let x = g.new_symbol("x");
        let y = g.new_symbol("y");
        let s = g.sin(x);
        let c = g.cos(x);
        let sy = g.mul(s, y);
        let a = g.add(sy, c);
        let b = g.mul(sy, c);
        let p = Program::compile(&g, &[a, b]);
        // One sin_cos; s·y (1 mul) feeds a; b is the flat product s·c·y
        // (2 mul).
        let n = p.op_count();
        assert_eq!(n.trig, 1);
        assert_eq!(n.mul, 3);
        assert_eq!(n.add, 1);
        let v = p.run(&[0.3, 2.0]);
        assert!((v[0] - (0.3f64.sin() * 2.0 + 0.3f64.cos())).abs() < 1e-15);
        assert!((v[1] - (0.3f64.sin() * 2.0 * 0.3f64.cos())).abs() < 1e-15);
    }

    #[test]
    fn powers_by_squaring() {
        for n in 0..40u32 {
            let x = 1.0137f64;
            let want = x.powi(n as i32);
            assert!((power_by_squaring(x, n) - want).abs() <= 1e-14 * want.abs());
        }
        assert_eq!(power_muls(2), 1);
        assert_eq!(power_muls(3), 2);
        assert_eq!(power_muls(4), 2);
        assert_eq!(power_muls(5), 3);
    }
}

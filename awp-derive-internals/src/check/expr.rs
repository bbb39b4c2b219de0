//! Expressions: typing model expressions (scalars, 3-vectors, inertia
//! tensors) and lowering them into the symbolic graph.

use awp_sym::{Graph, Id};
use syn::spanned::Spanned;
use syn::{Expr, Ident};

use super::scope::{join_or_none, Entry, Scope};
use crate::ast::ParamType;
use crate::ctxt::Ctxt;

/// A typed value of a model expression.
#[derive(Clone)]
pub(super) enum Value {
    Scalar(Id),
    Vec3([Id; 3]),
    /// An `Inertia` parameter: its dotted name and its entries.
    Inertia(String, [[Id; 3]; 3]),
}

impl Value {
    /// The type, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Scalar(_) => "a scalar",
            Value::Vec3(_) => "a 3-vector",
            Value::Inertia(..) => "an inertia tensor",
        }
    }
}

/// Lowers model expressions into the graph.
///
/// `cc` (constant context) is `Some(what)` where only parameters may
/// appear, e.g. `Some("a body's mass")`.
pub(super) struct Lower<'a> {
    pub graph: &'a mut Graph,
    pub scope: &'a Scope,
    /// Nodes of the coordinates.
    pub q: &'a [Id],
}

const NOT_AN_EXPRESSION: &str = "not a model expression: use numbers, coordinates, parameters, `[x, y, z]`, + - * /, sin, cos and powi";

impl Lower<'_> {
    /// A scalar expression.
    pub fn scalar(&mut self, e: &Expr, cc: Option<&str>) -> syn::Result<Id> {
        match self.value(e, cc)? {
            Value::Scalar(s) => Ok(s),
            v => Err(syn::Error::new(
                e.span(),
                format!("expected a scalar here, found {}", v.kind()),
            )),
        }
    }

    /// A 3-vector expression.
    pub fn vector(&mut self, e: &Expr, cc: Option<&str>) -> syn::Result<[Id; 3]> {
        match self.value(e, cc)? {
            Value::Vec3(v) => Ok(v),
            v => Err(syn::Error::new(
                e.span(),
                format!(
                    "expected a 3-vector here (`[x, y, z]` or a `Vec3` parameter), found {}",
                    v.kind()
                ),
            )),
        }
    }

    /// Any model expression, typed.
    pub fn value(&mut self, e: &Expr, cc: Option<&str>) -> syn::Result<Value> {
        match e {
            Expr::Lit(l) => self.literal(&l.lit),
            Expr::Paren(p) => self.value(&p.expr, cc),
            Expr::Group(p) => self.value(&p.expr, cc),
            Expr::Array(a) => self.array(a, cc),
            Expr::Path(p) => self.name(p, cc),
            Expr::Field(f) => self.field(e, f),
            Expr::Index(ix) => self.index(ix, cc),
            Expr::Unary(u) => self.unary(u, cc),
            Expr::Binary(b) => self.binary(b, cc),
            Expr::Call(c) => self.call(c, cc),
            other => Err(syn::Error::new(other.span(), NOT_AN_EXPRESSION)),
        }
    }

    fn literal(&mut self, lit: &syn::Lit) -> syn::Result<Value> {
        match lit {
            syn::Lit::Int(i) => Ok(Value::Scalar(self.graph.constant(i.base10_parse::<f64>()?))),
            syn::Lit::Float(f) => Ok(Value::Scalar(self.graph.constant(f.base10_parse::<f64>()?))),
            other => Err(syn::Error::new(other.span(), "expected a number")),
        }
    }

    /// `[x, y, z]`: every component's mistakes at once.
    fn array(&mut self, a: &syn::ExprArray, cc: Option<&str>) -> syn::Result<Value> {
        if a.elems.len() != 3 {
            return Err(syn::Error::new(
                a.span(),
                format!("a vector has 3 components, this one has {}", a.elems.len()),
            ));
        }
        let mut v = [self.graph.zero(); 3];
        let mut cx = Ctxt::new();
        for (k, x) in a.elems.iter().enumerate() {
            match self.scalar(x, cc) {
                Ok(s) => v[k] = s,
                Err(e) => cx.syn_error(e),
            }
        }
        cx.check()?;
        Ok(Value::Vec3(v))
    }

    /// A single name: a coordinate, `pi`, or a top-level parameter.
    fn name(&mut self, p: &syn::ExprPath, cc: Option<&str>) -> syn::Result<Value> {
        let Some(ident) = p.path.get_ident() else {
            return Err(syn::Error::new(
                p.span(),
                "expected a coordinate or parameter name",
            ));
        };
        let s = ident.to_string();
        if let Some(&i) = self.scope.coords.get(&s) {
            if let Some(what) = cc {
                return Err(syn::Error::new(
                    ident.span(),
                    format!(
                        "the coordinate `{s}` cannot appear in {what}: it is a constant of the model, a function of parameters only"
                    ),
                ));
            }
            return Ok(Value::Scalar(self.q[i]));
        }
        if s == "pi" || s == "PI" {
            return Ok(Value::Scalar(self.graph.constant(std::f64::consts::PI)));
        }
        match self.scope.params.get(&s) {
            Some(entry) => entry_value(entry, ident),
            None => Err(syn::Error::new(
                ident.span(),
                format!(
                    "unknown name `{s}`: not a coordinate ({}) nor a parameter ({})",
                    join_or_none(self.scope.coords_in_order()),
                    join_or_none(self.scope.param_names.clone())
                ),
            )),
        }
    }

    /// A parameter path `a.b.c`, resolved through the parameter tree.
    fn field(&mut self, e: &Expr, f: &syn::ExprField) -> syn::Result<Value> {
        let path = field_path(e).ok_or_else(|| {
            syn::Error::new(f.span(), "expected a parameter path such as `sm.mass`")
        })?;
        let mut entries = &self.scope.params;
        let mut so_far = String::new();
        for (k, ident) in path.iter().enumerate() {
            let s = ident.to_string();
            let entry = entries
                .get(&s)
                .ok_or_else(|| self.unknown_in_path(&path, k, &so_far))?;
            if !so_far.is_empty() {
                so_far.push('.');
            }
            so_far.push_str(&s);
            match entry {
                Entry::Group(children, _) if k + 1 < path.len() => entries = children,
                Entry::Group(..) => return entry_value(entry, ident),
                Entry::Leaf(..) if k + 1 == path.len() => return entry_value(entry, ident),
                Entry::Leaf(..) => {
                    return Err(syn::Error::new(
                        path[k + 1].span(),
                        format!("`{so_far}` is a parameter, not a group"),
                    ))
                }
            }
        }
        unreachable!("a field path has at least two parts")
    }

    /// The error for `path[k]`, not found in the group `so_far`.
    fn unknown_in_path(&self, path: &[Ident], k: usize, so_far: &str) -> syn::Error {
        let ident = &path[k];
        if k == 0 {
            syn::Error::new(
                ident.span(),
                format!(
                    "unknown parameter group `{ident}` (parameters: {})",
                    join_or_none(self.scope.param_names.clone())
                ),
            )
        } else {
            let siblings = match self.scope.group_names(&path[..k]) {
                Some(names) => names.join(", "),
                None => String::new(),
            };
            syn::Error::new(
                ident.span(),
                format!("no parameter `{ident}` in group `{so_far}` (it has: {siblings})"),
            )
        }
    }

    /// `v[k]`, a component of a 3-vector.
    fn index(&mut self, ix: &syn::ExprIndex, cc: Option<&str>) -> syn::Result<Value> {
        let base = self.value(&ix.expr, cc)?;
        let k = match &*ix.index {
            Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Int(i),
                ..
            }) => i.base10_parse::<usize>()?,
            other => {
                return Err(syn::Error::new(
                    other.span(),
                    "a component index is 0, 1 or 2",
                ))
            }
        };
        match base {
            Value::Vec3(v) if k < 3 => Ok(Value::Scalar(v[k])),
            Value::Vec3(_) => Err(syn::Error::new(
                ix.index.span(),
                "a component index is 0, 1 or 2",
            )),
            v => Err(syn::Error::new(
                ix.expr.span(),
                format!("only a 3-vector can be indexed, this is {}", v.kind()),
            )),
        }
    }

    fn unary(&mut self, u: &syn::ExprUnary, cc: Option<&str>) -> syn::Result<Value> {
        match u.op {
            syn::UnOp::Neg(_) => match self.value(&u.expr, cc)? {
                Value::Scalar(s) => Ok(Value::Scalar(self.graph.neg(s))),
                Value::Vec3(v) => Ok(Value::Vec3(v.map(|x| self.graph.neg(x)))),
                v => Err(syn::Error::new(
                    u.span(),
                    format!("cannot negate {}", v.kind()),
                )),
            },
            _ => Err(syn::Error::new(
                u.span(),
                "only `-` is a unary operator here",
            )),
        }
    }

    /// `sin(x)`, `cos(x)` and `powi(x, n)`.
    fn call(&mut self, c: &syn::ExprCall, cc: Option<&str>) -> syn::Result<Value> {
        let fname = match &*c.func {
            Expr::Path(p) => p.path.get_ident().map(|i| i.to_string()),
            _ => None,
        };
        let args: Vec<&Expr> = c.args.iter().collect();
        match (fname.as_deref(), args.as_slice()) {
            (Some("sin"), [a]) => {
                let a = self.scalar(a, cc)?;
                Ok(Value::Scalar(self.graph.sin(a)))
            }
            (Some("cos"), [a]) => {
                let a = self.scalar(a, cc)?;
                Ok(Value::Scalar(self.graph.cos(a)))
            }
            (Some("powi"), [a, n]) => {
                let a = self.scalar(a, cc)?;
                let n = exponent(n)?;
                Ok(Value::Scalar(self.graph.pow(a, n)))
            }
            (Some(f @ ("sin" | "cos")), _) => Err(syn::Error::new(
                c.span(),
                format!("`{f}` takes one argument"),
            )),
            (Some("powi"), _) => Err(syn::Error::new(
                c.span(),
                "`powi(x, n)` takes a value and an integer exponent",
            )),
            _ => Err(syn::Error::new(
                c.func.span(),
                "unknown function: model expressions know `sin(x)`, `cos(x)` and `powi(x, n)`",
            )),
        }
    }

    fn binary(&mut self, b: &syn::ExprBinary, cc: Option<&str>) -> syn::Result<Value> {
        use syn::BinOp::*;
        if let BitXor(_) = b.op {
            return Err(syn::Error::new(
                b.op.span(),
                "`^` is not a power in Rust syntax (and binds weaker than `*`): write `powi(x, 2)`",
            ));
        }
        let l = self.value(&b.left, cc);
        let r = self.value(&b.right, cc);
        let (l, r) = match (l, r) {
            (Ok(l), Ok(r)) => (l, r),
            (Err(mut a), Err(b)) => {
                a.combine(b);
                return Err(a);
            }
            (Err(e), _) | (_, Err(e)) => return Err(e),
        };
        let g = &mut *self.graph;
        let mismatch = |what: &str| {
            Err(syn::Error::new(
                b.op.span(),
                format!("cannot {what} {} and {}", l.kind(), r.kind()),
            ))
        };
        match (b.op, &l, &r) {
            (Add(_), Value::Scalar(x), Value::Scalar(y)) => Ok(Value::Scalar(g.add(*x, *y))),
            (Sub(_), Value::Scalar(x), Value::Scalar(y)) => Ok(Value::Scalar(g.sub(*x, *y))),
            (Mul(_), Value::Scalar(x), Value::Scalar(y)) => Ok(Value::Scalar(g.mul(*x, *y))),
            (Div(_), Value::Scalar(x), Value::Scalar(y)) => {
                if g.is_const(*y, 0.0) {
                    return Err(syn::Error::new(b.right.span(), "division by zero"));
                }
                Ok(Value::Scalar(g.div(*x, *y)))
            }
            (Add(_), Value::Vec3(x), Value::Vec3(y)) => {
                Ok(Value::Vec3([0, 1, 2].map(|k| g.add(x[k], y[k]))))
            }
            (Sub(_), Value::Vec3(x), Value::Vec3(y)) => {
                Ok(Value::Vec3([0, 1, 2].map(|k| g.sub(x[k], y[k]))))
            }
            (Mul(_), Value::Scalar(s), Value::Vec3(v))
            | (Mul(_), Value::Vec3(v), Value::Scalar(s)) => {
                Ok(Value::Vec3(v.map(|x| g.mul(*s, x))))
            }
            (Div(_), Value::Vec3(v), Value::Scalar(s)) => {
                if g.is_const(*s, 0.0) {
                    return Err(syn::Error::new(b.right.span(), "division by zero"));
                }
                Ok(Value::Vec3(v.map(|x| g.div(x, *s))))
            }
            (Add(_), ..) => mismatch("add"),
            (Sub(_), ..) => mismatch("subtract"),
            (Mul(_), ..) => mismatch("multiply"),
            (Div(_), ..) => mismatch("divide"),
            _ => Err(syn::Error::new(
                b.op.span(),
                "only + - * / are operators in model expressions",
            )),
        }
    }
}

/// The integer exponent of `powi`, possibly negative.
fn exponent(n: &Expr) -> syn::Result<i32> {
    let not_an_integer = || syn::Error::new(n.span(), "the exponent of `powi` is an integer");
    match n {
        Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Int(i),
            ..
        }) => i.base10_parse::<i32>(),
        Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr,
            ..
        }) => match &**expr {
            Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Int(i),
                ..
            }) => Ok(-i.base10_parse::<i32>()?),
            _ => Err(not_an_integer()),
        },
        _ => Err(not_an_integer()),
    }
}

/// The value of a parameter (a group is not a value).
fn entry_value(entry: &Entry, ident: &Ident) -> syn::Result<Value> {
    match entry {
        Entry::Leaf(ParamType::Scalar, s, _) => Ok(Value::Scalar(s[0])),
        Entry::Leaf(ParamType::Vec3, s, _) => Ok(Value::Vec3([s[0], s[1], s[2]])),
        Entry::Leaf(ParamType::Inertia, s, name) => Ok(Value::Inertia(
            name.clone(),
            [[s[0], s[1], s[2]], [s[3], s[4], s[5]], [s[6], s[7], s[8]]],
        )),
        Entry::Group(_, names) => Err(syn::Error::new(
            ident.span(),
            format!(
                "`{ident}` is a parameter group; name one of its parameters ({})",
                names
                    .iter()
                    .map(|n| format!("{ident}.{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        )),
    }
}

/// `a.b.c` → `[a, b, c]`.
fn field_path(e: &Expr) -> Option<Vec<Ident>> {
    match e {
        Expr::Path(p) => p.path.get_ident().map(|i| vec![i.clone()]),
        Expr::Field(f) => match &f.member {
            syn::Member::Named(n) => {
                let mut v = field_path(&f.base)?;
                v.push(n.clone());
                Some(v)
            }
            syn::Member::Unnamed(_) => None,
        },
        _ => None,
    }
}

//! Straight-line programs → Rust tokens.

use std::collections::BTreeSet;

use awp_sym::{Factored, Id, Instr, Operand, Program};
use proc_macro2::{Ident, Literal, Span, TokenStream};
use quote::{format_ident, quote};

use crate::resolved::Model;

/// The tokens of one compiled function body.
pub struct Emitted {
    /// `let` bindings of the inputs the program reads.
    pub prelude: TokenStream,
    /// The assignments.
    pub body: TokenStream,
    /// One expression per output.
    pub outputs: Vec<TokenStream>,
    pub program: Program,
}

/// Compiles `roots` into straight-line Rust that reads parameters from `p`,
/// coordinates from `q`, rates from `qd` and the model's later inputs from
/// their arrays (only those it needs), their
/// sums factored in `factored` (the model's graph's factored copy, which
/// every function of the model shares).
pub fn emit(model: &Model, factored: &mut Factored, roots: &[Id]) -> syn::Result<Emitted> {
    let roots = factored.roots(&model.graph, roots);
    let program = Program::compile(factored.graph(), &roots);
    let mut used = BTreeSet::new();
    let mut note = |o: &Operand| {
        if let Operand::Sym(s) = o {
            used.insert(*s);
        }
    };
    for i in &program.instrs {
        match i {
            Instr::Sum { terms, .. } => terms.iter().for_each(|(o, _)| note(o)),
            Instr::Product {
                numerator,
                denominator,
                ..
            } => numerator.iter().chain(denominator).for_each(&mut note),
            Instr::Power { base, .. } => note(base),
            Instr::Sin { arg, .. } | Instr::Cos { arg, .. } | Instr::SinCos { arg, .. } => {
                note(arg)
            }
        }
    }
    program.outputs.iter().for_each(&mut note);

    let n = model.n();
    let np = model.n_param_symbols;
    let mut prelude = TokenStream::new();
    for &s in &used {
        let s = s as usize;
        let name = sym_ident(s);
        if s < np {
            let a = &model.param_access[s];
            let path = &a.path;
            let index = a.index.iter().map(|i| Literal::usize_unsuffixed(*i));
            prelude.extend(quote! { let #name: f64 = p.#(#path).* #([#index])*; });
        } else if s < np + n {
            let k = Literal::usize_unsuffixed(s - np);
            prelude.extend(quote! { let #name: f64 = q[#k]; });
        } else if s < np + 2 * n {
            let k = Literal::usize_unsuffixed(s - np - n);
            prelude.extend(quote! { let #name: f64 = qd[#k]; });
        } else {
            let a = &model.inputs[s - np - 2 * n];
            let array = format_ident!("{}", a.array);
            let index = a.index.iter().map(|i| Literal::usize_unsuffixed(*i));
            prelude.extend(quote! { let #name: f64 = #array #([#index])*; });
        }
    }

    // Temporaries are `let` bindings, except in very long programs: every
    // `let` opens a lexical scope nested in the previous one, and LLVM's
    // debug-info writer recurses once per level, which overflows its stack
    // at some thousands of levels. There, one array holds the temporaries.
    let cx = Cx {
        array: program.slots > MAX_LET_SLOTS,
    };
    let mut body = TokenStream::new();
    if cx.array {
        let n = Literal::usize_unsuffixed(program.slots);
        body.extend(quote! { let mut t = [0.0f64; #n]; });
    }
    for i in &program.instrs {
        body.extend(cx.instr(i)?);
    }
    let outputs = program
        .outputs
        .iter()
        .map(|o| cx.operand(o))
        .collect::<syn::Result<Vec<_>>>()?;
    Ok(Emitted {
        prelude,
        body,
        outputs,
        program,
    })
}

fn sym_ident(s: usize) -> Ident {
    format_ident!("s{}", s)
}

/// Above this many temporaries a function keeps them in an array.
const MAX_LET_SLOTS: usize = 1500;

struct Cx {
    array: bool,
}

fn number(c: f64) -> syn::Result<TokenStream> {
    if !c.is_finite() {
        return Err(syn::Error::new(
            Span::call_site(),
            format!("the derivation produced a non-finite constant ({c}); check for a division by zero in the model"),
        ));
    }
    let lit = Literal::f64_suffixed(c.abs());
    Ok(if c < 0.0 {
        quote! { (-#lit) }
    } else {
        quote! { #lit }
    })
}

impl Cx {
    fn slot(&self, i: usize) -> TokenStream {
        if self.array {
            let k = Literal::usize_unsuffixed(i);
            quote! { t[#k] }
        } else {
            let t = format_ident!("t{}", i);
            quote! { #t }
        }
    }

    /// `let tN: f64 = expr;` or `t[N] = expr;`.
    fn assign(&self, i: usize, expr: TokenStream) -> TokenStream {
        let d = self.slot(i);
        if self.array {
            quote! { #d = #expr; }
        } else {
            quote! { let #d: f64 = #expr; }
        }
    }

    fn operand(&self, o: &Operand) -> syn::Result<TokenStream> {
        Ok(match *o {
            Operand::Slot(i) => self.slot(i),
            Operand::Sym(s) => {
                let t = sym_ident(s as usize);
                quote! { #t }
            }
            Operand::Const(c) => number(c)?,
        })
    }

    fn product(&self, items: &[Operand]) -> syn::Result<TokenStream> {
        let items = items
            .iter()
            .map(|o| self.operand(o))
            .collect::<syn::Result<Vec<_>>>()?;
        Ok(Self::join_mul(&items))
    }

    fn join_mul(items: &[TokenStream]) -> TokenStream {
        let mut it = items.iter();
        let mut out = match it.next() {
            Some(first) => first.clone(),
            None => quote! { 1.0f64 },
        };
        for x in it {
            out = quote! { #out * #x };
        }
        out
    }

    /// `Σ c_k·x_k + constant`, signs folded into the operators.
    fn sum(&self, terms: &[(Operand, f64)], constant: f64) -> syn::Result<TokenStream> {
        let mut expr = TokenStream::new();
        let mut first = true;
        for (o, c) in terms {
            let x = self.operand(o)?;
            let mag = c.abs();
            let term = if mag == 1.0 {
                x
            } else {
                let m = number(mag)?;
                quote! { #m * #x }
            };
            expr = match (first, *c < 0.0) {
                (true, false) => term,
                (true, true) => quote! { -#term },
                (false, false) => quote! { #expr + #term },
                (false, true) => quote! { #expr - #term },
            };
            first = false;
        }
        if constant != 0.0 {
            let k = number(constant.abs())?;
            expr = if constant > 0.0 {
                quote! { #expr + #k }
            } else {
                quote! { #expr - #k }
            };
        }
        Ok(expr)
    }

    fn instr(&self, i: &Instr) -> syn::Result<TokenStream> {
        Ok(match i {
            Instr::Sum {
                dest,
                constant,
                terms,
            } => {
                let expr = self.sum(terms, *constant)?;
                self.assign(*dest, expr)
            }
            Instr::Product {
                dest,
                numerator,
                denominator,
            } => {
                let num = self.product(numerator)?;
                if denominator.is_empty() {
                    self.assign(*dest, num)
                } else {
                    let den = self.product(denominator)?;
                    self.assign(*dest, quote! { (#num) / (#den) })
                }
            }
            Instr::Power {
                dest,
                base,
                exponent,
            } => {
                let b = self.operand(base)?;
                let expr = power(&b, *exponent);
                self.assign(*dest, expr)
            }
            Instr::Sin { dest, arg } => {
                let a = self.operand(arg)?;
                self.assign(*dest, quote! { f64::sin(#a) })
            }
            Instr::Cos { dest, arg } => {
                let a = self.operand(arg)?;
                self.assign(*dest, quote! { f64::cos(#a) })
            }
            Instr::SinCos {
                sin_dest,
                cos_dest,
                arg,
            } => {
                let s = self.slot(*sin_dest);
                let c = self.slot(*cos_dest);
                let a = self.operand(arg)?;
                // The runtime's sin_cos: fast on the models' small angles.
                let sc = quote! { ::awp_runtime::__private::sin_cos };
                if self.array {
                    quote! { (#s, #c) = #sc(#a); }
                } else {
                    quote! { let (#s, #c): (f64, f64) = #sc(#a); }
                }
            }
        })
    }
}

/// `bⁿ` by repeated squaring, exactly as [`awp_sym::power_by_squaring`].
fn power(b: &TokenStream, n: u32) -> TokenStream {
    match n {
        2 => quote! { #b * #b },
        3 => quote! { #b * #b * #b },
        _ => {
            let mut stmts = TokenStream::new();
            let mut result: Option<TokenStream> = None;
            let mut base = quote! { #b };
            let mut n = n;
            let mut k = 0usize;
            while n > 0 {
                if n & 1 == 1 {
                    result = Some(match result {
                        None => base.clone(),
                        Some(r) => {
                            let v = format_ident!("r{}", k);
                            stmts.extend(quote! { let #v = #r * #base; });
                            quote! { #v }
                        }
                    });
                }
                n >>= 1;
                if n > 0 {
                    let v = format_ident!("b{}", k);
                    stmts.extend(quote! { let #v = #base * #base; });
                    base = quote! { #v };
                }
                k += 1;
            }
            let r = result.unwrap_or(quote! { 1.0f64 });
            quote! { { #stmts #r } }
        }
    }
}

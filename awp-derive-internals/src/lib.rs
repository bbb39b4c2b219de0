//! The model compiler behind `awp_derive::model!`, as ordinary Rust on
//! `proc_macro2` so that it can be tested and benchmarked directly.
//!
//! The pipeline follows serde_derive's split:
//!
//! 1. [`parse`](ast::ModelFile): tokens → the model file as written, with spans;
//! 2. [`check`](check::check): resolve names, type-check expressions, lower
//!    them into the symbolic graph; every mistake is reported at once, each
//!    at its token;
//! 3. [`derive`](mechanics::derive): kinematics, energies and the
//!    equations of motion (each body's Newton–Euler equations projected
//!    onto the coordinates), symbolically, then [`jacobians`](jacobians::derive): their
//!    partial derivatives, for exact Jacobians at run time, and
//!    [`pins`](pins::derive): the joints' reactions by Newton–Euler;
//! 4. [`generate`](generate::generate): straight-line Rust (quote).
//!
//! Every stage records its mistakes in an error context (`ctxt.rs`, like
//! serde_derive's), which reports them together.

pub mod ast;
pub mod check;
mod ctxt;
mod emit;
pub mod equations;
pub mod generate;
pub mod jacobians;
pub mod mechanics;
mod parse;
pub mod pins;
pub mod resolved;

use std::time::{Duration, Instant};

use proc_macro2::TokenStream;

pub use awp_sym::FunctionOps;

/// What the compilation of one model cost and produced.
pub struct Report {
    /// Parsing and checking.
    pub check_time: Duration,
    /// Kinematics, energies and the equations of motion.
    pub derive_time: Duration,
    /// Scheduling and token generation.
    pub generate_time: Duration,
    /// Nodes in the expression graph at the end.
    pub graph_nodes: usize,
    /// Operation count of every generated function.
    pub functions: Vec<FunctionOps<String>>,
}

impl Report {
    /// Total macro time.
    pub fn total_time(&self) -> Duration {
        self.check_time + self.derive_time + self.generate_time
    }

    /// Operation count of the function named `name`.
    pub fn ops(&self, name: &str) -> Option<awp_sym::OpCount> {
        self.functions
            .iter()
            .find(|f| f.function == name)
            .map(|f| f.ops)
    }
}

/// The checked model and its equations, for tests that evaluate the
/// symbolic results directly.
pub fn derive_model(input: TokenStream) -> syn::Result<(resolved::Model, mechanics::Equations)> {
    let file: ast::ModelFile = syn::parse2(input)?;
    let mut model = check::check(file)?;
    let eq = mechanics::derive(&mut model)?;
    Ok((model, eq))
}

/// Compiles a model: the generated items and a report.
pub fn compile(input: TokenStream) -> syn::Result<(TokenStream, Report)> {
    let t0 = Instant::now();
    let file: ast::ModelFile = syn::parse2(input)?;
    let mut model = check::check(file)?;
    let t1 = Instant::now();
    let eq = mechanics::derive(&mut model)?;
    let derivatives = jacobians::derive(&mut model, &eq);
    let pin_equations = pins::derive(&mut model, &eq);
    let t2 = Instant::now();
    let (tokens, functions) = generate::generate(&model, &eq, &derivatives, &pin_equations)?;
    let t3 = Instant::now();
    Ok((
        tokens,
        Report {
            check_time: t1 - t0,
            derive_time: t2 - t1,
            generate_time: t3 - t2,
            graph_nodes: model.graph.len(),
            functions,
        },
    ))
}

/// The macro: generated items, or the errors as `compile_error!`s.
pub fn expand(input: TokenStream) -> TokenStream {
    match compile(input) {
        Ok((tokens, _)) => tokens,
        Err(e) => e.to_compile_error(),
    }
}

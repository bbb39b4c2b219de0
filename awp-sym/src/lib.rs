//! `awp-sym`: the small computer-algebra core behind `awp-derive`.
//!
//! * [`Graph`] — a hash-consed expression DAG whose smart constructors keep
//!   every node in canonical, simplified form;
//! * [`Graph::diff`] — exact, memoised symbolic differentiation;
//! * [`Graph::factored`] — common factors pulled out of sums (Horner's
//!   scheme), for cheaper code;
//! * [`Program`] — straight-line code with common sub-expressions computed
//!   once, and its [`OpCount`] ([`FunctionOps`]: one named function's);
//! * [`Printer`] — plain-text and LaTeX output.
//!
//! It knows nothing of mechanics or of Rust syntax, so that it can be tested
//! on its own.

mod diff;
mod eval;
mod factor;
mod graph;
mod print;
mod program;

pub use factor::Factored;
pub use graph::{Graph, Id, Node, Real};
pub use print::{Printer, Style};
pub use program::{power_by_squaring, power_muls, FunctionOps, Instr, OpCount, Operand, Program};

//! `awp_derive::model!`: a declarative multibody model in, its Lagrangian
//! equations of motion out, as specialised allocation-free Rust.
//!
//! This crate is a thin shim; the compiler is `awp-derive-internals`. The
//! model language is described in the project's README.

/// Declares a multibody model and derives its equations of motion.
///
/// See the README's "Model language" section for the syntax.
#[proc_macro]
pub fn model(input: proc_macro::TokenStream) -> proc_macro::TokenStream {
    awp_derive_internals::expand(input.into()).into()
}

//! The error context of a compilation, like serde_derive's `Ctxt`: every
//! stage records its mistakes here, each with the span of the offending
//! token, and [`Ctxt::check`] reports them all at once as one `syn::Error`.

use std::fmt::Display;

use proc_macro2::Span;

/// Collects the errors of one stage.
///
/// It must be consumed by [`Ctxt::check`]: dropping it unchecked is a bug
/// of the compiler (errors would be lost), and panics.
pub struct Ctxt {
    /// `None` once checked.
    errors: Option<Vec<syn::Error>>,
}

impl Ctxt {
    /// An empty context.
    pub fn new() -> Self {
        Ctxt {
            errors: Some(Vec::new()),
        }
    }

    /// Records the error `msg` at `span`.
    pub fn error_at(&mut self, span: Span, msg: impl Display) {
        self.syn_error(syn::Error::new(span, msg));
    }

    /// Records an error made elsewhere (e.g. by a lowering function).
    pub fn syn_error(&mut self, e: syn::Error) {
        self.errors
            .as_mut()
            .expect("an error context is used after check()")
            .push(e);
    }

    /// All recorded errors combined into one, or `Ok` if there were none.
    pub fn check(mut self) -> syn::Result<()> {
        let errors = self.errors.take().expect("check() is called once");
        let mut it = errors.into_iter();
        match it.next() {
            None => Ok(()),
            Some(mut first) => {
                for e in it {
                    first.combine(e);
                }
                Err(first)
            }
        }
    }
}

impl Default for Ctxt {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for Ctxt {
    fn drop(&mut self) {
        if self.errors.is_some() && !std::thread::panicking() {
            panic!("an error context was dropped without check()");
        }
    }
}

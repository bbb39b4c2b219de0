//! Section gathering: the sections of a model file, each given at most
//! once (bodies and markers any number of times), in a fixed shape.

use proc_macro2::Span;
use syn::{Expr, Ident};

use crate::ast::{BodyDecl, MarkerDecl, ParamDecl, Section};
use crate::ctxt::Ctxt;

/// The sections of a model file, gathered.
pub(super) struct Sections {
    /// `name "…";`, or the struct name in snake case.
    pub name: String,
    /// The generalised coordinates, in order (empty if missing: an error).
    pub coords: Vec<Ident>,
    pub params: Vec<ParamDecl>,
    pub gravity: Option<Expr>,
    pub bodies: Vec<BodyDecl>,
    pub markers: Vec<MarkerDecl>,
}

/// Gathers the sections; `ident` is the model struct's name, where a
/// missing section is reported.
pub(super) fn gather(sections: Vec<Section>, ident: &Ident, cx: &mut Ctxt) -> Sections {
    let mut name = None;
    let mut coords = None;
    let mut params = None;
    let mut gravity = None;
    let mut bodies = Vec::new();
    let mut markers = Vec::new();
    for s in sections {
        match s {
            Section::Name(lit) => {
                let msg = "the model's `name` is given twice";
                once(&mut name, lit.value(), lit.span(), msg, cx);
            }
            Section::Coordinates(span, list) => {
                let msg = "`coordinates` is given twice; list them all in one place";
                once(&mut coords, (span, list), span, msg, cx);
            }
            Section::Parameters(span, list) => {
                let msg = "`parameters` is given twice; declare them all in one place";
                once(&mut params, list, span, msg, cx);
            }
            Section::Gravity(span, e) => {
                once(&mut gravity, e, span, "`gravity` is given twice", cx);
            }
            Section::Body(b) => bodies.push(b),
            Section::Marker(m) => markers.push(m),
        }
    }
    Sections {
        name: name.unwrap_or_else(|| snake_case(&ident.to_string())),
        coords: coordinates(coords, ident, cx),
        params: params.unwrap_or_default(),
        gravity,
        bodies,
        markers,
    }
}

/// Stores a section's value, reporting `msg` at `span` if it was already
/// given (the last one wins, so that its contents are checked too).
fn once<T>(slot: &mut Option<T>, value: T, span: Span, msg: &str, cx: &mut Ctxt) {
    if slot.is_some() {
        cx.error_at(span, msg);
    }
    *slot = Some(value);
}

/// The coordinates: at least one, and the section must be there.
fn coordinates(coords: Option<(Span, Vec<Ident>)>, ident: &Ident, cx: &mut Ctxt) -> Vec<Ident> {
    match coords {
        Some((span, c)) if c.is_empty() => {
            cx.error_at(span, "a model needs at least one generalised coordinate");
            c
        }
        Some((_, c)) => c,
        None => {
            cx.error_at(
                ident.span(),
                "no `coordinates { … }`: list the model's generalised coordinates, in order",
            );
            Vec::new()
        }
    }
}

/// `MediumAwp` → `medium_awp`.
pub fn snake_case(s: &str) -> String {
    let mut out = String::new();
    for (i, ch) in s.chars().enumerate() {
        if ch.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(ch.to_lowercase());
        } else {
            out.push(ch);
        }
    }
    out
}

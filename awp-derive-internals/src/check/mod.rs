//! Checking: resolve every name of a parsed model file, type-check and
//! lower its expressions into the symbolic graph, and report every mistake
//! at once, each at the offending token.
//!
//! By concern: [`sections`] gathers the model file's sections, [`scope`]
//! lowers the parameter tree and knows the names in scope, [`expr`] types
//! and lowers expressions, [`bodies`] checks bodies, joints, their order
//! and markers, [`names`] the compile-time names they give. Each imports
//! only those before it in this list.

mod bodies;
mod expr;
pub mod names;
mod parts;
mod scope;
mod sections;

use awp_sym::{Graph, Id};
use syn::{Expr, Ident};

use crate::ast::ModelFile;
use crate::ctxt::Ctxt;
use crate::resolved::Model;
use expr::Lower;
pub use sections::snake_case;

/// Checks a parsed model file.
pub fn check(file: ModelFile) -> syn::Result<Model> {
    let mut cx = Ctxt::new();
    let s = sections::gather(file.sections, &file.ident, &mut cx);
    let mut graph = Graph::new();
    // Parameters come first among the graph's symbols.
    let (params, mut scope) = scope::parameters(&s.params, &mut graph, &mut cx);
    let n_param_symbols = graph.symbols().len();
    let (q, qd) = scope::coordinates(&s.coords, &mut scope, &mut graph, &mut cx);

    let mut lx = Lower {
        graph: &mut graph,
        scope: &scope,
        q: &q,
    };
    let names = bodies::BodyNames::new(&s.bodies, &mut cx);
    let (bodies, joints) = bodies::bodies(&names, &s.coords, &mut lx, &mut cx);
    if s.bodies.is_empty() {
        cx.error_at(file.ident.span(), "a model needs at least one `body`");
    }
    // Parents before children; a cycle is an error at each body in it.
    let body_order = bodies::order(&bodies, &s.bodies, &mut cx);
    let markers = bodies::markers(&s.markers, &names, &mut lx, &mut cx);
    let gravity = gravity(s.gravity.as_ref(), &file.ident, &mut lx, &mut cx);
    names::check_constants(&file.ident, &s.coords, &bodies, &markers, &joints, &mut cx);

    cx.check()?;
    let coord_spans = s.coords.iter().map(|c| c.span()).collect();
    Ok(Model {
        attrs: file.attrs,
        vis: file.vis,
        ident: file.ident,
        name: s.name,
        coords: s.coords,
        params: params.nodes,
        graph,
        param_access: params.access,
        n_param_symbols,
        q,
        qd,
        inputs: Vec::new(),
        gravity,
        bodies,
        body_order,
        joints,
        markers,
        coord_spans,
    })
}

/// The gravity vector, in ground axes.
fn gravity(e: Option<&Expr>, model: &Ident, lx: &mut Lower, cx: &mut Ctxt) -> [Id; 3] {
    match e {
        Some(e) => lx.vector(e, Some("gravity")).unwrap_or_else(|e| {
            cx.syn_error(e);
            [lx.graph.zero(); 3]
        }),
        None => {
            cx.error_at(
                model.span(),
                "no `gravity`: give the gravity vector in ground axes, e.g. `gravity [0, -g, 0];`",
            );
            [lx.graph.zero(); 3]
        }
    }
}

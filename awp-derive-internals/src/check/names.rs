//! Compile-time names: every coordinate, body, marker and joint becomes an
//! associated constant of the model struct, its index, named by its
//! upper-cased name (`w_fl` → `MediumAwp::W_FL`). Those names must be
//! unique and must not be the struct's other associated constants.

use std::collections::HashMap;

use proc_macro2::Span;
use syn::Ident;

use crate::ctxt::Ctxt;
use crate::resolved::{Body, Joint, Marker};

/// The associated constants every model struct has besides the index
/// constants: the inherent ones (`generate/mod.rs`) and those of
/// `awp_runtime::Model` (`generate/model_impl.rs`).
pub const RESERVED: &[&str] = &[
    "N",
    "EQUATIONS_TEXT",
    "EQUATIONS_LATEX",
    "NAME",
    "DESCRIPTION",
    "COORDINATES",
    "COORDINATE_UNITS",
    "BODIES",
    "BODY_PARENTS",
    "MARKERS",
    "MARKER_BODIES",
    "JOINTS",
    "PARAMETERS",
    "OP_COUNTS",
];

/// The constant of a name: `w_fl` → `W_FL`.
pub fn constant_name(name: &str) -> String {
    name.to_uppercase()
}

/// One named item: its kind, its name and where it is named.
struct Named {
    kind: &'static str,
    name: String,
    span: Span,
}

/// Refuses names whose constants clash with a reserved item or with each
/// other. A name given twice for the same kind is reported where that kind
/// is checked, not here.
pub(super) fn check_constants(
    model: &Ident,
    coords: &[Ident],
    bodies: &[Body],
    markers: &[Marker],
    joints: &[Joint],
    cx: &mut Ctxt,
) {
    let named = |kind, ident: &Ident| Named {
        kind,
        name: ident.to_string(),
        span: ident.span(),
    };
    let items = coords
        .iter()
        .map(|c| named("coordinate", c))
        .chain(bodies.iter().map(|b| named("body", &b.ident)))
        .chain(markers.iter().map(|m| named("marker", &m.ident)))
        .chain(joints.iter().map(|j| Named {
            kind: "joint",
            name: j.name.clone(),
            span: j.span,
        }));
    let mut seen: HashMap<String, Named> = HashMap::new();
    for item in items {
        let constant = constant_name(&item.name);
        if RESERVED.contains(&constant.as_str()) {
            cx.error_at(
                item.span,
                format!(
                    "{} `{}` would be the constant `{model}::{constant}`, which every model has already: rename the {}",
                    item.kind, item.name, item.kind
                ),
            );
        } else if let Some(first) = seen.get(&constant) {
            if first.kind != item.kind || first.name != item.name {
                cx.error_at(
                    item.span,
                    format!(
                        "{} `{}` and {} `{}` would both be the constant `{model}::{constant}`: rename one of them",
                        item.kind, item.name, first.kind, first.name
                    ),
                );
            }
        } else {
            seen.insert(constant, item);
        }
    }
}

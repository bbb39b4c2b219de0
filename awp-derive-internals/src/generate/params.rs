//! The parameters: the parameter structs (mirroring the parameter tree)
//! and `validate`, which refuses values outside their bounds.

use awp_sym::Factored;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

use super::support::{allow, Gen};
use crate::ast::ParamType;
use crate::emit::emit;
use crate::resolved::{InertiaSource, Model, ParamLeaf, ParamNode};

/// The parameter structs, innermost first; the root one is `name`.
pub(super) fn structs(
    model: &Model,
    nodes: &[ParamNode],
    name: &syn::Ident,
    root: bool,
) -> TokenStream {
    let vis = &model.vis;
    let mut out = TokenStream::new();
    let mut fields = TokenStream::new();
    for n in nodes {
        match n {
            ParamNode::Leaf(l) => fields.extend(leaf_field(l)),
            ParamNode::Group { ident, children } => {
                let sub = format_ident!("{}{}", name, camel(&ident.to_string()));
                out.extend(structs(model, children, &sub, false));
                let doc = format!(" Parameter group `{ident}`.");
                fields.extend(quote! { #[doc = #doc] pub #ident: #sub, });
            }
        }
    }
    let model_field = if root {
        quote! {
            /// Name of the model the file is for; checked against the model
            /// when present.
            #[serde(default, skip_serializing_if = "Option::is_none")]
            pub model: ::core::option::Option<::std::string::String>,
        }
    } else {
        TokenStream::new()
    };
    let doc = if root {
        format!(
            " Parameters of the `{}` model, as in its parameter file (JSON).",
            model.name
        )
    } else {
        " A group of parameters.".to_string()
    };
    out.extend(quote! {
        #[doc = #doc]
        #[derive(Clone, Debug, PartialEq,
                 ::awp_runtime::__private::serde::Serialize,
                 ::awp_runtime::__private::serde::Deserialize)]
        #[serde(crate = "::awp_runtime::__private::serde", deny_unknown_fields)]
        #[allow(non_snake_case, non_camel_case_types)]
        #vis struct #name {
            #model_field
            #fields
        }
    });
    out
}

/// The field of one parameter, with its type and bound in its doc.
fn leaf_field(l: &ParamLeaf) -> TokenStream {
    let ident = &l.ident;
    let (ty, what) = match l.ty {
        ParamType::Scalar => (quote! { f64 }, "scalar"),
        ParamType::Vec3 => (quote! { [f64; 3] }, "3-vector"),
        ParamType::Inertia => (
            quote! { [[f64; 3]; 3] },
            "inertia tensor (full symmetric matrix, rows)",
        ),
    };
    let bound = match &l.bound {
        Some(b) => format!(
            ", must be {} {}",
            if b.strict { ">" } else { ">=" },
            b.value
        ),
        None => String::new(),
    };
    let doc = format!(" `{}`: {what}{bound}.", l.name);
    quote! { #[doc = #doc] pub #ident: #ty, }
}

/// `front_cylinders` → `FrontCylinders`.
fn camel(s: &str) -> String {
    s.split('_')
        .filter(|p| !p.is_empty())
        .map(|p| {
            let mut c = p.chars();
            match c.next() {
                Some(f) => f.to_uppercase().chain(c).collect::<String>(),
                None => String::new(),
            }
        })
        .collect()
}

/// Every parameter of the tree, depth first.
pub(super) fn leaves<'a>(nodes: &'a [ParamNode], out: &mut Vec<&'a ParamLeaf>) {
    for n in nodes {
        match n {
            ParamNode::Leaf(l) => out.push(l),
            ParamNode::Group { children, .. } => leaves(children, out),
        }
    }
}

/// The inherent `validate`.
pub(super) fn validate(gen: &Gen) -> syn::Result<TokenStream> {
    let model = gen.model;
    let checks = leaf_checks(model);
    let (vpre, vbody, value_checks) = value_checks(model)?;
    let (model_name, params, allow) = (&model.name, &gen.params, allow());
    Ok(quote! {
        /// Refuses non-finite numbers, values outside their declared bounds,
        /// a body mass ≤ 0 and an inertia tensor that is not symmetric
        /// positive definite (or not physically realisable), naming each
        /// parameter; also a parameter file made for another model.
        #allow
        pub fn validate(p: &#params) -> ::core::result::Result<(), ::awp_runtime::InvalidParameters> {
            let mut issues = ::awp_runtime::checks::Issues::new();
            if let ::core::option::Option::Some(m) = &p.model {
                if m != #model_name {
                    issues.push("model", format!("this parameter set is for model `{}`, not `{}`", m, #model_name));
                }
            }
            #checks
            // Masses and moments are computed from parameters: skip that
            // when a parameter is already refused (e.g. not finite).
            if issues.is_empty() {
                #vpre #vbody
                #value_checks
            }
            issues.finish()
        }
    })
}

/// Checks of each parameter's value: finite, within its bound, a
/// realisable inertia.
fn leaf_checks(model: &Model) -> TokenStream {
    let mut all_leaves = Vec::new();
    leaves(&model.params, &mut all_leaves);
    let mut checks = TokenStream::new();
    for l in &all_leaves {
        let name = &l.name;
        let path = &l.path;
        match l.ty {
            ParamType::Scalar => {
                checks.extend(quote! { issues.finite(#name, p.#(#path).*); });
                if let Some(b) = &l.bound {
                    let v = b.value;
                    checks.extend(if b.strict {
                        quote! { issues.greater(#name, p.#(#path).*, #v); }
                    } else {
                        quote! { issues.at_least(#name, p.#(#path).*, #v); }
                    });
                }
            }
            ParamType::Vec3 => checks.extend(quote! {
                for (k, v) in p.#(#path).*.iter().enumerate() {
                    issues.finite(&format!("{}[{}]", #name, k), *v);
                }
            }),
            ParamType::Inertia => checks.extend(quote! { issues.inertia(#name, &p.#(#path).*); }),
        }
    }
    checks
}

/// Checks of the values computed from parameters: each body's mass > 0
/// and its `diag(…)` moments ≥ 0. Returns the program's prelude and body,
/// and the checks.
fn value_checks(model: &Model) -> syn::Result<(TokenStream, TokenStream, TokenStream)> {
    let mut value_roots = Vec::new();
    for b in &model.bodies {
        value_roots.push(b.mass);
        if let InertiaSource::Diag = b.inertia_source {
            value_roots.extend([b.inertia[0][0], b.inertia[1][1], b.inertia[2][2]]);
        }
    }
    let ve = emit(model, &mut Factored::new(&model.graph), &value_roots)?;
    let mut outputs = ve.outputs.iter();
    let mut checks = TokenStream::new();
    for b in &model.bodies {
        let mass_name = b
            .mass_name
            .clone()
            .unwrap_or_else(|| format!("mass of body `{}`", b.ident));
        let m = outputs.next().expect("one output per value");
        checks.extend(quote! { issues.greater(#mass_name, #m, 0.0); });
        if let InertiaSource::Diag = b.inertia_source {
            for axis in ["xx", "yy", "zz"] {
                let label = format!("I{axis} of body `{}`", b.ident);
                let v = outputs.next().expect("one output per value");
                checks.extend(quote! { issues.at_least(#label, #v, 0.0); });
            }
        }
    }
    Ok((ve.prelude, ve.body, checks))
}

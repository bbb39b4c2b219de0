//! The `impl awp_runtime::Model` of a model: its constants (names, units,
//! the tree of bodies, operation counts) and the functions, which call the
//! inherent ones.

use proc_macro2::TokenStream;
use quote::quote;

use super::kinematics::Kinematics;
use super::support::Gen;
use crate::resolved::{Model, Step};

/// The trait impl. `kin` gives the dispatch to the kinematic functions;
/// `parameters` the dotted parameter names.
pub(super) fn model_impl(gen: &Gen, kin: &Kinematics, parameters: &[String]) -> TokenStream {
    let model = gen.model;
    let (ident, params_ident, n) = (&model.ident, &gen.params, &gen.n);
    let (svec, smat) = (gen.svec(), gen.smat());
    let model_name = &model.name;
    let description = description(model);
    let coords: Vec<String> = model.coords.iter().map(|c| c.to_string()).collect();
    let units = coordinate_units(model);
    let bodies: Vec<String> = model.bodies.iter().map(|b| b.ident.to_string()).collect();
    let markers: Vec<String> = model.markers.iter().map(|m| m.ident.to_string()).collect();
    let marker_bodies: Vec<TokenStream> = model
        .markers
        .iter()
        .map(|m| match m.body {
            Some(b) => quote! { ::core::option::Option::Some(#b) },
            None => quote! { ::core::option::Option::None },
        })
        .collect();
    let body_parents = body_parents(model);
    let joint_infos = &kin.joint_infos;
    let op_counts = op_counts(gen);
    let functions = trait_functions(gen, kin);
    quote! {
        impl ::awp_runtime::Model<#n> for #ident {
            type Params = #params_ident;
            const NAME: &'static str = #model_name;
            const DESCRIPTION: &'static str = #description;
            const COORDINATES: [&'static str; #n] = [#(#coords),*];
            const COORDINATE_UNITS: [&'static str; #n] = [#(#units),*];
            const BODIES: &'static [&'static str] = &[#(#bodies),*];
            const MARKERS: &'static [&'static str] = &[#(#markers),*];
            const MARKER_BODIES: &'static [::core::option::Option<usize>] = &[#(#marker_bodies),*];
            const BODY_PARENTS: &'static [::core::option::Option<usize>] = &[#(#body_parents),*];
            const JOINTS: &'static [::awp_runtime::JointInfo] = &[#(#joint_infos),*];
            const PARAMETERS: &'static [&'static str] = &[#(#parameters),*];
            const EQUATIONS_TEXT: &'static str = #ident::EQUATIONS_TEXT;
            const EQUATIONS_LATEX: &'static str = #ident::EQUATIONS_LATEX;
            const OP_COUNTS: &'static [::awp_runtime::FunctionOps] = &[#(#op_counts),*];

            fn validate(p: &Self::Params) -> ::core::result::Result<(), ::awp_runtime::InvalidParameters> {
                Self::validate(p)
            }
            fn gravity(p: &Self::Params) -> ::awp_runtime::__private::nalgebra::Vector3<f64> { Self::gravity(p) }
            fn mass_matrix(p: &Self::Params, q: &#svec) -> #smat { Self::mass_matrix(p, q) }
            fn bias(p: &Self::Params, q: &#svec, qd: &#svec) -> #svec { Self::bias(p, q, qd) }
            fn dynamics(p: &Self::Params, q: &#svec, qd: &#svec, markers: &mut [::awp_runtime::MarkerKinematics<#n>]) -> (#smat, #svec) {
                Self::dynamics(p, q, qd, markers)
            }
            fn kinetic_energy(p: &Self::Params, q: &#svec, qd: &#svec) -> f64 { Self::kinetic_energy(p, q, qd) }
            fn potential_energy(p: &Self::Params, q: &#svec) -> f64 { Self::potential_energy(p, q) }
            fn equation_jacobians(p: &Self::Params, q: &#svec, qd: &#svec) -> ::awp_runtime::EquationJacobians<#n> {
                Self::equation_jacobians(p, q, qd)
            }
            fn markers(p: &Self::Params, q: &#svec, qd: &#svec, out: &mut [::awp_runtime::MarkerKinematics<#n>]) {
                Self::markers(p, q, qd, out)
            }
            fn bodies_and_joints(p: &Self::Params, q: &#svec, qd: &#svec, bodies: &mut [::awp_runtime::BodyKinematics<#n>], joints: &mut [::awp_runtime::JointFrame]) {
                Self::bodies_and_joints(p, q, qd, bodies, joints)
            }
            fn dynamics_portable(p: &Self::Params, q: &#svec, qd: &#svec, markers: &mut [::awp_runtime::MarkerKinematics<#n>]) -> (#smat, #svec) {
                Self::dynamics_portable(p, q, qd, markers)
            }
            fn markers_portable(p: &Self::Params, q: &#svec, qd: &#svec, out: &mut [::awp_runtime::MarkerKinematics<#n>]) {
                Self::markers_portable(p, q, qd, out)
            }
            fn marker_jacobian_derivatives(p: &Self::Params, q: &#svec, out: &mut [[::awp_runtime::__private::nalgebra::SMatrix<f64, 3, #n>; #n]]) {
                Self::marker_jacobian_derivatives(p, q, out)
            }
            #functions
        }
    }
}

/// The trait's functions that reach a marker, body or joint by index, and
/// the pin reactions.
fn trait_functions(gen: &Gen, kin: &Kinematics) -> TokenStream {
    let model = gen.model;
    let (n, svec) = (&gen.n, gen.svec());
    let (marker_arms, marker_bias_arms) = (&kin.marker_arms, &kin.marker_bias_arms);
    let (body_arms, joint_arms) = (&kin.body_arms, &kin.joint_arms);
    let mass_properties = &kin.mass_properties;
    let n_markers = model.markers.len();
    let n_bodies = model.bodies.len();
    let n_joints = model.joints.len();
    quote! {
        fn pin_reactions(p: &Self::Params, q: &#svec, qd: &#svec, qdd: &#svec, loads: &::awp_runtime::ElementLoads, out: &mut [::awp_runtime::PinReaction]) {
            Self::pin_reactions(p, q, qd, qdd, loads, out)
        }
        fn pin_reactions_portable(p: &Self::Params, q: &#svec, qd: &#svec, qdd: &#svec, loads: &::awp_runtime::ElementLoads, out: &mut [::awp_runtime::PinReaction]) {
            Self::pin_reactions_portable(p, q, qd, qdd, loads, out)
        }

        fn marker(p: &Self::Params, index: usize, q: &#svec, qd: &#svec) -> ::awp_runtime::MarkerKinematics<#n> {
            match index {
                #(#marker_arms)*
                _ => panic!("marker index {} out of range: the model has {} markers", index, #n_markers),
            }
        }
        fn marker_acceleration_bias(p: &Self::Params, index: usize, q: &#svec, qd: &#svec) -> ::awp_runtime::__private::nalgebra::Vector3<f64> {
            match index {
                #(#marker_bias_arms)*
                _ => panic!("marker index {} out of range: the model has {} markers", index, #n_markers),
            }
        }
        fn body(p: &Self::Params, index: usize, q: &#svec, qd: &#svec) -> ::awp_runtime::BodyKinematics<#n> {
            match index {
                #(#body_arms)*
                _ => panic!("body index {} out of range: the model has {} bodies", index, #n_bodies),
            }
        }
        fn mass_properties(p: &Self::Params) -> ::std::vec::Vec<::awp_runtime::BodyMass> {
            #mass_properties
        }
        fn joint(p: &Self::Params, index: usize, q: &#svec) -> ::awp_runtime::JointFrame {
            match index {
                #(#joint_arms)*
                _ => panic!("joint index {} out of range: the model has {} joints", index, #n_joints),
            }
        }
    }
}

/// The model file's doc comment.
fn description(model: &Model) -> String {
    model
        .attrs
        .iter()
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) if nv.path.is_ident("doc") => match &nv.value {
                syn::Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value().trim().to_string()),
                _ => None,
            },
            _ => None,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// `rad` for a coordinate that appears in a rotation angle (it turns a
/// body), `m` for the others.
fn coordinate_units(model: &Model) -> Vec<&'static str> {
    (0..model.n())
        .map(|i| {
            let s = model.q_symbol(i);
            let turns = model
                .bodies
                .iter()
                .flat_map(|b| &b.steps)
                .any(|st| match st {
                    Step::Rotate(_, angle) => model.graph.depends_on(*angle, s),
                    _ => false,
                });
            if turns {
                "rad"
            } else {
                "m"
            }
        })
        .collect()
}

fn body_parents(model: &Model) -> Vec<TokenStream> {
    model
        .bodies
        .iter()
        .map(|b| match b.parent {
            Some(p) => quote! { ::core::option::Option::Some(#p) },
            None => quote! { ::core::option::Option::None },
        })
        .collect()
}

/// `FunctionOps { … }` of every generated function.
fn op_counts(gen: &Gen) -> Vec<TokenStream> {
    gen.stats
        .iter()
        .map(|s| {
            let f = &s.function;
            let (a, m, d, t) = (s.ops.add, s.ops.mul, s.ops.div, s.ops.trig);
            quote! { ::awp_runtime::FunctionOps { function: #f, ops: ::awp_runtime::OpCount { add: #a, mul: #m, div: #d, trig: #t } } }
        })
        .collect()
}

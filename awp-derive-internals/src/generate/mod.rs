//! Generation: the checked model and its equations → Rust items.
//!
//! By concern: [`params`] gives the parameter structs and `validate`,
//! [`dynamics`] M(q), h(q, q̇), the fused `dynamics`, the energies and
//! the derivatives of M, h and the markers' Jacobians,
//! [`kinematics`] the markers, bodies and joints, [`pins`] the pin
//! reactions, [`model_impl`] the
//! `impl awp_runtime::Model`, [`names`] the index constants (`W_FL`);
//! [`support`] is what they share (the
//! compilation of one function, the layout of its outputs). Each imports
//! only `support` and, for `model_impl`, `kinematics`.

mod dynamics;
mod kinematics;
mod model_impl;
mod names;
mod params;
mod pins;
mod support;

use awp_sym::{FunctionOps, Style};
use proc_macro2::TokenStream;
use quote::quote;

use crate::equations;
use crate::jacobians::Derivatives;
use crate::mechanics::Equations;
use crate::pins::PinEquations;
use crate::resolved::Model;
use support::Gen;

/// Generates all items of a model, and the operation count of each
/// generated function.
pub fn generate(
    model: &Model,
    eq: &Equations,
    derivatives: &Derivatives,
    pin_equations: &PinEquations,
) -> syn::Result<(TokenStream, Vec<FunctionOps<String>>)> {
    let mut gen = Gen::new(model);
    let mut dynamics = dynamics::functions(&mut gen, eq)?;
    dynamics.extend(dynamics::jacobians(&mut gen, derivatives)?);
    dynamics.extend(kinematics::fused(&mut gen, eq)?);
    dynamics.extend(pins::pin_reactions(&mut gen, pin_equations)?);
    let kin = kinematics::kinematics(&mut gen, eq)?;
    let validate = params::validate(&gen)?;
    let structs = params::structs(model, &model.params, &gen.params, true);
    let mut leaves = Vec::new();
    params::leaves(&model.params, &mut leaves);
    let parameters: Vec<String> = leaves.iter().map(|l| l.name.clone()).collect();
    let model_impl = model_impl::model_impl(&gen, &kin, &parameters);

    let text = equations::full(model, eq, Style::Text);
    let latex = equations::full(model, eq, Style::Latex);
    let (attrs, vis, ident, n) = (&model.attrs, &model.vis, &model.ident, &gen.n);
    let kinematics = &kin.functions;
    let index_constants = names::index_constants(model);
    let tokens = quote! {
        #(#attrs)*
        #[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
        #vis struct #ident;

        #structs

        impl #ident {
            /// Number of generalised coordinates.
            pub const N: usize = #n;
            /// The derived equations of motion, plain text.
            pub const EQUATIONS_TEXT: &'static str = #text;
            /// The derived equations of motion, LaTeX.
            pub const EQUATIONS_LATEX: &'static str = #latex;
            #index_constants
            #dynamics
            #kinematics
            #validate
        }

        #model_impl
    };
    Ok((tokens, gen.stats))
}

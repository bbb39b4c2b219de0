//! `pin_reactions`: every joint's reaction by Newton–Euler from q̈ and the
//! elements' loads, one program ([`crate::pins`] derives it).

use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::support::{Dispatched, Gen, Layout};
use crate::pins::PinEquations;

/// The dispatched `pin_reactions` of the model.
pub(super) fn pin_reactions(gen: &mut Gen, pins: &PinEquations) -> syn::Result<TokenStream> {
    let mut l = Layout::default();
    let slots: Vec<_> = pins
        .reactions
        .iter()
        .map(|r| l.push(r.iter().copied()))
        .collect();
    let e = gen.compile("pin_reactions", l.roots())?;
    let (pre, body) = (&e.prelude, &e.body);
    let sets = slots.iter().enumerate().map(|(j, r)| {
        let o = &e.outputs[r.clone()];
        let (force, moment) = (gen.vec3(&o[0..3]), gen.vec3(&o[3..6]));
        let j = Literal::usize_unsuffixed(j);
        quote! { out[#j] = ::awp_runtime::PinReaction { force: #force, moment: #moment }; }
    });
    let model = gen.model;
    let (nb, nj) = (
        Literal::usize_unsuffixed(model.bodies.len()),
        Literal::usize_unsuffixed(model.joints.len()),
    );
    let (params, svec) = (gen.params.clone(), gen.svec());
    let doc = format!(
        " Every joint's reaction (`JOINTS` order) by Newton–Euler at (q, q̇, q̈) under the elements' `loads`, into `out`, one slot per joint. Generated code: {}.",
        e.program.op_count()
    );
    Ok(Dispatched {
        doc: &doc,
        name: "pin_reactions",
        args: quote! {
            p: &#params,
            q: &#svec,
            qd: &#svec,
            qdd: &#svec,
            loads: &::awp_runtime::ElementLoads,
            out: &mut [::awp_runtime::PinReaction]
        },
        pass: quote! { p, q, qd, qdd, loads, out },
        ret: quote! { () },
        body: quote! {
            // The input symbols read these arrays by name.
            let ::awp_runtime::ElementLoads { force, moment, joint_moment } = *loads;
            assert!(
                force.len() >= #nb && moment.len() >= #nb && joint_moment.len() >= #nj && out.len() >= #nj,
                "one load slot per body and per joint, one reaction slot per joint"
            );
            #pre #body
            #(#sets)*
        },
    }
    .tokens())
}

//! The kinematics: one function per marker (and its acceleration bias),
//! per body and per joint, and the match arms by which the trait reaches
//! them by index.

use awp_sym::Style;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::support::{
    allow, doc_lines, BodySlots, Dispatched, Gen, JointSlots, Layout, MarkerSlots,
};
use crate::equations;
use crate::mechanics::{BodyEq, Equations, JointEq, MarkerEq};
use crate::resolved::{Body, Joint, Marker, PartMass};

/// The kinematic functions and how the trait impl dispatches to them.
#[derive(Default)]
pub(super) struct Kinematics {
    /// The inherent functions.
    pub functions: TokenStream,
    /// `index => Self::marker_x(p, q, qd),` for each marker.
    pub marker_arms: Vec<TokenStream>,
    /// The same for the markers' acceleration biases.
    pub marker_bias_arms: Vec<TokenStream>,
    pub body_arms: Vec<TokenStream>,
    pub joint_arms: Vec<TokenStream>,
    /// `JointInfo { … }` of each joint.
    pub joint_infos: Vec<TokenStream>,
    /// The body of the trait's `mass_properties`.
    pub mass_properties: TokenStream,
}

pub(super) fn kinematics(gen: &mut Gen, eq: &Equations) -> syn::Result<Kinematics> {
    let model = gen.model;
    let mut k = Kinematics::default();
    for (i, (m, me)) in model.markers.iter().zip(&eq.markers).enumerate() {
        let (f, fb) = marker(gen, m, me, &mut k.functions)?;
        let i = Literal::usize_unsuffixed(i);
        k.marker_arms.push(quote! { #i => Self::#f(p, q, qd), });
        k.marker_bias_arms
            .push(quote! { #i => Self::#fb(p, q, qd), });
    }
    for (i, (b, be)) in model.bodies.iter().zip(&eq.bodies).enumerate() {
        let f = body(gen, b, be, &mut k.functions)?;
        let i = Literal::usize_unsuffixed(i);
        k.body_arms.push(quote! { #i => Self::#f(p, q, qd), });
    }
    for (i, (j, je)) in model.joints.iter().zip(&eq.joints).enumerate() {
        let f = joint(gen, j, je, &mut k.functions)?;
        let i = Literal::usize_unsuffixed(i);
        k.joint_arms.push(quote! { #i => Self::#f(p, q), });
        k.joint_infos.push(joint_info(j));
    }
    k.mass_properties = mass_properties(gen)?;
    Ok(k)
}

/// The roots of a rigid body's mass properties: mass, CoG, inertia by rows.
fn mass_roots(m: &PartMass) -> Vec<awp_sym::Id> {
    let mut r = vec![m.mass];
    r.extend(m.cog);
    r.extend(m.inertia.iter().flatten());
    r
}

/// `MassProperties { … }` from 13 outputs.
fn mass_value(gen: &Gen, o: &[TokenStream]) -> TokenStream {
    let (mass, cog, inertia) = (&o[0], gen.vec3(&o[1..4]), gen.mat3(&o[4..13]));
    quote! { ::awp_runtime::MassProperties { mass: #mass, cog: #cog, inertia: #inertia } }
}

/// Every body's combined mass properties and its parts', in body axes
/// (one function: parameters only).
fn mass_properties(gen: &mut Gen) -> syn::Result<TokenStream> {
    let model = gen.model;
    let mut roots = Vec::new();
    for b in &model.bodies {
        let combined = PartMass {
            mass: b.mass,
            cog: b.cog,
            inertia: b.inertia,
        };
        roots.extend(mass_roots(&combined));
        for (_, part) in &b.parts {
            roots.extend(mass_roots(part));
        }
    }
    let e = gen.compile("mass_properties", &roots)?;
    let mut chunks = e.outputs.chunks(13);
    let mut bodies = Vec::new();
    for b in &model.bodies {
        let combined = mass_value(gen, chunks.next().expect("13 per body"));
        let parts = b.parts.iter().map(|(name, _)| {
            let v = mass_value(gen, chunks.next().expect("13 per part"));
            quote! { (#name, #v) }
        });
        let parts: Vec<TokenStream> = parts.collect();
        bodies.push(
            quote! { ::awp_runtime::BodyMass { combined: #combined, parts: vec![#(#parts),*] } },
        );
    }
    let (pre, body) = (&e.prelude, &e.body);
    Ok(quote! { #pre #body vec![#(#bodies),*] })
}

/// `marker_<name>` and `marker_<name>_acceleration_bias`, into `out`;
/// returns their names.
fn marker(
    gen: &mut Gen,
    m: &Marker,
    me: &MarkerEq,
    out: &mut TokenStream,
) -> syn::Result<(syn::Ident, syn::Ident)> {
    let name = m.ident.to_string();
    let mut layout = Layout::default();
    let slots = MarkerSlots::push(&mut layout, me);
    let e = gen.compile(&format!("marker {name}"), layout.roots())?;
    let (pre, body) = (&e.prelude, &e.body);
    let kinematics = gen.marker_kinematics(&e.outputs, &slots);
    let f = format_ident!("marker_{}", m.ident);
    let doc = doc_lines(&format!(
        "Marker `{name}` on `{}`: position, velocity and Jacobian ∂r/∂q, ground axes.\n\nGenerated code: {}\n\n```text\n{}```",
        m.carrier(&gen.model.bodies),
        e.program.op_count(),
        equations::render(gen.model, Style::Text, &[
            ("x".into(), me.position[0]),
            ("y".into(), me.position[1]),
            ("z".into(), me.position[2]),
        ])
    ));
    let (allow, params, n, svec) = (allow(), gen.params.clone(), gen.n.clone(), gen.svec());
    out.extend(quote! {
        #doc
        #allow
        pub fn #f(p: &#params, q: &#svec, qd: &#svec) -> ::awp_runtime::MarkerKinematics<#n> {
            #pre #body
            #kinematics
        }
    });
    let e = gen.compile(
        &format!("marker {name} acceleration bias"),
        &me.acceleration_bias,
    )?;
    let (pre, body) = (&e.prelude, &e.body);
    let a = gen.vec3(&e.outputs);
    let fb = format_ident!("marker_{}_acceleration_bias", m.ident);
    let doc = format!(" J̇·q̇ of marker `{name}`: its acceleration at q̈ = 0, ground axes (m/s²).");
    out.extend(quote! {
        #[doc = #doc]
        #allow
        pub fn #fb(p: &#params, q: &#svec, qd: &#svec) -> ::awp_runtime::__private::nalgebra::Vector3<f64> { #pre #body #a }
    });
    Ok((f, fb))
}

/// `body_<name>`, into `out`; returns its name.
fn body(gen: &mut Gen, b: &Body, be: &BodyEq, out: &mut TokenStream) -> syn::Result<syn::Ident> {
    let name = b.ident.to_string();
    let mut l = Layout::default();
    let slots = BodySlots::push(&mut l, b, be);
    let e = gen.compile(&format!("body {name}"), l.roots())?;
    let (pre, body) = (&e.prelude, &e.body);
    let value = slots.value(gen, &e.outputs);
    let f = format_ident!("body_{}", b.ident);
    let doc = doc_lines(&format!(
        "Body `{name}`: mass, inertia, rotation, CoG motion (ground axes) and angular velocity (body axes), with their Jacobians.\n\nGenerated code: {}\n\n```text\n{}```",
        e.program.op_count(),
        equations::render(gen.model, Style::Text, &[
            ("omega_x".into(), be.omega[0]),
            ("omega_y".into(), be.omega[1]),
            ("omega_z".into(), be.omega[2]),
        ])
    ));
    let (allow, params, n, svec) = (allow(), gen.params.clone(), gen.n.clone(), gen.svec());
    out.extend(quote! {
        #doc
        #allow
        pub fn #f(p: &#params, q: &#svec, qd: &#svec) -> ::awp_runtime::BodyKinematics<#n> {
            #pre #body
            #value
        }
    });
    Ok(f)
}

/// `joint_<name>`, into `out`; returns its name.
fn joint(gen: &mut Gen, j: &Joint, je: &JointEq, out: &mut TokenStream) -> syn::Result<syn::Ident> {
    let mut l = Layout::default();
    let slots = JointSlots::push(&mut l, je);
    let e = gen.compile(&format!("joint {}", j.name), l.roots())?;
    let (pre, body) = (&e.prelude, &e.body);
    let value = slots.value(gen, &e.outputs);
    let f = format_ident!("joint_{}", j.name);
    let bodies = &gen.model.bodies;
    let doc = format!(
        " Revolute joint `{}` between `{}` (parent) and `{}`: pivot point, axis and the parent's rotation, ground axes.",
        j.name, bodies[j.parent].ident, bodies[j.child].ident
    );
    let (allow, params, svec) = (allow(), gen.params.clone(), gen.svec());
    out.extend(quote! {
        #[doc = #doc]
        #allow
        pub fn #f(p: &#params, q: &#svec) -> ::awp_runtime::JointFrame {
            #pre #body
            #value
        }
    });
    Ok(f)
}

/// `markers` (every marker's kinematics) and `bodies_and_joints` (every
/// body's kinematics and every joint's frame), each one program sharing
/// its common terms, where the per-item functions would each recompute
/// the same rotations: what the events' indicators need at once, and
/// what the run-time recursion over the bodies that the generated pin
/// reactions are checked against needs.
pub(super) fn fused(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let mut l = Layout::default();
    let slots: Vec<MarkerSlots> = eq
        .markers
        .iter()
        .map(|me| MarkerSlots::push(&mut l, me))
        .collect();
    let e = gen.compile("markers (fused)", l.roots())?;
    let (pre, body) = (&e.prelude, &e.body);
    let sets = slots.iter().enumerate().map(|(i, s)| {
        let (i, v) = (
            Literal::usize_unsuffixed(i),
            gen.marker_kinematics(&e.outputs, s),
        );
        quote! { out[#i] = #v; }
    });
    let n_markers = Literal::usize_unsuffixed(eq.markers.len());
    let (params, n, svec) = (gen.params.clone(), gen.n.clone(), gen.svec());
    let doc = format!(" Every marker's kinematics into `out` (one slot per marker), in one program. Generated code: {}.", e.program.op_count());
    let mut out = Dispatched {
        doc: &doc,
        name: "markers",
        args: quote! { p: &#params, q: &#svec, qd: &#svec, out: &mut [::awp_runtime::MarkerKinematics<#n>] },
        pass: quote! { p, q, qd, out },
        ret: quote! { () },
        body: quote! {
            assert!(out.len() >= #n_markers, "one slot per marker");
            #pre #body
            #(#sets)*
        },
    }
    .tokens();
    out.extend(bodies_and_joints(gen, eq)?);
    Ok(out)
}

/// `bodies_and_joints`: every body's kinematics and every joint's frame,
/// one program.
fn bodies_and_joints(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let (params, n, svec) = (gen.params.clone(), gen.n.clone(), gen.svec());
    let model = gen.model;
    let mut l = Layout::default();
    let body_slots: Vec<BodySlots> = model
        .bodies
        .iter()
        .zip(&eq.bodies)
        .map(|(b, be)| BodySlots::push(&mut l, b, be))
        .collect();
    let joint_slots: Vec<JointSlots> = eq
        .joints
        .iter()
        .map(|je| JointSlots::push(&mut l, je))
        .collect();
    let e = gen.compile("bodies and joints (fused)", l.roots())?;
    let (pre, body) = (&e.prelude, &e.body);
    let body_sets = body_slots.iter().enumerate().map(|(i, s)| {
        let (i, v) = (Literal::usize_unsuffixed(i), s.value(gen, &e.outputs));
        quote! { bodies[#i] = #v; }
    });
    let joint_sets = joint_slots.iter().enumerate().map(|(i, s)| {
        let (i, v) = (Literal::usize_unsuffixed(i), s.value(gen, &e.outputs));
        quote! { joints[#i] = #v; }
    });
    let (nb, nj) = (
        Literal::usize_unsuffixed(model.bodies.len()),
        Literal::usize_unsuffixed(model.joints.len()),
    );
    let doc = format!(" Every body's kinematics and every joint's frame into `bodies` and `joints` (one slot each), in one program. Generated code: {}.", e.program.op_count());
    let allow = allow();
    Ok(quote! {
        #[doc = #doc]
        #allow
        pub fn bodies_and_joints(
            p: &#params,
            q: &#svec,
            qd: &#svec,
            bodies: &mut [::awp_runtime::BodyKinematics<#n>],
            joints: &mut [::awp_runtime::JointFrame]
        ) {
            assert!(bodies.len() >= #nb && joints.len() >= #nj, "one slot per body and per joint");
            #pre #body
            #(#body_sets)*
            #(#joint_sets)*
        }
    })
}

/// The `JointInfo` of a joint, for `Model::JOINTS`.
fn joint_info(j: &Joint) -> TokenStream {
    let (name, parent, child, coordinate) = (&j.name, j.parent, j.child, j.coordinate);
    let axis = match j.axis {
        0 => quote! { ::awp_runtime::Axis::X },
        1 => quote! { ::awp_runtime::Axis::Y },
        _ => quote! { ::awp_runtime::Axis::Z },
    };
    quote! {
        ::awp_runtime::JointInfo { name: #name, parent: #parent, child: #child, axis: #axis, coordinate: #coordinate }
    }
}

//! The kinematics: one function per marker (and its acceleration bias),
//! per body and per joint, and the match arms by which the trait reaches
//! them by index.

use awp_sym::Style;
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use super::support::{allow, doc_lines, Gen, Layout, MarkerSlots};
use crate::equations;
use crate::mechanics::{BodyEq, Equations, JointEq, MarkerEq};
use crate::resolved::{Body, Joint, Marker};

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
    Ok(k)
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
        "Marker `{name}` on body `{}`: position, velocity and Jacobian ∂r/∂q, ground axes.\n\nGenerated code: {}\n\n```text\n{}```",
        gen.model.bodies[m.body].ident,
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
    let mass = l.push([b.mass]);
    let inertia = l.push33(&b.inertia);
    let rotation = l.push33(&be.rotation);
    let cog = l.push3(&be.cog);
    let vel = l.push3(&be.velocity);
    let omega = l.push3(&be.omega);
    let jv = l.push_cols(&be.jac_velocity);
    let jw = l.push_cols(&be.jac_omega);
    let ab = l.push3(&be.acceleration_bias);
    let wb = l.push3(&be.angular_acceleration_bias);
    let e = gen.compile(&format!("body {name}"), l.roots())?;
    let o = &e.outputs;
    let (pre, body) = (&e.prelude, &e.body);
    let mass = &o[mass.start];
    let inertia = gen.mat3(&o[inertia]);
    let rotation = gen.mat3(&o[rotation]);
    let cog = gen.vec3(&o[cog]);
    let vel = gen.vec3(&o[vel]);
    let omega = gen.vec3(&o[omega]);
    let jv = gen.jac(&o[jv]);
    let jw = gen.jac(&o[jw]);
    let ab = gen.vec3(&o[ab]);
    let wb = gen.vec3(&o[wb]);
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
            ::awp_runtime::BodyKinematics {
                mass: #mass, inertia: #inertia, rotation: #rotation, cog: #cog,
                velocity: #vel, omega: #omega, jac_velocity: #jv, jac_omega: #jw,
                acceleration_bias: #ab, angular_acceleration_bias: #wb,
            }
        }
    });
    Ok(f)
}

/// `joint_<name>`, into `out`; returns its name.
fn joint(gen: &mut Gen, j: &Joint, je: &JointEq, out: &mut TokenStream) -> syn::Result<syn::Ident> {
    let mut l = Layout::default();
    let pivot = l.push3(&je.pivot);
    let axis = l.push3(&je.axis);
    let rot = l.push33(&je.parent_rotation);
    let e = gen.compile(&format!("joint {}", j.name), l.roots())?;
    let o = &e.outputs;
    let (pre, body) = (&e.prelude, &e.body);
    let pivot = gen.vec3(&o[pivot]);
    let axis = gen.vec3(&o[axis]);
    let rot = gen.mat3(&o[rot]);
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
            ::awp_runtime::JointFrame { pivot: #pivot, axis: #axis, parent_rotation: #rot }
        }
    });
    Ok(f)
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

//! The dynamics: mass matrix M(q), bias h(q, q̇), both fused with the
//! markers' kinematics, the energies and gravity.

use awp_sym::{Id, Style};
use proc_macro2::{Literal, TokenStream};
use quote::quote;

use super::support::{
    allow, doc_lines, mirrored, upper, upper_triangle, Dispatched, Gen, Layout, MarkerSlots,
};
use crate::equations;
use crate::jacobians::Derivatives;
use crate::mechanics::Equations;

/// The inherent functions `mass_matrix`, `bias`, `dynamics`,
/// `kinetic_energy`, `potential_energy` and `gravity`.
pub(super) fn functions(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let mut out = mass_matrix(gen, eq)?;
    out.extend(bias(gen, eq)?);
    out.extend(dynamics(gen, eq)?);
    out.extend(energies(gen, eq)?);
    out.extend(gravity(gen)?);
    Ok(out)
}

fn mass_matrix(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let n_usize = gen.model.n();
    let e = gen.compile("mass_matrix", &upper(&eq.mass_matrix))?;
    let entries = mirrored(n_usize, &e.outputs);
    let (pre, body) = (&e.prelude, &e.body);
    let items: Vec<(String, Id)> = upper_triangle(n_usize)
        .map(|(i, j)| (format!("M[{i}][{j}]"), eq.mass_matrix[i][j]))
        .collect();
    let doc = doc_lines(&format!(
        "Mass matrix M(q) (symmetric): M_ij = Σ_b m_b·J_v,i·J_v,j + J_ω,i·I_b·J_ω,j (= ∂²T/∂q̇_i∂q̇_j).\n\n{}: {}\n\n```text\n{}```",
        "Generated code",
        e.program.op_count(),
        equations::render(gen.model, Style::Text, &items)
    ));
    let (allow, params, n, svec, smat) = (allow(), &gen.params, &gen.n, gen.svec(), gen.smat());
    Ok(quote! {
        #doc
        #allow
        pub fn mass_matrix(p: &#params, q: &#svec) -> #smat {
            #pre #body
            ::awp_runtime::__private::nalgebra::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#entries),*])
        }
    })
}

fn bias(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let e = gen.compile("bias", &eq.bias)?;
    let (pre, body, outs) = (&e.prelude, &e.body, &e.outputs);
    let items: Vec<(String, Id)> = (0..gen.model.n())
        .map(|i| (format!("h[{i}]"), eq.bias[i]))
        .collect();
    let doc = doc_lines(&format!(
        "Bias vector h(q, q̇): each body's Newton–Euler equations projected onto the coordinates,\nh_i = Σ_b m_b·J_v,i·(J̇_v·q̇ − g) + J_ω,i·(I_b·J̇_ω·q̇ + ω × I_b·ω) (body axes for ω),\nequal to Lagrange's Σ_j ∂p_i/∂q_j·q̇_j − ∂T/∂q_i + ∂V/∂q_i, so that M(q)·q̈ + h(q, q̇) = Q.\n\nGenerated code: {}\n\n```text\n{}```",
        e.program.op_count(),
        equations::render(gen.model, Style::Text, &items)
    ));
    let (allow, params, n, svec) = (allow(), &gen.params, &gen.n, gen.svec());
    Ok(quote! {
        #doc
        #allow
        pub fn bias(p: &#params, q: &#svec, qd: &#svec) -> #svec {
            #pre #body
            ::awp_runtime::__private::nalgebra::SVector::<f64, #n>::from_column_slice(&[#(#outs),*])
        }
    })
}

/// Everything an integrator needs at each step, in one program, so that
/// the trigonometric and kinematic terms the mass matrix, the bias and the
/// markers share are computed once.
fn dynamics(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let n_usize = gen.model.n();
    let mut layout = Layout::default();
    let m_slots = layout.push(upper(&eq.mass_matrix));
    let h_slots = layout.push(eq.bias.iter().copied());
    let marker_slots: Vec<MarkerSlots> = eq
        .markers
        .iter()
        .map(|me| MarkerSlots::push(&mut layout, me))
        .collect();
    let e = gen.compile("dynamics", layout.roots())?;
    let (pre, body, o) = (&e.prelude, &e.body, &e.outputs);
    let entries = mirrored(n_usize, &o[m_slots]);
    let h_outs = &o[h_slots];
    let mut marker_sets = TokenStream::new();
    for (m, slots) in marker_slots.iter().enumerate() {
        let kinematics = gen.marker_kinematics(o, slots);
        let ml = Literal::usize_unsuffixed(m);
        marker_sets.extend(quote! { markers[#ml] = #kinematics; });
    }
    let n_markers = gen.model.markers.len();
    let n_markers_lit = Literal::usize_unsuffixed(n_markers);
    let doc = format!(
        " M(q), h(q, q̇) and every marker's kinematics in one go, sharing their common terms; `markers` needs one entry per marker ({n_markers}). Generated code: {}.",
        e.program.op_count()
    );
    let (params, n, svec, smat) = (&gen.params, &gen.n, gen.svec(), gen.smat());
    let na = quote! { ::awp_runtime::__private::nalgebra };
    let markers_ty = quote! { &mut [::awp_runtime::MarkerKinematics<#n>] };
    Ok(Dispatched {
        doc: &doc,
        name: "dynamics",
        args: quote! { p: &#params, q: &#svec, qd: &#svec, markers: #markers_ty },
        pass: quote! { p, q, qd, markers },
        ret: quote! { (#smat, #svec) },
        body: quote! {
            assert!(markers.len() >= #n_markers_lit, "one marker slot per marker");
            #pre #body
            #marker_sets
            (
                #na::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#entries),*]),
                #na::SVector::<f64, #n>::from_column_slice(&[#(#h_outs),*]),
            )
        },
    }
    .tokens())
}

/// Kinetic and potential energy.
fn energies(gen: &mut Gen, eq: &Equations) -> syn::Result<TokenStream> {
    let (allow, params, svec) = (allow(), gen.params.clone(), gen.svec());
    let e = gen.compile("kinetic_energy", &[eq.kinetic])?;
    let (pre, body, out) = (&e.prelude, &e.body, &e.outputs[0]);
    let t_doc = doc_lines(&format!(
        "Kinetic energy T = Σ_b ½·m_b·|v_b|² + ½·ω_bᵀ·I_b·ω_b (J).\n\n```text\n{}```",
        equations::render(gen.model, Style::Text, &[("T".into(), eq.kinetic)])
    ));
    let kinetic = quote! {
        #t_doc
        #allow
        pub fn kinetic_energy(p: &#params, q: &#svec, qd: &#svec) -> f64 { #pre #body #out }
    };
    let e = gen.compile("potential_energy", &[eq.potential])?;
    let (pre, body, out) = (&e.prelude, &e.body, &e.outputs[0]);
    let v_doc = doc_lines(&format!(
        "Potential energy of gravity V = −Σ_b m_b·g·r_b (J).\n\n```text\n{}```",
        equations::render(gen.model, Style::Text, &[("V".into(), eq.potential)])
    ));
    Ok(quote! {
        #kinetic
        #v_doc
        #allow
        pub fn potential_energy(p: &#params, q: &#svec) -> f64 { #pre #body #out }
    })
}

fn gravity(gen: &mut Gen) -> syn::Result<TokenStream> {
    let model = gen.model;
    let e = gen.compile("gravity", &model.gravity)?;
    let (pre, body) = (&e.prelude, &e.body);
    let gv = gen.vec3(&e.outputs);
    let (allow, params) = (allow(), &gen.params);
    Ok(quote! {
        /// Gravity vector in ground axes (m/s²).
        #allow
        pub fn gravity(p: &#params) -> ::awp_runtime::__private::nalgebra::Vector3<f64> { #pre #body #gv }
    })
}

/// `equation_jacobians` (∂M/∂q_k, ∂h/∂q, ∂h/∂q̇) and
/// `marker_jacobian_derivatives` (∂J/∂q_k of every marker).
pub(super) fn jacobians(gen: &mut Gen, d: &Derivatives) -> syn::Result<TokenStream> {
    let n_usize = gen.model.n();
    let mut layout = Layout::default();
    let dm: Vec<_> = d
        .mass_matrix
        .iter()
        .map(|m| layout.push(upper(m)))
        .collect();
    let hq = layout.push(d.bias_q.iter().flatten().copied());
    let hqd = layout.push(d.bias_qd.iter().flatten().copied());
    let e = gen.compile("equation_jacobians", layout.roots())?;
    let (pre, body, o) = (&e.prelude, &e.body, &e.outputs);
    let (allow, params, n, svec) = (allow(), &gen.params, &gen.n, gen.svec());
    let na = quote! { ::awp_runtime::__private::nalgebra };
    let dm_mats = dm.iter().map(|r| {
        let entries = mirrored(n_usize, &o[r.clone()]);
        quote! { #na::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#entries),*]) }
    });
    let (hq_o, hqd_o) = (&o[hq], &o[hqd]);
    let doc = format!(
        " The partial derivatives of the equations of motion at (q, q̇), differentiated symbolically: ∂M/∂q_k for each k, ∂h/∂q and ∂h/∂q̇ (entry (i, k) = ∂h_i/∂q_k, ∂h_i/∂q̇_k). Generated code: {}.",
        e.program.op_count()
    );
    let mut out = quote! {
        #[doc = #doc]
        #allow
        pub fn equation_jacobians(p: &#params, q: &#svec, qd: &#svec) -> ::awp_runtime::EquationJacobians<#n> {
            #pre #body
            ::awp_runtime::EquationJacobians {
                mass_matrix: [#(#dm_mats),*],
                bias_q: #na::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#hq_o),*]),
                bias_qd: #na::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#hqd_o),*]),
            }
        }
    };
    out.extend(marker_jacobian_derivatives(gen, d)?);
    Ok(out)
}

/// `marker_jacobian_derivatives`: ∂J/∂q_k of every marker, into one slot
/// per marker.
fn marker_jacobian_derivatives(gen: &mut Gen, d: &Derivatives) -> syn::Result<TokenStream> {
    let mut layout = Layout::default();
    let slots: Vec<Vec<_>> = d
        .marker_jacobians
        .iter()
        .map(|per_q| per_q.iter().map(|cols| layout.push_cols(cols)).collect())
        .collect();
    let e = gen.compile("marker_jacobian_derivatives", layout.roots())?;
    let (pre, body, o) = (&e.prelude, &e.body, &e.outputs);
    let mut sets = TokenStream::new();
    for (m, per_q) in slots.iter().enumerate() {
        let ml = Literal::usize_unsuffixed(m);
        let mats = per_q.iter().map(|r| gen.jac(&o[r.clone()]));
        sets.extend(quote! { out[#ml] = [#(#mats),*]; });
    }
    let n_markers = Literal::usize_unsuffixed(d.marker_jacobians.len());
    let (allow, params, n, svec) = (allow(), &gen.params, &gen.n, gen.svec());
    let doc = format!(
        " ∂J/∂q_k (k = 0 … N−1) of every marker's Jacobian J = ∂r/∂q, ground axes, into `out` (one slot per marker). Generated code: {}.",
        e.program.op_count()
    );
    Ok(quote! {
        #[doc = #doc]
        #allow
        pub fn marker_jacobian_derivatives(
            p: &#params,
            q: &#svec,
            out: &mut [[::awp_runtime::__private::nalgebra::SMatrix<f64, 3, #n>; #n]],
        ) {
            assert!(out.len() >= #n_markers, "one slot per marker");
            #pre #body
            #sets
        }
    })
}

//! Generation: the checked model and its equations → Rust items.

use awp_sym::{Id, Style};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::ast::ParamType;
use crate::emit::{emit, Emitted};
use crate::equations;
use crate::mechanics::{Equations, Mat3, Vec3};
use crate::resolved::{InertiaSource, Model, ParamNode};

/// Operation count of one generated function.
pub struct FunctionStats {
    pub function: String,
    pub ops: awp_sym::OpCount,
}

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

fn doc_lines(text: &str) -> TokenStream {
    let lines = text.lines().map(|l| format!(" {l}"));
    quote! { #(#[doc = #lines])* }
}

/// The parameter structs, innermost first.
fn param_structs(model: &Model, nodes: &[ParamNode], name: &syn::Ident, root: bool) -> TokenStream {
    let vis = &model.vis;
    let mut out = TokenStream::new();
    let mut fields = TokenStream::new();
    for n in nodes {
        match n {
            ParamNode::Leaf(l) => {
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
                fields.extend(quote! { #[doc = #doc] pub #ident: #ty, });
            }
            ParamNode::Group { ident, children } => {
                let sub = format_ident!("{}{}", name, camel(&ident.to_string()));
                out.extend(param_structs(model, children, &sub, false));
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

fn leaves<'a>(nodes: &'a [ParamNode], out: &mut Vec<&'a crate::resolved::ParamLeaf>) {
    for n in nodes {
        match n {
            ParamNode::Leaf(l) => out.push(l),
            ParamNode::Group { children, .. } => leaves(children, out),
        }
    }
}

struct Gen<'a> {
    model: &'a Model,
    stats: Vec<FunctionStats>,
    n: Literal,
}

impl Gen<'_> {
    fn compile(&mut self, function: &str, roots: &[Id]) -> syn::Result<Emitted> {
        let e = emit(self.model, roots)?;
        self.stats.push(FunctionStats {
            function: function.to_string(),
            ops: e.program.op_count(),
        });
        Ok(e)
    }

    fn vec3(&self, xs: &[TokenStream]) -> TokenStream {
        quote! { ::awp_runtime::__private::nalgebra::Vector3::new(#(#xs),*) }
    }

    fn mat3(&self, xs: &[TokenStream]) -> TokenStream {
        quote! { ::awp_runtime::__private::nalgebra::Matrix3::new(#(#xs),*) }
    }

    /// 3×N matrix from its N columns (the outputs are laid out column by
    /// column).
    fn jac(&self, cols: &[TokenStream]) -> TokenStream {
        let n = &self.n;
        quote! { ::awp_runtime::__private::nalgebra::SMatrix::<f64, 3, #n>::from_column_slice(&[#(#cols),*]) }
    }
}

fn flat3(v: &Vec3) -> Vec<Id> {
    v.to_vec()
}

fn flat33(m: &Mat3) -> Vec<Id> {
    m.iter().flatten().copied().collect()
}

fn flat_cols(cols: &[Vec3]) -> Vec<Id> {
    cols.iter().flatten().copied().collect()
}

/// Generates all items of a model.
pub fn generate(model: &Model, eq: &Equations) -> syn::Result<(TokenStream, Vec<FunctionStats>)> {
    let n_usize = model.n();
    let mut gen = Gen {
        model,
        stats: Vec::new(),
        n: Literal::usize_unsuffixed(n_usize),
    };
    let ident = &model.ident;
    let vis = &model.vis;
    let params_ident = format_ident!("{}Params", ident);
    let n = gen.n.clone();
    let na = quote! { ::awp_runtime::__private::nalgebra };
    let svec = quote! { #na::SVector<f64, #n> };
    let smat = quote! { #na::SMatrix<f64, #n, #n> };
    let allow = quote! {
        #[allow(unused_variables, unused_parens, non_snake_case, clippy::all, clippy::pedantic)]
    };

    // Mass matrix: the upper triangle, mirrored.
    let mut upper = Vec::new();
    for i in 0..n_usize {
        for j in i..n_usize {
            upper.push(eq.mass_matrix[i][j]);
        }
    }
    let e = gen.compile("mass_matrix", &upper)?;
    let mut entries = vec![TokenStream::new(); n_usize * n_usize];
    let mut k = 0;
    for i in 0..n_usize {
        for j in i..n_usize {
            entries[i * n_usize + j] = e.outputs[k].clone();
            entries[j * n_usize + i] = e.outputs[k].clone();
            k += 1;
        }
    }
    let (pre, body) = (&e.prelude, &e.body);
    let mut m_items = Vec::new();
    for i in 0..n_usize {
        for j in i..n_usize {
            m_items.push((format!("M[{i}][{j}]"), eq.mass_matrix[i][j]));
        }
    }
    let m_doc = doc_lines(&format!(
        "Mass matrix M(q) (symmetric), from M_ij = ∂²T/∂q̇_i∂q̇_j.\n\n{}: {}\n\n```text\n{}```",
        "Generated code",
        e.program.op_count(),
        equations::render(model, Style::Text, &m_items)
    ));
    let mass_matrix = quote! {
        #m_doc
        #allow
        pub fn mass_matrix(p: &#params_ident, q: &#svec) -> #smat {
            #pre #body
            #na::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#entries),*])
        }
    };

    let e = gen.compile("bias", &eq.bias)?;
    let (pre, body, outs) = (&e.prelude, &e.body, &e.outputs);
    let h_items: Vec<(String, Id)> = (0..n_usize)
        .map(|i| (format!("h[{i}]"), eq.bias[i]))
        .collect();
    let h_doc = doc_lines(&format!(
        "Bias vector h(q, q̇): h_i = Σ_j ∂p_i/∂q_j·q̇_j − ∂T/∂q_i + ∂V/∂q_i with p = ∂T/∂q̇,\nso that M(q)·q̈ + h(q, q̇) = Q.\n\nGenerated code: {}\n\n```text\n{}```",
        e.program.op_count(),
        equations::render(model, Style::Text, &h_items)
    ));
    let bias = quote! {
        #h_doc
        #allow
        pub fn bias(p: &#params_ident, q: &#svec, qd: &#svec) -> #svec {
            #pre #body
            #na::SVector::<f64, #n>::from_column_slice(&[#(#outs),*])
        }
    };

    // Everything an integrator needs at each step, in one program, so that
    // the trigonometric and kinematic terms the mass matrix, the bias and
    // the markers share are computed once.
    let mut roots = upper.clone();
    roots.extend(eq.bias.iter().copied());
    for me in &eq.markers {
        roots.extend(flat3(&me.position));
        roots.extend(flat3(&me.velocity));
        roots.extend(flat_cols(&me.jacobian));
    }
    let e = gen.compile("dynamics", &roots)?;
    let (pre, body) = (&e.prelude, &e.body);
    let n_upper = upper.len();
    let mut entries = vec![TokenStream::new(); n_usize * n_usize];
    let mut k = 0;
    for i in 0..n_usize {
        for j in i..n_usize {
            entries[i * n_usize + j] = e.outputs[k].clone();
            entries[j * n_usize + i] = e.outputs[k].clone();
            k += 1;
        }
    }
    let h_outs = &e.outputs[n_upper..n_upper + n_usize];
    let per_marker = 6 + 3 * n_usize;
    let mut marker_sets = TokenStream::new();
    for m in 0..model.markers.len() {
        let o = &e.outputs
            [n_upper + n_usize + m * per_marker..n_upper + n_usize + (m + 1) * per_marker];
        let pos = gen.vec3(&o[0..3]);
        let vel = gen.vec3(&o[3..6]);
        let jac = gen.jac(&o[6..]);
        let ml = Literal::usize_unsuffixed(m);
        marker_sets.extend(quote! {
            markers[#ml] = ::awp_runtime::MarkerKinematics { position: #pos, velocity: #vel, jacobian: #jac };
        });
    }
    let n_markers_lit = Literal::usize_unsuffixed(model.markers.len());
    let d_doc = format!(
        " M(q), h(q, q̇) and every marker's kinematics in one go, sharing their common terms; `markers` needs one entry per marker ({}). Generated code: {}.",
        model.markers.len(),
        e.program.op_count()
    );
    let dynamics = quote! {
        #[doc = #d_doc]
        #allow
        pub fn dynamics(
            p: &#params_ident,
            q: &#svec,
            qd: &#svec,
            markers: &mut [::awp_runtime::MarkerKinematics<#n>],
        ) -> (#smat, #svec) {
            assert!(markers.len() >= #n_markers_lit, "one marker slot per marker");
            #pre #body
            #marker_sets
            (
                #na::SMatrix::<f64, #n, #n>::from_row_slice(&[#(#entries),*]),
                #na::SVector::<f64, #n>::from_column_slice(&[#(#h_outs),*]),
            )
        }
    };

    let e = gen.compile("kinetic_energy", &[eq.kinetic])?;
    let (pre, body, out) = (&e.prelude, &e.body, &e.outputs[0]);
    let t_doc = doc_lines(&format!(
        "Kinetic energy T = Σ_b ½·m_b·|v_b|² + ½·ω_bᵀ·I_b·ω_b (J).\n\n```text\n{}```",
        equations::render(model, Style::Text, &[("T".into(), eq.kinetic)])
    ));
    let kinetic = quote! {
        #t_doc
        #allow
        pub fn kinetic_energy(p: &#params_ident, q: &#svec, qd: &#svec) -> f64 { #pre #body #out }
    };
    let e = gen.compile("potential_energy", &[eq.potential])?;
    let (pre, body, out) = (&e.prelude, &e.body, &e.outputs[0]);
    let v_doc = doc_lines(&format!(
        "Potential energy of gravity V = −Σ_b m_b·g·r_b (J).\n\n```text\n{}```",
        equations::render(model, Style::Text, &[("V".into(), eq.potential)])
    ));
    let potential = quote! {
        #v_doc
        #allow
        pub fn potential_energy(p: &#params_ident, q: &#svec) -> f64 { #pre #body #out }
    };
    let e = gen.compile("gravity", &model.gravity)?;
    let (pre, body) = (&e.prelude, &e.body);
    let gv = gen.vec3(&e.outputs);
    let gravity = quote! {
        /// Gravity vector in ground axes (m/s²).
        #allow
        pub fn gravity(p: &#params_ident) -> #na::Vector3<f64> { #pre #body #gv }
    };

    // Markers.
    let mut marker_fns = TokenStream::new();
    let mut marker_arms = Vec::new();
    let mut marker_bias_arms = Vec::new();
    for (k, (m, me)) in model.markers.iter().zip(&eq.markers).enumerate() {
        let name = m.ident.to_string();
        let mut roots = flat3(&me.position);
        roots.extend(flat3(&me.velocity));
        roots.extend(flat_cols(&me.jacobian));
        let e = gen.compile(&format!("marker {name}"), &roots)?;
        let (pre, body) = (&e.prelude, &e.body);
        let pos = gen.vec3(&e.outputs[0..3]);
        let vel = gen.vec3(&e.outputs[3..6]);
        let jac = gen.jac(&e.outputs[6..]);
        let f = format_ident!("marker_{}", m.ident);
        let doc = doc_lines(&format!(
            "Marker `{name}` on body `{}`: position, velocity and Jacobian ∂r/∂q, ground axes.\n\nGenerated code: {}\n\n```text\n{}```",
            model.bodies[m.body].ident,
            e.program.op_count(),
            equations::render(model, Style::Text, &[
                ("x".into(), me.position[0]),
                ("y".into(), me.position[1]),
                ("z".into(), me.position[2]),
            ])
        ));
        marker_fns.extend(quote! {
            #doc
            #allow
            pub fn #f(p: &#params_ident, q: &#svec, qd: &#svec) -> ::awp_runtime::MarkerKinematics<#n> {
                #pre #body
                ::awp_runtime::MarkerKinematics { position: #pos, velocity: #vel, jacobian: #jac }
            }
        });
        let e = gen.compile(
            &format!("marker {name} acceleration bias"),
            &me.acceleration_bias,
        )?;
        let (pre, body) = (&e.prelude, &e.body);
        let a = gen.vec3(&e.outputs);
        let fb = format_ident!("marker_{}_acceleration_bias", m.ident);
        let doc =
            format!(" J̇·q̇ of marker `{name}`: its acceleration at q̈ = 0, ground axes (m/s²).");
        marker_fns.extend(quote! {
            #[doc = #doc]
            #allow
            pub fn #fb(p: &#params_ident, q: &#svec, qd: &#svec) -> #na::Vector3<f64> { #pre #body #a }
        });
        let k = Literal::usize_unsuffixed(k);
        marker_arms.push(quote! { #k => Self::#f(p, q, qd), });
        marker_bias_arms.push(quote! { #k => Self::#fb(p, q, qd), });
    }

    // Bodies.
    let mut body_fns = TokenStream::new();
    let mut body_arms = Vec::new();
    for (k, (b, be)) in model.bodies.iter().zip(&eq.bodies).enumerate() {
        let name = b.ident.to_string();
        let mut roots = vec![b.mass];
        roots.extend(flat33(&b.inertia));
        roots.extend(flat33(&be.rotation));
        roots.extend(flat3(&be.cog));
        roots.extend(flat3(&be.velocity));
        roots.extend(flat3(&be.omega));
        roots.extend(flat_cols(&be.jac_velocity));
        roots.extend(flat_cols(&be.jac_omega));
        roots.extend(flat3(&be.acceleration_bias));
        roots.extend(flat3(&be.angular_acceleration_bias));
        let e = gen.compile(&format!("body {name}"), &roots)?;
        let o = &e.outputs;
        let (pre, body) = (&e.prelude, &e.body);
        let mass = &o[0];
        let inertia = gen.mat3(&o[1..10]);
        let rotation = gen.mat3(&o[10..19]);
        let cog = gen.vec3(&o[19..22]);
        let vel = gen.vec3(&o[22..25]);
        let omega = gen.vec3(&o[25..28]);
        let jv = gen.jac(&o[28..28 + 3 * n_usize]);
        let jw = gen.jac(&o[28 + 3 * n_usize..28 + 6 * n_usize]);
        let ab = gen.vec3(&o[28 + 6 * n_usize..31 + 6 * n_usize]);
        let wb = gen.vec3(&o[31 + 6 * n_usize..34 + 6 * n_usize]);
        let f = format_ident!("body_{}", b.ident);
        let doc = doc_lines(&format!(
            "Body `{name}`: mass, inertia, rotation, CoG motion (ground axes) and angular velocity (body axes), with their Jacobians.\n\nGenerated code: {}\n\n```text\n{}```",
            e.program.op_count(),
            equations::render(model, Style::Text, &[
                ("omega_x".into(), be.omega[0]),
                ("omega_y".into(), be.omega[1]),
                ("omega_z".into(), be.omega[2]),
            ])
        ));
        body_fns.extend(quote! {
            #doc
            #allow
            pub fn #f(p: &#params_ident, q: &#svec, qd: &#svec) -> ::awp_runtime::BodyKinematics<#n> {
                #pre #body
                ::awp_runtime::BodyKinematics {
                    mass: #mass, inertia: #inertia, rotation: #rotation, cog: #cog,
                    velocity: #vel, omega: #omega, jac_velocity: #jv, jac_omega: #jw,
                    acceleration_bias: #ab, angular_acceleration_bias: #wb,
                }
            }
        });
        let k = Literal::usize_unsuffixed(k);
        body_arms.push(quote! { #k => Self::#f(p, q, qd), });
    }

    // Joints.
    let mut joint_fns = TokenStream::new();
    let mut joint_arms = Vec::new();
    let mut joint_infos = Vec::new();
    for (k, (j, je)) in model.joints.iter().zip(&eq.joints).enumerate() {
        let mut roots = flat3(&je.pivot);
        roots.extend(flat3(&je.axis));
        roots.extend(flat33(&je.parent_rotation));
        let e = gen.compile(&format!("joint {}", j.name), &roots)?;
        let o = &e.outputs;
        let (pre, body) = (&e.prelude, &e.body);
        let pivot = gen.vec3(&o[0..3]);
        let axis = gen.vec3(&o[3..6]);
        let rot = gen.mat3(&o[6..15]);
        let f = format_ident!("joint_{}", j.name);
        let doc = format!(
            " Revolute joint `{}` between `{}` (parent) and `{}`: pivot point, axis and the parent's rotation, ground axes.",
            j.name, model.bodies[j.parent].ident, model.bodies[j.child].ident
        );
        joint_fns.extend(quote! {
            #[doc = #doc]
            #allow
            pub fn #f(p: &#params_ident, q: &#svec) -> ::awp_runtime::JointFrame {
                #pre #body
                ::awp_runtime::JointFrame { pivot: #pivot, axis: #axis, parent_rotation: #rot }
            }
        });
        let kl = Literal::usize_unsuffixed(k);
        joint_arms.push(quote! { #kl => Self::#f(p, q), });
        let name = &j.name;
        let parent = j.parent;
        let child = j.child;
        let coordinate = j.coordinate;
        let axis = match j.axis {
            0 => quote! { ::awp_runtime::Axis::X },
            1 => quote! { ::awp_runtime::Axis::Y },
            _ => quote! { ::awp_runtime::Axis::Z },
        };
        joint_infos.push(quote! {
            ::awp_runtime::JointInfo { name: #name, parent: #parent, child: #child, axis: #axis, coordinate: #coordinate }
        });
    }

    // Validation of parameter values.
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
    let mut value_roots = Vec::new();
    for b in &model.bodies {
        value_roots.push(b.mass);
        if let InertiaSource::Diag = b.inertia_source {
            value_roots.extend([b.inertia[0][0], b.inertia[1][1], b.inertia[2][2]]);
        }
    }
    let ve = emit(model, &value_roots)?;
    let (vpre, vbody) = (&ve.prelude, &ve.body);
    let mut k = 0;
    let mut value_checks = TokenStream::new();
    for b in &model.bodies {
        let mass_name = b
            .mass_name
            .clone()
            .unwrap_or_else(|| format!("mass of body `{}`", b.ident));
        let m = &ve.outputs[k];
        k += 1;
        value_checks.extend(quote! { issues.greater(#mass_name, #m, 0.0); });
        if let InertiaSource::Diag = b.inertia_source {
            for axis in ["xx", "yy", "zz"] {
                let label = format!("I{axis} of body `{}`", b.ident);
                let v = &ve.outputs[k];
                k += 1;
                value_checks.extend(quote! { issues.at_least(#label, #v, 0.0); });
            }
        }
    }
    let model_name = &model.name;
    let validate = quote! {
        /// Refuses non-finite numbers, values outside their declared bounds,
        /// a body mass ≤ 0 and an inertia tensor that is not symmetric
        /// positive definite (or not physically realisable), naming each
        /// parameter; also a parameter file made for another model.
        #allow
        pub fn validate(p: &#params_ident) -> ::core::result::Result<(), ::awp_runtime::InvalidParameters> {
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
    };

    // Constants and texts.
    let structs = param_structs(model, &model.params, &params_ident, true);
    let coords: Vec<String> = model.coords.iter().map(|c| c.to_string()).collect();
    let bodies: Vec<String> = model.bodies.iter().map(|b| b.ident.to_string()).collect();
    // A coordinate that appears in a rotation angle turns a body.
    let units: Vec<&str> = (0..model.n())
        .map(|i| {
            let s = model.q_symbol(i);
            let turns = model
                .bodies
                .iter()
                .flat_map(|b| &b.steps)
                .any(|st| match st {
                    crate::resolved::Step::Rotate(_, angle) => model.graph.depends_on(*angle, s),
                    _ => false,
                });
            if turns {
                "rad"
            } else {
                "m"
            }
        })
        .collect();
    let markers: Vec<String> = model.markers.iter().map(|m| m.ident.to_string()).collect();
    let marker_bodies: Vec<usize> = model.markers.iter().map(|m| m.body).collect();
    let body_parents: Vec<TokenStream> = model
        .bodies
        .iter()
        .map(|b| match b.parent {
            Some(p) => quote! { ::core::option::Option::Some(#p) },
            None => quote! { ::core::option::Option::None },
        })
        .collect();
    let params: Vec<String> = all_leaves.iter().map(|l| l.name.clone()).collect();
    let text = equations::full(model, eq, Style::Text);
    let latex = equations::full(model, eq, Style::Latex);
    let description: String = model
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
        .join("\n");
    let attrs = &model.attrs;
    let op_counts: Vec<TokenStream> = gen
        .stats
        .iter()
        .map(|s| {
            let f = &s.function;
            let (a, m, d, t) = (s.ops.add, s.ops.mul, s.ops.div, s.ops.trig);
            quote! { ::awp_runtime::OpCount { function: #f, add: #a, mul: #m, div: #d, trig: #t } }
        })
        .collect();
    let n_markers = model.markers.len();
    let n_bodies = model.bodies.len();
    let n_joints = model.joints.len();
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
            #mass_matrix
            #bias
            #dynamics
            #kinetic
            #potential
            #gravity
            #marker_fns
            #body_fns
            #joint_fns
            #validate
        }

        impl ::awp_runtime::Model<#n> for #ident {
            type Params = #params_ident;
            const NAME: &'static str = #model_name;
            const DESCRIPTION: &'static str = #description;
            const COORDINATES: [&'static str; #n] = [#(#coords),*];
            const COORDINATE_UNITS: [&'static str; #n] = [#(#units),*];
            const BODIES: &'static [&'static str] = &[#(#bodies),*];
            const MARKERS: &'static [&'static str] = &[#(#markers),*];
            const MARKER_BODIES: &'static [usize] = &[#(#marker_bodies),*];
            const BODY_PARENTS: &'static [::core::option::Option<usize>] = &[#(#body_parents),*];
            const JOINTS: &'static [::awp_runtime::JointInfo] = &[#(#joint_infos),*];
            const PARAMETERS: &'static [&'static str] = &[#(#params),*];
            const EQUATIONS_TEXT: &'static str = #text;
            const EQUATIONS_LATEX: &'static str = #latex;
            const OP_COUNTS: &'static [::awp_runtime::OpCount] = &[#(#op_counts),*];

            fn validate(p: &Self::Params) -> ::core::result::Result<(), ::awp_runtime::InvalidParameters> {
                Self::validate(p)
            }
            fn gravity(p: &Self::Params) -> #na::Vector3<f64> { Self::gravity(p) }
            fn mass_matrix(p: &Self::Params, q: &#svec) -> #smat { Self::mass_matrix(p, q) }
            fn bias(p: &Self::Params, q: &#svec, qd: &#svec) -> #svec { Self::bias(p, q, qd) }
            fn dynamics(p: &Self::Params, q: &#svec, qd: &#svec, markers: &mut [::awp_runtime::MarkerKinematics<#n>]) -> (#smat, #svec) {
                Self::dynamics(p, q, qd, markers)
            }
            fn kinetic_energy(p: &Self::Params, q: &#svec, qd: &#svec) -> f64 { Self::kinetic_energy(p, q, qd) }
            fn potential_energy(p: &Self::Params, q: &#svec) -> f64 { Self::potential_energy(p, q) }
            fn marker(p: &Self::Params, index: usize, q: &#svec, qd: &#svec) -> ::awp_runtime::MarkerKinematics<#n> {
                match index {
                    #(#marker_arms)*
                    _ => panic!("marker index {} out of range: the model has {} markers", index, #n_markers),
                }
            }
            fn marker_acceleration_bias(p: &Self::Params, index: usize, q: &#svec, qd: &#svec) -> #na::Vector3<f64> {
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
            fn joint(p: &Self::Params, index: usize, q: &#svec) -> ::awp_runtime::JointFrame {
                match index {
                    #(#joint_arms)*
                    _ => panic!("joint index {} out of range: the model has {} joints", index, #n_joints),
                }
            }
        }
    };
    Ok((tokens, gen.stats))
}

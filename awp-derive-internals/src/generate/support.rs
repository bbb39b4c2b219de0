//! What every part of generation shares: the compiler of one function
//! (recording its operation count), the output layout of a program, the
//! token shapes of vectors and matrices, and doc comments.

use std::ops::Range;

use awp_sym::{Factored, FunctionOps, Id};
use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote};

use crate::emit::{emit, Emitted};
use crate::mechanics::{BodyEq, JointEq, MarkerEq, Mat3, Vec3};
use crate::resolved::{Body, Model};

/// Compiles the functions of one model, recording their operation counts.
pub(super) struct Gen<'a> {
    pub model: &'a Model,
    pub stats: Vec<FunctionOps<String>>,
    /// N, as a literal.
    pub n: Literal,
    /// The parameter struct's name.
    pub params: syn::Ident,
    /// The model's graph with its sums factored, shared by every function.
    pub factored: Factored,
}

impl<'a> Gen<'a> {
    pub fn new(model: &'a Model) -> Self {
        Gen {
            model,
            stats: Vec::new(),
            n: Literal::usize_unsuffixed(model.n()),
            params: format_ident!("{}Params", model.ident),
            factored: Factored::new(&model.graph),
        }
    }

    /// Compiles `roots` into the body of the generated function `function`.
    pub fn compile(&mut self, function: &str, roots: &[Id]) -> syn::Result<Emitted> {
        let e = emit(self.model, &mut self.factored, roots)?;
        self.stats.push(FunctionOps {
            function: function.to_string(),
            ops: e.program.op_count(),
        });
        Ok(e)
    }

    /// `SVector<f64, N>`.
    pub fn svec(&self) -> TokenStream {
        let n = &self.n;
        quote! { ::awp_runtime::__private::nalgebra::SVector<f64, #n> }
    }

    /// `SMatrix<f64, N, N>`.
    pub fn smat(&self) -> TokenStream {
        let n = &self.n;
        quote! { ::awp_runtime::__private::nalgebra::SMatrix<f64, #n, #n> }
    }

    pub fn vec3(&self, xs: &[TokenStream]) -> TokenStream {
        quote! { ::awp_runtime::__private::nalgebra::Vector3::new(#(#xs),*) }
    }

    pub fn mat3(&self, xs: &[TokenStream]) -> TokenStream {
        quote! { ::awp_runtime::__private::nalgebra::Matrix3::new(#(#xs),*) }
    }

    /// 3×N matrix from its N columns (the outputs are laid out column by
    /// column).
    pub fn jac(&self, cols: &[TokenStream]) -> TokenStream {
        let n = &self.n;
        quote! { ::awp_runtime::__private::nalgebra::SMatrix::<f64, 3, #n>::from_column_slice(&[#(#cols),*]) }
    }

    /// `MarkerKinematics { … }` from a marker's outputs.
    pub fn marker_kinematics(&self, o: &[TokenStream], s: &MarkerSlots) -> TokenStream {
        let pos = self.vec3(&o[s.position.clone()]);
        let vel = self.vec3(&o[s.velocity.clone()]);
        let jac = self.jac(&o[s.jacobian.clone()]);
        quote! { ::awp_runtime::MarkerKinematics { position: #pos, velocity: #vel, jacobian: #jac } }
    }
}

/// The attribute on every generated function.
pub(super) fn allow() -> TokenStream {
    quote! {
        #[allow(unused_variables, unused_parens, non_snake_case, clippy::all, clippy::pedantic)]
    }
}

/// A hot generated function, `pub fn #name(#args) -> #ret { #body }`,
/// compiled twice where the processor may differ from the one it was
/// built for (x86-64): as built, and for processors with AVX, whose
/// three-operand instructions spare the register copies and stack spills
/// of SSE2's two-operand ones (medium_awp's `dynamics`: 1449 → 1133
/// instructions). The processor is asked at the call (a cached flag), so
/// the binary runs everywhere. Both give the same results bit for bit:
/// the same operations in the same order (Rust contracts no
/// multiply–add), only their encoding differs.
pub(super) struct Dispatched<'a> {
    pub doc: &'a str,
    pub name: &'a str,
    /// The parameters, `p: &P, q: &SVector<…>, …`.
    pub args: TokenStream,
    /// Their names, `p, q, …`, to pass them on.
    pub pass: TokenStream,
    pub ret: TokenStream,
    pub body: TokenStream,
}

impl Dispatched<'_> {
    pub fn tokens(&self) -> TokenStream {
        let Dispatched {
            doc,
            args,
            pass,
            ret,
            body,
            ..
        } = self;
        let name = format_ident!("{}", self.name);
        let portable = format_ident!("{}_portable", self.name);
        let avx = format_ident!("{}_avx", self.name);
        let allow = allow();
        quote! {
            #[doc = #doc]
            #allow
            pub fn #name(#args) -> #ret {
                #[cfg(target_arch = "x86_64")]
                {
                    if ::std::is_x86_feature_detected!("avx") {
                        // SAFETY: this processor has AVX, checked just above.
                        return unsafe { Self::#avx(#pass) };
                    }
                }
                Self::#portable(#pass)
            }

            /// As built, for every processor of the target.
            #allow
            #[doc(hidden)]
            #[inline(always)]
            pub fn #portable(#args) -> #ret {
                #body
            }

            /// Compiled for processors with AVX.
            ///
            /// # Safety
            ///
            /// The processor must have AVX.
            #allow
            #[doc(hidden)]
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx")]
            pub unsafe fn #avx(#args) -> #ret {
                Self::#portable(#pass)
            }
        }
    }
}

/// A multi-line doc comment.
pub(super) fn doc_lines(text: &str) -> TokenStream {
    let lines = text.lines().map(|l| format!(" {l}"));
    quote! { #(#[doc = #lines])* }
}

/// The roots of one program, pushed in order: each push hands out the
/// range of the program's outputs where its values will be.
#[derive(Default)]
pub(super) struct Layout {
    roots: Vec<Id>,
}

impl Layout {
    /// Appends `ids`; their outputs will be at the returned range.
    pub fn push(&mut self, ids: impl IntoIterator<Item = Id>) -> Range<usize> {
        let start = self.roots.len();
        self.roots.extend(ids);
        start..self.roots.len()
    }

    pub fn push3(&mut self, v: &Vec3) -> Range<usize> {
        self.push(v.iter().copied())
    }

    /// A 3×3 matrix, by rows.
    pub fn push33(&mut self, m: &Mat3) -> Range<usize> {
        self.push(m.iter().flatten().copied())
    }

    /// A 3×N matrix, by columns.
    pub fn push_cols(&mut self, cols: &[Vec3]) -> Range<usize> {
        self.push(cols.iter().flatten().copied())
    }

    pub fn roots(&self) -> &[Id] {
        &self.roots
    }
}

/// Where a marker's kinematics are among a program's outputs.
pub(super) struct MarkerSlots {
    pub position: Range<usize>,
    pub velocity: Range<usize>,
    pub jacobian: Range<usize>,
}

impl MarkerSlots {
    pub fn push(layout: &mut Layout, me: &MarkerEq) -> Self {
        MarkerSlots {
            position: layout.push3(&me.position),
            velocity: layout.push3(&me.velocity),
            jacobian: layout.push_cols(&me.jacobian),
        }
    }
}

/// Where a body's kinematics are among a program's outputs.
pub(super) struct BodySlots {
    mass: usize,
    inertia: Range<usize>,
    rotation: Range<usize>,
    cog: Range<usize>,
    velocity: Range<usize>,
    omega: Range<usize>,
    jac_velocity: Range<usize>,
    jac_omega: Range<usize>,
    acceleration_bias: Range<usize>,
    angular_acceleration_bias: Range<usize>,
}

impl BodySlots {
    pub fn push(l: &mut Layout, b: &Body, be: &BodyEq) -> Self {
        BodySlots {
            mass: l.push([b.mass]).start,
            inertia: l.push33(&b.inertia),
            rotation: l.push33(&be.rotation),
            cog: l.push3(&be.cog),
            velocity: l.push3(&be.velocity),
            omega: l.push3(&be.omega),
            jac_velocity: l.push_cols(&be.jac_velocity),
            jac_omega: l.push_cols(&be.jac_omega),
            acceleration_bias: l.push3(&be.acceleration_bias),
            angular_acceleration_bias: l.push3(&be.angular_acceleration_bias),
        }
    }

    /// `BodyKinematics { … }` from the outputs `o`.
    pub fn value(&self, gen: &Gen, o: &[TokenStream]) -> TokenStream {
        let mass = &o[self.mass];
        let inertia = gen.mat3(&o[self.inertia.clone()]);
        let rotation = gen.mat3(&o[self.rotation.clone()]);
        let cog = gen.vec3(&o[self.cog.clone()]);
        let vel = gen.vec3(&o[self.velocity.clone()]);
        let omega = gen.vec3(&o[self.omega.clone()]);
        let jv = gen.jac(&o[self.jac_velocity.clone()]);
        let jw = gen.jac(&o[self.jac_omega.clone()]);
        let ab = gen.vec3(&o[self.acceleration_bias.clone()]);
        let wb = gen.vec3(&o[self.angular_acceleration_bias.clone()]);
        quote! {
            ::awp_runtime::BodyKinematics {
                mass: #mass, inertia: #inertia, rotation: #rotation, cog: #cog,
                velocity: #vel, omega: #omega, jac_velocity: #jv, jac_omega: #jw,
                acceleration_bias: #ab, angular_acceleration_bias: #wb,
            }
        }
    }
}

/// Where a joint's frame is among a program's outputs.
pub(super) struct JointSlots {
    pivot: Range<usize>,
    axis: Range<usize>,
    parent_rotation: Range<usize>,
}

impl JointSlots {
    pub fn push(l: &mut Layout, je: &JointEq) -> Self {
        JointSlots {
            pivot: l.push3(&je.pivot),
            axis: l.push3(&je.axis),
            parent_rotation: l.push33(&je.parent_rotation),
        }
    }

    /// `JointFrame { … }` from the outputs `o`.
    pub fn value(&self, gen: &Gen, o: &[TokenStream]) -> TokenStream {
        let pivot = gen.vec3(&o[self.pivot.clone()]);
        let axis = gen.vec3(&o[self.axis.clone()]);
        let rot = gen.mat3(&o[self.parent_rotation.clone()]);
        quote! { ::awp_runtime::JointFrame { pivot: #pivot, axis: #axis, parent_rotation: #rot } }
    }
}

/// The indices (i, j ≥ i) of the upper triangle of an n×n matrix, by rows.
pub(super) fn upper_triangle(n: usize) -> impl Iterator<Item = (usize, usize)> {
    (0..n).flat_map(move |i| (i..n).map(move |j| (i, j)))
}

/// The upper triangle of a symmetric matrix, by rows.
pub(super) fn upper(m: &[Vec<Id>]) -> Vec<Id> {
    upper_triangle(m.len()).map(|(i, j)| m[i][j]).collect()
}

/// The entries of a symmetric n×n matrix by rows, from the outputs of its
/// upper triangle (as laid out by [`upper`]).
pub(super) fn mirrored(n: usize, upper: &[TokenStream]) -> Vec<TokenStream> {
    let mut entries = vec![TokenStream::new(); n * n];
    for ((i, j), e) in upper_triangle(n).zip(upper) {
        entries[i * n + j] = e.clone();
        entries[j * n + i] = e.clone();
    }
    entries
}

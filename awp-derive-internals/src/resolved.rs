//! The checked model: every name resolved, every expression lowered into
//! the symbolic graph.

use awp_sym::{Graph, Id};
use proc_macro2::Span;
use syn::{Attribute, Ident, Visibility};

use crate::ast::{Bound, ParamType};

/// A node of the parameter tree, mirrored by the generated parameter struct.
pub enum ParamNode {
    Group {
        ident: Ident,
        children: Vec<ParamNode>,
    },
    Leaf(ParamLeaf),
}

/// A scalar, vector or tensor parameter.
pub struct ParamLeaf {
    pub ident: Ident,
    /// Dotted name, e.g. `fa.pivot`.
    pub name: String,
    /// Field path from the root struct.
    pub path: Vec<Ident>,
    pub ty: ParamType,
    pub bound: Option<Bound>,
    /// Its scalar symbols: one, three, or the 3×3 entries of a tensor (the
    /// lower triangle shares the upper triangle's symbols).
    pub symbols: Vec<Id>,
}

/// One elementary motion of a body's placement.
#[derive(Clone, Copy)]
pub enum Step {
    Translate([Id; 3]),
    Rotate(usize, Id),
}

/// How a body's inertia is to be checked at run time.
pub enum InertiaSource {
    /// An `Inertia` parameter, by its dotted name.
    Param(String),
    /// `diag(...)`: the three moments must be ≥ 0.
    Diag,
    /// A point mass.
    None,
    /// The body's own and its parts', combined.
    Combined,
}

pub struct Body {
    pub ident: Ident,
    pub mass: Id,
    /// Dotted name of the mass parameter, if the mass is one parameter.
    pub mass_name: Option<String>,
    pub inertia: [[Id; 3]; 3],
    pub inertia_source: InertiaSource,
    /// CoG in body axes, from the body frame's origin.
    pub cog: [Id; 3],
    /// Index of the body this one is placed on; `None` for ground.
    pub parent: Option<usize>,
    /// Its parts (folded into `mass`, `inertia` and `cog`), each in the
    /// body's axes: name, mass, CoG from the body frame's origin, inertia
    /// about the part's CoG. The body's own declared mass comes first, as
    /// `(own)`, when it has parts.
    pub parts: Vec<(String, PartMass)>,
    pub steps: Vec<Step>,
}

/// A rigid body's mass (kg), CoG (m) and inertia about its CoG (kg·m²),
/// in its carrier's axes.
#[derive(Clone, Copy)]
pub struct PartMass {
    pub mass: Id,
    pub cog: [Id; 3],
    pub inertia: [[Id; 3]; 3],
}

pub struct Joint {
    pub name: String,
    /// Its name in the model file, or the `revolute` keyword if it has the
    /// default name `pin_<child>`.
    pub span: Span,
    pub parent: usize,
    pub child: usize,
    pub axis: usize,
    pub coordinate: usize,
    /// Pivot point in parent axes.
    pub at: [Id; 3],
}

pub struct Marker {
    pub ident: Ident,
    /// The body it is fixed on; `None`: on ground (a fixed point).
    pub body: Option<usize>,
    pub at: [Id; 3],
}

impl Marker {
    /// The name of what it is fixed on: a body, or `ground`.
    pub fn carrier(&self, bodies: &[Body]) -> String {
        self.body
            .map_or_else(|| "ground".to_string(), |b| bodies[b].ident.to_string())
    }
}

/// Access path of one scalar parameter symbol in the generated struct.
pub struct ScalarAccess {
    pub path: Vec<Ident>,
    pub index: Vec<usize>,
}

/// Access of one input symbol declared after q̇ (by a derivation that
/// needs values beyond the state, such as the pin reactions' q̈ and
/// loads): the generated function's argument `array`, indexed.
pub struct InputAccess {
    pub array: &'static str,
    pub index: Vec<usize>,
}

pub struct Model {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub ident: Ident,
    pub name: String,
    pub coords: Vec<Ident>,
    pub params: Vec<ParamNode>,
    pub graph: Graph,
    /// Access of every parameter symbol, by symbol index.
    pub param_access: Vec<ScalarAccess>,
    /// Number of parameter symbols (they come first in the graph).
    pub n_param_symbols: usize,
    /// Nodes of q and q̇.
    pub q: Vec<Id>,
    pub qd: Vec<Id>,
    /// Access of the symbols after q̇, in order ([`Model::input_symbol`]).
    pub inputs: Vec<InputAccess>,
    pub gravity: [Id; 3],
    pub bodies: Vec<Body>,
    /// Bodies in an order where parents come first.
    pub body_order: Vec<usize>,
    pub joints: Vec<Joint>,
    pub markers: Vec<Marker>,
    /// Spans of the coordinates, for errors found by the derivation.
    pub coord_spans: Vec<Span>,
}

impl Model {
    /// Symbol index of coordinate `i`.
    pub fn q_symbol(&self, i: usize) -> u32 {
        (self.n_param_symbols + i) as u32
    }
    /// Symbol index of the rate of coordinate `i`.
    pub fn qd_symbol(&self, i: usize) -> u32 {
        (self.n_param_symbols + self.coords.len() + i) as u32
    }
    /// Declares an input symbol named `name`, read in generated code as
    /// `array[index…]`; returns its node.
    pub fn input_symbol(&mut self, name: String, array: &'static str, index: Vec<usize>) -> Id {
        let s = self.graph.symbols().len();
        assert_eq!(
            s,
            self.n_param_symbols + 2 * self.n() + self.inputs.len(),
            "input symbols come after the parameters, q and q̇"
        );
        self.inputs.push(InputAccess { array, index });
        self.graph.new_symbol(name)
    }

    /// Number of generalised coordinates.
    pub fn n(&self) -> usize {
        self.coords.len()
    }
}

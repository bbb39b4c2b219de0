//! The trait implemented by every generated model, and the kinematic
//! quantities it returns.
//!
//! Frames: *ground* is the inertial frame G of the model file (for the
//! reference machine x forward, y up, z right). A body's *axes* are its own
//! frame, turned into ground axes by its rotation matrix `R` (body → ground).
//! Units are those of the parameters (SI throughout the reference model).

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

use crate::checks::InvalidParameters;
use crate::FunctionOps;

/// What a parent body transmits to a child through a revolute joint.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PinReaction {
    /// Force on the child (N), parent axes.
    pub force: Vector3<f64>,
    /// Moment on the child (N·m) about the pivot, parent axes; its
    /// component along the pin axis is ≈ 0.
    pub moment: Vector3<f64>,
}

/// The elements' loads that the pin reactions balance, by body and by
/// joint.
#[derive(Copy, Clone, Debug)]
pub struct ElementLoads<'a> {
    /// Per body: the elements' force on it (N, ground axes).
    pub force: &'a [Vector3<f64>],
    /// Per body: their moment about the ground's origin (N·m, ground
    /// axes).
    pub moment: &'a [Vector3<f64>],
    /// Per joint: their moment about its axis (N·m), on the child; the
    /// opposite on the parent.
    pub joint_moment: &'a [f64],
}

/// An axis of a body frame.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Axis {
    /// The x axis.
    X,
    /// The y axis.
    Y,
    /// The z axis.
    Z,
}

/// A revolute joint of a model, as declared in its model file.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct JointInfo {
    /// Name of the joint (the pin), e.g. `pin_f`.
    pub name: &'static str,
    /// Index of the parent body in [`Model::BODIES`].
    pub parent: usize,
    /// Index of the child body in [`Model::BODIES`].
    pub child: usize,
    /// Joint axis, an axis of the parent's frame.
    pub axis: Axis,
    /// Index of the joint angle in [`Model::COORDINATES`].
    pub coordinate: usize,
}

/// Position, velocity and Jacobian of a marker point, in ground axes.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MarkerKinematics<const N: usize> {
    /// Position r (m).
    pub position: Vector3<f64>,
    /// Velocity ṙ = J·q̇ (m/s).
    pub velocity: Vector3<f64>,
    /// Jacobian J = ∂r/∂q (m per unit of each coordinate).
    pub jacobian: SMatrix<f64, 3, N>,
}

/// A rigid body's mass (kg), its CoG (m, from its carrier's frame
/// origin) and its inertia about that CoG (kg·m²), in its carrier's axes.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MassProperties {
    pub mass: f64,
    pub cog: Vector3<f64>,
    pub inertia: Matrix3<f64>,
}

/// A body's combined mass properties in its own axes, and its parts' (by
/// name; the body's own declared mass as `(own)`), none for a body
/// without parts.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMass {
    pub combined: MassProperties,
    pub parts: Vec<(&'static str, MassProperties)>,
}

/// Kinematics of one body: its CoG in ground axes, its angular velocity in
/// its own axes, and the Jacobians that map q̇ to both.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct BodyKinematics<const N: usize> {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia tensor about the CoG in body axes (kg·m²).
    pub inertia: Matrix3<f64>,
    /// Rotation body → ground.
    pub rotation: Matrix3<f64>,
    /// CoG position, ground axes (m).
    pub cog: Vector3<f64>,
    /// CoG velocity, ground axes (m/s).
    pub velocity: Vector3<f64>,
    /// Angular velocity ω, body axes (rad/s): skew(ω) = Rᵀ·Ṙ.
    pub omega: Vector3<f64>,
    /// ∂v_cog/∂q̇, ground axes.
    pub jac_velocity: SMatrix<f64, 3, N>,
    /// ∂ω/∂q̇, body axes.
    pub jac_omega: SMatrix<f64, 3, N>,
    /// J̇_v·q̇: the CoG acceleration at q̈ = 0, ground axes (m/s²).
    pub acceleration_bias: Vector3<f64>,
    /// J̇_ω·q̇: the angular acceleration at q̈ = 0, body axes (rad/s²).
    pub angular_acceleration_bias: Vector3<f64>,
}

impl<const N: usize> BodyKinematics<N> {
    /// CoG acceleration for the coordinate accelerations `qdd`, ground axes
    /// (m/s²).
    pub fn acceleration(&self, qdd: &SVector<f64, N>) -> Vector3<f64> {
        self.jac_velocity * qdd + self.acceleration_bias
    }

    /// Angular acceleration for `qdd`, body axes (rad/s²).
    pub fn angular_acceleration(&self, qdd: &SVector<f64, N>) -> Vector3<f64> {
        self.jac_omega * qdd + self.angular_acceleration_bias
    }
}

/// The partial derivatives of the equations of motion
/// M(q)·q̈ + h(q, q̇) = Q at one (q, q̇), differentiated symbolically by the
/// model compiler.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct EquationJacobians<const N: usize> {
    /// ∂M/∂q_k, entry k for coordinate k (each symmetric).
    pub mass_matrix: [SMatrix<f64, N, N>; N],
    /// ∂h/∂q: entry (i, k) = ∂h_i/∂q_k.
    pub bias_q: SMatrix<f64, N, N>,
    /// ∂h/∂q̇: entry (i, k) = ∂h_i/∂q̇_k.
    pub bias_qd: SMatrix<f64, N, N>,
}

impl<const N: usize> EquationJacobians<N> {
    /// ∂(M(q)·a)/∂q for a given a: column k is (∂M/∂q_k)·a.
    pub fn mass_times(&self, a: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        SMatrix::from_fn(|i, k| (self.mass_matrix[k].row(i) * a)[0])
    }
}

/// Where a revolute joint is, in ground axes.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct JointFrame {
    /// Pivot point (m).
    pub pivot: Vector3<f64>,
    /// Unit vector of the joint axis.
    pub axis: Vector3<f64>,
    /// Rotation of the parent body, parent axes → ground.
    pub parent_rotation: Matrix3<f64>,
}

/// A multibody model with `N` generalised coordinates, as generated by
/// `awp_derive::model!`.
///
/// Its equations of motion are `M(q)·q̈ + h(q, q̇) = Q`, with `Q` the
/// generalised forces of whatever force elements act on it.
pub trait Model<const N: usize>: Copy + Default + Send + Sync + 'static {
    /// The parameter set, deserialised from a parameter file.
    type Params: serde::de::DeserializeOwned
        + serde::Serialize
        + Clone
        + std::fmt::Debug
        + Send
        + Sync
        + 'static;

    /// Model name, e.g. `medium_awp`.
    const NAME: &'static str;
    /// The model file's doc comment.
    const DESCRIPTION: &'static str;
    /// Names of the generalised coordinates, in order.
    const COORDINATES: [&'static str; N];
    /// Unit of each coordinate: `rad` for one that turns a body, `m` for
    /// one that moves it.
    const COORDINATE_UNITS: [&'static str; N];
    /// Names of the bodies.
    const BODIES: &'static [&'static str];
    /// For each body, the body it is placed on (`None`: on ground).
    const BODY_PARENTS: &'static [Option<usize>];
    /// Names of the markers.
    const MARKERS: &'static [&'static str];
    /// For each marker, the index of the body it is fixed on (`None`: on
    /// ground, a fixed point).
    const MARKER_BODIES: &'static [Option<usize>];
    /// The revolute joints.
    const JOINTS: &'static [JointInfo];
    /// Dotted names of every scalar, vector and tensor parameter
    /// (`sm.mass`, `fa.pivot`, …).
    const PARAMETERS: &'static [&'static str];
    /// The derived equations in plain text.
    const EQUATIONS_TEXT: &'static str;
    /// The derived equations in LaTeX.
    const EQUATIONS_LATEX: &'static str;
    /// Operation counts of the generated functions, as counted by the
    /// model compiler on the straight-line code it emitted.
    const OP_COUNTS: &'static [FunctionOps];

    /// Refuses non-physical parameter values, naming each offending
    /// parameter.
    fn validate(p: &Self::Params) -> Result<(), InvalidParameters>;

    /// Gravity vector, ground axes (m/s²).
    fn gravity(p: &Self::Params) -> Vector3<f64>;

    /// Mass matrix M(q), symmetric.
    fn mass_matrix(p: &Self::Params, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// Bias vector h(q, q̇): velocity-product and gravity terms.
    fn bias(p: &Self::Params, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N>;

    /// M(q), h(q, q̇) and the kinematics of every marker (into `markers`,
    /// one slot per marker) at once, sharing their common terms: what an
    /// integrator needs at each step.
    fn dynamics(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        markers: &mut [MarkerKinematics<N>],
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>);

    /// Every marker's kinematics into `out` (one slot per marker), in one
    /// pass sharing their common terms.
    fn markers(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut [MarkerKinematics<N>],
    );

    /// Every body's kinematics and every joint's frame (one slot each), in
    /// one pass sharing their common terms: what the run-time recursion
    /// for the pin reactions reads, the generated ones' test oracle.
    fn bodies_and_joints(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        bodies: &mut [BodyKinematics<N>],
        joints: &mut [JointFrame],
    );

    /// [`Self::dynamics`] as built for every processor of the target. The
    /// generated `dynamics`, `markers` and `pin_reactions` may run a
    /// version compiled for the processor at hand (AVX on x86-64), with
    /// the same results bit for bit (`tests/tests/dispatch.rs` and
    /// `pin_formulations.rs` hold them to it); a hand-written model has
    /// one version only.
    #[doc(hidden)]
    fn dynamics_portable(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        markers: &mut [MarkerKinematics<N>],
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        Self::dynamics(p, q, qd, markers)
    }

    /// [`Self::markers`] as built (see [`Self::dynamics_portable`]).
    #[doc(hidden)]
    fn markers_portable(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        out: &mut [MarkerKinematics<N>],
    ) {
        Self::markers(p, q, qd, out)
    }

    /// Every joint's reaction (in the order of [`Self::JOINTS`]) by
    /// Newton–Euler at (q, q̇, q̈) under the elements' `loads`, into `out`,
    /// one slot per joint. Generated from the bodies' accelerations as
    /// expressions of q̈; `tests/tests/pin_formulations.rs` holds it to
    /// the run-time recursion over [`Self::bodies_and_joints`]
    /// (`pins::recursive_pin_reactions`).
    fn pin_reactions(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        loads: &ElementLoads,
        out: &mut [PinReaction],
    );

    /// [`Self::pin_reactions`] as built (see [`Self::dynamics_portable`]).
    #[doc(hidden)]
    fn pin_reactions_portable(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
        qdd: &SVector<f64, N>,
        loads: &ElementLoads,
        out: &mut [PinReaction],
    ) {
        Self::pin_reactions(p, q, qd, qdd, loads, out)
    }

    /// ∂M/∂q_k, ∂h/∂q and ∂h/∂q̇ at (q, q̇).
    fn equation_jacobians(
        p: &Self::Params,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> EquationJacobians<N>;

    /// ∂J/∂q_k (k = 0 … N−1) of every marker's Jacobian J = ∂r/∂q, into
    /// `out`, one slot per marker.
    fn marker_jacobian_derivatives(
        p: &Self::Params,
        q: &SVector<f64, N>,
        out: &mut [[SMatrix<f64, 3, N>; N]],
    );

    /// Kinetic energy T (J).
    fn kinetic_energy(p: &Self::Params, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> f64;

    /// Potential energy of gravity V (J), zero at the ground origin.
    fn potential_energy(p: &Self::Params, q: &SVector<f64, N>) -> f64;

    /// Kinematics of marker `index` (in [`Model::MARKERS`]).
    fn marker(
        p: &Self::Params,
        index: usize,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> MarkerKinematics<N>;

    /// J̇·q̇ of marker `index`: its acceleration at q̈ = 0, ground axes.
    fn marker_acceleration_bias(
        p: &Self::Params,
        index: usize,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> Vector3<f64>;

    /// Kinematics of body `index` (in [`Model::BODIES`]).
    fn body(
        p: &Self::Params,
        index: usize,
        q: &SVector<f64, N>,
        qd: &SVector<f64, N>,
    ) -> BodyKinematics<N>;

    /// Every body's mass properties (body axes) with its parts' (see
    /// [`BodyMass`]): what the body's `mass`, `inertia` and `cog` combine.
    fn mass_properties(p: &Self::Params) -> Vec<BodyMass>;

    /// Frame of revolute joint `index` (in [`Model::JOINTS`]).
    fn joint(p: &Self::Params, index: usize, q: &SVector<f64, N>) -> JointFrame;

    /// Index of a coordinate by name.
    fn coordinate_index(name: &str) -> Option<usize> {
        Self::COORDINATES.iter().position(|c| *c == name)
    }

    /// Index of a marker by name.
    fn marker_index(name: &str) -> Option<usize> {
        Self::MARKERS.iter().position(|c| *c == name)
    }

    /// Index of a body by name.
    fn body_index(name: &str) -> Option<usize> {
        Self::BODIES.iter().position(|c| *c == name)
    }
}

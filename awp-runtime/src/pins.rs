//! Pin reactions of revolute joints by Newton–Euler (SPEC §6).
//!
//! For every body b, children first, with its accelerations from the
//! equations of motion:
//!
//! ```text
//! F_b = m_b·(a_b − g) − Σ F_ext + Σ_children F_c
//! M_b = R_b·(I_b·α_b + ω_b × I_b·ω_b) − Σ M_ext − (r_link,b − r_b) × F_b
//!       + Σ_children [M_c + (r_link,c − r_b) × F_c]
//! ```
//!
//! (ground axes; moments about b's CoG r_b; F_ext, M_ext the element loads
//! on b, joint moments of elements included; F_c, M_c what b transmits to
//! child c through c's link). For a revolute joint, (F, M) of the child is
//! the pin reaction; it is reported in the parent's axes. The component of
//! M along the pin axis comes out zero, the pin carrying no moment about
//! its own axis: a check of the whole chain.
//!
//! Two formulations: the model's generated [`Model::pin_reactions`], the
//! recursion derived once with the bodies' accelerations as expressions of
//! q̈ (what the rows use), and [`recursive_pin_reactions`], the same
//! recursion at run time over the bodies' kinematics from
//! [`Model::bodies_and_joints`], which the tests hold the generated one to.

use nalgebra::{SVector, Vector3};

use crate::elements::BodyLoad;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Axis, ElementLoads, Model, State};

pub use crate::PinReaction;

/// The names of the force components, parent axes.
const FORCE_NAMES: [&str; 3] = ["Fx", "Fy", "Fz"];

/// The moment components normal to a pin axis: their names and indices.
fn bending_axes(axis: Axis) -> [(&'static str, usize); 2] {
    match axis {
        Axis::X => [("My", 1), ("Mz", 2)],
        Axis::Y => [("Mx", 0), ("Mz", 2)],
        Axis::Z => [("Mx", 0), ("My", 1)],
    }
}

impl PinReaction {
    /// The two moment components normal to the pin axis, with the names of
    /// their axes (e.g. `[("My", …), ("Mz", …)]` for a pin about x).
    pub fn bending_moments(&self, axis: Axis) -> [(&'static str, f64); 2] {
        bending_axes(axis).map(|(name, i)| (name, self.moment[i]))
    }

    /// What a pin carries, named: `Fx`, `Fy`, `Fz` (N) and the two bending
    /// moments (N·m), parent axes — the order of the output channels.
    pub fn components(&self, axis: Axis) -> [(&'static str, f64); PIN_COMPONENTS] {
        let [a, b] = self.bending_moments(axis);
        let f = self.force;
        [
            (FORCE_NAMES[0], f[0]),
            (FORCE_NAMES[1], f[1]),
            (FORCE_NAMES[2], f[2]),
            a,
            b,
        ]
    }

    /// The moment along the pin axis (≈ 0).
    pub fn axial_moment(&self, axis: Axis) -> f64 {
        self.moment[axis as usize]
    }
}

/// The components of a pin's reaction in its output channels: three
/// forces and two bending moments.
pub const PIN_COMPONENTS: usize = 5;

/// The channel names of a model's pin reactions, five per joint.
pub fn pin_channels<M: Model<N>, const N: usize>() -> Vec<String> {
    let mut out = Vec::new();
    for j in M::JOINTS {
        let bending = bending_axes(j.axis).map(|(name, _)| name);
        for c in FORCE_NAMES.iter().chain(&bending) {
            out.push(format!("{}_{c}", j.name));
        }
    }
    out
}

/// Reused storage of the pin reactions, so that evaluating them at every
/// output time allocates nothing.
#[derive(Clone, Debug)]
pub struct PinScratch<const N: usize> {
    /// Per body: the elements' force on it (N) and its moment about the
    /// ground's origin (N·m), ground axes.
    force: Vec<Vector3<f64>>,
    moment: Vec<Vector3<f64>>,
    /// Per joint: the elements' moment about its axis (N·m).
    joint_moment: Vec<f64>,
    /// The results of the last evaluation.
    pub reactions: Vec<PinReaction>,
    _coordinates: std::marker::PhantomData<[f64; N]>,
}

impl<const N: usize> Default for PinScratch<N> {
    fn default() -> Self {
        PinScratch {
            force: Vec::new(),
            moment: Vec::new(),
            joint_moment: Vec::new(),
            reactions: Vec::new(),
            _coordinates: std::marker::PhantomData,
        }
    }
}

/// The pin reactions of every joint of `M::JOINTS` at (t, x) with the
/// branches `mode`; also leaves q̈'s element evaluations in `ws`.
pub fn pin_reactions<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    t: f64,
    x: &State<N>,
    mode: &[bool],
) -> Result<Vec<PinReaction>, DynamicsError> {
    let mut scratch = PinScratch::default();
    update_pin_reactions(sys, ws, &mut scratch, t, x, mode)?;
    Ok(scratch.reactions)
}

/// As [`pin_reactions`], into `sc.reactions`, reusing `sc`'s storage: the
/// model's generated Newton–Euler under the loads that q̈'s element
/// evaluations put on the bodies.
pub fn update_pin_reactions<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    sc: &mut PinScratch<N>,
    t: f64,
    x: &State<N>,
    mode: &[bool],
) -> Result<(), DynamicsError> {
    let qdd = sys.acceleration(ws, t, x, mode)?;
    gather_loads::<M, N>(sc, ws);
    let zero = PinReaction {
        force: Vector3::zeros(),
        moment: Vector3::zeros(),
    };
    sc.reactions.resize(M::JOINTS.len(), zero);
    let p = &sys.params;
    let loads = ElementLoads {
        force: &sc.force,
        moment: &sc.moment,
        joint_moment: &sc.joint_moment,
    };
    M::pin_reactions(p, &x.q, &x.qd, &qdd, &loads, &mut sc.reactions);
    Ok(())
}

/// The elements' loads on each body and about each joint's axis, from
/// `ws.evaluations` at `ws.markers`.
fn gather_loads<M: Model<N>, const N: usize>(sc: &mut PinScratch<N>, ws: &Workspace<N>) {
    let nb = M::BODIES.len();
    for v in [&mut sc.force, &mut sc.moment] {
        v.clear();
        v.resize(nb, Vector3::zeros());
    }
    sc.joint_moment.clear();
    sc.joint_moment.resize(M::JOINTS.len(), 0.0);
    for ev in &ws.evaluations {
        for load in ev.loads.iter().flatten() {
            match *load {
                BodyLoad::Force { marker, force } => {
                    // A force on a ground marker loads no body.
                    if let Some(b) = M::MARKER_BODIES[marker] {
                        sc.force[b] += force;
                        sc.moment[b] += ws.markers[marker].position.cross(&force);
                    }
                }
                BodyLoad::JointMoment { coordinate, moment } => {
                    // On a coordinate that is no joint's angle it loads
                    // no pin.
                    if let Some(j) = M::JOINTS.iter().position(|j| j.coordinate == coordinate) {
                        sc.joint_moment[j] += moment;
                    }
                }
            }
        }
    }
}

/// Storage of the run-time recursion.
#[derive(Clone, Debug, Default)]
struct Recursion<const N: usize> {
    bodies: Vec<crate::BodyKinematics<N>>,
    frames: Vec<crate::JointFrame>,
    ext_f: Vec<Vector3<f64>>,
    ext_m: Vec<Vector3<f64>>,
    link_point: Vec<Vector3<f64>>,
    link_f: Vec<Vector3<f64>>,
    link_m: Vec<Vector3<f64>>,
}

/// [`Model::pin_reactions`] of the same arguments, by the recursion at run
/// time over the bodies' kinematics ([`Model::bodies_and_joints`]): the
/// second formulation, which the generated one is held to.
pub fn recursive_pin_reactions<M: Model<N>, const N: usize>(
    p: &M::Params,
    q: &SVector<f64, N>,
    qd: &SVector<f64, N>,
    qdd: &SVector<f64, N>,
    loads: &ElementLoads,
) -> Vec<PinReaction> {
    let nb = M::BODIES.len();
    let mut sc = Recursion::<N> {
        bodies: (0..nb).map(|b| M::body(p, b, q, qd)).collect(),
        frames: (0..M::JOINTS.len()).map(|j| M::joint(p, j, q)).collect(),
        link_f: vec![Vector3::zeros(); nb],
        link_m: vec![Vector3::zeros(); nb],
        ..Default::default()
    };
    M::bodies_and_joints(p, q, qd, &mut sc.bodies, &mut sc.frames);
    body_loads::<M, N>(&mut sc, loads);
    find_link_points::<M, N>(&mut sc);
    transmit_links::<M, N>(&mut sc, qdd, &M::gravity(p));
    M::JOINTS
        .iter()
        .zip(&sc.frames)
        .map(|(j, fr)| {
            let rt = fr.parent_rotation.transpose();
            PinReaction {
                force: rt * sc.link_f[j.child],
                moment: rt * sc.link_m[j.child],
            }
        })
        .collect()
}

/// The loads on each body: its force, and its moment about its CoG from
/// the moment about the origin and the joints' moments about their axes.
fn body_loads<M: Model<N>, const N: usize>(sc: &mut Recursion<N>, loads: &ElementLoads) {
    let ElementLoads {
        force,
        moment,
        joint_moment,
    } = *loads;
    let nb = M::BODIES.len();
    sc.ext_f = force[..nb].to_vec();
    sc.ext_m = (0..nb)
        .map(|b| moment[b] - sc.bodies[b].cog.cross(&force[b]))
        .collect();
    for ((j, fr), &tau) in M::JOINTS.iter().zip(&sc.frames).zip(joint_moment) {
        sc.ext_m[j.child] += fr.axis * tau;
        sc.ext_m[j.parent] -= fr.axis * tau;
    }
}

/// The bodies, children before parents: deeper bodies first.
fn children_first<M: Model<N>, const N: usize>() -> Vec<usize> {
    let depth = |mut b: usize| {
        let mut d = 0;
        while let Some(p) = M::BODY_PARENTS[b] {
            b = p;
            d += 1;
        }
        d
    };
    let mut order: Vec<usize> = (0..M::BODIES.len()).collect();
    order.sort_by_key(|&b| std::cmp::Reverse(depth(b)));
    order
}

/// Where each body's link to its parent is: the pin, or its CoG.
fn find_link_points<M: Model<N>, const N: usize>(sc: &mut Recursion<N>) {
    sc.link_point.clear();
    for b in 0..M::BODIES.len() {
        let point = match M::JOINTS.iter().position(|j| j.child == b) {
            Some(j) => sc.frames[j].pivot,
            None => sc.bodies[b].cog,
        };
        sc.link_point.push(point);
    }
}

/// Newton–Euler from the leaves: what each body receives through its link
/// (force, and moment about the link point), ground axes.
fn transmit_links<M: Model<N>, const N: usize>(
    sc: &mut Recursion<N>,
    qdd: &SVector<f64, N>,
    g: &Vector3<f64>,
) {
    for b in children_first::<M, N>() {
        let k = &sc.bodies[b];
        let a = k.acceleration(qdd);
        let alpha = k.angular_acceleration(qdd);
        let iw = k.inertia * k.omega;
        let euler = k.rotation * (k.inertia * alpha + k.omega.cross(&iw));
        let mut f = (a - g) * k.mass - sc.ext_f[b];
        let mut m = euler - sc.ext_m[b];
        for c in (0..M::BODIES.len()).filter(|&c| M::BODY_PARENTS[c] == Some(b)) {
            f += sc.link_f[c];
            m += sc.link_m[c] + (sc.link_point[c] - k.cog).cross(&sc.link_f[c]);
        }
        m -= (sc.link_point[b] - k.cog).cross(&f);
        sc.link_f[b] = f;
        sc.link_m[b] = m;
    }
}

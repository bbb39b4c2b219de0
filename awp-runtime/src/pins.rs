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

use nalgebra::Vector3;

use crate::elements::BodyLoad;
use crate::system::{DynamicsError, System, Workspace};
use crate::{Axis, Model, State};

/// What a parent body transmits to a child through a revolute joint.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PinReaction {
    /// Force on the child (N), parent axes.
    pub force: Vector3<f64>,
    /// Moment on the child (N·m) about the pivot, parent axes; its
    /// component along the pin axis is ≈ 0.
    pub moment: Vector3<f64>,
}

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

/// Reused storage of the Newton–Euler recursion, so that evaluating pin
/// reactions at every output time allocates nothing.
#[derive(Clone, Debug, Default)]
pub struct PinScratch<const N: usize> {
    bodies: Vec<crate::BodyKinematics<N>>,
    frames: Vec<crate::JointFrame>,
    ext_f: Vec<Vector3<f64>>,
    ext_m: Vec<Vector3<f64>>,
    link_point: Vec<Vector3<f64>>,
    link_f: Vec<Vector3<f64>>,
    link_m: Vec<Vector3<f64>>,
    /// Bodies, children before parents.
    order: Vec<usize>,
    /// The results of the last evaluation.
    pub reactions: Vec<PinReaction>,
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

/// As [`pin_reactions`], into `sc.reactions`, reusing `sc`'s storage.
pub fn update_pin_reactions<M: Model<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &mut Workspace<N>,
    sc: &mut PinScratch<N>,
    t: f64,
    x: &State<N>,
    mode: &[bool],
) -> Result<(), DynamicsError> {
    let qdd = sys.acceleration(ws, t, x, mode)?;
    let p = &sys.params;
    let nb = M::BODIES.len();
    if sc.order.len() != nb {
        sc.order = children_first::<M, N>();
    }
    if sc.bodies.len() != nb || sc.frames.len() != M::JOINTS.len() {
        sc.bodies = (0..nb).map(|b| M::body(p, b, &x.q, &x.qd)).collect();
        sc.frames = (0..M::JOINTS.len()).map(|j| M::joint(p, j, &x.q)).collect();
    }
    M::bodies_and_joints(p, &x.q, &x.qd, &mut sc.bodies, &mut sc.frames);
    gather_element_loads::<M, N>(sc, ws);
    find_link_points::<M, N>(sc);
    transmit_links::<M, N>(sc, &qdd, &M::gravity(p));
    sc.reactions.clear();
    for (j, fr) in M::JOINTS.iter().zip(&sc.frames) {
        let rt = fr.parent_rotation.transpose();
        sc.reactions.push(PinReaction {
            force: rt * sc.link_f[j.child],
            moment: rt * sc.link_m[j.child],
        });
    }
    Ok(())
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

/// The elements' loads on each body: forces, and moments about its CoG.
fn gather_element_loads<M: Model<N>, const N: usize>(sc: &mut PinScratch<N>, ws: &Workspace<N>) {
    let nb = M::BODIES.len();
    for v in [&mut sc.ext_f, &mut sc.ext_m, &mut sc.link_f, &mut sc.link_m] {
        v.clear();
        v.resize(nb, Vector3::zeros());
    }
    for ev in &ws.evaluations {
        for load in ev.loads.iter().flatten() {
            match *load {
                BodyLoad::Force { marker, force } => {
                    // A force on a ground marker loads no body.
                    let Some(b) = M::MARKER_BODIES[marker] else {
                        continue;
                    };
                    let r = ws.markers[marker].position;
                    sc.ext_f[b] += force;
                    sc.ext_m[b] += (r - sc.bodies[b].cog).cross(&force);
                }
                BodyLoad::JointMoment { coordinate, moment } => {
                    if let Some(j) = M::JOINTS.iter().position(|j| j.coordinate == coordinate) {
                        let axis = sc.frames[j].axis;
                        sc.ext_m[M::JOINTS[j].child] += axis * moment;
                        sc.ext_m[M::JOINTS[j].parent] -= axis * moment;
                    }
                }
            }
        }
    }
}

/// Where each body's link to its parent is: the pin, or its CoG.
fn find_link_points<M: Model<N>, const N: usize>(sc: &mut PinScratch<N>) {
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
    sc: &mut PinScratch<N>,
    qdd: &nalgebra::SVector<f64, N>,
    g: &Vector3<f64>,
) {
    for oi in 0..M::BODIES.len() {
        let b = sc.order[oi];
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

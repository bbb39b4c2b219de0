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

impl PinReaction {
    /// The two moment components normal to the pin axis, with the names of
    /// their axes (e.g. `[("My", …), ("Mz", …)]` for a pin about x).
    pub fn bending_moments(&self, axis: Axis) -> [(&'static str, f64); 2] {
        match axis {
            Axis::X => [("My", self.moment[1]), ("Mz", self.moment[2])],
            Axis::Y => [("Mx", self.moment[0]), ("Mz", self.moment[2])],
            Axis::Z => [("Mx", self.moment[0]), ("My", self.moment[1])],
        }
    }

    /// The moment along the pin axis (≈ 0).
    pub fn axial_moment(&self, axis: Axis) -> f64 {
        self.moment[axis as usize]
    }
}

/// The channel names of a model's pin reactions, five per joint.
pub fn pin_channels<M: Model<N>, const N: usize>() -> Vec<String> {
    let mut out = Vec::new();
    for j in M::JOINTS {
        for c in ["Fx", "Fy", "Fz"] {
            out.push(format!("{}_{c}", j.name));
        }
        let names = match j.axis {
            Axis::X => ["My", "Mz"],
            Axis::Y => ["Mx", "Mz"],
            Axis::Z => ["Mx", "My"],
        };
        for c in names {
            out.push(format!("{}_{c}", j.name));
        }
    }
    out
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
    let qdd = sys.acceleration(ws, t, x, mode)?;
    let p = &sys.params;
    let nb = M::BODIES.len();
    let g = M::gravity(p);
    let bodies: Vec<_> = (0..nb).map(|b| M::body(p, b, &x.q, &x.qd)).collect();
    let frames: Vec<_> = (0..M::JOINTS.len()).map(|j| M::joint(p, j, &x.q)).collect();
    let mut ext_f = vec![Vector3::zeros(); nb];
    let mut ext_m = vec![Vector3::zeros(); nb];
    for ev in &ws.evaluations {
        for load in ev.loads.iter().flatten() {
            match *load {
                BodyLoad::Force { marker, force } => {
                    let b = M::MARKER_BODIES[marker];
                    let r = ws.markers[marker].position;
                    ext_f[b] += force;
                    ext_m[b] += (r - bodies[b].cog).cross(&force);
                }
                BodyLoad::JointMoment { coordinate, moment } => {
                    if let Some(j) = M::JOINTS.iter().position(|j| j.coordinate == coordinate) {
                        let axis = frames[j].axis;
                        ext_m[M::JOINTS[j].child] += axis * moment;
                        ext_m[M::JOINTS[j].parent] -= axis * moment;
                    }
                }
            }
        }
    }
    // Where each body's link to its parent is: the pin, or its CoG.
    let link_point: Vec<Vector3<f64>> = (0..nb)
        .map(|b| match M::JOINTS.iter().position(|j| j.child == b) {
            Some(j) => frames[j].pivot,
            None => bodies[b].cog,
        })
        .collect();
    // Children before parents: deeper bodies first.
    let depth = |mut b: usize| {
        let mut d = 0;
        while let Some(p) = M::BODY_PARENTS[b] {
            b = p;
            d += 1;
        }
        d
    };
    let mut order: Vec<usize> = (0..nb).collect();
    order.sort_by_key(|&b| std::cmp::Reverse(depth(b)));
    let mut link_f = vec![Vector3::zeros(); nb];
    let mut link_m = vec![Vector3::zeros(); nb];
    for &b in &order {
        let k = &bodies[b];
        let a = k.acceleration(&qdd);
        let alpha = k.angular_acceleration(&qdd);
        let iw = k.inertia * k.omega;
        let euler = k.rotation * (k.inertia * alpha + k.omega.cross(&iw));
        let mut f = (a - g) * k.mass - ext_f[b];
        let mut m = euler - ext_m[b];
        for c in (0..nb).filter(|&c| M::BODY_PARENTS[c] == Some(b)) {
            f += link_f[c];
            m += link_m[c] + (link_point[c] - k.cog).cross(&link_f[c]);
        }
        m -= (link_point[b] - k.cog).cross(&f);
        link_f[b] = f;
        link_m[b] = m;
    }
    Ok(M::JOINTS
        .iter()
        .zip(&frames)
        .map(|(j, fr)| {
            let rt = fr.parent_rotation.transpose();
            PinReaction {
                force: rt * link_f[j.child],
                moment: rt * link_m[j.child],
            }
        })
        .collect())
}

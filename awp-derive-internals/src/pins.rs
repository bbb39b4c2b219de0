//! The pin reactions of the revolute joints by Newton–Euler, derived once
//! as expressions of q, q̇, q̈ and the elements' loads, so that the
//! generated `pin_reactions` computes each body's accelerations directly
//! instead of building its Jacobians for the run time to multiply.
//!
//! The recursion is the one `awp_runtime::pins` states (its module doc is
//! the one home of the equations), with a_b = J_v·q̈ + J̇_v·q̇ (ground
//! axes) and α_b = J_ω·q̈ + J̇_ω·q̇ (body axes) as expressions, and a
//! joint's reaction its child's (F, M) in the parent's axes.
//! The run time's recursion over the bodies' kinematics
//! (`awp_runtime::pins::recursive_pin_reactions`) is the second
//! formulation the generated one is checked against.

use awp_sym::{Graph, Id};

use crate::mechanics::{add3, cross, mat_vec, transpose, BodyEq, Equations, Vec3};
use crate::resolved::{Body, Model};

/// Per joint: the force (N) on the child, then the moment (N·m) on it
/// about the pivot, both in the parent's axes.
pub struct PinEquations {
    pub reactions: Vec<[Id; 6]>,
}

/// The inputs beyond the state, as symbols.
struct Inputs {
    /// q̈, read from `qdd`.
    qdd: Vec<Id>,
    /// Per body: the elements' forces on it (N, ground axes), `force[b]`.
    force: Vec<Vec3>,
    /// Per body: their moment about the ground's origin (N·m, ground
    /// axes), `moment[b]`.
    moment: Vec<Vec3>,
    /// Per joint: the elements' moment about its axis (N·m), on the child
    /// and, opposite, on the parent, `joint_moment[j]`.
    joint_moment: Vec<Id>,
}

/// Declares the inputs and derives every joint's reaction.
pub fn derive(model: &mut Model, eq: &Equations) -> PinEquations {
    let inputs = declare_inputs(model);
    let (f_ext, m_ext) = body_loads(model, eq, &inputs);
    let Model {
        graph: g,
        bodies,
        joints,
        body_order,
        gravity,
        ..
    } = model;
    let link_point: Vec<Vec3> = (0..bodies.len())
        .map(|b| match joints.iter().position(|j| j.child == b) {
            Some(j) => eq.joints[j].pivot,
            None => eq.bodies[b].cog,
        })
        .collect();
    let zero = g.zero();
    let mut link_f = vec![[zero; 3]; bodies.len()];
    let mut link_m = vec![[zero; 3]; bodies.len()];
    // Parents come first in `body_order`: reversed, children first.
    for &b in body_order.iter().rev() {
        let be = &eq.bodies[b];
        let (inertial, euler) = inertial_wrench(g, &bodies[b], gravity, be, &inputs.qdd);
        let mut f = sub3(g, &inertial, &f_ext[b]);
        let mut m = sub3(g, &euler, &m_ext[b]);
        for c in (0..bodies.len()).filter(|&c| bodies[c].parent == Some(b)) {
            let arm = sub3(g, &link_point[c], &be.cog);
            let moment = cross(g, &arm, &link_f[c]);
            f = add3(g, &f, &link_f[c]);
            m = add3(g, &m, &link_m[c]);
            m = add3(g, &m, &moment);
        }
        let arm = sub3(g, &link_point[b], &be.cog);
        let own = cross(g, &arm, &f);
        link_m[b] = sub3(g, &m, &own);
        link_f[b] = f;
    }
    let reactions = joints
        .iter()
        .zip(&eq.joints)
        .map(|(j, je)| {
            let rt = transpose(&je.parent_rotation);
            let f = mat_vec(g, &rt, &link_f[j.child]);
            let m = mat_vec(g, &rt, &link_m[j.child]);
            [f[0], f[1], f[2], m[0], m[1], m[2]]
        })
        .collect();
    PinEquations { reactions }
}

/// The symbols of q̈ and of the loads, in the order of [`Inputs`].
fn declare_inputs(model: &mut Model) -> Inputs {
    let names: Vec<String> = model.coords.iter().map(|c| format!("{c}_ddot")).collect();
    let qdd = names
        .into_iter()
        .enumerate()
        .map(|(k, name)| model.input_symbol(name, "qdd", vec![k]))
        .collect();
    let bodies: Vec<String> = model.bodies.iter().map(|b| b.ident.to_string()).collect();
    let vector = |model: &mut Model, what: &'static str, b: usize| -> Vec3 {
        [0, 1, 2]
            .map(|k| model.input_symbol(format!("{what}_{}[{k}]", bodies[b]), what, vec![b, k]))
    };
    let force = (0..bodies.len())
        .map(|b| vector(model, "force", b))
        .collect();
    let moment = (0..bodies.len())
        .map(|b| vector(model, "moment", b))
        .collect();
    let joints: Vec<String> = model.joints.iter().map(|j| j.name.clone()).collect();
    let joint_moment = joints
        .into_iter()
        .enumerate()
        .map(|(j, name)| model.input_symbol(format!("M_{name}"), "joint_moment", vec![j]))
        .collect();
    Inputs {
        qdd,
        force,
        moment,
        joint_moment,
    }
}

/// Per body, the elements' force and their moment about its CoG:
/// M_o − r_b × F for the moment M_o about the origin, and each joint's
/// moment about its axis on the child (+) and the parent (−).
fn body_loads(model: &mut Model, eq: &Equations, inputs: &Inputs) -> (Vec<Vec3>, Vec<Vec3>) {
    let g = &mut model.graph;
    let f_ext = inputs.force.clone();
    let mut m_ext: Vec<Vec3> = inputs
        .moment
        .iter()
        .zip(&eq.bodies)
        .zip(&f_ext)
        .map(|((mo, be), f)| {
            let about = cross(g, &be.cog, f);
            sub3(g, mo, &about)
        })
        .collect();
    for ((j, je), &tau) in model
        .joints
        .iter()
        .zip(&eq.joints)
        .zip(&inputs.joint_moment)
    {
        let torque = je.axis.map(|a| g.mul(a, tau));
        m_ext[j.child] = add3(g, &m_ext[j.child], &torque);
        m_ext[j.parent] = sub3(g, &m_ext[j.parent], &torque);
    }
    (f_ext, m_ext)
}

/// A body's m·(a − g) and R·(I·α + ω × I·ω) (ground axes), its
/// accelerations from q̈.
fn inertial_wrench(
    g: &mut Graph,
    body: &Body,
    gravity: &Vec3,
    be: &BodyEq,
    qdd: &[Id],
) -> (Vec3, Vec3) {
    let a = along(g, &be.jac_velocity, qdd, &be.acceleration_bias);
    let alpha = along(g, &be.jac_omega, qdd, &be.angular_acceleration_bias);
    let f = [0, 1, 2].map(|k| {
        let d = g.sub(a[k], gravity[k]);
        g.mul(body.mass, d)
    });
    let i_omega = mat_vec(g, &body.inertia, &be.omega);
    let i_alpha = mat_vec(g, &body.inertia, &alpha);
    let gyro = cross(g, &be.omega, &i_omega);
    let local = add3(g, &i_alpha, &gyro);
    (f, mat_vec(g, &be.rotation, &local))
}

/// Σ_k J_k·q̈_k + bias, for the columns J_k of a Jacobian.
fn along(g: &mut Graph, jacobian: &[Vec3], qdd: &[Id], bias: &Vec3) -> Vec3 {
    [0, 1, 2].map(|i| {
        let mut terms: Vec<Id> = jacobian
            .iter()
            .zip(qdd)
            .map(|(col, &a)| g.mul(col[i], a))
            .collect();
        terms.push(bias[i]);
        g.sum(terms)
    })
}

/// a − b.
fn sub3(g: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|k| g.sub(a[k], b[k]))
}

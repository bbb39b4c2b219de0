//! The mechanics: kinematics of every body and marker, kinetic and
//! potential energy, and the equations of motion, all symbolic.
//!
//! For a body placed by a chain of elementary motions starting on a parent
//! frame `(R, r, ω)`:
//!
//! * `translate(v)`: `r ← r + R·v`;
//! * `rotate_a(θ)`: `R ← R·R_a(θ)`, `ω ← R_a(θ)ᵀ·ω + e_a·θ̇`
//!
//! with ω in the current frame's axes. This recursion is the closed form of
//! the definition skew(ω) = Rᵀ·Ṙ (tests check the two agree) and needs no
//! trigonometric simplification. Velocities are `ṙ = Σ ∂r/∂q_k · q̇_k`.
//! Then
//!
//! * `T = Σ_b ½ m_b |v_b|² + ½ ω_bᵀ I_b ω_b`, `V = −Σ_b m_b g·r_b`;
//! * the equations of motion M·q̈ + h = Q from each body's Newton–Euler
//!   equations projected onto the coordinates (Kane's form):
//!   `M_ij = Σ_b m_b J_v,i·J_v,j + J_ω,i·I_b·J_ω,j`,
//!   `h_i = Σ_b m_b J_v,i·(J̇_v·q̇ − g) + J_ω,i·(I_b·J̇_ω·q̇ + ω × I_b·ω)`.
//!
//! These equal Lagrange's `d/dt(∂T/∂q̇) − ∂T/∂q + ∂V/∂q = M·q̈ + h`
//! ([`lagrange_equations`], which `tests/tests/formulations.rs` checks
//! them against) at about two thirds of the operations.

use awp_sym::{Graph, Id};

use crate::ctxt::Ctxt;
use crate::resolved::{Model, Step};

pub type Vec3 = [Id; 3];
pub type Mat3 = [[Id; 3]; 3];

/// Kinematics of a marker.
pub struct MarkerEq {
    pub position: Vec3,
    pub velocity: Vec3,
    /// Column k is ∂r/∂q_k.
    pub jacobian: Vec<Vec3>,
    /// J̇·q̇.
    pub acceleration_bias: Vec3,
}

/// Kinematics of a body.
pub struct BodyEq {
    pub rotation: Mat3,
    pub origin: Vec3,
    pub cog: Vec3,
    pub velocity: Vec3,
    /// Body axes.
    pub omega: Vec3,
    pub jac_velocity: Vec<Vec3>,
    pub jac_omega: Vec<Vec3>,
    pub acceleration_bias: Vec3,
    pub angular_acceleration_bias: Vec3,
}

/// Frame of a joint in ground axes.
pub struct JointEq {
    pub pivot: Vec3,
    pub axis: Vec3,
    pub parent_rotation: Mat3,
}

/// Everything derived from a model.
pub struct Equations {
    /// Full symmetric matrix: entry (j, i) is the same node as (i, j).
    pub mass_matrix: Vec<Vec<Id>>,
    pub bias: Vec<Id>,
    pub kinetic: Id,
    pub potential: Id,
    pub markers: Vec<MarkerEq>,
    pub bodies: Vec<BodyEq>,
    pub joints: Vec<JointEq>,
}

#[derive(Clone)]
struct Frame {
    r: Mat3,
    origin: Vec3,
    omega: Vec3,
}

/// The symbols of q and q̇, and the chain rule d/dt = Σ q̇_k·∂/∂q_k.
struct Symbols {
    q: Vec<u32>,
    qd: Vec<u32>,
    /// (symbol of q_k, node of q̇_k).
    chain: Vec<(u32, Id)>,
}

/// Derives the equations of motion; a coordinate that moves no mass is an
/// error at that coordinate.
pub fn derive(model: &mut Model) -> syn::Result<Equations> {
    let syms = symbols(model);
    let frames = frames(model, &syms);
    let (bodies, kinetic, potential) = bodies(model, &frames, &syms);
    let g = &mut model.graph;
    let (mass_matrix, bias) = projected(g, &model.bodies, &bodies, &model.gravity);
    moving_mass(model, &mass_matrix)?;
    let g = &mut model.graph;
    let markers = model
        .markers
        .iter()
        .map(|m| {
            let frame = match m.body {
                Some(b) => frames[b].clone(),
                None => ground(g),
            };
            marker(g, &frame, &m.at, &syms)
        })
        .collect();
    let joints = model
        .joints
        .iter()
        .map(|j| {
            let pf = &frames[j.parent];
            let ra = mat_vec(g, &pf.r, &j.at);
            let pivot = add3(g, &pf.origin, &ra);
            let axis = [pf.r[0][j.axis], pf.r[1][j.axis], pf.r[2][j.axis]];
            JointEq {
                pivot,
                axis,
                parent_rotation: pf.r,
            }
        })
        .collect();
    Ok(Equations {
        mass_matrix,
        bias,
        kinetic,
        potential,
        markers,
        bodies,
        joints,
    })
}

/// The frames of all bodies, in body order (computed parents first).
fn frames(model: &mut Model, syms: &Symbols) -> Vec<Frame> {
    let g = &mut model.graph;
    let mut frames: Vec<Option<Frame>> = (0..model.bodies.len()).map(|_| None).collect();
    for &b in &model.body_order {
        let body = &model.bodies[b];
        let mut f = match body.parent {
            None => ground(g),
            Some(p) => {
                let pf = frames[p].as_ref().expect("parents come first");
                Frame {
                    r: pf.r,
                    origin: pf.origin,
                    omega: pf.omega,
                }
            }
        };
        for step in &body.steps {
            match *step {
                Step::Translate(v) => {
                    let rv = mat_vec(g, &f.r, &v);
                    f.origin = add3(g, &f.origin, &rv);
                }
                Step::Rotate(axis, angle) => {
                    let ra = elementary(g, axis, angle);
                    f.r = mat_mul(g, &f.r, &ra);
                    let rat = transpose(&ra);
                    let mut w = mat_vec(g, &rat, &f.omega);
                    let rate = g.time_derivative(angle, &syms.chain);
                    w[axis] = g.add(w[axis], rate);
                    f.omega = w;
                }
            }
        }
        frames[b] = Some(f);
    }
    frames
        .into_iter()
        .map(|f| f.expect("every body placed"))
        .collect()
}

/// Every body's kinematics, and the kinetic and potential energy.
fn bodies(model: &mut Model, frames: &[Frame], syms: &Symbols) -> (Vec<BodyEq>, Id, Id) {
    let g = &mut model.graph;
    let chain = &syms.chain;
    let mut bodies = Vec::new();
    let mut kinetic_terms = Vec::new();
    let mut potential_terms = Vec::new();
    let half = g.constant(0.5);
    for (body, f) in model.bodies.iter().zip(frames) {
        let rc = mat_vec(g, &f.r, &body.cog);
        let cog = add3(g, &f.origin, &rc);
        let velocity = cog.map(|x| g.time_derivative(x, chain));
        let jac_velocity: Vec<Vec3> = syms
            .qd
            .iter()
            .map(|&s| velocity.map(|x| g.diff(x, s)))
            .collect();
        let jac_omega: Vec<Vec3> = syms
            .qd
            .iter()
            .map(|&s| f.omega.map(|x| g.diff(x, s)))
            .collect();
        let acceleration_bias = velocity.map(|x| g.time_derivative(x, chain));
        let angular_acceleration_bias = f.omega.map(|x| g.time_derivative(x, chain));
        // ½ m v·v + ½ ωᵀ I ω
        let vv = dot(g, &velocity, &velocity);
        let iw = mat_vec(g, &body.inertia, &f.omega);
        let wiw = dot(g, &f.omega, &iw);
        let t = g.product([half, body.mass, vv]);
        let r = g.mul(half, wiw);
        kinetic_terms.push(t);
        kinetic_terms.push(r);
        // −m g·r
        let gr = dot(g, &model.gravity, &cog);
        let v = g.mul(body.mass, gr);
        potential_terms.push(g.neg(v));
        bodies.push(BodyEq {
            rotation: f.r,
            origin: f.origin,
            cog,
            velocity,
            omega: f.omega,
            jac_velocity,
            jac_omega,
            acceleration_bias,
            angular_acceleration_bias,
        });
    }
    let kinetic = g.sum(kinetic_terms);
    let potential = g.sum(potential_terms);
    (bodies, kinetic, potential)
}

fn symbols(model: &Model) -> Symbols {
    let n = model.n();
    let q: Vec<u32> = (0..n).map(|i| model.q_symbol(i)).collect();
    let qd: Vec<u32> = (0..n).map(|i| model.qd_symbol(i)).collect();
    let chain = (0..n).map(|i| (q[i], model.qd[i])).collect();
    Symbols { q, qd, chain }
}

/// The mass matrix and the bias by Lagrange's equations from the energies
/// of `eq`, M_ij = ∂²T/∂q̇_i∂q̇_j and
/// h_i = d/dt(∂T/∂q̇_i)|_(q̈=0) − ∂T/∂q_i + ∂V/∂q_i: the second formulation
/// that the generated (projected) ones are checked against.
pub fn lagrange_equations(model: &mut Model, eq: &Equations) -> (Vec<Vec<Id>>, Vec<Id>) {
    let syms = symbols(model);
    lagrange(&mut model.graph, eq.kinetic, eq.potential, &syms)
}

/// Lagrange's equations: the mass matrix (full, symmetric) and the bias.
fn lagrange(g: &mut Graph, kinetic: Id, potential: Id, syms: &Symbols) -> (Vec<Vec<Id>>, Vec<Id>) {
    let n = syms.q.len();
    let momenta: Vec<Id> = syms.qd.iter().map(|&s| g.diff(kinetic, s)).collect();
    let zero = g.zero();
    let mut mass_matrix = vec![vec![zero; n]; n];
    // Entry (i, j) and its mirror (j, i): indices read best.
    #[allow(clippy::needless_range_loop)]
    for i in 0..n {
        for j in i..n {
            let m = g.diff(momenta[i], syms.qd[j]);
            mass_matrix[i][j] = m;
            mass_matrix[j][i] = m;
        }
    }
    let mut bias = Vec::with_capacity(n);
    for (&p, &q) in momenta.iter().zip(&syms.q) {
        let dpdt = g.time_derivative(p, &syms.chain);
        let dtdq = g.diff(kinetic, q);
        let dvdq = g.diff(potential, q);
        let h = g.linear_combination([(dpdt, 1.0), (dtdq, -1.0), (dvdq, 1.0)]);
        bias.push(h);
    }
    (mass_matrix, bias)
}

/// The equations of motion by projecting each body's Newton–Euler
/// equations onto the coordinates (Kane's form, equal to Lagrange's for
/// these holonomic systems):
/// M_ij = Σ_b m·J_v,i·J_v,j + J_ω,i·I·J_ω,j and
/// h_i = Σ_b m·J_v,i·(J̇_v·q̇ − g) + J_ω,i·(I·J̇_ω·q̇ + ω × I·ω),
/// with ω, J_ω and I in body axes. Its terms are the bodies' kinematics,
/// which the markers and the pin reactions share: for the reference
/// machine the bias takes 490 operations instead of Lagrange's 783.
fn projected(
    g: &mut Graph,
    parts: &[crate::resolved::Body],
    bodies: &[BodyEq],
    gravity: &Vec3,
) -> (Vec<Vec<Id>>, Vec<Id>) {
    let n = bodies.first().map_or(0, |b| b.jac_velocity.len());
    let zero = g.zero();
    let mut mass_terms = vec![vec![Vec::new(); n]; n];
    let mut bias_terms = vec![Vec::new(); n];
    for (part, b) in parts.iter().zip(bodies) {
        // The body's inertial force per unit mass and its moment.
        let linear = [0, 1, 2].map(|k| g.sub(b.acceleration_bias[k], gravity[k]));
        let i_alpha = mat_vec(g, &part.inertia, &b.angular_acceleration_bias);
        let i_omega = mat_vec(g, &part.inertia, &b.omega);
        let gyro = cross(g, &b.omega, &i_omega);
        let angular = add3(g, &i_alpha, &gyro);
        let i_jw: Vec<Vec3> = b
            .jac_omega
            .iter()
            .map(|w| mat_vec(g, &part.inertia, w))
            .collect();
        for i in 0..n {
            let f = dot(g, &b.jac_velocity[i], &linear);
            let fm = g.mul(part.mass, f);
            let m = dot(g, &b.jac_omega[i], &angular);
            bias_terms[i].extend([fm, m]);
            for j in i..n {
                let vv = dot(g, &b.jac_velocity[i], &b.jac_velocity[j]);
                let mvv = g.mul(part.mass, vv);
                let ww = dot(g, &b.jac_omega[i], &i_jw[j]);
                mass_terms[i][j].extend([mvv, ww]);
            }
        }
    }
    let mut mass_matrix = vec![vec![zero; n]; n];
    for i in 0..n {
        for j in i..n {
            let m = g.sum(std::mem::take(&mut mass_terms[i][j]));
            mass_matrix[i][j] = m;
            mass_matrix[j][i] = m;
        }
    }
    let bias = bias_terms.into_iter().map(|t| g.sum(t)).collect();
    (mass_matrix, bias)
}

/// a × b.
pub fn cross(g: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|k| {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let p = g.mul(a[i], b[j]);
        let m = g.mul(a[j], b[i]);
        g.sub(p, m)
    })
}

/// Refuses a coordinate that moves no mass (a zero on the diagonal of M).
fn moving_mass(model: &Model, mass_matrix: &[Vec<Id>]) -> syn::Result<()> {
    let mut cx = Ctxt::new();
    for (i, row) in mass_matrix.iter().enumerate() {
        if model.graph.is_const(row[i], 0.0) {
            cx.error_at(
                model.coord_spans[i],
                format!(
                    "coordinate `{}` moves no mass: no body's position or rotation depends on it, so the mass matrix would be singular",
                    model.coords[i]
                ),
            );
        }
    }
    cx.check()
}

/// Kinematics of a marker at `at` (body axes) on a body's frame `f`.
fn marker(g: &mut Graph, f: &Frame, at: &Vec3, syms: &Symbols) -> MarkerEq {
    let ra = mat_vec(g, &f.r, at);
    let position = add3(g, &f.origin, &ra);
    let velocity = position.map(|x| g.time_derivative(x, &syms.chain));
    let jacobian = syms
        .q
        .iter()
        .map(|&s| position.map(|x| g.diff(x, s)))
        .collect();
    let acceleration_bias = velocity.map(|x| g.time_derivative(x, &syms.chain));
    MarkerEq {
        position,
        velocity,
        jacobian,
        acceleration_bias,
    }
}

fn ground(g: &mut Graph) -> Frame {
    let z = g.zero();
    let o = g.one();
    Frame {
        r: [[o, z, z], [z, o, z], [z, z, o]],
        origin: [z; 3],
        omega: [z; 3],
    }
}

/// The elementary rotation about `axis` (0 = x, 1 = y, 2 = z), body → parent.
pub fn elementary(g: &mut Graph, axis: usize, angle: Id) -> Mat3 {
    let c = g.cos(angle);
    let s = g.sin(angle);
    let ms = g.neg(s);
    let z = g.zero();
    let o = g.one();
    match axis {
        0 => [[o, z, z], [z, c, ms], [z, s, c]],
        1 => [[c, z, s], [z, o, z], [ms, z, c]],
        _ => [[c, ms, z], [s, c, z], [z, z, o]],
    }
}

pub fn mat_mul(g: &mut Graph, a: &Mat3, b: &Mat3) -> Mat3 {
    let mut out = [[g.zero(); 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            let terms: Vec<Id> = (0..3).map(|k| g.mul(a[i][k], b[k][j])).collect();
            *x = g.sum(terms);
        }
    }
    out
}

pub fn mat_vec(g: &mut Graph, a: &Mat3, v: &Vec3) -> Vec3 {
    let mut out = [g.zero(); 3];
    for (i, x) in out.iter_mut().enumerate() {
        let terms: Vec<Id> = (0..3).map(|k| g.mul(a[i][k], v[k])).collect();
        *x = g.sum(terms);
    }
    out
}

pub fn transpose(a: &Mat3) -> Mat3 {
    let mut t = *a;
    for (i, row) in t.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[j][i];
        }
    }
    t
}

pub fn add3(g: &mut Graph, a: &Vec3, b: &Vec3) -> Vec3 {
    [0, 1, 2].map(|k| g.add(a[k], b[k]))
}

pub fn dot(g: &mut Graph, a: &Vec3, b: &Vec3) -> Id {
    let terms: Vec<Id> = (0..3).map(|k| g.mul(a[k], b[k])).collect();
    g.sum(terms)
}

//! Force elements: the non-linear springs, dampers, tyres and stops that
//! act on a model.
//!
//! Every element contributes to the generalised forces Q, either through
//! the Jacobians of the markers it acts on (Q += Jᵀ·F) or directly on one
//! coordinate (a moment on a joint angle), and reports one output channel
//! (its force in N or moment in N·m).
//!
//! Elements whose law switches (a tyre lifting off, a stop closing, a
//! cylinder changing from compression to tension) expose *indicators*:
//! functions of the state whose sign selects the branch of the law. During
//! an integration step the branches are frozen and the integrator locates
//! where an indicator changes sign, steps exactly onto that point and
//! switches there, so no step straddles a kink.

mod cylinder;
mod springs;
mod stops;
mod tyre;

pub use cylinder::{Cylinder, CylinderPair, HydraulicCylinder};
pub use springs::{ExternalForce, Spring, TorsionalSpring};
pub use stops::FreePlayStops;
pub use tyre::Tyre;

use nalgebra::{SVector, Vector3};

use crate::MarkerKinematics;

/// What an element sees of the machine at one instant.
pub struct Kinematics<'a, const N: usize> {
    /// Time (s).
    pub t: f64,
    pub q: &'a SVector<f64, N>,
    pub qd: &'a SVector<f64, N>,
    /// Kinematics of every marker the elements use, by marker index
    /// (entries of unused markers are not computed).
    pub markers: &'a [MarkerKinematics<N>],
    /// Road height and rate under each tyre, by wheel index.
    pub road: &'a [(f64, f64)],
}

/// A load an element puts on a body, for Newton–Euler pin reactions.
#[derive(Copy, Clone, Debug, PartialEq)]
pub enum BodyLoad {
    /// A force (N, ground axes) at a marker.
    Force { marker: usize, force: Vector3<f64> },
    /// A moment (N·m) about a coordinate that is a revolute joint angle:
    /// +moment·axis on the joint's child, −moment·axis on its parent.
    JointMoment { coordinate: usize, moment: f64 },
}

/// One force element.
#[derive(Clone, Debug, PartialEq)]
pub enum Element {
    Tyre(Tyre),
    CylinderPair(CylinderPair),
    Cylinder(Cylinder),
    FreePlayStops(FreePlayStops),
    Spring(Spring),
    TorsionalSpring(TorsionalSpring),
    ExternalForce(ExternalForce),
}

/// The result of evaluating one element.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The output channel's value (force N or moment N·m).
    pub value: f64,
    /// The loads it puts on bodies (at most two).
    pub loads: [Option<BodyLoad>; 2],
}

impl Element {
    /// The output channel's name, e.g. `F_fl` or `M_f`.
    pub fn channel(&self) -> &str {
        match self {
            Element::Tyre(e) => &e.channel,
            Element::CylinderPair(e) => &e.channel,
            Element::Cylinder(e) => &e.channel,
            Element::FreePlayStops(e) => &e.channel,
            Element::Spring(e) => &e.channel,
            Element::TorsionalSpring(e) => &e.channel,
            Element::ExternalForce(e) => &e.channel,
        }
    }

    /// The coordinate the element acts on directly, if it does.
    pub fn coordinate(&self) -> Option<usize> {
        match self {
            Element::CylinderPair(e) => Some(e.coordinate),
            Element::FreePlayStops(e) => Some(e.coordinate),
            Element::TorsionalSpring(e) => Some(e.coordinate),
            _ => None,
        }
    }

    /// The markers whose kinematics this element needs.
    pub fn markers(&self) -> Vec<usize> {
        match self {
            Element::Tyre(e) => vec![e.marker],
            Element::Cylinder(e) => vec![e.marker_a, e.marker_b],
            Element::Spring(e) => vec![e.marker_a, e.marker_b],
            Element::ExternalForce(e) => vec![e.marker],
            Element::CylinderPair(_) | Element::FreePlayStops(_) | Element::TorsionalSpring(_) => {
                vec![]
            }
        }
    }

    /// How many indicators the law has.
    pub fn n_indicators(&self) -> usize {
        match self {
            Element::Tyre(_) => 2,
            Element::FreePlayStops(_) => 3,
            Element::Cylinder(_) => 1,
            _ => 0,
        }
    }

    /// What each indicator's sign change means, for the event list:
    /// (`positive → negative`, `negative → positive`).
    pub fn indicator_meaning(&self, k: usize) -> (&'static str, &'static str) {
        match (self, k) {
            (Element::Tyre(_), 0) => ("lift-off", "touch-down"),
            (Element::Tyre(_), _) => ("force clamp on", "force clamp off"),
            (Element::FreePlayStops(_), 0) => ("leaves positive stop", "hits positive stop"),
            (Element::FreePlayStops(_), 1) => ("leaves negative stop", "hits negative stop"),
            (Element::FreePlayStops(_), _) => ("stop clamp on", "stop clamp off"),
            (Element::Cylinder(_), _) => ("compression", "tension"),
            _ => ("", ""),
        }
    }

    /// Whether a switch of indicator `k` matters with the element's
    /// branches `mode`: a tyre's clamp only while it touches the road, a
    /// stop's clamp only while it is in contact. Irrelevant switches are not
    /// reported as events.
    pub fn switch_matters(&self, k: usize, mode: &[bool]) -> bool {
        match (self, k) {
            (Element::Tyre(_), 1) => mode[0],
            (Element::FreePlayStops(_), 2) => mode[0] || mode[1],
            _ => true,
        }
    }

    /// Writes the indicators into `out` (length [`Element::n_indicators`]).
    pub fn indicators<const N: usize>(&self, k: &Kinematics<N>, out: &mut [f64]) {
        match self {
            Element::Tyre(e) => e.indicators(k, out),
            Element::FreePlayStops(e) => e.indicators(k, out),
            Element::Cylinder(e) => e.indicators(k, out),
            _ => {}
        }
    }

    /// Adds the generalised force to `q_force` with the law's branches
    /// frozen as `mode` (one flag per indicator: indicator > 0).
    pub fn apply<const N: usize>(
        &self,
        k: &Kinematics<N>,
        mode: &[bool],
        q_force: &mut SVector<f64, N>,
    ) -> Evaluation {
        match self {
            Element::Tyre(e) => e.apply(k, mode, q_force),
            Element::CylinderPair(e) => e.apply(k, q_force),
            Element::Cylinder(e) => e.apply(k, mode, q_force),
            Element::FreePlayStops(e) => e.apply(k, mode, q_force),
            Element::Spring(e) => e.apply(k, q_force),
            Element::TorsionalSpring(e) => e.apply(k, q_force),
            Element::ExternalForce(e) => e.apply(k, q_force),
        }
    }
}

/// The line between two markers: its length, the rate of the length and
/// the unit vector from `b` to `a`.
#[inline]
pub(crate) fn line_between<const N: usize>(
    a: &MarkerKinematics<N>,
    b: &MarkerKinematics<N>,
) -> (f64, f64, Vector3<f64>) {
    let d = a.position - b.position;
    let l = d.norm();
    let u = d / l;
    (l, u.dot(&(a.velocity - b.velocity)), u)
}

/// An axial force `f` along the line between markers `a` and `b`
/// (> 0 pushes them apart): +f·u on a, −f·u on b, into Q.
pub(crate) fn apply_axial<const N: usize>(
    k: &Kinematics<N>,
    a: usize,
    b: usize,
    u: &Vector3<f64>,
    f: f64,
    q_force: &mut SVector<f64, N>,
) -> Evaluation {
    let fa = u * f;
    add_marker_force(&k.markers[a], &fa, q_force);
    add_marker_force(&k.markers[b], &(-fa), q_force);
    Evaluation {
        value: f,
        loads: [
            Some(BodyLoad::Force {
                marker: a,
                force: fa,
            }),
            Some(BodyLoad::Force {
                marker: b,
                force: -fa,
            }),
        ],
    }
}

/// Q += Jᵀ·F for a force F (ground axes) at a marker.
#[inline]
pub(crate) fn add_marker_force<const N: usize>(
    m: &MarkerKinematics<N>,
    f: &Vector3<f64>,
    q_force: &mut SVector<f64, N>,
) {
    for j in 0..N {
        q_force[j] +=
            m.jacobian[(0, j)] * f[0] + m.jacobian[(1, j)] * f[1] + m.jacobian[(2, j)] * f[2];
    }
}

#[cfg(test)]
pub(crate) mod test_support {
    use super::*;
    use nalgebra::SMatrix;

    /// A marker at height `y` moving at `yd`, whose height is coordinate 0.
    pub fn vertical_marker(y: f64, yd: f64) -> MarkerKinematics<2> {
        let mut jac = SMatrix::<f64, 3, 2>::zeros();
        jac[(1, 0)] = 1.0;
        MarkerKinematics {
            position: Vector3::new(0.0, y, 0.0),
            velocity: Vector3::new(0.0, yd, 0.0),
            jacobian: jac,
        }
    }
}

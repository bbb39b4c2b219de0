//! Linear springs and dampers, and prescribed forces, for modelling other
//! machines.

use std::sync::Arc;

use nalgebra::{SVector, Vector3};

use super::law::{
    apply_axial, apply_joint_moment, apply_marker_force, line_between, Evaluation, ForceElement,
    ForceJacobian, Kinematics,
};

/// A linear translational spring–damper between two markers:
/// F = −k·(L − L₀) − c·L̇ along the line a–b (positive pushes apart).
#[derive(Clone, Debug, PartialEq)]
pub struct Spring {
    /// Output channel: the axial force F (N), positive pushing a and b
    /// apart.
    pub channel: String,
    /// The markers at its ends (indices in `Model::MARKERS`, e.g.
    /// `MyMachine::BOOM_TIP`).
    pub marker_a: usize,
    pub marker_b: usize,
    /// Free length L₀ (m).
    pub free_length: f64,
    /// k (N/m).
    pub stiffness: f64,
    /// c (N·s/m).
    pub damping: f64,
}

impl<const N: usize> ForceElement<N> for Spring {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn markers(&self) -> Vec<usize> {
        vec![self.marker_a, self.marker_b]
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, _: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let (l, ld, u) = line_between(&k.markers[self.marker_a], &k.markers[self.marker_b]);
        let f = -self.stiffness * (l - self.free_length) - self.damping * ld;
        apply_axial(k, self.marker_a, self.marker_b, &u, f, q_force)
    }

    fn jacobian(&self, k: &Kinematics<N>, _: &[bool], out: &mut ForceJacobian<N>) {
        let (l, ld, _) = line_between(&k.markers[self.marker_a], &k.markers[self.marker_b]);
        let f = -self.stiffness * (l - self.free_length) - self.damping * ld;
        let (a, b) = (self.marker_a, self.marker_b);
        out.axial_force(k, a, b, f, -self.stiffness, -self.damping);
    }
}

/// A torsional spring–damper on one coordinate: M = −k·(q − q₀) − c·q̇.
#[derive(Clone, Debug, PartialEq)]
pub struct TorsionalSpring {
    /// Output channel: the generalised force M on the coordinate (N·m on an
    /// angle, positive turning it positive; N on a displacement).
    pub channel: String,
    /// The coordinate it acts on (index in `Model::COORDINATES`, e.g.
    /// `MyMachine::ALPHA_B`); on a joint angle, M acts on the child body
    /// about the joint axis and the opposite on the parent.
    pub coordinate: usize,
    /// The unloaded value q₀ (rad, or m).
    pub free_angle: f64,
    /// k (N·m/rad, or N/m).
    pub stiffness: f64,
    /// c (N·m·s/rad, or N·s/m).
    pub damping: f64,
}

impl<const N: usize> ForceElement<N> for TorsionalSpring {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn coordinate(&self) -> Option<usize> {
        Some(self.coordinate)
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, _: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let i = self.coordinate;
        let m = -self.stiffness * (k.q[i] - self.free_angle) - self.damping * k.qd[i];
        apply_joint_moment(i, m, q_force)
    }

    fn jacobian(&self, _: &Kinematics<N>, _: &[bool], out: &mut ForceJacobian<N>) {
        out.joint_moment(self.coordinate, -self.stiffness, -self.damping);
    }
}

/// A prescribed force F(t) (N, ground axes) at a marker. The output channel
/// is its magnitude.
#[derive(Clone)]
pub struct ExternalForce {
    /// Output channel: |F(t)| (N).
    pub channel: String,
    /// The marker it acts at (index in `Model::MARKERS`).
    pub marker: usize,
    /// F(t) (N, ground axes: x forward, y up, z right) at time t (s).
    pub force: Arc<dyn Fn(f64) -> Vector3<f64> + Send + Sync>,
}

impl std::fmt::Debug for ExternalForce {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExternalForce")
            .field("channel", &self.channel)
            .field("marker", &self.marker)
            .finish_non_exhaustive()
    }
}

impl PartialEq for ExternalForce {
    fn eq(&self, o: &ExternalForce) -> bool {
        self.channel == o.channel && self.marker == o.marker && Arc::ptr_eq(&self.force, &o.force)
    }
}

impl<const N: usize> ForceElement<N> for ExternalForce {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn markers(&self) -> Vec<usize> {
        vec![self.marker]
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, _: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let f = (self.force)(k.t);
        apply_marker_force(k, self.marker, f, f.norm(), q_force)
    }

    /// F(t) depends on no state, but Q = Jᵀ·F does, through J(q).
    fn jacobian(&self, k: &Kinematics<N>, _: &[bool], out: &mut ForceJacobian<N>) {
        out.marker_force(k, self.marker, &(self.force)(k.t), &[]);
    }

    fn depends_on_time(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MarkerKinematics;
    use nalgebra::SMatrix;

    #[test]
    fn spring_and_torsional_spring_and_external_force() {
        let mk = |p: Vector3<f64>, v: Vector3<f64>, c: usize| {
            let mut jac = SMatrix::<f64, 3, 2>::zeros();
            jac[(1, c)] = 1.0;
            MarkerKinematics {
                position: p,
                velocity: v,
                jacobian: jac,
            }
        };
        // a 0.9 m above b, free length 1 m, closing at 0.2 m/s.
        let markers = [
            mk(Vector3::new(0.0, 0.9, 0.0), Vector3::new(0.0, -0.2, 0.0), 0),
            mk(Vector3::zeros(), Vector3::zeros(), 1),
        ];
        let (q, qd) = (
            SVector::<f64, 2>::new(0.5, 0.0),
            SVector::<f64, 2>::new(0.3, 0.0),
        );
        let k = Kinematics {
            t: 2.0,
            q: &q,
            qd: &qd,
            markers: &markers,
            road: &[],
        };
        let s = Spring {
            channel: "F".into(),
            marker_a: 0,
            marker_b: 1,
            free_length: 1.0,
            stiffness: 1e4,
            damping: 100.0,
        };
        let mut qf = SVector::zeros();
        let e = s.apply(&k, &[], &mut qf);
        assert!((e.value - (1e4 * 0.1 + 100.0 * 0.2)).abs() < 1e-9);
        assert!((qf[0] - e.value).abs() < 1e-9 && (qf[1] + e.value).abs() < 1e-9);
        let t = TorsionalSpring {
            channel: "M".into(),
            coordinate: 0,
            free_angle: 0.2,
            stiffness: 10.0,
            damping: 1.0,
        };
        let mut qf = SVector::zeros();
        assert!((t.apply(&k, &[], &mut qf).value - (-3.0 - 0.3)).abs() < 1e-12);
        let f = ExternalForce {
            channel: "P".into(),
            marker: 0,
            force: Arc::new(|t| Vector3::new(0.0, -t, 0.0)),
        };
        let mut qf = SVector::zeros();
        assert_eq!(f.apply(&k, &[], &mut qf).value, 2.0);
        assert_eq!(qf[0], -2.0);
    }
}

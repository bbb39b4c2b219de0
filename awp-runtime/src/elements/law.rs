//! What every force law shares: the [`ForceElement`] trait, what an
//! element sees of the machine ([`Kinematics`]), what it returns
//! ([`Evaluation`], [`BodyLoad`]), and the helpers that turn a force at a
//! marker, along a line or about a joint into generalised forces.

use std::fmt::Debug;
use std::sync::Arc;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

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
    /// Road height (m) and rate (m/s) under each wheel, by wheel index.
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

/// The result of evaluating one element.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Evaluation {
    /// The output channel's value (force N or moment N·m).
    pub value: f64,
    /// The loads it puts on bodies (at most two).
    pub loads: [Option<BodyLoad>; 2],
}

impl Evaluation {
    /// Nothing evaluated yet.
    pub const ZERO: Evaluation = Evaluation {
        value: 0.0,
        loads: [None, None],
    };
}

/// What a sign change of one indicator means, for the event list.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct IndicatorMeaning {
    /// The switch from positive to negative, e.g. `lift-off`.
    pub falling: &'static str,
    /// The switch from negative to positive, e.g. `touch-down`.
    pub rising: &'static str,
}

/// A force law acting on a model with `N` coordinates.
///
/// `mode` is the law's branch selection frozen over a step: one flag per
/// indicator, `true` where the indicator is > 0.
pub trait ForceElement<const N: usize>: Debug + Send + Sync {
    /// The output channel's name, e.g. `F_fl` or `M_f`.
    fn channel(&self) -> &str;

    /// The coordinate the element acts on directly, if it does (its
    /// channel is then in N·m on an angle, N on a length).
    fn coordinate(&self) -> Option<usize> {
        None
    }

    /// The markers whose kinematics this element needs.
    fn markers(&self) -> Vec<usize> {
        Vec::new()
    }

    /// The meaning of each indicator; their number is the law's number of
    /// indicators.
    fn indicator_meanings(&self) -> &'static [IndicatorMeaning] {
        &[]
    }

    /// Writes the indicators into `out` (one per
    /// [`ForceElement::indicator_meanings`]).
    fn indicators(&self, _k: &Kinematics<N>, _out: &mut [f64]) {}

    /// Whether a switch of indicator `k` matters with the element's
    /// branches `mode` (e.g. a tyre's clamp only while it touches the
    /// road). Irrelevant switches are not reported as events.
    fn switch_matters(&self, _k: usize, _mode: &[bool]) -> bool {
        true
    }

    /// Adds the generalised force to `q_force` with the law's branches
    /// frozen as `mode`.
    fn apply(&self, k: &Kinematics<N>, mode: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation;

    /// [`ForceElement::apply`] into `out`. Called through `dyn`, this
    /// writes the evaluation where it is kept: returned through the
    /// stack, its copy would reload what the call has just stored.
    fn apply_into(
        &self,
        k: &Kinematics<N>,
        mode: &[bool],
        q_force: &mut SVector<f64, N>,
        out: &mut Evaluation,
    ) {
        *out = self.apply(k, mode, q_force);
    }

    /// Adds the law's exact partial derivatives ∂Q/∂q and ∂Q/∂q̇ with the
    /// branches `mode` (those of the branch: a switch is not
    /// differentiated) to `out`, by [`ForceJacobian::marker_force`] and
    /// [`ForceJacobian::joint_moment`].
    fn jacobian(&self, k: &Kinematics<N>, mode: &[bool], out: &mut ForceJacobian<N>);

    /// Whether the law reads the time itself, not only through the state
    /// and the road (a prescribed force F(t)): such a law can move a
    /// machine at rest, so a stretch at rest is not skipped over.
    fn depends_on_time(&self) -> bool {
        false
    }

    /// How many indicators the law has.
    fn n_indicators(&self) -> usize {
        self.indicator_meanings().len()
    }

    /// What indicator `k`'s sign change means: (`positive → negative`,
    /// `negative → positive`).
    fn indicator_meaning(&self, k: usize) -> (&'static str, &'static str) {
        let m = self.indicator_meanings()[k];
        (m.falling, m.rising)
    }
}

/// How a force at a marker depends on one marker's motion: that marker,
/// ∂f/∂r (N/m) and ∂f/∂v (N·s/m) of its position and velocity, ground
/// axes.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct MarkerDependence {
    pub marker: usize,
    pub position: Matrix3<f64>,
    pub velocity: Matrix3<f64>,
}

/// The partial derivatives of the generalised forces Q(t, q, q̇) that the
/// elements add to, and what they need for it: each marker's ∂J/∂q_k.
pub struct ForceJacobian<'a, const N: usize> {
    /// ∂Q/∂q: entry (i, k) = ∂Q_i/∂q_k.
    pub dq: SMatrix<f64, N, N>,
    /// ∂Q/∂q̇.
    pub dqd: SMatrix<f64, N, N>,
    /// ∂J/∂q_k of each marker's Jacobian, by marker index (computed for
    /// the markers the elements use).
    pub marker_jacobians: &'a [[SMatrix<f64, 3, N>; N]],
}

impl<const N: usize> ForceJacobian<'_, N> {
    /// A force `f` (ground axes) at marker `at`, Q += J_atᵀ·f, that
    /// depends on the motion of the markers in `inputs`:
    ///
    /// ∂Q/∂q = Σ_k (∂J_at/∂q_k)ᵀ·f ⊗ e_k + J_atᵀ·Σ_i (∂f/∂r_i·J_i + ∂f/∂v_i·∂v_i/∂q),
    /// ∂Q/∂q̇ = J_atᵀ·Σ_i ∂f/∂v_i·J_i, with ∂v_i/∂q = Σ_j (∂J_i/∂q)·q̇_j.
    pub fn marker_force(
        &mut self,
        k: &Kinematics<N>,
        at: usize,
        f: &Vector3<f64>,
        inputs: &[MarkerDependence],
    ) {
        let ja = &k.markers[at].jacobian;
        let dja = &self.marker_jacobians[at];
        for (c, djc) in dja.iter().enumerate() {
            // Column c of ∂Q/∂q from ∂J/∂q_c: (∂J/∂q_c)ᵀ·f.
            let col = djc.transpose() * f;
            for i in 0..N {
                self.dq[(i, c)] += col[i];
            }
        }
        for d in inputs {
            let ji = &k.markers[d.marker].jacobian;
            let dji = &self.marker_jacobians[d.marker];
            // ∂v_i/∂q: column c is (∂J_i/∂q_c)·q̇.
            let dv = SMatrix::<f64, 3, N>::from_fn(|r, c| (dji[c].row(r) * k.qd)[0]);
            self.dq += ja.transpose() * (d.position * ji + d.velocity * dv);
            self.dqd += ja.transpose() * (d.velocity * ji);
        }
    }

    /// A moment m(q_c, q̇_c) on coordinate `coordinate` (Q_c += m), with
    /// ∂m/∂q_c = `dq` and ∂m/∂q̇_c = `dqd`.
    pub fn joint_moment(&mut self, coordinate: usize, dq: f64, dqd: f64) {
        self.dq[(coordinate, coordinate)] += dq;
        self.dqd[(coordinate, coordinate)] += dqd;
    }

    /// An axial force F(L, L̇) along the line between markers `a` and `b`
    /// (+F·u on a, −F·u on b, u = (r_a − r_b)/L), with ∂F/∂L = `df_dl` and
    /// ∂F/∂L̇ = `df_dld`: ∂u/∂d = (I − u·uᵀ)/L, ∂L/∂d = uᵀ,
    /// ∂L̇/∂d = v_relᵀ·(I − u·uᵀ)/L, ∂L̇/∂v_rel = uᵀ, d = r_a − r_b.
    pub fn axial_force(
        &mut self,
        k: &Kinematics<N>,
        a: usize,
        b: usize,
        f: f64,
        df_dl: f64,
        df_dld: f64,
    ) {
        let (ma, mb) = (&k.markers[a], &k.markers[b]);
        let d = ma.position - mb.position;
        let l = d.norm();
        if !(l.is_finite() && l > 0.0) {
            // Coincident markers: no line, no derivative (the force itself
            // is then not finite, and the run stops saying so).
            return;
        }
        let u = d / l;
        let v_rel = ma.velocity - mb.velocity;
        let across = (Matrix3::identity() - u * u.transpose()) / l;
        let df_dd = df_dl * u.transpose() + df_dld * (v_rel.transpose() * across);
        // f_a = F·u: ∂f_a/∂d = u·∂F/∂d + F·∂u/∂d; ∂f_a/∂v_rel = u·∂F/∂L̇·uᵀ.
        let dfa_dd = u * df_dd + across * f;
        let dfa_dv = u * u.transpose() * df_dld;
        let on_a = [
            MarkerDependence {
                marker: a,
                position: dfa_dd,
                velocity: dfa_dv,
            },
            MarkerDependence {
                marker: b,
                position: -dfa_dd,
                velocity: -dfa_dv,
            },
        ];
        let on_b = on_a.map(|d| MarkerDependence {
            position: -d.position,
            velocity: -d.velocity,
            ..d
        });
        self.marker_force(k, a, &(u * f), &on_a);
        self.marker_force(k, b, &(-u * f), &on_b);
    }
}

/// A force element of a machine, shared between the clones of a system.
pub type Element<const N: usize> = Arc<dyn ForceElement<N>>;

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

/// A force `f` (N, ground axes) at marker `marker`, into Q; its channel
/// value is `value`.
pub(crate) fn apply_marker_force<const N: usize>(
    k: &Kinematics<N>,
    marker: usize,
    f: Vector3<f64>,
    value: f64,
    q_force: &mut SVector<f64, N>,
) -> Evaluation {
    add_marker_force(&k.markers[marker], &f, q_force);
    Evaluation {
        value,
        loads: [Some(BodyLoad::Force { marker, force: f }), None],
    }
}

/// A moment `m` about coordinate `coordinate` (N·m on a joint angle: +m on
/// the joint's child, −m on its parent), into Q.
pub(crate) fn apply_joint_moment<const N: usize>(
    coordinate: usize,
    m: f64,
    q_force: &mut SVector<f64, N>,
) -> Evaluation {
    q_force[coordinate] += m;
    Evaluation {
        value: m,
        loads: [
            Some(BodyLoad::JointMoment {
                coordinate,
                moment: m,
            }),
            None,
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

/// Q += Jᵀ·F for a force F = `f`·e_y (ground axes, up) at a marker: a
/// tyre's. The same as [`add_marker_force`] of (0, f, 0), whose other
/// two products are zeros (of a finite Jacobian), without them.
#[inline]
pub(crate) fn add_marker_vertical_force<const N: usize>(
    m: &MarkerKinematics<N>,
    f: f64,
    q_force: &mut SVector<f64, N>,
) {
    for j in 0..N {
        q_force[j] += m.jacobian[(1, j)] * f;
    }
}

#[cfg(test)]
mod tests {
    use super::test_support::vertical_marker;
    use super::*;

    #[test]
    fn a_vertical_force_adds_what_the_general_force_adds() {
        // A Jacobian with every entry set, and forces of either sign.
        let mut m = vertical_marker(0.3, 0.1);
        m.jacobian = SMatrix::<f64, 3, 2>::from_row_slice(&[0.7, -1.3, 2.9, 0.4, -5.1, 1e-3]);
        for f in [1.0, -2.5e4, 3.7e-6] {
            let start = SVector::<f64, 2>::new(-12.5, 0.25);
            let (mut general, mut vertical) = (start, start);
            add_marker_force(&m, &Vector3::new(0.0, f, 0.0), &mut general);
            add_marker_vertical_force(&m, f, &mut vertical);
            assert_eq!(general, vertical, "f = {f}");
        }
    }

    #[test]
    fn an_axial_force_between_coincident_markers_adds_no_derivative() {
        let markers = [vertical_marker(0.3, 0.1), vertical_marker(0.3, -0.2)];
        let (q, qd) = (SVector::<f64, 2>::zeros(), SVector::<f64, 2>::zeros());
        let k = Kinematics {
            t: 0.0,
            q: &q,
            qd: &qd,
            markers: &markers,
            road: &[],
        };
        let dj = [[SMatrix::<f64, 3, 2>::zeros(); 2]; 2];
        let mut out = ForceJacobian {
            dq: SMatrix::zeros(),
            dqd: SMatrix::zeros(),
            marker_jacobians: &dj,
        };
        out.axial_force(&k, 0, 1, 10.0, -1e5, -1e3);
        assert!(out.dq.iter().chain(out.dqd.iter()).all(|v| *v == 0.0));
        // Apart, the same call does add: ∂F/∂L̇ along the line.
        let mut below = vertical_marker(-0.2, 0.0);
        below.jacobian = SMatrix::<f64, 3, 2>::zeros();
        below.jacobian[(1, 1)] = 1.0;
        let apart = [vertical_marker(0.3, 0.1), below];
        let k = Kinematics {
            markers: &apart,
            ..k
        };
        out.axial_force(&k, 0, 1, 10.0, -1e5, -1e3);
        // (c on the line u = y: ∂Q_0/∂q̇_0 = −c, ∂Q_0/∂q̇_1 = +c.)
        assert_eq!((out.dqd[(0, 0)], out.dqd[(0, 1)]), (-1e3, 1e3));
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

//! Oscillation-lock hydraulic cylinders (SPEC §3.2): the closed-chamber
//! stiffness from the cylinder's geometry, a pair of them as a torsional
//! spring on a joint angle, and a single cylinder between two markers.

use std::f64::consts::PI;

use nalgebra::{SVector, Vector3};

use crate::{InvalidParameters, ParameterIssue};

use super::law::{
    apply_axial, apply_joint_moment, line_between, Evaluation, ForceElement, ForceJacobian,
    IndicatorMeaning, Kinematics,
};

/// A hydraulic cylinder with both chambers closed.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct HydraulicCylinder {
    /// Bulk modulus of the oil β (Pa).
    pub beta: f64,
    /// Bore D (m).
    pub bore: f64,
    /// Rod diameter d (m).
    pub rod: f64,
    /// Stroke S (m).
    pub stroke: f64,
    /// Piston position x₀ from the piston-side end (m).
    pub x0: f64,
    /// Hose volume on each side V_hose (m³).
    pub v_hose: f64,
}

impl HydraulicCylinder {
    /// Piston area A_p = π D²/4 (m²).
    pub fn piston_area(&self) -> f64 {
        PI * self.bore * self.bore / 4.0
    }
    /// Annulus area A_r = π (D² − d²)/4 (m²).
    pub fn annulus_area(&self) -> f64 {
        PI * (self.bore * self.bore - self.rod * self.rod) / 4.0
    }
    /// Compression stiffness K_c = β·A_p²/V_p, V_p = A_p·x₀ + V_hose (N/m).
    pub fn compression_stiffness(&self) -> f64 {
        let a = self.piston_area();
        self.beta * a * a / (a * self.x0 + self.v_hose)
    }
    /// Tension stiffness K_t = β·A_r²/V_r, V_r = A_r·(S − x₀) + V_hose (N/m).
    pub fn tension_stiffness(&self) -> f64 {
        let a = self.annulus_area();
        self.beta * a * a / (a * (self.stroke - self.x0) + self.v_hose)
    }
    /// This cylinder, or why its geometry is impossible as a refusal of
    /// the parameter group `group` it comes from.
    pub fn checked(self, group: &str) -> Result<Self, InvalidParameters> {
        self.check().map(|()| self).map_err(|problem| {
            InvalidParameters(vec![ParameterIssue {
                parameter: group.into(),
                problem,
            }])
        })
    }

    /// Why this geometry is impossible, if it is.
    pub fn check(&self) -> Result<(), String> {
        let pos = |v: f64, n: &str| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("{n} must be > 0, got {v}"))
            }
        };
        pos(self.beta, "the bulk modulus")?;
        pos(self.bore, "the bore")?;
        pos(self.stroke, "the stroke")?;
        if !(self.rod >= 0.0 && self.rod < self.bore) {
            return Err(format!(
                "the rod diameter ({}) must be >= 0 and less than the bore ({})",
                self.rod, self.bore
            ));
        }
        if !(self.x0 >= 0.0 && self.x0 <= self.stroke) {
            return Err(format!(
                "the piston position ({}) must lie within the stroke (0 to {})",
                self.x0, self.stroke
            ));
        }
        if self.v_hose.is_nan() || self.v_hose < 0.0 {
            return Err(format!("the hose volume must be >= 0, got {}", self.v_hose));
        }
        if (self.x0 == 0.0 || self.x0 == self.stroke) && self.v_hose == 0.0 {
            return Err("a chamber has no oil volume (piston at an end, no hose volume)".into());
        }
        Ok(())
    }
}

/// Two cylinders at lever arms b_AB, b_CD from a joint, one compressed and
/// one extended by a joint rotation, as one torsional spring–damper on the
/// joint angle: K_txx = K_c·b_AB² + K_t·b_CD², M = −K_txx·α − C_txx·α̇.
#[derive(Clone, Debug, PartialEq)]
pub struct CylinderPair {
    /// Output channel, e.g. `M_f` (N·m, moment on the child body about the
    /// joint axis).
    pub channel: String,
    /// The joint-angle coordinate.
    pub coordinate: usize,
    /// K_txx (N·m/rad).
    pub stiffness: f64,
    /// C_txx (N·m·s/rad).
    pub damping: f64,
}

impl CylinderPair {
    /// From the cylinders' geometry (SPEC §3.2).
    pub fn from_cylinders(
        channel: &str,
        coordinate: usize,
        cylinder: &HydraulicCylinder,
        b_ab: f64,
        b_cd: f64,
        damping: f64,
    ) -> CylinderPair {
        CylinderPair {
            channel: channel.into(),
            coordinate,
            stiffness: cylinder.compression_stiffness() * b_ab * b_ab
                + cylinder.tension_stiffness() * b_cd * b_cd,
            damping,
        }
    }
}

impl<const N: usize> ForceElement<N> for CylinderPair {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn coordinate(&self) -> Option<usize> {
        Some(self.coordinate)
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, _: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let i = self.coordinate;
        let m = -self.stiffness * k.q[i] - self.damping * k.qd[i];
        apply_joint_moment(i, m, q_force)
    }

    fn jacobian(&self, _: &Kinematics<N>, _: &[bool], out: &mut ForceJacobian<N>) {
        out.joint_moment(self.coordinate, -self.stiffness, -self.damping);
    }
}

/// A single cylinder between two markers, stiffer in compression (K_c)
/// than in tension (K_t): F = −K·ΔL − c·L̇ along the cylinder, K = K_c for
/// ΔL < 0 and K_t for ΔL > 0, ΔL = L − L₀.
#[derive(Clone, Debug, PartialEq)]
pub struct Cylinder {
    /// Output channel (N, positive pushes the eyes apart).
    pub channel: String,
    /// The markers at its two eyes (indices in `Model::MARKERS`).
    pub marker_a: usize,
    pub marker_b: usize,
    /// Length at which it carries no load (m).
    pub free_length: f64,
    /// K_c (N/m).
    pub compression_stiffness: f64,
    /// K_t (N/m).
    pub tension_stiffness: f64,
    /// Viscous damping (N·s/m).
    pub damping: f64,
}

impl Cylinder {
    fn geometry<const N: usize>(&self, k: &Kinematics<N>) -> (f64, f64, Vector3<f64>) {
        line_between(&k.markers[self.marker_a], &k.markers[self.marker_b])
    }
}

/// ΔL = L − L₀ changing sign: from tension to compression and back.
const CYLINDER_INDICATORS: [IndicatorMeaning; 1] = [IndicatorMeaning {
    falling: "compression",
    rising: "tension",
}];

impl<const N: usize> ForceElement<N> for Cylinder {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn markers(&self) -> Vec<usize> {
        vec![self.marker_a, self.marker_b]
    }

    fn indicator_meanings(&self) -> &'static [IndicatorMeaning] {
        &CYLINDER_INDICATORS
    }

    /// The indicator ΔL = L − L₀ (> 0: tension branch).
    fn indicators(&self, k: &Kinematics<N>, out: &mut [f64]) {
        out[0] = self.geometry(k).0 - self.free_length;
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, mode: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let (l, ld, u) = self.geometry(k);
        let stiffness = if mode[0] {
            self.tension_stiffness
        } else {
            self.compression_stiffness
        };
        let f = -stiffness * (l - self.free_length) - self.damping * ld;
        apply_axial(k, self.marker_a, self.marker_b, &u, f, q_force)
    }

    fn jacobian(&self, k: &Kinematics<N>, mode: &[bool], out: &mut ForceJacobian<N>) {
        let (l, ld, _) = self.geometry(k);
        let stiffness = if mode[0] {
            self.tension_stiffness
        } else {
            self.compression_stiffness
        };
        let f = -stiffness * (l - self.free_length) - self.damping * ld;
        let (a, b) = (self.marker_a, self.marker_b);
        out.axial_force(k, a, b, f, -stiffness, -self.damping);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::MarkerKinematics;
    use nalgebra::SMatrix;

    fn reference() -> HydraulicCylinder {
        HydraulicCylinder {
            beta: 1.4e9,
            bore: 0.080,
            rod: 0.050,
            stroke: 0.150,
            x0: 0.075,
            v_hose: 2.0e-4,
        }
    }

    #[test]
    fn reference_stiffnesses_to_five_figures() {
        // SPEC §3.2: K_c = 6.1305e7 N/m, K_t = 3.0566e7 N/m,
        // K_txx = 1.4699e7 N·m/rad.
        let c = reference();
        let five = |v: f64, want: f64| (v / want - 1.0).abs() < 5e-5;
        assert!(
            five(c.compression_stiffness(), 6.1305e7),
            "{}",
            c.compression_stiffness()
        );
        assert!(
            five(c.tension_stiffness(), 3.0566e7),
            "{}",
            c.tension_stiffness()
        );
        let pair = CylinderPair::from_cylinders("M_f", 3, &c, 0.4, 0.4, 2.0e4);
        assert!(five(pair.stiffness, 1.4699e7), "{}", pair.stiffness);
        // By hand: A_p = π·0.08²/4, V_p = A_p·0.075 + 2e-4.
        let ap = PI * 0.0064 / 4.0;
        assert!((c.compression_stiffness() - 1.4e9 * ap * ap / (ap * 0.075 + 2e-4)).abs() < 1e-6);
        assert!(c.check().is_ok());
        assert!(HydraulicCylinder { rod: 0.09, ..c }
            .check()
            .unwrap_err()
            .contains("rod"));
        assert!(HydraulicCylinder { x0: 0.2, ..c }
            .check()
            .unwrap_err()
            .contains("stroke"));
    }

    #[test]
    fn pair_moment_on_its_coordinate() {
        let pair = CylinderPair {
            channel: "M".into(),
            coordinate: 1,
            stiffness: 1e7,
            damping: 2e4,
        };
        let q = SVector::<f64, 2>::new(0.3, 0.01);
        let qd = SVector::<f64, 2>::new(0.0, -0.5);
        let k = Kinematics {
            t: 0.0,
            q: &q,
            qd: &qd,
            markers: &[],
            road: &[],
        };
        let mut qf = SVector::zeros();
        let e = pair.apply(&k, &[], &mut qf);
        assert!((e.value - (-1e7 * 0.01 + 2e4 * 0.5)).abs() < 1e-9);
        assert_eq!(qf[0], 0.0);
        assert_eq!(qf[1], e.value);
    }

    fn marker(x: f64, vx: f64, coordinate: usize) -> MarkerKinematics<2> {
        let mut jac = SMatrix::<f64, 3, 2>::zeros();
        jac[(0, coordinate)] = 1.0;
        MarkerKinematics {
            position: Vector3::new(x, 0.0, 0.0),
            velocity: Vector3::new(vx, 0.0, 0.0),
            jacobian: jac,
        }
    }

    #[test]
    fn single_cylinder_switches_stiffness_with_the_sign_of_its_length_change() {
        let c = Cylinder {
            channel: "F".into(),
            marker_a: 0,
            marker_b: 1,
            free_length: 1.0,
            compression_stiffness: 6e7,
            tension_stiffness: 3e7,
            damping: 1e3,
        };
        let (q, qd) = (SVector::<f64, 2>::zeros(), SVector::zeros());
        let eval = |xa: f64, va: f64| {
            let markers = [marker(xa, va, 0), marker(0.0, 0.0, 1)];
            let k = Kinematics {
                t: 0.0,
                q: &q,
                qd: &qd,
                markers: &markers,
                road: &[],
            };
            let mut ind = [0.0];
            c.indicators(&k, &mut ind);
            let mut qf = SVector::zeros();
            (c.apply(&k, &[ind[0] > 0.0], &mut qf), qf, ind[0])
        };
        // Compressed by 1 mm: pushes apart with K_c.
        let (e, qf, ind) = eval(0.999, 0.0);
        assert!((ind + 0.001).abs() < 1e-12);
        assert!((e.value - 6e4).abs() < 1e-6);
        assert!((qf[0] - 6e4).abs() < 1e-6 && (qf[1] + 6e4).abs() < 1e-6);
        // Extended by 1 mm: pulls together with K_t.
        assert!((eval(1.001, 0.0).0.value + 3e4).abs() < 1e-6);
        // At the switching point: no load from either branch; damping only.
        let (e, _, ind) = eval(1.0, 0.1);
        assert_eq!(ind, 0.0);
        assert!((e.value + 100.0).abs() < 1e-9);
    }
}

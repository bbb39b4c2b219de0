//! Free play, then contact stops, on a joint angle (SPEC §3.3).

use nalgebra::SVector;

use super::law::{
    apply_joint_moment, Evaluation, ForceElement, ForceJacobian, IndicatorMeaning, Kinematics,
};

/// A joint that turns freely within ±A_S, then meets stops:
/// pen = |Δ| − A_S; M_c = −sign(Δ)·max(0, k_c·pen + c_c·sign(Δ)·Δ̇) if
/// pen > 0, else 0; M = M_c − c_p·Δ̇ with the pivot's own damping c_p.
#[derive(Clone, Debug, PartialEq)]
pub struct FreePlayStops {
    /// Output channel, e.g. `M_r` (N·m, on the child about the joint axis).
    pub channel: String,
    /// The joint-angle coordinate Δ.
    pub coordinate: usize,
    /// Free play A_S (rad) each way.
    pub clearance: f64,
    /// Stop stiffness k_c (N·m/rad).
    pub stiffness: f64,
    /// Stop damping c_c (N·m·s/rad).
    pub damping: f64,
    /// Pivot damping c_p (N·m·s/rad).
    pub pivot_damping: f64,
}

impl FreePlayStops {
    /// SPEC §3.3 as written.
    pub fn moment_law(&self, delta: f64, rate: f64) -> f64 {
        let pen = delta.abs() - self.clearance;
        let s = delta.signum();
        let mc = if pen > 0.0 {
            -s * (self.stiffness * pen + self.damping * s * rate).max(0.0)
        } else {
            0.0
        };
        mc - self.pivot_damping * rate
    }
}

/// On the positive stop, on the negative stop, the stop's clamp.
const STOP_INDICATORS: [IndicatorMeaning; 3] = [
    IndicatorMeaning {
        falling: "leaves positive stop",
        rising: "hits positive stop",
    },
    IndicatorMeaning {
        falling: "leaves negative stop",
        rising: "hits negative stop",
    },
    IndicatorMeaning {
        falling: "stop clamp on",
        rising: "stop clamp off",
    },
];

/// Below this fraction of the free play from the centre, the clamp
/// indicator is held negative: it only means something near a stop.
const CLAMP_REGION: f64 = 0.5;

impl<const N: usize> ForceElement<N> for FreePlayStops {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn coordinate(&self) -> Option<usize> {
        Some(self.coordinate)
    }

    fn indicator_meanings(&self) -> &'static [IndicatorMeaning] {
        &STOP_INDICATORS
    }

    /// Indicators: Δ − A_S (on the positive stop), −Δ − A_S (on the
    /// negative stop), k_c·pen + c_c·sign(Δ)·Δ̇ (stop pushing, not
    /// pulling; only meaningful near a stop).
    fn indicators(&self, k: &Kinematics<N>, out: &mut [f64]) {
        let d = k.q[self.coordinate];
        let r = k.qd[self.coordinate];
        out[0] = d - self.clearance;
        out[1] = -d - self.clearance;
        out[2] = if d.abs() > CLAMP_REGION * self.clearance {
            self.stiffness * (d.abs() - self.clearance) + self.damping * d.signum() * r
        } else {
            -self.stiffness * self.clearance
        };
    }

    /// The clamp only matters while a stop is in contact.
    fn switch_matters(&self, k: usize, mode: &[bool]) -> bool {
        k != 2 || mode[0] || mode[1]
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, mode: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let i = self.coordinate;
        let (d, r) = (k.q[i], k.qd[i]);
        let contact = if mode[0] {
            Some(1.0)
        } else if mode[1] {
            Some(-1.0)
        } else {
            None
        };
        let mc = match contact {
            Some(s) if mode[2] => {
                let pen = s * d - self.clearance;
                -s * (self.stiffness * pen + self.damping * s * r)
            }
            _ => 0.0,
        };
        apply_joint_moment(i, mc - self.pivot_damping * r, q_force)
    }

    /// In contact with a stop (either side, `mode[2]` pressing):
    /// ∂M/∂α = −k_c, ∂M/∂α̇ = −c_c − c_p; in the free play only −c_p.
    fn jacobian(&self, _: &Kinematics<N>, mode: &[bool], out: &mut ForceJacobian<N>) {
        let touching = (mode[0] || mode[1]) && mode[2];
        let (dq, dqd) = if touching {
            (-self.stiffness, -self.damping)
        } else {
            (0.0, 0.0)
        };
        out.joint_moment(self.coordinate, dq, dqd - self.pivot_damping);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn stops() -> FreePlayStops {
        FreePlayStops {
            channel: "M_r".into(),
            coordinate: 0,
            clearance: 0.05236,
            stiffness: 5.0e6,
            damping: 1.0e4,
            pivot_damping: 1.0e3,
        }
    }

    fn moment(d: f64, r: f64) -> f64 {
        let s = stops();
        let q = SVector::<f64, 1>::new(d);
        let qd = SVector::<f64, 1>::new(r);
        let k = Kinematics {
            t: 0.0,
            q: &q,
            qd: &qd,
            markers: &[],
            road: &[],
        };
        let mut ind = [0.0; 3];
        s.indicators(&k, &mut ind);
        let mode = [ind[0] > 0.0, ind[1] > 0.0, ind[2] > 0.0];
        let mut qf = SVector::zeros();
        let e = s.apply(&k, &mode, &mut qf);
        assert_eq!(qf[0], e.value);
        e.value
    }

    #[test]
    fn moment_at_hand_picked_points() {
        let a = 0.05236;
        // Inside the free play: only pivot damping.
        assert_eq!(moment(0.0, 0.0), 0.0);
        assert!((moment(0.03, 0.2) + 200.0).abs() < 1e-9);
        // Exactly at the stop: pen = 0, no stop moment.
        assert!((moment(a, 0.0)).abs() < 1e-9);
        // 0.01 rad into the positive stop, still: −k·pen.
        assert!((moment(a + 0.01, 0.0) + 5.0e4).abs() < 1e-6);
        // Into the negative stop, moving further in: +k·pen + c·|Δ̇|.
        assert!((moment(-a - 0.01, -0.5) - (5.0e4 + 1.0e4 * 0.5) - 1.0e3 * 0.5).abs() < 1e-6);
        // Leaving the positive stop fast: the stop does not pull (clamp).
        assert!((moment(a + 0.001, -2.0) - 2.0e3).abs() < 1e-9);
        // The SPEC law everywhere.
        let s = stops();
        for (d, r) in [
            (0.0, 0.1),
            (0.06, 0.0),
            (0.06, -0.3),
            (-0.07, 0.2),
            (-0.0524, -1.0),
            (0.1, 3.0),
        ] {
            assert!(
                (moment(d, r) - s.moment_law(d, r)).abs() < 1e-6,
                "Δ = {d}, Δ̇ = {r}"
            );
        }
    }
}

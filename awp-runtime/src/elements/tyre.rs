//! Tyre: a vertical spring–damper between a wheel centre and the road,
//! with lift-off and no adhesion (SPEC §3.1).

use nalgebra::{Matrix3, SVector, Vector3};

use super::law::{
    add_marker_vertical_force, BodyLoad, Evaluation, ForceElement, ForceJacobian, IndicatorMeaning,
    Kinematics, MarkerDependence,
};

/// The radial law of a tyre: stiffness, damping and unloaded radius.
/// The most a tyre's frozen branch pulls (N) at a switch located to the
/// event tolerance: the force's rate (up to 1e7 N/s) times the tolerance
/// (1e-12 s), with margin; within it the channel reads 0.
const LOCATED_SWITCH_PULL: f64 = 1e-3;

#[derive(Copy, Clone, Debug, PartialEq)]
pub struct TyreLaw {
    /// Radial stiffness k_t (N/m).
    pub k: f64,
    /// Radial damping c_t (N·s/m).
    pub c: f64,
    /// Unloaded radius R_0 (m).
    pub r0: f64,
}

impl TyreLaw {
    /// The spring–damper force k·δ + c·δ̇ (N) without lift-off or clamp.
    #[inline]
    pub fn spring_damper(&self, delta: f64, delta_dot: f64) -> f64 {
        self.k * delta + self.c * delta_dot
    }

    /// SPEC §3.1 as written: F = max(0, k·δ + c·δ̇) if δ > 0, else 0.
    pub fn force_law(&self, delta: f64, delta_dot: f64) -> f64 {
        if delta > 0.0 {
            self.spring_damper(delta, delta_dot).max(0.0)
        } else {
            0.0
        }
    }
}

/// A tyre under a wheel-centre marker. A machine declares its wheels
/// ([`crate::Wheel`]); the system makes one tyre of each.
#[derive(Clone, Debug, PartialEq)]
pub struct Tyre {
    /// Output channel, e.g. `F_fl` (N, up positive).
    pub channel: String,
    /// The wheel-centre marker.
    pub marker: usize,
    /// Index of the wheel's road input.
    pub wheel: usize,
    pub law: TyreLaw,
}

/// Contact (δ > 0) and the clamp (k·δ + c·δ̇ > 0: not pulling).
const TYRE_INDICATORS: [IndicatorMeaning; 2] = [
    IndicatorMeaning {
        falling: "lift-off",
        rising: "touch-down",
    },
    IndicatorMeaning {
        falling: "force clamp on",
        rising: "force clamp off",
    },
];

impl Tyre {
    /// The contact indicator δ: > 0 while the tyre touches the road.
    pub const CONTACT: usize = 0;
    /// The clamp indicator k·δ + c·δ̇: > 0 while the tyre pushes.
    pub const CLAMP: usize = 1;

    /// Deflection δ = h + R_0 − y_w (m) and its rate δ̇ = ḣ − ẏ_w (m/s).
    pub fn deflection<const N: usize>(&self, k: &Kinematics<N>) -> (f64, f64) {
        deflection(&self.law, self.marker, self.wheel, k)
    }
}

/// The deflection δ = h + R_0 − y_w (m) and its rate δ̇ = ḣ − ẏ_w (m/s)
/// of a tyre of `law` under the wheel-centre `marker` on road input
/// `wheel`.
pub fn deflection<const N: usize>(
    law: &TyreLaw,
    marker: usize,
    wheel: usize,
    k: &Kinematics<N>,
) -> (f64, f64) {
    let m = &k.markers[marker];
    let (h, hd) = k.road[wheel];
    (h + law.r0 - m.position[1], hd - m.velocity[1])
}

impl<const N: usize> ForceElement<N> for Tyre {
    fn channel(&self) -> &str {
        &self.channel
    }

    fn markers(&self) -> Vec<usize> {
        vec![self.marker]
    }

    fn indicator_meanings(&self) -> &'static [IndicatorMeaning] {
        &TYRE_INDICATORS
    }

    /// Indicators: δ (contact) and k·δ + c·δ̇ (not pulling).
    fn indicators(&self, k: &Kinematics<N>, out: &mut [f64]) {
        let (d, dd) = self.deflection(k);
        out[Tyre::CONTACT] = d;
        out[Tyre::CLAMP] = self.law.spring_damper(d, dd);
    }

    /// The clamp only matters while the tyre touches the road.
    fn switch_matters(&self, k: usize, mode: &[bool]) -> bool {
        k != Tyre::CLAMP || mode[Tyre::CONTACT]
    }

    #[inline]
    fn apply(&self, k: &Kinematics<N>, mode: &[bool], q_force: &mut SVector<f64, N>) -> Evaluation {
        let (d, dd) = self.deflection(k);
        let f = if mode[Tyre::CONTACT] && mode[Tyre::CLAMP] {
            self.law.spring_damper(d, dd)
        } else {
            0.0
        };
        let force = Vector3::new(0.0, f, 0.0);
        if f != 0.0 {
            add_marker_vertical_force(&k.markers[self.marker], f, q_force);
        }
        // The frozen branch extends the law linearly past its switch (what
        // lets the integrator locate it); the channel reports the law
        // itself, max(0, ·), within the ≈1e-5 N a located switch leaves
        // past zero. A larger pull is left to show: it would be an error.
        let value = if f > -LOCATED_SWITCH_PULL {
            f.max(0.0)
        } else {
            f
        };
        Evaluation {
            value,
            loads: [
                Some(BodyLoad::Force {
                    marker: self.marker,
                    force,
                }),
                None,
            ],
        }
    }

    /// Pressing: F = k·δ + c·δ̇ upwards with δ = h + R_0 − y_w, so
    /// ∂F/∂y_w = −k, ∂F/∂ẏ_w = −c; otherwise F ≡ 0.
    fn jacobian(&self, k: &Kinematics<N>, mode: &[bool], out: &mut ForceJacobian<N>) {
        if !(mode[Tyre::CONTACT] && mode[Tyre::CLAMP]) {
            return;
        }
        let (d, dd) = self.deflection(k);
        let force = Vector3::new(0.0, self.law.spring_damper(d, dd), 0.0);
        let vertical = |g: f64| Matrix3::from_fn(|r, c| if r == 1 && c == 1 { g } else { 0.0 });
        let dependence = MarkerDependence {
            marker: self.marker,
            position: vertical(-self.law.k),
            velocity: vertical(-self.law.c),
        };
        out.marker_force(k, self.marker, &force, &[dependence]);
    }
}

#[cfg(test)]
mod tests {
    use super::super::law::test_support::vertical_marker;
    use super::*;

    fn tyre() -> Tyre {
        Tyre {
            channel: "F".into(),
            marker: 0,
            wheel: 0,
            law: TyreLaw {
                k: 6.0e5,
                c: 3.0e3,
                r0: 0.5,
            },
        }
    }

    /// Evaluates with the branches the indicators select.
    fn force(y: f64, yd: f64, h: f64, hd: f64) -> (f64, SVector<f64, 2>) {
        let t = tyre();
        let markers = [vertical_marker(y, yd)];
        let road = [(h, hd)];
        let (q, qd) = (SVector::zeros(), SVector::zeros());
        let k = Kinematics {
            t: 0.0,
            q: &q,
            qd: &qd,
            markers: &markers,
            road: &road,
        };
        let mut ind = [0.0; 2];
        t.indicators(&k, &mut ind);
        let mode = [ind[0] > 0.0, ind[1] > 0.0];
        let mut qf = SVector::zeros();
        let e = t.apply(&k, &mode, &mut qf);
        (e.value, qf)
    }

    #[test]
    fn force_at_hand_picked_points() {
        // Compressed 1 cm, still: F = k·δ = 6000 N, on the wheel's height.
        let (f, qf) = force(0.49, 0.0, 0.0, 0.0);
        assert!((f - 6000.0).abs() < 1e-9);
        assert!((qf[0] - 6000.0).abs() < 1e-9 && qf[1] == 0.0);
        // With the wheel moving down at 0.1 m/s: δ̇ = +0.1, F = 6000 + 300.
        assert!((force(0.49, -0.1, 0.0, 0.0).0 - 6300.0).abs() < 1e-9);
        // Road rising under it: δ = h + R0 − y, δ̇ = ḣ − ẏ.
        assert!((force(0.52, 0.0, 0.03, 0.2).0 - (0.01 * 6.0e5 + 0.2 * 3.0e3)).abs() < 1e-9);
        // Exactly touching: δ = 0 → no force even with a closing rate.
        assert_eq!(force(0.5, -1.0, 0.0, 0.0).0, 0.0);
        // Lifted off.
        assert_eq!(force(0.6, 0.0, 0.0, 0.0).0, 0.0);
        // Unloading fast: k·δ + c·δ̇ < 0 → clamped to 0 (no adhesion).
        assert_eq!(force(0.499, 1.0, 0.0, 0.0).0, 0.0);
        // At the clamp's switching point exactly: k·δ + c·δ̇ = 0.
        // (Numbers exact in binary: δ = 2⁻¹⁰, δ̇ = −200·δ.)
        let d = 0.0009765625;
        assert_eq!(force(0.5 - d, 200.0 * d, 0.0, 0.0).0, 0.0);
        assert!(force(0.5 - d, 200.0 * d - 1e-9, 0.0, 0.0).0 > 0.0);
        // Matches the law as the SPEC writes it everywhere.
        let t = tyre();
        for (d, dd) in [
            (0.01, 0.0),
            (0.0, 1.0),
            (-0.01, 5.0),
            (0.001, -1.0),
            (0.02, -0.5),
        ] {
            let (f, _) = force(0.5 - d, -dd, 0.0, 0.0);
            assert!(
                (f - t.law.force_law(d, dd)).abs() < 1e-9,
                "δ = {d}, δ̇ = {dd}"
            );
        }
    }

    #[test]
    fn frozen_branches_extend_the_law_smoothly() {
        // In contact (frozen), a slightly negative deflection gives the
        // linear law's value: what lets the integrator locate the switch.
        let t = tyre();
        let markers = [vertical_marker(0.5001, 0.0)];
        let road = [(0.0, 0.0)];
        let (q, qd) = (SVector::<f64, 2>::zeros(), SVector::zeros());
        let k = Kinematics {
            t: 0.0,
            q: &q,
            qd: &qd,
            markers: &markers,
            road: &road,
        };
        let mut qf = SVector::zeros();
        let e = t.apply(&k, &[true, true], &mut qf);
        let generalised = markers[0].jacobian.transpose() * Vector3::new(0.0, -60.0, 0.0);
        assert!((qf - generalised).norm() < 1e-6, "{qf}");
        // A pull that large is no located switch's leftover: it shows.
        assert!((e.value + 60.0).abs() < 1e-6);
        // The ≈1e-5 N a located switch leaves reads as the law's 0.
        let markers = [vertical_marker(0.5 + 1e-11, 0.0)];
        let k = Kinematics {
            markers: &markers,
            ..k
        };
        let e = t.apply(&k, &[true, true], &mut SVector::zeros());
        assert_eq!(e.value, 0.0);
    }
}

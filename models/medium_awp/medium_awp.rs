//! The reference machine `medium_awp`, exactly as SPEC §1–2 defines it.
//!
//! Ground frame: origin on the road below the suspended mass' CoG in the
//! design pose, x forward, y up, z right. SI units throughout.

awp_derive::model! {
    /// Medium rough-terrain boom lift, reference model: suspended mass on a
    /// front axle locked by hydraulic cylinders and a rear axle oscillating
    /// within free play, 5 DOF.
    pub struct MediumAwp;

    coordinates {
        y,        // vertical displacement of the suspended mass' CoG, up positive (m)
        phi,      // roll of the suspended mass about x (rad)
        theta,    // pitch of the suspended mass about z, nose up (rad)
        alpha_f,  // front axle rotation relative to the suspended mass (rad)
        alpha_r,  // rear axle rotation relative to the suspended mass (rad)
    }

    parameters {
        g > 0,
        sm: { mass > 0, inertia: Inertia, H_cg > 0 },
        fa: { mass > 0, inertia: Inertia, pivot: Vec3, cog: Vec3 },
        ra: { mass > 0, inertia: Inertia, pivot: Vec3, cog: Vec3 },
        wheels: { e_w, track > 0 },
        tyre: { R_0 > 0, k_t >= 0, c_t >= 0 },
        front_cylinders: {
            beta > 0, D > 0, d >= 0, S > 0, x_0 >= 0, V_hose >= 0,
            b_AB >= 0, b_CD >= 0, C_txx >= 0,
        },
        rear_stops: { A_S >= 0, k_c >= 0, c_c >= 0, c_p >= 0 },
    }

    gravity [0, -g, 0];

    // Suspended mass: R_sm = Rz(theta)·Rx(phi), r_sm = (0, H_cg + y, 0).
    body sm {
        mass: sm.mass,
        inertia: sm.inertia,
        place: ground.translate([0, sm.H_cg + y, 0]).rotate_z(theta).rotate_x(phi),
    }

    // Front axle on the front pivot pin: R_fa = R_sm·Rx(alpha_f).
    body fa {
        mass: fa.mass,
        inertia: fa.inertia,
        cog: fa.cog,
        place: revolute pin_f(sm, at: fa.pivot, axis: x, angle: alpha_f),
    }

    // Rear axle on the rear pivot pin: R_ra = R_sm·Rx(alpha_r).
    body ra {
        mass: ra.mass,
        inertia: ra.inertia,
        cog: ra.cog,
        place: revolute pin_r(sm, at: ra.pivot, axis: x, angle: alpha_r),
    }

    // Wheel centres: left = −z, right = +z.
    marker w_fl on fa at [0, -wheels.e_w, -wheels.track / 2];
    marker w_fr on fa at [0, -wheels.e_w, wheels.track / 2];
    marker w_rl on ra at [0, -wheels.e_w, -wheels.track / 2];
    marker w_rr on ra at [0, -wheels.e_w, wheels.track / 2];
}

use std::sync::Arc;

use awp_runtime::elements::{CylinderPair, Element, FreePlayStops, TyreLaw};
use awp_runtime::{InvalidParameters, Machine, Wheel};

/// The force elements of SPEC §3: four tyres (§3.1), the front lock
/// cylinders as a torsional spring on `alpha_f` (§3.2), free play and
/// stops on `alpha_r` (§3.3). Output channels as SPEC §6 names them.
impl Machine<5> for MediumAwp {
    /// Each axle meets the road at its wheel centres' x in the design pose,
    /// the x of the pivot it hangs on (SPEC §4).
    fn wheels(p: &MediumAwpParams) -> Result<Vec<Wheel>, InvalidParameters> {
        let tyre = TyreLaw::from_group(&p.tyre, "tyre")?;
        let axles = [("f", [Self::W_FL, Self::W_FR]), ("r", [Self::W_RL, Self::W_RR])];
        Ok(Wheel::axles::<Self, 5>(p, &axles, tyre))
    }

    fn elements(p: &MediumAwpParams) -> Result<Vec<Element<5>>, InvalidParameters> {
        let front = &p.front_cylinders;
        Ok(vec![
            Arc::new(CylinderPair::from_group("M_f", Self::ALPHA_F, front, "front_cylinders")?),
            Arc::new(FreePlayStops::from_group("M_r", Self::ALPHA_R, &p.rear_stops, "rear_stops")?),
        ])
    }
}

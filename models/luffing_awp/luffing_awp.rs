//! `luffing_awp`: the reference machine with a boom on a luffing pin on the
//! suspended mass (0.8 m behind its CoG), held by a torsional spring (the README's
//! tutorial variant). Ground frame as SPEC: x forward, y up, z right.

awp_derive::model! {
    /// The reference machine with its boom: 6 DOF.
    pub struct LuffingAwp;

    coordinates {
        y,        // vertical displacement of the suspended mass' CoG, up positive (m)
        phi,      // roll of the suspended mass about x (rad)
        theta,    // pitch of the suspended mass about z, nose up (rad)
        alpha_f,  // front axle rotation relative to the suspended mass (rad)
        alpha_r,  // rear axle rotation relative to the suspended mass (rad)
        beta,     // boom luffing relative to the suspended mass, tip up (rad)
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
        boom: { mass > 0, inertia: Inertia, pivot: Vec3, cog: Vec3 },
        boom_spring: { k > 0, c >= 0, beta_0 },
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

    // The boom on its luffing pin: R_boom = R_sm·Rz(beta).
    body boom {
        mass: boom.mass,
        inertia: boom.inertia,
        cog: boom.cog,
        place: revolute pin_b(sm, at: boom.pivot, axis: z, angle: beta),
    }

    // Wheel centres: left = −z, right = +z.
    marker w_fl on fa at [0, -wheels.e_w, -wheels.track / 2];
    marker w_fr on fa at [0, -wheels.e_w, wheels.track / 2];
    marker w_rl on ra at [0, -wheels.e_w, -wheels.track / 2];
    marker w_rr on ra at [0, -wheels.e_w, wheels.track / 2];
}

use std::sync::Arc;

use awp_runtime::elements::{CylinderPair, Element, FreePlayStops, TorsionalSpring, TyreLaw};
use awp_runtime::{InvalidParameters, Machine, Wheel};

/// The reference machine's elements, and the boom's torsional spring
/// `M_b` on `beta`.
impl Machine<6> for LuffingAwp {
    /// Each axle meets the road at its wheel centres' x in the design pose,
    /// the x of the pivot it hangs on (SPEC §4).
    fn wheels(p: &LuffingAwpParams) -> Result<Vec<Wheel>, InvalidParameters> {
        let tyre = TyreLaw::from_group(&p.tyre, "tyre")?;
        let axles = [("f", [Self::W_FL, Self::W_FR]), ("r", [Self::W_RL, Self::W_RR])];
        Ok(Wheel::axles::<Self, 6>(p, &axles, tyre))
    }

    fn elements(p: &LuffingAwpParams) -> Result<Vec<Element<6>>, InvalidParameters> {
        let front = &p.front_cylinders;
        Ok(vec![
            Arc::new(CylinderPair::from_group("M_f", Self::ALPHA_F, front, "front_cylinders")?),
            Arc::new(FreePlayStops::from_group("M_r", Self::ALPHA_R, &p.rear_stops, "rear_stops")?),
            Arc::new(TorsionalSpring {
                channel: "M_b".into(),
                coordinate: Self::BETA,
                free_angle: p.boom_spring.beta_0,
                stiffness: p.boom_spring.k,
                damping: p.boom_spring.c,
            }),
        ])
    }
}

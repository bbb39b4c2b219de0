//! `medium_awp_cylinders`: the reference machine with its two front lock
//! cylinders modelled one by one, each between an eye on the chassis and
//! an eye on the front axle, stiffer in compression (K_c) than in tension
//! (K_t) — the non-linearity the reference study linearised into one
//! torsional spring. Everything else is SPEC §1–3.

use std::sync::Arc;

use awp_runtime::elements::{Cylinder, Element, FreePlayStops, HydraulicCylinder, TyreLaw};
use awp_runtime::{InvalidParameters, Machine, Wheel};

awp_derive::model! {
    /// Medium boom lift with the front oscillation-lock cylinders as two
    /// individual tension/compression cylinders, 5 DOF.
    pub struct MediumAwpCylinders;

    coordinates { y, phi, theta, alpha_f, alpha_r }

    parameters {
        g > 0,
        sm: { mass > 0, inertia: Inertia, H_cg > 0 },
        fa: { mass > 0, inertia: Inertia, pivot: Vec3, cog: Vec3 },
        ra: { mass > 0, inertia: Inertia, pivot: Vec3, cog: Vec3 },
        wheels: { e_w, track > 0 },
        tyre: { R_0 > 0, k_t >= 0, c_t >= 0 },
        front_cylinders: {
            beta > 0, D > 0, d >= 0, S > 0, x_0 >= 0, V_hose >= 0,
            b_AB > 0, b_CD > 0, C_txx >= 0,
            // Distance between a cylinder's eyes in the design pose (m);
            // the chassis eye sits this far above the axle eye.
            eye_height > 0,
        },
        rear_stops: { A_S >= 0, k_c >= 0, c_c >= 0, c_p >= 0 },
    }

    gravity [0, -g, 0];

    body sm {
        mass: sm.mass,
        inertia: sm.inertia,
        place: ground.translate([0, sm.H_cg + y, 0]).rotate_z(theta).rotate_x(phi),
    }
    body fa {
        mass: fa.mass,
        inertia: fa.inertia,
        cog: fa.cog,
        place: revolute pin_f(sm, at: fa.pivot, axis: x, angle: alpha_f),
    }
    body ra {
        mass: ra.mass,
        inertia: ra.inertia,
        cog: ra.cog,
        place: revolute pin_r(sm, at: ra.pivot, axis: x, angle: alpha_r),
    }

    marker w_fl on fa at [0, -wheels.e_w, -wheels.track / 2];
    marker w_fr on fa at [0, -wheels.e_w, wheels.track / 2];
    marker w_rl on ra at [0, -wheels.e_w, -wheels.track / 2];
    marker w_rr on ra at [0, -wheels.e_w, wheels.track / 2];

    // Cylinder AB on the left (−z), CD on the right (+z), at their lever
    // arms from the pivot; eyes on the axle at the pivot's height.
    marker ab_axle on fa at [0, 0, -front_cylinders.b_AB];
    marker cd_axle on fa at [0, 0, front_cylinders.b_CD];
    marker ab_chassis on sm at fa.pivot + [0, front_cylinders.eye_height, -front_cylinders.b_AB];
    marker cd_chassis on sm at fa.pivot + [0, front_cylinders.eye_height, front_cylinders.b_CD];
}

impl Machine<5> for MediumAwpCylinders {
    /// Each axle meets the road at its wheel centres' x in the design pose,
    /// the x of the pivot it hangs on (SPEC §4).
    fn wheels(p: &MediumAwpCylindersParams) -> Result<Vec<Wheel>, InvalidParameters> {
        let tyre = TyreLaw::from_group(&p.tyre, "tyre")?;
        let axles = [("f", [Self::W_FL, Self::W_FR]), ("r", [Self::W_RL, Self::W_RR])];
        Ok(Wheel::axles::<Self, 5>(p, &axles, tyre))
    }

    fn elements(p: &MediumAwpCylindersParams) -> Result<Vec<Element<5>>, InvalidParameters> {
        let c = &p.front_cylinders;
        let cylinder = HydraulicCylinder::from_group(c, "front_cylinders")?;
        // The pair's torsional damping C_txx shared so that the two
        // cylinders together give the same: c·(b_AB² + b_CD²) = C_txx.
        let damping = c.C_txx / (c.b_AB * c.b_AB + c.b_CD * c.b_CD);
        let cyl = |channel: &str, chassis: usize, axle: usize| -> Element<5> {
            Arc::new(Cylinder {
                channel: channel.into(),
                marker_a: chassis,
                marker_b: axle,
                free_length: c.eye_height,
                compression_stiffness: cylinder.compression_stiffness(),
                tension_stiffness: cylinder.tension_stiffness(),
                damping,
            })
        };
        Ok(vec![
            cyl("F_cyl_AB", Self::AB_CHASSIS, Self::AB_AXLE),
            cyl("F_cyl_CD", Self::CD_CHASSIS, Self::CD_AXLE),
            Arc::new(FreePlayStops::from_group("M_r", Self::ALPHA_R, &p.rear_stops, "rear_stops")?),
        ])
    }
}

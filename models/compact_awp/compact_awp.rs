//! `compact_awp`: a compact boom lift of a different topology — the front
//! axle oscillates freely within its free play and then meets stops, the
//! rear axle is rigid with the chassis. 4 DOF.

use std::sync::Arc;

use awp_runtime::elements::{Element, FreePlayStops, TyreLaw};
use awp_runtime::{InvalidParameters, Machine, Wheel};

awp_derive::model! {
    /// Compact rough-terrain boom lift: oscillating front axle on free-play
    /// stops, rigid rear axle, 4 DOF.
    pub struct CompactAwp;

    coordinates {
        y,        // vertical displacement of the chassis CoG (m)
        phi,      // roll of the chassis (rad)
        theta,    // pitch of the chassis, nose up (rad)
        alpha_f,  // front axle rotation relative to the chassis (rad)
    }

    parameters {
        g > 0,
        chassis: { mass > 0, inertia: Inertia, H_cg > 0, rear_axle_x, rear_axle_y },
        fa: { mass > 0, inertia: Inertia, pivot: Vec3, cog: Vec3 },
        wheels: { e_w, track > 0 },
        tyre: { R_0 > 0, k_t >= 0, c_t >= 0 },
        front_stops: { A_S >= 0, k_c >= 0, c_c >= 0, c_p >= 0 },
    }

    gravity [0, -g, 0];

    // Chassis with the rigid rear axle: R = Rz(theta)·Rx(phi).
    body chassis {
        mass: chassis.mass,
        inertia: chassis.inertia,
        place: ground.translate([0, chassis.H_cg + y, 0]).rotate_z(theta).rotate_x(phi),
    }
    body fa {
        mass: fa.mass,
        inertia: fa.inertia,
        cog: fa.cog,
        place: revolute pin_f(chassis, at: fa.pivot, axis: x, angle: alpha_f),
    }

    marker w_fl on fa at [0, -wheels.e_w, -wheels.track / 2];
    marker w_fr on fa at [0, -wheels.e_w, wheels.track / 2];
    marker w_rl on chassis at [chassis.rear_axle_x, chassis.rear_axle_y, -wheels.track / 2];
    marker w_rr on chassis at [chassis.rear_axle_x, chassis.rear_axle_y, wheels.track / 2];
}

impl Machine<4> for CompactAwp {
    /// Each axle meets the road at its wheel centres' x in the design pose.
    fn wheels(p: &CompactAwpParams) -> Result<Vec<Wheel>, InvalidParameters> {
        let tyre = TyreLaw::from_group(&p.tyre, "tyre")?;
        let axles = [("f", [Self::W_FL, Self::W_FR]), ("r", [Self::W_RL, Self::W_RR])];
        Ok(Wheel::axles::<Self, 4>(p, &axles, tyre))
    }

    fn elements(p: &CompactAwpParams) -> Result<Vec<Element<4>>, InvalidParameters> {
        let stops = FreePlayStops::from_group("M_f", Self::ALPHA_F, &p.front_stops, "front_stops")?;
        Ok(vec![Arc::new(stops)])
    }
}

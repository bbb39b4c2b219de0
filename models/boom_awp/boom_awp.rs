//! `boom_awp`: the reference machine's axles, tyres, lock cylinders and rear
//! stops under a superstructure made of its parts — drive chassis,
//! turntable, telescopic boom (base and fly sections), platform and
//! payload — placed by the pose parameters. The parts are folded into one
//! suspended body at derivation time, so a pose or a payload is a
//! parameter file, not a new model.
//!
//! Ground frame as SPEC: x forward, y up, z right; origin on the road below
//! the chassis reference point O in the design pose. Angles in rad.

awp_derive::model! {
    /// Medium boom lift of parts: the superstructure's mass properties
    /// follow the pose (slew, luff, extension) and the payload, 5 DOF.
    pub struct BoomAwp;

    coordinates {
        y,        // vertical displacement of the chassis reference point O, up positive (m)
        phi,      // roll of the suspended mass about x (rad)
        theta,    // pitch of the suspended mass about z, nose up (rad)
        alpha_f,  // front axle rotation relative to the suspended mass (rad)
        alpha_r,  // rear axle rotation relative to the suspended mass (rad)
    }

    parameters {
        g > 0,
        // The drive chassis; O is H_ref above the road in the design pose.
        chassis: { mass > 0, inertia: Inertia, cog: Vec3, H_ref > 0 },
        // Turntable with engine and counterweight; its frame is on the slew
        // axis at `slew_axis` (chassis axes), y along the axis.
        turntable: { mass > 0, inertia: Inertia, cog: Vec3, slew_axis: Vec3 },
        // Boom base section; its frame is on the luffing pin at `foot`
        // (turntable axes), x along the boom; `length`: foot to tip pin,
        // retracted.
        boom: { mass > 0, inertia: Inertia, cog: Vec3, foot: Vec3, length > 0 },
        // Fly section, in the boom's axes when retracted.
        fly: { mass > 0, inertia: Inertia, cog: Vec3 },
        // Platform, in axes at the tip pin kept level (x along the slewed
        // boom's horizontal direction).
        platform: { mass > 0, inertia: Inertia, cog: Vec3 },
        // Payload as a point mass, in the platform's axes.
        payload: { mass >= 0, cog: Vec3 },
        // slew about the vertical (0: boom over the front, π/2: over the
        // left side), luff about the turntable's transverse axis (tip up),
        // extension of the fly section (m).
        pose: { slew, luff, extension >= 0 },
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

    // Suspended mass: R_sm = Rz(theta)·Rx(phi), r_O = (0, H_ref + y, 0); the
    // parts ride on it at placements of parameters only.
    body sm {
        place: ground.translate([0, chassis.H_ref + y, 0]).rotate_z(theta).rotate_x(phi),
        part chassis { mass: chassis.mass, inertia: chassis.inertia, cog: chassis.cog },
        part turntable {
            mass: turntable.mass,
            inertia: turntable.inertia,
            cog: turntable.cog,
            place: translate(turntable.slew_axis).rotate_y(pose.slew),
        },
        part boom {
            mass: boom.mass,
            inertia: boom.inertia,
            cog: boom.cog,
            place: translate(turntable.slew_axis).rotate_y(pose.slew)
                .translate(boom.foot).rotate_z(pose.luff),
        },
        part fly {
            mass: fly.mass,
            inertia: fly.inertia,
            cog: fly.cog,
            place: translate(turntable.slew_axis).rotate_y(pose.slew)
                .translate(boom.foot).rotate_z(pose.luff)
                .translate([pose.extension, 0, 0]),
        },
        part platform {
            mass: platform.mass,
            inertia: platform.inertia,
            cog: platform.cog,
            place: translate(turntable.slew_axis).rotate_y(pose.slew)
                .translate(boom.foot).rotate_z(pose.luff)
                .translate([boom.length + pose.extension, 0, 0]).rotate_z(-pose.luff),
        },
        part payload {
            mass: payload.mass,
            cog: payload.cog,
            place: translate(turntable.slew_axis).rotate_y(pose.slew)
                .translate(boom.foot).rotate_z(pose.luff)
                .translate([boom.length + pose.extension, 0, 0]).rotate_z(-pose.luff),
        },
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

/// medium_awp's force elements (SPEC §3): four tyres, the front lock
/// cylinders on `alpha_f`, free play and stops on `alpha_r`.
impl Machine<5> for BoomAwp {
    /// Each axle meets the road at its wheel centres' x in the design pose,
    /// the x of the pivot it hangs on (SPEC §4).
    fn wheels(p: &BoomAwpParams) -> Result<Vec<Wheel>, InvalidParameters> {
        let tyre = TyreLaw::from_group(&p.tyre, "tyre")?;
        let axles = [("f", [Self::W_FL, Self::W_FR]), ("r", [Self::W_RL, Self::W_RR])];
        Ok(Wheel::axles::<Self, 5>(p, &axles, tyre))
    }

    fn elements(p: &BoomAwpParams) -> Result<Vec<Element<5>>, InvalidParameters> {
        let front = &p.front_cylinders;
        Ok(vec![
            Arc::new(CylinderPair::from_group("M_f", Self::ALPHA_F, front, "front_cylinders")?),
            Arc::new(FreePlayStops::from_group("M_r", Self::ALPHA_R, &p.rear_stops, "rear_stops")?),
        ])
    }
}

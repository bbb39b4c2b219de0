//! `boom_awp_flex`: `boom_awp` with a flexible boom. The boom's first
//! vertical and lateral bending modes are two coordinates — the boom
//! (base, fly, platform, payload) turning at its foot about the luffing
//! axis and about its own transverse axis (the slew axis, tilted with the
//! boom) — held by torsional spring–dampers whose stiffness follows from
//! target natural frequencies of the boom on a fixed turntable (parameters
//! in Hz, converted below), preloaded so that the boom rests in the pose
//! its parameters give (the pose is that of the loaded boom).
//!
//! Ground frame as SPEC: x forward, y up, z right; origin on the road below
//! the chassis reference point O in the design pose. Angles in rad.

awp_derive::model! {
    /// boom_awp with the boom's first vertical and lateral bending modes,
    /// 7 DOF.
    pub struct BoomAwpFlex;

    coordinates {
        y,        // vertical displacement of the chassis reference point O, up positive (m)
        phi,      // roll of the suspended mass about x (rad)
        theta,    // pitch of the suspended mass about z, nose up (rad)
        alpha_f,  // front axle rotation relative to the suspended mass (rad)
        alpha_r,  // rear axle rotation relative to the suspended mass (rad)
        bend_v,   // boom's vertical bending: rotation at its foot about the luffing axis, tip up (rad)
        bend_l,   // boom's lateral bending: rotation at its foot about its transverse axis in the luffing plane, tip to the boom's left (rad)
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
        // The boom on a fixed turntable: first natural frequencies (Hz) and
        // damping ratios of its vertical and lateral bending.
        boom_flex: { f_vertical > 0, f_lateral > 0, zeta_vertical >= 0, zeta_lateral >= 0 },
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
    }

    // The boom at its foot on the turntable: R_boom = R_sm·Ry(slew)·Rz(luff)
    // ·Rz(bend_v)·Ry(bend_l): vertical bending about the luffing axis,
    // lateral bending about the boom's own transverse axis (the slew axis
    // tilted with the boom; the slew axis itself for a level boom). Its
    // sections, platform and payload are its parts.
    body boom {
        mass: boom.mass,
        inertia: boom.inertia,
        cog: boom.cog,
        place: sm.translate(turntable.slew_axis).rotate_y(pose.slew)
            .translate(boom.foot).rotate_z(pose.luff).rotate_z(bend_v).rotate_y(bend_l),
        part fly {
            mass: fly.mass,
            inertia: fly.inertia,
            cog: fly.cog,
            place: translate([pose.extension, 0, 0]),
        },
        part platform {
            mass: platform.mass,
            inertia: platform.inertia,
            cog: platform.cog,
            place: translate([boom.length + pose.extension, 0, 0]).rotate_z(-pose.luff),
        },
        part payload {
            mass: payload.mass,
            cog: payload.cog,
            place: translate([boom.length + pose.extension, 0, 0]).rotate_z(-pose.luff),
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

use std::f64::consts::TAU;
use std::sync::Arc;

use awp_runtime::elements::{CylinderPair, Element, FreePlayStops, TorsionalSpring, TyreLaw};
use awp_runtime::{InvalidParameters, Machine, ParameterIssue, Wheel};
use nalgebra::SVector;

/// medium_awp's force elements (SPEC §3) and the boom's two bending
/// springs `M_bend_v`, `M_bend_l`.
impl Machine<7> for BoomAwpFlex {
    /// Each axle meets the road at its wheel centres' x in the design pose,
    /// the x of the pivot it hangs on (SPEC §4).
    fn wheels(p: &BoomAwpFlexParams) -> Result<Vec<Wheel>, InvalidParameters> {
        let tyre = TyreLaw::from_group(&p.tyre, "tyre")?;
        let axles = [("f", [Self::W_FL, Self::W_FR]), ("r", [Self::W_RL, Self::W_RR])];
        Ok(Wheel::axles::<Self, 7>(p, &axles, tyre))
    }

    fn elements(p: &BoomAwpFlexParams) -> Result<Vec<Element<7>>, InvalidParameters> {
        let front = &p.front_cylinders;
        let flex = &p.boom_flex;
        let vertical = bending_spring(p, "M_bend_v", Self::BEND_V, flex.f_vertical, flex.zeta_vertical);
        let lateral = bending_spring(p, "M_bend_l", Self::BEND_L, flex.f_lateral, flex.zeta_lateral);
        let (vertical, lateral) = match (vertical, lateral) {
            (Ok(v), Ok(l)) => (v, l),
            (v, l) => {
                let named = [("boom_flex.f_vertical", v.err()), ("boom_flex.f_lateral", l.err())];
                let issues = named.into_iter().filter_map(|(parameter, problem)| {
                    problem.map(|problem| ParameterIssue { parameter: parameter.into(), problem })
                });
                return Err(InvalidParameters(issues.collect()));
            }
        };
        Ok(vec![
            Arc::new(CylinderPair::from_group("M_f", Self::ALPHA_F, front, "front_cylinders")?),
            Arc::new(FreePlayStops::from_group("M_r", Self::ALPHA_R, &p.rear_stops, "rear_stops")?),
            Arc::new(vertical),
            Arc::new(lateral),
        ])
    }
}

/// The highest first bending frequency taken (Hz): beyond it the boom is
/// rigid for the machine's modes (a few Hz), and the explicit integrator's
/// steps would follow the bending.
pub const MAX_BENDING_HZ: f64 = 50.0;

/// The spring–damper on bending coordinate `j` that gives the boom on a
/// fixed turntable (every other coordinate held, design pose q = 0) the
/// natural frequency `f_hz` (Hz) and damping ratio `zeta`, at rest there:
/// with J = M_jj (kg·m², the boom's inertia about that axis at its foot),
/// K_g = ∂h_j/∂q_j (N·m/rad, gravity's stiffness, negative for a raised
/// boom) and h_j (N·m, gravity's moment at q = 0), k = J·ω² − K_g,
/// c = 2·ζ·J·ω with ω = 2π·f_hz, and the free angle h_j/k, so that the
/// spring holds the boom's weight at q_j = 0. Refused: a frequency above
/// [`MAX_BENDING_HZ`], or one below what gravity alone gives (k ≤ 0).
pub fn bending_spring(
    p: &BoomAwpFlexParams,
    channel: &str,
    j: usize,
    f_hz: f64,
    zeta: f64,
) -> Result<TorsionalSpring, String> {
    if f_hz > MAX_BENDING_HZ {
        return Err(format!(
            "must be at most {MAX_BENDING_HZ} Hz, got {f_hz}: a boom that stiff is rigid (use boom_awp), and its bending would set the time step"
        ));
    }
    let (q, qd) = (SVector::<f64, 7>::zeros(), SVector::<f64, 7>::zeros());
    let inertia = BoomAwpFlex::mass_matrix(p, &q)[(j, j)];
    let gravity = BoomAwpFlex::equation_jacobians(p, &q, &qd).bias_q[(j, j)];
    let weight = BoomAwpFlex::bias(p, &q, &qd)[j];
    let omega = TAU * f_hz;
    let stiffness = inertia * omega * omega - gravity;
    if stiffness <= 0.0 {
        return Err(format!(
            "{f_hz} Hz is below the {:.4} Hz the boom's weight alone gives this pose",
            (gravity / inertia).sqrt() / TAU
        ));
    }
    Ok(TorsionalSpring {
        channel: channel.into(),
        coordinate: j,
        free_angle: weight / stiffness,
        stiffness,
        damping: 2.0 * zeta * inertia * omega,
    })
}

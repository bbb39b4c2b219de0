//! The reference machine at rest: its equilibrium and pin reactions against
//! a free-body hand calculation from SPEC §2–§3 formulas alone.

use std::f64::consts::PI;

use awp_runtime::pins::pin_reactions;
use awp_runtime::{equilibrium, State, System};
use models::{MediumAwp, MediumAwpParams, MEDIUM_AWP_JSON};
use nalgebra::{Matrix3, SVector, Vector3};

fn rx(a: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos())
}
fn rz(a: f64) -> Matrix3<f64> {
    Matrix3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0)
}

#[test]
fn static_equilibrium_and_pin_reactions_by_hand() {
    let p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    let sys = System::<MediumAwp, 5>::for_machine(p.clone()).unwrap();
    let eq = equilibrium::static_equilibrium(&sys, 0.0, SVector::zeros()).unwrap();
    let q = eq.q;
    let (y, phi, theta) = (q[0], q[1], q[2]);
    let g = p.g;
    let up = Vector3::y();
    let r_sm = Vector3::new(0.0, p.sm.H_cg + y, 0.0);
    let rot_sm = rz(theta) * rx(phi);

    // SPEC §3.2 by hand: K_txx = K_c·b² + K_t·b².
    let c = &p.front_cylinders;
    let ap = PI * c.D * c.D / 4.0;
    let ar = PI * (c.D * c.D - c.d * c.d) / 4.0;
    let kc = c.beta * ap * ap / (ap * c.x_0 + c.V_hose);
    let kt = c.beta * ar * ar / (ar * (c.S - c.x_0) + c.V_hose);
    let k_txx = kc * c.b_AB * c.b_AB + kt * c.b_CD * c.b_CD;

    let axles = [
        (p.fa.mass, p.fa.pivot, p.fa.cog, q[3], -k_txx * q[3]),
        (p.ra.mass, p.ra.pivot, p.ra.cog, q[4], 0.0),
    ];
    let mut total_force = 0.0;
    let mut moment_about_origin = Vector3::zeros();
    let mut hand_pins = Vec::new();
    let mut tyre_forces = Vec::new();
    for (mass, pivot, cog, alpha, m_elem) in axles {
        let rot_a = rot_sm * rx(alpha);
        let r_p = r_sm + rot_sm * Vector3::from(pivot);
        let r_c = r_p + rot_a * Vector3::from(cog);
        let mut f_sum = Vector3::zeros();
        let mut m_about_cog = Vector3::zeros();
        for side in [-1.0, 1.0] {
            let r_w = r_p + rot_a * Vector3::new(0.0, -p.wheels.e_w, side * p.wheels.track / 2.0);
            let f = p.tyre.k_t * (p.tyre.R_0 - r_w[1]);
            tyre_forces.push(f);
            f_sum += up * f;
            m_about_cog += (r_w - r_c).cross(&(up * f));
            moment_about_origin += r_w.cross(&(up * f));
            total_force += f;
        }
        moment_about_origin += r_c.cross(&(-up * mass * g));
        // Newton–Euler at rest: 0 = F_pin + ΣF + m·g_vec, 0 = M_pin + M_elem·axis + (r_p − r_c)×F_pin + Σ(r_w − r_c)×F.
        let f_pin = up * (mass * g) - f_sum;
        let axis = rot_sm * Vector3::x();
        let m_pin = -axis * m_elem - (r_p - r_c).cross(&f_pin) - m_about_cog;
        hand_pins.push((rot_sm.transpose() * f_pin, rot_sm.transpose() * m_pin));
    }
    moment_about_origin += r_sm.cross(&(-up * p.sm.mass * g));

    // Σ tyre forces = total weight; no net moment.
    let weight = (p.sm.mass + p.fa.mass + p.ra.mass) * g;
    assert!(
        (total_force - weight).abs() <= 1e-9 * weight,
        "{total_force} vs {weight}"
    );
    assert!(
        moment_about_origin.norm() <= 1e-9 * weight,
        "{moment_about_origin}"
    );
    // The rear axle carries no moment within its free play: equal rear tyres.
    assert!((tyre_forces[2] - tyre_forces[3]).abs() < 1e-6);

    // The runtime's Newton–Euler pin reactions.
    let mut ws = sys.workspace();
    let x = State {
        q,
        qd: SVector::zeros(),
    };
    let mode = sys.mode_at(&mut ws, 0.0, &x, true);
    let pins = pin_reactions(&sys, &mut ws, 0.0, &x, &mode).unwrap();
    for (k, ((hf, hm), got)) in hand_pins.iter().zip(&pins).enumerate() {
        assert!(
            (got.force - hf).norm() <= 1e-9 * hf.norm(),
            "pin {k} force {} vs {hf}",
            got.force
        );
        assert!(
            (got.moment - hm).norm() <= 1e-6,
            "pin {k} moment {} vs {hm}",
            got.moment
        );
        // The moment about the pin axis comes out zero.
        assert!(got.moment[0].abs() < 1e-6 && hm[0].abs() < 1e-6);
    }
    for (e, f) in ws.evaluations.iter().zip(&tyre_forces) {
        assert!((e.value - f).abs() <= 1e-9 * f);
    }
}

use awp_runtime::{equilibrium, linear, pins, road::Road, Machine, System};
use models::*;
fn main() {
    let p: MediumAwpParams = serde_json::from_str(MEDIUM_AWP_JSON).unwrap();
    let el = MediumAwp::elements(&p).unwrap();
    let sys = System::<MediumAwp, 5>::new(p, el, Road::flat(4)).unwrap();
    let eq = equilibrium::static_equilibrium(&sys, 0.0, nalgebra::SVector::zeros()).unwrap();
    println!("{:?}", eq);
    let mut ws = sys.workspace();
    let x = awp_runtime::State {
        q: eq.q,
        qd: nalgebra::SVector::zeros(),
    };
    let mode = sys.mode_at(&mut ws, 0.0, &x, true);
    let pr = pins::pin_reactions(&sys, &mut ws, 0.0, &x, &mode).unwrap();
    for e in &ws.evaluations {
        print!("{} ", e.value);
    }
    println!();
    println!("{:?}", pr);
    let lin = linear::linearize(&sys, 0.0, &eq.q).unwrap();
    let m = linear::modes(&lin).unwrap();
    for u in &m.undamped {
        print!("{} ", u.frequency_hz);
    }
    println!();
    for d in &m.damped {
        println!(
            "{} {} {}",
            d.natural_frequency_hz, d.damping_ratio, d.damped_frequency_hz
        );
    }
}

awp_derive::model! {
    pub struct Oops;
    coordinates { y, a }
    parameters { m, g, tilt }
    gravity [0, -g, 0];
    body b { mass: m, place: ground.translate([0, y, 0]) }
    body c { mass: m, place: revolute(b, at: [0, 0, 0], axis: w, angle: tilt) }
}

fn main() {}

awp_derive::model! {
    pub struct Machine;
    coordinates { y, a }
    parameters { m, g }
    gravity [0, -g, 0];
    body chassis { mass: m, place: ground.translate([0, y, 0]) }
    body axle { mass: m, place: revolute(chasis, at: [1, 0, 0], axis: x, angle: a) }
    marker wheel on axel at [0, 0, 1];
}

fn main() {}

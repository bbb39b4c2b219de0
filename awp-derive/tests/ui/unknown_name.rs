awp_derive::model! {
    pub struct Pendulum;
    coordinates { theta }
    parameters { m, l, g }
    gravity [0, -g, 0];
    body bob {
        mass: m,
        place: ground.rotate_z(theta).translate([0, -length, 0]),
    }
}

fn main() {}

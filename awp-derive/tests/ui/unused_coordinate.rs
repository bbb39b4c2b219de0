awp_derive::model! {
    pub struct Singular;
    coordinates { y, roll }
    parameters { m, g }
    gravity [0, -g, 0];
    body b { mass: m, place: ground.translate([0, y, 0]) }
}

fn main() {}

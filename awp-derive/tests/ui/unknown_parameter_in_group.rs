awp_derive::model! {
    pub struct Bar;
    coordinates { z }
    parameters { bar: { m, a }, g }
    gravity [0, -g, 0];
    body bar { mass: bar.mass, place: ground.translate([0, z, 0]) }
    marker front on bar at [bar.a, 0, 0];
}

fn main() {}

awp_derive::model! {
    pub struct Twice;
    coordinates { y, y }
    parameters { m, g, m }
    gravity [0, -g, 0];
    body b { mass: m, place: ground.translate([0, y, 0]) }
    body b { mass: m, place: ground.translate([0, y, 0]) }
    marker p on b at [0, 0, 0];
    marker p on b at [1, 0, 0];
}

fn main() {}

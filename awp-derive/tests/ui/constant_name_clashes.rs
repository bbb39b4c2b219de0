// Every coordinate, body, marker and joint becomes a constant of the model
// struct named by its upper-cased name: those must be unique, and must not
// be one of the struct's own associated constants.
awp_derive::model! {
    pub struct Clashes;
    coordinates { y, a }
    parameters { m > 0 }
    gravity [0, -9.81, 0];
    body cart { mass: m, place: ground.translate([0, y, 0]) }
    body arm { mass: m, place: revolute Markers(cart, at: [0, 0, 0], axis: z, angle: a) }
    marker n on cart at [0, 0, 0];
    marker equations_text on cart at [0, 0, 0];
    marker Cart on cart at [1, 0, 0];
    marker Y on arm at [0, 1, 0];
}

fn main() {}

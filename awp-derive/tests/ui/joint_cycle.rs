awp_derive::model! {
    pub struct Loop;
    coordinates { a, b }
    parameters { m, g }
    gravity [0, -g, 0];
    body one { mass: m, place: revolute(two, at: [0, 1, 0], axis: z, angle: a) }
    body two { mass: m, place: revolute(one, at: [0, 1, 0], axis: z, angle: b) }
}

fn main() {}

awp_derive::model! {
    pub struct Oops;
    coordinates { y }
    parameters { m: Mass, g }
    gravity [0, -g, 0];
}

fn main() {}

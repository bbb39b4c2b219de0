awp_derive::model! {
    pub struct Empty;
    parameters { m }
    body b { place: ground }
}

fn main() {}

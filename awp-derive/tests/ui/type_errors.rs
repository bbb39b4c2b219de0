awp_derive::model! {
    pub struct Typed;
    coordinates { y }
    parameters { m, g, offset: Vec3, inertia: Inertia }
    gravity [0, -g, 0];
    body b {
        mass: m * y,
        inertia: offset,
        cog: [0, 0],
        place: ground.translate(offset * offset).rotate_z(offset).translate([0, y^2, 0]),
    }
}

fn main() {}

//! Small models for the runtime's own tests.

awp_derive::model! {
    /// A point mass moving vertically, its centre a marker.
    pub struct PointMass;
    coordinates { y }
    parameters { m > 0, g }
    gravity [0, -g, 0];
    body mass { mass: m, place: ground.translate([0, y, 0]) }
    marker centre on mass at [0, 0, 0];
}

awp_derive::model! {
    /// A bar that bounces (z) and pitches (theta) on two tyres at a (front)
    /// and b (rear) from its CoG.
    pub struct BouncePitch;
    coordinates { z, theta }
    parameters { m > 0, J > 0, a, b, g }
    gravity [0, -g, 0];
    body bar { mass: m, inertia: diag(J, J, J), place: ground.translate([0, z, 0]).rotate_z(theta) }
    marker front on bar at [a, 0, 0];
    marker rear on bar at [-b, 0, 0];
}

awp_derive::model! {
    /// A slider driven by a crank angle q: x = l·sin q, so that
    /// M = m·l²·cos²q vanishes at q = π/2 (a singular configuration).
    pub struct Crank;
    coordinates { q }
    parameters { m > 0, l > 0 }
    gravity [0, 0, 0];
    body slider { mass: m, place: ground.translate([l * sin(q), 0, 0]) }
}

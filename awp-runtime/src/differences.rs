//! Central differences of the force laws, for the Jacobians of the
//! equilibrium's Newton iteration and of the linearisation.

/// Relative step of a central difference in a coordinate.
const RELATIVE_STEP: f64 = 1e-6;
/// The coordinate size below which the step stops shrinking (m or rad):
/// steps of at least `RELATIVE_STEP · FLOOR` near q = 0.
const FLOOR: f64 = 1e-2;
/// The step of a central difference in a rate (m/s or rad/s).
pub(crate) const RATE_STEP: f64 = 1e-6;

/// The step of a central difference in a coordinate of value `q`:
/// accurate to about 1e-8 relative for smooth force laws.
pub(crate) fn coordinate_step(q: f64) -> f64 {
    RELATIVE_STEP * q.abs().max(FLOOR)
}

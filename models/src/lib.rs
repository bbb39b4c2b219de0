//! The machine variants of awp, one model file each.
//!
//! * [`medium_awp`] — the reference machine of the project's SPEC: a medium
//!   rough-terrain boom lift as three rigid bodies (suspended mass, front
//!   and rear oscillating axles), 5 coordinates.
//! * [`medium_awp_cylinders`] — the same with the front lock cylinders as
//!   two individual tension/compression cylinders.
//! * [`compact_awp`] — a compact machine: front axle on free-play stops,
//!   rigid rear axle, 4 coordinates.
//! * [`registry`] — every machine by type, for a [`registry::MachineVisitor`].
//!
//! The command line that runs them is the `awp-cli` crate.

pub mod compact_awp;
pub mod medium_awp;
pub mod medium_awp_cylinders;
pub mod registry;

pub use compact_awp::{CompactAwp, CompactAwpParams};
pub use medium_awp::{MediumAwp, MediumAwpParams};
pub use medium_awp_cylinders::{MediumAwpCylinders, MediumAwpCylindersParams};

/// The reference machine's parameter file, as shipped in
/// `models/medium_awp/medium_awp.json`.
pub const MEDIUM_AWP_JSON: &str = include_str!("../medium_awp/medium_awp.json");

/// The reference curb manoeuvre, as shipped in `models/medium_awp/curb.json`.
pub const MEDIUM_AWP_CURB_JSON: &str = include_str!("../medium_awp/curb.json");

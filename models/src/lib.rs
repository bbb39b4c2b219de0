//! The machine variants of awp, one folder each: `models/NAME/` holds the
//! model file `NAME.rs` (the `model!` and its `impl Machine`), its
//! parameter files and scenarios. The build script finds them; nothing is
//! registered by hand. Shipped:
//!
//! * `medium_awp` — the reference machine of the project's SPEC: a medium
//!   rough-terrain boom lift as three rigid bodies (suspended mass, front
//!   and rear oscillating axles), 5 coordinates.
//! * `medium_awp_cylinders` — the same with the front lock cylinders as
//!   two individual tension/compression cylinders.
//! * `compact_awp` — a compact machine: front axle on free-play stops,
//!   rigid rear axle, 4 coordinates.
//! * `luffing_awp` — the reference machine with a boom on a luffing pin held
//!   by a torsional spring, 6 coordinates (the README's tutorial).
//! * `boom_awp` — the reference axles under a superstructure of parts
//!   (chassis, turntable, boom, fly, platform, payload) placed by the pose
//!   parameters, 5 coordinates; `poses/` holds real poses.
//! * `boom_awp_flex` — `boom_awp` with the boom's first vertical and lateral
//!   bending modes on springs set from target frequencies, 7 coordinates.
//!
//! [`registry`] visits every machine by type. The command line that runs
//! them is the `awp-cli` crate.

// The machines' modules (`pub mod medium_awp;` …) and `visit_all`.
include!(concat!(env!("OUT_DIR"), "/machines.rs"));

pub mod registry;

pub use medium_awp::{MediumAwp, MediumAwpParams};

/// The reference machine's parameter file, as shipped in
/// `models/medium_awp/medium_awp.json`.
pub const MEDIUM_AWP_JSON: &str = include_str!("../medium_awp/medium_awp.json");

/// The reference curb manoeuvre, as shipped in `models/medium_awp/curb.json`.
pub const MEDIUM_AWP_CURB_JSON: &str = include_str!("../medium_awp/curb.json");

//! Force elements: the non-linear springs, dampers, tyres and stops that
//! act on a model.
//!
//! Every element contributes to the generalised forces Q, either through
//! the Jacobians of the markers it acts on (Q += Jᵀ·F) or directly on one
//! coordinate (a moment on a joint angle), and reports one output channel
//! (its force in N or moment in N·m).
//!
//! Elements whose law switches (a tyre lifting off, a stop closing, a
//! cylinder changing from compression to tension) expose *indicators*:
//! functions of the state whose sign selects the branch of the law. During
//! an integration step the branches are frozen and the integrator locates
//! where an indicator changes sign, steps exactly onto that point and
//! switches there, so no step straddles a kink.
//!
//! Each law lives in its own file and implements [`ForceElement`]; adding
//! an element is its file and its `mod`/`pub use` lines here. The common
//! ones are also built from a model's parameter group in one line
//! (`TyreLaw::from_group`, `CylinderPair::from_group`,
//! `FreePlayStops::from_group`: see `groups.rs`).

mod cylinder;
mod groups;
mod law;
mod springs;
mod stops;
mod tyre;

pub use cylinder::{Cylinder, CylinderPair, HydraulicCylinder};
pub use law::{
    BodyLoad, Element, Evaluation, ForceElement, ForceJacobian, IndicatorMeaning, Kinematics,
    MarkerDependence,
};
pub use springs::{ExternalForce, Spring, TorsionalSpring};
pub use stops::FreePlayStops;
pub use tyre::{deflection as tyre_deflection, Tyre, TyreLaw};

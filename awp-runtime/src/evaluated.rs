//! What a [`crate::system::Workspace`] was last evaluated at, so that an
//! acceleration asked for again at the same point is not recomputed: a
//! step's end, evaluated by the step (its last stage) and then again for
//! the row there (its pin reactions, its extremes).

use nalgebra::SVector;

use crate::State;

/// Which side of t the road is read from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RoadSide {
    /// At t itself.
    At,
    /// Its left limit: the end of a stretch between breakpoints.
    Before,
    /// Its right limit: the start of a stretch, just past a breakpoint.
    After,
}

/// A point of evaluation: the time (s), the state, and which side of t
/// the road was read from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct At<const N: usize> {
    pub t: f64,
    pub x: State<N>,
    pub side: RoadSide,
}

/// The points the workspace's contents belong to. Bitwise equal points
/// only: any difference, or a NaN, recomputes.
#[derive(Clone, Debug)]
pub struct Evaluated<const N: usize> {
    /// The markers' kinematics and the road inputs.
    kinematics: Option<At<N>>,
    /// The point of the element evaluations and of q̈ (`qdd`), with the
    /// branches (`mode`) they were computed for.
    acceleration: Option<At<N>>,
    qdd: SVector<f64, N>,
    mode: Vec<bool>,
}

impl<const N: usize> Default for Evaluated<N> {
    fn default() -> Self {
        Evaluated {
            kinematics: None,
            acceleration: None,
            qdd: SVector::zeros(),
            mode: Vec::new(),
        }
    }
}

impl<const N: usize> Evaluated<N> {
    /// The markers and road inputs are now those at `at`.
    pub fn kinematics_at(&mut self, at: At<N>) {
        self.kinematics = Some(at);
    }

    /// Whether the markers and road inputs are those at `at`.
    pub fn kinematics_hold(&self, at: &At<N>) -> bool {
        self.kinematics
            .as_ref()
            .is_some_and(|k| k.t == at.t && k == at)
    }

    /// Whether an acceleration is kept (at some point): the element
    /// evaluations and markers of a step's end, say, which an indicator
    /// probe elsewhere should leave in place.
    pub fn keeps_acceleration(&self) -> bool {
        self.acceleration.is_some()
    }

    /// The element evaluations were overwritten (q̈ not known for them).
    pub fn forces_changed(&mut self) {
        self.acceleration = None;
    }

    /// The element evaluations and q̈ = `qdd` are now those at `at` with
    /// the branches `mode`.
    pub fn acceleration_at(&mut self, at: At<N>, mode: &[bool], qdd: SVector<f64, N>) {
        self.acceleration = Some(at);
        self.qdd = qdd;
        // The branches rarely change from one evaluation to the next.
        if self.mode != mode {
            self.mode.clear();
            self.mode.extend_from_slice(mode);
        }
    }

    /// q̈ at `at` with the branches `mode` if the whole workspace (markers,
    /// road, evaluations) holds that point.
    pub fn acceleration(&self, at: &At<N>, mode: &[bool]) -> Option<SVector<f64, N>> {
        let a = self.acceleration.as_ref()?;
        // The time first: it differs for almost every other call.
        (a.t == at.t && a == at && self.kinematics_hold(at) && self.mode == mode)
            .then_some(self.qdd)
    }
}

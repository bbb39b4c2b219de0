//! What a model file adds to its `model!` to make it a machine the runtime
//! can drive: its wheels and the force elements that act on it.

use crate::elements::{Element, TyreLaw};
use crate::road::Side;
use crate::{InvalidParameters, Model};

/// A wheel of a machine: where its centre is, where it meets the road and
/// its tyre. The system makes one tyre element of each wheel, in the order
/// of the wheels, before the machine's other elements.
#[derive(Clone, Debug, PartialEq)]
pub struct Wheel {
    /// The tyre force's output channel, e.g. `F_fl` (N, up positive).
    pub channel: String,
    /// The wheel-centre marker.
    pub marker: usize,
    /// Which side's road profile it runs on.
    pub side: Side,
    /// Nominal longitudinal position x_i (m, ground axes): the wheel sees
    /// its side's profile at ξ = x_i + v·t (SPEC §4).
    pub x: f64,
    /// The tyre's radial law.
    pub tyre: TyreLaw,
}

/// A model together with its wheels and the force elements that act on it.
pub trait Machine<const N: usize>: Model<N> {
    /// The wheels for a parameter set (already validated).
    fn wheels(p: &Self::Params) -> Vec<Wheel>;

    /// The force elements other than the tyres for a parameter set
    /// (already validated), in output-channel order.
    fn elements(p: &Self::Params) -> Result<Vec<Element<N>>, InvalidParameters>;
}

//! What a model file adds to its `model!` to make it a machine the runtime
//! can drive: its wheels and the force elements that act on it.

use crate::elements::{Element, TyreLaw};
use crate::road::Side;
use nalgebra::SVector;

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

impl Wheel {
    /// The left and right wheels of an axle whose wheels meet the road at
    /// `x` (m), at the wheel-centre markers `[left, right]`, with the
    /// channels `F_<axle>l` and `F_<axle>r` (e.g. `F_fl`, `F_fr`).
    pub fn axle(axle: &str, markers: [usize; 2], x: f64, tyre: TyreLaw) -> [Wheel; 2] {
        let wheel = |side: Side, letter: &str, marker: usize| Wheel {
            channel: format!("F_{axle}{letter}"),
            marker,
            side,
            x,
            tyre,
        };
        [
            wheel(Side::Left, "l", markers[0]),
            wheel(Side::Right, "r", markers[1]),
        ]
    }
}

impl Wheel {
    /// The wheels of several axles (each as [`Wheel::axle`]: name and
    /// `[left, right]` wheel-centre markers), all with the tyre law
    /// `tyre`. Each axle meets the road at the mean x of its two markers in
    /// the design pose q = 0, from the model itself: the road station is
    /// not restated by hand (for the shipped machines it is the x of the
    /// pivot the axle hangs on, SPEC §4).
    pub fn axles<M: Model<N>, const N: usize>(
        p: &M::Params,
        axles: &[(&str, [usize; 2])],
        tyre: TyreLaw,
    ) -> Vec<Wheel> {
        let design = SVector::<f64, N>::zeros();
        let x = |m: usize| M::marker(p, m, &design, &design).position[0];
        axles
            .iter()
            .flat_map(|(name, [l, r])| Wheel::axle(name, [*l, *r], 0.5 * (x(*l) + x(*r)), tyre))
            .collect()
    }
}

/// A model together with its wheels and the force elements that act on it.
pub trait Machine<const N: usize>: Model<N> {
    /// The wheels for a parameter set (each parameter already checked by
    /// `Model::validate`; a tyre law read from its group by
    /// `TyreLaw::from_group` may still be refused).
    fn wheels(p: &Self::Params) -> Result<Vec<Wheel>, InvalidParameters>;

    /// The force elements other than the tyres for a parameter set, in
    /// output-channel order. Each parameter is already checked by
    /// `Model::validate`; what only a combination of them can get wrong
    /// (e.g. a cylinder's geometry) is refused here, naming the group.
    fn elements(p: &Self::Params) -> Result<Vec<Element<N>>, InvalidParameters>;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_axle_has_a_left_and_a_right_wheel_named_by_the_axle() {
        let tyre = TyreLaw {
            k: 1.0,
            c: 2.0,
            r0: 0.5,
        };
        let [l, r] = Wheel::axle("f", [3, 7], 1.25, tyre);
        assert_eq!(
            (l.channel.as_str(), l.marker, l.side),
            ("F_fl", 3, Side::Left)
        );
        assert_eq!(
            (r.channel.as_str(), r.marker, r.side),
            ("F_fr", 7, Side::Right)
        );
        assert_eq!((l.x, r.x, l.tyre, r.tyre), (1.25, 1.25, tyre, tyre));
    }
}

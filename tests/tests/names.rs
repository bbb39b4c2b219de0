//! The compile-time names the model compiler emits: every coordinate,
//! body, marker and joint is an associated constant of its model struct,
//! equal to its index as found by name at run time.

use awp_runtime::Model;
use models::compact_awp::CompactAwp;
use models::medium_awp_cylinders::MediumAwpCylinders;
use models::MediumAwp;
use tests::test_models::{CartPendulum, DoublePendulum, Pendulum};

/// Checks that the listed constants of `$m` are the indices of the items
/// named by their lower-cased names, and that every item is listed.
macro_rules! check_names {
    ($m:ty, $n:literal {
        coordinates: [$($c:ident),*],
        bodies: [$($b:ident),*],
        markers: [$($k:ident),*],
        joints: [$($j:ident),*] $(,)?
    }) => {{
        let name = |s: &str| s.to_lowercase();
        let coordinates: &[(usize, &str)] = &[$((<$m>::$c, stringify!($c))),*];
        for &(index, constant) in coordinates {
            let found = <$m as Model<$n>>::coordinate_index(&name(constant));
            assert_eq!(Some(index), found, "{}::{constant}", stringify!($m));
        }
        assert_eq!(coordinates.len(), <$m as Model<$n>>::COORDINATES.len());
        let bodies: &[(usize, &str)] = &[$((<$m>::$b, stringify!($b))),*];
        for &(index, constant) in bodies {
            let found = <$m as Model<$n>>::body_index(&name(constant));
            assert_eq!(Some(index), found, "{}::{constant}", stringify!($m));
        }
        assert_eq!(bodies.len(), <$m as Model<$n>>::BODIES.len());
        let markers: &[(usize, &str)] = &[$((<$m>::$k, stringify!($k))),*];
        for &(index, constant) in markers {
            let found = <$m as Model<$n>>::marker_index(&name(constant));
            assert_eq!(Some(index), found, "{}::{constant}", stringify!($m));
        }
        assert_eq!(markers.len(), <$m as Model<$n>>::MARKERS.len());
        let joints: &[(usize, &str)] = &[$((<$m>::$j, stringify!($j))),*];
        for &(index, constant) in joints {
            let found = <$m as Model<$n>>::JOINTS
                .iter()
                .position(|j| j.name == name(constant));
            assert_eq!(Some(index), found, "{}::{constant}", stringify!($m));
        }
        assert_eq!(joints.len(), <$m as Model<$n>>::JOINTS.len());
    }};
}

#[test]
fn shipped_models_name_their_items_at_compile_time() {
    check_names!(MediumAwp, 5 {
        coordinates: [Y, PHI, THETA, ALPHA_F, ALPHA_R],
        bodies: [SM, FA, RA],
        markers: [W_FL, W_FR, W_RL, W_RR],
        joints: [PIN_F, PIN_R],
    });
    check_names!(MediumAwpCylinders, 5 {
        coordinates: [Y, PHI, THETA, ALPHA_F, ALPHA_R],
        bodies: [SM, FA, RA],
        markers: [W_FL, W_FR, W_RL, W_RR, AB_AXLE, CD_AXLE, AB_CHASSIS, CD_CHASSIS],
        joints: [PIN_F, PIN_R],
    });
    check_names!(CompactAwp, 4 {
        coordinates: [Y, PHI, THETA, ALPHA_F],
        bodies: [CHASSIS, FA],
        markers: [W_FL, W_FR, W_RL, W_RR],
        joints: [PIN_F],
    });
}

#[test]
fn default_and_named_joints_have_constants() {
    check_names!(Pendulum, 1 {
        coordinates: [THETA],
        bodies: [BOB],
        markers: [TIP],
        joints: [],
    });
    check_names!(DoublePendulum, 2 {
        coordinates: [T1, T2],
        bodies: [B1, B2],
        markers: [],
        joints: [ELBOW],
    });
    // A joint without a name is `pin_<child>`.
    check_names!(CartPendulum, 2 {
        coordinates: [X, THETA],
        bodies: [CART, PEND],
        markers: [],
        joints: [PIN_PEND],
    });
}

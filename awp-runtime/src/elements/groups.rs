//! The common elements built from a model's parameter group, so that a
//! machine file states them in one line each. A group is read by its
//! field names (any model's generated group struct, through serde): a
//! group declared as
//!
//! * `tyre: { R_0 > 0, k_t >= 0, c_t >= 0 }` builds a [`TyreLaw`]
//!   ([`TyreLaw::from_group`]);
//! * `front_cylinders: { beta > 0, D > 0, d >= 0, S > 0, x_0 >= 0,
//!   V_hose >= 0, b_AB >= 0, b_CD >= 0, C_txx >= 0 }` a [`CylinderPair`]
//!   (SPEC §3.2, [`CylinderPair::from_group`]) or its [`HydraulicCylinder`]
//!   ([`HydraulicCylinder::from_group`]);
//! * `rear_stops: { A_S >= 0, k_c >= 0, c_c >= 0, c_p >= 0 }` a
//!   [`FreePlayStops`] (SPEC §3.3, [`FreePlayStops::from_group`]).
//!
//! A group may have further fields of its own (they are ignored here); a
//! missing one is refused naming the group and the field.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::{CylinderPair, FreePlayStops, HydraulicCylinder, TyreLaw};
use crate::{InvalidParameters, ParameterIssue};

/// The fields of a group as `T`, or why not (naming `group`).
fn read_group<T: DeserializeOwned>(
    g: &impl Serialize,
    group: &str,
) -> Result<T, InvalidParameters> {
    let refused = |problem: String| {
        InvalidParameters(vec![ParameterIssue {
            parameter: group.into(),
            problem,
        }])
    };
    let value = serde_json::to_value(g).map_err(|e| refused(e.to_string()))?;
    serde_json::from_value(value).map_err(|e| refused(e.to_string()))
}

/// A tyre group's fields.
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct TyreFields {
    R_0: f64,
    k_t: f64,
    c_t: f64,
}

/// A lock-cylinder group's fields (SPEC §2.3).
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct CylinderFields {
    beta: f64,
    D: f64,
    d: f64,
    S: f64,
    x_0: f64,
    V_hose: f64,
}

/// The lever arms and damping of a cylinder pair (SPEC §3.2).
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct PairFields {
    b_AB: f64,
    b_CD: f64,
    C_txx: f64,
}

/// A stops group's fields (SPEC §3.3).
#[derive(Deserialize)]
#[allow(non_snake_case)]
struct StopFields {
    A_S: f64,
    k_c: f64,
    c_c: f64,
    c_p: f64,
}

impl TyreLaw {
    /// From a group with `R_0` (m), `k_t` (N/m) and `c_t` (N·s/m).
    pub fn from_group(g: &impl Serialize, group: &str) -> Result<TyreLaw, InvalidParameters> {
        let f: TyreFields = read_group(g, group)?;
        Ok(TyreLaw {
            k: f.k_t,
            c: f.c_t,
            r0: f.R_0,
        })
    }
}

impl HydraulicCylinder {
    /// From a group with `beta` (Pa), `D`, `d`, `S`, `x_0` (m) and
    /// `V_hose` (m³), its geometry checked.
    pub fn from_group(
        g: &impl Serialize,
        group: &str,
    ) -> Result<HydraulicCylinder, InvalidParameters> {
        let f: CylinderFields = read_group(g, group)?;
        HydraulicCylinder {
            beta: f.beta,
            bore: f.D,
            rod: f.d,
            stroke: f.S,
            x0: f.x_0,
            v_hose: f.V_hose,
        }
        .checked(group)
    }
}

impl CylinderPair {
    /// The lock cylinders of a group (as [`HydraulicCylinder::from_group`],
    /// with the lever arms `b_AB`, `b_CD` (m) and the torsional damping
    /// `C_txx` (N·m·s/rad)) on the joint angle `coordinate`.
    pub fn from_group(
        channel: &str,
        coordinate: usize,
        g: &impl Serialize,
        group: &str,
    ) -> Result<CylinderPair, InvalidParameters> {
        let cylinder = HydraulicCylinder::from_group(g, group)?;
        let f: PairFields = read_group(g, group)?;
        Ok(CylinderPair::from_cylinders(
            channel, coordinate, &cylinder, f.b_AB, f.b_CD, f.C_txx,
        ))
    }
}

impl FreePlayStops {
    /// From a group with the free play `A_S` (rad), the stops' `k_c`
    /// (N·m/rad) and `c_c` (N·m·s/rad) and the pivot's `c_p` (N·m·s/rad),
    /// on the joint angle `coordinate`.
    pub fn from_group(
        channel: &str,
        coordinate: usize,
        g: &impl Serialize,
        group: &str,
    ) -> Result<FreePlayStops, InvalidParameters> {
        let f: StopFields = read_group(g, group)?;
        Ok(FreePlayStops {
            channel: channel.into(),
            coordinate,
            clearance: f.A_S,
            stiffness: f.k_c,
            damping: f.c_c,
            pivot_damping: f.c_p,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn elements_from_groups_equal_those_written_out() {
        let tyre = json!({"R_0": 0.5, "k_t": 6e5, "c_t": 3e3});
        assert_eq!(
            TyreLaw::from_group(&tyre, "tyre").unwrap(),
            TyreLaw {
                k: 6e5,
                c: 3e3,
                r0: 0.5
            }
        );
        let cyl = json!({"beta": 1.4e9, "D": 0.08, "d": 0.05, "S": 0.15, "x_0": 0.075,
            "V_hose": 2e-4, "b_AB": 0.4, "b_CD": 0.4, "C_txx": 2e4, "eye_height": 0.3});
        let by_hand = HydraulicCylinder {
            beta: 1.4e9,
            bore: 0.08,
            rod: 0.05,
            stroke: 0.15,
            x0: 0.075,
            v_hose: 2e-4,
        };
        assert_eq!(
            CylinderPair::from_group("M_f", 3, &cyl, "front_cylinders").unwrap(),
            CylinderPair::from_cylinders("M_f", 3, &by_hand, 0.4, 0.4, 2e4)
        );
        let stops = json!({"A_S": 0.05, "k_c": 5e6, "c_c": 1e4, "c_p": 1e3});
        let s = FreePlayStops::from_group("M_r", 4, &stops, "rear_stops").unwrap();
        assert_eq!(
            (s.clearance, s.stiffness, s.damping, s.pivot_damping),
            (0.05, 5e6, 1e4, 1e3)
        );
    }

    #[test]
    fn a_group_missing_a_field_or_with_a_bad_geometry_is_refused_by_name() {
        let e = TyreLaw::from_group(&json!({"R_0": 0.5, "k_t": 1.0}), "tyre").unwrap_err();
        assert!(
            e.to_string().contains("tyre") && e.to_string().contains("c_t"),
            "{e}"
        );
        let bad = json!({"beta": 1.4e9, "D": 0.08, "d": 0.09, "S": 0.15, "x_0": 0.075,
            "V_hose": 2e-4, "b_AB": 0.4, "b_CD": 0.4, "C_txx": 2e4});
        let e = CylinderPair::from_group("M_f", 3, &bad, "front_cylinders").unwrap_err();
        assert!(
            e.to_string().contains("front_cylinders") && e.to_string().contains("rod"),
            "{e}"
        );
    }
}

//! The typed results of every command, turned into JSON or CSV only when
//! written: `summary.json` ([`SimSummary`]), the `equilibrium`, `modes`
//! and `inspect` reports, and a sweep's rows ([`SweepResults`]). Tables,
//! figures and printouts read their fields.

use awp_runtime::integrate::Integrator;
use awp_runtime::results::{csv_number, Summary};
use indexmap::IndexMap;
use serde::{Deserialize, Serialize};

use crate::app_err;
use crate::error::AppError;

/// Values by name (coordinates, element channels, force components), in
/// the model's order.
pub type Named = IndexMap<String, f64>;

/// The channel groups of a run, as `summary.json` records them.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    pub coordinates: Vec<String>,
    /// `m` or `rad`, one per coordinate.
    pub coordinate_units: Vec<String>,
    /// The tyres' force channels (N).
    pub tyres: Vec<String>,
    /// Other elements with their units (`N` or `N·m`).
    pub elements: Vec<(String, String)>,
    /// What each of `elements` acts on (`pin_f: sm–fa`, `on sm, fa`),
    /// for the figures' legends. Absent in earlier results.
    #[serde(default)]
    pub element_bodies: Vec<(String, String)>,
    /// The pin reaction channels (N, N·m in the parent body's axes).
    pub pins: Vec<String>,
    /// Per tyre, the intervals [t_off, t_on] (s) it was off the ground.
    pub lift_off: Vec<(String, Vec<[f64; 2]>)>,
}

/// The static equilibrium a run started from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartEquilibrium {
    /// q* by coordinate (m, rad).
    pub q: Named,
    pub iterations: usize,
    /// max |Q − h| at q* (N or N·m).
    pub residual: f64,
    /// The tyres of the wheels that do not touch the road at q*.
    pub wheels_off_ground: Vec<String>,
}

/// Everything of `summary.json`: the runtime's summary of the run, then
/// what the command line adds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SimSummary {
    #[serde(flatten)]
    pub run: Summary,
    pub model: String,
    /// The scenario file.
    pub scenario: String,
    /// The integrator's settings, the rates' tolerance written out.
    pub integrator: Integrator,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equilibrium: Option<StartEquilibrium>,
    /// Largest |moment along a pin axis| (N·m): ≈ 0, a check.
    pub max_axial_pin_moment: f64,
    /// Every switch of a force law's branch (s).
    pub switch_times: Vec<f64>,
    /// The rows of `timeseries.csv` (a check that it is complete).
    pub output_rows: usize,
    pub layout: Layout,
}

/// What `awp plot` needs of a `summary.json`.
#[derive(Clone, Debug, Deserialize)]
pub struct SavedSummary {
    pub layout: Layout,
    /// Absent in results written by earlier versions of awp.
    #[serde(default)]
    pub output_rows: Option<usize>,
}

/// A finished simulation (its rows went to a sink as they came).
#[derive(Clone, Debug)]
pub struct SimOutput {
    pub summary: SimSummary,
}

/// `awp equilibrium`: q*, the element forces and the pin reactions.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct EquilibriumReport {
    pub model: String,
    pub q: Named,
    /// By element channel (N or N·m).
    pub elements: Named,
    /// By joint: `Fx`, `Fy`, `Fz` (N) and the bending moments (N·m), in
    /// the parent body's axes.
    pub pin_reactions: IndexMap<String, Named>,
    pub iterations: usize,
    pub residual: f64,
    /// The tyres of the wheels that do not touch the road at q*.
    pub wheels_off_ground: Vec<String>,
    /// How far the rest is from tipping (`None` if no tyre carries load).
    pub stability: Option<StaticStability>,
}

/// The centre of pressure of the tyre forces at rest and its margin to
/// the support polygon of the wheels' contact points.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StaticStability {
    /// Centre of pressure (m, ground axes): x and z.
    pub cop_x: f64,
    pub cop_z: f64,
    /// Distance (m) to the nearest edge, positive inside.
    pub stability_margin: f64,
    /// That edge, by the tyres at its ends.
    pub edge: [String; 2],
    /// The least tyre force over a quarter of their sum (the weight).
    pub min_wheel_load_fraction: f64,
}

/// A rigid body's mass properties in ground axes at the design pose.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MassReport {
    /// kg.
    pub mass: f64,
    /// CoG (m, ground axes, from ground's origin).
    pub cog: [f64; 3],
    /// About the CoG, ground axes (kg·m²), by rows.
    pub inertia: [[f64; 3]; 3],
}

impl From<&awp_runtime::MassProperties> for MassReport {
    fn from(m: &awp_runtime::MassProperties) -> MassReport {
        MassReport {
            mass: m.mass,
            cog: [m.cog.x, m.cog.y, m.cog.z],
            inertia: [0, 1, 2].map(|i| [0, 1, 2].map(|j| m.inertia[(i, j)])),
        }
    }
}

/// A body's combined mass properties and its parts'.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodyMassReport {
    #[serde(flatten)]
    pub combined: MassReport,
    #[serde(skip_serializing_if = "IndexMap::is_empty")]
    pub parts: IndexMap<String, MassReport>,
}

/// `awp mass-properties`: every body's and the machine's, in ground axes
/// at the design pose q = 0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MassPropertiesReport {
    pub model: String,
    pub bodies: IndexMap<String, BodyMassReport>,
    pub machine: MassReport,
}

/// One undamped mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct UndampedReport {
    /// Natural frequency (Hz); 0 for a zero-stiffness direction, none for
    /// an unstable one.
    pub frequency_hz: Option<f64>,
    pub zero_stiffness: bool,
    /// ω² < 0: a displacement along this shape grows.
    pub unstable: bool,
    /// ω² (rad²/s²).
    pub omega_squared: f64,
    pub shape: Named,
    /// The coordinate and the body that carry most of its kinetic energy.
    pub dominant_coordinate: String,
    pub dominant_body: String,
    /// Shares of its kinetic and potential energy by coordinate, and of
    /// its kinetic energy by body (each summing to 1).
    pub kinetic_energy_share: Named,
    pub potential_energy_share: Named,
    pub kinetic_energy_share_by_body: Named,
}

/// One damped mode.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DampedReport {
    pub natural_frequency_hz: f64,
    pub damped_frequency_hz: f64,
    pub damping_ratio: f64,
    /// [real, imaginary] (1/s).
    pub eigenvalue: [f64; 2],
    /// Per coordinate, [real, imaginary].
    pub shape: IndexMap<String, [f64; 2]>,
}

/// The linearised equations about the static equilibrium,
/// [M]{ẍ} + [C]{ẋ} + [K]{x} = {F}, x = q − q*: each matrix by rows, in
/// the order of `coordinates` (units: kg or kg·m² and their mixed
/// products for M, N·s/m … for C, N/m … for K, as the coordinates'
/// units give).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LinearizedReport {
    pub coordinates: Vec<String>,
    #[serde(rename = "M")]
    pub mass: Vec<Vec<f64>>,
    #[serde(rename = "C")]
    pub damping: Vec<Vec<f64>>,
    #[serde(rename = "K")]
    pub stiffness: Vec<Vec<f64>>,
}

/// `awp modes`: the linear modes about the static equilibrium.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModesReport {
    pub model: String,
    pub equilibrium_q: Named,
    /// M, C and K about the equilibrium (exact derivatives).
    pub linearized: LinearizedReport,
    pub undamped: Vec<UndampedReport>,
    pub damped: Vec<DampedReport>,
    pub stiffness_asymmetry: f64,
}

/// `awp inspect`: the equations' terms at one state.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct InspectReport {
    pub model: String,
    pub coordinates: Vec<String>,
    /// Time (s).
    pub t: f64,
    pub q: Vec<f64>,
    pub q_dot: Vec<f64>,
    /// The mass matrix M(q), by rows.
    #[serde(rename = "M")]
    pub mass: Vec<Vec<f64>>,
    /// h(q, q̇): gravity and velocity terms.
    pub h: Vec<f64>,
    /// The generalised forces of the elements.
    #[serde(rename = "Q")]
    pub forces: Vec<f64>,
    pub q_ddot: Vec<f64>,
    pub elements: Named,
}

/// One sweep case's result row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseRow {
    pub case: usize,
    /// The varied parameters' values, in the sweep file's order.
    pub values: Vec<f64>,
    /// `ok`, or the error that stopped the case.
    pub status: String,
    /// Summary figures by name (empty for a failed case).
    pub figures: IndexMap<String, f64>,
}

impl CaseRow {
    /// The status of a case that ran.
    pub const OK: &'static str = "ok";

    pub fn is_ok(&self) -> bool {
        self.status == CaseRow::OK
    }
}

/// A whole sweep's (or shard's) results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepResults {
    pub parameters: Vec<String>,
    pub total_cases: usize,
    /// Of the sweep file, its base scenario with its parameters, and the
    /// awp version: shards merge only with their own kind.
    #[serde(default)]
    pub fingerprint: String,
    pub rows: Vec<CaseRow>,
}

impl SweepResults {
    /// The figure names (from the first successful row).
    pub fn figure_names(&self) -> Vec<String> {
        self.rows
            .iter()
            .find(|r| r.is_ok())
            .map(|r| r.figures.keys().cloned().collect())
            .unwrap_or_default()
    }

    /// One row per case: case, the parameters, status, the figures.
    pub fn to_csv(&self) -> String {
        let figs = self.figure_names();
        let mut s = String::from("case,");
        s.push_str(&self.parameters.join(","));
        s.push_str(",status,");
        s.push_str(&figs.join(","));
        s.push('\n');
        for r in &self.rows {
            let mut cells: Vec<String> = vec![r.case.to_string()];
            cells.extend(r.values.iter().map(|v| csv_number(*v)));
            let status = if r.status.contains(',') || r.status.contains('"') {
                format!("\"{}\"", r.status.replace('"', "\"\""))
            } else {
                r.status.clone()
            };
            cells.push(status);
            for f in &figs {
                cells.push(r.figures.get(f).map(|v| csv_number(*v)).unwrap_or_default());
            }
            s.push_str(&cells.join(","));
            s.push('\n');
        }
        s
    }

    /// Joins shards: every case once, in case order.
    pub fn merge(parts: Vec<SweepResults>) -> Result<SweepResults, AppError> {
        let Some(first) = parts.first() else {
            return Err(app_err!("nothing to merge"));
        };
        let parameters = first.parameters.clone();
        let total = first.total_cases;
        let fingerprint = first.fingerprint.clone();
        let mut rows = Vec::new();
        for p in &parts {
            if p.parameters != parameters || p.total_cases != total || p.fingerprint != fingerprint
            {
                return Err(app_err!(
                    "the shards are of different sweeps (their sweep file, base scenario, parameters, case counts or awp version differ)"
                ));
            }
            rows.extend(p.rows.iter().cloned());
        }
        rows.sort_by_key(|r| r.case);
        if let Some(w) = rows.windows(2).find(|w| w[0].case == w[1].case) {
            return Err(app_err!("case {} appears in two shards", w[0].case));
        }
        check_complete(&rows, total)?;
        Ok(SweepResults {
            parameters,
            total_cases: total,
            fingerprint,
            rows,
        })
    }
}

/// Every case 0 … total − 1 among the sorted, distinct `rows`.
fn check_complete(rows: &[CaseRow], total: usize) -> Result<(), AppError> {
    if rows.len() == total && rows.iter().enumerate().all(|(i, r)| r.case == i) {
        return Ok(());
    }
    if let Some(r) = rows.iter().find(|r| r.case >= total) {
        return Err(app_err!(
            "case {} is beyond the sweep's {total} cases",
            r.case
        ));
    }
    let present: std::collections::BTreeSet<usize> = rows.iter().map(|r| r.case).collect();
    let missing: Vec<String> = (0..total)
        .filter(|c| !present.contains(c))
        .take(5)
        .map(|c| c.to_string())
        .collect();
    Err(app_err!(
        "the shards hold {} of the sweep's {total} cases; missing are cases {}{} (a shard is missing?)",
        rows.len(),
        missing.join(", "),
        if total - rows.len() > missing.len() { ", …" } else { "" }
    ))
}

//! The command line's printouts: readable tables of the typed reports,
//! the model listing, the equations and a run's one-paragraph summary.
//! Each function returns the text; the caller prints it.

use std::fmt::Write;

use crate::compare::{grade, Comparison};
use crate::error::printable;
use crate::fatigue::{slope_key, Options as FatigueOptions, Spectra};
use crate::loadcases::Envelope;
use crate::report::{
    EquilibriumReport, MassPropertiesReport, MassReport, ModesReport, Named, SimOutput,
};
use crate::runner::ModelInfo;

/// `x` to one decimal; a value that rounds to zero shows as 0.0 (a tyre
/// force of −1e-6 N at a located lift-off is zero to the accuracy).
fn one_decimal(x: f64) -> String {
    let s = format!("{x:.1}");
    if s == "-0.0" {
        "0.0".into()
    } else {
        s
    }
}

/// `x`, or `or` where JSON would have had no number (NaN, ±∞).
fn shown(x: f64, or: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        or
    }
}

/// `awp models`: every model's description, coordinates with units,
/// bodies, joints, markers and parameters.
pub fn models(models: &[ModelInfo]) -> String {
    let mut s = String::new();
    for m in models {
        let _ = writeln!(s, "{}", m.name);
        for line in m.description.lines() {
            let _ = writeln!(s, "    {line}");
        }
        let coords: Vec<String> = m
            .coordinates
            .iter()
            .zip(&m.coordinate_units)
            .map(|(c, u)| format!("{c} ({u})"))
            .collect();
        let _ = writeln!(s, "  coordinates: {}", coords.join(", "));
        let _ = writeln!(s, "  bodies:      {}", m.bodies.join(", "));
        let _ = writeln!(s, "  joints:      {}", m.joints.join(", "));
        let _ = writeln!(s, "  markers:     {}", m.markers.join(", "));
        let _ = writeln!(s, "  parameters:  {}", m.parameters.join(", "));
    }
    s
}

/// `awp equations`: the derived equations, then the operation count of
/// every generated function.
pub fn equations(m: &ModelInfo) -> String {
    let mut s = m.equations_text.to_string();
    let _ = writeln!(s, "\nOperation counts of the generated functions:");
    for o in m.op_counts {
        let _ = writeln!(
            s,
            "  {:36} {:5} ops ({} add, {} mul, {} div, {} trig)",
            o.function,
            o.ops.total(),
            o.ops.add,
            o.ops.mul,
            o.ops.div,
            o.ops.trig
        );
    }
    s
}

/// After `awp simulate`: the run's statistics and each tyre's extremes.
pub fn run(sim: &SimOutput) -> String {
    let summary = &sim.summary;
    let stats = &summary.run.statistics;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {} rows, {} steps ({} rejected), {} right-hand-side evaluations, {} events, {:.4} s wall ({:.4} s computing, {:.4} s writing rows)",
        summary.model,
        summary.output_rows,
        stats.steps,
        stats.rejected_steps,
        stats.rhs_evaluations,
        stats.events,
        shown(summary.run.wall_time_s, 0.0),
        shown(summary.run.compute_time_s, 0.0),
        shown(summary.run.write_time_s, 0.0)
    );
    for tyre in &summary.layout.tyres {
        let c = summary.run.channels.get(tyre);
        let field = |f: fn(&awp_runtime::results::ChannelSummary) -> f64| {
            c.map(f).map_or(f64::NAN, |x| shown(x, f64::NAN))
        };
        let _ = writeln!(
            s,
            "  {tyre}: min {} N at {:.4} s, max {} N at {:.4} s",
            one_decimal(field(|c| c.min)),
            field(|c| c.t_min),
            one_decimal(field(|c| c.max)),
            field(|c| c.t_max)
        );
    }
    if let Some(st) = &summary.run.stability {
        let _ = write!(
            s,
            "  stability margin: min {:.4} m at {:.4} s (edge {}–{})",
            st.min_margin, st.t_min, st.edge[0], st.edge[1]
        );
        if let Some(f) = st.min_wheel_load_fraction {
            let _ = write!(s, "; least tyre load {f:.3} of a quarter of the weight");
        }
        if st.unsupported_rows > 0 {
            let _ = write!(
                s,
                "; {} rows with no tyre loaded (no margin)",
                st.unsupported_rows
            );
        }
        let _ = writeln!(s);
    }
    s
}

/// `awp equilibrium --table`.
pub fn equilibrium(r: &EquilibriumReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Static equilibrium of `{}` ({} Newton iterations, residual {:.2e})",
        r.model,
        r.iterations,
        shown(r.residual, 0.0)
    );
    if !r.wheels_off_ground.is_empty() {
        let _ = writeln!(
            s,
            "  wheels off the ground: {}",
            r.wheels_off_ground.join(", ")
        );
    }
    if let Some(st) = &r.stability {
        let _ = writeln!(
            s,
            "  centre of pressure x {:.4} m, z {:.4} m; stability margin {:.4} m (edge {}–{}); least tyre load {:.3} of a quarter of the weight",
            st.cop_x, st.cop_z, st.stability_margin, st.edge[0], st.edge[1], st.min_wheel_load_fraction
        );
    }
    let _ = writeln!(s, "\n  coordinate        value");
    for (k, x) in &r.q {
        let _ = writeln!(s, "  {k:12} {:>14.6e}", shown(*x, f64::NAN));
    }
    let _ = writeln!(s, "\n  element           value");
    for (k, x) in &r.elements {
        let _ = writeln!(s, "  {k:12} {:>14.3}", shown(*x, f64::NAN));
    }
    for (j, comps) in &r.pin_reactions {
        let _ = writeln!(s, "\n  pin {j} (parent axes)");
        for (k, x) in comps {
            let _ = writeln!(s, "    {k:4} {:>14.3}", shown(*x, f64::NAN));
        }
    }
    s
}

/// `awp modes --table`.
pub fn modes(r: &ModesReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Linear modes of `{}` about its static equilibrium",
        r.model
    );
    let _ = writeln!(
        s,
        "\n  undamped   f (Hz)     mostly (share of kinetic energy)   shape"
    );
    for (i, m) in r.undamped.iter().enumerate() {
        let shape: Vec<String> = m
            .shape
            .iter()
            .map(|(k, x)| format!("{k} {:+.3}", shown(*x, 0.0)))
            .collect();
        let f = match m.frequency_hz {
            _ if m.zero_stiffness => "  zero stiffness".to_string(),
            Some(f) => format!("{:>10.4}", shown(f, 0.0)),
            None => format!("  unstable (ω² = {:.3e} 1/s²)", m.omega_squared),
        };
        let share = |n: &Named, k: &str| n.get(k).copied().unwrap_or(f64::NAN) * 100.0;
        let mostly = format!(
            "{} {:.0} %, {} {:.0} %",
            m.dominant_coordinate,
            share(&m.kinetic_energy_share, &m.dominant_coordinate),
            m.dominant_body,
            share(&m.kinetic_energy_share_by_body, &m.dominant_body)
        );
        let _ = writeln!(
            s,
            "  {:>4}  {f}   {mostly:<33}  {}",
            i + 1,
            shape.join(", ")
        );
    }
    let _ = writeln!(s, "\n  damped    f_n (Hz)   f_d (Hz)   zeta");
    for (i, m) in r.damped.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:>4}  {:>10.4} {:>10.4} {:>8.4}",
            i + 1,
            shown(m.natural_frequency_hz, 0.0),
            shown(m.damped_frequency_hz, 0.0),
            shown(m.damping_ratio, 0.0)
        );
    }
    let l = &r.linearized;
    let _ = writeln!(
        s,
        "\n  linearised about the equilibrium: [M]{{x''}} + [C]{{x'}} + [K]{{x}} = {{F}}, x = ({})",
        l.coordinates.join(", ")
    );
    for (name, m) in [("M", &l.mass), ("C", &l.damping), ("K", &l.stiffness)] {
        for (i, row) in m.iter().enumerate() {
            let cells: Vec<String> = row
                .iter()
                .map(|v| format!("{:>12.5e}", shown(*v + 0.0, 0.0)))
                .collect();
            let label = if i == 0 { name } else { "" };
            let _ = writeln!(s, "  {label:>3} [{} ]", cells.join(" "));
        }
    }
    s
}

/// A metric to three significant digits, or `–` where it is undefined.
fn metric(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |v| format!("{v:.3e}"))
}

/// A score in [0, 1] to three decimals, or `–`.
fn score(x: Option<f64>) -> String {
    x.map_or("–".to_string(), |v| format!("{v:.3}"))
}

/// `awp compare`: a line per channel, worst first.
pub fn comparison(c: &Comparison, run: &str, reference: &str) -> String {
    let mut s = String::new();
    let rate = c.rating_rate_hz().unwrap_or(0.0);
    let _ = writeln!(
        s,
        "{run} against {reference} (ISO/TS 18571 rated at {rate} Hz)"
    );
    let width = c
        .channels
        .keys()
        .map(|k| k.chars().count())
        .max()
        .unwrap_or(7)
        .max(7);
    let _ = writeln!(
        s,
        "{:<width$}  {:>9}  {:>10}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:<9}  {:>11}  {:>11}",
        "channel", "samples", "NRMSE", "R²", "S-G C", "corr.", "phase", "magn.", "slope", "rating", "grade", "max run", "max ref."
    );
    for (name, x) in &c.channels {
        let iso = Some(&x.iso18571);
        let _ = writeln!(
            s,
            "{name:<width$}  {:>9}  {:>10}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:>6}  {:<9}  {:>11.4e}  {:>11.4e}",
            x.samples,
            metric(x.nrmse),
            score(x.r2),
            score(x.sprague_geers.as_ref().map(|g| g.combined)),
            score(iso.map(|r| r.corridor)),
            score(iso.map(|r| r.phase)),
            score(iso.map(|r| r.magnitude)),
            score(iso.map(|r| r.slope)),
            score(iso.map(|r| r.rating)),
            iso.map_or("–", |r| grade(r.rating)),
            x.peak.max.run.value,
            x.peak.max.reference.value,
        );
    }
    s
}

/// `awp fatigue`: a line per channel, its cycles, largest range and DELs.
pub fn fatigue(f: &Spectra, origin: &str, options: &FatigueOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{origin}: rainflow cycles (ASTM E1049-85), damage-equivalent loads at N_eq = {}",
        options.equivalent_cycles
    );
    let width = f
        .channels
        .keys()
        .map(|k| k.chars().count())
        .max()
        .unwrap_or(7)
        .max(7);
    let mut head = format!(
        "{:<width$}  {:>8}  {:>9}  {:>11}",
        "channel", "turning", "cycles", "max range"
    );
    for m in &options.slopes {
        let _ = write!(head, "  {:>11}", format!("DEL m={}", slope_key(*m)));
    }
    let _ = writeln!(s, "{head}");
    for (name, c) in &f.channels {
        let mut line = format!(
            "{name:<width$}  {:>8}  {:>9}  {:>11.4e}",
            c.turning_points, c.total_cycles, c.max_range
        );
        for v in c.del.values() {
            let _ = write!(line, "  {v:>11.4e}");
        }
        let _ = writeln!(s, "{line}");
    }
    s
}

/// `awp loadcases`: every channel's envelope with its governing cases.
pub fn envelope(e: &Envelope, cases: usize, failed: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "envelope of {} load cases ({failed} failed)", cases);
    let width = e
        .channels
        .keys()
        .map(|k| k.chars().count())
        .max()
        .unwrap_or(7)
        .max(7);
    let case_width = e
        .channels
        .values()
        .flat_map(|c| [c.max.case.chars().count(), c.min.case.chars().count()])
        .max()
        .unwrap_or(4)
        .max(4);
    let _ = writeln!(
        s,
        "{:<width$}  {:>12}  {:<case_width$}  {:>8}  {:>12}  {:<case_width$}  {:>8}",
        "channel", "max", "case", "t (s)", "min", "case", "t (s)"
    );
    for (name, c) in &e.channels {
        let _ = writeln!(
            s,
            "{name:<width$}  {:>12.5e}  {:<case_width$}  {:>8.4}  {:>12.5e}  {:<case_width$}  {:>8.4}",
            c.max.value,
            printable(&c.max.case),
            c.max.t,
            c.min.value,
            printable(&c.min.case),
            c.min.t
        );
    }
    s
}

/// One rigid body's line: mass, CoG, the inertia's diagonal and
/// products.
fn mass_line(s: &mut String, name: &str, m: &MassReport) {
    let i = &m.inertia;
    let _ = writeln!(
        s,
        "  {name:<16} {:>11.3}  [{:>8.4}, {:>8.4}, {:>8.4}]  [{:>10.3}, {:>10.3}, {:>10.3} | {:>9.3}, {:>9.3}, {:>9.3}]",
        m.mass, m.cog[0], m.cog[1], m.cog[2], i[0][0], i[1][1], i[2][2], i[0][1], i[0][2], i[1][2]
    );
}

/// `awp mass-properties --table`.
pub fn mass_properties(r: &MassPropertiesReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Mass properties of `{}` at the design pose (q = 0), ground axes",
        r.model
    );
    let _ = writeln!(
        s,
        "  {:<16} {:>11}  {:^32}  {:^36} | {:^31}",
        "", "mass (kg)", "CoG (m)", "Ixx, Iyy, Izz (kg·m²)", "Ixy, Ixz, Iyz"
    );
    for (name, b) in &r.bodies {
        mass_line(&mut s, name, &b.combined);
        for (part, m) in &b.parts {
            mass_line(&mut s, &format!("  {part}"), m);
        }
    }
    mass_line(&mut s, "machine", &r.machine);
    s
}

#[cfg(test)]
mod tests {
    use super::one_decimal;

    #[test]
    fn a_value_that_rounds_to_zero_shows_without_a_sign() {
        assert_eq!(one_decimal(-9.0e-7), "0.0");
        assert_eq!(one_decimal(-0.0), "0.0");
        assert_eq!(one_decimal(-0.06), "-0.1");
        assert_eq!(one_decimal(69055.1019), "69055.1");
    }
}

//! Putting a system together: parameters → force elements → road →
//! `System`. The one module of the command line that knows how the
//! runtime builds a system, which elements are tyres and what unit an
//! element's channel has.

use std::sync::Arc;

use awp_runtime::road::{Profile, ProfileSpec, Road, Side, TimeHistory, WheelInput};
use awp_runtime::{InvalidParameters, Machine, SetupError, System, Wheel, Workspace};

use crate::app_err;
use crate::error::{abbreviated, AppError};
use crate::files::from_value;
use crate::report::Named;
use crate::scenario::{Input, Scenario, WheelSpec};

/// One line per refused parameter, each naming the file.
fn parameter_error(origin: &str, e: &InvalidParameters) -> AppError {
    let lines: Vec<String> =
        e.0.iter()
            .map(|i| format!("{origin}: parameter `{}`: {}", i.parameter, i.problem))
            .collect();
    AppError(lines.join("\n"))
}

fn setup_error(origin: &str, e: SetupError) -> AppError {
    match e {
        SetupError::InvalidParameters(e) => parameter_error(origin, &e),
        e => app_err!("{origin}: {e}"),
    }
}

/// The machine with the parameters of `json` on flat ground; the runtime
/// validates the parameters (once).
fn machine_system<M: Machine<N>, const N: usize>(
    json: &serde_json::Value,
    origin: &str,
) -> Result<System<M, N>, AppError> {
    let p: M::Params = from_value(json, origin)?;
    System::for_machine(p).map_err(|e| setup_error(origin, e))
}

/// The tyres' force channels (N), in wheel order.
pub fn tyre_channels(wheels: &[Wheel]) -> Vec<String> {
    wheels.iter().map(|w| w.channel.clone()).collect()
}

/// The channels of the elements other than the tyres, with their units:
/// `N·m` for an element acting on an angle, else `N`.
pub fn element_units<M: Machine<N>, const N: usize>(sys: &System<M, N>) -> Vec<(String, String)> {
    sys.other_elements()
        .iter()
        .map(|e| {
            let unit = match e.coordinate() {
                Some(c) if M::COORDINATE_UNITS[c] == "rad" => "N·m",
                _ => "N",
            };
            (e.channel().to_string(), unit.to_string())
        })
        .collect()
}

/// What each element other than the tyres acts on, by channel, from the
/// model: a joint's coordinate (`pin_f: sm–fa`), or the bodies of its
/// markers (`on sm, fa`).
pub fn element_bodies<M: Machine<N>, const N: usize>(sys: &System<M, N>) -> Vec<(String, String)> {
    sys.other_elements()
        .iter()
        .map(|e| {
            (
                e.channel().to_string(),
                acts_on::<M, N>(e.coordinate(), &e.markers()),
            )
        })
        .collect()
}

/// A joint (by its angle `coordinate`) or the bodies of `markers`, for a
/// figure's legend.
fn acts_on<M: Machine<N>, const N: usize>(coordinate: Option<usize>, markers: &[usize]) -> String {
    if let Some(j) = coordinate.and_then(|c| M::JOINTS.iter().find(|j| j.coordinate == c)) {
        return format!("{}: {}–{}", j.name, M::BODIES[j.parent], M::BODIES[j.child]);
    }
    if let Some(c) = coordinate {
        return format!("on {}", M::COORDINATES[c]);
    }
    let mut bodies: Vec<&str> = Vec::new();
    for &m in markers {
        let body = M::MARKER_BODIES[m].map_or("ground", |b| M::BODIES[b]);
        if !bodies.contains(&body) {
            bodies.push(body);
        }
    }
    match bodies.is_empty() {
        true => String::new(),
        false => format!("on {}", bodies.join(", ")),
    }
}

/// Every element's last evaluated value (N or N·m) by channel.
pub fn element_values<M: Machine<N>, const N: usize>(
    sys: &System<M, N>,
    ws: &Workspace<N>,
) -> Named {
    sys.elements
        .iter()
        .zip(&ws.evaluations)
        .map(|(e, ev)| (e.channel().to_string(), ev.value))
        .collect()
}

/// The fastest driving speed taken (m/s, 360 km/h): non-physical beyond.
pub const MAX_SPEED: f64 = 100.0;

/// The scenario's road under `wheels`: each side's profile at each wheel's
/// station, and the per-wheel time histories.
fn build_road(s: &Scenario, wheels: &[Wheel]) -> Result<Road, AppError> {
    let origin = s.path.display();
    let load = |spec: &ProfileSpec, side: &str| {
        spec.load(&s.base)
            .map(Arc::new)
            .map_err(|e| app_err!("{origin}: at `road.{side}`: {e}"))
    };
    let left = load(&s.file.road.left, "left")?;
    let right = load(&s.file.road.right, "right")?;
    let speed = s.file.speed;
    if !speed.is_finite() {
        return Err(app_err!("{origin}: at `speed`: must be a finite number"));
    }
    if speed.abs() > MAX_SPEED {
        return Err(app_err!(
            "{origin}: at `speed`: {} m/s is faster than the {MAX_SPEED} m/s any work platform drives (a road feature would pass between two steps unseen)",
            awp_runtime::results::csv_number(speed)
        ));
    }
    for (side, profile) in [(Side::Left, &left), (Side::Right, &right)] {
        check_reach(s, wheels, side, profile)?;
    }
    let mut road = Road::driven(wheels.iter().map(|w| (w.side, w.x)), left, right, speed);
    for (name, spec) in &s.file.road.wheels {
        let Some(wheel) = wheels.iter().position(|w| &w.channel == name) else {
            return Err(app_err!(
                "{origin}: at `road.wheels.{name}`: no tyre `{name}`; the tyres are {}",
                tyre_channels(wheels).join(", ")
            ));
        };
        match spec {
            WheelSpec::TimeHistory { file } => {
                let h = TimeHistory::load(&s.base.join(file))
                    .map_err(|e| app_err!("{origin}: at `road.wheels.{name}`: {e}"))?;
                let (_, last) = h.span();
                if last < s.file.t_end {
                    return Err(app_err!(
                        "{origin}: at `road.wheels.{name}`: {} ends at t = {last} s, before the run's end t_end = {} s; extend it or shorten the run",
                        file.display(),
                        s.file.t_end
                    ));
                }
                road.wheels[wheel] = WheelInput::History(Arc::new(h));
            }
        }
    }
    Ok(road)
}

/// That a sampled profile (measured, ISO 8608) reaches as far along the
/// road as the wheels on its side travel by t_end: beyond its end it
/// would hold its last height.
fn check_reach(
    s: &Scenario,
    wheels: &[Wheel],
    side: Side,
    profile: &Profile,
) -> Result<(), AppError> {
    let Some((_, end)) = profile.domain() else {
        return Ok(());
    };
    let travel = s.file.speed * s.file.t_end;
    // Wheels driven by their own time history do not run on it.
    let needed = wheels
        .iter()
        .filter(|w| w.side == side && !s.file.road.wheels.contains_key(&w.channel))
        .map(|w| w.x + travel.max(0.0));
    match needed.fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x)))) {
        Some(far) if far > end => Err(app_err!(
            "{}: at `road.{}`: the profile ends at ξ = {end} m, but the wheels on this side reach ξ = {far} m by t_end = {} s; extend it or shorten the run",
            s.path.display(),
            if side == Side::Left { "left" } else { "right" },
            s.file.t_end
        )),
        _ => Ok(()),
    }
}

/// The system of a scenario (its road) or of a parameter file (flat road).
pub fn system_for<M: Machine<N>, const N: usize>(input: &Input) -> Result<System<M, N>, AppError> {
    match input {
        Input::Scenario(s) => scenario_system(s),
        Input::Parameters {
            origin, parameters, ..
        } => machine_system(parameters, origin),
    }
}

/// The system of a scenario, on its road.
pub fn scenario_system<M: Machine<N>, const N: usize>(
    s: &Scenario,
) -> Result<System<M, N>, AppError> {
    if let Some(serde_json::Value::String(m)) = s.parameters.get("model") {
        if m != M::NAME {
            return Err(app_err!(
                "{}: parameters of model `{}`, but {} simulates `{}`",
                s.parameters_origin,
                abbreviated(m),
                s.path.display(),
                M::NAME
            ));
        }
    }
    let sys = machine_system::<M, N>(&s.parameters, &s.parameters_origin)?;
    let road = build_road(s, &sys.wheels)?;
    sys.with_road(road)
        .map_err(|e| setup_error(&s.path.display().to_string(), e))
}

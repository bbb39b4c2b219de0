//! Putting a system together: parameters → force elements → road →
//! `System`. The one module of the command line that knows how the
//! runtime builds a system, which elements are tyres and what unit an
//! element's channel has.

use std::sync::Arc;

use awp_runtime::elements::Element;
use awp_runtime::road::{ProfileSpec, Road, TimeHistory, WheelInput};
use awp_runtime::{InvalidParameters, Machine, System, Workspace};

use crate::app_err;
use crate::error::AppError;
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

fn params_and_elements<M: Machine<N>, const N: usize>(
    json: &serde_json::Value,
    origin: &str,
) -> Result<(M::Params, Vec<Element>), AppError> {
    let p: M::Params = from_value(json, origin)?;
    M::validate(&p).map_err(|e| parameter_error(origin, &e))?;
    let elements = M::elements(&p).map_err(|e| parameter_error(origin, &e))?;
    Ok((p, elements))
}

/// The tyres' force channels (N), in element order.
pub fn tyre_channels(elements: &[Element]) -> Vec<String> {
    elements
        .iter()
        .filter(|e| matches!(e, Element::Tyre(_)))
        .map(|e| e.channel().to_string())
        .collect()
}

/// The other elements' channels with their units: `N·m` for an element
/// acting on an angle, else `N`.
pub fn element_units<M: Machine<N>, const N: usize>(elements: &[Element]) -> Vec<(String, String)> {
    elements
        .iter()
        .filter(|e| !matches!(e, Element::Tyre(_)))
        .map(|e| {
            let unit = match e.coordinate() {
                Some(c) if M::COORDINATE_UNITS[c] == "rad" => "N·m",
                _ => "N",
            };
            (e.channel().to_string(), unit.to_string())
        })
        .collect()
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

fn build_road(s: &Scenario, elements: &[Element]) -> Result<Road, AppError> {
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
    let mut road = Road::for_tyres(elements, left, right, speed);
    for (name, spec) in &s.file.road.wheels {
        let Some(wheel) = elements.iter().find_map(|e| match e {
            Element::Tyre(t) if &t.channel == name => Some(t.wheel),
            _ => None,
        }) else {
            return Err(app_err!(
                "{origin}: at `road.wheels.{name}`: no tyre `{name}`; the tyres are {}",
                tyre_channels(elements).join(", ")
            ));
        };
        match spec {
            WheelSpec::TimeHistory { file } => {
                let h = TimeHistory::load(&s.base.join(file)).map_err(AppError)?;
                road.wheels[wheel] = WheelInput::History(Arc::new(h));
            }
        }
    }
    Ok(road)
}

/// The system of a scenario (its road) or of a parameter file (flat road).
pub fn system_for<M: Machine<N>, const N: usize>(input: &Input) -> Result<System<M, N>, AppError> {
    match input {
        Input::Scenario(s) => scenario_system(s),
        Input::Parameters {
            path, parameters, ..
        } => {
            let origin = path.display().to_string();
            let (p, elements) = params_and_elements::<M, N>(parameters, &origin)?;
            let n = tyre_channels(&elements).len();
            System::new(p, elements, Road::flat(n)).map_err(|e| app_err!("{origin}: {e}"))
        }
    }
}

/// The system of a scenario, on its road.
pub fn scenario_system<M: Machine<N>, const N: usize>(
    s: &Scenario,
) -> Result<System<M, N>, AppError> {
    let (p, elements) = params_and_elements::<M, N>(&s.parameters, &s.parameters_origin)?;
    let road = build_road(s, &elements)?;
    System::new(p, elements, road).map_err(|e| app_err!("{}: {e}", s.path.display()))
}

//! The compiled-in models, by name, for the command line.

use awp_runtime::{FunctionOps, Model};

use crate::app::runner::{Entry, Runner};
use crate::app::AppError;

/// What the command line can tell about a model without knowing its type.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub name: &'static str,
    pub description: &'static str,
    pub coordinates: Vec<&'static str>,
    pub coordinate_units: Vec<&'static str>,
    pub bodies: &'static [&'static str],
    pub markers: &'static [&'static str],
    pub joints: Vec<&'static str>,
    pub parameters: &'static [&'static str],
    pub equations_text: &'static str,
    pub equations_latex: &'static str,
    pub op_counts: &'static [FunctionOps],
}

/// The description of model `M`.
pub fn info<M: Model<N>, const N: usize>() -> ModelInfo {
    ModelInfo {
        name: M::NAME,
        description: M::DESCRIPTION,
        coordinates: M::COORDINATES.to_vec(),
        coordinate_units: M::COORDINATE_UNITS.to_vec(),
        bodies: M::BODIES,
        markers: M::MARKERS,
        joints: M::JOINTS.iter().map(|j| j.name).collect(),
        parameters: M::PARAMETERS,
        equations_text: M::EQUATIONS_TEXT,
        equations_latex: M::EQUATIONS_LATEX,
        op_counts: M::OP_COUNTS,
    }
}

/// Every model compiled into this build. To add a machine variant, add
/// its line here.
pub fn runners() -> Vec<Box<dyn Runner>> {
    vec![
        Box::new(Entry::<crate::MediumAwp, 5>::default()),
        Box::new(Entry::<crate::MediumAwpCylinders, 5>::default()),
        Box::new(Entry::<crate::CompactAwp, 4>::default()),
    ]
}

/// Every model's description.
pub fn all() -> Vec<ModelInfo> {
    runners().iter().map(|r| r.info()).collect()
}

/// A model by name, or an error listing the known ones.
pub fn find(name: &str) -> Result<Box<dyn Runner>, AppError> {
    let runners = runners();
    let names: Vec<&str> = runners.iter().map(|r| r.info().name).collect();
    let names = names.join(", ");
    runners
        .into_iter()
        .find(|r| r.info().name == name)
        .ok_or_else(|| {
            AppError(format!(
                "unknown model `{name}`; the known models are: {names}"
            ))
        })
}

//! The compiled-in models, by name, for the command line.

use awp_runtime::{Model, OpCount};

/// What the command line can tell about a model without knowing its type.
#[derive(Clone, Debug)]
pub struct ModelInfo {
    pub name: &'static str,
    pub description: &'static str,
    pub coordinates: Vec<&'static str>,
    pub bodies: &'static [&'static str],
    pub markers: &'static [&'static str],
    pub joints: Vec<&'static str>,
    pub parameters: &'static [&'static str],
    pub equations_text: &'static str,
    pub equations_latex: &'static str,
    pub op_counts: &'static [OpCount],
}

fn info<M: Model<N>, const N: usize>() -> ModelInfo {
    ModelInfo {
        name: M::NAME,
        description: M::DESCRIPTION,
        coordinates: M::COORDINATES.to_vec(),
        bodies: M::BODIES,
        markers: M::MARKERS,
        joints: M::JOINTS.iter().map(|j| j.name).collect(),
        parameters: M::PARAMETERS,
        equations_text: M::EQUATIONS_TEXT,
        equations_latex: M::EQUATIONS_LATEX,
        op_counts: M::OP_COUNTS,
    }
}

/// Every model compiled into this build.
pub fn all() -> Vec<ModelInfo> {
    vec![info::<crate::MediumAwp, 5>()]
}

/// A model by name, or an error listing the known ones.
pub fn find(name: &str) -> Result<ModelInfo, String> {
    let models = all();
    let names: Vec<&str> = models.iter().map(|m| m.name).collect();
    models
        .iter()
        .find(|m| m.name == name)
        .cloned()
        .ok_or_else(|| {
            format!(
                "unknown model `{name}`; the known models are: {}",
                names.join(", ")
            )
        })
}

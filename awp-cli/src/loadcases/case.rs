//! One load case's outcome.

use awp_runtime::results::ChannelSummary;
use indexmap::IndexMap;
use serde::Serialize;

/// One case's outcome.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CaseResult {
    pub name: String,
    /// `ok`, or the error that stopped it.
    pub status: String,
    /// The sweep's figures (and DELs).
    pub figures: IndexMap<String, f64>,
    /// Extremes of the force and moment channels (tyres, elements, pins).
    #[serde(skip)]
    pub extremes: IndexMap<String, ChannelSummary>,
    /// The pin component channels among them.
    #[serde(skip)]
    pub pins: Vec<String>,
    /// The run's warnings (a tyre deflected beyond its radius…).
    pub warnings: Vec<String>,
}

//! `awp-cli`: the command line of awp (the `awp` binary), usable as a
//! library by tests. Layered bottom to top, each module using only those
//! above it in this list:
//!
//! * [`error`] — [`AppError`], one message for the user;
//! * [`files`] — reading JSON (errors naming file, line and column or JSON
//!   path) and CSV files (line by line);
//! * [`extends`] — parameter files that start from another;
//! * [`output`] — writing a set of result files all or nothing, undone on
//!   a signal;
//! * [`report`] — the typed results (`summary.json`, the equilibrium,
//!   modes and inspect reports, sweep rows), serialised only at the edge;
//! * [`saved`] — a results folder read back, checked against its summary;
//! * [`table`] — a time series read whole (a results folder or a CSV
//!   whose first column is the time), checked;
//! * [`scenario`] — scenario, parameter and state files as typed values;
//! * [`machine`] — parameters → force elements → road → `System`: the one
//!   place that knows how a system is put together;
//! * [`runner`] — any compiled-in model behind a trait object, and the
//!   models by name;
//! * [`traces`] — the lines a plot draws, in bounded memory;
//! * [`plot`], [`sweep`] — PNG figures; parameter sweeps in parallel;
//! * [`compare`] — a run against a reference: peaks, RMSE, NRMSE, R²,
//!   Sprague–Geers, the ISO/TS 18571 rating, overlay figures;
//! * [`fatigue`] — rainflow cycles (ASTM E1049), range histograms and
//!   damage-equivalent loads of a time series;
//! * [`loadcases`] — named overrides of a base scenario run in parallel,
//!   and the envelope of their loads;
//! * [`progress`] — progress bars on a terminal;
//! * [`tables`] — the printouts: tables of the reports, the model listing.
//!
//! The commands themselves are in `main.rs`.

pub mod compare;
pub mod error;
pub mod extends;
pub mod fatigue;
pub mod files;
pub mod loadcases;
pub mod machine;
pub mod output;
pub mod plot;
pub mod progress;
pub mod report;
pub mod runner;
pub mod saved;
pub mod scenario;
pub mod sweep;
pub mod sweep_accuracy;
pub mod table;
pub mod tables;
pub mod traces;

pub use error::AppError;

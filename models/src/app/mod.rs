//! The command line's machinery, usable as a library: scenario files,
//! running any compiled-in model, plots and result files.

pub mod output;
pub mod plot;
pub mod runner;
pub mod scenario;
pub mod sweep;

/// An error for the user: one clear message.
#[derive(Debug, Clone, PartialEq)]
pub struct AppError(pub String);

impl std::fmt::Display for AppError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for AppError {}

impl AppError {
    pub fn new(msg: impl Into<String>) -> AppError {
        AppError(msg.into())
    }
}

/// `Err(AppError(...))` from a format string.
#[macro_export]
macro_rules! app_err {
    ($($t:tt)*) => { $crate::app::AppError(format!($($t)*)) };
}

//! The command line's one error type: a message for the user.

/// An error for the user: one clear message (possibly several lines, one
/// per problem).
#[derive(Debug, Clone, PartialEq)]
pub struct AppError(pub String);

impl std::fmt::Display for AppError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for AppError {}

/// `AppError(format!(...))`.
#[macro_export]
macro_rules! app_err {
    ($($t:tt)*) => { $crate::error::AppError(format!($($t)*)) };
}

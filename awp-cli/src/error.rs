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

/// Names longer than this are shortened in messages.
const MAX_ECHOED_NAME: usize = 60;

/// `name`, or its start and its length when it is too long to echo in a
/// message.
pub fn abbreviated(name: &str) -> String {
    if name.chars().count() <= MAX_ECHOED_NAME {
        name.to_string()
    } else {
        let start: String = name.chars().take(MAX_ECHOED_NAME).collect();
        format!("{start}… ({} characters)", name.chars().count())
    }
}

/// A name for a table row or a picture: control characters (a newline in
/// a case name) as spaces.
pub fn printable(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_control() { ' ' } else { c })
        .collect()
}

/// A list of names for a message, cut after the first few.
pub fn abbreviated_list(names: &[&str]) -> String {
    const SHOWN: usize = 8;
    let mut s = names
        .iter()
        .take(SHOWN)
        .map(|n| format!("`{}`", abbreviated(n)))
        .collect::<Vec<_>>()
        .join(", ");
    if names.len() > SHOWN {
        s.push_str(&format!(" and {} more", names.len() - SHOWN));
    }
    s
}

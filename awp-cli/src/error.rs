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

/// Words of a message longer than this (a 100,000-character key echoed
/// from a file) are shortened when it is printed.
const MAX_PRINTED_WORD: usize = 200;

/// A message as it goes to the terminal: what the files it quotes hold
/// cannot move the cursor, recolour, reorder or hide its text (control
/// characters but newlines and tabs, bidirectional overrides, zero-width
/// and byte-order marks escaped as `\u{…}`), and a very long word is
/// shortened to its start, its end and its length.
pub fn for_terminal(message: &str) -> String {
    let escaped: String = message
        .chars()
        .map(|c| match c {
            '\n' | '\t' => c.to_string(),
            c if c.is_control() || hides_text(c) => c.escape_unicode().to_string(),
            c => c.to_string(),
        })
        .collect();
    let words = escaped.split(' ').map(|word| {
        let n = word.chars().count();
        if n <= MAX_PRINTED_WORD {
            return word.to_string();
        }
        let start: String = word.chars().take(MAX_PRINTED_WORD / 2).collect();
        let end: String = word.chars().skip(n - 20).collect();
        format!("{start}…{end} ({n} characters)")
    });
    words.collect::<Vec<_>>().join(" ")
}

/// Format characters that change how text around them shows: the
/// bidirectional embeddings, overrides and isolates, zero-width spaces
/// and joiners, the byte-order mark.
fn hides_text(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}')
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_reach_the_terminal_escaped_and_shortened() {
        let cases = [
            (
                "at `a`: unknown\nfield\t`b`",
                "at `a`: unknown\nfield\t`b`".to_string(),
            ),
            ("key `\u{1b}[31mred`", "key `\\u{1b}[31mred`".to_string()),
            (
                "key `\u{202e}cba` `\u{feff}x` `a\0b`",
                "key `\\u{202e}cba` `\\u{feff}x` `a\\u{0}b`".to_string(),
            ),
            ("é ü 中文 ok", "é ü 中文 ok".to_string()),
        ];
        for (message, printed) in cases {
            assert_eq!(for_terminal(message), printed, "{message:?}");
        }
        let long = format!(
            "unknown field `{}`, expected one of `a`",
            "k".repeat(100_000)
        );
        let printed = for_terminal(&long);
        assert!(printed.len() < 300, "{} characters", printed.len());
        let word = format!(
            "`{}…{}`, (100003 characters)",
            "k".repeat(99),
            "k".repeat(18)
        );
        assert_eq!(printed, format!("unknown field {word} expected one of `a`"));
    }
}

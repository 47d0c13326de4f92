//! Names that become file or folder names: a name is never a path.

use super::OutputError;

/// The longest name accepted, in bytes (well under every file system's 255-byte limit, leaving
/// room for the suffixes neurotrack adds, such as `shard-I-of-N`).
pub const MAX_NAME_LEN: usize = 100;

/// Check that `name` (the value of the configuration field `field`, e.g. `name` of a sweep) can be
/// used as one file or folder name inside an output folder, and nothing more.
///
/// Refused: an empty name, a name longer than [`MAX_NAME_LEN`] bytes, a path separator (`/` or
/// `\`), a drive or stream separator (`:`), `..` anywhere, a leading `.` (hidden names, `.` and
/// `..`; neurotrack's own temporaries and lock are hidden), and control characters (including
/// NUL, newline and escape sequences). An absolute path is refused by the separator rule.
pub fn validate_name(field: &str, name: &str) -> Result<(), OutputError> {
    let rule = if name.is_empty() {
        Some("must not be empty".to_string())
    } else if name.len() > MAX_NAME_LEN {
        Some(format!(
            "must be at most {MAX_NAME_LEN} bytes long (it has {})",
            name.len()
        ))
    } else if name.contains(['/', '\\']) {
        Some("must not contain a path separator (`/` or `\\`): a name is not a path".into())
    } else if name.contains(':') {
        Some("must not contain `:`".into())
    } else if name.contains("..") {
        Some("must not contain `..`".into())
    } else if name.starts_with('.') {
        Some("must not start with `.`".into())
    } else if name.chars().any(char::is_control) {
        Some("must not contain control characters".into())
    } else {
        None
    };
    match rule {
        None => Ok(()),
        Some(rule) => Err(OutputError::InvalidName {
            field: field.to_string(),
            name: printable(name),
            rule,
        }),
    }
}

/// `s` with control characters escaped and truncated to 120 characters, for messages that echo
/// untrusted input.
pub fn printable(s: &str) -> String {
    const MAX: usize = 120;
    let mut out: String = s.chars().take(MAX).flat_map(char::escape_debug).collect();
    if s.chars().count() > MAX {
        out.push_str("...");
    }
    out
}

/// The longest line [`printable_text`] keeps, in characters.
pub const MAX_ECHO_LINE: usize = 200;
/// The most lines [`printable_text`] keeps.
pub const MAX_ECHO_LINES: usize = 20;

/// A multi-line message that may echo untrusted input (a parser's error quoting the file, a path,
/// a name), made safe for a terminal: every control character but the line feed is escaped
/// (ANSI escapes, NUL, carriage returns), each line is cut to [`MAX_ECHO_LINE`] characters and
/// the text to [`MAX_ECHO_LINES`] lines, each cut marked with `...`.
pub fn printable_text(s: &str) -> String {
    let mut out = String::with_capacity(s.len().min(MAX_ECHO_LINE * MAX_ECHO_LINES));
    for (k, line) in s.split('\n').enumerate() {
        if k == MAX_ECHO_LINES {
            out.push_str("\n...");
            break;
        }
        if k > 0 {
            out.push('\n');
        }
        for (n, c) in line.chars().enumerate() {
            if n == MAX_ECHO_LINE {
                out.push_str("...");
                break;
            }
            if c.is_control() {
                out.extend(c.escape_debug());
            } else {
                out.push(c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_plain_names() {
        for n in ["paper-mc", "grid_k1", "Sweep 2", "c30", "a.b", "ünïcode"] {
            validate_name("name", n).unwrap();
        }
        validate_name("name", &"x".repeat(MAX_NAME_LEN)).unwrap();
    }

    #[test]
    fn refuses_paths_and_odd_characters() {
        for (n, word) in [
            ("", "empty"),
            ("../../escaped", "separator"),
            ("..", "`..`"),
            (".", "start with"),
            ("a..b", "`..`"),
            ("/etc/passwd", "separator"),
            ("a/b", "separator"),
            ("a\\b", "separator"),
            ("C:evil", "`:`"),
            (".hidden", "start with"),
            ("bell\u{7}", "control"),
            ("nul\0", "control"),
            ("esc\u{1b}[31m", "control"),
            ("new\nline", "control"),
        ] {
            let e = validate_name("sweep.name", n).unwrap_err();
            let msg = e.to_string();
            assert!(
                msg.contains("sweep.name") && msg.contains(word),
                "{n:?}: {msg}"
            );
            assert!(!msg.contains('\u{1b}') && !msg.contains('\0'), "{msg:?}");
        }
        let long = "x".repeat(MAX_NAME_LEN + 1);
        assert!(validate_name("name", &long)
            .unwrap_err()
            .to_string()
            .contains("at most 100"));
    }

    #[test]
    fn printable_escapes_and_truncates() {
        assert_eq!(printable("a\u{1b}b"), "a\\u{1b}b");
        let p = printable(&"y".repeat(500));
        assert!(p.len() < 130 && p.ends_with("..."));
    }
}

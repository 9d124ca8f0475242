//! The syntax of input and task files: TOML or JSON, read into the format-neutral
//! [`Node`] tree with the line and column of every syntax error.

use std::fmt;
use std::path::Path;

use crate::io::error::InputError;
use crate::io::tree::Node;

/// The syntax of an input file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// TOML (`.toml`).
    Toml,
    /// JSON (`.json`), with the same structure as the TOML file.
    Json,
}

impl Format {
    /// The format for a file name's extension (`.toml` or `.json`, case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "toml" => Some(Format::Toml),
            "json" => Some(Format::Json),
            _ => None,
        }
    }

    /// A guess from the text: JSON if the first non-blank character is `{`, else TOML.
    pub fn guess(text: &str) -> Format {
        if text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with('{')
        {
            Format::Json
        } else {
            Format::Toml
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Toml => "TOML",
            Format::Json => "JSON",
        })
    }
}

/// The text of the file at `path`, its format (from the extension, else the content) and
/// its label for messages (the path as given).
pub(crate) fn read_text(path: &Path) -> Result<(String, Format, String), InputError> {
    let label = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| InputError::Read {
        file: label.clone(),
        source,
    })?;
    let format = Format::from_path(path).unwrap_or_else(|| Format::guess(&text));
    Ok((text, format, label))
}

/// The document tree of a TOML or JSON text (syntax errors named with `file_label`).
pub(crate) fn parse_tree(text: &str, format: Format, file_label: &str) -> Result<Node, InputError> {
    match format {
        Format::Toml => parse_toml(text, file_label),
        Format::Json => parse_json(text, file_label),
    }
}

fn parse_toml(text: &str, file: &str) -> Result<Node, InputError> {
    toml::from_str::<Node>(text).map_err(|e| {
        let (line, column) = match e.span() {
            Some(span) => {
                let (l, c) = line_column(text, span.start);
                (Some(l), Some(c))
            }
            None => (None, None),
        };
        InputError::Syntax {
            file: file.to_owned(),
            format: Format::Toml,
            line,
            column,
            message: one_line(e.message()),
        }
    })
}

fn parse_json(text: &str, file: &str) -> Result<Node, InputError> {
    serde_json::from_str::<Node>(text).map_err(|e| {
        // serde_json appends " at line L column C" to the message; keep the bare problem.
        let full = e.to_string();
        let message = match full.rfind(" at line ") {
            Some(i) if e.line() > 0 => full[..i].to_owned(),
            _ => full,
        };
        let known = e.line() > 0;
        InputError::Syntax {
            file: file.to_owned(),
            format: Format::Json,
            line: known.then_some(e.line()),
            // serde_json counts columns from 0 before the first character of a line.
            column: known.then_some(e.column().max(1)),
            message: one_line(&message),
        }
    })
}

/// The lines of a parser's message joined with `; `.
fn one_line(message: &str) -> String {
    let lines: Vec<&str> = message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    lines.join("; ")
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
fn line_column(text: &str, at: usize) -> (usize, usize) {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_characters() {
        let text = "a\nbé = c\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 2), (2, 1));
        // 'é' is two bytes; the space after it is column 3.
        assert_eq!(line_column(text, 5), (2, 3));
        assert_eq!(line_column(text, 1000), (3, 1));
    }
}

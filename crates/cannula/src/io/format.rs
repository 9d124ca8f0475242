//! The syntax of input and task files: TOML or JSON, read into the format-neutral
//! [`Node`] tree with the line and column of every syntax error.

use std::fmt;
use std::fs::File;
use std::io::Read;
use std::path::Path;

use serde::de::DeserializeSeed;

use crate::io::error::InputError;
use crate::io::toml_scan;
use crate::io::tree::{Budget, Node, NodeSeed, Schema};
use crate::model::limits::{MAX_INPUT_BYTES, MAX_INPUT_VALUES};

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
/// its label for messages (the path as given). A file larger than
/// [`MAX_INPUT_BYTES`] is refused before it is read: by its size when it has one (a regular
/// file), else (a pipe, a device) when the bounded read finds more.
pub(crate) fn read_text(path: &Path) -> Result<(String, Format, String), InputError> {
    let label = path.display().to_string();
    let text = read_bounded(path, &label)?;
    let format = Format::from_path(path).unwrap_or_else(|| Format::guess(&text));
    Ok((text, format, label))
}

/// The text of `path`, at most [`MAX_INPUT_BYTES`] of it ([`InputError::TooLarge`] past
/// them); not UTF-8 is the error `std::fs::read_to_string` gives.
fn read_bounded(path: &Path, label: &str) -> Result<String, InputError> {
    let read_error = |source| InputError::Read {
        file: label.to_owned(),
        source,
    };
    let too_large = |size| InputError::TooLarge {
        file: label.to_owned(),
        size,
        limit: MAX_INPUT_BYTES,
    };
    let file = File::open(path).map_err(read_error)?;
    let meta = file.metadata().map_err(read_error)?;
    if meta.is_file() && meta.len() > MAX_INPUT_BYTES {
        return Err(too_large(Some(meta.len())));
    }
    let mut bytes = Vec::new();
    file.take(MAX_INPUT_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(read_error)?;
    if bytes.len() as u64 > MAX_INPUT_BYTES {
        return Err(too_large(None));
    }
    String::from_utf8(bytes).map_err(|_| {
        read_error(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            "stream did not contain valid UTF-8",
        ))
    })
}

/// The document tree of a TOML or JSON text (syntax errors named with `file_label`), keeping
/// of the tables `keys` knows only their known keys' values ([`Schema`]). A text longer
/// than [`MAX_INPUT_BYTES`] is refused unread.
pub(crate) fn parse_tree(
    text: &str,
    format: Format,
    file_label: &str,
    keys: Schema,
) -> Result<Node, InputError> {
    if text.len() as u64 > MAX_INPUT_BYTES {
        return Err(InputError::TooLarge {
            file: file_label.to_owned(),
            size: Some(text.len() as u64),
            limit: MAX_INPUT_BYTES,
        });
    }
    match format {
        Format::Toml => parse_toml(text, file_label, keys),
        Format::Json => parse_json(text, file_label, keys),
    }
}

/// The tree of a TOML text. The text is scanned first ([`toml_scan`]): a text with too many
/// values is refused before the parser builds anything, and one with unknown keys is parsed
/// with their values replaced by a placeholder, so that only the walker's message about the
/// first of them is left to give. Where the scan cannot follow the text, or the placeholder
/// is kept in the tree (the scan and the tree disagree about a key path), the text itself
/// is parsed.
fn parse_toml(text: &str, file: &str, keys: Schema) -> Result<Node, InputError> {
    let too_many = || InputError::TooManyValues {
        file: file.to_owned(),
        limit: MAX_INPUT_VALUES,
    };
    if let Some(scan) = toml_scan::scan(text, keys) {
        if scan.too_many_values() {
            return Err(too_many());
        }
        if !scan.unknown.is_empty() {
            let light = toml_scan::without_spans(text, &scan.unknown);
            if let Ok(node) = toml_tree(&light, file, keys) {
                if !node.holds_str(toml_scan::PLACEHOLDER_VALUE) {
                    return Ok(node);
                }
            }
        }
    }
    toml_tree(text, file, keys)
}

/// The tree of a TOML text, as the toml crate parses it.
fn toml_tree(text: &str, file: &str, keys: Schema) -> Result<Node, InputError> {
    let budget = Budget::default();
    let tree = NodeSeed::root(keys, &budget).deserialize(toml::Deserializer::new(text));
    tree.map_err(|e| {
        if budget.exceeded() {
            return InputError::TooManyValues {
                file: file.to_owned(),
                limit: MAX_INPUT_VALUES,
            };
        }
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

fn parse_json(text: &str, file: &str, keys: Schema) -> Result<Node, InputError> {
    let budget = Budget::default();
    let mut de = serde_json::Deserializer::from_str(text);
    let tree = NodeSeed::root(keys, &budget)
        .deserialize(&mut de)
        .and_then(|node| de.end().map(|()| node));
    tree.map_err(|e| {
        if budget.exceeded() {
            return InputError::TooManyValues {
                file: file.to_owned(),
                limit: MAX_INPUT_VALUES,
            };
        }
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

//! A scan of a TOML text before it is parsed: its values counted, and the values of the keys
//! no table knows ([`Schema`]) located, so that neither a huge known array nor a huge
//! unknown one is ever built.
//!
//! The toml crate builds its whole document (about 180 bytes per number) before any key can
//! be checked; this scan reads the text once, keeping nothing but the current table's key
//! path. It follows the TOML 1.0 syntax as far as the structure goes (comments, the four
//! kinds of strings, arrays, inline tables, table headers, dotted and quoted keys) and leaves
//! the values' own syntax to the parser: where it cannot follow the text (it is not TOML),
//! it gives up and the parser reports the error at the same place, having built only what
//! comes before it.
//!
//! A located unknown value is replaced by [`PLACEHOLDER`] in a copy of the text
//! ([`without_spans`]); the tree built from the copy skips the unknown keys' values as it
//! would have skipped the originals, and the walker names the first unknown key. Should the
//! placeholder turn up among the values the tree keeps, the scan disagreed with the tree
//! about a key path and the caller parses the original text instead.

use std::ops::Range;

use crate::io::tree::Schema;
use crate::model::limits::MAX_INPUT_VALUES;

/// A TOML basic string that stands in for an unknown key's value in the copy of the text.
pub(crate) const PLACEHOLDER: &str = "\"\\u001Fcannula: the value of an unknown key\"";
/// The string [`PLACEHOLDER`] parses to.
pub(crate) const PLACEHOLDER_VALUE: &str = "\u{1f}cannula: the value of an unknown key";

/// What the scan found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Scan {
    /// Values of known keys (scalars, arrays, tables), counted up to one past
    /// [`MAX_INPUT_VALUES`] (the scan stops there).
    pub values: usize,
    /// Byte ranges of the values of unknown keys, in order, none inside another.
    pub unknown: Vec<Range<usize>>,
}

impl Scan {
    /// Whether the text has more values than [`MAX_INPUT_VALUES`].
    pub fn too_many_values(&self) -> bool {
        self.values > MAX_INPUT_VALUES
    }
}

/// Scans `text`; `None` where it is not TOML the scan can follow (the parser then says why).
pub(crate) fn scan(text: &str, keys: Schema) -> Option<Scan> {
    let mut s = Scanner {
        b: text.as_bytes(),
        i: 0,
        keys,
        scan: Scan {
            values: 0,
            unknown: Vec::new(),
        },
    };
    match s.document() {
        Some(()) => Some(s.scan),
        None => s.scan.too_many_values().then_some(s.scan),
    }
}

/// `text` with every range of `spans` (in order, disjoint) replaced by [`PLACEHOLDER`].
pub(crate) fn without_spans(text: &str, spans: &[Range<usize>]) -> String {
    let mut out = String::with_capacity(text.len().min(1 << 16));
    let mut at = 0;
    for r in spans {
        out.push_str(&text[at..r.start]);
        out.push_str(PLACEHOLDER);
        at = r.end;
    }
    out.push_str(&text[at..]);
    out
}

/// The scan's position in the text and what it has found.
struct Scanner<'t> {
    b: &'t [u8],
    i: usize,
    keys: Schema,
    scan: Scan,
}

impl Scanner<'_> {
    fn peek(&self, k: usize) -> Option<u8> {
        self.b.get(self.i + k).copied()
    }

    fn at(&self, s: &[u8]) -> bool {
        self.b[self.i.min(self.b.len())..].starts_with(s)
    }

    fn expect(&mut self, c: u8) -> Option<()> {
        (self.peek(0) == Some(c)).then(|| self.i += 1)
    }

    /// Spaces and tabs.
    fn ws(&mut self) {
        while matches!(self.peek(0), Some(b' ' | b'\t')) {
            self.i += 1;
        }
    }

    /// A comment, if one starts here: up to the end of the line.
    fn comment(&mut self) {
        if self.peek(0) == Some(b'#') {
            while !matches!(self.peek(0), None | Some(b'\n')) {
                self.i += 1;
            }
        }
    }

    /// A line ending (LF or CRLF); false where none is here.
    fn newline(&mut self) -> bool {
        if self.at(b"\r\n") {
            self.i += 2;
        } else if self.peek(0) == Some(b'\n') {
            self.i += 1;
        } else {
            return false;
        }
        true
    }

    /// Whitespace, comments and line endings (between the items of an array).
    fn blank(&mut self) {
        loop {
            self.ws();
            self.comment();
            if !self.newline() {
                return;
            }
        }
    }

    /// The rest of a line after a key-value pair or a header: whitespace, a comment, then
    /// the line's end or the text's.
    fn line_end(&mut self) -> Option<()> {
        self.ws();
        self.comment();
        (self.newline() || self.i >= self.b.len()).then_some(())
    }

    /// The whole document: table headers and key-value pairs.
    fn document(&mut self) -> Option<()> {
        if self.at("\u{feff}".as_bytes()) {
            self.i += 3;
        }
        let mut table: Vec<String> = Vec::new();
        let mut table_unknown = false;
        loop {
            self.blank();
            if self.i >= self.b.len() {
                return Some(());
            }
            if self.peek(0) == Some(b'[') {
                let array = self.peek(1) == Some(b'[');
                self.i += if array { 2 } else { 1 };
                self.ws();
                table = self.dotted_key()?;
                self.expect(b']')?;
                if array {
                    self.expect(b']')?;
                }
                self.line_end()?;
                table_unknown = self.unknown_along(&[], &table);
                self.count(table_unknown)?;
            } else {
                self.key_value(&table, table_unknown, false)?;
                self.line_end()?;
            }
        }
    }

    /// One `key = value` in the table at `table`: `unknown` inside an unknown table or
    /// value, `covered` inside an unknown value (whose range holds this one).
    fn key_value(&mut self, table: &[String], unknown: bool, covered: bool) -> Option<()> {
        let keys = self.dotted_key()?;
        self.expect(b'=')?;
        self.ws();
        let unknown = unknown || self.unknown_along(table, &keys);
        let mut path = table.to_vec();
        path.extend(keys);
        let start = self.i;
        self.value(&path, unknown)?;
        if unknown && !covered {
            self.scan.unknown.push(start..self.i);
        }
        self.ws();
        Some(())
    }

    /// Whether a key of `keys` (dotted, from the table at `base`) is unknown to its table.
    fn unknown_along(&self, base: &[String], keys: &[String]) -> bool {
        let mut path = base.to_vec();
        for k in keys {
            if let Some(known) = (self.keys)(&path) {
                if !known.contains(&k.as_str()) {
                    return true;
                }
            }
            path.push(k.clone());
        }
        false
    }

    /// Counts a value of a known key; `None` once there are too many (the scan stops).
    fn count(&mut self, unknown: bool) -> Option<()> {
        if !unknown {
            self.scan.values += 1;
        }
        (!self.scan.too_many_values()).then_some(())
    }

    /// A dotted key `a . "b" . 'c'` and the whitespace after it.
    fn dotted_key(&mut self) -> Option<Vec<String>> {
        let mut keys = vec![self.simple_key()?];
        self.ws();
        while self.peek(0) == Some(b'.') {
            self.i += 1;
            self.ws();
            keys.push(self.simple_key()?);
            self.ws();
        }
        Some(keys)
    }

    /// A bare, basic-quoted or literal-quoted key.
    fn simple_key(&mut self) -> Option<String> {
        match self.peek(0)? {
            b'"' => self.basic_string(),
            b'\'' => self.literal_string(),
            _ => {
                let start = self.i;
                while matches!(self.peek(0), Some(c) if c.is_ascii_alphanumeric() || c == b'_' || c == b'-')
                {
                    self.i += 1;
                }
                (self.i > start).then(|| self.text(start, self.i))
            }
        }
    }

    fn text(&self, a: usize, b: usize) -> String {
        String::from_utf8_lossy(&self.b[a..b]).into_owned()
    }

    /// A value at key path `path` (`unknown`: the value of an unknown key, or inside one).
    fn value(&mut self, path: &[String], unknown: bool) -> Option<()> {
        self.count(unknown)?;
        match self.peek(0)? {
            b'"' if self.at(b"\"\"\"") => self.multiline(b'"'),
            b'\'' if self.at(b"'''") => self.multiline(b'\''),
            b'"' => self.basic_string().map(drop),
            b'\'' => self.literal_string().map(drop),
            b'[' => self.array(path, unknown),
            b'{' => self.inline_table(path, unknown),
            _ => self.scalar(),
        }
    }

    /// An array; its items keep its key path.
    fn array(&mut self, path: &[String], unknown: bool) -> Option<()> {
        self.i += 1;
        loop {
            self.blank();
            if self.expect(b']').is_some() {
                return Some(());
            }
            self.value(path, unknown)?;
            self.blank();
            if self.expect(b',').is_none() {
                self.blank();
                return self.expect(b']');
            }
        }
    }

    /// An inline table `{ k = v, … }` at key path `path`.
    fn inline_table(&mut self, path: &[String], unknown: bool) -> Option<()> {
        self.i += 1;
        self.ws();
        if self.expect(b'}').is_some() {
            return Some(());
        }
        loop {
            self.ws();
            self.key_value(path, unknown, unknown)?;
            if self.expect(b',').is_none() {
                return self.expect(b'}');
            }
        }
    }

    /// A number, boolean or date-time: up to the next delimiter (its syntax is the parser's
    /// to check).
    fn scalar(&mut self) -> Option<()> {
        let start = self.i;
        while !matches!(
            self.peek(0),
            None | Some(b',' | b']' | b'}' | b'#' | b'\n' | b'\r')
        ) {
            self.i += 1;
        }
        while self.i > start && matches!(self.b[self.i - 1], b' ' | b'\t') {
            self.i -= 1;
        }
        (self.i > start).then_some(())
    }

    /// A basic string `"…"` (escapes decoded as far as keys need: a key with an escape the
    /// scan does not know is not TOML it can follow).
    fn basic_string(&mut self) -> Option<String> {
        self.i += 1;
        let mut out = Vec::new();
        loop {
            match self.peek(0)? {
                b'"' => {
                    self.i += 1;
                    return String::from_utf8(out).ok();
                }
                b'\n' | b'\r' => return None,
                b'\\' => {
                    self.i += 1;
                    let c = self.escape()?;
                    let mut buf = [0u8; 4];
                    out.extend_from_slice(c.encode_utf8(&mut buf).as_bytes());
                }
                c => {
                    out.push(c);
                    self.i += 1;
                }
            }
        }
    }

    /// The character of the escape after a backslash.
    fn escape(&mut self) -> Option<char> {
        let c = self.peek(0)?;
        self.i += 1;
        let hex = |s: &mut Self, n: usize| -> Option<char> {
            let digits = std::str::from_utf8(s.b.get(s.i..s.i + n)?).ok()?;
            s.i += n;
            char::from_u32(u32::from_str_radix(digits, 16).ok()?)
        };
        Some(match c {
            b'b' => '\u{8}',
            b't' => '\t',
            b'n' => '\n',
            b'f' => '\u{c}',
            b'r' => '\r',
            b'e' => '\u{1b}',
            b'"' => '"',
            b'\\' => '\\',
            b'u' => hex(self, 4)?,
            b'U' => hex(self, 8)?,
            _ => return None,
        })
    }

    /// A literal string `'…'`.
    fn literal_string(&mut self) -> Option<String> {
        self.i += 1;
        let start = self.i;
        loop {
            match self.peek(0)? {
                b'\'' => {
                    let s = self.text(start, self.i);
                    self.i += 1;
                    return Some(s);
                }
                b'\n' | b'\r' => return None,
                _ => self.i += 1,
            }
        }
    }

    /// A multi-line string, basic (`"""`, with escapes) or literal (`'''`); up to two more
    /// quotes before the closing three belong to it.
    fn multiline(&mut self, quote: u8) -> Option<()> {
        self.i += 3;
        let close = [quote; 3];
        loop {
            let c = self.peek(0)?;
            if quote == b'"' && c == b'\\' {
                self.i += 2;
            } else if self.at(&close) {
                self.i += 3;
                for _ in 0..2 {
                    if self.peek(0) == Some(quote) {
                        self.i += 1;
                    }
                }
                return Some(());
            } else {
                self.i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn keys(path: &[String]) -> Option<&'static [&'static str]> {
        match path {
            [] => Some(&["a", "t", "arr"]),
            [t] if t == "t" => Some(&["x", "y"]),
            _ => None,
        }
    }

    fn spans(text: &str) -> Vec<&str> {
        let s = scan(text, keys).expect("scanned");
        s.unknown.iter().map(|r| &text[r.clone()]).collect()
    }

    #[test]
    fn unknown_values_are_located_and_known_ones_counted() {
        let text = "a = 1 # c\nzz = [1, [2, 3],\n  # c\n  \"]\" ]\n[t]\nx = {p = 1}\nw = '''\n'a''\n'''\n\"q\\u0077\" = \"\"\"x\\\"\"\"\"\"\n";
        assert_eq!(
            spans(text),
            vec![
                "[1, [2, 3],\n  # c\n  \"]\" ]",
                "'''\n'a''\n'''",
                "\"\"\"x\\\"\"\"\"\""
            ]
        );
        // a = 1, the table t, x = {…} and p = 1.
        assert_eq!(scan(text, keys).unwrap().values, 4);
    }

    #[test]
    fn dotted_keys_headers_and_inline_tables_follow_the_paths() {
        assert_eq!(spans("t.x = 1\nt.z = 2\n"), vec!["2"]);
        assert_eq!(spans("t = { x = 1, q = [1] }\n"), vec!["[1]"]);
        assert_eq!(spans("[u]\nk = 1\n[[t]]\nx = 1\ny.deep = 2\n"), vec!["1"]);
        assert_eq!(spans("arr = [{ any = 1 }]\n"), Vec::<&str>::new());
        assert_eq!(
            spans("d = 1979-05-27 07:32:00Z\n"),
            vec!["1979-05-27 07:32:00Z"]
        );
    }

    #[test]
    fn text_that_is_not_toml_is_left_to_the_parser() {
        for bad in [
            "a = \"open\n",
            "a = [1, 2\n",
            "[t\n",
            "a = 1 ] \n",
            "= 1\n",
            "a = \"\\q\"\n",
        ] {
            assert_eq!(scan(bad, keys), None, "{bad:?}");
        }
    }

    #[test]
    fn the_placeholder_replaces_the_spans() {
        let text = "a = 1\nzz = [1, 2]\n";
        let s = scan(text, keys).unwrap();
        assert_eq!(
            without_spans(text, &s.unknown),
            format!("a = 1\nzz = {PLACEHOLDER}\n")
        );
        let parsed: toml::Value = toml::from_str(&without_spans(text, &s.unknown)).unwrap();
        assert_eq!(parsed["zz"].as_str(), Some(PLACEHOLDER_VALUE));
    }
}

//! The input parser on random and mutated bytes, TOML and JSON: it never panics, and every
//! error starts with the file's label. The stable-Rust companion of the cargo-fuzz target
//! in fuzz/ (docs/fuzzing.md), small enough for CI.

use cannula::io::{parse_str, to_toml_string, Format};
use proptest::prelude::*;

const TOML: &str = include_str!("../../../examples/paper-pair.toml");
const HELICAL: &str = include_str!("../../../examples/helical-pair.toml");
const NITINOL: &str = include_str!("../../../examples/nitinol-three-tube.toml");

/// The examples as JSON, with the same structure.
fn json_of(toml_text: &str) -> String {
    let v: toml::Value = toml::from_str(toml_text).unwrap();
    serde_json::to_string_pretty(&v).unwrap()
}

fn seeds() -> Vec<String> {
    let mut v: Vec<String> = [TOML, HELICAL, NITINOL]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let json: Vec<String> = v.iter().map(|s| json_of(s)).collect();
    v.extend(json);
    v
}

/// Pieces that make parsers and validators work: numbers at the edges, wrong types, keys.
const PIECES: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "1e-308",
    "-0.0",
    "0",
    "2.0",
    "1e9",
    "18446744073709551616",
    "-1",
    "\"x\"",
    "[]",
    "{}",
    "[[tubes]]",
    "true",
    "null",
    "\u{0}",
    "é",
    "\"\\u0000\"",
    "steps",
    "samples",
    "waypoints",
    "curvature",
    "extension",
    "rotation",
    "=",
    ",",
    "[",
    "]",
    "{",
    "}",
    "\n",
    "\"",
    "#",
    "1979-05-27T07:32:00Z",
    "t = 0.5",
    "actuator_rotation",
];

/// An edit of a text: delete, duplicate or overwrite a span, or insert a piece.
#[derive(Debug, Clone)]
enum Edit {
    Delete(usize, usize),
    Duplicate(usize, usize),
    Insert(usize, usize),
    Truncate(usize),
    Byte(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), 0usize..200).prop_map(|(a, n)| Edit::Duplicate(a, n)),
        (any::<usize>(), 0..PIECES.len()).prop_map(|(a, p)| Edit::Insert(a, p)),
        any::<usize>().prop_map(Edit::Truncate),
        (any::<usize>(), any::<u8>()).prop_map(|(a, b)| Edit::Byte(a, b)),
    ]
}

fn apply(bytes: &mut Vec<u8>, e: &Edit) {
    let len = bytes.len().max(1);
    match *e {
        Edit::Delete(a, n) => {
            let a = a % len;
            let b = (a + n).min(bytes.len());
            if a < b {
                bytes.drain(a..b);
            }
        }
        Edit::Duplicate(a, n) => {
            let a = a % len;
            let b = (a + n).min(bytes.len());
            if a < b {
                let span: Vec<u8> = bytes[a..b].to_vec();
                bytes.splice(b..b, span);
            }
        }
        Edit::Insert(a, p) => {
            let a = (a % len).min(bytes.len());
            bytes.splice(a..a, PIECES[p].bytes());
        }
        Edit::Truncate(a) => bytes.truncate(a % len),
        Edit::Byte(a, b) => {
            if !bytes.is_empty() {
                let a = a % bytes.len();
                bytes[a] = b;
            }
        }
    }
}

/// Parses `bytes` (lossily as UTF-8, as `load` would refuse non-UTF-8 first) in both formats.
fn parse_both(bytes: &[u8]) -> Result<(), TestCaseError> {
    let text = String::from_utf8_lossy(bytes);
    for format in [Format::Toml, Format::Json] {
        match parse_str(&text, format, "fuzz.in") {
            Ok(file) => {
                // What is accepted writes back and reads again to the same thing.
                let again = to_toml_string(
                    &file.robot,
                    file.configuration.as_ref(),
                    file.deployment.as_ref(),
                );
                let back = parse_str(&again, Format::Toml, "again.toml");
                prop_assert_eq!(back.ok(), Some(file));
            }
            Err(e) => prop_assert!(e.to_string().starts_with("fuzz.in: "), "{}", e),
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1500))]

    #[test]
    fn mutated_inputs_never_panic(seed in 0usize..6, edits in proptest::collection::vec(edit(), 1..6)) {
        let mut bytes = seeds()[seed].clone().into_bytes();
        for e in &edits {
            apply(&mut bytes, e);
        }
        parse_both(&bytes)?;
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        parse_both(&bytes)?;
    }

    #[test]
    fn random_printable_text_never_panics(text in "[ -~\n]{0,300}") {
        parse_both(text.as_bytes())?;
    }
}

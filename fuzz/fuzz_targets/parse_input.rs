//! libFuzzer target: the input parser on arbitrary bytes, read as TOML and as JSON. Any
//! panic is a bug; so is an accepted file that does not write back and read again to the
//! same thing. Run with `cargo +nightly fuzz run parse_input` from the repository root
//! (docs/fuzzing.md).
#![no_main]

use cannula::io::{loads_to_toml_string, parse_str, to_toml_string, Format};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for format in [Format::Toml, Format::Json] {
        match parse_str(text, format, "fuzz.in") {
            Ok(file) => {
                // What the writer writes: the tubes, [configuration], [deployment], [loads].
                let mut again = to_toml_string(
                    &file.robot,
                    file.configuration.as_ref(),
                    file.deployment.as_ref(),
                );
                if let Some(loads) = &file.loads {
                    again.push_str(&loads_to_toml_string(loads));
                }
                let back = parse_str(&again, Format::Toml, "again.toml")
                    .expect("an accepted file writes back to a valid one");
                assert_eq!(back.robot, file.robot, "write-back changed the tubes");
                assert_eq!(back.configuration, file.configuration);
                assert_eq!(back.deployment, file.deployment);
                let nonzero = |l: Option<cannula::model::Loads>| l.filter(|l| !l.is_zero());
                assert_eq!(nonzero(back.loads), nonzero(file.loads));
            }
            Err(e) => assert!(e.to_string().starts_with("fuzz.in: ")),
        }
    }
});

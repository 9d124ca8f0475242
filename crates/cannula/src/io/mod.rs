//! The file format: parsing and validating input files (TOML or JSON) and writing them.

mod input;

pub use input::{load, parse_str, to_toml_string, Format, InputError, InputFile};

//! The file format: parsing and validating input files (TOML or JSON) and writing them; design task files.

mod input;
mod task;

pub use input::{
    load, loads_to_toml_string, parse_str, to_toml_string, Format, InputError, InputFile, Scenario,
};
pub use task::{is_task, load_task, parse_task_str};

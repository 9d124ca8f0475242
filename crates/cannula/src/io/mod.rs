//! The file format: parsing and validating input files (TOML or JSON) and writing them; design
//! task files.
//!
//! - `format.rs`: the syntax (TOML or JSON) and reading a file's text;
//! - `tree.rs`: the format-neutral document tree; `schema.rs`: the keys of every table, by
//!   key path, so that the tree skips an unknown key's value unread; `toml_scan.rs`: a TOML
//!   text's values counted and its unknown keys' values located before it is parsed;
//! - `error.rs`: [`InputError`];
//! - `walker.rs`: walking the tree with key paths and the checks every key goes through;
//! - `scenario.rs`: an input file into a [`Scenario`] (`[configuration]`, `[deployment]`,
//!   `[loads]` → the model); `tube.rs`: one `[[tubes]]` table; `optimize.rs`: `[optimize]`;
//! - `write.rs`: writing input files that read back exactly;
//! - `text.rs`: numbers and comment lines for people to read, in summaries and written files;
//! - `task.rs`: design task files;
//! - `units.rs`: the `[units]` table, the one conversion every angle key goes through
//!   ([`AngleUnit::to_radians`]) and the [`InputWarning`]s of a file ([`Loaded`]).

mod error;
mod format;
mod optimize;
mod scenario;
mod schema;
mod task;
pub mod text;
mod toml_scan;
mod tree;
mod tube;
mod units;
mod walker;
mod write;

pub use error::InputError;
pub use format::Format;
pub use scenario::{load, parse_str, read, read_str, InputFile, Scenario, TOP_KEYS};
pub use task::{is_task, load_task, parse_task_str, read_task, read_task_str, TASK_TOP_KEYS};
pub use units::{AngleUnit, InputWarning, Loaded, Units, UNITS_KEYS};
pub use write::{
    deployment_file, friction_to_toml_string, loads_to_toml_string, model_to_toml_string,
    to_toml_string,
};

//! No code: this crate only turns on, for every build of the workspace, the union of the
//! features that any member or dev-dependency turns on in a shared dependency (see its
//! Cargo.toml), so that `cargo run --release`, `cargo test --workspace --release` and the
//! wheel's build compile each dependency once and share it.

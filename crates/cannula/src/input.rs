//! Input files (TOML or JSON): tubes, a configuration and a deployment.

//! Sweeps: one input of a file varied over a range (being written).

//! Symbolic engine (being written).

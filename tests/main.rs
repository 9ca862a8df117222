//! The workspace's whole-system tests, in one binary (design.md "Layout").

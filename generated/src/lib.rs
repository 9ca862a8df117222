//! The paper's stance-path families (model.md "The paper's families"), declared with the macro.

//! Compile-fail cases of `family!`, one folder per category (design.md "Habits borrowed":
//! trybuild by category). `TRYBUILD=overwrite cargo test --test system codegen::ui`
//! regenerates the `.stderr` files; read them before committing.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*/*.rs");
}

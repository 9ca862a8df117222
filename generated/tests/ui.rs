//! Compile-fail cases of `family!` (`generated/tests/ui/<category>/`), one folder per
//! category (docs/design.md "Habits borrowed": trybuild by category). They run from this crate,
//! not the facade's test binary, because trybuild builds every dependency of the crate under
//! test again: here that is pmb-core and the macro, not the facade's plotting, sweep and
//! benchmark dependencies. `TRYBUILD=overwrite cargo test -p pmb-generated --test ui`
//! regenerates the `.stderr` files; read them before committing.

#[test]
fn ui() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*/*.rs");
}

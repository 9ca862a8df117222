//! Each generated family's expansion, formatted, against `generated/expanded/<module>.rs`
//! (docs/design.md "Layout"). `UPDATE=1 cargo test --test system codegen::snapshots` rewrites them.

use std::path::PathBuf;

const MODULES: &[&str] = &[
    "circle",
    "quadratic",
    "quartic",
    "sextic",
    "tuned_quartic",
    "free_sextic",
    "takeoff_quintic",
];

/// The workspace root (the nearest ancestor of this package holding `generated/src`).
pub fn root() -> PathBuf {
    let mut dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    while !dir.join("generated/src/lib.rs").exists() {
        assert!(
            dir.pop(),
            "no workspace root above {}",
            env!("CARGO_MANIFEST_DIR")
        );
    }
    dir
}

/// The tokens inside the one `family!` invocation of `generated/src/<module>.rs`.
pub fn declaration_tokens(module: &str) -> pmb_codegen::proc_macro2::TokenStream {
    family_tokens(&root().join("generated/src").join(format!("{module}.rs")))
}

/// The tokens inside the one top-level `family!` invocation of a Rust source file.
pub fn family_tokens(src_path: &std::path::Path) -> pmb_codegen::proc_macro2::TokenStream {
    let module = src_path.display();
    let src = std::fs::read_to_string(src_path).unwrap_or_else(|e| panic!("read {module}: {e}"));
    let file = syn::parse_file(&src).unwrap_or_else(|e| panic!("parse {module}: {e}"));
    let macros: Vec<&syn::ItemMacro> = file
        .items
        .iter()
        .filter_map(|item| match item {
            syn::Item::Macro(m)
                if m.mac
                    .path
                    .segments
                    .last()
                    .is_some_and(|s| s.ident == "family") =>
            {
                Some(m)
            }
            _ => None,
        })
        .collect();
    assert_eq!(
        macros.len(),
        1,
        "{module} must hold exactly one family! declaration"
    );
    macros[0].mac.tokens.clone()
}

/// `pmb_codegen::expand` on a declaration, formatted by prettyplease.
pub fn formatted_expansion(tokens: pmb_codegen::proc_macro2::TokenStream) -> String {
    let expanded = pmb_codegen::expand(tokens);
    let file: syn::File = syn::parse2(expanded).expect("the expansion is a Rust file");
    prettyplease::unparse(&file)
}

fn header(module: &str) -> String {
    format!(
        "// @generated from generated/src/{module}.rs by pmb_codegen::expand + prettyplease; refresh: UPDATE=1 cargo test --test system codegen::snapshots\n"
    )
}

#[test]
fn expansions_match_snapshots() {
    let update = std::env::var_os("UPDATE").is_some_and(|v| v == "1");
    let mut stale = Vec::new();
    for module in MODULES {
        let text = header(module) + &formatted_expansion(declaration_tokens(module));
        assert!(
            !text.contains("compile_error"),
            "{module}: the declaration has errors:\n{text}"
        );
        let path = root()
            .join("generated/expanded")
            .join(format!("{module}.rs"));
        if update {
            std::fs::write(&path, &text)
                .unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
            continue;
        }
        let old = std::fs::read_to_string(&path).unwrap_or_default();
        if old != text {
            let first_diff = old
                .lines()
                .zip(text.lines())
                .position(|(a, b)| a != b)
                .unwrap_or_else(|| old.lines().count().min(text.lines().count()));
            stale.push(format!(
                "{module}: differs from line {} on (snapshot line: {:?}, expansion line: {:?})",
                first_diff + 1,
                old.lines().nth(first_diff),
                text.lines().nth(first_diff)
            ));
        }
    }
    assert!(
        stale.is_empty(),
        "expansion snapshots are stale (UPDATE=1 cargo test --test system codegen::snapshots to refresh):\n{}",
        stale.join("\n")
    );
}

#[test]
fn expansion_is_deterministic() {
    for module in MODULES {
        let a = formatted_expansion(declaration_tokens(module));
        let b = formatted_expansion(declaration_tokens(module));
        assert_eq!(a, b, "{module}");
    }
}

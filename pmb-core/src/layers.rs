//! Holds the layering in the crate docs: every `crate::` path a module's non-test code names
//! must belong to a module of an earlier layer (or of its own folder).

use std::collections::BTreeMap;
use std::path::Path;

/// The layer of each top-level module (crate docs, "Layers").
const LAYERS: [(&str, usize); 22] = [
    ("numfmt", 1),
    ("cheb", 1),
    ("optimize", 1),
    ("cheb::roots", 2),
    ("model", 2),
    ("integrate", 3),
    ("flight", 3),
    ("terrain", 4),
    ("metrics", 4),
    ("verify", 4),
    ("stance", 5),
    ("stance::slip", 6),
    ("leg", 6),
    ("stance::spectral", 7),
    ("identities", 7),
    ("space", 7),
    ("gait", 8),
    ("handwritten", 9),
    ("steps", 9),
    ("takeoff", 9),
    ("transition", 10),
    ("test_support", 11),
];

/// The table's name for a path `a::b...`: `a::b` when the table has it, else `a`.
fn table_name(first: &str, second: &str) -> String {
    let two = format!("{first}::{second}");
    if LAYERS.iter().any(|(m, _)| *m == two) {
        two
    } else {
        first.to_string()
    }
}

fn layer(module: &str) -> usize {
    LAYERS
        .iter()
        .find(|(m, _)| *m == module)
        .unwrap_or_else(|| panic!("module `{module}` has no layer in layers.rs"))
        .1
}

/// Non-test code of a source file without its comments.
fn code(text: &str) -> String {
    let text = text.split("#[cfg(test)]").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every top-level module a text names through `crate::`, `crate::{a, b}` included.
fn named_modules(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        let names: Vec<&str> = match rest.strip_prefix('{') {
            Some(group) => group
                .split('}')
                .next()
                .unwrap_or("")
                .split(',')
                .map(|n| n.trim())
                .collect(),
            None => vec![rest],
        };
        for n in names {
            let mut parts = n.split("::").map(|p| {
                p.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                    .next()
                    .unwrap_or("")
            });
            let first = parts.next().unwrap_or("");
            if first.chars().next().is_some_and(|c| c.is_ascii_lowercase()) {
                out.push(table_name(first, parts.next().unwrap_or("")));
            }
        }
    }
    out
}

/// Every source file but the crate root, this file and the test-only files (`test*.rs`),
/// with its module's name in the table.
fn sources(dir: &Path, top: Option<&str>, out: &mut BTreeMap<String, (String, String)>) {
    for entry in std::fs::read_dir(dir).expect("src reads") {
        let path = entry.expect("entry").path();
        let name = path.file_stem().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            sources(&path, Some(top.unwrap_or(&name)), out);
        } else if path.extension().is_some_and(|e| e == "rs")
            && !matches!(name.as_str(), "lib" | "layers")
            && !name.starts_with("test")
        {
            let module = match top {
                Some(t) => table_name(t, &name),
                None => name.clone(),
            };
            let key = path.display().to_string();
            let text = std::fs::read_to_string(&path).expect("source reads");
            out.insert(key, (module, code(&text)));
        }
    }
}

#[test]
fn every_module_uses_only_earlier_layers() {
    let mut files = BTreeMap::new();
    sources(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("src"),
        None,
        &mut files,
    );
    assert!(files.len() > 20, "found only {} source files", files.len());
    let mut violations = Vec::new();
    for (file, (module, code)) in &files {
        for used in named_modules(code) {
            if used != *module && layer(&used) >= layer(module) {
                violations.push(format!(
                    "{file} ({module}, layer {}) uses {used} (layer {})",
                    layer(module),
                    layer(&used)
                ));
            }
        }
    }
    assert!(
        violations.is_empty(),
        "layering broken:\n{}",
        violations.join("\n")
    );
}

#[test]
fn the_scanner_sees_both_import_forms() {
    let c = code("use crate::stance::Stance;\nuse crate::{model::Model, gait};\n// crate::slip\n");
    assert_eq!(named_modules(&c), ["stance", "model", "gait"]);
    let s = code("use crate::stance::spectral::{Fallback, plan_spectral};\n");
    assert_eq!(named_modules(&s), ["stance::spectral"]);
}

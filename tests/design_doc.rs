//! docs/design.md describes the tree as it is, file by file: its "Layout" section names every
//! `.rs` file of the source folders below, and every `.rs` path it mentions anywhere exists.
//!
//! The convention the document states and these tests read: a `.rs` path is written from the
//! repository root (`pmb-core/src/gait.rs`, not `gait.rs`), as one word of the characters
//! `A-Z a-z 0-9 _ - . /` (plus `*` and `<name>` for a pattern such as
//! `generated/tests/ui/<category>/*.rs`, whose literal leading folders must exist). A word is
//! compared whole, so `pmb-core/src/lib.rs` does not name `src/lib.rs`.

use std::collections::BTreeSet;
use std::path::Path;

/// The folders whose every `.rs` file the "Layout" section names, from the repository root.
const SOURCE_FOLDERS: &[&str] = &[
    "src",
    "pmb-core/src",
    "pmb-macros/src",
    "pmb-macros/codegen/src",
    "generated/src",
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn design_doc() -> String {
    let path = root().join("docs/design.md");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The text of the section `## <title>`, up to the next `## ` heading.
fn section<'a>(doc: &'a str, title: &str) -> &'a str {
    let heading = format!("\n## {title}\n");
    let start = doc
        .find(&heading)
        .unwrap_or_else(|| panic!("docs/design.md has no section \"## {title}\""))
        + heading.len();
    let rest = &doc[start..];
    &rest[..rest.find("\n## ").unwrap_or(rest.len())]
}

/// Every `.rs` path word of `text` (see the module docs), as a sorted set. A trailing `.` or
/// `,` of a sentence is not part of the word; `.rs` alone (the extension named, no file) is
/// not a path.
fn rs_paths(text: &str) -> BTreeSet<String> {
    let is_path_char = |c: char| c.is_ascii_alphanumeric() || "_-./*<>".contains(c);
    text.split(|c: char| !is_path_char(c))
        .map(|word| word.trim_end_matches(['.', ',']))
        .filter(|word| word.ends_with(".rs") && word.len() > ".rs".len())
        .map(str::to_owned)
        .collect()
}

/// The `.rs` files under `dir` (relative to the repository root), recursively, as paths from
/// the root with `/` separators.
fn rs_files_under(dir: &str, out: &mut BTreeSet<String>) {
    let full = root().join(dir);
    let entries = std::fs::read_dir(&full).unwrap_or_else(|e| panic!("{}: {e}", full.display()));
    for entry in entries {
        let entry = entry.unwrap();
        let name = entry.file_name().into_string().unwrap();
        let rel = format!("{dir}/{name}");
        if entry.file_type().unwrap().is_dir() {
            rs_files_under(&rel, out);
        } else if name.ends_with(".rs") {
            out.insert(rel);
        }
    }
}

/// Whether a mentioned path exists: a plain path as a file; a pattern (with `*` or `<`) by the
/// folders before its first pattern component.
fn mentioned_path_exists(path: &str) -> bool {
    match path.find(['*', '<']) {
        None => root().join(path).is_file(),
        Some(at) => {
            let literal = &path[..at];
            match literal.rfind('/') {
                Some(slash) => root().join(&literal[..slash]).is_dir(),
                None => false,
            }
        }
    }
}

#[test]
fn design_doc_names_every_source_file() {
    let doc = design_doc();
    let named = rs_paths(section(&doc, "Layout"));
    let mut files = BTreeSet::new();
    for dir in SOURCE_FOLDERS {
        rs_files_under(dir, &mut files);
    }
    assert!(
        files.contains("pmb-core/src/lib.rs") && files.contains("src/lib.rs"),
        "the walk found no crate roots: {files:?}"
    );
    let missing: Vec<&String> = files.difference(&named).collect();
    assert!(
        missing.is_empty(),
        "docs/design.md \"Layout\" does not name these {} source files (write each as its \
         path from the repository root, with one line on what it holds):\n  {}",
        missing.len(),
        missing
            .iter()
            .map(|s| s.as_str())
            .collect::<Vec<_>>()
            .join("\n  ")
    );
}

#[test]
fn design_doc_names_no_missing_file() {
    let doc = design_doc();
    let gone: Vec<String> = rs_paths(&doc)
        .into_iter()
        .filter(|path| !mentioned_path_exists(path))
        .collect();
    assert!(
        gone.is_empty(),
        "docs/design.md mentions these {} .rs paths, which do not exist (a `.rs` path there is \
         written from the repository root):\n  {}",
        gone.len(),
        gone.join("\n  ")
    );
}

#[test]
fn path_words_are_read_whole() {
    let words = rs_paths(
        "`pmb-core/src/lib.rs` (the core), src/main.rs, a `.rs` with its `.stderr`, \
         generated/tests/ui/<category>/*.rs and tests/alloc.rs.",
    );
    let expected: BTreeSet<String> = [
        "generated/tests/ui/<category>/*.rs",
        "pmb-core/src/lib.rs",
        "src/main.rs",
        "tests/alloc.rs",
    ]
    .into_iter()
    .map(str::to_owned)
    .collect();
    assert_eq!(words, expected);
    assert!(!words.contains("src/lib.rs"));
    assert!(mentioned_path_exists("generated/tests/ui/<category>/*.rs"));
    assert!(!mentioned_path_exists(
        "generated/tests/no_such_folder/<c>/*.rs"
    ));
    assert!(!mentioned_path_exists("pmb-core/src/no_such_file.rs"));
}

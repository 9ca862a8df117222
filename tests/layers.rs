//! No import circle between the source files of any crate of the workspace (docs/design.md
//! "Layers"). It lives in the facade's tests because it reads every crate's sources: the core,
//! the macro and its codegen, the generated families, the facade, the benches and the Python
//! bindings.
//!
//! The graph: one node per source file (`stance/mod.rs` is the node `stance`, `foo/bar.rs` is
//! `foo/bar`, the crate root is `lib`), found by following the non-test `mod x;` declarations
//! from the crate root. An edge A -> B means that A's non-test code names an item of B through
//! any path form: `use` items (groups `{a, b::{c, d}}`, `self`, globs and aliases included) and
//! paths in code, starting with `crate::` (or `$crate::`), `self::`, `super::`, a child module
//! of A's module, a sibling module (a module its parent declares), or a name a `use` of A
//! binds. A path resolves to the deepest module it names (`crate::a::b::C` to `a/b` when that
//! module exists, else to `a`). Declaring a child with `mod x;` is not an edge; a child naming
//! an item of its parent is one.
//!
//! A `use` re-export is followed to the file it comes from (`use super::X` in `a/d.rs`, where
//! `a/mod.rs` has `pub use c::X`, is an edge to `a/c`, and `a/mod.rs` has one to `a/c` for the
//! re-export itself); a glob re-export is not followed, so a name it brings in is an edge to
//! the module holding the glob: conservative. A sibling's name counts even where only a glob
//! import brings it in, and a name bound by a `use` anywhere in a file counts in the whole
//! file. Comments, strings, character literals and the item after each `#[cfg(test)]` (a
//! whole `mod tests`, say) are not read. An inline `mod x { .. }` is read as part of its file.
//!
//! Every circle fails the test, a folder's `mod.rs` and its own children naming each other
//! included: what the children share lives in a leaf file of the folder, not in its `mod.rs`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// One token of a source file, with its line.
#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Ident(String),
    /// `::`
    Path,
    Punct(char),
}

/// The tokens of a Rust source: identifiers (keywords and numbers among them), `::` and single
/// punctuation; comments, strings and character literals dropped; `$crate` read as `crate`.
fn lex(src: &str) -> Vec<(Tok, usize)> {
    let c: Vec<char> = src.chars().collect();
    let (mut i, mut line, mut out) = (0, 1, Vec::new());
    let at = |i: usize| c.get(i).copied().unwrap_or('\0');
    while i < c.len() {
        let ch = c[i];
        if ch == '\n' {
            line += 1;
            i += 1;
        } else if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && at(i + 1) == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    line += usize::from(c[i] == '\n');
                    i += 1;
                }
            }
        } else if ch == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                line += usize::from(c[i] == '\n');
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
        } else if (ch == 'r' || (ch == 'b' && at(i + 1) == 'r'))
            && matches!(at(i + 1 + usize::from(ch == 'b')), '"' | '#')
            && {
                // A raw string `r"..."`, `r#"..."#` (not the identifier `r#type`).
                let mut j = i + 1 + usize::from(ch == 'b');
                while at(j) == '#' {
                    j += 1;
                }
                at(j) == '"'
            }
        {
            let mut j = i + 1 + usize::from(ch == 'b');
            let mut hashes = 0;
            while c[j] == '#' {
                hashes += 1;
                j += 1;
            }
            j += 1;
            loop {
                if j >= c.len() {
                    break;
                }
                if c[j] == '"' && (1..=hashes).all(|k| at(j + k) == '#') {
                    j += 1 + hashes;
                    break;
                }
                line += usize::from(c[j] == '\n');
                j += 1;
            }
            i = j;
        } else if ch == 'b' && at(i + 1) == '"' {
            i += 1; // the string itself on the next turn
        } else if ch == '\'' {
            // A character literal ('x', '\n', '\u{..}') or a lifetime / label ('a).
            if at(i + 1) == '\\' {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if at(i + 2) == '\'' {
                i += 3;
            } else {
                i += 1;
            }
        } else if ch == ':' && at(i + 1) == ':' {
            out.push((Tok::Path, line));
            i += 2;
        } else if ch.is_alphanumeric() || ch == '_' || (ch == '$' && at(i + 1).is_alphabetic()) {
            let start = i;
            i += 1;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            let word: String = c[start..i].iter().collect();
            let word = if word == "$crate" {
                "crate".to_string()
            } else {
                word.trim_start_matches("r#").to_string()
            };
            out.push((Tok::Ident(word), line));
        } else {
            out.push((Tok::Punct(ch), line));
            i += 1;
        }
    }
    out
}

fn is(t: Option<&(Tok, usize)>, p: char) -> bool {
    matches!(t, Some((Tok::Punct(q), _)) if *q == p)
}

fn ident(t: Option<&(Tok, usize)>) -> Option<&str> {
    match t {
        Some((Tok::Ident(s), _)) => Some(s),
        _ => None,
    }
}

/// The index just past the balanced group opening at `i` (`(`, `[` or `{`).
fn close(toks: &[(Tok, usize)], mut i: usize) -> usize {
    let mut depth = 0i32;
    while i < toks.len() {
        match toks[i].0 {
            Tok::Punct('(' | '[' | '{') => depth += 1,
            Tok::Punct(')' | ']' | '}') => {
                depth -= 1;
                if depth <= 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    i
}

/// Whether an attribute `#[cfg(test)]` starts at `i`.
fn cfg_test_at(toks: &[(Tok, usize)], i: usize) -> bool {
    let want = [
        Tok::Punct('#'),
        Tok::Punct('['),
        Tok::Ident("cfg".into()),
        Tok::Punct('('),
        Tok::Ident("test".into()),
        Tok::Punct(')'),
        Tok::Punct(']'),
    ];
    toks.len() >= i + want.len() && toks[i..i + want.len()].iter().map(|t| &t.0).eq(want.iter())
}

/// The tokens without the items under `#[cfg(test)]`, and nothing if the file starts with
/// `#![cfg(test)]`.
fn strip_tests(toks: Vec<(Tok, usize)>) -> Vec<(Tok, usize)> {
    if is(toks.first(), '#') && is(toks.get(1), '!') && {
        let mut rest = toks.clone();
        rest.remove(1);
        cfg_test_at(&rest, 0)
    } {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if !cfg_test_at(&toks, i) {
            out.push(toks[i].clone());
            i += 1;
            continue;
        }
        i += 7;
        // Further attributes of the same item.
        while is(toks.get(i), '#') && is(toks.get(i + 1), '[') {
            i = close(&toks, i + 1);
        }
        // The item: up to a `;` or the end of its first `{ .. }` at its own depth.
        while i < toks.len() {
            match toks[i].0 {
                Tok::Punct(';') => {
                    i += 1;
                    break;
                }
                Tok::Punct('{') => {
                    i = close(&toks, i);
                    break;
                }
                Tok::Punct('(' | '[') => i = close(&toks, i),
                Tok::Punct('}' | ')' | ']') => break,
                _ => i += 1,
            }
        }
    }
    out
}

/// A path a file names: its segments and the line.
#[derive(Clone, Debug)]
struct Named {
    segments: Vec<String>,
    line: usize,
    /// The name a `use` binds to it (its last segment or its alias), for `use` paths.
    binds: Option<String>,
}

/// Reads one use tree from `i` under `prefix`; returns the index after it.
fn use_tree(toks: &[(Tok, usize)], mut i: usize, prefix: &[String], out: &mut Vec<Named>) -> usize {
    let line = toks.get(i).map_or(0, |t| t.1);
    let mut path = prefix.to_vec();
    if matches!(toks.get(i), Some((Tok::Path, _))) {
        i += 1; // `use ::std::..`: a leading `::`, an extern crate
        path.push("::".into());
    }
    loop {
        match toks.get(i) {
            Some((Tok::Ident(s), _)) if s != "as" => {
                path.push(s.clone());
                i += 1;
            }
            Some((Tok::Punct('{'), _)) => {
                i += 1;
                while !is(toks.get(i), '}') && i < toks.len() {
                    i = use_tree(toks, i, &path, out);
                    if is(toks.get(i), ',') {
                        i += 1;
                    }
                }
                return i + 1;
            }
            Some((Tok::Punct('*'), _)) => {
                out.push(Named {
                    segments: path,
                    line,
                    binds: None,
                });
                return i + 1;
            }
            _ => break,
        }
        if matches!(toks.get(i), Some((Tok::Path, _))) {
            i += 1;
        } else {
            break;
        }
    }
    let mut binds = path.last().cloned();
    if path.last().is_some_and(|s| s == "self") {
        path.pop();
        binds = path.last().cloned();
    }
    if ident(toks.get(i)) == Some("as") {
        binds = ident(toks.get(i + 1)).map(str::to_string);
        i += 2;
    }
    out.push(Named {
        segments: path,
        line,
        binds,
    });
    i
}

/// What a file's non-test code holds: the `use` paths and the other paths with a `::` it
/// names, the modules it declares with `mod x;`, and the names it defines.
struct Scan {
    named: Vec<Named>,
    mods: Vec<String>,
    defines: BTreeSet<String>,
}

const ITEM_KEYWORDS: [&str; 10] = [
    "fn",
    "struct",
    "enum",
    "union",
    "trait",
    "type",
    "const",
    "static",
    "mod",
    "macro_rules",
];

fn scan(src: &str) -> Scan {
    let toks = strip_tests(lex(src));
    let (mut named, mut mods, mut defines) = (Vec::new(), Vec::new(), BTreeSet::new());
    let mut i = 0;
    while i < toks.len() {
        let word = ident(toks.get(i));
        let after_path = i > 0 && matches!(toks[i - 1].0, Tok::Path);
        if let Some(w) = word
            && ITEM_KEYWORDS.contains(&w)
        {
            let j = i + 1 + usize::from(is(toks.get(i + 1), '!'));
            if let Some(name) = ident(toks.get(j)) {
                defines.insert(name.to_string());
            }
        }
        if word == Some("use") && !after_path {
            i = use_tree(&toks, i + 1, &[], &mut named);
        } else if word == Some("mod") && !after_path {
            if let Some(m) = ident(toks.get(i + 1))
                && is(toks.get(i + 2), ';')
            {
                mods.push(m.to_string());
            }
            i += 1;
        } else if let Some(first) = word
            && !after_path
            && matches!(toks.get(i + 1), Some((Tok::Path, _)))
        {
            let mut segments = vec![first.to_string()];
            let line = toks[i].1;
            i += 1;
            while matches!(toks.get(i), Some((Tok::Path, _))) {
                match ident(toks.get(i + 1)) {
                    Some(s) => segments.push(s.to_string()),
                    None => break,
                }
                i += 2;
            }
            named.push(Named {
                segments,
                line,
                binds: None,
            });
        } else {
            i += 1;
        }
    }
    Scan {
        named,
        mods,
        defines,
    }
}

/// One crate's files: node name (`lib`, `stance`, `stance/spectral`) to its non-test paths.
struct Graph {
    /// Module path (`["stance", "spectral"]`, `[]` for the root) to node name.
    modules: BTreeMap<Vec<String>, String>,
    named: BTreeMap<String, Vec<Named>>,
    /// Node name to the names its file defines.
    defines: BTreeMap<String, BTreeSet<String>>,
}

fn node(module: &[String]) -> String {
    if module.is_empty() {
        "lib".into()
    } else {
        module.join("/")
    }
}

impl Graph {
    /// Follows the non-test `mod x;` declarations from the crate root `root` (a path in
    /// `files`, e.g. `lib.rs`); `files` maps a path relative to the source folder to its text.
    fn new(files: &BTreeMap<String, String>, root: &str) -> Self {
        let mut g = Graph {
            modules: BTreeMap::new(),
            named: BTreeMap::new(),
            defines: BTreeMap::new(),
        };
        // (module path, file path, folder its children live in)
        let mut todo = vec![(Vec::<String>::new(), root.to_string(), String::new())];
        while let Some((module, file, dir)) = todo.pop() {
            let Some(text) = files.get(&file) else {
                continue;
            };
            let Scan {
                named,
                mods,
                defines,
            } = scan(text);
            for m in mods {
                let mut child = module.clone();
                child.push(m.clone());
                let flat = format!("{dir}{m}.rs");
                let nested = format!("{dir}{m}/mod.rs");
                let path = if files.contains_key(&flat) {
                    flat
                } else {
                    nested
                };
                todo.push((child, path, format!("{dir}{m}/")));
            }
            g.modules.insert(module.clone(), node(&module));
            g.named.insert(node(&module), named);
            g.defines.insert(node(&module), defines);
        }
        g
    }

    fn is_module(&self, m: &[String]) -> bool {
        self.modules.contains_key(m)
    }

    /// The names a module's `use` items bind.
    fn uses(&self, module: &[String]) -> impl Iterator<Item = &Named> {
        self.named[&node(module)]
            .iter()
            .filter(|n| n.binds.is_some())
    }

    /// The module that defines what a path named in `module` stands for, if it is one of this
    /// crate's: the deepest module the path names, and through that module's `use` items when
    /// the next segment is a name it imports rather than defines (so `super::X`, where the
    /// parent re-exports `X` from a child, is an edge to that child). A glob re-export is not
    /// followed: a name it brings in is an edge to the module holding the glob (conservative).
    fn resolve(&self, module: &[String], segs: &[String], depth: usize) -> Option<Vec<String>> {
        if depth > 8 {
            return None;
        }
        let first = segs.first()?;
        let (mut base, rest) = match first.as_str() {
            "crate" => (Vec::new(), &segs[1..]),
            "self" => (module.to_vec(), &segs[1..]),
            "super" => {
                let mut base = module.to_vec();
                let mut k = 0;
                while segs.get(k).is_some_and(|s| s == "super") {
                    base.pop();
                    k += 1;
                }
                (base, &segs[k..])
            }
            "::" => return None,
            name => {
                if let Some(u) = self.uses(module).find(|u| u.binds.as_deref() == Some(name)) {
                    // A name a `use` binds: resolve what it stands for.
                    let mut full = u.segments.clone();
                    full.extend(segs[1..].iter().cloned());
                    return self.resolve(module, &full, depth + 1);
                }
                let mut child = module.to_vec();
                child.push(name.to_string());
                let mut sibling = module[..module.len().saturating_sub(1)].to_vec();
                sibling.push(name.to_string());
                if self.is_module(&child) {
                    (child, &segs[1..])
                } else if !module.is_empty() && self.is_module(&sibling) {
                    (sibling, &segs[1..])
                } else {
                    return None;
                }
            }
        };
        let mut k = 0;
        while let Some(s) = rest.get(k) {
            base.push(s.clone());
            if !self.is_module(&base) {
                base.pop();
                break;
            }
            k += 1;
        }
        let via = rest.get(k).and_then(|item| {
            let imported = !self.defines[&node(&base)].contains(item);
            let u = self.uses(&base).find(|u| u.binds.as_ref() == Some(item));
            u.filter(|_| imported).map(|u| u.segments.clone())
        });
        if let Some(mut full) = via {
            // `base` imports the item (a re-export, say): the edge goes to where it comes from.
            full.extend(rest[k + 1..].iter().cloned());
            return self.resolve(&base, &full, depth + 1).or(Some(base));
        }
        Some(base)
    }

    /// Every edge A -> B with the first place A names B (`line: path`).
    fn edges(&self) -> BTreeMap<String, BTreeMap<String, String>> {
        let mut out: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
        for (module, from) in &self.modules {
            let named = &self.named[from];
            let entry = out.entry(from.clone()).or_default();
            for n in named {
                if let Some(to) = self.resolve(module, &n.segments, 0) {
                    let to = node(&to);
                    if to != *from {
                        entry.entry(to).or_insert_with(|| {
                            format!("line {}: {}", n.line, n.segments.join("::"))
                        });
                    }
                }
            }
        }
        out
    }
}

type Edges = BTreeMap<String, BTreeMap<String, String>>;

/// The strongly connected components of more than one node: each one holds every circle
/// through its nodes.
fn components(edges: &Edges) -> Vec<Vec<String>> {
    // Tarjan's algorithm, recursive (the graphs have a few hundred nodes).
    struct T<'a> {
        edges: &'a Edges,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<&'a str>>,
    }
    fn visit<'a>(t: &mut T<'a>, v: &'a str) {
        let n = t.index.len();
        t.index.insert(v, n);
        t.low.insert(v, n);
        t.stack.push(v);
        t.on.insert(v);
        let targets: Vec<&'a str> = t
            .edges
            .get(v)
            .map_or(Vec::new(), |m| m.keys().map(String::as_str).collect());
        for w in targets {
            if !t.index.contains_key(w) {
                visit(t, w);
                let lw = t.low[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(lw);
            } else if t.on.contains(w) {
                let iw = t.index[w];
                let lv = t.low.get_mut(v).expect("visited");
                *lv = (*lv).min(iw);
            }
        }
        if t.low[v] == t.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = t.stack.pop() {
                t.on.remove(w);
                comp.push(w);
                if w == v {
                    break;
                }
            }
            if comp.len() > 1 {
                comp.sort();
                t.out.push(comp);
            }
        }
    }
    let mut t = T {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !t.index.contains_key(v.as_str()) {
            visit(&mut t, v);
        }
    }
    let mut comps: Vec<Vec<String>> = t
        .out
        .into_iter()
        .map(|c| c.into_iter().map(str::to_string).collect())
        .collect();
    comps.sort();
    comps
}

/// A component's members and the edges between them, with where each is named.
fn describe(comp: &[String], edges: &Edges) -> String {
    let mut text = format!("circle between {}:", comp.join(", "));
    for a in comp {
        for (b, at) in &edges[a] {
            if comp.contains(b) {
                text.push_str(&format!("\n    {a} -> {b} ({at})"));
            }
        }
    }
    text
}

/// The circles of one crate given as file texts under its source folder, and its file count.
fn crate_circles(files: &BTreeMap<String, String>, root: &str) -> (usize, Vec<String>) {
    let g = Graph::new(files, root);
    let edges = g.edges();
    let circles = components(&edges)
        .iter()
        .map(|c| describe(c, &edges))
        .collect();
    (g.modules.len(), circles)
}

fn read_tree(dir: &Path, prefix: &str, out: &mut BTreeMap<String, String>) {
    for entry in std::fs::read_dir(dir).expect("source folder reads") {
        let path = entry.expect("entry").path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if path.is_dir() {
            read_tree(&path, &format!("{prefix}{name}/"), out);
        } else if name.ends_with(".rs") {
            out.insert(
                format!("{prefix}{name}"),
                std::fs::read_to_string(&path).expect("source reads"),
            );
        }
    }
}

#[test]
fn no_crate_has_an_import_circle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // (source folder, crate root, fewest files it has: the scan cannot pass on an empty tree)
    let crates = [
        ("pmb-core/src", "lib.rs", 30),
        ("pmb-macros/src", "lib.rs", 1),
        ("pmb-macros/codegen/src", "lib.rs", 20),
        ("generated/src", "lib.rs", 5),
        ("src", "lib.rs", 40),
        ("benches", "lib.rs", 1),
        ("pmb-python/src", "lib.rs", 1),
    ];
    let mut circles = Vec::new();
    for (dir, lib, fewest) in crates {
        let mut files = BTreeMap::new();
        read_tree(&root.join(dir), "", &mut files);
        let (count, cs) = crate_circles(&files, lib);
        assert!(
            count >= fewest,
            "{dir}: found only {count} source files from {lib}"
        );
        circles.extend(cs.into_iter().map(|c| format!("{dir}: {c}")));
    }
    assert!(
        circles.is_empty(),
        "import circles:\n{}",
        circles.join("\n")
    );
}

/// The checker on small synthetic trees: it finds a circle of each import form, so its pass on
/// the real trees means something.
mod checker {
    use super::*;

    fn tree(files: &[(&str, &str)]) -> BTreeMap<String, String> {
        files
            .iter()
            .map(|(p, t)| (p.to_string(), t.to_string()))
            .collect()
    }

    /// Every circle, described.
    fn found(files: &[(&str, &str)]) -> Vec<String> {
        let edges = Graph::new(&tree(files), "lib.rs").edges();
        components(&edges)
            .iter()
            .map(|c| describe(c, &edges))
            .collect()
    }

    fn edges(files: &[(&str, &str)]) -> Vec<(String, String)> {
        let g = Graph::new(&tree(files), "lib.rs");
        g.edges()
            .into_iter()
            .flat_map(|(a, to)| to.into_keys().map(move |b| (a.clone(), b)))
            .collect()
    }

    fn pair(a: &str, b: &str) -> (String, String) {
        (a.to_string(), b.to_string())
    }

    #[test]
    fn a_crate_path_circle_is_found() {
        let c = found(&[
            ("lib.rs", "mod a;\nmod b;\n"),
            ("a.rs", "use crate::b::X;\n"),
            ("b.rs", "pub struct X;\nfn f() { crate::a::g(); }\n"),
        ]);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(c[0].starts_with("circle between a, b:"), "{}", c[0]);
        assert!(c[0].contains("b -> a (line 2: crate::a::g)"), "{}", c[0]);
    }

    #[test]
    fn a_super_path_circle_is_found() {
        let c = found(&[
            ("lib.rs", "mod a;\nmod b;\n"),
            ("a.rs", "use super::b::X;\n"),
            ("b.rs", "fn f() { super::a::g() }\n"),
        ]);
        assert_eq!(c.len(), 1, "{c:?}");
        // A child naming its parent's item is an edge; the parent declaring it is not.
        let c = found(&[
            ("lib.rs", "mod m;\n"),
            ("m/mod.rs", "mod c;\npub fn f() { c::g() }\n"),
            ("m/c.rs", "pub fn g() { super::f() }\n"),
        ]);
        assert_eq!(
            c,
            [
                "circle between m, m/c:\n    m -> m/c (line 2: c::g)\n    m/c -> m (line 1: super::f)"
            ]
        );
        assert!(
            found(&[
                ("lib.rs", "mod m;\n"),
                ("m/mod.rs", "mod c;\n"),
                ("m/c.rs", "fn g() { super::f() }\n")
            ])
            .is_empty()
        );
    }

    #[test]
    fn a_sibling_circle_is_found() {
        let c = found(&[
            ("lib.rs", "mod m;\n"),
            ("m/mod.rs", "mod a;\nmod b;\n"),
            ("m/a.rs", "pub fn f() { b::g() }\n"),
            ("m/b.rs", "pub fn g() { a::f() }\n"),
        ]);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(c[0].starts_with("circle between m/a, m/b:"), "{}", c[0]);
        // Through a name a `use` binds, and through `self::`.
        let c = found(&[
            ("lib.rs", "mod m;\n"),
            ("m/mod.rs", "mod a;\npub fn f() { self::a::g() }\n"),
            (
                "m/a.rs",
                "use super::f as parent;\npub fn g() { parent() }\n",
            ),
        ]);
        assert_eq!(c.len(), 1, "{c:?}");
    }

    #[test]
    fn use_groups_are_read_to_their_leaves() {
        let files = [
            ("lib.rs", "mod a;\nmod b;\n"),
            ("a.rs", "use crate::{x::Y, b::{c::{self, Z}, d}};\n"),
            ("b/mod.rs", "pub mod c;\npub mod d;\n"),
            ("b/c.rs", "pub struct Z;\n"),
            ("b/d.rs", "use crate::a::*;\n"),
        ];
        let e = edges(&files);
        assert_eq!(
            e,
            [
                pair("a", "b/c"),
                pair("a", "b/d"),
                pair("a", "lib"),
                pair("b/d", "a")
            ]
        );
        assert_eq!(found(&files).len(), 1);
        // `d` bound by the group, named later in code.
        let e = edges(&[
            ("lib.rs", "mod a;\nmod b;\n"),
            ("a.rs", "use crate::b::{d};\nfn f() { d::e::g() }\n"),
            ("b/mod.rs", "mod d;\n"),
            ("b/d/mod.rs", "mod e;\n"),
            ("b/d/e.rs", "\n"),
        ]);
        assert_eq!(e, [pair("a", "b/d"), pair("a", "b/d/e")]);
    }

    #[test]
    fn a_path_resolves_to_the_deepest_module() {
        let e = edges(&[
            ("lib.rs", "mod a;\nmod z;\n"),
            ("a/mod.rs", "mod b;\n"),
            ("a/b.rs", "\n"),
            (
                "z.rs",
                "fn f() { crate::a::b::C::new(); crate::a::Q::new(); }\n",
            ),
        ]);
        assert_eq!(e, [pair("z", "a"), pair("z", "a/b")]);
    }

    #[test]
    fn comments_strings_and_test_code_are_not_read() {
        let b = r####"
// crate::a::f
/* crate::a::f /* nested */ crate::a::f */
/// crate::a::f
const S: &str = "crate::a::f \" crate::a::f";
const R: &str = r#"crate::a::f " crate::a::f"#;
const C: char = '"';
fn l<'a>(x: &'a str) -> &'a str { x }
#[cfg(test)]
mod tests {
    use crate::a::f;
}
#[cfg(test)]
#[allow(unused)]
use crate::a::g;
#[cfg(test)]
mod more;
#[cfg(test)]
fn helper() -> u8 { crate::a::h() }
pub fn kept() {}
"####;
        let files = [
            ("lib.rs", "mod a;\nmod b;\n"),
            ("a.rs", "use crate::b::kept;\n"),
            ("b.rs", b),
            ("b/more.rs", "use crate::a::f;\n"),
        ];
        assert!(found(&files).is_empty(), "{:?}", found(&files));
        assert_eq!(edges(&files), [pair("a", "b")]);
        // The same file with one real use after all that is a circle: the stripping stops.
        let b2 = format!("{b}\nfn g() {{ crate::a::f() }}\n");
        let files = [
            ("lib.rs", "mod a;\nmod b;\n"),
            ("a.rs", "use crate::b::kept;\n"),
            ("b.rs", &b2),
        ];
        assert_eq!(found(&files).len(), 1);
    }

    #[test]
    fn extern_paths_are_no_edges() {
        let e = edges(&[
            ("lib.rs", "mod a;\nmod b;\n"),
            (
                "a.rs",
                "use ::b::X;\nuse other::b;\nfn f() { b::g(); std::mem::drop(1); }\n",
            ),
            ("b.rs", "\n"),
        ]);
        assert!(e.is_empty(), "{e:?}");
    }

    #[test]
    fn a_parent_and_its_children_naming_each_other_are_a_circle() {
        // The children name the parent's shared item and the parent names theirs.
        let c = found(&[
            ("lib.rs", "mod m;\n"),
            (
                "m/mod.rs",
                "mod a;\nmod b;\npub struct S;\nfn f() { a::g(); b::h(); }\n",
            ),
            ("m/a.rs", "use super::S;\n"),
            ("m/b.rs", "use super::S;\nuse super::a::g;\n"),
        ]);
        assert_eq!(c.len(), 1, "{c:?}");
        assert!(c[0].starts_with("circle between m, m/a, m/b:"), "{}", c[0]);
        // The same folder with the shared item in a leaf of its own: no circle.
        let c = found(&[
            ("lib.rs", "mod m;\n"),
            (
                "m/mod.rs",
                "mod a;\nmod b;\nmod s;\npub use s::S;\nfn f() { a::g(); b::h(); }\n",
            ),
            ("m/s.rs", "pub struct S;\n"),
            ("m/a.rs", "use super::s::S;\n"),
            ("m/b.rs", "use super::S;\nuse super::a::g;\n"),
        ]);
        assert!(c.is_empty(), "{c:?}");
    }

    #[test]
    fn a_re_export_leads_to_the_file_it_comes_from() {
        let files = |reexport: &str| {
            let m = format!("mod c;\nmod d;\n{reexport}\nfn f() {{ d::g() }}\n");
            tree(&[
                ("lib.rs", "mod a;\n"),
                ("a/mod.rs", &m),
                ("a/c.rs", "pub struct X;\n"),
                ("a/d.rs", "use super::X;\npub fn g() {}\n"),
            ])
        };
        let named = Graph::new(&files("pub use c::X;"), "lib.rs").edges();
        let to = |a: &str| named[a].keys().cloned().collect::<Vec<_>>();
        assert_eq!(
            (to("a"), to("a/d")),
            (vec!["a/c".into(), "a/d".into()], vec!["a/c".into()])
        );
        assert!(components(&named).is_empty());
        // A glob re-export is not followed: `X` counts as the parent's, a circle.
        let glob = Graph::new(&files("pub use c::*;"), "lib.rs").edges();
        assert_eq!(
            components(&glob),
            [vec!["a".to_string(), "a/d".to_string()]]
        );
    }
}

//! Fuzzing the declaration parser on the stable toolchain (cargo-fuzz needs nightly): a
//! grammar-aware proptest generator of declarations, token-level mutations of the six paper
//! declarations, and deep nesting. `pmb_codegen::expand` must answer every input with code
//! or `compile_error!`s, never a panic; nesting deeper than the parser's bound is refused
//! before it can overflow the stack (proved on a thread with a small stack). Bounded: 512
//! cases in all, deterministic, no persistence files.

use pmb_codegen::expand;
use pmb_codegen::parse::MAX_DEPTH;
use pmb_codegen::proc_macro2::TokenStream;
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The stack of the thread that expands the deep declarations, bytes. The deepest nesting
/// accepted ([`MAX_DEPTH`] levels) must fit in it, and deeper input must be refused in it.
const SMALL_STACK: usize = 256 * 1024;

fn runner(cases: u32) -> TestRunner {
    let config = Config {
        cases,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

/// Expands `src`, `None` if it is not even a token stream (unbalanced delimiters); panics
/// (failing the test) with the source when `expand` panics.
fn expand_str(src: &str) -> Option<String> {
    let ts: TokenStream = src.parse().ok()?;
    match catch_unwind(AssertUnwindSafe(|| expand(ts).to_string())) {
        Ok(out) => Some(out),
        Err(_) => panic!("pmb_codegen::expand panicked on:\n{src}"),
    }
}

// ---------------------------------------------------------------- the grammar generator

/// Symbols: the declared ones, touch-down and gravity names (reserved), unknown ones and
/// Rust keywords.
const SYMBOLS: &[&str] = &[
    "x", "x", "x", "a", "b", "c", "d", "R", "e", "p", "q", "g", "x0", "y0", "vx0", "vy0", "y",
    "dy", "t", "pi", "self", "fn", "tan",
];
const NUMBERS: &[&str] = &[
    "0",
    "1",
    "2",
    "3",
    "0.5",
    "1.0",
    "1e300",
    "1e-300",
    "1e400",
    "0.0",
    "123456789012345678901",
];
const EXPONENTS: &[&str] = &[
    "2",
    "3",
    "4",
    "6",
    "0",
    "1",
    "-1",
    "-2",
    "0.5",
    "2.5",
    "1e10",
    "99999999999999999999",
    "(1/2)",
    "n",
    "x",
    "(2)",
    "-0.5",
];
const FUNCTIONS: &[&str] = &[
    "sqrt", "sin", "cos", "exp", "ln", "tan", "abs", "y", "dy", "d2y",
];
const BINOPS: &[&str] = &["+", "-", "*", "/", "+", "*", "%", "==", "&&"];

fn pick(list: &'static [&'static str]) -> impl Strategy<Value = String> {
    proptest::sample::select(list).prop_map(str::to_string)
}

/// Random expressions over `+ - * / ^` and the functions, with the odd foreign operator.
fn expr() -> impl Strategy<Value = String> {
    let leaf = prop_oneof![3 => pick(SYMBOLS), 1 => pick(NUMBERS)];
    leaf.prop_recursive(5, 48, 3, |inner| {
        prop_oneof![
            4 => (inner.clone(), pick(BINOPS), inner.clone())
                .prop_map(|(a, o, b)| format!("{a} {o} {b}")),
            2 => (inner.clone(), pick(EXPONENTS)).prop_map(|(a, e)| format!("{a}^{e}")),
            2 => (pick(FUNCTIONS), inner.clone()).prop_map(|(f, a)| format!("{f}({a})")),
            1 => (pick(FUNCTIONS), inner.clone(), inner.clone())
                .prop_map(|(f, a, b)| format!("{f}({a}, {b})")),
            1 => inner.clone().prop_map(|a| format!("({a})")),
            1 => inner.prop_map(|a| format!("-{a}")),
        ]
    })
}

fn names() -> impl Strategy<Value = String> {
    proptest::collection::vec(pick(SYMBOLS), 0..5).prop_map(|v| v.join(", "))
}

fn params() -> impl Strategy<Value = String> {
    proptest::collection::vec((pick(SYMBOLS), pick(NUMBERS), any::<bool>()), 0..3).prop_map(|v| {
        v.into_iter()
            .map(|(n, x, neg)| format!("{n} = {}{x}", if neg { "-" } else { "" }))
            .collect::<Vec<_>>()
            .join(", ")
    })
}

fn condition() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => pick(&["position", "velocity", "acceleration"]),
        1 => pick(&["jerk", "pos", "y0"]),
        2 => (expr(), expr()).prop_map(|(l, r)| format!("{l} = {r}")),
        1 => (expr(), expr()).prop_map(|(l, r)| format!("{l} == {r}")),
    ]
}

fn section() -> impl Strategy<Value = String> {
    prop_oneof![
        4 => expr().prop_map(|e| format!("path: y = {e},")),
        1 => expr().prop_map(|e| format!("path: {e},")),
        3 => names().prop_map(|n| format!("unknowns: {n},")),
        2 => params().prop_map(|p| format!("params: {p},")),
        3 => proptest::collection::vec(condition(), 0..4)
            .prop_map(|c| format!("fit: {},", c.join(", "))),
        1 => proptest::collection::vec((pick(SYMBOLS), expr()), 0..3).prop_map(|g| {
            let g: Vec<String> = g.into_iter().map(|(n, e)| format!("{n} = {e}")).collect();
            format!("guess: {},", g.join(", "))
        }),
        1 => (expr(), pick(&[">", "<", ">=", "<=", "=", "!="]), expr())
            .prop_map(|(l, c, r)| format!("require: {l} {c} {r},")),
        1 => prop_oneof![
            Just("mirror".to_string()),
            Just("force_zero".to_string()),
            expr().prop_map(|e| format!("x = {e}")),
            pick(SYMBOLS),
        ]
        .prop_map(|e| format!("end: {e},")),
        1 => pick(&["unknown", "param", "paths", "fits", "ends"])
            .prop_map(|s| format!("{s}: a, b,")),
    ]
}

/// A whole declaration: doc comment, visibility, name, and 0..8 sections in any order.
fn declaration() -> impl Strategy<Value = String> {
    (
        any::<bool>(),
        pick(&["pub", "", "pub(crate)", "pub(super)"]),
        pick(&["Fuzzed", "Circle", "fn", "x", "_"]),
        proptest::collection::vec(section(), 0..8),
        any::<bool>(),
    )
        .prop_map(|(doc, vis, name, sections, trailing)| {
            let mut s = String::new();
            if doc {
                s.push_str("/// A fuzzed family.\n");
            }
            s.push_str(&format!("{vis} {name} {{\n"));
            for sec in sections {
                s.push_str("    ");
                s.push_str(&sec);
                s.push('\n');
            }
            if trailing {
                s.push_str("    extra tokens here\n");
            }
            s.push('}');
            s
        })
}

#[test]
fn random_declarations_give_errors_never_panics() {
    let mut expanded = 0usize;
    let mut valid = 0usize;
    runner(256)
        .run(&declaration(), |src| {
            if let Some(out) = expand_str(&src) {
                prop_assert!(!out.is_empty(), "empty expansion for:\n{src}");
            }
            Ok(())
        })
        .unwrap();
    // The same strategy once more, counting outcomes (the runner's closure is `Fn`).
    let mut r = runner(64);
    let strategy = declaration();
    for _ in 0..64 {
        let src = strategy.new_tree(&mut r).unwrap().current();
        if let Some(out) = expand_str(&src) {
            expanded += 1;
            if !out.contains("compile_error") {
                valid += 1;
            }
        }
    }
    assert!(expanded >= 48, "only {expanded} of 64 declarations lexed");
    // The generator reaches the errors, not only the happy path.
    assert!(valid < expanded, "no declaration was refused");
}

/// A declaration the generator gets right by construction: expands without errors.
#[test]
fn well_formed_generated_declarations_expand() {
    let good = "pub Fuzzed { path: y = a*x^4 + b*x^2 + c, unknowns: a, b, c, \
                fit: position, velocity, acceleration, }";
    let out = expand_str(good).unwrap();
    assert!(!out.contains("compile_error"), "{out}");
}

// ---------------------------------------------------------------- token-level mutations

const PAPER: [&str; 6] = [
    "circle",
    "quadratic",
    "quartic",
    "sextic",
    "tuned_quartic",
    "free_sextic",
];
const PUNCTUATION: &[&str] = &[
    ",", ":", ";", "=", "==", "(", ")", "{", "}", "[", "]", "^", "^^", "-", "--", "+", "*", "/",
    "!", "#", "<", ">", ".", "..", "@", "&", "|", "?", "'", "0", "x", "1e999",
];

#[test]
fn mutated_paper_declarations_give_errors_never_panics() {
    let bases: Vec<Vec<String>> = PAPER
        .iter()
        .map(|m| {
            super::snapshots::declaration_tokens(m)
                .to_string()
                .split_whitespace()
                .map(str::to_string)
                .collect()
        })
        .collect();
    // Every base expands cleanly before it is mutated.
    for (m, b) in PAPER.iter().zip(&bases) {
        let out = expand_str(&b.join(" ")).unwrap();
        assert!(!out.contains("compile_error"), "{m}: {out}");
    }
    let edit = (
        0..4u8,
        any::<prop::sample::Index>(),
        any::<prop::sample::Index>(),
        0..PUNCTUATION.len(),
    );
    let strategy = (0..bases.len(), proptest::collection::vec(edit, 1..6));
    runner(192)
        .run(&strategy, |(base, edits)| {
            let mut toks = bases[base].clone();
            for (kind, i, j, p) in edits {
                if toks.is_empty() {
                    break;
                }
                let (i, j) = (i.index(toks.len()), j.index(toks.len()));
                match kind {
                    0 => {
                        toks.remove(i);
                    }
                    1 => {
                        let t = toks[i].clone();
                        toks.insert(i, t);
                    }
                    2 => toks.swap(i, j),
                    _ => toks.insert(i, PUNCTUATION[p].to_string()),
                }
            }
            let src = toks.join(" ");
            if let Some(out) = expand_str(&src) {
                prop_assert!(!out.is_empty(), "empty expansion for:\n{src}");
            }
            Ok(())
        })
        .unwrap();
}

// ---------------------------------------------------------------- deep nesting

/// `x` wrapped `depth` times in one kind of nesting.
fn nest(kind: u8, depth: usize) -> String {
    let mut e = "x".to_string();
    for i in 0..depth {
        e = match kind {
            0 => format!("({e})"),
            1 => format!("sqrt({e})"),
            2 => format!("-{e}"),
            3 => format!("{e}^2"),
            4 => format!("2^{e}"),
            _ => match i % 4 {
                0 => format!("({e} + 1)"),
                1 => format!("cos({e})"),
                2 => format!("-({e})"),
                _ => format!("(x*{e})^2"),
            },
        };
    }
    e
}

/// Where the deep expression goes in an otherwise valid declaration.
fn deep_declaration(place: u8, e: &str) -> String {
    match place {
        0 => format!(
            "pub Deep {{ path: y = a*x^2 + b + 0*{e}, unknowns: a, b, fit: position, velocity, }}"
        ),
        1 => format!("pub Deep {{ path: y = a*x^2 + b, unknowns: a, b, fit: position, {e} = 0, }}"),
        2 => format!(
            "pub Deep {{ path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity, require: {e} > 0, }}"
        ),
        _ => format!(
            "pub Deep {{ path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: position, velocity, guess: c = 1, R = {e}, }}"
        ),
    }
}

/// Runs `f` on a thread with [`SMALL_STACK`] bytes of stack.
fn on_small_stack<T: Send + 'static>(f: impl FnOnce() -> T + Send + 'static) -> T {
    std::thread::Builder::new()
        .name("small-stack".into())
        .stack_size(SMALL_STACK)
        .spawn(f)
        .expect("spawn")
        .join()
        .unwrap_or_else(|_| panic!("the expansion panicked on the small stack"))
}

#[test]
fn deep_nesting_is_refused_before_it_overflows_a_small_stack() {
    // Deterministic depths around the bound and far beyond it, every kind, every place.
    let mut cases = Vec::new();
    for kind in 0..6u8 {
        for depth in [MAX_DEPTH / 2, MAX_DEPTH + 8, 120, 200] {
            cases.push((kind, depth, (kind + depth as u8) % 4));
        }
    }
    // And random ones (64 in all).
    let mut r = runner(40);
    let strategy = (0..6u8, 1usize..=200, 0..4u8);
    for _ in 0..40 {
        cases.push(strategy.new_tree(&mut r).unwrap().current());
    }
    assert_eq!(cases.len(), 64);
    let results = on_small_stack(move || {
        cases
            .into_iter()
            .map(|(kind, depth, place)| {
                let src = deep_declaration(place, &nest(kind, depth));
                let ts: TokenStream = src.parse().expect("balanced by construction");
                let out = catch_unwind(AssertUnwindSafe(|| expand(ts).to_string()));
                (kind, depth, place, out.ok())
            })
            .collect::<Vec<_>>()
    });
    for (kind, depth, place, out) in results {
        let out = out.unwrap_or_else(|| panic!("kind {kind} depth {depth} place {place}: panic"));
        // Each level of these kinds is at least one level of the parser's count.
        if depth > MAX_DEPTH + 4 {
            assert!(
                out.contains("compile_error") && out.contains("nested too deeply"),
                "kind {kind} depth {depth} place {place}: not refused:\n{}",
                &out[..out.len().min(400)]
            );
        }
    }
}

// ---------------------------------------------------------------- the text path

/// The run-time front end on `src` (`pmb::runtime::Family::parse`: lexing, the macro's front
/// end, the diagnostics and their rendering): a family or diagnostics, never a panic, and
/// within a bounded time. `true` when it was accepted.
fn parse_text(src: &str) -> bool {
    let t = std::time::Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        pmb::runtime::Family::parse(src).map_err(|d| {
            let rendered = d.to_string();
            assert!(rendered.starts_with("error: "), "{rendered}");
            assert!(!d.items().is_empty());
            for item in d.items() {
                assert!(item.bytes.start <= item.bytes.end && item.bytes.end <= src.len());
            }
        })
    }));
    let took = t.elapsed();
    assert!(took.as_secs_f64() < 5.0, "{took:?} for:\n{src}");
    match outcome {
        Ok(r) => r.is_ok(),
        Err(_) => panic!("pmb::runtime::Family::parse panicked on:\n{src}"),
    }
}

#[test]
fn random_texts_give_diagnostics_never_panics() {
    runner(128)
        .run(&declaration(), |src| {
            parse_text(&src);
            Ok(())
        })
        .unwrap();
    assert!(parse_text(
        "pub Fuzzed { path: y = a*x^4 + b*x^2 + c, unknowns: a, b, c, \
         fit: position, velocity, acceleration, }"
    ));
}

/// Character-level edits of the paper's declaration files: what only a text has (unbalanced
/// delimiters, broken literals and comments, stray non-ASCII) reaches the lexer too.
#[test]
fn mutated_family_files_give_diagnostics_never_panics() {
    let root = super::snapshots::root().join("examples/families");
    let bases: Vec<String> = [
        "circle",
        "quadratic",
        "quartic",
        "sextic",
        "tuned-quartic",
        "free-sextic",
        "octic",
        "cosine-bump",
        "takeoff-quintic",
    ]
    .iter()
    .map(|n| std::fs::read_to_string(root.join(format!("{n}.family"))).unwrap())
    .collect();
    for b in &bases {
        assert!(parse_text(b), "{b}");
    }
    const INSERTS: &[&str] = &[
        "(", ")", "{", "}", "[", "]", "\"", "'", "/*", "*/", "//", "\n", "é", "∂", "1e", "0x",
        "1.2.3", "r#", "b'", "\\", "#", "!", "^", "=", ",", ":", "x", "\u{0}",
    ];
    let edit = (0..3u8, any::<prop::sample::Index>(), 0..INSERTS.len());
    let strategy = (0..bases.len(), proptest::collection::vec(edit, 1..5));
    runner(192)
        .run(&strategy, |(base, edits)| {
            let mut chars: Vec<char> = bases[base].chars().collect();
            for (kind, at, ins) in edits {
                if chars.is_empty() {
                    break;
                }
                let i = at.index(chars.len());
                match kind {
                    0 => {
                        chars.remove(i);
                    }
                    1 => {
                        let c = chars[i];
                        chars.insert(i, c);
                    }
                    _ => {
                        for (k, c) in INSERTS[ins].chars().enumerate() {
                            chars.insert(i + k, c);
                        }
                    }
                }
            }
            parse_text(&chars.iter().collect::<String>());
            Ok(())
        })
        .unwrap();
}

/// Deep nesting as text, up to far beyond anything the lexer could recurse on: refused with
/// a diagnostic on a small stack.
#[test]
fn deep_nesting_in_a_text_is_refused_on_a_small_stack() {
    let results = on_small_stack(|| {
        let mut out = Vec::new();
        for depth in [MAX_DEPTH + 8, 1_000, 100_000] {
            for (open, close) in [
                ("(", ")"),
                ("sqrt(", ")"),
                ("-", ""),
                ("[", "]"),
                ("{", "}"),
            ] {
                let e = format!("{}x{}", open.repeat(depth), close.repeat(depth));
                let src = format!(
                    "pub Deep {{ path: y = a*x^2 + b + 0*{e}, unknowns: a, b, fit: position, velocity }}"
                );
                let r = catch_unwind(AssertUnwindSafe(|| {
                    pmb::runtime::Family::parse(&src)
                        .map(|_| ())
                        .map_err(|d| d.to_string())
                }));
                out.push((depth, open, r.ok()));
            }
        }
        out
    });
    for (depth, open, r) in results {
        let r = r.unwrap_or_else(|| panic!("depth {depth} `{open}`: panic"));
        let e = r.expect_err("refused");
        assert!(e.starts_with("error: "), "{e}");
        if open == "(" || open == "sqrt(" || open == "-" {
            assert!(
                e.contains("nested too deeply"),
                "depth {depth} `{open}`: {e}"
            );
        }
    }
}

// ---------------------------------------------------------------- hostile powers

/// Exponents of the power towers: at, under and past `parse::MAX_EXPONENT` (1024) once
/// combined, of either sign.
const TOWER_EXPONENTS: &[i64] = &[1024, 1000, 512, 33, 32, 3, 2, -1, -2, -32, -1024];

/// A product of power towers of `x` (`((x^e1)^e2)*x^e3 ...`) with the largest size its
/// exponent reaches as it is written, computed here in i128 (the towers level by level,
/// the product factor by factor left to right): the independent account of whether the
/// declaration passes the limit.
fn towers() -> impl Strategy<Value = (String, i128)> {
    let tower = proptest::collection::vec(proptest::sample::select(TOWER_EXPONENTS), 1..5);
    proptest::collection::vec(tower, 1..5).prop_map(|towers| {
        let (mut text, mut peak, mut sum) = (Vec::new(), 0i128, 0i128);
        for exps in towers {
            let (mut t, mut e) = ("x".to_string(), 1i128);
            for k in exps {
                t = format!(
                    "({t})^{}",
                    if k < 0 {
                        format!("({k})")
                    } else {
                        k.to_string()
                    }
                );
                e *= i128::from(k);
                peak = peak.max(e.abs());
            }
            sum += e;
            if !text.is_empty() {
                peak = peak.max(sum.abs());
            }
            text.push(t);
        }
        (text.join("*"), peak)
    })
}

/// Issue 25: products of powers past the limit panicked in `sym`. Wherever they stand
/// (path, condition, guess, constraint, end: the touch-down's `x0` standing in for `x`
/// outside the path), a declaration is refused with "exponent too large" exactly when the
/// exponent passes 1024 in size somewhere as written, and never panics.
#[test]
fn power_towers_are_refused_exactly_past_the_limit() {
    let strategy = (towers(), 0..5usize);
    let mut refused = 0;
    let mut r = runner(96);
    for _ in 0..96 {
        let ((p, peak), at) = strategy.new_tree(&mut r).unwrap().current();
        let q = p.replace('x', "x0");
        let src = match at {
            0 => format!(
                "pub T {{ path: y = a*{p} + b, unknowns: a, b, fit: position, velocity, end: force_zero }}"
            ),
            1 => format!(
                "pub T {{ path: y = a*x^2 + b, unknowns: a, b, fit: position, y(0) = {q} }}"
            ),
            2 => format!(
                "pub T {{ path: y = c - sqrt(R^2 - x^2), unknowns: c, R, fit: position, velocity, guess: c = {q}, R = 1 }}"
            ),
            3 => format!(
                "pub T {{ path: y = a*x^2 + b, unknowns: a, b, fit: position, velocity, require: a < {q} }}"
            ),
            _ => format!(
                "pub T {{ path: y = a*x^3 + b, unknowns: a, b, fit: position, velocity, end: x = 1 + {q} }}"
            ),
        };
        let out = expand_str(&src).expect("balanced");
        let said = out.contains("exponent too large");
        assert_eq!(said, peak > 1024, "peak {peak}:\n{src}\n{out}");
        refused += usize::from(said);
    }
    // Both outcomes are exercised.
    assert!((10..86).contains(&refused), "{refused} of 96 refused");
}

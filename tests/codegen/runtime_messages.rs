//! The run-time front end (`pmb::runtime::Family::parse`) gives the macro's own errors: for
//! every compile-fail case of the UI suite (`generated/tests/ui/*/*.rs`), the declaration's
//! text, read at run time, yields the `.stderr`'s `error:` messages in the same order, at the
//! same lines and columns (the text is the file with everything outside `family! { ... }`
//! blanked, so positions are the file's).

use super::snapshots::root;

/// Every case, with the reason when it is not compared (none so far: every case's errors
/// are the declaration's own, the fallback expansion keeping uses of the type silent).
const SKIPPED: &[(&str, &str)] = &[];

/// `src` with everything outside the braces of its `family! { ... }` blanked (newlines
/// kept): the declaration's text at its own lines and columns.
fn declaration_in_place(src: &str) -> String {
    let start = src.find("family! {").expect("a family! invocation") + "family! {".len();
    let mut depth = 1usize;
    let mut end = start;
    for (i, c) in src[start..].char_indices() {
        match c {
            '{' => depth += 1,
            '}' => {
                depth -= 1;
                if depth == 0 {
                    end = start + i;
                    break;
                }
            }
            _ => {}
        }
    }
    let blank = |s: &str| -> String {
        s.chars()
            .map(|c| if c == '\n' { '\n' } else { ' ' })
            .collect()
    };
    format!(
        "{}{}{}",
        blank(&src[..start]),
        &src[start..end],
        blank(&src[end..])
    )
}

/// `(message, line, column)` of each `error:` of a trybuild `.stderr`.
fn expected(stderr: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = stderr.lines().collect();
    let mut out = Vec::new();
    for (k, l) in lines.iter().enumerate() {
        if let Some(msg) = l.strip_prefix("error: ") {
            let at = lines[k + 1]
                .trim_start()
                .strip_prefix("--> ")
                .expect("a location");
            let mut parts = at.rsplitn(3, ':');
            let col: usize = parts.next().unwrap().parse().unwrap();
            let line: usize = parts.next().unwrap().parse().unwrap();
            out.push((msg.to_string(), line, col));
        }
    }
    out
}

#[test]
fn every_ui_case_gives_the_macros_messages_at_its_places() {
    let ui = root().join("generated/tests/ui");
    let mut cases: Vec<_> = std::fs::read_dir(&ui)
        .unwrap()
        .flat_map(|d| std::fs::read_dir(d.unwrap().path()).unwrap())
        .map(|f| f.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .collect();
    cases.sort();
    let mut compared = 0;
    for case in &cases {
        let rel = case.strip_prefix(root().join("generated")).unwrap();
        let name = rel.display().to_string();
        if let Some((_, why)) = SKIPPED.iter().find(|(n, _)| *n == name) {
            eprintln!("skipped {name}: {why}");
            continue;
        }
        let src = std::fs::read_to_string(case).unwrap();
        let want = expected(&std::fs::read_to_string(case.with_extension("stderr")).unwrap());
        assert!(!want.is_empty(), "{name}: no error in its .stderr");
        let diags =
            pmb::runtime::Family::parse_named(&declaration_in_place(&src), &name).expect_err(&name);
        let got: Vec<(String, usize, usize)> = diags
            .items()
            .iter()
            .map(|d| (d.message.clone(), d.line, d.column))
            .collect();
        assert_eq!(got, want, "{name}:\n{diags}");
        // The rendering is rustc's: the same `error:` and `-->` lines as the .stderr.
        let rendered = diags.to_string();
        assert_eq!(expected(&rendered), want, "{name}:\n{rendered}");
        compared += 1;
    }
    assert_eq!(compared + SKIPPED.len(), cases.len());
    assert!(compared >= 30, "only {compared} UI cases compared");
    eprintln!("{compared} UI cases compared, {} skipped", SKIPPED.len());
}

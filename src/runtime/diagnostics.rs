//! A run-time family's errors as rustc writes a macro's: `error: <message>`, ` --> FILE:LINE:COL`,
//! the offending line and a caret line under the offending text, every error at once. The
//! messages are the macro's own (the same front end raises them, as `syn::Error`s whose spans
//! carry line and column: proc-macro2's `span-locations`); rendering is annotate-snippets',
//! the renderer rustc itself uses.

use std::fmt;
use std::io::Read;
use std::ops::Range;
use std::path::Path;
use std::str::FromStr;

use annotate_snippets::{AnnotationKind, Level, Renderer, Snippet};
use pmb_codegen::Plan;
use proc_macro2::{Span, TokenStream};

/// The most unknowns a run-time family may have.
pub const MAX_UNKNOWNS: usize = 8;
/// The most design parameters a run-time family may have.
pub const MAX_PARAMS: usize = 8;

/// The largest declaration file read, bytes: a declaration is a few hundred bytes, and the
/// front end's own limits (nesting, graph size) bound the work on anything it accepts.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// One error, at a place in the text when it has one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// The message, the macro's for the same mistake.
    pub message: String,
    /// 1-based line of the offending text's start; 0 when the error is about the whole file
    /// (it cannot be read, for example).
    pub line: usize,
    /// 1-based column (in characters) of the start.
    pub column: usize,
    /// Byte range of the offending text in the source.
    pub bytes: Range<usize>,
}

/// Every error of one declaration text, with the text they point into; `Display` renders
/// them as rustc does, separated by blank lines.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostics {
    origin: String,
    source: String,
    items: Vec<Diagnostic>,
}

impl Diagnostics {
    /// What the text is called in the diagnostics (the file's path, or `<text>`).
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Each error, in the order the front end found them.
    pub fn items(&self) -> &[Diagnostic] {
        &self.items
    }

    /// Each error's message.
    pub fn messages(&self) -> Vec<&str> {
        self.items.iter().map(|d| d.message.as_str()).collect()
    }

    /// One line per error, `FILE:LINE:COL: message` (the JSON error's message).
    pub fn summary(&self) -> String {
        self.items
            .iter()
            .map(|d| {
                if d.line == 0 {
                    format!("{}: {}", self.origin, d.message)
                } else {
                    format!("{}:{}:{}: {}", self.origin, d.line, d.column, d.message)
                }
            })
            .collect::<Vec<_>>()
            .join("; ")
    }

    /// A diagnostic about the whole file, without a place.
    pub(super) fn whole(origin: &str, message: String) -> Diagnostics {
        Diagnostics {
            origin: origin.to_string(),
            source: String::new(),
            items: vec![Diagnostic {
                message,
                line: 0,
                column: 0,
                bytes: 0..0,
            }],
        }
    }
}

impl fmt::Display for Diagnostics {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let renderer = Renderer::plain();
        for (k, d) in self.items.iter().enumerate() {
            if k > 0 {
                f.write_str("\n\n")?;
            }
            let text = if d.line == 0 {
                format!("error: {}", d.message)
            } else {
                renderer.render(&[Level::ERROR.primary_title(d.message.as_str()).element(
                    Snippet::source(self.source.as_str())
                        .path(self.origin.as_str())
                        .annotation(AnnotationKind::Primary.span(d.bytes.clone())),
                )])
            };
            f.write_str(text.trim_end())?;
        }
        Ok(())
    }
}

impl std::error::Error for Diagnostics {}

/// Line starts of a text, for turning proc-macro2's (line, char column) into bytes.
struct Lines<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Lines<'a> {
        let starts = std::iter::once(0)
            .chain(text.match_indices('\n').map(|(i, _)| i + 1))
            .collect();
        Lines { text, starts }
    }

    /// The byte offset of 1-based `line`, 0-based char `column`.
    fn offset(&self, line: usize, column: usize) -> usize {
        let Some(&start) = self.starts.get(line.saturating_sub(1)) else {
            return self.text.len();
        };
        self.text[start..]
            .char_indices()
            .nth(column)
            .map_or(self.text.len(), |(i, _)| start + i)
    }

    /// 1-based (line, char column) of a byte offset.
    fn line_col(&self, byte: usize) -> (usize, usize) {
        let line = self.starts.partition_point(|&s| s <= byte);
        let start = self.starts[line - 1];
        (line, self.text[start..byte].chars().count() + 1)
    }

    /// The last non-whitespace character's range (where "unexpected end" points).
    fn last_char(&self) -> Range<usize> {
        match self.text.trim_end().char_indices().next_back() {
            Some((i, c)) => i..i + c.len_utf8(),
            None => 0..0,
        }
    }
}

fn at(lines: &Lines<'_>, span: Span, message: String) -> Diagnostic {
    let (s, e) = (span.start(), span.end());
    let mut bytes = if s.line == 0 {
        // The call site: the error is about the input as a whole (its end, say).
        lines.last_char()
    } else {
        lines.offset(s.line, s.column)..lines.offset(e.line, e.column)
    };
    if bytes.end < bytes.start {
        bytes.end = bytes.start;
    }
    let (line, column) = if lines.text.is_empty() {
        (1, 1)
    } else {
        lines.line_col(bytes.start.min(lines.text.len()))
    };
    Diagnostic {
        message,
        line,
        column,
        bytes,
    }
}

/// The macro's front end on a text: tokens, then `pmb_codegen::front_end`, then the
/// run-time limits and the macro's limit on the emitted code (so the text is accepted
/// exactly when `family! { <text> }` compiles).
pub(super) fn front_end_text(text: &str, origin: &str) -> Result<Plan, Diagnostics> {
    let lines = Lines::new(text);
    let fail = |items: Vec<Diagnostic>| Diagnostics {
        origin: origin.to_string(),
        source: text.to_string(),
        items,
    };
    let tokens = match TokenStream::from_str(text) {
        Ok(t) => t,
        Err(e) => return Err(fail(vec![lex_error(&lines, e.span())])),
    };
    if let Some(open) = too_deep(&tokens) {
        return Err(fail(vec![at(
            &lines,
            open,
            format!(
                "the declaration is nested too deeply: more than {MAX_GROUP_DEPTH} levels of brackets"
            ),
        )]));
    }
    let plan = match pmb_codegen::front_end(tokens) {
        Ok(p) => p,
        Err(r) => {
            let mut errors = r.errors.into_iter();
            let mut items: Vec<Diagnostic> = errors
                .by_ref()
                .take(MAX_DIAGNOSTICS)
                .map(|e| at(&lines, e.span(), e.to_string()))
                .collect();
            let more = errors.count();
            if more > 0 {
                items.push(Diagnostic {
                    message: format!(
                        "{more} more error(s) not shown: a declaration's first {MAX_DIAGNOSTICS} errors are"
                    ),
                    line: 0,
                    column: 0,
                    bytes: 0..0,
                });
            }
            return Err(fail(items));
        }
    };
    let mut items = Vec::new();
    if let Some(extra) = plan.decl.unknowns.get(MAX_UNKNOWNS) {
        items.push(at(
            &lines,
            extra.span(),
            format!(
                "a run-time family may have at most {MAX_UNKNOWNS} unknowns; this one has {} (declare it with `family!` in Rust for more)",
                plan.unknowns.len()
            ),
        ));
    }
    if let Some(extra) = plan.decl.params.get(MAX_PARAMS) {
        items.push(at(
            &lines,
            extra.name.span(),
            format!(
                "a run-time family may have at most {MAX_PARAMS} parameters; this one has {} (declare it with `family!` in Rust for more)",
                plan.params.len()
            ),
        ));
    }
    if let Err(e) = pmb_codegen::emit::emit(&plan) {
        items.extend(e.into_iter().map(|e| at(&lines, e.span(), e.to_string())));
    }
    if items.is_empty() {
        Ok(plan)
    } else {
        Err(fail(items))
    }
}

/// The most errors of one declaration that are placed and shown; the rest are counted in
/// one last line. Placing an error in the text is linear in its line's length, so 100 000
/// unknowns on one line of a 1 MiB file (an error each) took longer than any timeout.
pub const MAX_DIAGNOSTICS: usize = 50;

/// The deepest nesting of brackets handed to the front end: the macro's parser refuses
/// expressions deeper than `pmb_codegen::parse::MAX_DEPTH` (64) with its own error, but
/// `syn` walks the whole token tree recursively before that, so a text nested thousands
/// deep (which rustc's parser would never hand a macro) is refused here first.
pub const MAX_GROUP_DEPTH: usize = 4 * pmb_codegen::parse::MAX_DEPTH;

/// The opening span of the first group nested deeper than [`MAX_GROUP_DEPTH`] (walked
/// without recursion).
fn too_deep(tokens: &TokenStream) -> Option<Span> {
    let mut stack = vec![tokens.clone().into_iter()];
    while let Some(top) = stack.last_mut() {
        match top.next() {
            Some(proc_macro2::TokenTree::Group(g)) => {
                if stack.len() >= MAX_GROUP_DEPTH {
                    return Some(g.span_open());
                }
                stack.push(g.stream().into_iter());
            }
            Some(_) => {}
            None => {
                stack.pop();
            }
        }
    }
    None
}

/// Text that is not Rust tokens: an unbalanced delimiter (said as rustc says it), or a
/// malformed literal, comment or character at the lexer's position.
fn lex_error(lines: &Lines<'_>, span: Span) -> Diagnostic {
    if let Some(d) = unbalanced(lines) {
        return d;
    }
    let mut d = at(
        lines,
        span,
        "cannot read this as tokens: a malformed number, string, character or comment".into(),
    );
    if d.bytes.is_empty()
        && let Some(c) = lines.text[d.bytes.start..].chars().next()
    {
        d.bytes.end = d.bytes.start + c.len_utf8();
    }
    d
}

/// The first unbalanced delimiter, outside comments and string literals.
fn unbalanced(lines: &Lines<'_>) -> Option<Diagnostic> {
    let text = lines.text;
    let bytes = text.as_bytes();
    let mut stack: Vec<(u8, usize)> = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'/' if bytes.get(i + 1) == Some(&b'/') => {
                i = text[i..].find('\n').map_or(bytes.len(), |n| i + n);
                continue;
            }
            b'/' if bytes.get(i + 1) == Some(&b'*') => {
                i = text[i + 2..]
                    .find("*/")
                    .map_or(bytes.len(), |n| i + 2 + n + 2);
                continue;
            }
            b'"' => {
                let mut j = i + 1;
                while j < bytes.len() && bytes[j] != b'"' {
                    j += if bytes[j] == b'\\' { 2 } else { 1 };
                }
                i = j + 1;
                continue;
            }
            open @ (b'(' | b'[' | b'{') => stack.push((open, i)),
            close @ (b')' | b']' | b'}') => {
                let want = match close {
                    b')' => b'(',
                    b']' => b'[',
                    _ => b'{',
                };
                match stack.pop() {
                    Some((o, _)) if o == want => {}
                    popped => {
                        let (line, column) = lines.line_col(i);
                        let message = match popped {
                            Some((o, at)) => {
                                let (l, c) = lines.line_col(at);
                                format!(
                                    "mismatched closing delimiter: `{}` (the `{}` at {l}:{c} is not closed)",
                                    char::from(close),
                                    char::from(o)
                                )
                            }
                            None => {
                                format!("unexpected closing delimiter: `{}`", char::from(close))
                            }
                        };
                        return Some(Diagnostic {
                            message,
                            line,
                            column,
                            bytes: i..i + 1,
                        });
                    }
                }
            }
            _ => {}
        }
        i += 1;
    }
    let (open, i) = stack.pop()?;
    let (line, column) = lines.line_col(i);
    Some(Diagnostic {
        message: format!(
            "this file contains an unclosed delimiter: `{}`",
            char::from(open)
        ),
        line,
        column,
        bytes: i..i + 1,
    })
}

/// A declaration file's text: at most [`MAX_FILE_BYTES`], UTF-8, not empty.
pub(super) fn read_file(path: &Path) -> Result<String, Diagnostics> {
    let origin = path.display().to_string();
    let cannot = |e: std::io::Error| {
        Diagnostics::whole(
            &origin,
            format!("cannot read the family file `{origin}`: {e}"),
        )
    };
    if path.is_dir() {
        return Err(Diagnostics::whole(
            &origin,
            format!("cannot read the family file `{origin}`: it is a directory"),
        ));
    }
    let file = std::fs::File::open(path).map_err(cannot)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Diagnostics::whole(
            &origin,
            format!(
                "the family file `{origin}` is larger than {MAX_FILE_BYTES} bytes: a declaration is a few lines"
            ),
        ));
    }
    let text = match String::from_utf8(bytes) {
        Ok(t) => t,
        Err(e) => {
            let at = e.utf8_error().valid_up_to();
            let bad = e.as_bytes()[at];
            let source = String::from_utf8_lossy(e.as_bytes()).into_owned();
            let lines = Lines::new(&source);
            let (line, column) = lines.line_col(at);
            let len = source[at..].chars().next().map_or(0, char::len_utf8);
            return Err(Diagnostics {
                origin: origin.clone(),
                items: vec![Diagnostic {
                    message: format!("the family file is not valid UTF-8 (byte 0x{bad:02x})"),
                    line,
                    column,
                    bytes: at..at + len,
                }],
                source,
            });
        }
    };
    if text.trim().is_empty() {
        return Err(Diagnostics::whole(
            &origin,
            format!(
                "the family file `{origin}` is empty: it should hold one declaration, `Name {{ path: y = ..., unknowns: ..., fit: ... }}`"
            ),
        ));
    }
    Ok(text)
}

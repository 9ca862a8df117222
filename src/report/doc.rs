//! A tiny document model rendered to both Markdown and HTML, so the two reports cannot drift.

use std::fmt::Write;

pub enum Block {
    Heading(u8, String),
    Para(String),
    /// Header row, then rows; cells are plain text.
    Table(Vec<String>, Vec<Vec<String>>),
    /// A figure file relative to the report, with its caption.
    Figure(String, String),
}

#[derive(Default)]
pub struct Doc {
    pub title: String,
    pub blocks: Vec<Block>,
}

impl Doc {
    pub fn h(&mut self, level: u8, text: impl Into<String>) {
        self.blocks.push(Block::Heading(level, text.into()));
    }
    pub fn p(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Para(text.into()));
    }
    pub fn table(&mut self, header: &[&str], rows: Vec<Vec<String>>) {
        let header = header.iter().map(|s| s.to_string()).collect();
        self.blocks.push(Block::Table(header, rows));
    }
    pub fn figure(&mut self, file: impl Into<String>, caption: impl Into<String>) {
        self.blocks.push(Block::Figure(file.into(), caption.into()));
    }

    pub fn markdown(&self) -> String {
        let mut s = format!("# {}\n\n", self.title);
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let _ = writeln!(s, "{} {t}\n", "#".repeat(usize::from(*l) + 1));
                }
                Block::Para(t) => {
                    let _ = writeln!(s, "{t}\n");
                }
                Block::Table(h, rows) => {
                    let _ = writeln!(s, "| {} |", md_cells(h));
                    let _ = writeln!(s, "|{}", "---|".repeat(h.len()));
                    for r in rows {
                        let _ = writeln!(s, "| {} |", md_cells(r));
                    }
                    s.push('\n');
                }
                Block::Figure(f, c) => {
                    let _ = writeln!(s, "![{c}]({f})\n\n*{c}*\n");
                }
            }
        }
        s
    }

    pub fn html(&self) -> String {
        let mut s = format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title>\n\
             <style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.45}}\
             table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:right}}\
             th{{background:#f0f0f0}}td:first-child,th:first-child{{text-align:left}}figure{{margin:1.5em 0}}\
             img{{max-width:100%;border:1px solid #ddd}}figcaption{{font-style:italic;color:#444}}\
             pre{{background:#f6f6f6;padding:0.8em;overflow-x:auto}}</style></head><body>\n<h1>{}</h1>\n",
            esc(&self.title),
            esc(&self.title)
        );
        for b in &self.blocks {
            match b {
                Block::Heading(l, t) => {
                    let _ = writeln!(s, "<h{n}>{}</h{n}>", esc(t), n = l + 1);
                }
                Block::Para(t) => {
                    let _ = writeln!(s, "<p>{}</p>", inline_code(&esc(t)));
                }
                Block::Table(h, rows) => {
                    s.push_str("<table><tr>");
                    for c in h {
                        let _ = write!(s, "<th>{}</th>", esc(c));
                    }
                    s.push_str("</tr>\n");
                    for r in rows {
                        s.push_str("<tr>");
                        for c in r {
                            let _ = write!(s, "<td>{}</td>", esc(c));
                        }
                        s.push_str("</tr>\n");
                    }
                    s.push_str("</table>\n");
                }
                Block::Figure(f, c) => {
                    let _ = writeln!(
                        s,
                        "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>",
                        esc(f),
                        esc(c),
                        esc(c)
                    );
                }
            }
        }
        s.push_str("</body></html>\n");
        s
    }
}

/// A table row's cells for GFM: a pipe inside a cell is escaped (it would end the cell).
fn md_cells(cells: &[String]) -> String {
    cells
        .iter()
        .map(|c| c.replace('|', "\\|"))
        .collect::<Vec<_>>()
        .join(" | ")
}

fn esc(t: &str) -> String {
    t.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Renders Markdown's `code` spans in paragraphs.
fn inline_code(t: &str) -> String {
    let mut out = String::new();
    for (i, part) in t.split('`').enumerate() {
        if i % 2 == 1 {
            let _ = write!(out, "<code>{part}</code>");
        } else {
            out.push_str(part);
        }
    }
    out
}

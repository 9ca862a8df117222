//! The report as its readers' tools see it: every SVG rendered by a pure-Rust renderer
//! (resvg), and `report.md`'s tables parsed as GitHub Markdown (pulldown-cmark with tables).

use super::{pmb, stderr};
use std::path::{Path, PathBuf};

fn report_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pmb-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = pmb(&["report", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    dir
}

/// The value of `name="..."` in one SVG start tag.
fn attr(tag: &str, name: &str) -> Option<f64> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = start + tag[start..].find('"')?;
    tag[start..end].parse().ok()
}

/// Horizontal text: its estimated extent (0.6 em per character, as the charts lay out) from
/// its anchor lies inside the canvas. usvg without fonts drops text, so it is checked here.
fn check_text(svg: &str, file: &str, (w, h): (f64, f64)) {
    for chunk in svg.split("<text").skip(1) {
        let tag = &chunk[..chunk.find('>').unwrap()];
        let body = &chunk[chunk.find('>').unwrap() + 1..chunk.find("</text>").unwrap()];
        let (x, y) = (attr(tag, "x").unwrap(), attr(tag, "y").unwrap());
        assert!(
            (0.0..=w).contains(&x) && (0.0..=h).contains(&y),
            "{file}: text `{}` anchored at ({x}, {y}) outside {w} x {h}",
            body.trim()
        );
        if tag.contains("transform=") {
            continue;
        }
        let size = attr(tag, "font-size").unwrap_or(12.0);
        let width = 0.6 * size * body.trim().chars().count() as f64;
        let (x0, x1) = if tag.contains("text-anchor=\"middle\"") {
            (x - 0.5 * width, x + 0.5 * width)
        } else if tag.contains("text-anchor=\"end\"") {
            (x - width, x)
        } else {
            (x, x + width)
        };
        assert!(
            x0 >= -1.0 && x1 <= w + 1.0,
            "{file}: text `{}` spans x {x0:.0}..{x1:.0}, outside 0..{w}",
            body.trim()
        );
    }
}

/// Parses, bounds and renders a figure: the canvas at least 100 x 100, the content and the
/// text inside it, more than 1% of the pixels drawn; `PMB_FIGURE_PNG=DIR` keeps the
/// rendering. Returns it, for the caller's own checks.
pub(crate) fn check_svg(path: &Path) -> resvg::tiny_skia::Pixmap {
    let file = path.file_name().unwrap().to_string_lossy().into_owned();
    let svg = std::fs::read_to_string(path).unwrap();
    let tree = resvg::usvg::Tree::from_str(&svg, &resvg::usvg::Options::default())
        .unwrap_or_else(|e| panic!("{file}: usvg cannot parse it: {e}"));
    let size = tree.size();
    let (w, h) = (size.width(), size.height());
    assert!(w >= 100.0 && h >= 100.0, "{file}: canvas {w} x {h}");
    let b = tree.root().abs_stroke_bounding_box();
    assert!(
        b.left() >= -0.5 && b.top() >= -0.5 && b.right() <= w + 0.5 && b.bottom() <= h + 0.5,
        "{file}: content {b:?} outside the canvas {w} x {h}"
    );
    check_text(&svg, &file, (f64::from(w), f64::from(h)));
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w.ceil() as u32, h.ceil() as u32).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pixmap.as_mut(),
    );
    let drawn = pixmap
        .pixels()
        .iter()
        .filter(|p| p.alpha() > 0 && (p.red(), p.green(), p.blue()) != (255, 255, 255))
        .count();
    let share = drawn as f64 / (pixmap.width() * pixmap.height()) as f64;
    assert!(share > 0.01, "{file}: only {drawn} non-background pixels");
    // PMB_FIGURE_PNG=DIR keeps the renderings, to look at them.
    if let Some(dir) = std::env::var_os("PMB_FIGURE_PNG") {
        let png = Path::new(&dir).join(file.replace(".svg", ".png"));
        pixmap.save_png(&png).unwrap();
    }
    pixmap
}

#[test]
fn every_report_figure_renders_inside_its_canvas() {
    let dir = report_dir("figures");
    let mut n = 0;
    for f in pmb::report::FILES.iter().filter(|f| f.ends_with(".svg")) {
        check_svg(&dir.join(f));
        n += 1;
    }
    assert!(n >= 11, "{n} figures");
    // Curves carry sub-pixel coordinates (plotters alone rounds them to whole pixels).
    let svg = std::fs::read_to_string(dir.join("leg_force.svg")).unwrap();
    let points = svg.split("points=\"").nth(5).unwrap_or("");
    assert!(
        points.split(' ').take(50).any(|p| p.contains('.')),
        "leg_force.svg: curves at whole pixels"
    );
    // The max-force map spans more than a decade: a log colour scale, said on the figure,
    // and labelled iso-lines.
    let map = std::fs::read_to_string(dir.join("max_force_map.svg")).unwrap();
    assert!(map.contains("log scale"), "max_force_map.svg: no log scale");
    assert!(
        map.contains(">1000</text>"),
        "max_force_map.svg: no labelled line"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The cells of one GFM table row as written (unescaped pipes split cells).
fn raw_cells(line: &str) -> usize {
    let line = line.trim();
    let inner = line.strip_prefix('|').unwrap_or(line);
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let mut cells = 1;
    let mut escaped = false;
    for c in inner.chars() {
        match c {
            '\\' if !escaped => escaped = true,
            '|' if !escaped => cells += 1,
            _ => escaped = false,
        }
    }
    cells
}

#[test]
fn report_markdown_tables_are_gfm_tables() {
    use pulldown_cmark::{Event, Options, Parser, Tag, TagEnd};
    let dir = report_dir("tables");
    let md = std::fs::read_to_string(dir.join("report.md")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    // Every block of `|` lines must be one table to the parser.
    let mut blocks = 0;
    let mut in_block = false;
    for line in md.lines() {
        let t = line.trim_start().starts_with('|');
        if t && !in_block {
            blocks += 1;
        }
        in_block = t;
    }
    let mut tables = 0;
    let mut columns = 0;
    let mut cells = 0;
    for (event, range) in Parser::new_ext(&md, Options::ENABLE_TABLES).into_offset_iter() {
        match event {
            Event::Start(Tag::Table(align)) => {
                tables += 1;
                columns = align.len();
            }
            Event::Start(Tag::TableHead) | Event::Start(Tag::TableRow) => {
                cells = 0;
                let line = md[range.start..].lines().next().unwrap();
                assert_eq!(
                    raw_cells(line),
                    columns,
                    "row `{line}` has a different number of cells from its header"
                );
            }
            Event::Start(Tag::TableCell) => cells += 1,
            Event::End(TagEnd::TableHead) | Event::End(TagEnd::TableRow) => {
                assert_eq!(cells, columns, "a row of table {tables}");
            }
            _ => {}
        }
    }
    assert_eq!(tables, blocks, "every `|` block parses as a table");
    // Table 2 beside the paper's, and the NI optimum at a stated step frequency limit.
    assert!(md.contains("Table 2: the optima, ours beside the paper's"));
    assert!(
        md.contains("| min NI, f <= 3 Hz |"),
        "no constrained NI optimum"
    );
    assert!(md.contains("At f <= 3 Hz the NI optimum is"));
    assert!(tables >= 4, "{tables} tables");
}

/// The `<text>` bodies of an SVG with their start tags.
fn texts(svg: &str) -> Vec<(&str, &str)> {
    svg.split("<text")
        .skip(1)
        .map(|c| {
            let close = c.find('>').unwrap();
            (&c[..close], c[close + 1..c.find("</text>").unwrap()].trim())
        })
        .collect()
}

/// Every `<tag .../>` element's start tag.
fn elements<'a>(svg: &'a str, tag: &str) -> Vec<&'a str> {
    // Each start tag from the space after its name, so that `attr` finds its first attribute.
    svg.split(&format!("<{tag}"))
        .skip(1)
        .filter(|c| c.starts_with(' '))
        .map(|c| &c[..c.find('>').unwrap()])
        .collect()
}

/// The map's cells: the rectangles of its cell layer, in grid order (x fastest), as
/// `(x0, y0, x1, y1, fill)`.
fn cells(svg: &str) -> Vec<(f64, f64, f64, f64, String)> {
    let start = svg.find("<g class=\"pmb-cells\"").expect("a cell layer");
    let layer = &svg[start..start + svg[start..].find("</g>").unwrap()];
    elements(layer, "rect")
        .into_iter()
        .map(|t| {
            let (x, y) = (attr(t, "x").unwrap(), attr(t, "y").unwrap());
            let (w, h) = (attr(t, "width").unwrap(), attr(t, "height").unwrap());
            let fill = t.split("fill=\"").nth(1).unwrap();
            (
                x,
                y,
                x + w,
                y + h,
                fill[..fill.find('"').unwrap()].to_string(),
            )
        })
        .collect()
}

/// A sweep's maps: the title names what the sweep held fixed, and each map marks its own
/// minimum at the summary's argmin cell, labelled with the summary's value.
#[test]
fn sweep_maps_mark_their_own_minimum_and_name_what_is_fixed() {
    let dir = crate::scratch_dir("cli-figures", "sweep-maps");
    let out = pmb(&[
        "sweep",
        "--family",
        "free-sextic",
        "--param",
        "a=-12",
        "--theta0-deg",
        "4:34:3",
        "--beta0-deg",
        "1:31:3",
        "--speed",
        "3.2",
        "--max-step-frequency",
        "3",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let (nx, ny) = (11, 11);
    for (file, key, label) in [
        ("cot.svg", "min_cot", "min COT"),
        ("max_force.svg", "min_max_force", "min max force"),
    ] {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        let title = texts(&svg)[0].1;
        assert!(
            title.contains("V = 3.2 m/s") && title.contains("a = -12"),
            "{file}: title {title:?}"
        );
        let o = &summary[key];
        let value = if key == "min_cot" {
            format!("{:.3}", o["cot"].as_f64().unwrap())
        } else {
            format!("{:.0} N", o["max_force_n"].as_f64().unwrap())
        };
        let text = format!("{label} {value}");
        assert!(
            texts(&svg).iter().any(|(_, b)| *b == text),
            "{file}: no label {text:?}"
        );
        let cells = cells(&svg);
        assert_eq!(cells.len(), nx * ny, "{file}");
        let i = ((o["theta0_deg"].as_f64().unwrap() - 4.0) / 3.0).round() as usize;
        let j = ((o["beta0_deg"].as_f64().unwrap() - 1.0) / 3.0).round() as usize;
        let c = &cells[j * nx + i];
        let rings: Vec<(f64, f64)> = elements(&svg, "circle")
            .into_iter()
            .filter(|t| attr(t, "r") == Some(6.0))
            .map(|t| (attr(t, "cx").unwrap(), attr(t, "cy").unwrap()))
            .collect();
        assert!(
            rings
                .iter()
                .any(|p| p.0 >= c.0 && p.0 <= c.2 && p.1 >= c.1 && p.1 <= c.3),
            "{file}: no ring in the argmin cell ({i}, {j}) {c:?}: {rings:?}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The rectangles of one `<g class="NAME"` layer, as `(x0, y0, x1, y1)`.
fn layer_rects(svg: &str, name: &str) -> Vec<(f64, f64, f64, f64)> {
    let Some(start) = svg.find(&format!("<g class=\"{name}\"")) else {
        return Vec::new();
    };
    let layer = &svg[start..start + svg[start..].find("</g>").unwrap()];
    elements(layer, "rect")
        .into_iter()
        .map(|t| {
            let (x, y) = (attr(t, "x").unwrap(), attr(t, "y").unwrap());
            (
                x,
                y,
                x + attr(t, "width").unwrap(),
                y + attr(t, "height").unwrap(),
            )
        })
        .collect()
}

#[test]
fn cells_a_step_frequency_limit_leaves_out_are_washed_out() {
    // sweep.csv says which feasible cells are above the limit; the maps wash out exactly
    // those cells (a white layer over them, in the cells' own rectangles) and say so in
    // the legend. Without a limit, nothing is.
    let dir = crate::scratch_dir("cli-figures", "shaded");
    let args = [
        "sweep",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "6:30:4",
        "--beta0-deg",
        "2:26:4",
        "--max-step-frequency",
        "3.2",
        "--out",
    ];
    let mut all = args.to_vec();
    all.push(dir.to_str().unwrap());
    let out = pmb(&all);
    assert!(out.status.success(), "{}", stderr(&out));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (t, b) = (col("theta0_deg"), col("beta0_deg"));
    let (feasible, within) = (col("feasible"), col("within_step_frequency_limit"));
    // (theta0 index, beta0 index) of every feasible cell above the limit.
    let mut above = Vec::new();
    for line in lines {
        let f: Vec<&str> = line.split(',').collect();
        if f[feasible] == "true" && f[within] == "false" {
            let i = ((f[t].parse::<f64>().unwrap() - 6.0) / 4.0).round() as usize;
            let j = ((f[b].parse::<f64>().unwrap() - 2.0) / 4.0).round() as usize;
            above.push((i, j));
        }
    }
    assert!(
        !above.is_empty(),
        "the limit leaves no cell out: choose a lower one"
    );
    let nx = 7;
    for file in ["cot.svg", "max_force.svg"] {
        let svg = std::fs::read_to_string(dir.join(file)).unwrap();
        let cells = cells(&svg);
        let shaded = layer_rects(&svg, "pmb-shaded");
        assert_eq!(shaded.len(), above.len(), "{file}");
        for &(i, j) in &above {
            let c = &cells[j * nx + i];
            assert!(
                shaded.contains(&(c.0, c.1, c.2, c.3)),
                "{file}: cell ({i}, {j}) not washed out"
            );
        }
        assert!(
            texts(&svg).iter().any(|(_, b)| *b == "above 3.2 Hz"),
            "{file}"
        );
    }
    let plain = dir.join("plain");
    let out = pmb(&[
        "sweep",
        "--family",
        "tuned-quartic",
        "--theta0-deg",
        "6:30:4",
        "--beta0-deg",
        "2:26:4",
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(plain.join("cot.svg")).unwrap();
    assert!(layer_rects(&svg, "pmb-shaded").is_empty() && !svg.contains("Hz"));
    let _ = std::fs::remove_dir_all(&dir);
}

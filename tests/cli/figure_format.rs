//! `--format png` (README "Command line"): every command that writes figures into `--out DIR`
//! writes the same figure as `NAME.png`, the SVG rendered at 2 pixels per SVG pixel, its text
//! drawn; `--format` names only svg and png; a run in one format leaves no figure of the other
//! passing for its own.

use super::{json, pmb, stderr};
use std::path::{Path, PathBuf};

const SWEEP: [&str; 7] = [
    "sweep",
    "--family",
    "quartic",
    "--theta0-deg",
    "10:30:5",
    "--beta0-deg",
    "2:20:6",
];

fn run_ok(args: &[&str]) -> std::process::Output {
    let out = pmb(args);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    out
}

fn sweep_into(dir: &Path, format: Option<&str>) -> String {
    let mut args = SWEEP.to_vec();
    args.extend(["--out", dir.to_str().unwrap()]);
    if let Some(f) = format {
        args.extend(["--format", f]);
    }
    String::from_utf8(run_ok(&args).stdout).unwrap()
}

/// A decoded PNG as RGBA: width, height, pixels.
struct Image {
    width: usize,
    height: usize,
    rgba: Vec<u8>,
}

impl Image {
    fn read(path: &Path) -> Image {
        let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let mut reader = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap_or_else(|e| panic!("{path:?} does not decode: {e}"));
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        assert_eq!(info.bit_depth, png::BitDepth::Eight, "{path:?}");
        let n = info.color_type.samples();
        let rgba = buf
            .chunks(n)
            .flat_map(|p| match n {
                3 => [p[0], p[1], p[2], 255],
                4 => [p[0], p[1], p[2], p[3]],
                _ => panic!("{path:?}: {:?}", info.color_type),
            })
            .collect();
        Image {
            width: info.width as usize,
            height: info.height as usize,
            rgba,
        }
    }

    fn at(&self, x: f64, y: f64) -> [u8; 4] {
        let i = (y as usize * self.width + x as usize) * 4;
        self.rgba[i..i + 4].try_into().unwrap()
    }
}

/// The value of `name="..."` in one SVG start tag.
fn attr(tag: &str, name: &str) -> Option<String> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    let end = start + tag[start..].find('"')?;
    Some(tag[start..end].to_string())
}

fn num(tag: &str, name: &str) -> f64 {
    attr(tag, name).unwrap().parse().unwrap()
}

/// The start tags `<NAME ...>` of an SVG.
fn tags<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    let open = format!("<{name} ");
    svg.match_indices(&open)
        .map(|(i, _)| &svg[i..i + svg[i..].find('>').unwrap()])
        .collect()
}

/// Distance from `p` to the segment `a`-`b`.
fn to_segment(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 == 0.0 {
        0.0
    } else {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    };
    (p.0 - a.0 - t * dx).hypot(p.1 - a.1 - t * dy)
}

/// A map cell (`<rect>` of `pmb-cells`) whose centre nothing else is drawn near (no line
/// within 4 px, no label box, no marker): its centre and fill.
fn clear_cell(svg: &str) -> ((f64, f64), [u8; 3]) {
    let start = svg
        .find("<g class=\"pmb-cells\"")
        .expect("a map with a rectangle per cell");
    let end = start + svg[start..].find("</g>").unwrap();
    let (cells, rest) = (
        &svg[start..end],
        format!("{}{}", &svg[..start], &svg[end..]),
    );
    let lines: Vec<Vec<(f64, f64)>> = tags(&rest, "polyline")
        .iter()
        .map(|t| {
            attr(t, "points")
                .unwrap()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect()
        })
        .collect();
    let boxes: Vec<(f64, f64, f64, f64)> = tags(&rest, "rect")
        .iter()
        .filter(|t| num(t, "width") < 400.0)
        .map(|t| (num(t, "x"), num(t, "y"), num(t, "width"), num(t, "height")))
        .collect();
    let circles: Vec<(f64, f64, f64)> = tags(&rest, "circle")
        .iter()
        .map(|t| (num(t, "cx"), num(t, "cy"), num(t, "r")))
        .collect();
    for t in tags(cells, "rect") {
        let (x, y, w, h) = (num(t, "x"), num(t, "y"), num(t, "width"), num(t, "height"));
        let c = (x + w / 2.0, y + h / 2.0);
        let near_line = lines
            .iter()
            .any(|l| l.windows(2).any(|s| to_segment(c, s[0], s[1]) < 4.0));
        let in_box = boxes.iter().any(|b| {
            c.0 > b.0 - 2.0 && c.0 < b.0 + b.2 + 2.0 && c.1 > b.1 - 2.0 && c.1 < b.1 + b.3 + 2.0
        });
        let near_marker = circles
            .iter()
            .any(|m| (c.0 - m.0).hypot(c.1 - m.1) < m.2 + 4.0);
        if !near_line && !in_box && !near_marker {
            let hex = attr(t, "fill").unwrap();
            let byte = |k: usize| u8::from_str_radix(&hex[1 + 2 * k..3 + 2 * k], 16).unwrap();
            return (c, [byte(0), byte(1), byte(2)]);
        }
    }
    panic!("no cell of the map is clear of lines, labels and markers");
}

#[test]
fn a_png_sweep_map_is_its_svg_at_twice_the_size_with_its_text_and_cell_colours() {
    let (svg_dir, png_dir) = (
        crate::scratch_dir("png", "sweep-svg"),
        crate::scratch_dir("png", "sweep-png"),
    );
    sweep_into(&svg_dir, None);
    let text = sweep_into(&png_dir, Some("png"));
    for name in ["cot", "max_force"] {
        assert!(
            text.contains(&format!("wrote {}/{name}.png\n", png_dir.display())),
            "{text}"
        );
        assert!(!png_dir.join(format!("{name}.svg")).exists());
        let svg = std::fs::read_to_string(svg_dir.join(format!("{name}.svg"))).unwrap();
        let root = tags(&svg, "svg")[0];
        let (w, h) = (num(root, "width"), num(root, "height"));
        let png = Image::read(&png_dir.join(format!("{name}.png")));
        assert_eq!(
            (png.width, png.height),
            (2 * w as usize, 2 * h as usize),
            "{name}"
        );
        // The title strip (above the plotting area, 50 SVG px down) has only the title in it:
        // dark pixels there are its glyphs.
        let dark = (0..2 * 45)
            .flat_map(|y| (0..png.width).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let p = png.at(x as f64, y as f64);
                p[3] == 255 && p[..3].iter().all(|&c| c < 96)
            })
            .count();
        assert!(dark > 200, "{name}: the title strip has {dark} dark pixels");
        // A feasible cell's centre has the cell's fill.
        let ((cx, cy), fill) = clear_cell(&svg);
        let p = png.at(2.0 * cx, 2.0 * cy);
        assert_eq!(
            p,
            [fill[0], fill[1], fill[2], 255],
            "{name}: cell at ({cx}, {cy})"
        );
    }
    let _ = std::fs::remove_dir_all(&svg_dir);
    let _ = std::fs::remove_dir_all(&png_dir);
}

#[test]
fn an_unknown_format_is_refused_naming_svg_and_png() {
    let dir = crate::scratch_dir("png", "pdf");
    let mut args = SWEEP.to_vec();
    args.extend(["--out", dir.to_str().unwrap(), "--format", "pdf"]);
    let out = pmb(&args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("error:") && err.contains("pdf") && err.contains("svg, png"),
        "{err}"
    );
    assert!(!dir.exists(), "a refused run created its folder");
    // Without --out there is nothing to draw: the flag needs it.
    let out = pmb(&[
        "steps", "--policy", "slip", "--steps", "2", "--format", "png",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("--out"), "{}", stderr(&out));
}

/// The figures in `dir`, sorted.
fn figures_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg") || n.ends_with(".png"))
        .collect();
    names.sort();
    names
}

/// The files a command's readable output says it wrote.
fn wrote(text: &str) -> Vec<String> {
    let mut names: Vec<String> = text
        .lines()
        .filter_map(|l| l.trim().strip_prefix("wrote "))
        .map(|p| {
            let p = PathBuf::from(p);
            p.file_name().unwrap().to_string_lossy().into_owned()
        })
        .filter(|n| n.ends_with(".svg") || n.ends_with(".png"))
        .collect();
    names.sort();
    names
}

#[test]
fn a_run_in_one_format_leaves_no_figure_of_the_other() {
    // The sweep: its "wrote" lines are its listing; the folder holds just those figures.
    let dir = crate::scratch_dir("png", "stale-sweep");
    for (format, ext) in [(None, "svg"), (Some("png"), "png"), (Some("svg"), "svg")] {
        let text = sweep_into(&dir, format);
        let want = vec![format!("cot.{ext}"), format!("max_force.{ext}")];
        assert_eq!(wrote(&text), want, "{text}");
        assert_eq!(figures_in(&dir), want, "after a {ext} run");
    }
    // With --no-figures the earlier maps of either format go too.
    let mut args = SWEEP.to_vec();
    args.extend(["--out", dir.to_str().unwrap(), "--no-figures"]);
    sweep_into(&dir, Some("png"));
    run_ok(&args);
    assert_eq!(figures_in(&dir), Vec::<String>::new());
    // A read-only figure of the other format is neither replaced nor removed: refused first.
    sweep_into(&dir, None);
    let cot = dir.join("cot.svg");
    let mut ro = std::fs::metadata(&cot).unwrap().permissions();
    ro.set_readonly(true);
    std::fs::set_permissions(&cot, ro).unwrap();
    let mut args = SWEEP.to_vec();
    args.extend(["--out", dir.to_str().unwrap(), "--format", "png"]);
    let out = pmb(&args);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("read-only"), "{}", stderr(&out));
    let _ = std::fs::remove_dir_all(&dir);

    // The viability map: its JSON `files` are its listing.
    let dir = crate::scratch_dir("png", "stale-viability");
    for (format, ext) in [("png", "png"), ("svg", "svg"), ("png", "png")] {
        let out = run_ok(&[
            "viability",
            "--family",
            "slip",
            "--height",
            "0.92:0.97:0.05",
            "--speed",
            "2.5:3.5:1",
            "--action",
            "theta0-deg=16:24:8",
            "--out",
            dir.to_str().unwrap(),
            "--format",
            format,
            "--json",
        ]);
        let files: Vec<String> = json(&out)["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap().rsplit('/').next().unwrap().to_string())
            .collect();
        let figure = format!("viability.{ext}");
        assert!(files.contains(&figure), "{files:?}");
        assert_eq!(figures_in(&dir), vec![figure], "after a {ext} run");
    }
    let _ = std::fs::remove_dir_all(&dir);

    // A command without a set (it overwrites its files): the other format's figure goes.
    let dir = crate::scratch_dir("png", "stale-steps");
    for ext in ["svg", "png", "svg"] {
        run_ok(&[
            "steps",
            "--policy",
            "slip",
            "--steps",
            "2",
            "--out",
            dir.to_str().unwrap(),
            "--format",
            ext,
        ]);
        assert_eq!(figures_in(&dir), vec![format!("apex.{ext}")]);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_command_that_writes_figures_writes_them_as_png() {
    let base = crate::scratch_dir("png", "commands");
    let out = |name: &str| base.join(name).to_str().unwrap().to_string();
    let (steps, space, transition, robustness, viability, parts, merged) = (
        out("steps"),
        out("steps3d"),
        out("transition"),
        out("robustness"),
        out("viability"),
        out("parts"),
        out("merged"),
    );
    let runs: Vec<(Vec<&str>, &str, Vec<&str>)> = vec![
        (
            vec!["steps", "--policy", "slip", "--steps", "3", "--out", &steps],
            &steps,
            vec!["apex.png"],
        ),
        (
            vec![
                "steps", "--3d", "--vz", "0.1", "--steps", "2", "--out", &space,
            ],
            &space,
            vec!["top_view.png"],
        ),
        (
            vec![
                "transition",
                "--from-vx",
                "3",
                "--to-vx",
                "3.2",
                "--max-steps",
                "6",
                "--out",
                &transition,
            ],
            &transition,
            vec!["apex.png", "forces.png"],
        ),
        (
            vec![
                "robustness",
                "--policy",
                "slip",
                "--steps",
                "3",
                "--speeds",
                "3:3.2:0.2",
                "--out",
                &robustness,
            ],
            &robustness,
            vec!["robustness.png"],
        ),
        (
            vec![
                "viability",
                "--family",
                "slip",
                "--height",
                "0.92:0.97:0.05",
                "--speed",
                "2.5:3.5:1",
                "--action",
                "theta0-deg=16:24:8",
                "--out",
                &viability,
            ],
            &viability,
            vec!["viability.png"],
        ),
    ];
    for (mut args, dir, want) in runs {
        args.extend(["--format", "png"]);
        let text = String::from_utf8(run_ok(&args).stdout).unwrap();
        assert_eq!(figures_in(Path::new(dir)), want, "{args:?}");
        for f in &want {
            let png = Image::read(&Path::new(dir).join(f));
            assert!(png.width >= 200 && png.height >= 200, "{f}");
            if text.contains("wrote ") {
                assert!(wrote(&text).contains(&f.to_string()), "{text}");
            }
        }
    }
    // merge: a sharded sweep's maps, and a sharded viability map's figure.
    for k in ["0/2", "1/2"] {
        let mut args = SWEEP.to_vec();
        args.extend(["--out", &parts, "--shard", k]);
        run_ok(&args);
    }
    let text =
        String::from_utf8(run_ok(&["merge", "--out", &merged, &parts, "--format", "png"]).stdout)
            .unwrap();
    assert_eq!(wrote(&text), ["cot.png", "max_force.png"]);
    assert_eq!(figures_in(Path::new(&merged)), ["cot.png", "max_force.png"]);
    let (vparts, vmerged) = (out("vparts"), out("vmerged"));
    for k in ["0/2", "1/2"] {
        run_ok(&[
            "viability",
            "--family",
            "slip",
            "--height",
            "0.92:0.97:0.05",
            "--speed",
            "2.5:3.5:1",
            "--action",
            "theta0-deg=16:24:8",
            "--out",
            &vparts,
            "--shard",
            k,
        ]);
    }
    run_ok(&["merge", "--out", &vmerged, &vparts, "--format", "png"]);
    assert_eq!(figures_in(Path::new(&vmerged)), ["viability.png"]);
    let _ = std::fs::remove_dir_all(&base);
}

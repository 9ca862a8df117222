//! A figure's SVG text rendered to PNG (`--format png`; feature `png`): resvg parses it
//! (usvg), shapes its labels in a system font (fontdb, rustybuzz) and draws it (tiny-skia) at
//! [`PNG_SCALE`] pixels per SVG pixel, embedded raster images (a large map's cells) included.
//!
//! The figures name the generic family `sans-serif`, which fontdb maps to "Arial" unless the
//! system's fontconfig says otherwise, and Arial is rarely installed: [`Fonts`] maps every
//! generic family whose font is missing to one that exists (DejaVu Sans, else Liberation
//! Sans, else the first loaded family by name). Text is never dropped silently: a label no
//! loaded font can draw, or a machine without any font, is a [`PngError`], not a PNG with
//! blank titles.
//!
//! ```
//! use pmb::plot::{Fonts, LineChart, Series, line_chart_svg, svg_to_png};
//! let chart = LineChart::new("Leg force", "time (s)", "force (N)")
//!     .with_series(Series::new("quartic", vec![(0.0, 0.0), (0.1, 1295.0), (0.2, 0.0)]));
//! let svg = line_chart_svg(&chart, 800, 500).unwrap();
//! match Fonts::system() {
//!     Ok(fonts) => {
//!         let png = svg_to_png(&svg, fonts).unwrap();
//!         assert_eq!(&png[1..4], b"PNG");
//!     }
//!     // A machine without fonts says so.
//!     Err(e) => assert!(e.to_string().contains("fonts-dejavu-core")),
//! }
//! ```

use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg::{self, fontdb};
use std::fmt;
use std::sync::{Arc, Mutex, OnceLock};

/// PNG pixels per SVG pixel (README "Command line": a 900 x 640 map is 1800 x 1280 pixels).
pub const PNG_SCALE: u32 = 2;

/// The most pixels of one PNG (a figure is at most a few thousand SVG pixels a side).
const MAX_PIXELS: u64 = 1 << 28;

/// The families tried, in order, for a generic family whose font is missing.
pub const PREFERRED_FAMILIES: [&str; 2] = ["DejaVu Sans", "Liberation Sans"];

/// Why a figure could not be rendered to PNG.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PngError {
    /// No font was found to draw the figure's text with.
    NoFont,
    /// Text the loaded fonts cannot draw (a family with no face, a character no face has).
    MissingText(String),
    /// usvg refused the SVG text.
    Svg(String),
    /// The image would have no pixels, or too many.
    Size { width: u32, height: u32 },
    /// The PNG encoder failed.
    Encode(String),
}

impl fmt::Display for PngError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoFont => write!(
                f,
                "PNG figures need a system font and none was found under the system's font folders; install one (Debian: fonts-dejavu-core) or use --format svg"
            ),
            Self::MissingText(what) => write!(
                f,
                "the figure's text cannot be drawn in the system's fonts ({what}); install a font that has it (Debian: fonts-dejavu-core) or use --format svg"
            ),
            Self::Svg(e) => write!(f, "the figure's SVG cannot be read: {e}"),
            Self::Size { width, height } => write!(
                f,
                "a PNG of {width} x {height} pixels cannot be drawn (no pixels, or more than {MAX_PIXELS})"
            ),
            Self::Encode(e) => write!(f, "the PNG cannot be encoded: {e}"),
        }
    }
}

impl std::error::Error for PngError {}

/// The fonts a PNG's text is drawn in: a font database whose generic families (`sans-serif`,
/// `serif`, ...) all name a family it has.
#[derive(Clone, Debug)]
pub struct Fonts {
    db: Arc<fontdb::Database>,
    /// The family the generic families fall back to; `None` without any usable face.
    family: Option<String>,
}

/// The characters a face must have to draw a figure's numbers and words.
const PROBE: [char; 6] = ['a', 'Z', '0', '9', '.', '-'];

/// Whether face `id` of `db` draws [`PROBE`] (a symbol or emoji font does not).
fn usable(db: &fontdb::Database, id: fontdb::ID) -> bool {
    db.with_face_data(id, |data, index| {
        ttf_parser::Face::parse(data, index)
            .is_ok_and(|face| PROBE.iter().all(|&c| face.glyph_index(c).is_some()))
    })
    .unwrap_or(false)
}

impl Fonts {
    /// The system's fonts (fontdb's `load_system_fonts`: fontconfig's folders, else
    /// /usr/share/fonts, /usr/local/share/fonts, ~/.fonts, ~/.local/share/fonts), loaded once
    /// per process. A machine without a usable font is [`PngError::NoFont`].
    pub fn system() -> Result<&'static Fonts, PngError> {
        static SYSTEM: OnceLock<Fonts> = OnceLock::new();
        let fonts = SYSTEM.get_or_init(|| {
            let mut db = fontdb::Database::new();
            db.load_system_fonts();
            Fonts::from_database(db)
        });
        match fonts.family {
            Some(_) => Ok(fonts),
            None => Err(PngError::NoFont),
        }
    }

    /// `db` with each generic family whose font it lacks mapped to one it has:
    /// [`PREFERRED_FAMILIES`] in order, else the first usable family by name. A database
    /// without a usable face (none draws Latin letters and digits) keeps `family()` `None`,
    /// and [`svg_to_png`] refuses text with [`PngError::NoFont`].
    pub fn from_database(mut db: fontdb::Database) -> Fonts {
        // Only the faces of a family asked about are parsed (a desktop may have thousands).
        let has = |db: &fontdb::Database, name: &str| {
            db.faces()
                .filter(|f| f.families.iter().any(|(n, _)| n == name))
                .any(|f| usable(db, f.id))
        };
        let mut names: Vec<String> = db
            .faces()
            .filter_map(|f| f.families.first().map(|(n, _)| n.clone()))
            .collect();
        names.sort();
        names.dedup();
        let family = PREFERRED_FAMILIES
            .iter()
            .map(|n| n.to_string())
            .chain(names)
            .find(|n| has(&db, n));
        if let Some(chosen) = &family {
            let generic = [
                fontdb::Family::SansSerif,
                fontdb::Family::Serif,
                fontdb::Family::Monospace,
                fontdb::Family::Cursive,
                fontdb::Family::Fantasy,
            ];
            for g in generic {
                let named = db.family_name(&g).to_string();
                if has(&db, &named) {
                    continue;
                }
                match g {
                    fontdb::Family::SansSerif => db.set_sans_serif_family(chosen.clone()),
                    fontdb::Family::Serif => db.set_serif_family(chosen.clone()),
                    fontdb::Family::Monospace => db.set_monospace_family(chosen.clone()),
                    fontdb::Family::Cursive => db.set_cursive_family(chosen.clone()),
                    _ => db.set_fantasy_family(chosen.clone()),
                }
            }
        }
        Fonts {
            db: Arc::new(db),
            family,
        }
    }

    /// The family a missing generic family is drawn in (`None`: no usable font).
    pub fn family(&self) -> Option<&str> {
        self.family.as_deref()
    }

    /// The family `sans-serif` (the figures' text) is drawn in, `None` without a usable font.
    pub fn sans_serif(&self) -> Option<&str> {
        self.family
            .as_ref()
            .map(|_| self.db.family_name(&fontdb::Family::SansSerif))
    }
}

/// Renders the SVG text `svg` to PNG bytes at [`PNG_SCALE`] pixels per SVG pixel (its
/// `width` x `height` times two), its text in `fonts`: exactly what the SVG shows, labels
/// included, or an error; never a PNG with text left out.
pub fn svg_to_png(svg: &str, fonts: &Fonts) -> Result<Vec<u8>, PngError> {
    if fonts.family.is_none() && svg.contains("<text") {
        return Err(PngError::NoFont);
    }
    // What the font lookups could not find: a family without a face, a character without a
    // glyph (usvg drops such text, or draws an empty box, with a log line only).
    let missing: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let note = |what: String| {
        let mut m = missing.lock().unwrap_or_else(|e| e.into_inner());
        if !m.contains(&what) {
            m.push(what);
        }
    };
    let default = usvg::FontResolver::default();
    let resolver = usvg::FontResolver {
        select_font: Box::new(|font, db| {
            let id = (default.select_font)(font, db);
            if id.is_none() {
                let families: Vec<String> = font.families().iter().map(|f| f.to_string()).collect();
                note(format!("no font for the family {}", families.join(", ")));
            }
            id
        }),
        select_fallback: Box::new(|c, used, db| {
            let id = (default.select_fallback)(c, used, db);
            if id.is_none() {
                note(format!("no glyph for '{c}' (U+{:04X})", c as u32));
            }
            id
        }),
    };
    let options = usvg::Options {
        font_family: fonts.family.clone().unwrap_or_else(|| "sans-serif".into()),
        fontdb: fonts.db.clone(),
        font_resolver: resolver,
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| PngError::Svg(e.to_string()))?;
    drop(options);
    let missing = missing.into_inner().unwrap_or_else(|e| e.into_inner());
    if !missing.is_empty() {
        return Err(PngError::MissingText(missing.join("; ")));
    }
    let size = tree.size();
    let (width, height) = (
        (size.width() * PNG_SCALE as f32).ceil() as u32,
        (size.height() * PNG_SCALE as f32).ceil() as u32,
    );
    if u64::from(width) * u64::from(height) > MAX_PIXELS {
        return Err(PngError::Size { width, height });
    }
    let mut pixmap = Pixmap::new(width, height).ok_or(PngError::Size { width, height })?;
    let k = PNG_SCALE as f32;
    resvg::render(&tree, Transform::from_scale(k, k), &mut pixmap.as_mut());
    pixmap
        .encode_png()
        .map_err(|e| PngError::Encode(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{ColorScale, ContourMap, Grid, INFEASIBLE, LineChart, Series};

    fn chart_svg(title: &str) -> String {
        let chart = LineChart::new(title, "time (s)", "force (N)").with_series(Series::new(
            "quartic",
            vec![(0.0, 0.0), (0.1, 1295.0), (0.2, 0.0)],
        ));
        crate::plot::line_chart_svg(&chart, 600, 400).unwrap()
    }

    fn system() -> &'static Fonts {
        Fonts::system().unwrap_or_else(|e| panic!("this test needs a system font: {e}"))
    }

    /// Decoded RGBA rows: width, height, bytes.
    fn decode(png: &[u8]) -> (usize, usize, Vec<u8>) {
        let mut reader = ::png::Decoder::new(std::io::Cursor::new(png))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        buf.truncate(info.buffer_size());
        let channels = info.color_type.samples();
        let rgba: Vec<u8> = buf
            .chunks(channels)
            .flat_map(|p| match channels {
                3 => [p[0], p[1], p[2], 255],
                _ => [p[0], p[1], p[2], p[3]],
            })
            .collect();
        (info.width as usize, info.height as usize, rgba)
    }

    #[test]
    fn without_any_font_text_is_refused_with_what_to_do() {
        let empty = Fonts::from_database(fontdb::Database::new());
        assert_eq!(empty.family(), None);
        let e = svg_to_png(&chart_svg("Leg force"), &empty).unwrap_err();
        assert_eq!(e, PngError::NoFont);
        assert_eq!(
            e.to_string(),
            "PNG figures need a system font and none was found under the system's font folders; install one (Debian: fonts-dejavu-core) or use --format svg"
        );
        // A figure without text needs no font.
        let plain = "<svg width=\"10\" height=\"10\" xmlns=\"http://www.w3.org/2000/svg\"><rect width=\"10\" height=\"10\" fill=\"#FF0000\"/></svg>";
        let (w, h, px) = decode(&svg_to_png(plain, &empty).unwrap());
        assert_eq!((w, h), (20, 20));
        assert_eq!(&px[..4], [255, 0, 0, 255]);
    }

    #[test]
    fn generic_families_name_a_loaded_font_and_missing_glyphs_are_refused() {
        let fonts = system();
        let sans = fonts.sans_serif().unwrap();
        assert!(
            fonts
                .db
                .faces()
                .any(|f| f.families.iter().any(|(n, _)| n == sans)),
            "sans-serif is {sans}, which is not loaded"
        );
        // fontdb's own default for sans-serif is Arial, rarely installed: a database of the
        // same files without fontconfig's aliases maps it to DejaVu Sans where that exists.
        let mut bare = fontdb::Database::new();
        for f in fonts.db.faces() {
            if let fontdb::Source::File(path) = &f.source {
                let _ = bare.load_font_file(path);
            }
        }
        assert_eq!(bare.family_name(&fontdb::Family::SansSerif), "Arial");
        let has_arial = bare
            .faces()
            .any(|f| f.families.iter().any(|(n, _)| n == "Arial"));
        let has_dejavu = bare
            .faces()
            .any(|f| f.families.iter().any(|(n, _)| n == "DejaVu Sans"));
        let mapped = Fonts::from_database(bare);
        match (has_arial, has_dejavu) {
            (false, true) => assert_eq!(mapped.sans_serif(), Some("DejaVu Sans")),
            _ => assert!(mapped.sans_serif().is_some()),
        }
        let (w, h, _) = decode(&svg_to_png(&chart_svg("Leg force"), fonts).unwrap());
        assert_eq!((w, h), (1200, 800));
        // A character no font has (a private-use code point) is an error, not an empty box.
        let e = svg_to_png(&chart_svg("Leg force \u{10FFFD}"), fonts).unwrap_err();
        assert!(
            matches!(&e, PngError::MissingText(m) if m.contains("U+10FFFD")),
            "{e}"
        );
        // A family no face has falls back to `serif` (usvg's default selector), which is
        // mapped to a loaded font too: drawn.
        let svg = "<svg width=\"60\" height=\"20\" xmlns=\"http://www.w3.org/2000/svg\"><text x=\"2\" y=\"15\" font-family=\"No Such Family Anywhere\">abc</text></svg>";
        let (w, _, px) = decode(&svg_to_png(svg, fonts).unwrap());
        assert!(
            px.chunks(4).any(|p| p[3] > 0 && p[0] < 128),
            "no text drawn ({w} px wide)"
        );
    }

    #[test]
    fn a_large_map_renders_its_embedded_raster_of_cells() {
        use base64::Engine as _;
        // 260 x 250 cells (above RASTER_CELLS): one embedded PNG; the left tenth infeasible.
        let (nx, ny) = (260, 250);
        let lin = |n: usize| {
            (0..n)
                .map(|k| k as f64 / (n - 1) as f64)
                .collect::<Vec<_>>()
        };
        let grid = Grid::from_fn(lin(nx), lin(ny), |x, y| (x >= 0.1).then_some(1.0 + x + y));
        let mut map = ContourMap::new("ramp", "x", "y", "v", grid);
        map.scale = ColorScale::Linear;
        map.levels = 0;
        let svg = crate::plot::contour_map_svg(&map, 900, 640).unwrap();
        let start = svg.find("<image class=\"pmb-cells-raster\"").unwrap();
        let tag = &svg[start..start + svg[start..].find("/>").unwrap()];
        let attr = |k: &str| -> f64 {
            let key = format!(" {k}=\"");
            let a = tag.find(&key).unwrap() + key.len();
            tag[a..a + tag[a..].find('"').unwrap()].parse().unwrap()
        };
        let (x0, y0, w, h) = (attr("x"), attr("y"), attr("width"), attr("height"));
        let data = tag.split("base64,").nth(1).unwrap().trim_end_matches('"');
        let raster = decode(
            &base64::engine::general_purpose::STANDARD
                .decode(data)
                .unwrap(),
        );
        let (pw, ph, png) = decode(&svg_to_png(&svg, system()).unwrap());
        assert_eq!((pw, ph), (1800, 1280));
        let k = f64::from(PNG_SCALE);
        let mut infeasible = 0;
        for (i, j) in [(0, 0), (25, 3), (26, 40), (130, 110), (259, 249), (200, 17)] {
            // The cell's centre in SVG pixels (j = 0 at the bottom).
            let cx = x0 + (i as f64 + 0.5) * w / nx as f64;
            let cy = y0 + h - (j as f64 + 0.5) * h / ny as f64;
            let at = |w: usize, px: &[u8], u: f64, v: f64| {
                px[(v as usize * w + u as usize) * 4..][..4].to_vec()
            };
            let drawn = at(pw, &png, cx * k, cy * k);
            let embedded = at(raster.0, &raster.2, (cx - x0) * 2.0, (cy - y0) * 2.0);
            assert_eq!(drawn, embedded, "cell ({i}, {j})");
            if i < 26 {
                assert_eq!(drawn, [INFEASIBLE.0, INFEASIBLE.1, INFEASIBLE.2, 255]);
                infeasible += 1;
            }
        }
        assert_eq!(infeasible, 2);
    }
}

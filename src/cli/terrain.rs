//! The ground by the foot's position on the command line (docs/model.md "Terrain by the
//! foot's position"): `--stairs RISE:RUN[:COUNT]` and `--terrain-file FILE.csv`, whose rows
//! `x_m,height_m` (after that header, sorted by x) are refused with their line number.

use std::path::Path;

use super::error::UsageError;
use pmb_core::terrain::{Ground, TerrainError};

/// The header a terrain file starts with.
pub const HEADER: &str = "x_m,height_m";
/// The largest terrain file read, bytes.
pub const MAX_BYTES: u64 = 16 << 20;

/// Parses `RISE:RUN[:COUNT]`: risers `RISE` m high (negative: down) every `RUN` m, the first
/// `RUN` m ahead of step 1's foot, `COUNT` of them (default: without end).
pub fn parse_stairs(s: &str) -> Result<Ground, String> {
    let parts: Vec<&str> = s.split(':').collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(format!(
            "`{s}`: give RISE:RUN or RISE:RUN:COUNT (rise and run in m, a negative rise for stairs down, COUNT risers)"
        ));
    }
    let rise = super::args::finite(parts[0]).map_err(|e| format!("`{s}`: RISE: {e}"))?;
    let run = super::args::finite(parts[1]).map_err(|e| format!("`{s}`: RUN: {e}"))?;
    let count = match parts.get(2) {
        None => None,
        Some(c) => Some(
            c.trim()
                .parse::<usize>()
                .ok()
                .filter(|c| *c >= 1)
                .ok_or_else(|| format!("`{s}`: COUNT must be a whole number from 1"))?,
        ),
    };
    Ground::stairs(rise, run, count).map_err(|e| format!("`{s}`: {e}"))
}

/// The ground a terrain file's text declares; `origin` names it in the messages.
pub fn parse_table(text: &str, origin: &str) -> Result<Ground, UsageError> {
    let at = |line: usize, what: String| UsageError(format!("{origin}: line {line}: {what}"));
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
    match lines.find(|(_, l)| !l.is_empty()) {
        Some((_, HEADER)) => {}
        Some((n, other)) => {
            return Err(at(
                n,
                format!("the header must be `{HEADER}`, got `{other}`"),
            ));
        }
        None => {
            return Err(UsageError(format!(
                "{origin}: the file is empty (give the header `{HEADER}` and rows x_m,height_m)"
            )));
        }
    }
    let mut rows = Vec::new();
    let mut line_of = Vec::new();
    for (n, l) in lines.filter(|(_, l)| !l.is_empty()) {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let parsed: Option<Vec<f64>> = (cells.len() == 2)
            .then(|| cells.iter().map(|c| c.parse::<f64>().ok()).collect())
            .flatten();
        let Some(v) = parsed else {
            return Err(at(n, format!("`{l}` is not two numbers x_m,height_m")));
        };
        if !(v[0].is_finite() && v[1].is_finite()) {
            return Err(at(n, format!("`{l}`: x_m and height_m must be finite")));
        }
        rows.push((v[0], v[1]));
        line_of.push(n);
    }
    Ground::table(rows).map_err(|e| match e {
        TerrainError::Row { row, message } => at(line_of[row], message),
        TerrainError::Empty => UsageError(format!(
            "{origin}: no rows after the header (give rows x_m,height_m)"
        )),
        other => UsageError(format!("{origin}: {other}")),
    })
}

/// Reads and parses the terrain file at `path`.
pub fn read_table(path: &Path) -> Result<Ground, UsageError> {
    let origin = format!("--terrain-file {}", path.display());
    let cannot = |e: std::io::Error| UsageError(format!("{origin}: cannot read it ({e})"));
    let len = std::fs::metadata(path).map_err(cannot)?.len();
    if len > MAX_BYTES {
        return Err(UsageError(format!(
            "{origin}: {len} bytes, more than the {MAX_BYTES} a terrain file may have"
        )));
    }
    let bytes = std::fs::read(path).map_err(cannot)?;
    let text =
        String::from_utf8(bytes).map_err(|_| UsageError(format!("{origin}: not UTF-8 text")))?;
    parse_table(&text, &origin)
}

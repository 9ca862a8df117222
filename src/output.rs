//! Files as the studies and the `pmb` command write them: atomically, so that an interrupted
//! run (or a failed write) never leaves a half-written file where a whole one is expected,
//! and safely, so that an output path naming a device, a FIFO or a symlink is never replaced.
//!
//! [`write_atomic`]:
//! - a regular file, or a path that does not exist yet, is written to a temporary file in the
//!   same folder, flushed to disk, then renamed over the target;
//! - a symlink is followed to its final target, which is replaced as above; the link stays;
//! - a device, FIFO or socket (e.g. `/dev/null`) is opened and written in place, never
//!   replaced (a FIFO waits for its reader, as a shell redirection does);
//! - a folder is an error, and nothing is written;
//! - a read-only regular file is an error, and it stays as it was.
//!
//! Figures go through [`write_figure`], which writes a figure's SVG text as it is or, with
//! [`Format::Png`], rendered to PNG (`crate::plot::svg_to_png`; feature `png`) under the same
//! name with `.png` for `.svg`.
//!
//! Temporary names are `.NAME.pmb-tmp-PID-N`, with `NAME` the target's file name cut to
//! [`NAME_KEPT`] bytes, so they stay within the 255-byte file-name limit, and `N` an
//! unpredictable 64-bit number ([`unpredictable`]). A temporary (and the write probe,
//! [`probe_folder`]) is opened create-new (`O_CREAT | O_EXCL`, which never follows a final
//! symlink), with a fresh name on a collision: a link or file planted in the folder under any
//! name is never opened, so its target is never truncated or overwritten. An existing
//! read-only regular file is not replaced ([`write_atomic`] refuses it). A run killed
//! between the write and the rename leaves its temporary behind: the next write of the same
//! target removes every `.NAME.pmb-tmp-PID-*` whose process `PID` no longer runs (Linux:
//! `/proc/PID` is gone; where there is no `/proc`, nothing is removed).

use std::collections::hash_map::RandomState;
use std::fs;
use std::hash::{BuildHasher, Hasher};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Mixed into every [`unpredictable`] number, so that two calls never hash the same input.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The most bytes of the target's file name kept in a temporary name (255-byte limit: the
/// dot, the marker, a pid and a counter fit in the other 55).
pub const NAME_KEPT: usize = 200;

/// Marks a temporary name, between the target's name and the pid.
pub const TEMPORARY_MARK: &str = ".pmb-tmp-";

/// How many fresh names [`create_new_in`] tries before giving up (a collision of two
/// unpredictable 64-bit names is a planted file or an attack, never chance).
const CREATE_TRIES: usize = 64;

/// The most symlinks followed from an output path (as the kernel's limit).
const MAX_LINKS: usize = 40;

fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// The file `path` stands for: `path` itself, or the final target of the symlinks it is
/// (a relative link is read against the link's folder). The target need not exist.
pub fn resolve(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&p)?;
                p = if link.is_absolute() {
                    link
                } else {
                    folder_of(&p).join(link)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other(format!(
        "{}: more than {MAX_LINKS} levels of symbolic links",
        path.display()
    )))
}

/// True when `path` (after its symlinks) exists and is neither a regular file nor a folder:
/// a device, a FIFO or a socket, which [`write_atomic`] writes in place.
pub fn is_special(path: &Path) -> bool {
    resolve(path)
        .and_then(fs::metadata)
        .is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// `.NAME.pmb-tmp-`: the start of every temporary name of `target`.
fn temporary_prefix(target: &Path) -> String {
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let mut end = name.len().min(NAME_KEPT);
    while !name.is_char_boundary(end) {
        end -= 1;
    }
    format!(".{}{TEMPORARY_MARK}", &name[..end])
}

/// A number nobody else can predict: std's per-process random hash keys (seeded from the
/// operating system) over the pid, a counter, the time and an address.
pub fn unpredictable() -> u64 {
    let mut h = RandomState::new().build_hasher();
    h.write_u32(std::process::id());
    h.write_u64(COUNTER.fetch_add(1, Ordering::Relaxed));
    let now = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    h.write_u128(now);
    let local = 0u8;
    h.write_usize(std::ptr::addr_of!(local) as usize);
    h.finish()
}

/// Creates a new file `dir/NAME` with `NAME = name(n)` for an [`unpredictable`] `n`, never
/// opening an existing file or following a symlink (create-new); a name that exists already
/// is replaced by a fresh one, up to [`CREATE_TRIES`] times.
fn create_new_in(dir: &Path, name: &dyn Fn(u64) -> String) -> io::Result<(fs::File, PathBuf)> {
    let mut last = None;
    for _ in 0..CREATE_TRIES {
        let path = dir.join(name(unpredictable()));
        match fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&path)
        {
            Ok(f) => return Ok((f, path)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::new(
        io::ErrorKind::AlreadyExists,
        format!(
            "{}: {CREATE_TRIES} fresh temporary names all exist already ({})",
            dir.display(),
            last.map_or_else(String::new, |e| e.to_string())
        ),
    ))
}

/// Proves that a file can be created in `dir`: creates (create-new, an unpredictable name
/// `.pmb-write-probe-PID-N`) and removes a probe file.
pub fn probe_folder(dir: &Path) -> io::Result<()> {
    let pid = std::process::id();
    let (f, path) = create_new_in(dir, &|n| format!(".pmb-write-probe-{pid}-{n}"))?;
    drop(f);
    fs::remove_file(path)
}

/// Refuses an existing regular file that is read-only (no write permission bit): a write
/// does not replace what its owner protected. `target` is the resolved path.
pub fn check_not_read_only(target: &Path) -> io::Result<()> {
    match fs::metadata(target) {
        Ok(m) if m.is_file() && m.permissions().readonly() => Err(io::Error::new(
            io::ErrorKind::PermissionDenied,
            format!(
                "{} is read-only: not replaced (make it writable or write elsewhere)",
                target.display()
            ),
        )),
        _ => Ok(()),
    }
}

/// Whether process `pid` runs; `None` when this system cannot tell (no `/proc`).
fn alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// Removes the temporaries of `target` left by processes that no longer run.
fn remove_stale(target: &Path, prefix: &str) {
    let Ok(entries) = fs::read_dir(folder_of(target)) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(rest) = name.to_str().and_then(|n| n.strip_prefix(prefix)) else {
            continue;
        };
        let Some((pid, n)) = rest.split_once('-') else {
            continue;
        };
        let (Ok(pid), Ok(_)) = (pid.parse::<u32>(), n.parse::<u64>()) else {
            continue;
        };
        if pid == std::process::id() || alive(pid) != Some(false) {
            continue;
        }
        if e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Writes `bytes` to `path` (see the module's rules): a regular file is written to a
/// temporary file beside it, flushed to disk, then renamed over it, so readers see the old
/// file or the new one, never a part; on any failure the temporary file is removed and
/// `path` is left as it was. A symlink's target is replaced, a special file written in place.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let target = resolve(path)?;
    let existing = fs::metadata(&target).ok();
    if let Some(m) = &existing
        && !m.is_file()
        && !m.is_dir()
    {
        let mut f = fs::OpenOptions::new().write(true).open(&target)?;
        f.write_all(bytes)?;
        return f.flush();
    }
    check_not_read_only(&target)?;
    let prefix = temporary_prefix(&target);
    remove_stale(&target, &prefix);
    let pid = std::process::id();
    let (mut f, tmp) = create_new_in(folder_of(&target), &|n| format!("{prefix}{pid}-{n}"))?;
    let written = (|| {
        f.write_all(bytes)?;
        if let Some(m) = existing.as_ref().filter(|m| m.is_file()) {
            f.set_permissions(m.permissions())?;
        }
        f.sync_all()?;
        fs::rename(&tmp, &target)
    })();
    if written.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    written
}

/// The file format of a figure (`--format svg|png`): a figure is drawn as SVG text, and
/// written as it is or rendered to PNG.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Format {
    /// `NAME.svg`, the SVG text (the default).
    #[default]
    Svg,
    /// `NAME.png`, the SVG rendered at two pixels per SVG pixel (feature `png`).
    Png,
}

impl Format {
    /// Every format, in the order help texts list them.
    pub const ALL: [Format; 2] = [Format::Svg, Format::Png];

    /// `svg` or `png`, the name on the command line and the file extension.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }

    /// The format named `s` (`svg`, `png`).
    pub fn parse(s: &str) -> Option<Format> {
        Format::ALL.into_iter().find(|f| f.as_str() == s)
    }

    /// The file a figure named `name` (`NAME.svg`, as the commands' file lists name their
    /// figures) is written to in this format: `name` itself, or `NAME.png`.
    pub fn file_name(self, name: &str) -> String {
        let stem = name.strip_suffix(".svg").unwrap_or(name);
        format!("{stem}.{}", self.as_str())
    }
}

/// Writes the figure `svg` into `dir` as the file `name` (`NAME.svg`) names in `format`
/// ([`Format::file_name`]): the SVG text itself, or that rendered to PNG in the system's fonts
/// (`crate::plot::svg_to_png`, fonts loaded once per process); atomically, as
/// [`write_atomic`]. Returns the path written. A PNG that cannot be drawn (no font, text the
/// fonts lack, a build without the feature `png`) is an error and nothing is written.
#[cfg(feature = "plot")]
pub fn write_figure(dir: &Path, name: &str, svg: &str, format: Format) -> io::Result<PathBuf> {
    let path = dir.join(format.file_name(name));
    match format {
        Format::Svg => write_atomic(&path, svg.as_bytes())?,
        #[cfg(feature = "png")]
        Format::Png => {
            let png = crate::plot::Fonts::system()
                .and_then(|fonts| crate::plot::svg_to_png(svg, fonts))
                .map_err(|e| io::Error::other(format!("{}: {e}", path.display())))?;
            write_atomic(&path, &png)?;
        }
        #[cfg(not(feature = "png"))]
        Format::Png => {
            return Err(io::Error::other(format!(
                "{}: PNG figures need pmb built with the feature `png`",
                path.display()
            )));
        }
    }
    Ok(path)
}

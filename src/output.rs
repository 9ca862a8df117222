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
//! - a folder is an error, and nothing is written.
//!
//! Temporary names are `.NAME.pmb-tmp-PID-N`, with `NAME` the target's file name cut to
//! [`NAME_KEPT`] bytes, so they stay within the 255-byte file-name limit. A run killed
//! between the write and the rename leaves its temporary behind: the next write of the same
//! target removes every `.NAME.pmb-tmp-PID-*` whose process `PID` no longer runs (Linux:
//! `/proc/PID` is gone; where there is no `/proc`, nothing is removed).

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporary files of one process (threads may write side by side).
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The most bytes of the target's file name kept in a temporary name (255-byte limit: the
/// dot, the marker, a pid and a counter fit in the other 55).
pub const NAME_KEPT: usize = 200;

/// Marks a temporary name, between the target's name and the pid.
pub const TEMPORARY_MARK: &str = ".pmb-tmp-";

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
    let prefix = temporary_prefix(&target);
    remove_stale(&target, &prefix);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = folder_of(&target).join(format!("{prefix}{}-{n}", std::process::id()));
    let written = (|| {
        let mut f = fs::File::create(&tmp)?;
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

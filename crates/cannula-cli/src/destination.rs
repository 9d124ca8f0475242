//! Where an output file goes, and how it is written there (docs/limits.md "Output paths").
//!
//! An output path is one of:
//! - `-`, or a path to the pipe or regular file that standard output is open on
//!   (`/dev/stdout` in `cannula … -o /dev/stdout | less`): the bytes go to standard output,
//!   and what the command would have printed there goes to standard error instead
//!   ([`stdout_taken`]);
//! - a FIFO or a character device (`/dev/null`), also through a symbolic link: written in
//!   place, with no temporary file;
//! - a regular file, none yet, or a symbolic link (followed, also when dangling) to either:
//!   replaced atomically. The bytes go to a temporary file beside the link's final target,
//!   are synced, and the temporary is renamed over that target; the link stays;
//! - anything else (a folder, a socket, a block device): refused, naming the path.

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::CliError;
use crate::temporaries::Batch;

/// Links followed before a path is taken as a loop (as the kernel's `ELOOP`).
const MAX_LINKS: usize = 40;

/// Set once an output has been written to standard output.
static STDOUT_TAKEN: AtomicBool = AtomicBool::new(false);

/// Whether an output file went to standard output: the command's own text then goes to
/// standard error.
pub fn stdout_taken() -> bool {
    STDOUT_TAKEN.load(Ordering::Relaxed)
}

/// Where the bytes of one output file go.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// This process's standard output.
    Stdout,
    /// A FIFO or a character device, opened and written in place.
    Stream(PathBuf),
    /// A regular file, existing or not, at this path (every link resolved): replaced
    /// atomically.
    File(PathBuf),
}

/// `path` as messages and summaries show it: `standard output` for `-`.
pub fn shown(path: &Path) -> String {
    if path.as_os_str() == "-" {
        "standard output".to_owned()
    } else {
        path.display().to_string()
    }
}

fn refuse(path: &Path, problem: &str) -> CliError {
    CliError::Output {
        path: path.to_path_buf(),
        what: "write the file".into(),
        problem: problem.to_owned(),
    }
}

fn io_error(path: &Path, what: &str, source: io::Error) -> CliError {
    CliError::Write {
        path: path.to_path_buf(),
        what: what.into(),
        source,
    }
}

/// Where the output file `path` goes, or why it cannot go there.
pub fn classify(path: &Path) -> Result<Target, CliError> {
    if path.as_os_str() == "-" {
        return Ok(Target::Stdout);
    }
    if path.as_os_str().as_bytes().ends_with(b"/") || path.file_name().is_none() {
        return Err(refuse(
            path,
            "the path names a folder (it ends in `/`), where a file is expected",
        ));
    }
    let resolved = |path: &Path| {
        resolve_links(path)
            .map(Target::File)
            .map_err(|e| io_error(path, "write the file", e))
    };
    let meta = match fs::metadata(path) {
        Ok(meta) => meta,
        // A new file, or the missing target of a link.
        Err(e) if e.kind() == io::ErrorKind::NotFound => return resolved(path),
        Err(e) => return Err(io_error(path, "write the file", e)),
    };
    let t = meta.file_type();
    if !t.is_char_device() && is_stdout(&meta) {
        return Ok(Target::Stdout);
    }
    if t.is_file() {
        resolved(path)
    } else if t.is_fifo() || t.is_char_device() {
        Ok(Target::Stream(path.to_path_buf()))
    } else if t.is_dir() {
        Err(refuse(path, "it is a folder, where a file is expected"))
    } else {
        let kind = if t.is_socket() {
            "a socket"
        } else if t.is_block_device() {
            "a block device"
        } else {
            "not a regular file"
        };
        Err(refuse(
            path,
            &format!(
                "it is {kind}; an output goes only to a regular file, a FIFO, a \
                 character device or `-` (standard output)"
            ),
        ))
    }
}

/// Whether `meta` is the file standard output is open on.
fn is_stdout(meta: &fs::Metadata) -> bool {
    use std::os::fd::AsFd;
    let Ok(fd) = io::stdout().as_fd().try_clone_to_owned() else {
        return false;
    };
    match fs::File::from(fd).metadata() {
        Ok(out) => out.dev() == meta.dev() && out.ino() == meta.ino(),
        Err(_) => false,
    }
}

/// `path` with every symbolic link of its last component followed to the final target
/// (which may not exist yet). A relative link target is taken from the link's folder.
pub fn resolve_links(path: &Path) -> io::Result<PathBuf> {
    let mut at = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&at) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = fs::read_link(&at)?;
                at = match at.parent() {
                    Some(dir) if target.is_relative() => dir.join(target),
                    _ => target,
                };
            }
            Ok(_) => return Ok(at),
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(at),
            Err(e) => return Err(e),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

/// One output file: the path as the user gave it (for messages), where it goes, its bytes.
#[derive(Debug)]
pub struct Output<'a> {
    /// The path as given.
    pub shown: PathBuf,
    /// Where it goes ([`classify`]).
    pub target: Target,
    /// The complete contents.
    pub bytes: &'a [u8],
}

/// A temporary written in full, waiting to be renamed over its target.
struct Staged<'a> {
    temporary: PathBuf,
    target: PathBuf,
    shown: &'a Path,
}

/// Writes every output and removes the files in `stale` (old files of the command that this
/// run does not produce). Regular files are staged in temporaries (registered in `batch`)
/// first; then the streams are written; then, with signals held off, `stale` is removed and
/// every temporary renamed over its target. An error before that last step changes no
/// regular file.
pub fn write_all(outputs: &[Output], stale: &[PathBuf], mut batch: Batch) -> Result<(), CliError> {
    let mut staged = Vec::new();
    for out in outputs {
        if let Target::File(target) = &out.target {
            let temporary = stage(&mut batch, target, out.bytes)
                .map_err(|e| io_error(&out.shown, "write the file", e))?;
            staged.push(Staged {
                temporary,
                target: target.clone(),
                shown: &out.shown,
            });
        }
    }
    for out in outputs {
        match &out.target {
            Target::Stdout => write_stdout(out.bytes),
            Target::Stream(path) => write_stream(path, out.bytes),
            Target::File(_) => Ok(()),
        }
        .map_err(|e| io_error(&out.shown, "write the file", e))?;
    }
    batch.settle(|| {
        for old in stale {
            fs::remove_file(old).map_err(|e| io_error(old, "remove the old file", e))?;
        }
        for s in &staged {
            fs::rename(&s.temporary, &s.target)
                .map_err(|e| io_error(s.shown, "replace the file", e))?;
        }
        Ok(())
    })
}

/// Writes `bytes` to a new temporary beside `target`, synced, with the permissions of the
/// file it will replace (if any); returns the temporary's path.
fn stage(batch: &mut Batch, target: &Path, bytes: &[u8]) -> io::Result<PathBuf> {
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "not a file name"))?;
    let dir = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let (path, mut file) = batch.file(dir, name)?;
    if let Ok(old) = fs::metadata(target) {
        let mode = old.permissions().mode() & 0o777;
        file.set_permissions(fs::Permissions::from_mode(mode))?;
    }
    file.write_all(bytes)?;
    file.sync_all()?;
    Ok(path)
}

/// Writes `bytes` to standard output. A reader that went away (`| head`) is no error.
fn write_stdout(bytes: &[u8]) -> io::Result<()> {
    STDOUT_TAKEN.store(true, Ordering::Relaxed);
    let mut out = io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

/// Writes `bytes` into the FIFO or device `path` (opening a FIFO waits for its reader).
fn write_stream(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = OpenOptions::new().write(true).open(path)?;
    file.write_all(bytes)?;
    file.flush()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    #[test]
    fn links_are_followed_to_the_final_target() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        fs::write(d.join("real"), "x").unwrap();
        symlink("real", d.join("one")).unwrap();
        symlink(d.join("one"), d.join("two")).unwrap();
        symlink("missing", d.join("dangling")).unwrap();
        symlink("loop", d.join("loop")).unwrap();
        assert_eq!(resolve_links(&d.join("two")).unwrap(), d.join("real"));
        assert_eq!(resolve_links(&d.join("real")).unwrap(), d.join("real"));
        assert_eq!(resolve_links(&d.join("new")).unwrap(), d.join("new"));
        assert_eq!(
            classify(&d.join("dangling")).unwrap(),
            Target::File(d.join("missing"))
        );
        assert!(resolve_links(&d.join("loop")).is_err());
        assert!(classify(&d.join("loop")).is_err());
    }

    #[test]
    fn kinds_of_path() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        assert_eq!(classify(Path::new("-")).unwrap(), Target::Stdout);
        assert_eq!(
            classify(Path::new("/dev/null")).unwrap(),
            Target::Stream("/dev/null".into())
        );
        let e = classify(d).unwrap_err().to_string();
        assert!(
            e.contains("cannot write the file: it is a folder, where"),
            "{e}"
        );
        let e = classify(&d.join("sub/")).unwrap_err().to_string();
        assert!(e.contains("names a folder"), "{e}");
        let socket = d.join("socket");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        let e = classify(&socket).unwrap_err().to_string();
        assert!(
            e.starts_with(&format!(
                "{}: cannot write the file: it is a socket",
                socket.display()
            )),
            "{e}"
        );
        fs::write(d.join("file"), "x").unwrap();
        let e = classify(&d.join("file/x")).unwrap_err().to_string();
        assert!(e.contains("file/x: cannot write the file"), "{e}");
    }

    #[test]
    fn replacing_keeps_the_mode_and_writes_through_links() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        let real = d.join("real.txt");
        fs::write(&real, "old").unwrap();
        fs::set_permissions(&real, fs::Permissions::from_mode(0o600)).unwrap();
        symlink("real.txt", d.join("link.txt")).unwrap();
        let out = Output {
            shown: d.join("link.txt"),
            target: classify(&d.join("link.txt")).unwrap(),
            bytes: b"new",
        };
        write_all(&[out], &[], Batch::new()).unwrap();
        assert_eq!(fs::read(&real).unwrap(), b"new");
        assert!(fs::symlink_metadata(d.join("link.txt"))
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(
            fs::metadata(&real).unwrap().permissions().mode() & 0o777,
            0o600
        );
        assert_eq!(fs::read_dir(d).unwrap().count(), 2);
    }
}

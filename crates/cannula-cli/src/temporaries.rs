//! The temporary files and folders of this process, and what becomes of them when it is
//! interrupted (docs/limits.md "Output paths").
//!
//! Every temporary an output is staged in is created through a [`Batch`] and registered in
//! one process-wide list while it lives. [`remove_on_signals`] starts a thread that, on
//! SIGINT, SIGTERM or SIGHUP, removes everything on the list and exits with status 128 + the
//! signal's number (130, 143, 129). The list's lock is held while a batch is created and
//! while it is settled (its temporaries renamed into place), so a signal lands either before
//! the renames, and the destination is untouched, or after all of them.
//!
//! SIGKILL cannot be handled: a temporary it interrupts stays. Before a batch creates a
//! temporary in a folder, it removes the stale ones of the same output there: entries whose
//! name has the exact temporary pattern for that output (`.NAME.PID-N.tmp`, or
//! `.NAME.tmp-PID-N` for a folder) and whose PID is not a live process.

use std::ffi::OsStr;
use std::fs::{self, File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, MutexGuard};

/// What a registered path is, and so how it is removed.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    /// A temporary file.
    File,
    /// A temporary folder, removed with all it holds.
    Tree,
    /// A folder created on the way to an output, removed only while it is empty.
    Created,
}

/// Every live temporary of this process, oldest first.
static LIVE: Mutex<Vec<(PathBuf, Kind)>> = Mutex::new(Vec::new());
/// Makes each temporary name of this process unique.
static COUNTER: AtomicUsize = AtomicUsize::new(0);

fn live() -> MutexGuard<'static, Vec<(PathBuf, Kind)>> {
    LIVE.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn remove(path: &Path, kind: Kind) {
    let _ = match kind {
        Kind::File => fs::remove_file(path),
        Kind::Tree => fs::remove_dir_all(path),
        Kind::Created => fs::remove_dir(path),
    };
}

/// Starts the thread that removes the live temporaries on SIGINT, SIGTERM or SIGHUP and
/// exits with status 128 + the signal's number. Without it (if the handler cannot be
/// installed) the signals keep their default action.
pub fn remove_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGHUP, SIGINT, SIGTERM]) else {
        return;
    };
    let _ = std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // Held until the process ends: no batch is created or settled after this.
                let list = live();
                for (path, kind) in list.iter().rev() {
                    remove(path, *kind);
                }
                std::process::exit(128 + signal);
            }
        });
}

/// The temporaries of one output (a file, a set of files, a folder), registered while they
/// live. Dropped unsettled, it removes them, newest first.
#[derive(Debug, Default)]
pub struct Batch {
    entries: Vec<(PathBuf, Kind)>,
}

impl Batch {
    /// An empty batch.
    pub fn new() -> Self {
        Self::default()
    }

    /// Creates and registers a new temporary file `.NAME.PID-N.tmp` in `dir` for the output
    /// file `name`, after removing stale ones of dead processes.
    pub fn file(&mut self, dir: &Path, name: &OsStr) -> io::Result<(PathBuf, File)> {
        remove_stale(dir, name, Kind::File);
        let mut list = live();
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = dir.join(file_pattern(name, std::process::id(), n));
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(file) => {
                    self.register(&mut list, path.clone(), Kind::File);
                    return Ok((path, file));
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// Creates and registers a new temporary folder `.NAME.tmp-PID-N` in `parent` for the
    /// output folder `name`, after removing stale ones of dead processes.
    pub fn folder(&mut self, parent: &Path, name: &OsStr) -> io::Result<PathBuf> {
        remove_stale(parent, name, Kind::Tree);
        let mut list = live();
        loop {
            let n = COUNTER.fetch_add(1, Ordering::Relaxed);
            let path = parent.join(folder_pattern(name, std::process::id(), n));
            match fs::create_dir(&path) {
                Ok(()) => {
                    self.register(&mut list, path.clone(), Kind::Tree);
                    return Ok(path);
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => continue,
                Err(e) => return Err(e),
            }
        }
    }

    /// Creates `dir` and the missing folders above it, each registered so that it is removed
    /// again (if empty) when the batch fails or a signal lands; kept once settled.
    pub fn create_folders(&mut self, dir: &Path) -> io::Result<()> {
        let mut missing = Vec::new();
        let mut at = dir;
        while !at.as_os_str().is_empty() && fs::symlink_metadata(at).is_err() {
            missing.push(at.to_path_buf());
            match at.parent() {
                Some(p) => at = p,
                None => break,
            }
        }
        for folder in missing.into_iter().rev() {
            let mut list = live();
            match fs::create_dir(&folder) {
                Ok(()) => self.register(&mut list, folder, Kind::Created),
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && folder.is_dir() => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    fn register(&mut self, list: &mut Vec<(PathBuf, Kind)>, path: PathBuf, kind: Kind) {
        list.push((path.clone(), kind));
        self.entries.push((path, kind));
    }

    /// Runs `moves` (the renames that put the outputs in place) with the list locked, so
    /// that no signal can be handled half-way through. Then, whatever `moves` returned, the
    /// temporaries left are removed; the folders created on the way are kept if it
    /// succeeded.
    pub fn settle<T, E>(mut self, moves: impl FnOnce() -> Result<T, E>) -> Result<T, E> {
        let mut list = live();
        let result = moves();
        let keep_created = result.is_ok();
        self.release(&mut list, keep_created);
        result
    }

    fn release(&mut self, list: &mut Vec<(PathBuf, Kind)>, keep_created: bool) {
        for (path, kind) in self.entries.drain(..).rev() {
            if !(keep_created && kind == Kind::Created) {
                remove(&path, kind);
            }
            if let Some(i) = list.iter().rposition(|(p, _)| *p == path) {
                list.remove(i);
            }
        }
    }
}

impl Drop for Batch {
    fn drop(&mut self) {
        if !self.entries.is_empty() {
            let mut list = live();
            self.release(&mut list, false);
        }
    }
}

/// The name of temporary file `n` of process `pid` for the output file `name`.
fn file_pattern(name: &OsStr, pid: u32, n: usize) -> String {
    format!(".{}.{pid}-{n}.tmp", name.to_string_lossy())
}

/// The name of temporary folder `n` of process `pid` for the output folder `name`.
fn folder_pattern(name: &OsStr, pid: u32, n: usize) -> String {
    format!(".{}.tmp-{pid}-{n}", name.to_string_lossy())
}

/// The PID in `entry` if it is exactly a temporary name of `kind` for `name`.
fn temporary_pid(entry: &str, name: &str, kind: Kind) -> Option<u32> {
    let rest = entry.strip_prefix('.')?.strip_prefix(name)?;
    let ids = match kind {
        Kind::File => rest.strip_prefix('.')?.strip_suffix(".tmp")?,
        Kind::Tree => rest.strip_prefix(".tmp-")?,
        Kind::Created => return None,
    };
    let (pid, n) = ids.split_once('-')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if digits(pid) && digits(n) {
        pid.parse().ok()
    } else {
        None
    }
}

/// Whether `pid` may be a live process (true unless the system says there is none).
fn alive(pid: u32) -> bool {
    let Some(pid) = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
    else {
        return true;
    };
    !matches!(
        rustix::process::test_kill_process(pid),
        Err(rustix::io::Errno::SRCH)
    )
}

/// Removes from `dir` the temporaries of `kind` for output `name` that processes no longer
/// alive left (after SIGKILL). Only entries of the exact pattern, of the right type (a
/// regular file, or a folder, not a link), are touched; any error leaves them.
fn remove_stale(dir: &Path, name: &OsStr, kind: Kind) {
    let (Some(name), Ok(entries)) = (name.to_str(), fs::read_dir(dir)) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(pid) = file_name
            .to_str()
            .and_then(|f| temporary_pid(f, name, kind))
        else {
            continue;
        };
        if pid == std::process::id() || alive(pid) {
            continue;
        }
        let path = entry.path();
        match fs::symlink_metadata(&path) {
            Ok(m) if kind == Kind::File && m.is_file() => remove(&path, kind),
            Ok(m) if kind == Kind::Tree && m.is_dir() => remove(&path, kind),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn patterns_are_recognised_exactly() {
        let name = "out.csv";
        assert_eq!(
            temporary_pid(".out.csv.123-0.tmp", name, Kind::File),
            Some(123)
        );
        assert_eq!(
            temporary_pid(".out.csv.tmp-77-12", name, Kind::Tree),
            Some(77)
        );
        for other in [
            "out.csv",
            ".out.csv.123-0.tmp~",
            ".out.csv.12a-0.tmp",
            ".out.csv.123-.tmp",
            ".out.csv.-1.tmp",
            ".out.csv.123.tmp",
            ".xout.csv.123-0.tmp",
            ".out.csv.tmp-77-12",
        ] {
            assert_eq!(temporary_pid(other, name, Kind::File), None, "{other}");
        }
        assert_eq!(temporary_pid(".out.csv.123-0.tmp", name, Kind::Tree), None);
        assert_eq!(file_pattern(OsStr::new(name), 9, 2), ".out.csv.9-2.tmp");
        assert_eq!(folder_pattern(OsStr::new("r"), 9, 2), ".r.tmp-9-2");
    }

    #[test]
    fn stale_temporaries_of_dead_processes_only_are_removed() {
        let dir = tempfile::tempdir().unwrap();
        // A PID above the kernel's maximum (2^22) is never alive.
        let dead = 4_194_304 + 17;
        let own = std::process::id();
        for f in [
            format!(".out.csv.{dead}-0.tmp"),
            format!(".out.csv.{own}-999999.tmp"),
            format!(".other.csv.{dead}-0.tmp"),
            "out.csv".to_owned(),
        ] {
            fs::write(dir.path().join(f), "x").unwrap();
        }
        fs::create_dir(dir.path().join(format!(".out.csv.{dead}-1.tmp"))).unwrap();
        fs::create_dir(dir.path().join(format!(".r.tmp-{dead}-0"))).unwrap();
        fs::write(dir.path().join(format!(".r.tmp-{dead}-0/a")), "x").unwrap();

        let mut batch = Batch::new();
        let (tmp, _) = batch.file(dir.path(), OsStr::new("out.csv")).unwrap();
        let mut expected = vec![
            format!(".other.csv.{dead}-0.tmp"),
            format!(".out.csv.{dead}-1.tmp"), // a folder: not a temporary file
            format!(".out.csv.{own}-999999.tmp"),
            format!(".r.tmp-{dead}-0"),
            tmp.file_name().unwrap().to_string_lossy().into_owned(),
            "out.csv".to_owned(),
        ];
        expected.sort();
        assert_eq!(names(dir.path()), expected);
        drop(batch);
        assert!(!tmp.exists(), "an unsettled batch removes its temporaries");

        let mut batch = Batch::new();
        let t = batch.folder(dir.path(), OsStr::new("r")).unwrap();
        assert!(!dir.path().join(format!(".r.tmp-{dead}-0")).exists());
        batch
            .settle(|| fs::rename(&t, dir.path().join("r")))
            .unwrap();
        assert!(dir.path().join("r").is_dir());
        assert!(!live().iter().any(|(p, _)| p.starts_with(dir.path())));
    }

    #[test]
    fn created_folders_go_unless_settled() {
        let dir = tempfile::tempdir().unwrap();
        let deep = dir.path().join("a/b/c");
        let mut batch = Batch::new();
        batch.create_folders(&deep).unwrap();
        assert!(deep.is_dir());
        drop(batch);
        assert_eq!(names(dir.path()), Vec::<String>::new());

        let mut batch = Batch::new();
        batch.create_folders(&deep).unwrap();
        batch.settle(|| Ok::<(), io::Error>(())).unwrap();
        assert!(deep.is_dir());
    }
}

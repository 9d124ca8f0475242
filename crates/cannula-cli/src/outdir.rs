//! Output folders of `cannula reproduce` and `cannula sweep`: a set of files published into a
//! folder so that no stale file of the command is left mixed with new ones.
//!
//! The files are first written (each with [`write_atomic`]) into a fresh temporary folder beside
//! the output folder, `.NAME.tmp-PID-N`. Then:
//! - if the output folder does not exist, the temporary folder is renamed to it: the whole set
//!   appears at once;
//! - if it exists, every file the command owns is replaced by its new version (a rename, so a
//!   reader sees the old or the new file, never a part), owned files the run did not produce are
//!   deleted, and the temporary folder is removed. Files the command does not own are left as
//!   they are.
//!
//! On any error the temporary folder is removed and the output folder is untouched.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::CliError;
use crate::output::write_atomic;

/// Removes the temporary folder unless it was moved into place.
struct TempDir(Option<PathBuf>);

impl Drop for TempDir {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_dir_all(p);
        }
    }
}

fn io(path: &Path, what: &str, source: std::io::Error) -> CliError {
    CliError::Write {
        path: path.to_path_buf(),
        what: what.into(),
        source,
    }
}

/// Publishes `files` (name, contents) into `dir` as described in the module documentation.
/// `owned` lists every file name the command may write there (a superset of `files`' names).
pub fn publish(dir: &Path, owned: &[&str], files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
    for (name, _) in files {
        debug_assert!(owned.contains(&name.as_str()), "{name} is not owned");
    }
    let name = dir
        .file_name()
        .ok_or_else(|| CliError::new(format!("{}: not a folder name", dir.display())))?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(CliError::new(format!(
            "{}: exists and is not a folder",
            dir.display()
        )));
    }
    std::fs::create_dir_all(&parent).map_err(|e| io(&parent, "create the folder", e))?;
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let tmp = loop {
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let tmp = parent.join(format!(".{name}.tmp-{}-{n}", std::process::id()));
        match std::fs::create_dir(&tmp) {
            Ok(()) => break tmp,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(io(&tmp, "create a temporary folder", e)),
        }
    };
    let mut guard = TempDir(Some(tmp.clone()));
    for (file, bytes) in files {
        let path = tmp.join(file);
        write_atomic(&path, bytes).map_err(|e| io(&path, "write the file", e))?;
    }
    if !dir.exists() && std::fs::rename(&tmp, dir).is_ok() {
        guard.0 = None;
        return Ok(());
    }
    for stale in owned {
        if !files.iter().any(|(n, _)| n == stale) {
            let p = dir.join(stale);
            if p.is_file() {
                std::fs::remove_file(&p).map_err(|e| io(&p, "remove the old file", e))?;
            }
        }
    }
    for (file, _) in files {
        let to = dir.join(file);
        std::fs::rename(tmp.join(file), &to).map_err(|e| io(&to, "replace the file", e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn fresh_and_reused_folders() {
        let root = tempfile::tempdir().unwrap();
        let out = root.path().join("out");
        let owned = ["a.txt", "b.txt", "c.txt"];
        let files = vec![
            ("a.txt".to_owned(), b"new a".to_vec()),
            ("b.txt".to_owned(), b"new b".to_vec()),
        ];
        publish(&out, &owned, &files).unwrap();
        assert_eq!(names(&out), ["a.txt", "b.txt"]);
        assert_eq!(names(root.path()), ["out"]);

        std::fs::write(out.join("a.txt"), "old").unwrap();
        std::fs::write(out.join("c.txt"), "stale").unwrap();
        std::fs::write(out.join("mine.txt"), "user's").unwrap();
        publish(&out, &owned, &files).unwrap();
        assert_eq!(names(&out), ["a.txt", "b.txt", "mine.txt"]);
        assert_eq!(std::fs::read(out.join("a.txt")).unwrap(), b"new a");
        assert_eq!(names(root.path()), ["out"], "no temporary folder left");

        let file = root.path().join("file");
        std::fs::write(&file, "x").unwrap();
        assert!(publish(&file, &owned, &files).is_err());
    }
}

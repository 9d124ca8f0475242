//! Output folders: the folder of `cannula reproduce` and `cannula sweep`, the plot folders of
//! `branches --plot` and `design --plot`, published as a set so that no stale file of the
//! command is left mixed with new ones, and the CSV folder of `ftl --csv` (docs/limits.md
//! "Output paths").
//!
//! A symbolic link to a folder (or a dangling one) is followed: the files go into its
//! target, and the link stays. `-` is refused (it is standard output, one file).
//!
//! [`publish`]:
//! - if the output folder does not exist, the files are written into a fresh temporary
//!   folder beside it, `.NAME.tmp-PID-N`, which is then renamed to it: the whole set appears
//!   at once;
//! - if it exists, each file the run produces is staged beside its target and written as
//!   [`crate::output::write_file`] writes one (a link followed, a FIFO written in place); then,
//!   with signals held off, owned files the run did not produce are deleted and every staged
//!   file renamed over its target. Files the command does not own are left as they are.
//!
//! On any error, and on SIGINT or SIGTERM, the temporaries are removed and no file of the
//! output folder has changed (only streams — FIFOs, devices — may have been written).

use std::io;
use std::path::{Path, PathBuf};

use crate::destination::{classify, resolve_links, write_all, Output};
use crate::error::CliError;
use crate::temporaries::Batch;

fn io_error(path: &Path, what: &str, source: io::Error) -> CliError {
    CliError::Write {
        path: path.to_path_buf(),
        what: what.into(),
        source,
    }
}

/// What an output folder path is now.
#[derive(Debug, PartialEq)]
pub enum Folder {
    /// A folder (or a link to one), used as it is.
    Existing,
    /// Nothing yet; the folder will be made at this path (links resolved).
    New(PathBuf),
}

/// What the output folder `dir` is, or why it cannot be one; `what` says what would be
/// done with it in a message ("create the folder").
pub fn check(dir: &Path, what: &str) -> Result<Folder, CliError> {
    let refuse = |problem: &str| CliError::Output {
        path: dir.to_path_buf(),
        what: what.into(),
        problem: problem.into(),
    };
    if dir.as_os_str() == "-" {
        return Err(refuse(
            "`-` (standard output) takes one file, not a folder (write `./-` for a folder \
             named `-`)",
        ));
    }
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => Ok(Folder::Existing),
        Ok(_) => Err(refuse("it exists and is not a folder")),
        Err(e) if e.kind() == io::ErrorKind::NotFound => resolve_links(dir)
            .map(Folder::New)
            .map_err(|e| io_error(dir, what, e)),
        Err(e) => Err(io_error(dir, what, e)),
    }
}

/// Publishes `files` (name, contents) into `dir` as described in the module documentation.
/// `owned` lists every file name the command may write there (a superset of `files`' names).
pub fn publish(dir: &Path, owned: &[&str], files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
    for (name, _) in files {
        debug_assert!(owned.contains(&name.as_str()), "{name} is not owned");
    }
    match check(dir, "create the folder")? {
        Folder::New(real) => publish_new(dir, &real, files),
        Folder::Existing => {
            let stale: Vec<PathBuf> = owned
                .iter()
                .filter(|stale| !files.iter().any(|(n, _)| n == *stale))
                .map(|stale| dir.join(stale))
                .filter(|p| p.is_file())
                .collect();
            let named: Vec<(PathBuf, &[u8])> = files
                .iter()
                .map(|(name, bytes)| (dir.join(name), bytes.as_slice()))
                .collect();
            write_outputs(&named, &stale, Batch::new())
        }
    }
}

/// Writes `files` into a temporary folder beside `real` (the folder `dir` names, which does
/// not exist), then renames it to `real`.
fn publish_new(dir: &Path, real: &Path, files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
    let name = real.file_name().ok_or_else(|| CliError::Output {
        path: dir.to_path_buf(),
        what: "create the folder".into(),
        problem: "it is not a folder name".into(),
    })?;
    let parent = match real.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let mut batch = Batch::new();
    let create = |e| io_error(dir, "create the folder", e);
    batch.create_folders(&parent).map_err(create)?;
    let tmp = batch.folder(&parent, name).map_err(create)?;
    for (file, bytes) in files {
        write_new(&tmp.join(file), bytes)
            .map_err(|e| io_error(&dir.join(file), "write the file", e))?;
    }
    batch.settle(|| std::fs::rename(&tmp, real).map_err(create))
}

/// Writes a new file in a private temporary folder, synced.
fn write_new(path: &Path, bytes: &[u8]) -> io::Result<()> {
    use std::io::Write;
    let mut file = std::fs::File::create_new(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Writes `files` (paths in `dir`, contents) as [`crate::output::write_file`] writes each,
/// all renamed into place together; `dir` and the folders above it are created first if
/// missing (and removed again on an error). The folder of `ftl --csv`.
pub fn write_in<B: AsRef<[u8]>>(dir: &Path, files: &[(PathBuf, B)]) -> Result<(), CliError> {
    let what = "create the directory";
    let mut batch = Batch::new();
    if let Folder::New(real) = check(dir, what)? {
        batch
            .create_folders(&real)
            .map_err(|e| io_error(dir, what, e))?;
    }
    let named: Vec<(PathBuf, &[u8])> = files
        .iter()
        .map(|(path, bytes)| (path.clone(), bytes.as_ref()))
        .collect();
    write_outputs(&named, &[], batch)
}

/// Classifies every path of `files`, then writes them all ([`write_all`]).
fn write_outputs(
    files: &[(PathBuf, &[u8])],
    stale: &[PathBuf],
    batch: Batch,
) -> Result<(), CliError> {
    let outputs = files
        .iter()
        .map(|(path, bytes)| {
            Ok(Output {
                shown: path.clone(),
                target: classify(path)?,
                bytes,
            })
        })
        .collect::<Result<Vec<_>, CliError>>()?;
    write_all(&outputs, stale, batch)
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

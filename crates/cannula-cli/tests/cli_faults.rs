//! Fault suite of the output paths (docs/limits.md "Output paths"). Every command that
//! writes files is run against a symbolic link (to a file, dangling, to a folder), a FIFO
//! (standing in for a device too), `/dev/null`, `-`, a folder where a file goes, a socket, a
//! file where a folder goes and a read-only folder; writers are killed with SIGTERM, SIGINT
//! and SIGKILL mid-write; truncated and huge input files are fed in. Each case snapshots the
//! folders involved before and after and asserts that nothing but the destination changed,
//! that the destination is never partial, and that no temporary is left.
//!
//! Read-only folders do not stop root: as root the writer is run as `nobody` (uid 65534);
//! where that is impossible the case says so on stderr and is skipped.

mod common;

use std::collections::BTreeMap;
use std::ffi::{OsStr, OsString};
use std::fs;
use std::hash::{Hash, Hasher};
use std::os::unix::fs::{symlink, FileTypeExt, MetadataExt, PermissionsExt};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use common::{write, Run, PAIR};

// ---------------------------------------------------------------- running the binary

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_cannula")
}

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Runs `command` to its end and collects what it printed (stdout may be any bytes).
fn finish(mut command: Command) -> (Run, Vec<u8>) {
    let out = command.stdin(Stdio::null()).output().expect("run cannula");
    let run = Run {
        ok: out.status.success(),
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8(out.stderr).expect("UTF-8 stderr"),
    };
    (run, out.stdout)
}

fn run(args: &[OsString]) -> Run {
    let mut c = Command::new(bin());
    c.args(args);
    let (r, _) = finish(c);
    assert!(!r.stderr.contains("panicked"), "panic: {}", r.stderr);
    r
}

/// Asserts a clean refusal: status 1, nothing on stdout, one line `error: …` that contains
/// each of `parts` and no internal temporary name.
fn assert_refused(r: &Run, parts: &[&str]) {
    assert_eq!(r.code, Some(1), "not refused:\n{}{}", r.stdout, r.stderr);
    assert_eq!(r.stdout, "", "something on stdout");
    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    for p in parts {
        assert!(r.stderr.contains(p), "{p:?} not in {}", r.stderr);
    }
    assert!(
        !r.stderr.contains(".tmp"),
        "a temporary is named: {}",
        r.stderr
    );
}

fn os(parts: &[&dyn AsRef<OsStr>]) -> Vec<OsString> {
    parts.iter().map(|p| p.as_ref().to_os_string()).collect()
}

// ---------------------------------------------------------------- snapshots

/// What one entry of a folder is, without following links.
#[derive(Debug, Clone, PartialEq)]
enum Entry {
    File { len: u64, hash: u64, mode: u32 },
    Folder { mode: u32 },
    Link(PathBuf),
    Fifo,
    Socket,
    Other,
}

fn entry(path: &Path) -> Entry {
    let m = fs::symlink_metadata(path).unwrap();
    let t = m.file_type();
    if t.is_symlink() {
        Entry::Link(fs::read_link(path).unwrap())
    } else if t.is_file() {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        fs::read(path).unwrap().hash(&mut h);
        Entry::File {
            len: m.len(),
            hash: h.finish(),
            mode: m.mode() & 0o7777,
        }
    } else if t.is_dir() {
        Entry::Folder {
            mode: m.mode() & 0o7777,
        }
    } else if t.is_fifo() {
        Entry::Fifo
    } else if t.is_socket() {
        Entry::Socket
    } else {
        Entry::Other
    }
}

/// Every entry under `root` (relative paths), links not followed.
fn snapshot(root: &Path) -> BTreeMap<PathBuf, Entry> {
    fn walk(root: &Path, at: &Path, out: &mut BTreeMap<PathBuf, Entry>) {
        for e in fs::read_dir(at).unwrap() {
            let p = e.unwrap().path();
            let en = entry(&p);
            let is_folder = matches!(en, Entry::Folder { .. });
            out.insert(p.strip_prefix(root).unwrap().to_path_buf(), en);
            if is_folder {
                walk(root, &p, out);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(root, root, &mut out);
    out
}

/// Whether `name` looks like a temporary of `cannula` (`.NAME.PID-N.tmp`, `.NAME.tmp-PID-N`).
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && (name.ends_with(".tmp") || name.contains(".tmp-"))
}

/// Asserts that `after` equals `before` except at or under the relative paths `changed`,
/// and that `after` holds no temporary.
fn assert_only_changed(
    before: &BTreeMap<PathBuf, Entry>,
    after: &BTreeMap<PathBuf, Entry>,
    changed: &[&str],
) {
    let free = |p: &Path| changed.iter().any(|c| p.starts_with(c));
    for (p, e) in after {
        let name = p.file_name().unwrap().to_string_lossy();
        assert!(!is_temporary(&name), "temporary left: {}", p.display());
        if !free(p) {
            assert_eq!(before.get(p), Some(e), "{} changed", p.display());
        }
    }
    for p in before.keys() {
        assert!(
            free(p) || after.contains_key(p),
            "{} was removed",
            p.display()
        );
    }
}

/// Snapshots of several folders at once.
struct Watch(Vec<(PathBuf, BTreeMap<PathBuf, Entry>)>);

impl Watch {
    fn new(dirs: &[&Path]) -> Self {
        Watch(
            dirs.iter()
                .map(|d| (d.to_path_buf(), snapshot(d)))
                .collect(),
        )
    }

    /// Asserts, for each watched folder, that only `changed` (paths relative to that folder)
    /// changed and no temporary is there.
    fn check(&self, changed: &[&str]) {
        for (dir, before) in &self.0 {
            assert_only_changed(before, &snapshot(dir), changed);
        }
    }
}

// ---------------------------------------------------------------- fixtures

/// A fresh temporary folder named `faults-…` (not `.tmp…`, so that a message naming a
/// temporary of `cannula` is told from one naming the test's folder).
fn fresh() -> tempfile::TempDir {
    tempfile::Builder::new()
        .prefix("faults-")
        .tempdir()
        .unwrap()
}

/// The input files, in their own folder (never watched).
struct Inputs {
    _dir: tempfile::TempDir,
    /// The paper's pair with a 20-step deployment and small optimiser settings.
    pair: PathBuf,
    /// The design example.
    task: PathBuf,
}

fn inputs() -> Inputs {
    let dir = fresh();
    // Readable by `nobody` too (the read-only cases under root).
    fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o755)).unwrap();
    let text = format!(
        "{PAIR}\n[deployment]\nsteps = 20\nsamples = 50\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.0, 0.0]\nrotation = [0.0, 2.792526803190927]\n\n\
         [[deployment.waypoints]]\nt = 1.0\nextension = [0.1, 0.1]\n\
         rotation = [0.0, 2.792526803190927]\n\n[optimize]\ncoarse_steps = 20\n\
         coarse_samples = 100\n"
    );
    let pair = write(dir.path(), "pair.toml", &text);
    let task = dir.path().join("design-task.toml");
    fs::copy(example("design-task.toml"), &task).unwrap();
    Inputs {
        _dir: dir,
        pair,
        task,
    }
}

/// A fresh folder, 0755 (so that `nobody` can pass through it), with a bystander file.
fn work() -> tempfile::TempDir {
    let dir = fresh();
    fs::set_permissions(dir.path(), fs::Permissions::from_mode(0o755)).unwrap();
    write(dir.path(), "bystander.txt", "not an output\n");
    dir
}

/// A command that writes one file (`folder == false`) or a folder of files.
struct Writer {
    name: &'static str,
    /// The arguments with the destination `dest`.
    args: fn(&Inputs, &Path) -> Vec<OsString>,
    /// Whether `--json` can be added (then with `-` the JSON goes to stderr).
    json: bool,
}

const SOLVE: Writer = Writer {
    name: "solve --csv",
    args: |i, d| os(&[&"solve", &i.pair, &"--points", &"50", &"--csv", &d]),
    json: true,
};
const VIEW: Writer = Writer {
    name: "view -o",
    args: |i, d| os(&[&"view", &i.pair, &"--configuration", &"-o", &d]),
    json: false,
};
const PLAN: Writer = Writer {
    name: "plan -o",
    args: |i, d| {
        os(&[
            &"plan",
            &i.pair,
            &"--steps",
            &"10",
            &"--samples",
            &"50",
            &"-o",
            &d,
        ])
    },
    json: true,
};
const OPTIMIZE: Writer = Writer {
    name: "optimize -o",
    args: |i, d| {
        os(&[
            &"optimize",
            &i.pair,
            &"--knots",
            &"1",
            &"--budget",
            &"40",
            &"--steps",
            &"20",
            &"--samples",
            &"100",
            &"--quiet",
            &"-o",
            &d,
        ])
    },
    json: true,
};
const DESIGN: Writer = Writer {
    name: "design -o",
    args: |i, d| os(&[&"design", &i.task, &"--top", &"1", &"-o", &d]),
    json: true,
};

const FTL_CSV: Writer = Writer {
    name: "ftl --csv",
    args: |i, d| os(&[&"ftl", &i.pair, &"--csv", &d]),
    json: true,
};
const BRANCHES_PLOT: Writer = Writer {
    name: "branches --plot",
    args: |i, d| {
        os(&[
            &"branches",
            &i.pair,
            &"--tube",
            &"2",
            &"--points",
            &"60",
            &"--plot",
            &d,
        ])
    },
    json: true,
};
const SWEEP_OUT: Writer = Writer {
    name: "sweep --out",
    args: |i, d| {
        os(&[
            &"sweep",
            &i.pair,
            &"--param",
            &"configuration.rotation[2]",
            &"--from",
            &"0",
            &"--to",
            &"3",
            &"--count",
            &"3",
            &"--quiet",
            &"--out",
            &d,
        ])
    },
    json: true,
};
const DESIGN_PLOT: Writer = Writer {
    name: "design --plot",
    args: |i, d| os(&[&"design", &i.task, &"--top", &"1", &"--plot", &d]),
    json: true,
};
const REPRODUCE_OUT: Writer = Writer {
    name: "reproduce --out",
    args: |_, d| os(&[&"reproduce", &"--quick", &"--quiet", &"--out", &d]),
    json: false,
};

/// Runs `w` with destination `dest` (and more arguments), asserting success.
fn ok(w: &Writer, i: &Inputs, dest: &Path, extra: &[&str]) -> (Run, Vec<u8>) {
    let mut c = Command::new(bin());
    c.args((w.args)(i, dest)).args(extra);
    let (r, raw) = finish(c);
    assert!(r.ok, "{} to {}: {}", w.name, dest.display(), r.stderr);
    (r, raw)
}

fn refused(w: &Writer, i: &Inputs, dest: &Path, parts: &[&str]) {
    let r = run(&(w.args)(i, dest));
    assert_refused(&r, parts);
}

// ---------------------------------------------------------------- read-only folders

/// Who a "cannot write there" case runs as.
enum Unprivileged {
    /// Not root: the test's own user.
    Me,
    /// Root: `nobody`.
    Nobody,
}

/// How to run a writer that must not be able to write the root-owned or 0555 folder `ro`,
/// or `None` (said on stderr) where no such run is possible here.
fn unprivileged(ro: &Path) -> Option<Unprivileged> {
    if rustix::process::geteuid().is_root() {
        // Root passes permission bits: the writer runs as nobody, who can write neither the
        // root-owned 0555 folder nor anything else here.
        let probe = Command::new(bin())
            .arg("--version")
            .uid(65534)
            .gid(65534)
            .output();
        match probe {
            Ok(o) if o.status.success() => Some(Unprivileged::Nobody),
            other => {
                eprintln!(
                    "SKIPPED (read-only folder): running as root, and the binary cannot be run \
                     as nobody here ({other:?})"
                );
                None
            }
        }
    } else {
        let probe = ro.join(".probe");
        if fs::write(&probe, "x").is_ok() {
            let _ = fs::remove_file(&probe);
            eprintln!(
                "SKIPPED (read-only folder): this user can write a 0555 folder (a capability)"
            );
            None
        } else {
            Some(Unprivileged::Me)
        }
    }
}

/// Runs `args` as `who`.
fn run_as(who: &Unprivileged, args: &[OsString]) -> Run {
    let mut c = Command::new(bin());
    c.args(args);
    if let Unprivileged::Nobody = who {
        c.uid(65534).gid(65534);
    }
    let (r, _) = finish(c);
    assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    r
}

/// A 0555 folder in `parent` holding `old.txt`.
fn read_only_folder(parent: &Path) -> PathBuf {
    let ro = parent.join("ro");
    fs::create_dir(&ro).unwrap();
    write(&ro, "old.txt", "old\n");
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
    ro
}

fn make_writable(ro: &Path) {
    fs::set_permissions(ro, fs::Permissions::from_mode(0o755)).unwrap();
}

// ---------------------------------------------------------------- FIFOs

fn mkfifo(path: &Path) {
    let s = Command::new("mkfifo").arg(path).status().expect("mkfifo");
    assert!(s.success());
}

/// Starts a reader of the FIFO `path`; `collect` returns what it read once the writer is
/// done (unblocking the reader if the writer never opened the FIFO).
struct FifoReader {
    path: PathBuf,
    thread: std::thread::JoinHandle<Vec<u8>>,
}

impl FifoReader {
    fn start(path: &Path) -> Self {
        let p = path.to_path_buf();
        FifoReader {
            path: path.to_path_buf(),
            thread: std::thread::spawn(move || fs::read(p).unwrap()),
        }
    }

    fn collect(self) -> Vec<u8> {
        if !self.thread.is_finished() {
            std::thread::sleep(Duration::from_millis(50));
        }
        if !self.thread.is_finished() {
            // The writer never opened it: open it ourselves so the reader sees EOF.
            drop(fs::OpenOptions::new().write(true).open(&self.path));
        }
        self.thread.join().unwrap()
    }
}

// ---------------------------------------------------------------- one-file writers

/// Every destination case of a command that writes one file.
fn file_cases(w: &Writer) {
    let i = inputs();
    let reference = {
        let dir = work();
        let out = dir.path().join("out");
        ok(w, &i, &out, &[]);
        fs::read(&out).unwrap()
    };
    assert!(!reference.is_empty(), "{}: empty output", w.name);

    link_to_a_file_elsewhere(w, &i, &reference);
    dangling_link(w, &i, &reference);
    fifo_and_device(w, &i, &reference);
    standard_output(w, &i, &reference);
    not_a_file(w, &i);
    read_only(w, &i);
}

/// A chain of two links (one relative) to a file in another folder: the target is replaced,
/// the links stay, and the temporary was beside the target (none is left in either folder).
fn link_to_a_file_elsewhere(w: &Writer, i: &Inputs, reference: &[u8]) {
    let here = work();
    let there = work();
    let target = write(there.path(), "target.out", "old\n");
    fs::set_permissions(&target, fs::Permissions::from_mode(0o640)).unwrap();
    symlink(&target, here.path().join("hop")).unwrap();
    symlink("hop", here.path().join("link.out")).unwrap();
    let watch = Watch::new(&[here.path(), there.path()]);
    ok(w, i, &here.path().join("link.out"), &[]);
    watch.check(&["target.out"]);
    assert_eq!(fs::read(&target).unwrap(), reference, "{}", w.name);
    let mode = fs::metadata(&target).unwrap().mode() & 0o777;
    assert_eq!(mode, 0o640, "{}: the file's mode is kept", w.name);
}

/// A dangling link: its target is created, the link stays.
fn dangling_link(w: &Writer, i: &Inputs, reference: &[u8]) {
    let here = work();
    symlink("new.out", here.path().join("link.out")).unwrap();
    let watch = Watch::new(&[here.path()]);
    ok(w, i, &here.path().join("link.out"), &[]);
    watch.check(&["new.out"]);
    assert_eq!(fs::read(here.path().join("new.out")).unwrap(), reference);
}

/// A FIFO (also through a link) gets exactly the bytes a file gets and stays a FIFO;
/// `/dev/null` takes the output and stays the null device.
fn fifo_and_device(w: &Writer, i: &Inputs, reference: &[u8]) {
    let here = work();
    let fifo = here.path().join("pipe");
    mkfifo(&fifo);
    symlink("pipe", here.path().join("link")).unwrap();
    let watch = Watch::new(&[here.path()]);
    for dest in ["pipe", "link"] {
        let reader = FifoReader::start(&fifo);
        ok(w, i, &here.path().join(dest), &[]);
        assert_eq!(reader.collect(), reference, "{} into a FIFO", w.name);
    }
    watch.check(&[]);

    let null = Path::new("/dev/null");
    let before = fs::metadata(null).unwrap();
    ok(w, i, null, &[]);
    let after = fs::metadata(null).unwrap();
    assert!(after.file_type().is_char_device(), "/dev/null replaced");
    assert_eq!(after.rdev(), before.rdev());
    assert_eq!(after.ino(), before.ino());
}

/// `-`: the file is all of stdout; the command's own text (summary or JSON) is on stderr.
fn standard_output(w: &Writer, i: &Inputs, reference: &[u8]) {
    let here = work();
    let watch = Watch::new(&[here.path()]);
    let (r, raw) = ok(w, i, Path::new("-"), &[]);
    assert_eq!(raw, reference, "{}: stdout is exactly the file", w.name);
    assert!(!r.stderr.is_empty(), "{}: no summary on stderr", w.name);
    if w.json {
        let (r, raw) = ok(w, i, Path::new("-"), &["--json"]);
        assert_eq!(raw, reference, "{} --json", w.name);
        let v: serde_json::Value = serde_json::from_str(&r.stderr)
            .unwrap_or_else(|e| panic!("{}: stderr is not the JSON ({e}): {}", w.name, r.stderr));
        assert!(v.is_object());
    }
    watch.check(&[]);
}

/// A folder, a path ending in `/`, a socket, a path through a file: refused, naming the
/// path, nothing changed.
fn not_a_file(w: &Writer, i: &Inputs) {
    let here = work();
    let folder = here.path().join("folder");
    fs::create_dir(&folder).unwrap();
    write(&folder, "inside.txt", "kept\n");
    let socket = here.path().join("socket");
    let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
    symlink("socket", here.path().join("to-socket")).unwrap();
    let file = write(here.path(), "file", "a file\n");
    let watch = Watch::new(&[here.path()]);
    let folder_str = folder.display().to_string();
    refused(w, i, &folder, &[&folder_str, "is a folder"]);
    let slash = PathBuf::from(format!("{}/", here.path().join("new").display()));
    refused(
        w,
        i,
        &slash,
        &[&slash.display().to_string(), "names a folder"],
    );
    refused(
        w,
        i,
        &socket,
        &[&socket.display().to_string(), "is a socket"],
    );
    let link = here.path().join("to-socket");
    refused(w, i, &link, &[&link.display().to_string(), "is a socket"]);
    let under = file.join("out");
    refused(
        w,
        i,
        &under,
        &[&under.display().to_string(), "Not a directory"],
    );
    watch.check(&[]);
}

/// A folder the writer cannot write: a new file there, and replacing one, are refused
/// naming the path given; nothing changes.
fn read_only(w: &Writer, i: &Inputs) {
    let here = work();
    let ro = read_only_folder(here.path());
    let Some(who) = unprivileged(&ro) else {
        make_writable(&ro);
        return;
    };
    let watch = Watch::new(&[here.path()]);
    for name in ["new.out", "old.txt"] {
        let dest = ro.join(name);
        let r = run_as(&who, &(w.args)(i, &dest));
        assert_refused(&r, &[&dest.display().to_string(), "Permission denied"]);
    }
    watch.check(&[]);
    make_writable(&ro);
}

#[test]
fn solve_csv_destinations() {
    file_cases(&SOLVE);
}

#[test]
fn view_destinations() {
    file_cases(&VIEW);
}

#[test]
fn plan_destinations() {
    file_cases(&PLAN);
}

#[test]
fn optimize_destinations() {
    file_cases(&OPTIMIZE);
}

#[test]
fn design_destinations() {
    file_cases(&DESIGN);
}

// ---------------------------------------------------------------- folder writers

/// The names of the files in `dir`, sorted.
fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Every destination case of a command that writes a folder of files.
fn folder_cases(w: &Writer) {
    let i = inputs();
    let produced = {
        let dir = work();
        let out = dir.path().join("out");
        ok(w, &i, &out, &[]);
        names(&out)
    };
    assert!(!produced.is_empty(), "{}: no file", w.name);

    link_to_a_folder(w, &i, &produced);
    dangling_folder_link(w, &i, &produced);
    not_a_folder(w, &i);
    file_in_the_folder_is_not_a_file(w, &i, &produced);
    read_only_parent(w, &i);
}

/// A link to an existing folder holding old outputs and a file of the user's: followed, the
/// link stays, the outputs are new, the user's file is kept. A produced file that is itself
/// a link to a file elsewhere is written through.
fn link_to_a_folder(w: &Writer, i: &Inputs, produced: &[String]) {
    let here = work();
    let there = work();
    let real = there.path().join("real");
    fs::create_dir(&real).unwrap();
    for name in produced {
        write(&real, name, "old\n");
    }
    write(&real, "mine.txt", "the user's\n");
    let outside = write(there.path(), "outside.dat", "old\n");
    let first = &produced[0];
    fs::remove_file(real.join(first)).unwrap();
    symlink(&outside, real.join(first)).unwrap();
    symlink(&real, here.path().join("link")).unwrap();
    let watch = Watch::new(&[here.path(), there.path()]);
    ok(w, i, &here.path().join("link"), &[]);
    let changed: Vec<String> = produced
        .iter()
        .skip(1)
        .map(|n| format!("real/{n}"))
        .chain(["outside.dat".to_owned()])
        .collect();
    let changed: Vec<&str> = changed.iter().map(String::as_str).collect();
    watch.check(&changed);
    for name in produced.iter().skip(1) {
        assert_ne!(
            fs::read(real.join(name)).unwrap(),
            b"old\n",
            "{name} not new"
        );
    }
    assert_ne!(fs::read(&outside).unwrap(), b"old\n", "not written through");
    assert!(fs::symlink_metadata(real.join(first))
        .unwrap()
        .file_type()
        .is_symlink());
}

/// A dangling link to a folder: the folder is made at its target; the link stays.
fn dangling_folder_link(w: &Writer, i: &Inputs, produced: &[String]) {
    let here = work();
    symlink("made", here.path().join("link")).unwrap();
    let watch = Watch::new(&[here.path()]);
    ok(w, i, &here.path().join("link"), &[]);
    watch.check(&["made"]);
    assert_eq!(names(&here.path().join("made")), produced);
}

/// `-`, a regular file, a path through a file: refused naming the path, nothing changed.
fn not_a_folder(w: &Writer, i: &Inputs) {
    let here = work();
    let file = write(here.path(), "file", "a file\n");
    let watch = Watch::new(&[here.path()]);
    refused(
        w,
        i,
        Path::new("-"),
        &["-: cannot", "`-` (standard output) takes one file"],
    );
    refused(
        w,
        i,
        &file,
        &[&file.display().to_string(), "it exists and is not a folder"],
    );
    let under = file.join("x");
    refused(
        w,
        i,
        &under,
        &[&under.display().to_string(), "Not a directory"],
    );
    watch.check(&[]);
}

/// In an existing output folder, a folder where the first output file goes: refused before
/// anything is written (no other output file changes).
fn file_in_the_folder_is_not_a_file(w: &Writer, i: &Inputs, produced: &[String]) {
    let here = work();
    let out = here.path().join("out");
    fs::create_dir(&out).unwrap();
    for name in produced {
        write(&out, name, "old\n");
    }
    let first = out.join(&produced[0]);
    fs::remove_file(&first).unwrap();
    fs::create_dir(&first).unwrap();
    let watch = Watch::new(&[here.path()]);
    refused(w, i, &out, &[&first.display().to_string(), "is a folder"]);
    watch.check(&[]);
}

/// A new output folder in a folder the writer cannot write: refused, naming the path given
/// (not the internal temporary folder); nothing changes.
fn read_only_parent(w: &Writer, i: &Inputs) {
    let here = work();
    let ro = read_only_folder(here.path());
    let Some(who) = unprivileged(&ro) else {
        make_writable(&ro);
        return;
    };
    let watch = Watch::new(&[here.path()]);
    let dest = ro.join("x");
    let r = run_as(&who, &(w.args)(i, &dest));
    assert_refused(&r, &[&dest.display().to_string(), "Permission denied"]);
    watch.check(&[]);
    make_writable(&ro);
}

#[test]
fn ftl_csv_destinations() {
    folder_cases(&FTL_CSV);
}

#[test]
fn branches_plot_destinations() {
    folder_cases(&BRANCHES_PLOT);
}

#[test]
fn sweep_out_destinations() {
    folder_cases(&SWEEP_OUT);
}

#[test]
fn design_plot_destinations() {
    folder_cases(&DESIGN_PLOT);
}

/// `reproduce` takes seconds: its link, dangling-link and read-only cases only.
#[test]
fn reproduce_out_destinations() {
    let i = inputs();
    let here = work();
    let there = work();
    let real = there.path().join("real");
    fs::create_dir(&real).unwrap();
    write(&real, "mine.txt", "the user's\n");
    write(&real, "report.md", "old\n");
    symlink(&real, here.path().join("link")).unwrap();
    symlink("made", here.path().join("dangling")).unwrap();
    let watch = Watch::new(&[here.path(), there.path()]);
    ok(&REPRODUCE_OUT, &i, &here.path().join("link"), &[]);
    let produced = names(&real);
    assert!(produced.len() > 10, "{produced:?}");
    assert_ne!(fs::read(real.join("report.md")).unwrap(), b"old\n");
    assert_eq!(fs::read(real.join("mine.txt")).unwrap(), b"the user's\n");
    watch.check(&["real", "made"]);
    ok(&REPRODUCE_OUT, &i, &here.path().join("dangling"), &[]);
    let mut made = names(&here.path().join("made"));
    made.push("mine.txt".into());
    made.sort();
    assert_eq!(made, produced);
    watch.check(&["real", "made"]);
    read_only_parent(&REPRODUCE_OUT, &i);
}

// ---------------------------------------------------------------- signals

/// `cannula solve PAIR --points N --csv OUT` (OUT's rows make about 260 B each).
fn big_solve(i: &Inputs, out: &Path, points: usize) -> Command {
    let mut c = Command::new(bin());
    c.args(["solve".as_ref(), i.pair.as_os_str(), "--points".as_ref()])
        .arg(points.to_string())
        .arg("--csv")
        .arg(out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    c
}

/// Waits until a temporary appears in `dir` or `child` ends; whether one appeared.
fn wait_for_temporary(dir: &Path, child: &mut Child, limit: Duration) -> bool {
    let start = Instant::now();
    while start.elapsed() < limit {
        if fs::read_dir(dir)
            .unwrap()
            .any(|e| is_temporary(&e.unwrap().file_name().to_string_lossy()))
        {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(1));
    }
    false
}

fn signal(child: &Child, sig: rustix::process::Signal) {
    // The child may have ended already: then there is nothing to kill.
    let _ = rustix::process::kill_process(rustix::process::Pid::from_child(child), sig);
}

/// Whether `status` is the handler's exit for signal number `n` (128 + n).
fn handled(status: ExitStatus, n: i32) -> bool {
    status.code() == Some(128 + n)
}

/// Whether `status` ends a run interrupted by signal `n`: the handler's status, or the
/// signal itself when it landed before the handler was installed.
fn interrupted(status: ExitStatus, n: i32) -> bool {
    handled(status, n) || status.signal() == Some(n)
}

/// The CSV of `points` rows is complete: header, every row, the last line ended.
fn complete_csv(bytes: &[u8], points: usize) -> bool {
    let text = std::str::from_utf8(bytes).unwrap();
    text.starts_with("s,x,y,z,") && text.ends_with('\n') && text.lines().count() == points + 1
}

/// SIGTERM and SIGINT while the CSV is being written: exit 143/130, the old file is left as
/// it was, no temporary is left. Wherever the signal lands (before, during, after the
/// write), the file is the old one or the complete new one; at least one try per signal
/// must land during the write (a temporary seen before the signal, the handler's status).
#[test]
fn sigterm_and_sigint_mid_write_leave_the_old_file_and_no_temporary() {
    use rustix::process::Signal;
    let i = inputs();
    let points = 300_000;
    for (sig, n) in [(Signal::TERM, 15), (Signal::INT, 2)] {
        let mut landed = 0;
        for _try in 0..4 {
            let here = work();
            let out = write(here.path(), "OUT.csv", "old\n");
            let watch = Watch::new(&[here.path()]);
            let mut child = big_solve(&i, &out, points).spawn().unwrap();
            let seen = wait_for_temporary(here.path(), &mut child, Duration::from_secs(60));
            signal(&child, sig);
            let status = child.wait().unwrap();
            watch.check(&["OUT.csv"]);
            let now = fs::read(&out).unwrap();
            if handled(status, n) {
                assert_eq!(now, b"old\n", "interrupted, yet the file changed");
                if seen {
                    landed += 1;
                    break;
                }
            } else {
                assert!(status.success(), "signal {n}: {status:?}");
                assert!(complete_csv(&now, points), "partial file");
            }
        }
        assert!(landed > 0, "signal {n} never landed during the write");
    }
}

/// SIGKILL cannot be handled: the old file stays whole (never partial), a stale temporary
/// of the killed PID may be left; the next run writing that file removes it.
#[test]
fn sigkill_leaves_at_most_a_stale_temporary_that_the_next_run_removes() {
    let i = inputs();
    let here = work();
    let out = write(here.path(), "OUT.csv", "old\n");
    let watch = Watch::new(&[here.path()]);
    let mut landed = false;
    for _try in 0..4 {
        let mut child = big_solve(&i, &out, 300_000).spawn().unwrap();
        let pid = child.id();
        let seen = wait_for_temporary(here.path(), &mut child, Duration::from_secs(60));
        let _ = child.kill();
        let status = child.wait().unwrap();
        let now = fs::read(&out).unwrap();
        if status.signal() == Some(9) {
            assert_eq!(now, b"old\n", "killed, yet the file changed");
            for name in names(here.path()) {
                if is_temporary(&name) {
                    assert!(
                        name.starts_with(&format!(".OUT.csv.{pid}-")) && name.ends_with(".tmp"),
                        "{name}"
                    );
                    landed |= seen;
                }
            }
        } else {
            assert!(status.success(), "{status:?}");
            assert!(complete_csv(&now, 300_000), "partial file");
            fs::write(&out, "old\n").unwrap();
        }
        if landed {
            break;
        }
    }
    assert!(landed, "SIGKILL never landed during the write");
    // The stale temporary is there now; the next write of OUT.csv removes it.
    let r = run(&os(&[&"solve", &i.pair, &"--points", &"5", &"--csv", &out]));
    assert!(r.ok, "{}", r.stderr);
    watch.check(&["OUT.csv"]);
    assert!(complete_csv(&fs::read(&out).unwrap(), 5));
}

/// Only the exact temporary patterns of dead PIDs are removed: a live PID's, look-alikes and
/// other outputs' stay.
#[test]
fn stale_temporaries_of_live_processes_and_look_alikes_stay() {
    let i = inputs();
    let here = work();
    let dead = 4_194_304 + 99; // above the kernel's largest PID
    let live = std::process::id();
    let stale_file = write(here.path(), &format!(".OUT.csv.{dead}-3.tmp"), "x");
    let stale_folder = here.path().join(format!(".sweep.tmp-{dead}-0"));
    fs::create_dir(&stale_folder).unwrap();
    write(&stale_folder, "sweep.csv", "x");
    let keep = [
        format!(".OUT.csv.{live}-0.tmp"),
        format!(".OUT.csv.{dead}-0.tmp.bak"),
        format!("OUT.csv.{dead}-0.tmp"),
        format!(".OTHER.csv.{dead}-0.tmp"),
        format!(".sweep.tmp-{live}-0"),
    ];
    for k in &keep {
        write(here.path(), k, "keep");
    }
    let out = here.path().join("OUT.csv");
    assert!(run(&(SOLVE.args)(&i, &out)).ok);
    assert!(run(&(SWEEP_OUT.args)(&i, &here.path().join("sweep"))).ok);
    assert!(!stale_file.exists() && !stale_folder.exists());
    let mut expected: Vec<String> = keep.to_vec();
    expected.extend(["OUT.csv", "bystander.txt", "sweep"].map(String::from));
    expected.sort();
    assert_eq!(names(here.path()), expected);
}

/// A writer blocked on a FIFO that nobody reads is ended by SIGTERM: status 143, the FIFO and
/// everything else as they were.
#[test]
fn a_writer_waiting_for_a_fifo_reader_ends_on_sigterm() {
    let i = inputs();
    let here = work();
    let fifo = here.path().join("pipe");
    mkfifo(&fifo);
    let watch = Watch::new(&[here.path()]);
    let mut child = Command::new(bin())
        .args((SOLVE.args)(&i, &fifo))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "did not wait for a reader"
    );
    signal(&child, rustix::process::Signal::TERM);
    let status = child.wait().unwrap();
    assert!(handled(status, 15), "{status:?}");
    watch.check(&[]);
}

/// `plan` with a long deployment (about a second here): the file writer of the staggered
/// signals.
fn slow_plan(i: &Inputs, out: &Path) -> Vec<OsString> {
    os(&[
        &"plan",
        &i.pair,
        &"--steps",
        &"1000",
        &"--samples",
        &"1000",
        &"-o",
        &out,
    ])
}

/// Runs `args` to its end as a reference: its duration.
fn timed(args: &[OsString]) -> Duration {
    let start = Instant::now();
    let r = run(args);
    assert!(r.ok, "{}", r.stderr);
    start.elapsed()
}

/// Starts `args` (output discarded), sends `sig` after `delay`, returns the status.
fn signalled(args: &[OsString], delay: Duration, sig: rustix::process::Signal) -> ExitStatus {
    let mut child = Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    std::thread::sleep(delay);
    signal(&child, sig);
    child.wait().unwrap()
}

/// Signals at staggered moments, from the start to past the end of a run, into a writer of
/// a file and a writer of a folder set (`reproduce --quick` into an existing folder of old
/// outputs). Every run ends with success or as interrupted; the file is the old one or the
/// complete new one; the folder holds all the old outputs or all new ones, never a mix; no
/// temporary is left and nothing else changes. Some run must have been interrupted by the
/// handler (status 128 + n).
#[test]
fn signals_at_any_moment_leave_old_or_complete_outputs() {
    use rustix::process::Signal;
    let i = inputs();
    let reference = work();
    let plan_out = reference.path().join("plan.toml");
    let plan_time = timed(&slow_plan(&i, &plan_out));
    let reference_plan = fs::read(&plan_out).unwrap();
    let folder = reference.path().join("r");
    let reproduce_time = timed(&(REPRODUCE_OUT.args)(&i, &folder));
    let produced = names(&folder);

    let mut handled_runs = 0;
    for (k, fraction) in [0.05, 0.3, 0.55, 0.8, 0.95, 1.3].into_iter().enumerate() {
        let (sig, n) = if k % 2 == 0 {
            (Signal::TERM, 15)
        } else {
            (Signal::INT, 2)
        };
        // One file.
        let here = work();
        let out = write(here.path(), "plan.toml", "old\n");
        let watch = Watch::new(&[here.path()]);
        let status = signalled(&slow_plan(&i, &out), plan_time.mul_f64(fraction), sig);
        let now = fs::read(&out).unwrap();
        if interrupted(status, n) {
            assert!(now == b"old\n" || now == reference_plan, "partial plan");
        } else {
            assert!(status.success(), "{status:?}");
            assert_eq!(now, reference_plan);
        }
        handled_runs += usize::from(handled(status, n));
        watch.check(&["plan.toml"]);

        // A set of files into an existing folder.
        let here = work();
        let dir = here.path().join("r");
        fs::create_dir(&dir).unwrap();
        for name in &produced {
            write(&dir, name, "old\n");
        }
        write(&dir, "mine.txt", "the user's\n");
        let watch = Watch::new(&[here.path()]);
        let args = (REPRODUCE_OUT.args)(&i, &dir);
        let status = signalled(&args, reproduce_time.mul_f64(fraction), sig);
        assert!(interrupted(status, n) || status.success(), "{status:?}");
        handled_runs += usize::from(handled(status, n));
        let old: Vec<bool> = produced
            .iter()
            .map(|f| fs::read(dir.join(f)).unwrap() == b"old\n")
            .collect();
        assert!(
            old.iter().all(|o| *o) || old.iter().all(|o| !*o),
            "a mix of old and new outputs: {old:?}"
        );
        if status.success() {
            assert!(old.iter().all(|o| !*o));
        }
        watch.check(&["r"]);
        assert_eq!(names(&dir).len(), produced.len() + 1);
        assert_eq!(fs::read(dir.join("mine.txt")).unwrap(), b"the user's\n");
    }
    eprintln!("{handled_runs} of 12 runs ended by the handler");
    assert!(handled_runs > 0, "no signal reached the handler");
}

// ---------------------------------------------------------------- bad input files

/// A small deterministic generator (xorshift64*), for the truncation offsets.
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as usize % n
    }
}

/// Asserts the run failed cleanly naming `file`, or succeeded and wrote `out` whole (a
/// truncation can leave a valid file); returns whether it failed.
fn clean_outcome(r: &Run, file: &Path, out: &Path) -> bool {
    assert!(!r.stderr.contains("panicked"), "panic: {}", r.stderr);
    if r.ok {
        assert!(fs::metadata(out).unwrap().len() > 0);
        return false;
    }
    assert_eq!(r.code, Some(1), "{}", r.stderr);
    assert_eq!(r.stdout, "", "stdout on an error");
    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    assert!(
        r.stderr.contains(&file.display().to_string()),
        "the file is not named: {}",
        r.stderr
    );
    assert!(!out.exists(), "output written on an error");
    true
}

/// Every example cut at random byte offsets (and at 0 and one byte short): a clear error
/// naming the file, status 1, nothing on stdout, no output file, no panic — or, where the
/// cut leaves a valid file, a complete output.
#[test]
fn truncated_examples_fail_cleanly() {
    let here = work();
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut failed, mut total) = (0, 0);
    for name in [
        "paper-pair.toml",
        "helical-pair.toml",
        "loaded-pair.toml",
        "nitinol-three-tube.toml",
        "design-task.toml",
    ] {
        let text = fs::read(example(name)).unwrap();
        let mut cuts: Vec<usize> = (0..10).map(|_| rng.below(text.len())).collect();
        cuts.extend([0, text.len() - 1]);
        for cut in cuts {
            let f = here.path().join(format!("cut-{cut}-{name}"));
            fs::write(&f, &text[..cut]).unwrap();
            let out = here.path().join(format!("out-{cut}-{name}"));
            let args = if name == "design-task.toml" {
                os(&[&"design", &f, &"--top", &"1", &"-o", &out])
            } else {
                os(&[&"solve", &f, &"--points", &"10", &"--csv", &out])
            };
            let r = run(&args);
            total += 1;
            if clean_outcome(&r, &f, &out) {
                failed += 1;
            }
            let _ = fs::remove_file(&out);
        }
    }
    eprintln!("{failed} of {total} truncated files refused");
    assert!(failed * 4 >= total * 3, "only {failed} of {total} refused");
}

/// Huge input files: a valid file with 32 MB of comment is solved; 32 MB of bytes that are
/// not UTF-8, an array of a million numbers, and nesting a hundred thousand deep are
/// refused cleanly, naming the file.
#[test]
fn huge_inputs_fail_cleanly_or_solve() {
    let here = work();
    let base = fs::read_to_string(example("paper-pair.toml")).unwrap();
    let mut commented = base.clone();
    let line = format!("# {}\n", "x".repeat(1000));
    for _ in 0..32_000 {
        commented.push_str(&line);
    }
    let garbage: Vec<u8> = {
        let mut rng = Rng(7);
        (0..32_000_000)
            .map(|_| (rng.below(128) + 128) as u8)
            .collect()
    };
    let numbers = format!(
        "{}\n[configuration]\nextension = [{}]\nrotation = [0.0, 0.0]\n",
        &base[..base.find("[configuration]").unwrap()],
        vec!["0.1"; 1_000_000].join(", ")
    );
    let nested = format!(
        "{}\n[configuration]\nextension = {}0.1{}\nrotation = [0.0, 0.0]\n",
        &base[..base.find("[configuration]").unwrap()],
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    let cases: [(&str, Vec<u8>, bool); 4] = [
        ("commented.toml", commented.into_bytes(), true),
        ("garbage.toml", garbage, false),
        ("numbers.toml", numbers.into_bytes(), false),
        ("nested.toml", nested.into_bytes(), false),
    ];
    for (name, bytes, valid) in cases {
        let f = here.path().join(name);
        fs::write(&f, bytes).unwrap();
        let out = here.path().join(format!("{name}.csv"));
        let r = run(&os(&[&"solve", &f, &"--points", &"10", &"--csv", &out]));
        let refused = clean_outcome(&r, &f, &out);
        assert_eq!(refused, !valid, "{name}: {}", r.stderr);
        fs::remove_file(&f).unwrap();
        let _ = fs::remove_file(&out);
    }
}

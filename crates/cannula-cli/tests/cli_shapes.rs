//! `cannula ftl FILE --shapes OUT [--frames]`: every shape of the deployment, one row per
//! sample, as CSV, JSON or NumPy's .npz (read back here with the zip crate and the .npy format's own header, parsed below), with
//! steps × samples rows whose last row per shape is that step's tip (docs/json-output.md
//! "Every shape").

mod common;

use std::io::Read as _;
use std::path::Path;

use common::*;
use serde_json::Value;

const STEPS: usize = 12;
const SAMPLES: usize = 21;
const KAPPA: f64 = 10.0;
const THETA: f64 = 0.5235987755982988; // 30°
const LENGTH: f64 = 0.1;

/// One circular tube (κ = 10 1/m) at ψ(0) = 30° inserted from 0 to 0.1 m: its shape at
/// extension e is the arc of the sign check in docs/model.md.
fn one_tube() -> String {
    format!(
        "[[tubes]]\nlength = 0.3\ncurvature = {KAPPA:?}\nbending_stiffness = 1.0\n\
         torsional_stiffness = 0.7692307692307692\n\n[deployment]\nsteps = {STEPS}\n\
         samples = {SAMPLES}\n[[deployment.waypoints]]\nt = 0.0\nextension = [0.0]\n\
         rotation = [{THETA:?}]\n[[deployment.waypoints]]\nt = 1.0\nextension = [{LENGTH:?}]\n\
         rotation = [{THETA:?}]\n"
    )
}

/// The arc's position and tangent at arc length s.
fn arc(s: f64) -> ([f64; 3], [f64; 3]) {
    let (sin, cos) = (KAPPA * s).sin_cos();
    let r = (1.0 - cos) / KAPPA;
    (
        [r * THETA.sin(), -r * THETA.cos(), sin / KAPPA],
        [THETA.sin() * sin, -THETA.cos() * sin, cos],
    )
}

/// The table as columns by name.
type Table = Vec<(String, Vec<f64>)>;

fn column<'a>(t: &'a Table, name: &str) -> &'a [f64] {
    &t.iter().find(|(n, _)| n == name).unwrap().1
}

fn from_csv(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let names: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut t: Table = names.into_iter().map(|n| (n, Vec::new())).collect();
    for line in lines {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(fields.len(), t.len(), "{line}");
        for ((_, c), f) in t.iter_mut().zip(fields) {
            c.push(f.parse().unwrap());
        }
    }
    t
}

fn from_json(path: &Path) -> Table {
    let text = std::fs::read_to_string(path).unwrap();
    let v: Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["steps"], STEPS);
    assert_eq!(v["samples"], SAMPLES);
    // The numbers from the text with Rust's exact parser (serde_json's default parser may
    // miss the last bit).
    let raw = |name: &str| -> Vec<f64> {
        let start = text.find(&format!("\"{name}\":[")).unwrap() + name.len() + 4;
        let end = start + text[start..].find(']').unwrap();
        text[start..end]
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect()
    };
    v["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| {
            let n = n.as_str().unwrap();
            assert_eq!(numbers(&v[n]).len(), STEPS * SAMPLES);
            (n.to_owned(), raw(n))
        })
        .collect()
}

/// A `.npy` file's dtype, its 1-D shape and its data, read as numpy's NEP 1 lays them out:
/// `\x93NUMPY`, version 1.0, a little-endian u16 header length, a Python dict literal
/// `{'descr': …, 'fortran_order': False, 'shape': (N,), }` padded so that the data start on a
/// multiple of 64 bytes.
fn npy_parts(bytes: &[u8]) -> (String, String, &[u8]) {
    assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
    let len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    assert_eq!((10 + len) % 64, 0, "data not aligned");
    let header = std::str::from_utf8(&bytes[10..10 + len]).unwrap();
    assert!(header.ends_with('\n'));
    let field = |key: &str, open: char, close: char| {
        let at = header.find(&format!("'{key}': ")).unwrap() + key.len() + 4;
        let rest = &header[at..];
        assert!(rest.starts_with(open), "{header}");
        rest[1..rest[1..].find(close).unwrap() + 1].to_owned()
    };
    assert!(header.contains("'fortran_order': False"), "{header}");
    let shape = field("shape", '(', ')');
    let shape = shape.strip_suffix(',').unwrap_or(&shape).to_owned();
    (field("descr", '\'', '\''), shape, &bytes[10 + len..])
}

fn from_npz(path: &Path) -> Table {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(path).unwrap()).unwrap();
    let names: Vec<String> = zip.file_names().map(String::from).collect();
    let mut t = Table::new();
    for name in names {
        let mut bytes = Vec::new();
        let mut member = zip.by_name(&name).unwrap();
        assert_eq!(member.compression(), zip::CompressionMethod::Stored);
        member.read_to_end(&mut bytes).unwrap();
        let (descr, shape, data) = npy_parts(&bytes);
        assert_eq!(shape, (STEPS * SAMPLES).to_string(), "{name}");
        assert_eq!(data.len(), 8 * STEPS * SAMPLES, "{name}");
        let column = name.strip_suffix(".npy").unwrap().to_owned();
        let word = |c: &[u8]| <[u8; 8]>::try_from(c).unwrap();
        let values: Vec<f64> = if column == "step" {
            assert_eq!(descr, "<i8");
            data.chunks(8)
                .map(|c| i64::from_le_bytes(word(c)) as f64)
                .collect()
        } else {
            assert_eq!(descr, "<f8");
            data.chunks(8)
                .map(|c| f64::from_le_bytes(word(c)))
                .collect()
        };
        t.push((column, values));
    }
    t
}

fn run_shapes(dir: &Path, name: &str, frames: bool) -> (std::path::PathBuf, String) {
    let f = write(dir, "one.toml", &one_tube());
    let out = dir.join(name);
    let mut args = vec![
        "ftl".to_owned(),
        f.to_str().unwrap().into(),
        "--shapes".into(),
        out.to_str().unwrap().into(),
    ];
    if frames {
        args.push("--frames".into());
    }
    let r = cannula(&args);
    assert!(r.ok, "{}", r.stderr);
    (out, r.stdout)
}

/// Rows, steps, arc lengths, the tip at each shape's last row, and the frames.
fn check(t: &Table, frames: bool) {
    let mut names = vec!["step", "t", "s", "x", "y", "z"];
    if frames {
        names.extend([
            "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
        ]);
    }
    assert_eq!(t.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(), names);
    for (_, c) in t {
        assert_eq!(c.len(), STEPS * SAMPLES);
    }
    let (step, time, s) = (column(t, "step"), column(t, "t"), column(t, "s"));
    let (x, y, z) = (column(t, "x"), column(t, "y"), column(t, "z"));
    for k in 0..STEPS {
        let rows = k * SAMPLES..(k + 1) * SAMPLES;
        let tk = (k + 1) as f64 / STEPS as f64;
        let length = LENGTH * tk;
        for i in rows.clone() {
            assert_eq!(step[i], (k + 1) as f64);
            assert_eq!(time[i], tk);
            let m = i - rows.start;
            assert!((s[i] - length * m as f64 / (SAMPLES - 1) as f64).abs() < 1e-15);
            let (p, tangent) = arc(s[i]);
            for (got, want) in [x[i], y[i], z[i]].iter().zip(p) {
                assert!(
                    (got - want).abs() < 1e-9,
                    "step {} s {}: {got} vs {want}",
                    k + 1,
                    s[i]
                );
            }
            if frames {
                let r: Vec<f64> = [
                    "r11", "r12", "r13", "r21", "r22", "r23", "r31", "r32", "r33",
                ]
                .iter()
                .map(|n| column(t, n)[i])
                .collect();
                let r = nalgebra::Matrix3::from_row_slice(&r);
                assert!((r.transpose() * r - nalgebra::Matrix3::identity()).norm() < 1e-9);
                assert!((r.determinant() - 1.0).abs() < 1e-9);
                for (j, want) in tangent.iter().enumerate() {
                    assert!((r[(j, 2)] - want).abs() < 1e-9, "tangent at s = {}", s[i]);
                }
            }
        }
        // The last row is the tip: at the shape's length, the arc's end.
        let last = rows.end - 1;
        assert_eq!(s[last], length);
        let (tip, _) = arc(length);
        assert!((x[last] - tip[0]).abs() < 1e-9 && (z[last] - tip[2]).abs() < 1e-9);
    }
}

#[test]
fn every_format_holds_every_shape_and_the_same_numbers() {
    let dir = tmp();
    for frames in [false, true] {
        let (csv, out) = run_shapes(dir.path(), "shapes.csv", frames);
        assert!(
            out.contains(&format!(
                "wrote {} ({} rows)",
                csv.display(),
                STEPS * SAMPLES
            )),
            "{out}"
        );
        let (json, _) = run_shapes(dir.path(), "shapes.json", frames);
        let (npz, _) = run_shapes(dir.path(), "shapes.NPZ", frames);
        let (c, j, n) = (from_csv(&csv), from_json(&json), from_npz(&npz));
        check(&c, frames);
        // The three formats hold the same numbers, bit for bit.
        assert_eq!(c, j);
        assert_eq!(c, n);
    }
}

#[test]
fn the_last_row_of_the_last_shape_is_the_tip_of_solve() {
    let dir = tmp();
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/paper-pair.toml"),
    )
    .unwrap();
    let f = write(
        dir.path(),
        "pair.toml",
        &text.replace("steps = 200", "steps = 20"),
    );
    let out = dir.path().join("pair.csv");
    let r = cannula([
        "ftl",
        f.to_str().unwrap(),
        "--shapes",
        out.to_str().unwrap(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let t = from_csv(&out);
    assert_eq!(column(&t, "x").len(), 20 * 1000);
    let tip = numbers(&solve_json(&f, &[])["tip_position"]);
    let last = 20 * 1000 - 1;
    for (axis, want) in ["x", "y", "z"].iter().zip(tip) {
        // A warm-started step against a cold solve: the solver's accuracy.
        assert!((column(&t, axis)[last] - want).abs() < 1e-10, "{axis}");
    }
}

#[test]
fn shapes_to_standard_output_and_refusals() {
    let dir = tmp();
    let f = write(dir.path(), "one.toml", &one_tube());
    let r = cannula(["ftl", f.to_str().unwrap(), "--shapes", "-", "--json"]);
    assert!(r.ok, "{}", r.stderr);
    assert!(
        r.stdout.starts_with("step,t,s,x,y,z\n1,"),
        "{}",
        &r.stdout[..40]
    );
    assert_eq!(r.stdout.lines().count(), 1 + STEPS * SAMPLES);
    // The JSON report went to standard error.
    let v: Value = serde_json::from_str(&r.stderr).unwrap();
    assert!(v["ftl_error"].is_number());

    let bad = dir.path().join("shapes.txt");
    let r = cannula([
        "ftl",
        f.to_str().unwrap(),
        "--shapes",
        bad.to_str().unwrap(),
    ]);
    assert!(!r.ok);
    assert_eq!(r.stdout, "");
    assert!(
        r.stderr
            .starts_with("error: --shapes: cannot tell the format of `"),
        "{}",
        r.stderr
    );
    assert!(!bad.exists());
    let r = cannula(["ftl", f.to_str().unwrap(), "--frames"]);
    assert!(!r.ok);
    assert!(r.stderr.contains("--shapes"), "{}", r.stderr);
    // A failing analysis writes nothing.
    let broken = write(
        dir.path(),
        "broken.toml",
        &one_tube().replace("samples = 21", "samples = 0"),
    );
    let out = dir.path().join("never.npz");
    let r = cannula([
        "ftl",
        broken.to_str().unwrap(),
        "--shapes",
        out.to_str().unwrap(),
    ]);
    assert!(!r.ok);
    assert!(!out.exists());
}

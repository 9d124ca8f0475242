//! `cannula reproduce --quick`: every output file is valid (SVG parses, PNG decodes and is not
//! blank, CSVs have their headers and column counts, the report has the key numbers), and a
//! rerun into the same folder replaces the command's files without leaving stale or temporary
//! ones.

mod common;

use std::ffi::OsStr;
use std::path::Path;

use common::*;

const FILES: [&str; 20] = [
    "report.md",
    "fig3.svg",
    "fig3.png",
    "fig3.csv",
    "fig4.svg",
    "fig4.png",
    "fig4.csv",
    "fig5.svg",
    "fig5.png",
    "fig5.csv",
    "scurve-below.svg",
    "scurve-below.png",
    "scurve-above.svg",
    "scurve-above.png",
    "pair.toml",
    "pair.html",
    "fig3-circular-aligned.html",
    "fig3-circular-opposed.html",
    "fig3-helical-aligned.html",
    "fig3-helical-opposed.html",
];

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn reproduce(out: &Path) -> Run {
    let r = cannula([
        OsStr::new("reproduce"),
        OsStr::new("--quick"),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    assert!(r.ok, "reproduce failed: {}", r.stderr);
    // Not a terminal: no progress bar.
    assert!(r.stderr.is_empty(), "stderr: {}", r.stderr);
    r
}

/// Rows of a CSV with `header`, each with the header's number of fields.
fn csv(path: &Path, header: &str) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some(header), "{}", path.display());
    let n = header.split(',').count();
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_owned).collect())
        .collect();
    assert!(!rows.is_empty(), "{}: no rows", path.display());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r.len(), n, "{} row {}: {r:?}", path.display(), i + 2);
    }
    rows
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s:?}"))
}

fn check_png(path: &Path) {
    let img = image::load_from_memory(&std::fs::read(path).unwrap())
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8();
    let (w, h) = img.dimensions();
    assert!(w >= 400 && h >= 300, "{}: {w}×{h}", path.display());
    let drawn = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    let frac = drawn as f64 / (w * h) as f64;
    assert!(
        frac > 0.01,
        "{}: only {frac} of the pixels drawn",
        path.display()
    );
    // Text is rasterised: the caption band at the top has dark pixels.
    let dark = (0..w)
        .flat_map(|x| (0..40).map(move |y| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 100))
        .count();
    assert!(
        dark > 100,
        "{}: no caption text ({dark} dark pixels)",
        path.display()
    );
}

fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let doc =
        roxmltree::Document::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    let texts = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "text")
        .count();
    let lines = doc
        .descendants()
        .filter(|n| n.tag_name().name() == "polyline" || n.tag_name().name() == "path")
        .count();
    assert!(
        texts > 10 && lines > 3,
        "{}: {texts} texts, {lines} lines",
        path.display()
    );
}

#[test]
fn quick_reproduce_writes_valid_files_and_reuses_its_folder() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("out");
    let r = reproduce(&out);
    assert_eq!(names(&out), {
        let mut f: Vec<String> = FILES.iter().map(|s| s.to_string()).collect();
        f.sort();
        f
    });
    for name in ["fig3", "fig4", "fig5", "scurve-below", "scurve-above"] {
        check_svg(&out.join(format!("{name}.svg")));
        check_png(&out.join(format!("{name}.png")));
    }

    let fig4 = csv(
        &out.join("fig4.csv"),
        "curvature,angle_deg,ftl_error,lambda",
    );
    assert_eq!(fig4.len(), 3 * 4);
    let e = |k: f64, a: f64| {
        fig4.iter()
            .find(|r| num(&r[0]) == k && num(&r[1]) == a)
            .map(|r| num(&r[2]))
            .unwrap_or_else(|| panic!("no row {k}, {a}"))
    };
    for k in [4.0, 8.0, 12.0] {
        assert!(e(k, 0.0) <= 1e-9 && e(k, 180.0) <= 1e-9);
    }
    assert!(e(4.0, 160.0) < e(8.0, 160.0) && e(8.0, 160.0) < e(12.0, 160.0));
    let lambda12 = fig4
        .iter()
        .find(|r| num(&r[0]) == 12.0)
        .map(|r| num(&r[3]))
        .unwrap();
    assert!((lambda12 - 1.872).abs() < 5e-4);

    let fig5 = csv(
        &out.join("fig5.csv"),
        "curvature,insertion_length,ftl_error",
    );
    assert_eq!(fig5.len(), 3 * 5);
    let fig3 = csv(&out.join("fig3.csv"), "case,s,x,y,z,overlapped,ftl_error");
    let cases: std::collections::BTreeSet<&str> = fig3.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(cases.len(), 4, "{cases:?}");
    assert!(fig3.iter().all(|r| num(&r[6]) <= 1e-9));

    // The report states the computed numbers.
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let e160 = format!("{:.4}", e(12.0, 160.0) * 1e3);
    assert!(
        md.contains(&e160),
        "report lacks E(160°, κ = 12) = {e160} mm"
    );
    assert!(md.contains("λ = 1.8720"), "report lacks λ");
    assert!(md.contains("| Δ (°) |") && md.contains("| ℓ (cm) |"));
    // One unit per column: every E of the Fig. 4 and Fig. 5 tables is a bare number in the
    // mm its column names (an exponent where 4 decimals would read 0), and it is the CSV's E.
    let fig5_e = |k: f64, l: f64| {
        fig5.iter()
            .find(|r| num(&r[0]) == k && (num(&r[1]) - l).abs() < 1e-12)
            .map(|r| num(&r[2]))
            .unwrap_or_else(|| panic!("no row {k}, {l}"))
    };
    for (section, x_scale) in [("## Fig. 4:", 1.0), ("## Fig. 5:", 0.01)] {
        let table = &md[md.find(section).expect(section)..];
        let rows: Vec<&str> = table
            .lines()
            .skip_while(|l| !l.starts_with('|'))
            .take_while(|l| l.starts_with('|'))
            .collect();
        let cells = |l: &str| -> Vec<String> {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_owned())
                .collect()
        };
        let head = cells(rows[0]);
        assert_eq!(head.len(), 4, "{head:?}");
        let kappa: Vec<f64> = head[1..]
            .iter()
            .map(|h| {
                let k = h.strip_prefix("E (mm), κ = ").expect("E in mm");
                num(k.strip_suffix(" 1/m").expect("κ in 1/m"))
            })
            .collect();
        assert!(rows.len() > 3, "{section}: {rows:?}");
        for row in &rows[2..] {
            let c = cells(row);
            let x = num(&c[0]) * x_scale;
            for (k, cell) in kappa.iter().zip(&c[1..]) {
                let shown = num(cell);
                let want = if section.contains('4') {
                    e(*k, x)
                } else {
                    fig5_e(*k, x)
                } * 1e3;
                let tol = if cell.contains('e') {
                    assert!(
                        want.abs() < 5e-5,
                        "{section} {cell}: an exponent for {want} mm"
                    );
                    0.05 * want.abs()
                } else {
                    assert_eq!(cell.split('.').nth(1).map(str::len), Some(4), "{cell}");
                    5e-5
                };
                assert!(
                    (shown - want).abs() <= tol,
                    "{section} κ = {k}, {x}: {cell} for {want} mm"
                );
            }
        }
    }
    assert!(
        md.contains("partly contradicted"),
        "the κ = 4 peak is not flagged"
    );
    assert!(
        r.stdout.contains(&e160) && r.stdout.contains("1.8720"),
        "{}",
        r.stdout
    );

    // The ready-made pair file loads: κ = 12, Δ = 160°, 10 cm.
    let pair = cannula::io::load(&out.join("pair.toml")).unwrap();
    let form = pair.robot.tubes()[0].precurvature.constant_form().unwrap();
    assert_eq!(form.curvature, 12.0);
    let d = pair.deployment.unwrap();
    let last = &d.waypoints.last().unwrap().configuration;
    assert_eq!(last.extension, vec![0.1, 0.1]);
    assert_eq!(last.rotation.values()[1], 160f64.to_radians());

    // Rerun into the same folder: a stale, garbage fig4.csv is replaced, another file is kept,
    // and no temporary folder is left beside it.
    std::fs::write(out.join("fig4.csv"), "garbage\n1,2\n").unwrap();
    std::fs::remove_file(out.join("fig5.png")).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    reproduce(&out);
    csv(
        &out.join("fig4.csv"),
        "curvature,angle_deg,ftl_error,lambda",
    );
    check_png(&out.join("fig5.png"));
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    assert_eq!(names(&out).len(), FILES.len() + 1);
    assert_eq!(names(root.path()), ["out"], "temporary folders left behind");
}

#[test]
fn an_output_path_that_is_a_file_is_an_error() {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("taken");
    std::fs::write(&out, "x").unwrap();
    let r = cannula([
        OsStr::new("reproduce"),
        OsStr::new("--quick"),
        OsStr::new("--quiet"),
        OsStr::new("--out"),
        out.as_os_str(),
    ]);
    assert!(!r.ok);
    assert!(r.stdout.is_empty());
    assert!(r.stderr.contains("not a folder"), "{}", r.stderr);
    assert_eq!(names(root.path()), ["taken"]);
}

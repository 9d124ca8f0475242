//! `cannula view`: the page is self-contained, its numbers are those of `cannula ftl --json`
//! and `cannula solve --json`, it has one animation frame per deployment step, bad input gets
//! the other commands' messages, the output is written atomically, `cannula reproduce` writes
//! and links its pages, and headless Chromium (Debian's `chromium`; `ci-view.sh` installs it)
//! draws the page without an error and the screenshot shows the robot. Without the browser
//! that test fails, unless `CANNULA_SKIP_BROWSER_TESTS=1` (see docs/view.md).

mod common;

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use serde_json::Value;

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// Runs `cannula view FILE -o OUT [extra]`, which must succeed; returns the page.
fn view(file: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args: Vec<std::ffi::OsString> =
        vec!["view".into(), file.into(), "-o".into(), out.into()];
    args.extend(extra.iter().map(|s| s.into()));
    let r = cannula(&args);
    assert!(r.ok, "cannula view failed: {}", r.stderr);
    assert!(r.stderr.is_empty(), "stderr: {}", r.stderr);
    assert!(
        r.stdout.contains(&out.display().to_string()),
        "{}",
        r.stdout
    );
    std::fs::read_to_string(out).unwrap()
}

/// The text of `<script type="application/json" id="ID">`.
fn script<'a>(html: &'a str, id: &str) -> &'a str {
    let open = format!("<script type=\"application/json\" id=\"{id}\">");
    let start = html.find(&open).unwrap_or_else(|| panic!("no {id}")) + open.len();
    let len = html[start..].find("</script>").expect("closed");
    &html[start..start + len]
}

fn data(html: &str) -> Value {
    serde_json::from_str(script(html, "cannula-data")).expect("data JSON")
}

fn figure(html: &str) -> Value {
    serde_json::from_str(script(html, "cannula-figure")).expect("figure JSON")
}

/// The page's heading (above the figures, HTML that wraps to the window): the text of its
/// `<h1 id="cannula-title">`, and the 3-D figure has no title of its own.
fn heading(html: &str) -> &str {
    let open = "<h1 id=\"cannula-title\">";
    let start = html.find(open).expect("a heading") + open.len();
    let len = html[start..].find("</h1>").expect("closed");
    assert!(
        figure(html)["layout"].get("title").is_none(),
        "the figure has a title of its own"
    );
    &html[start..start + len]
}

/// The page's 2-D panels (a deployment's joints): each `{id, data, layout, config}`.
fn panels(html: &str) -> Vec<Value> {
    let v: Value =
        serde_json::from_str(script(html, "cannula-panel-figures")).expect("panels JSON");
    v.as_array().expect("a list of panels").clone()
}

/// The page's animation: `t`, `traces` (the animated traces' indexes) and `frames`.
fn player(html: &str) -> Value {
    serde_json::from_str(script(html, "cannula-frames")).expect("frames JSON")
}

fn run_json(args: &[&str]) -> Value {
    let r = cannula(args);
    assert!(r.ok, "{args:?}: {}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

fn points(v: &Value) -> Vec<[f64; 3]> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let n = numbers(p);
            [n[0], n[1], n[2]]
        })
        .collect()
}

/// The tags of the page outside the bodies of its `<script>` and `<style>` elements.
fn tags(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = html;
    while let Some(i) = rest.find('<') {
        let end = rest[i..].find('>').expect("tag closed") + i;
        let tag = rest[i..=end].to_owned();
        rest = &rest[end + 1..];
        for raw in ["script", "style"] {
            if tag.starts_with(&format!("<{raw}")) {
                let close = format!("</{raw}>");
                let j = rest.find(&close).expect("element closed");
                rest = &rest[j + close.len()..];
            }
        }
        out.push(tag);
    }
    out
}

/// No element loads anything: no `src`, no stylesheet link, no `url(` or `@import` in a style.
fn assert_self_contained(html: &str) {
    let tags = tags(html);
    assert!(tags.iter().any(|t| t.starts_with("<script")), "no script");
    for t in &tags {
        let lower = t.to_lowercase();
        assert!(!lower.contains("src="), "loads something: {t}");
        assert!(!lower.starts_with("<link"), "links something: {t}");
        assert!(
            !lower.starts_with("<iframe") && !lower.starts_with("<img"),
            "{t}"
        );
    }
    let style_start = html.find("<style>").expect("a style") + 7;
    let style = &html[style_start..style_start + html[style_start..].find("</style>").unwrap()];
    assert!(
        !style.contains("url(") && !style.contains("@import"),
        "{style}"
    );
    // plotly.js itself is in the page.
    assert!(html.contains("plotly.js (gl3d"), "plotly.js not embedded");
}

/// A deployment of the paper's pair (κ = 12, 160°) small enough to be drawn undecimated.
fn small_pair(dir: &Path) -> PathBuf {
    let text = format!(
        "{PAIR}\n[deployment]\nsteps = 24\nsamples = 50\n\
         [[deployment.waypoints]]\nt = 0.0\nextension = [0.0, 0.0]\nrotation = [0.0, 2.792526803190927]\n\
         [[deployment.waypoints]]\nt = 1.0\nextension = [0.10, 0.10]\nrotation = [0.0, 2.792526803190927]\n"
    );
    write(dir, "pair.toml", &text)
}

/// E, the worst pair, the verdict, λ and the profile of the page equal `cannula ftl --json`.
fn assert_ftl_numbers(page: &Value, file: &Path) {
    let ftl = run_json(&["ftl", file.to_str().unwrap(), "--json"]);
    let kinds = ["deployment", "design", "optimize", "loaded deployment"];
    assert!(
        kinds.contains(&page["kind"].as_str().unwrap()),
        "{}",
        page["kind"]
    );
    assert_eq!(page["ftl_error"], ftl["ftl_error"]);
    for key in ["t1", "t2", "s", "step1", "step2"] {
        assert_eq!(page["worst"][key], ftl["worst"][key], "worst.{key}");
    }
    assert_eq!(page["exact"]["possible"], ftl["exact"]["possible"]);
    assert_eq!(page["exact"]["reason"], ftl["exact"]["reason"]);
    assert_eq!(page["bifurcation_parameter"], ftl["bifurcation_parameter"]);
    assert_eq!(page["profile"]["t"], ftl["profile"]["t"]);
    assert_eq!(page["profile"]["d"], ftl["profile"]["d"]);
    assert_eq!(page["steps"], ftl["steps"]);
}

/// One animation frame per step, the slider and the play button, frames updating the current
/// shape (`drawn` points), its tip and the joint panels' markers.
fn assert_frames(html: &str, steps: usize, drawn: usize) {
    let p = player(html);
    assert_eq!(numbers(&p["t"]).len(), steps, "one time per step");
    let frames = p["frames"].as_array().expect("frames");
    assert_eq!(frames.len(), steps, "one frame per step");
    assert!(html.contains("id=\"cannula-slider\""), "no slider");
    assert!(html.contains("\u{25b6} play"), "no play button");
    let traces = numbers(&p["traces"]);
    let fig = figure(html);
    let n = fig["data"].as_array().unwrap().len();
    assert!(traces.iter().all(|&i| (i as usize) < n), "{traces:?}");
    assert_eq!(fig["data"][traces[0] as usize]["name"], "current shape");
    for f in frames {
        assert_eq!(f.as_array().unwrap().len(), traces.len());
        assert_eq!(f[0]["x"].as_array().unwrap().len(), drawn);
        assert_eq!(f[1]["x"].as_array().unwrap().len(), 1, "the tip");
    }
    // The joint panels' markers: one update per step and animated panel trace, each trace a
    // panel's "current step" markers.
    let panel_traces = p["panel_traces"].as_array().expect("panel traces");
    let panel_frames = p["panel_frames"].as_array().expect("panel frames");
    assert_eq!(panel_frames.len(), steps, "one panel frame per step");
    let figures = panels(html);
    assert_eq!(panel_traces.len(), figures.len(), "a marker per panel");
    for pt in panel_traces {
        let at = numbers(pt);
        let trace = &figures[at[0] as usize]["data"][at[1] as usize];
        assert_eq!(trace["name"], "current step", "{pt}");
    }
    for f in panel_frames {
        assert_eq!(f.as_array().unwrap().len(), panel_traces.len());
    }
    // No plotly.js animation frames: the page's player redraws the animated traces.
    assert!(fig
        .get("frames")
        .map_or(true, |f| f.as_array().map_or(true, Vec::is_empty)));
}

/// A frame's coordinate (mm, rounded to 1 µm) against the number (m).
fn mm_close(drawn: &Value, metres: f64) {
    let d = drawn.as_f64().unwrap();
    assert!(
        (d - metres * 1e3).abs() <= 5.0001e-4,
        "{d} mm drawn for {metres} m"
    );
}

#[test]
fn a_deployment_page_states_the_numbers_of_ftl_and_solve() {
    let dir = tmp();
    let file = small_pair(dir.path());
    let out = dir.path().join("pair.html");
    let html = view(&file, &out, &[]);
    assert_self_contained(&html);
    let page = data(&html);
    assert_ftl_numbers(&page, &file);
    // 50 samples: drawn at every sample, so the last frame is the t2 = 1 shape of the worst
    // pair that `cannula ftl --csv` writes, to the last bit.
    assert_eq!(page["drawn_points"], 50);
    assert_eq!(page["worst"]["t2"], 1.0);
    let csv_dir = dir.path().join("csv");
    let r = cannula([
        "ftl",
        file.to_str().unwrap(),
        "--csv",
        csv_dir.to_str().unwrap(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let csv = std::fs::read_to_string(csv_dir.join("worst_shapes.csv")).unwrap();
    // Both files print the shortest text that reads back exactly; serde_json reads that text
    // to within an ulp (without its `float_roundtrip` feature), so the CSV's text goes
    // through the same reader as the page's.
    let shape2: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|x| serde_json::from_str::<f64>(x).unwrap())
                .collect()
        })
        .filter(|row: &Vec<f64>| row[0] == 2.0)
        .collect();
    let last = &page["last_frame"];
    let s = numbers(&last["s"]);
    let pos = points(&last["position"]);
    assert_eq!(s.len(), shape2.len());
    for ((si, p), row) in s.iter().zip(&pos).zip(&shape2) {
        assert_eq!([*si, p[0], p[1], p[2]], [row[2], row[3], row[4], row[5]]);
    }
    // And `cannula solve` of the final waypoint (its [configuration]; a cold solve, not
    // warm-started along the deployment) agrees to the solver's accuracy.
    let solved = solve_json(&file, &["--points", "50"]);
    assert_eq!(numbers(&solved["backbone"]["s"]), s);
    for (a, b) in points(&solved["backbone"]["position"]).iter().zip(&pos) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() <= 1e-9, "{a:?} vs {b:?}");
        }
    }
    assert_frames(&html, 24, 50);
    // The last frame draws those positions (mm, rounded to 1 µm), coloured by the deviation.
    let drawn = &player(&html)["frames"][23][0];
    for (m, p) in pos.iter().enumerate() {
        for (i, axis) in ["x", "y", "z"].iter().enumerate() {
            mm_close(&drawn[axis][m], p[i]);
        }
        let d = numbers(&last["deviation"])[m] * 1e3;
        let c = drawn["c"][m].as_f64().unwrap();
        assert!(
            (c - d).abs() <= 1e-3 * d.abs() + 1e-300,
            "colour {c} for d = {d} mm"
        );
    }
    mm_close(&drawn["L"], *s.last().unwrap());
    // The deviation is largest somewhere, and the colour scale covers it.
    let fig = figure(&html);
    let current = &fig["data"][numbers(&player(&html)["traces"])[0] as usize];
    let top = current["line"]["cmax"].as_f64().unwrap();
    let dmax = numbers(&last["deviation"]).into_iter().fold(0.0, f64::max);
    assert!(dmax > 1e-3 && top >= dmax * 1e3 * 0.999, "{top} {dmax}");
    // The title states E and the verdict.
    let title = heading(&html);
    assert!(
        title.contains("E = 2.") && title.contains("exact follow-the-leader"),
        "{title}"
    );
    assert!(title.contains(": no"), "{title}");
}

#[test]
fn example_pages_match_ftl_and_solve() {
    let dir = tmp();
    for (name, steps) in [
        ("paper-pair.toml", 200),
        ("helical-pair.toml", 0),
        ("nitinol-three-tube.toml", 0),
    ] {
        let file = example(name);
        let out = dir.path().join(format!("{name}.html"));
        let html = view(&file, &out, &[]);
        assert_self_contained(&html);
        let page = data(&html);
        assert_ftl_numbers(&page, &file);
        let steps = if steps == 0 {
            page["steps"].as_u64().unwrap() as usize
        } else {
            steps
        };
        // Decimated for drawing: at most 101 points per frame (200 × 1000 → 200 × 101).
        let drawn = page["drawn_points"].as_u64().unwrap() as usize;
        assert!((2..=101).contains(&drawn), "{drawn}");
        assert_frames(&html, steps, drawn);
        // Each example's [configuration] is its last waypoint: the last frame is its shape.
        let solved = solve_json(&file, &["--points", &drawn.to_string()]);
        let pos = points(&page["last_frame"]["position"]);
        for (a, b) in points(&solved["backbone"]["position"]).iter().zip(&pos) {
            for i in 0..3 {
                assert!((a[i] - b[i]).abs() <= 1e-9, "{name}: {a:?} vs {b:?}");
            }
        }

        // --configuration: the solved shape, exactly `cannula solve --json`'s.
        let out = dir.path().join(format!("{name}.shape.html"));
        let html = view(&file, &out, &["--configuration"]);
        assert_self_contained(&html);
        let page = data(&html);
        assert_eq!(page["kind"], "configuration");
        let n = numbers(&page["backbone"]["s"]).len();
        let solved = solve_json(&file, &["--points", &n.to_string()]);
        assert_eq!(page["backbone"]["s"], solved["backbone"]["s"], "{name}");
        assert_eq!(page["backbone"]["position"], solved["backbone"]["position"]);
        assert_eq!(page["tip_position"], solved["tip_position"]);
        assert!(figure(&html).get("frames").map_or(true, Value::is_null));
        assert!(
            !html.contains("id=\"cannula-frames\""),
            "a configuration is not animated"
        );
    }
}

#[test]
fn a_configuration_page_draws_each_tube_and_its_ends() {
    let dir = tmp();
    // Three nitinol tubes with diameters, telescoping: 15, 10 and 5 cm.
    let text = std::fs::read_to_string(example("nitinol-three-tube.toml")).unwrap();
    let cut = text.find("\n[deployment]").unwrap();
    let file = write(dir.path(), "three.toml", &text[..cut]);
    let out = dir.path().join("three.html");
    let html = view(&file, &out, &[]);
    assert_self_contained(&html);
    let page = data(&html);
    assert_eq!(page["kind"], "configuration");
    let parts: Vec<(u64, f64, f64)> = page["parts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["tube"].as_u64().unwrap(),
                p["from"].as_f64().unwrap(),
                p["to"].as_f64().unwrap(),
            )
        })
        .collect();
    assert_eq!(
        parts,
        vec![(3, 0.0, 0.05), (2, 0.05, 0.10), (1, 0.10, 0.15)]
    );
    let solved = solve_json(&file, &["--points", "201"]);
    assert_eq!(page["backbone"]["position"], solved["backbone"]["position"]);
    // Tube ends: tube 1's end is the tip.
    assert_eq!(page["tubes"][0]["end"], solved["tip_position"]);
    let fig = figure(&html);
    let traces = fig["data"].as_array().unwrap();
    // One centreline and one surface of the real outer diameter per part, and the ends.
    let meshes: Vec<&Value> = traces.iter().filter(|t| t["type"] == "mesh3d").collect();
    assert_eq!(meshes.len(), 3);
    let lines = traces
        .iter()
        .filter(|t| t["type"] == "scatter3d" && t["mode"] == "lines")
        .count();
    assert_eq!(lines, 3);
    let colours: std::collections::BTreeSet<String> =
        meshes.iter().map(|m| m["color"].to_string()).collect();
    assert_eq!(colours.len(), 3, "each tube its own colour");
    // The outer tube's surface is 1 mm from its centreline: 2.000 mm outer diameter.
    let outer = meshes[0];
    let (x, y, z) = (
        numbers(&outer["x"]),
        numbers(&outer["y"]),
        numbers(&outer["z"]),
    );
    // Its first ring is around the base, p(0) = 0.
    for a in 0..16 {
        let r = (x[a].powi(2) + y[a].powi(2) + z[a].powi(2)).sqrt();
        assert!((r - 1.0).abs() < 1e-3, "radius {r} mm at the base");
    }
    let ends = traces.last().unwrap();
    assert_eq!(numbers(&ends["x"]).len(), 4, "base and three tube ends");
    // Equal scales: the aspect ratio is proportional to the axis ranges.
    let scene = &fig["layout"]["scene"];
    let scale: Vec<f64> = ["x", "y", "z"]
        .iter()
        .map(|a| {
            let r = numbers(&scene[format!("{a}axis")]["range"]);
            scene["aspectratio"][a].as_f64().unwrap() / (r[1] - r[0])
        })
        .collect();
    for s in &scale {
        assert!(
            (s / scale[0] - 1.0).abs() < 1e-9,
            "unequal scales {scale:?}"
        );
    }
    assert!(scene["xaxis"]["title"]["text"]
        .as_str()
        .unwrap()
        .contains("(mm)"));
    assert!(fig["layout"]["legend"].is_object());
}

/// Runs `cannula view ARGS`, which must fail cleanly: status 1, nothing on stdout, one line
/// `error: ...` on stderr; returns that line.
fn view_fails(args: &[&str]) -> String {
    let mut all = vec!["view"];
    all.extend(args);
    let r = cannula(&all);
    assert_eq!(r.code, Some(1), "{all:?}: {}", r.stderr);
    assert_eq!(r.stdout, "");
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    r.stderr
}

fn stderr_of(args: &[&str]) -> String {
    let r = cannula(args);
    assert!(!r.ok);
    r.stderr
}

#[test]
fn bad_input_gets_the_messages_of_the_other_commands() {
    let dir = tmp();
    let out = dir.path().join("out.html");
    let o = out.to_str().unwrap();
    // Broken files: the message of `cannula ftl` (deployments) or `cannula solve`.
    let cases = [
        ("typo.toml", PAIR.replace("curvature", "curvatur"), "solve"),
        (
            "badstep.toml",
            format!("{TUBES}\n[deployment]\nsteps = 0\nsamples = 50\n[[deployment.waypoints]]\nt = 0.0\nextension = [0.0, 0.0]\nrotation = [0.0, 0.0]\n[[deployment.waypoints]]\nt = 1.0\nextension = [0.1, 0.1]\nrotation = [0.0, 0.0]\n"),
            "ftl",
        ),
        (
            "neg.toml",
            PAIR.replace("extension = [0.10, 0.10]", "extension = [0.10, 0.50]"),
            "solve",
        ),
        ("garbage.toml", "[[tubes]\nname = ".to_owned(), "solve"),
    ];
    for (name, text, other) in &cases {
        let f = write(dir.path(), name, text);
        let f = f.to_str().unwrap();
        let ours = view_fails(&[f, "-o", o]);
        assert_eq!(ours, stderr_of(&[other, f]), "{name}");
        assert!(ours.contains(f), "names the file: {ours}");
        assert!(!out.exists());
    }
    let missing = dir.path().join("missing.toml");
    let m = missing.to_str().unwrap();
    assert_eq!(view_fails(&[m, "-o", o]), stderr_of(&["solve", m]));
    // Neither a deployment nor a configuration.
    let f = write(dir.path(), "tubes.toml", TUBES);
    let msg = view_fails(&[f.to_str().unwrap(), "-o", o]);
    assert!(
        msg.contains("tubes.toml: deployment: missing table `[deployment]`"),
        "{msg}"
    );
    assert!(msg.contains("[configuration]"), "{msg}");
    let msg = view_fails(&[f.to_str().unwrap(), "-o", o, "--configuration"]);
    assert!(
        msg.contains("configuration: missing table `[configuration]`"),
        "{msg}"
    );
    // A broken design task: the message of `cannula design`.
    let task = std::fs::read_to_string(example("design-task.toml"))
        .unwrap()
        .replacen("youngs_modulus = 50e9", "youngs_modulus = -50e9", 1);
    let t = write(dir.path(), "task.toml", &task);
    let t = t.to_str().unwrap();
    let ours = view_fails(&[t, "-o", o]);
    assert_eq!(ours, stderr_of(&["design", t]));
    assert!(ours.contains("youngs_modulus"), "{ours}");
    assert!(!out.exists());
    // A bad solver flag: the message of the other commands.
    let p = write(dir.path(), "pair.toml", PAIR);
    let p = p.to_str().unwrap();
    assert_eq!(
        view_fails(&[p, "-o", o, "--tolerance", "-1"]),
        stderr_of(&["solve", p, "--tolerance", "-1"])
    );
    assert!(!out.exists());
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn the_page_is_written_atomically() {
    let dir = tmp();
    let good = write(dir.path(), "pair.toml", PAIR);
    let bad = write(
        dir.path(),
        "bad.toml",
        &PAIR.replace("curvature", "curvatur"),
    );
    let out = dir.path().join("page.html");
    std::fs::write(&out, "old page").unwrap();
    // A failed run leaves the old page and no temporary file.
    view_fails(&[bad.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "old page");
    assert_eq!(names(dir.path()), ["bad.toml", "page.html", "pair.toml"]);
    // A good one replaces it whole, and leaves no temporary file either.
    let html = view(&good, &out, &[]);
    assert!(html.starts_with("<!doctype html>") && html.ends_with("</html>\n"));
    assert_eq!(names(dir.path()), ["bad.toml", "page.html", "pair.toml"]);
    // An output that is a folder, or in a missing folder: an error naming it.
    let sub = dir.path().join("sub");
    std::fs::create_dir(&sub).unwrap();
    let msg = view_fails(&[good.to_str().unwrap(), "-o", sub.to_str().unwrap()]);
    assert!(msg.contains("sub: cannot write the file"), "{msg}");
    assert_eq!(names(&sub), Vec::<String>::new());
    let msg = view_fails(&[
        good.to_str().unwrap(),
        "-o",
        dir.path().join("nope/page.html").to_str().unwrap(),
    ]);
    assert!(msg.contains("cannot write the file"), "{msg}");
    assert_eq!(
        names(dir.path()),
        ["bad.toml", "page.html", "pair.toml", "sub"]
    );
}

#[test]
fn the_default_output_is_the_input_name_in_the_current_folder() {
    let dir = tmp();
    let input = tmp();
    let f = write(input.path(), "robot.toml", PAIR);
    let out = Command::new(env!("CARGO_BIN_EXE_cannula"))
        .args(["view", f.to_str().unwrap()])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(names(dir.path()), ["robot.html"]);
    assert_eq!(names(input.path()), ["robot.toml"]);
}

#[test]
fn reproduce_writes_and_links_its_pages() {
    let root = tmp();
    let out = root.path().join("r");
    let r = cannula([
        "reproduce",
        "--quick",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(r.ok, "{}", r.stderr);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let fig4 = std::fs::read_to_string(out.join("fig4.csv")).unwrap();
    let e160: f64 = fig4
        .lines()
        .map(|l| l.split(',').collect::<Vec<_>>())
        .find(|c| c[0] == "12" && c[1] == "160")
        .map(|c| c[2].parse().unwrap())
        .expect("κ = 12, 160° row");
    let mut pages = vec![("pair.html".to_owned(), 40)];
    for key in [
        "circular-aligned",
        "circular-opposed",
        "helical-aligned",
        "helical-opposed",
    ] {
        pages.push((format!("fig3-{key}.html"), 24));
    }
    for (name, steps) in &pages {
        assert!(
            md.contains(&format!("]({name})")),
            "report.md does not link {name}"
        );
        let html = std::fs::read_to_string(out.join(name)).unwrap();
        assert_self_contained(&html);
        let page = data(&html);
        assert_eq!(page["steps"], *steps, "{name}");
        assert_frames(
            &html,
            *steps,
            page["drawn_points"].as_u64().unwrap() as usize,
        );
        if name.starts_with("fig3") {
            // The exact follow-the-leader cases.
            assert_eq!(page["exact"]["possible"], true, "{name}");
            assert!(page["ftl_error"].as_f64().unwrap() <= 1e-9, "{name}");
        } else {
            // The same deployment as Fig. 4's κ = 12, 160° point, the same E.
            assert_eq!(page["ftl_error"].as_f64().unwrap(), e160);
            let pair = out.join("pair.toml");
            assert_ftl_numbers(&page, &pair);
        }
    }
}

/// Runs Chromium headless on `page` in a window of `window` (width, height) CSS pixels with
/// `args`, no network (a dead proxy for every host), a fresh profile, for at most two
/// minutes; returns (stdout, stderr).
fn chromium(page: &Path, fragment: &str, window: (u32, u32), args: &[&str]) -> (String, String) {
    let profile = tmp();
    let mut child = Command::new(browser())
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader",
            "--hide-scrollbars",
            "--virtual-time-budget=20000",
            "--proxy-server=127.0.0.1:9",
            "--proxy-bypass-list=<-loopback>",
            "--enable-logging=stderr",
            "--v=0",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("--window-size={},{}", window.0, window.1))
        .args(args)
        .arg(format!("file://{}{fragment}", page.display()))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start chromium");
    let deadline = Instant::now() + Duration::from_secs(120);
    // Read both pipes on threads so that a full pipe cannot stall the browser.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let t1 = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut so, &mut s).ok();
        s
    });
    let t2 = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut se, &mut s).ok();
        s
    });
    loop {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        if Instant::now() > deadline {
            child.kill().ok();
            child.wait().ok();
            panic!("chromium did not finish within two minutes");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    (t1.join().unwrap(), t2.join().unwrap())
}

/// Console messages that are errors: uncaught exceptions, failed loads (the page asked the
/// network for something), and the page's own error report.
fn console_errors(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .filter(|l| {
            let l = l.to_lowercase();
            ["error", "uncaught", "failed", "cannula view"]
                .iter()
                .any(|w| l.contains(w))
        })
        .map(str::to_owned)
        .collect()
}

/// Saturated pixels (the robot's colours, not the grey grid or black text) of the screenshot
/// inside `scene` (the 3-D scene's box, CSS px = screenshot px), and the variance of the
/// whole screenshot's brightness; asserts that the screenshot is `window` large.
fn coloured_pixels_in_the_scene(png: &Path, window: (u32, u32), scene: &Rect) -> (usize, f64) {
    let img = image::open(png).expect("decode the screenshot").to_rgb8();
    assert_eq!(img.dimensions(), window, "the screenshot is the window");
    let mut coloured = 0;
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for (x, y, p) in img.enumerate_pixels() {
        let v = (p[0] as f64 + p[1] as f64 + p[2] as f64) / 3.0;
        sum += v;
        sum2 += v * v;
        n += 1.0;
        let (x, y) = (x as f64 + 0.5, y as f64 + 0.5);
        let inside = x > scene.left && x < scene.right && y > scene.top && y < scene.bottom;
        let spread = p.0.iter().max().unwrap() - p.0.iter().min().unwrap();
        if inside && spread > 60 {
            coloured += 1;
        }
    }
    let mean = sum / n;
    (coloured, sum2 / n - mean * mean)
}

/// A box on the page (CSS px, from the viewport's top left), as getBoundingClientRect gives.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rect {
    left: f64,
    top: f64,
    right: f64,
    bottom: f64,
}

impl Rect {
    fn of(v: &Value) -> Rect {
        let n = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("no {k} in {v}"));
        Rect {
            left: n("left"),
            top: n("top"),
            right: n("right"),
            bottom: n("bottom"),
        }
    }

    fn width(&self) -> f64 {
        self.right - self.left
    }

    /// Whether `self` lies within `outer`, to half a pixel (boxes are fractional).
    fn inside(&self, outer: &Rect) -> bool {
        self.left >= outer.left - 0.5
            && self.right <= outer.right + 0.5
            && self.top >= outer.top - 0.5
            && self.bottom <= outer.bottom + 0.5
    }
}

/// The script the layout check adds to a copy of a page. Once the page has drawn (or failed),
/// it writes into `<pre id="cannula-layout">` the window's size, the document's width and
/// the boxes (getBoundingClientRect) of the page's parts: the heading, the 3-D figure's
/// element, its scene, its legend (the legend's box and each entry) and its colour bar, the
/// tubes' legend and each of its entries, each panel with its axis titles and tick labels,
/// the player's controls and the time shown.
const MEASURE: &str = r##"<script>
(function () {
  function box(e) {
    const r = e.getBoundingClientRect();
    return { left: r.left, top: r.top, right: r.right, bottom: r.bottom };
  }
  function all(selector) { return Array.prototype.map.call(document.querySelectorAll(selector), box); }
  function one(selector) { const e = document.querySelector(selector); return e ? box(e) : null; }
  function report() {
    const b = document.body;
    if (!b.hasAttribute("data-cannula") && !b.hasAttribute("data-cannula-error")) {
      setTimeout(report, 50);
      return;
    }
    const title = document.getElementById("cannula-title");
    const out = {
      window: [window.innerWidth, window.innerHeight],
      document_width: document.documentElement.scrollWidth,
      title: box(title),
      title_overflow: title.scrollWidth - title.clientWidth,
      plot: one("#plot"),
      scene: one("#plot #scene"),
      legend: one("#plot .legend .bg"),
      legend_entries: all("#plot .legend .traces"),
      colorbar: one("#plot .colorbar"),
      tubes: one("#cannula-tubes"),
      tube_entries: all("#cannula-tubes .tube"),
      panels: Array.prototype.map.call(document.querySelectorAll(".cannula-panel"), function (p) {
        return {
          box: box(p),
          texts: all("#" + p.id + " .g-xtitle, #" + p.id + " .g-ytitle, #" + p.id + " .xtick text, #" + p.id + " .ytick text"),
        };
      }),
      controls: one("#cannula-controls"),
      time: one("#cannula-t"),
    };
    const pre = document.createElement("pre");
    pre.id = "cannula-layout";
    pre.textContent = JSON.stringify(out);
    document.body.appendChild(pre);
  }
  window.addEventListener("load", function () { setTimeout(report, 0); });
})();
</script>
"##;

/// Chromium's dump of the DOM of `page` in a `window` with [`MEASURE`] added, and the boxes
/// it reports. The console has no error.
fn layout_report(page: &Path, fragment: &str, window: (u32, u32)) -> (String, Value) {
    let html = std::fs::read_to_string(page).unwrap();
    let at = html.rfind("</body>").expect("a body");
    let measured = page.with_extension("measured.html");
    std::fs::write(
        &measured,
        format!("{}{MEASURE}{}", &html[..at], &html[at..]),
    )
    .unwrap();
    let (dom, log) = chromium(&measured, fragment, window, &["--dump-dom"]);
    std::fs::remove_file(&measured).unwrap();
    let errors = console_errors(&log);
    assert!(
        errors.is_empty(),
        "{}: console errors:\n{}",
        page.display(),
        errors.join("\n")
    );
    let open = "<pre id=\"cannula-layout\">";
    let start = dom
        .find(open)
        .unwrap_or_else(|| panic!("{}: no layout report", page.display()))
        + open.len();
    let len = dom[start..].find("</pre>").unwrap();
    let report =
        serde_json::from_str(&dom[start..start + len].replace("&amp;", "&")).expect("report JSON");
    (dom, report)
}

/// Nothing of the page's text is cut in a `window`, and its parts are where they belong:
/// every text box (the heading, the 3-D legend's entries, the colour bar, the tubes' legend
/// and its entries, the panels' axis titles and tick labels, the time shown) inside the
/// window; the 3-D legend's entries inside its box (not scrolled away) and, with the colour
/// bar, inside the figure's element and beside the scene, not over it; the panels' texts
/// inside their panels; the page no wider than the window. On a wide window the scene is at
/// least half the window wide and the panels are beside it; on a narrow one below it.
/// Returns the scene's box.
fn assert_layout(name: &str, r: &Value, window: (u32, u32), wide: bool) -> Rect {
    let w = numbers(&r["window"]);
    assert_eq!(w[0], window.0 as f64, "{name}: the window's width");
    assert!(w[1] >= 600.0, "{name}: a window {w:?} too short to judge");
    let view = Rect {
        left: 0.0,
        top: 0.0,
        right: w[0],
        bottom: w[1],
    };
    let at = format!("{name} at {} px", window.0);
    assert!(
        r["document_width"].as_f64().unwrap() <= w[0],
        "{at}: wider than the window"
    );
    assert!(
        r["title_overflow"].as_f64().unwrap() <= 0.0,
        "{at}: the heading overflows"
    );
    let plot = Rect::of(&r["plot"]);
    let scene = Rect::of(&r["scene"]);
    let mut texts = vec![("heading", Rect::of(&r["title"]))];
    let legend = Rect::of(&r["legend"]);
    let entries = r["legend_entries"].as_array().unwrap();
    assert!(!entries.is_empty(), "{at}: no legend");
    for e in entries {
        let e = Rect::of(e);
        assert!(
            e.inside(&legend),
            "{at}: a legend entry {e:?} outside the legend {legend:?}"
        );
        texts.push(("a legend entry", e));
    }
    assert!(
        legend.inside(&plot),
        "{at}: the legend {legend:?} is cut ({plot:?})"
    );
    assert!(
        legend.right <= scene.left + 0.5,
        "{at}: the legend is over the scene"
    );
    if !r["colorbar"].is_null() {
        let c = Rect::of(&r["colorbar"]);
        assert!(
            c.inside(&plot),
            "{at}: the colour bar {c:?} is cut ({plot:?})"
        );
        assert!(
            c.left >= scene.right - 0.5,
            "{at}: the colour bar is over the scene"
        );
        texts.push(("the colour bar", c));
    }
    if !r["tubes"].is_null() {
        texts.push(("the tubes' legend", Rect::of(&r["tubes"])));
        let tubes = r["tube_entries"].as_array().unwrap();
        assert!(!tubes.is_empty(), "{at}: no tube in the tubes' legend");
        for t in tubes {
            texts.push(("a tube's name", Rect::of(t)));
        }
        let panels = r["panels"].as_array().unwrap();
        assert_eq!(panels.len(), 2, "{at}");
        for p in panels {
            let b = Rect::of(&p["box"]);
            if wide {
                assert!(
                    b.left >= plot.right - 0.5,
                    "{at}: a panel {b:?} not beside {plot:?}"
                );
            } else {
                assert!(
                    b.top >= plot.bottom - 0.5,
                    "{at}: a panel {b:?} not below {plot:?}"
                );
            }
            let inner = p["texts"].as_array().unwrap();
            assert!(inner.len() > 4, "{at}: a panel without its axes' labels");
            for t in inner {
                let t = Rect::of(t);
                assert!(t.inside(&b), "{at}: a panel's label {t:?} is cut ({b:?})");
                texts.push(("a panel's label", t));
            }
        }
    }
    if !r["time"].is_null() {
        texts.push(("the time shown", Rect::of(&r["time"])));
    }
    for (what, t) in &texts {
        assert!(t.inside(&view), "{at}: {what} {t:?} is outside the window");
    }
    if wide {
        assert!(
            scene.width() >= 0.5 * w[0],
            "{at}: the scene is {} px wide",
            scene.width()
        );
    }
    scene
}

/// The browser the tests drive: `CANNULA_CHROMIUM`, or `chromium` (Debian's package).
fn browser() -> String {
    std::env::var("CANNULA_CHROMIUM").unwrap_or_else(|_| "chromium".to_owned())
}

/// Whether the browser tests should run: yes when the browser starts; when it does not, a
/// skip only if `CANNULA_SKIP_BROWSER_TESTS=1` asks for it (printed), else a failure that
/// says how to install it. A silent skip would let CI pass without ever opening a page.
fn browser_available(test: &str) -> bool {
    let started = Command::new(browser())
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status();
    if matches!(started, Ok(s) if s.success()) {
        return true;
    }
    let why = format!(
        "`{} --version` does not run ({}): install Debian's chromium (as root: \
         `bash crates/cannula-cli/ci-view.sh`, or apt-get install -y chromium), or set \
         CANNULA_CHROMIUM to a Chromium binary",
        browser(),
        match started {
            Ok(s) => format!("it exited with {s}"),
            Err(e) => e.to_string(),
        }
    );
    if std::env::var("CANNULA_SKIP_BROWSER_TESTS").as_deref() == Ok("1") {
        println!("SKIPPED {test} (CANNULA_SKIP_BROWSER_TESTS=1): {why}");
        return false;
    }
    panic!("{test}: {why}; or set CANNULA_SKIP_BROWSER_TESTS=1 to skip the browser tests");
}

#[test]
fn headless_chromium_draws_the_pages() {
    if !browser_available("headless_chromium_draws_the_pages") {
        return;
    }
    let dir = tmp();
    let deployment = dir.path().join("deployment.html");
    view(&small_pair(dir.path()), &deployment, &[]);
    let shape = dir.path().join("shape.html");
    view(
        &example("nitinol-three-tube.toml"),
        &shape,
        &["--configuration"],
    );
    // A loaded deployment (joint panels, arrows), opened on its 6th step.
    let loaded = dir.path().join("loaded.html");
    view(&loaded_pair(dir.path(), true), &loaded, &[]);
    // Three tubes, whose names fill the tubes' legend.
    let three = dir.path().join("three.html");
    view(&example("nitinol-three-tube.toml"), &three, &[]);
    // (page, URL fragment, frames, step shown)
    let pages = [
        (&deployment, "", Some(24), Some(24)),
        (&loaded, "#step=6", Some(24), Some(6)),
        (&three, "", Some(150), Some(150)),
        (&shape, "", None, None),
    ];
    for (page, fragment, frames, step) in pages {
        // A narrow and a wide window: drawn, nothing cut, the panels below or beside the
        // scene; the screenshot shows the robot in the scene's box.
        let name = page.file_name().unwrap().to_string_lossy().into_owned();
        // The three tubes' page also at 1400 px, where its legend once lost "tube 3 (outer)".
        let mut windows = vec![((1000, 900), false), ((1920, 1080), true)];
        if page == &three {
            windows.push(((1400, 900), true));
        }
        for (window, wide) in windows {
            let (dom, report) = layout_report(page, fragment, window);
            assert_drawn(&name, &dom, frames, step);
            let scene = assert_layout(&name, &report, window, wide);
            // Chromium's window of this size shows a shorter page when it dumps the DOM than
            // when it takes a screenshot (whose page is the window): the screenshot is taken
            // of a window as tall as the page measured, so that it shows the same layout.
            let window = (window.0, numbers(&report["window"])[1] as u32);
            let png = dir.path().join(format!("{name}-{}.png", window.0));
            let (_, log) = chromium(
                page,
                fragment,
                window,
                &[&format!("--screenshot={}", png.display())],
            );
            assert!(console_errors(&log).is_empty(), "{log}");
            let (coloured, variance) = coloured_pixels_in_the_scene(&png, window, &scene);
            assert!(variance > 100.0, "{name}: blank screenshot");
            assert!(
                coloured > 200,
                "{name} at {} px: no robot drawn ({coloured} coloured pixels)",
                window.0
            );
            std::fs::remove_file(&png).unwrap();
        }
    }
}

/// The page `name`'s DOM as Chromium left it: drawn without an error, with `frames` frames
/// and showing step `step` (1-based) when it is a deployment, and a WebGL scene.
fn assert_drawn(name: &str, dom: &str, frames: Option<usize>, step: Option<usize>) {
    let body = &dom[dom.find("<body").expect("a body")..];
    let body = &body[..body.find('>').unwrap()];
    assert!(
        body.contains("data-cannula=\"drawn\""),
        "{name}: not drawn: {body}"
    );
    assert!(!body.contains("data-cannula-error"), "{name}: {body}");
    if let Some(n) = frames {
        assert!(
            body.contains(&format!("data-cannula-frames=\"{n}\"")),
            "{name}: {body}"
        );
    }
    if let Some(k) = step {
        assert!(
            body.contains(&format!("data-cannula-step=\"{k}\"")),
            "{name}: {body}"
        );
        // The time shown beside the slider is that step's.
        let n = frames.unwrap();
        assert!(
            dom.contains(&format!("(step {k} of {n})")),
            "{name}: no time label"
        );
    }
    // plotly drew a WebGL scene.
    assert!(
        dom.contains("gl-container"),
        "{name}: no 3-D scene in the DOM"
    );
}

/// The joint panels: each tube's extension and rotation at every step, the waypoints.
fn assert_joints(page: &Value, waypoints: &Value) {
    let j = &page["joints"];
    assert_eq!(j["t"], page["profile"]["t"]);
    let steps = numbers(&j["t"]).len();
    for key in ["extension", "rotation"] {
        for tube in j[key].as_array().unwrap() {
            assert_eq!(numbers(tube).len(), steps, "{key}");
        }
    }
    let w = waypoints.as_array().unwrap();
    assert_eq!(j["waypoints"].as_array().unwrap().len(), w.len());
    for (a, b) in j["waypoints"].as_array().unwrap().iter().zip(w) {
        assert_eq!(a["t"], b["t"]);
        assert_eq!(a["extension"], b["extension"]);
        let key = j["rotation_key"].as_str().unwrap();
        assert_eq!(a["rotation"], b[key]);
    }
    // At t = 1 the joints are the last waypoint's.
    let last = w.last().unwrap();
    for (i, e) in numbers(&last["extension"]).iter().enumerate() {
        let drawn = numbers(&j["extension"][i]);
        assert!((drawn[steps - 1] - e).abs() <= 1e-15, "{drawn:?} vs {e}");
    }
}

/// Deployment waypoints as `cannula optimize --json` writes them (base rotations).
fn file_waypoints(points: &[(f64, [f64; 2], [f64; 2])]) -> Value {
    Value::Array(
        points
            .iter()
            .map(|(t, e, r)| serde_json::json!({"t": t, "extension": e, "rotation": r}))
            .collect(),
    )
}

#[test]
fn a_deployment_page_has_the_joints_against_t() {
    let dir = tmp();
    let file = small_pair(dir.path());
    let out = dir.path().join("pair.html");
    let html = view(&file, &out, &[]);
    let page = data(&html);
    let rot = 2.792526803190927;
    assert_joints(
        &page,
        &file_waypoints(&[(0.0, [0.0, 0.0], [0.0, rot]), (1.0, [0.1, 0.1], [0.0, rot])]),
    );
    // All tubes advance together at constant speed: e_i(t_k) = 0.1 t_k, the angles held.
    let t = numbers(&page["joints"]["t"]);
    for i in 0..2 {
        for (k, e) in numbers(&page["joints"]["extension"][i]).iter().enumerate() {
            assert!((e - 0.1 * t[k]).abs() < 1e-15, "{e} at t = {}", t[k]);
        }
        let r = numbers(&page["joints"]["rotation"][i]);
        assert!(r.iter().all(|&a| a == [0.0, rot][i]));
    }
    // Two panels, each a figure in its own element under the tubes' legend (the browser test
    // checks that they are beside the scene in a wide window and below it in a narrow one);
    // the 3-D figure has no 2-D axes or traces.
    let fig = figure(&html);
    assert!(fig["layout"].get("xaxis").is_none() && fig["layout"].get("xaxis2").is_none());
    assert!(fig["data"]
        .as_array()
        .unwrap()
        .iter()
        .all(|t| t["type"] != "scatter"));
    let figures = panels(&html);
    let ids: Vec<&str> = figures.iter().map(|f| f["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["cannula-extension", "cannula-rotation"]);
    let aside = &html[html
        .find("<aside id=\"cannula-panels\">")
        .expect("the panels")..];
    let aside = &aside[..aside.find("</aside>").unwrap()];
    for id in &ids {
        assert!(aside.contains(&format!("<div id=\"{id}\" class=\"cannula-panel\">")));
    }
    let legend = &aside[aside.find("<div id=\"cannula-tubes\">").expect("a legend")..];
    assert!(legend.contains("tube 1 (inner)") && legend.contains("tube 2 (outer)"));
    assert_eq!(
        figures[0]["layout"]["yaxis"]["title"]["text"],
        "extension (mm)"
    );
    assert!(figures[1]["layout"]["yaxis"]["title"]["text"]
        .as_str()
        .unwrap()
        .contains("rotation"));
    // The curves: one per tube, its joint values (mm, degrees). Both tubes advance together,
    // so their extension curves coincide: tube 2's is drawn over tube 1's, narrower and
    // dashed, and each shows.
    for (panel, key, scale) in [(0, "extension", 1e3), (1, "rotation", 180.0 / PI)] {
        let data = figures[panel]["data"].as_array().unwrap();
        for i in 0..2 {
            let y = numbers(&data[i]["y"]);
            let want = numbers(&page["joints"][key][i]);
            assert_eq!(y.len(), want.len());
            for (a, b) in y.iter().zip(&want) {
                assert!((a - b * scale).abs() <= 5e-7, "{key}: {a} vs {b}");
            }
        }
        let (a, b) = (&data[0]["line"], &data[1]["line"]);
        assert!(b["width"].as_f64().unwrap() < a["width"].as_f64().unwrap());
        assert_eq!(
            (a["dash"].as_str(), b["dash"].as_str()),
            (Some("solid"), Some("dash"))
        );
    }
    let p = player(&html);
    // The current step's markers on both panels: at the last step, the extensions in mm and
    // the rotations in degrees.
    let last = p["panel_frames"][23].as_array().unwrap();
    assert_eq!(last.len(), 2);
    assert_eq!(numbers(&last[0]["y"]), vec![100.0, 100.0]);
    assert_eq!(numbers(&last[0]["x"]), vec![1.0, 1.0]);
    assert_eq!(numbers(&last[1]["y"]), vec![0.0, 160.0]);
    // The scene's frames hold no joint markers: every update is of a 3-D trace.
    for f in p["frames"][23].as_array().unwrap() {
        assert!(f.get("z").is_some(), "{f}");
    }
}

/// A design task: the example's, with a lumen around the straight line to the target wide
/// enough to keep its designs.
fn design_task(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(example("design-task.toml")).unwrap();
    let text = format!(
        "{text}\n[lumen]\ncentreline = [[0.0, 0.0, -0.01], [0.0, 0.0, 0.05], [0.03, -0.02, 0.12]]\nradius = 0.06\n"
    );
    write(dir, "task.toml", &text)
}

#[test]
fn a_design_task_page_shows_the_best_design_with_the_numbers_of_design() {
    let dir = tmp();
    let task = design_task(dir.path());
    let out = dir.path().join("task.html");
    let html = view(&task, &out, &["--top", "2"]);
    assert_self_contained(&html);
    let page = data(&html);
    assert_eq!(page["kind"], "design");
    let written = dir.path().join("design.toml");
    let design = run_json(&[
        "design",
        task.to_str().unwrap(),
        "--json",
        "--top",
        "2",
        "-o",
        written.to_str().unwrap(),
    ]);
    // The numbers of `cannula design --json`, all of them.
    assert_eq!(page["design"], design);
    let best = &design["candidates"][0];
    assert_eq!(page["ftl_error"], best["ftl_error"]);
    assert_eq!(page["exact"]["possible"], true);
    // The deployment drawn is the one `cannula design -o` writes: `cannula ftl` of that file
    // states the page's E and profile.
    assert_ftl_numbers(&page, &written);
    assert_frames(&html, 200, 101);
    // Its last frame ends on the target, within the tolerance.
    let last = points(&page["last_frame"]["position"]);
    let target = numbers(&design["target"]);
    let tip = last.last().unwrap();
    let miss = ((tip[0] - target[0]).powi(2)
        + (tip[1] - target[1]).powi(2)
        + (tip[2] - target[2]).powi(2))
    .sqrt();
    assert!(miss <= 0.5e-3, "tip {miss} m from the target");
    assert!((miss - best["tip_error"].as_f64().unwrap()).abs() < 1e-12);
    // The scene: the obstacles as spheres of their radius, the lumen's surface at its radius
    // from the centreline, the target and its tolerance, the final tubes at their diameters.
    let fig = figure(&html);
    let traces = fig["data"].as_array().unwrap();
    let named = |prefix: &str| -> Vec<&Value> {
        traces
            .iter()
            .filter(|t| t["name"].as_str().is_some_and(|n| n.starts_with(prefix)))
            .collect()
    };
    let obstacles = named("obstacles");
    assert_eq!(obstacles.len(), 2, "the example's two obstacles");
    let o = &obstacles[0];
    assert_eq!(o["type"], "mesh3d");
    let (x, y, z) = (numbers(&o["x"]), numbers(&o["y"]), numbers(&o["z"]));
    // The example's first obstacle: centre (13, −9, 60) mm, radius 12 mm.
    for m in 0..x.len() {
        let r = ((x[m] - 13.0).powi(2) + (y[m] + 9.0).powi(2) + (z[m] - 60.0).powi(2)).sqrt();
        assert!((r - 12.0).abs() < 1e-3, "{r} mm");
    }
    let lumen: Vec<&Value> = named("lumen");
    assert_eq!(lumen.len(), 2, "centreline and surface");
    let surface = lumen.iter().find(|t| t["type"] == "mesh3d").unwrap();
    let (x, y, z) = (
        numbers(&surface["x"]),
        numbers(&surface["y"]),
        numbers(&surface["z"]),
    );
    // The first segment runs along z from (0, 0, −10) mm to (0, 0, 50) mm.
    for m in 0..16 {
        let r = (x[m].powi(2) + y[m].powi(2)).sqrt();
        assert!(
            (r - 60.0).abs() < 1e-3 && (z[m] + 10.0).abs() < 1e-3,
            "{r} {}",
            z[m]
        );
    }
    let target_traces = named("target");
    assert_eq!(target_traces.len(), 2, "the point and its tolerance");
    assert_eq!(numbers(&target_traces[0]["x"]), vec![30.0]);
    let finals = named("final shape");
    assert!(!finals.is_empty() && finals.iter().all(|t| t["type"] == "mesh3d"));
    let title = heading(&html);
    assert!(title.contains("design 1 of 2"), "{title}");
    // Each tube's base rotation, as `cannula design --json` gives them (degrees, 0.1°).
    let rotations: Vec<String> = numbers(&best["configuration"]["rotation"])
        .iter()
        .map(|r| format!("{:.1}°", r.to_degrees()))
        .collect();
    assert!(
        title.contains(&format!("base rotations ψ(0) [{}]", rotations.join(", "))),
        "{title}"
    );
}

/// The pair of the paper with small optimisation settings (as cli_optimize.rs).
const FAST: &[&str] = &[
    "--knots",
    "1",
    "--budget",
    "80",
    "--steps",
    "40",
    "--samples",
    "200",
];

#[test]
fn an_optimize_page_states_the_numbers_of_optimize() {
    let dir = tmp();
    let text = format!("{PAIR}\n[optimize]\ncoarse_steps = 20\ncoarse_samples = 100\n");
    let file = write(dir.path(), "pair.toml", &text);
    let out = dir.path().join("pair.html");
    let mut args = vec!["--optimize", "--quiet"];
    args.extend_from_slice(FAST);
    let html = view(&file, &out, &args);
    assert_self_contained(&html);
    let page = data(&html);
    assert_eq!(page["kind"], "optimize");
    let mut oargs = vec!["optimize", file.to_str().unwrap(), "--json", "--quiet"];
    oargs.extend_from_slice(FAST);
    let mut opt = run_json(&oargs);
    let mut ours = page["optimize"].clone();
    // Everything but the time taken is the same (the same seed).
    for v in [&mut opt, &mut ours] {
        v.as_object_mut().unwrap().remove("seconds");
    }
    assert_eq!(ours, opt);
    assert_eq!(page["ftl_error"], opt["ftl_error"]);
    assert_eq!(page["steps"], 40);
    assert_frames(&html, 40, 101);
    assert_joints(&page, &opt["deployment"]["waypoints"]);
    let title = heading(&html);
    assert!(
        title.contains("baselines: all together (Fig. 4) E = "),
        "{title}"
    );
    // Flags of the optimisation need --optimize; --optimize and --configuration exclude
    // each other.
    let r = cannula(["view", file.to_str().unwrap(), "--budget", "5"]);
    assert!(!r.ok && r.stderr.contains("--optimize"), "{}", r.stderr);
    let r = cannula([
        "view",
        file.to_str().unwrap(),
        "--optimize",
        "--configuration",
    ]);
    assert!(
        !r.ok && r.stderr.contains("cannot be used with"),
        "{}",
        r.stderr
    );
    // Bad input: the message of `cannula optimize`.
    let bad = write(
        dir.path(),
        "bad.toml",
        &format!("{TUBES}\n[optimize]\nbudget = 5\n"),
    );
    let b = bad.to_str().unwrap();
    assert_eq!(
        view_fails(&[b, "--optimize", "-o", out.to_str().unwrap()]),
        stderr_of(&["optimize", b])
    );
}

/// The pair under every kind of load, deployed in 24 steps of 50 samples.
fn loaded_pair(dir: &Path, deployment: bool) -> PathBuf {
    let text = std::fs::read_to_string(example("loaded-pair.toml")).unwrap();
    let cut = text.find("\n[deployment]").unwrap();
    let mut t = text[..cut].to_owned();
    if deployment {
        t.push_str(
            "\n[deployment]\nsteps = 24\nsamples = 50\n[[deployment.waypoints]]\nt = 0.0\n\
             extension = [0.0, 0.0]\nrotation = [0.0, 2.792526803190927]\n[[deployment.waypoints]]\n\
             t = 1.0\nextension = [0.10, 0.10]\nrotation = [0.0, 2.792526803190927]\n",
        );
    }
    t.push_str(
        "\n[loads]\ntip_force = [0.0, 0.2, -0.1]\ntip_moment = [0.0, 0.0, 0.01]\n\
         distributed_force = [0.5, 0.0, 0.0]\ngravity = [0.0, -9.81, 0.0]\n\
         [[loads.point_forces]]\ns = 0.05\nforce = [0.0, 0.1, 0.0]\n",
    );
    write(
        dir,
        if deployment {
            "loaded.toml"
        } else {
            "loaded-shape.toml"
        },
        &t,
    )
}

/// Numbers of a column with gaps (`null`, as NaN).
fn gapped_numbers(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap_or(f64::NAN))
        .collect()
}

/// The traces of the loads' arrows, by the start of their names.
fn arrow_trace<'a>(fig: &'a Value, start: &str) -> (usize, &'a Value) {
    fig["data"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
        .find(|(_, t)| {
            t["legendgroup"] == "loads" && t["name"].as_str().unwrap().starts_with(start)
        })
        .unwrap_or_else(|| panic!("no arrow `{start}`"))
}

#[test]
fn a_loaded_configuration_page_states_the_numbers_of_solve() {
    let dir = tmp();
    let file = loaded_pair(dir.path(), false);
    let out = dir.path().join("loaded.html");
    let html = view(&file, &out, &[]);
    assert_self_contained(&html);
    let page = data(&html);
    let solved = solve_json(&file, &["--points", "201"]);
    // The loaded shape and the base reaction of `cannula solve --json`, bit for bit.
    assert_eq!(page["backbone"]["s"], solved["backbone"]["s"]);
    assert_eq!(page["backbone"]["position"], solved["backbone"]["position"]);
    assert_eq!(page["tip_position"], solved["tip_position"]);
    assert_eq!(page["base_force"], solved["base_force"]);
    assert_eq!(page["base_moment"], solved["base_moment"]);
    // The unloaded shape: `cannula solve` of the file without its [loads].
    let text = std::fs::read_to_string(&file).unwrap();
    let plain = write(
        dir.path(),
        "plain.toml",
        &text[..text.find("\n[loads]").unwrap()],
    );
    let unloaded = solve_json(&plain, &["--points", "201"]);
    assert_eq!(
        page["unloaded"]["backbone"]["position"],
        unloaded["backbone"]["position"]
    );
    assert_eq!(page["unloaded"]["tip_position"], unloaded["tip_position"]);
    assert_ne!(
        page["tip_position"], unloaded["tip_position"],
        "the loads move the tip"
    );
    assert_eq!(
        page["loads"]["tip_force"],
        serde_json::json!([0.0, 0.2, -0.1])
    );
    // Arrows: the tip force's ends at the tip, along the force, 20 % of the robot's length.
    let fig = figure(&html);
    let tip = numbers(&page["tip_position"]);
    let (_, force) = arrow_trace(&fig, "tip force");
    let (x, y, z) = (
        gapped_numbers(&force["x"]),
        gapped_numbers(&force["y"]),
        gapped_numbers(&force["z"]),
    );
    let end = [x[1], y[1], z[1]];
    for i in 0..3 {
        assert!(
            (end[i] - tip[i] * 1e3).abs() <= 5.1e-4,
            "{end:?} vs tip {tip:?}"
        );
    }
    let shaft = [x[1] - x[0], y[1] - y[0], z[1] - z[0]];
    let len = (shaft[0].powi(2) + shaft[1].powi(2) + shaft[2].powi(2)).sqrt();
    assert!((len - 20.0).abs() < 2e-3, "{len} mm");
    let f = [0.0, 0.2, -0.1];
    let fn_ = (0.05f64).sqrt();
    for i in 0..3 {
        assert!((shaft[i] / len - f[i] / fn_).abs() < 1e-4, "{shaft:?}");
    }
    // A shaft and four barbs for a force, two heads for the moment; five arrows along the
    // shaft for the distributed force and gravity; the point force at s = 50 mm.
    let segments = |t: &Value| {
        t["x"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|v| v.is_null())
            .count()
            + 1
    };
    assert_eq!(segments(force), 5);
    assert_eq!(segments(arrow_trace(&fig, "tip moment").1), 9);
    assert_eq!(segments(arrow_trace(&fig, "distributed force").1), 25);
    assert_eq!(segments(arrow_trace(&fig, "gravity").1), 25);
    assert_eq!(segments(arrow_trace(&fig, "point forces").1), 5);
    let title = heading(&html);
    assert!(title.contains("under [loads]"), "{title}");
}

#[test]
fn a_loaded_deployment_page_states_the_numbers_of_ftl() {
    let dir = tmp();
    let file = loaded_pair(dir.path(), true);
    let out = dir.path().join("loaded.html");
    let html = view(&file, &out, &[]);
    assert_self_contained(&html);
    let page = data(&html);
    assert_eq!(page["kind"], "loaded deployment");
    // E, the worst pair, the profile of the loaded analysis, and E without the loads.
    assert_ftl_numbers(&page, &file);
    let ftl = run_json(&["ftl", file.to_str().unwrap(), "--json"]);
    assert_eq!(page["unloaded_ftl_error"], ftl["unloaded_ftl_error"]);
    assert_frames(&html, 24, 50);
    // The last frame is the loaded shape (`cannula solve` of the final configuration under
    // the loads, a cold solve, agrees to the solver's accuracy); the faint one the unloaded.
    let loaded = solve_json(&file, &["--points", "50"]);
    let last = points(&page["last_frame"]["position"]);
    for (a, b) in points(&loaded["backbone"]["position"]).iter().zip(&last) {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() <= 1e-9, "{a:?} vs {b:?}");
        }
    }
    let text = std::fs::read_to_string(&file).unwrap();
    let plain = write(
        dir.path(),
        "plain.toml",
        &text[..text.find("\n[loads]").unwrap()],
    );
    let unloaded = solve_json(&plain, &["--points", "50"]);
    for (a, b) in points(&unloaded["backbone"]["position"])
        .iter()
        .zip(&points(&page["unloaded_last_frame"]["position"]))
    {
        for i in 0..3 {
            assert!((a[i] - b[i]).abs() <= 1e-9, "{a:?} vs {b:?}");
        }
    }
    // The arrows move with the shapes: the point force (s = 50 mm) acts only once the robot
    // is that long (t ≥ 0.5), the tip force is at each step's tip.
    let fig = figure(&html);
    let p = player(&html);
    let traces = numbers(&p["traces"]);
    let slot = |start: &str| {
        let (i, _) = arrow_trace(&fig, start);
        traces
            .iter()
            .position(|&t| t as usize == i)
            .expect("animated")
    };
    let (point, tip_force) = (slot("point forces"), slot("tip force"));
    let t = numbers(&p["t"]);
    for (k, f) in p["frames"].as_array().unwrap().iter().enumerate() {
        let n = f[point]["x"].as_array().unwrap().len();
        assert_eq!(n > 0, t[k] * 0.1 >= 0.05 - 1e-12, "step {k}: {n} points");
        let tip = (&f[1]["x"][0], &f[1]["y"][0], &f[1]["z"][0]);
        let a = &f[tip_force];
        assert_eq!((&a["x"][1], &a["y"][1], &a["z"][1]), tip, "step {k}");
    }
}

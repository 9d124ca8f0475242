//! `[friction]` on the command line: the band of `solve` and the loop of `hysteresis` against
//! the closed forms of a straight pair (λ = 0), zero friction equal to no friction bit for
//! bit, `ftl` against the frictionless model, `sweep` and `plan` keeping the table, and bad
//! input refused naming the key.

mod common;

use common::*;
use serde_json::Value;

/// A co-terminating pair at L = 0.1 m, the inner tube curved, the outer straight (λ = 0),
/// GJ = 0.8 and 1.2 (g = 0.48 N·m²), with `extra` appended.
fn straight_pair(extra: &str) -> String {
    format!(
        "[[tubes]]\nlength = 0.3\ncurvature = 10.0\nbending_stiffness = 1.0\n\
         torsional_stiffness = 0.8\n\n[[tubes]]\nlength = 0.3\ncurvature = 0.0\n\
         bending_stiffness = 1.5\ntorsional_stiffness = 1.2\n\n[configuration]\n\
         extension = [0.1, 0.1]\nrotation = [0.0, 0.3]\n\n{extra}"
    )
}

const G: f64 = 0.8 * 1.2 / 2.0;
const L: f64 = 0.1;

/// The paper's pair deployed all together, with `extra` appended.
fn deployed_pair(extra: &str) -> String {
    format!(
        "{TUBES}\n[configuration]\nextension = [0.1, 0.1]\nrotation = [0.0, 2.792526803190927]\n\n\
         [deployment]\nsteps = 20\nsamples = 100\n\n[[deployment.waypoints]]\nt = 0.0\n\
         extension = [0.0, 0.0]\nrotation = [0.0, 2.792526803190927]\n\n\
         [[deployment.waypoints]]\nt = 1.0\nextension = [0.1, 0.1]\n\
         rotation = [0.0, 2.792526803190927]\n\n{extra}"
    )
}

fn relative(side: &Value) -> f64 {
    let a = numbers(&side["tip_angles"]);
    a[1] - a[0]
}

fn run_json(args: &[&str]) -> Value {
    let r = cannula(args);
    assert!(r.ok, "cannula {args:?} failed: {}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap_or_else(|e| panic!("bad JSON ({e}):\n{}", r.stdout))
}

#[test]
fn band_of_a_straight_pair_is_tau_l2_over_g_wide() {
    let dir = tmp();
    let tau = 0.4;
    let f = write(
        dir.path(),
        "pair.toml",
        &straight_pair(&format!("[friction]\ntorque_per_length = {tau}\n")),
    );
    let v = solve_json(&f, &[]);
    let band = &v["friction_band"];
    let (low, high) = (relative(&band["low"]), relative(&band["high"]));
    // g θ'' = ±τ, θ(0) = 0.3, θ'(L) = 0: θ(L) = 0.3 ∓ τL²/(2g).
    let half = tau * L * L / (2.0 * G);
    assert!((low - (0.3 - half)).abs() < 1e-10, "{low}");
    assert!((high - (0.3 + half)).abs() < 1e-10, "{high}");
    let summary = cannula(["solve", f.to_str().unwrap()]);
    assert!(summary.ok, "{}", summary.stderr);
    assert!(
        summary.stdout.contains("friction band"),
        "{}",
        summary.stdout
    );
    assert!(
        summary.stdout.contains("friction model"),
        "{}",
        summary.stdout
    );
}

#[test]
fn zero_friction_is_no_friction_bit_for_bit() {
    let dir = tmp();
    let none = write(dir.path(), "none.toml", &deployed_pair(""));
    let zero = write(
        dir.path(),
        "zero.toml",
        &deployed_pair("[friction]\ntorque_per_length = 0.0\nmoment_jump_coefficient = 0.0\n"),
    );
    for command in ["solve", "ftl"] {
        let a = cannula([command, none.to_str().unwrap(), "--json"]);
        let b = cannula([command, zero.to_str().unwrap(), "--json"]);
        assert!(a.ok && b.ok, "{} {}", a.stderr, b.stderr);
        assert_eq!(a.stdout, b.stdout, "{command}");
    }
}

#[test]
fn ftl_reports_the_frictionless_error_beside_its_own() {
    let dir = tmp();
    let none = write(dir.path(), "none.toml", &deployed_pair(""));
    let with = write(
        dir.path(),
        "with.toml",
        &deployed_pair("[friction]\ntorque_per_length = 2.0\n"),
    );
    let base = run_json(&["ftl", none.to_str().unwrap(), "--json"]);
    let v = run_json(&["ftl", with.to_str().unwrap(), "--json"]);
    assert_eq!(v["frictionless_ftl_error"], base["ftl_error"]);
    assert!(v.get("unloaded_ftl_error").is_none());
    let effect = &v["friction_effect"];
    let t = effect["t"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&t));
    // The baseline's d at that step is the frictionless profile's.
    let times = numbers(&base["profile"]["t"]);
    let k = times.iter().position(|&x| x == t).expect("a step time");
    assert_eq!(
        effect["frictionless_d"].as_f64().unwrap(),
        numbers(&base["profile"]["d"])[k]
    );
    assert_eq!(
        effect["d"].as_f64().unwrap(),
        numbers(&v["profile"]["d"])[k]
    );
    let summary = cannula(["ftl", with.to_str().unwrap()]);
    assert!(
        summary.stdout.contains("without it E ="),
        "{}",
        summary.stdout
    );
}

#[test]
fn hysteresis_of_a_straight_pair_is_a_play_operator() {
    let dir = tmp();
    let tau = 0.4;
    let f = write(
        dir.path(),
        "pair.toml",
        &straight_pair(&format!("[friction]\ntorque_per_length = {tau}\n")),
    );
    let (a, step) = (0.2, 0.005);
    let v = run_json(&[
        "hysteresis",
        f.to_str().unwrap(),
        "--tube",
        "2",
        "--amplitude",
        &a.to_string(),
        "--step",
        &step.to_string(),
        "--json",
    ]);
    let alpha = tau * L * L / (2.0 * G);
    let width = v["width"].as_f64().unwrap();
    // At equal output the two branches are 2α apart in input.
    assert!(
        (width - 2.0 * alpha).abs() < 1e-9,
        "{width} vs {}",
        2.0 * alpha
    );
    // After a reversal the output waits while the input travels 2α (to within one step).
    let dead = v["dead_band"].as_f64().unwrap();
    assert!(dead <= 2.0 * alpha && dead > 2.0 * alpha - step, "{dead}");
    // The energy per cycle of a play operator on a distributed bound: 4τL(A − 2α/3).
    let e = v["dissipated_energy"].as_f64().unwrap();
    let expected = 4.0 * tau * L * (a - 2.0 * alpha / 3.0);
    assert!((e - expected).abs() < 1e-4 * expected, "{e} vs {expected}");
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 1 + 40 + 80 + 80);
    assert!(points
        .iter()
        .all(|p| p["dissipation"].as_f64().unwrap() >= 0.0));

    let deg = cannula([
        "hysteresis",
        f.to_str().unwrap(),
        "--tube",
        "2",
        "--amplitude",
        "10",
        "--degrees",
        "--plot",
        dir.path().join("loop").to_str().unwrap(),
    ]);
    assert!(deg.ok, "{}", deg.stderr);
    assert!(deg.stdout.contains("±10.0000°"), "{}", deg.stdout);
    for name in ["hysteresis.svg", "hysteresis.png"] {
        assert!(dir.path().join("loop").join(name).is_file(), "{name}");
    }
}

#[test]
fn sweep_and_plan_keep_the_friction() {
    let dir = tmp();
    let with = write(
        dir.path(),
        "with.toml",
        &deployed_pair("[friction]\ntorque_per_length = 2.0\n"),
    );
    let none = write(dir.path(), "none.toml", &deployed_pair(""));
    let v = run_json(&[
        "sweep",
        with.to_str().unwrap(),
        "--param",
        "friction.torque_per_length",
        "--from",
        "0",
        "--to",
        "2",
        "--count",
        "2",
        "--quiet",
        "--out",
        dir.path().join("sweep").to_str().unwrap(),
        "--json",
    ]);
    let base = run_json(&["ftl", none.to_str().unwrap(), "--json"]);
    let own = run_json(&["ftl", with.to_str().unwrap(), "--json"]);
    let e = |k: usize| v["ftl_error"][k].as_f64().unwrap();
    assert_eq!(v["unit"], "N·m/m");
    assert_eq!(e(0), base["ftl_error"].as_f64().unwrap());
    assert_eq!(e(1), own["ftl_error"].as_f64().unwrap());

    let out = dir.path().join("planned.toml");
    let r = cannula(["plan", with.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert!(r.ok, "{}", r.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.contains("[friction]\ntorque_per_length = 2.0"),
        "{text}"
    );
    let again = cannula(["ftl", out.to_str().unwrap(), "--json"]);
    assert!(again.ok, "{}", again.stderr);
    assert!(again.stdout.contains("frictionless_ftl_error"));
}

#[test]
fn bad_friction_is_refused_naming_the_key() {
    let dir = tmp();
    let cases = [
        (
            "[friction]\ntorque_per_length = -1.0\n",
            "friction.torque_per_length",
        ),
        (
            "[friction]\nmoment_jump_coefficient = nan\n",
            "friction.moment_jump_coefficient",
        ),
        ("[friction]\ninitial = \"relaxed\"\n", "friction.initial"),
        ("[friction]\ninitial = 3\n", "friction.initial"),
        ("[friction]\ntau = 1.0\n", "unknown key `tau`"),
        (
            "[friction]\ntorque_per_length = 1.0\n\n[loads]\ntip_force = [0.0, 0.01, 0.0]\n",
            "friction: friction together with `[loads]`",
        ),
    ];
    for (i, (extra, part)) in cases.iter().enumerate() {
        let f = write(dir.path(), &format!("bad{i}.toml"), &straight_pair(extra));
        for command in ["solve", "ftl", "hysteresis"] {
            let r = cannula([
                command,
                f.to_str().unwrap(),
                "--tube",
                "1",
                "--amplitude",
                "0.1",
            ]);
            let r = if command == "hysteresis" {
                r
            } else {
                cannula([command, f.to_str().unwrap()])
            };
            assert!(
                !r.ok && r.stdout.is_empty(),
                "{command} {extra}: {}",
                r.stdout
            );
            assert!(r.stderr.contains(part), "{command} {extra}: {}", r.stderr);
        }
    }
}

#[test]
fn commands_that_cannot_honour_friction_refuse() {
    let dir = tmp();
    let f = write(
        dir.path(),
        "pair.toml",
        &straight_pair("[friction]\ntorque_per_length = 0.4\n"),
    );
    let p = f.to_str().unwrap();
    let compliance = cannula(["solve", p, "--compliance"]);
    assert!(!compliance.ok && compliance.stdout.is_empty());
    assert!(
        compliance.stderr.contains("friction model"),
        "{}",
        compliance.stderr
    );
    for args in [vec!["branches", p, "--tube", "2"], vec!["stability", p]] {
        let r = cannula(&args);
        assert!(!r.ok && r.stdout.is_empty(), "{args:?}: {}", r.stdout);
        assert!(r.stderr.contains("friction"), "{args:?}: {}", r.stderr);
    }
    for (args, flag) in [
        (
            vec!["hysteresis", p, "--tube", "3", "--amplitude", "0.1"],
            "--tube",
        ),
        (
            vec!["hysteresis", p, "--tube", "0", "--amplitude", "0.1"],
            "--tube",
        ),
        (
            vec!["hysteresis", p, "--tube", "1", "--amplitude", "0"],
            "--amplitude",
        ),
        (
            vec![
                "hysteresis",
                p,
                "--tube",
                "1",
                "--amplitude",
                "0.1",
                "--step",
                "-1",
            ],
            "--step",
        ),
        (
            vec![
                "hysteresis",
                p,
                "--tube",
                "1",
                "--amplitude",
                "1",
                "--degrees",
                "--json",
            ],
            "--degrees",
        ),
    ] {
        let r = cannula(&args);
        assert!(!r.ok && r.stdout.is_empty(), "{args:?}: {}", r.stdout);
        assert!(
            r.stderr.starts_with(&format!("error: {flag}")),
            "{args:?}: {}",
            r.stderr
        );
    }
}

/// A straight pair whose inner tube is given as planar segments of three curvatures: `solve`
/// under friction gives the closed-form band θ(0) ∓ τL²/(2g) (the outer tube straight, no
/// coupling); a segment out of the tube's plane is refused naming the tube and the form.
#[test]
fn planar_segments_take_friction_and_others_are_refused() {
    let dir = tmp();
    let tube = |y: f64| {
        format!(
            "[[tubes]]\nlength = 0.3\nbending_stiffness = 1.0\ntorsional_stiffness = 0.8\n\n\
             [[tubes.segments]]\nlength = 0.22\nprecurvature = [4.0, 0.0, 0.0]\n\n\
             [[tubes.segments]]\nlength = 0.05\nprecurvature = [12.0, {y}, 0.0]\n\n\
             [[tubes.segments]]\nlength = 0.03\nprecurvature = [20.0, 0.0, 0.0]\n\n\
             [[tubes]]\nlength = 0.3\ncurvature = 0.0\nbending_stiffness = 1.5\n\
             torsional_stiffness = 1.2\n\n[configuration]\nextension = [0.1, 0.1]\n\
             rotation = [0.0, 0.3]\n\n[friction]\ntorque_per_length = 0.4\n"
        )
    };
    let f = write(dir.path(), "segments.toml", &tube(0.0));
    let v = solve_json(&f, &[]);
    let band = &v["friction_band"];
    let half = 0.4 * L * L / (2.0 * G);
    assert!((relative(&band["low"]) - (0.3 - half)).abs() < 1e-12);
    assert!((relative(&band["high"]) - (0.3 + half)).abs() < 1e-12);
    let f = write(dir.path(), "bent.toml", &tube(-3.0));
    let r = cannula(["solve", f.to_str().unwrap()]);
    assert!(!r.ok);
    assert!(
        r.stderr.contains("bent.toml")
            && r.stderr.contains("tubes[1]")
            && r.stderr.contains("`segments`"),
        "{}",
        r.stderr
    );
}

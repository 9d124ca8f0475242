//! Issue 25's repro inputs (tests/data/repro, copied from `../shared/repro`, section "Found
//! 2026-12-21") and the bounds they asked for (docs/limits.md): loads refused up front or
//! stopped within a bounded work, the input's size and values, the tube count, snaps found
//! at coarse steps, an optimisation whose plan baseline snaps, the loaded model at zero load.

use std::path::PathBuf;

use cannula::ftl::run::{run_deployment, DeploymentError, Snap};
use cannula::io::{load, parse_str, Format, InputError, InputFile};
use cannula::mechanics::loaded::LoadedSolver;
use cannula::mechanics::LoadStop;
use cannula::model::{limits, Loads};
use cannula::study::optimize::{optimize, OptimizeSettings, Origin};
use cannula::study::plan;
use cannula::{
    Configuration, Deployment, Model, ModelError, Robot, SolveError, SolverOptions, Tube, Waypoint,
};

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

fn open(name: &str) -> InputFile {
    load(&data(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn repro(name: &str) -> InputFile {
    open(&format!("repro/{name}"))
}

fn loads_of(f: &InputFile) -> Loads {
    match &f.model {
        Model::Loaded(loads) => loads.clone(),
        other => panic!("not the loaded model: {other:?}"),
    }
}

fn solve_loaded(
    robot: &Robot,
    config: &Configuration,
    loads: Loads,
) -> Result<cannula::mechanics::loaded::LoadedSolution, SolveError> {
    LoadedSolver::new(SolverOptions::default(), loads)?.solve(robot, config)
}

/// ∫₀ᶜ (c − s)^p / EI(s) ds, EI(s) the summed bending stiffness of the tubes whose
/// extension is beyond s, by the midpoint rule on 10 000 pieces between each two tube ends
/// (exact for p ≤ 1; independent of the library's closed form).
fn moment_integral(robot: &Robot, extension: &[f64], c: f64, p: i32) -> f64 {
    let mut ends: Vec<f64> = extension
        .iter()
        .map(|e| e.min(c))
        .filter(|&e| e > 0.0)
        .collect();
    ends.push(0.0);
    ends.sort_by(f64::total_cmp);
    ends.dedup();
    let n = 10_000;
    ends.windows(2)
        .map(|w| {
            let h = (w[1] - w[0]) / f64::from(n);
            (0..n)
                .map(|i| {
                    let s = w[0] + (f64::from(i) + 0.5) * h;
                    let ei: f64 = robot
                        .tubes()
                        .iter()
                        .zip(extension)
                        .filter(|(_, &e)| e > s)
                        .map(|(t, _)| t.bending_stiffness)
                        .sum();
                    (c - s).powi(p) / ei * h
                })
                .sum::<f64>()
        })
        .sum()
}

fn assert_close(got: f64, want: f64, rel: f64, what: &str) {
    assert!(
        (got - want).abs() <= rel * want.abs(),
        "{what}: {got:e}, expected {want:e}"
    );
}

#[test]
fn a_huge_tip_force_is_refused_by_its_bending_number_before_any_work() {
    // loads_huge_tip_force.toml: 1e9 N never finished; 1e6 N took 4.6 s to fail.
    let f = repro("loads_huge_tip_force.toml");
    let config = f.configuration.clone().unwrap();
    let l = config.robot_length();
    let per_newton = moment_integral(&f.robot, &config.extension, l, 1);
    for force in [1e6, 1e9, 1e15, 1e300] {
        let mut loads = loads_of(&f);
        loads.tip_force.x = force;
        match solve_loaded(&f.robot, &config, loads) {
            Err(SolveError::Model(ModelError::LoadTooLarge {
                key,
                number,
                total,
                limit,
            })) => {
                assert_eq!(key, "loads.tip_force");
                // Two tubes of EI = 1 N·m² out 0.1 m: Θ = F L²/(2·2EI).
                assert_close(number, force * per_newton, 1e-12, "Θ");
                assert_close(number, force * 0.1 * 0.1 / 4.0, 1e-9, "F L²/2ΣEI");
                assert_eq!(total, number);
                assert_eq!(limit, limits::max_load_angle());
            }
            other => panic!("{force} N: {other:?}"),
        }
    }
    // The bound is the bending number itself: just below it the solve is tried (and
    // ends, converged or not), just above it is refused.
    for (fraction, refused) in [(0.999, false), (1.001, true)] {
        let mut loads = loads_of(&f);
        loads.tip_force.x = fraction * limits::max_load_angle() / per_newton;
        let r = solve_loaded(&f.robot, &config, loads);
        let was_refused = matches!(r, Err(SolveError::Model(ModelError::LoadTooLarge { .. })));
        assert_eq!(was_refused, refused, "{fraction}: {r:?}");
    }
}

#[test]
fn a_thin_tube_under_a_moderate_load_is_refused_naming_the_larger_load() {
    // loads_thin_tube_slow_failure.toml: a 52-µm inner tube under 0.014 N and 1.7 mN·m
    // took 78 s to fail.
    let f = repro("loads_thin_tube_slow_failure.toml");
    let config = f.configuration.clone().unwrap();
    let loads = loads_of(&f);
    let (robot, e) = (&f.robot, &config.extension);
    let l = config.robot_length();
    let moment = loads.tip_moment.norm() * moment_integral(robot, e, l, 0);
    let force = loads.tip_force.norm() * moment_integral(robot, e, l, 1);
    match solve_loaded(robot, &config, loads) {
        Err(SolveError::Model(ModelError::LoadTooLarge {
            key, number, total, ..
        })) => {
            assert_eq!(key, "loads.tip_moment");
            assert_close(number, moment, 1e-12, "M ∫ ds/EI");
            assert_close(total, moment + force, 1e-12, "Θ of both loads");
            assert!(total > limits::max_load_angle());
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_load_under_the_bound_that_cannot_be_followed_stops_when_the_work_is_spent() {
    // The same thin tube with its loads × 0.045 (Θ ≈ 550 rad, under the bound): tried, and
    // stopped by the work bound, even with Newton's iterations unbounded.
    let f = open("loads_work_bound.toml");
    let config = f.configuration.clone().unwrap();
    let loads = loads_of(&f);
    let theta: f64 = loads
        .bending_numbers(&f.robot, &config.extension)
        .iter()
        .map(|n| n.1)
        .sum();
    assert!(
        theta < limits::max_load_angle() && theta > 500.0,
        "Θ = {theta}"
    );
    for max_iterations in [30, 1_000_000] {
        let options = SolverOptions {
            max_iterations,
            ..SolverOptions::default()
        };
        let r = LoadedSolver::new(options, loads.clone())
            .unwrap()
            .solve(&f.robot, &config);
        match r {
            Err(SolveError::LoadRampStopped {
                reached,
                residual,
                stages,
                stop: LoadStop::Work { limit },
                ..
            }) => {
                assert_eq!(limit, limits::MAX_LOAD_WORK);
                assert!((0.0..1.0).contains(&reached), "μ = {reached}");
                assert!(residual.is_finite() && residual > 0.0);
                assert!(stages <= limits::MAX_LOAD_STAGES);
            }
            other => panic!("max_iterations {max_iterations}: {other:?}"),
        }
    }
}

#[test]
fn huge_gravity_is_refused_at_its_step_before_the_deployment_is_solved() {
    // loads_huge_gravity_slow_failure.toml: 1.3e5 m/s² took 49 s to fail at step 7.
    let f = repro("loads_huge_gravity_slow_failure.toml");
    let d = f.deployment.clone().unwrap();
    match run_deployment(&f.robot, &d, &f.model, &SolverOptions::default()) {
        Err(DeploymentError::Step {
            step,
            steps,
            source:
                SolveError::LoadTooMuchWork {
                    key,
                    steps: s,
                    limit,
                    ..
                },
            ..
        }) => {
            assert_eq!((step, steps), (7, d.steps));
            assert_eq!(key, "loads.gravity");
            assert!(s > limit as f64 && limit == limits::MAX_INTEGRATION_STEPS);
        }
        other => panic!("{:?}", other.map(|r| r.snaps)),
    }
}

#[test]
fn a_deployment_is_refused_at_its_first_step_past_a_bound_before_any_step_is_solved() {
    // From loads_work_bound.toml's configuration (tried, and stopped by the work bound after
    // about two seconds) the inner tube comes out further, until its loads' bending number
    // passes the bound at step 3: the deployment is refused naming step 3, and step 1 is
    // never tried.
    let f = open("loads_work_bound.toml");
    let start = f.configuration.clone().unwrap();
    let mut end = start.clone();
    end.extension[0] = f.robot.tubes()[0].length;
    let d = Deployment {
        steps: 10,
        samples: 10,
        waypoints: vec![
            Waypoint {
                t: 0.0,
                configuration: start,
            },
            Waypoint {
                t: 1.0,
                configuration: end,
            },
        ],
    };
    match run_deployment(&f.robot, &d, &f.model, &SolverOptions::default()) {
        Err(DeploymentError::Step {
            step,
            source: SolveError::Model(ModelError::LoadTooLarge { key, .. }),
            ..
        }) => assert_eq!((step, key.as_str()), (3, "loads.tip_moment")),
        other => panic!("{:?}", other.map(|r| r.snaps)),
    }
}

/// The snaps of `file` at `steps` steps.
fn snaps_at(file: &InputFile, steps: usize) -> (Vec<Snap>, Vec<usize>) {
    let mut d = file.deployment.clone().unwrap();
    d.steps = steps;
    let run = run_deployment(&file.robot, &d, &file.model, &SolverOptions::default()).unwrap();
    (run.snaps, run.unresolved_steps)
}

/// Every snap of `fine` is found in `coarse` in the same place (their intervals within
/// `slack` of each other), and `coarse` finds no other.
fn same_snaps(coarse: &[Snap], fine: &[Snap], slack: f64, what: &str) {
    let near = |a: &Snap, b: &Snap| {
        a.between[0] <= b.between[1] + slack && b.between[0] <= a.between[1] + slack
    };
    let times = |s: &[Snap]| s.iter().map(|s| s.between).collect::<Vec<_>>();
    assert_eq!(
        coarse.len(),
        fine.len(),
        "{what}: {:?} against {:?}",
        times(coarse),
        times(fine)
    );
    for s in fine {
        assert!(
            coarse.iter().any(|c| near(c, s) && c.resolved),
            "{what}: the snap in {:?} is missed ({:?})",
            s.between,
            times(coarse)
        );
    }
}

#[test]
fn coarse_steps_find_the_snaps_of_fine_steps() {
    // ftl_coarse_snap_missed_2.toml: at 6 steps "snaps: none" where 120 steps found 2.
    let f = repro("ftl_coarse_snap_missed_2.toml");
    let (fine, _) = snaps_at(&f, 240);
    assert_eq!(fine.len(), 3, "{fine:?}");
    assert!(fine.iter().all(|s| s.resolved && s.located_jump > 0.25));
    for steps in [6, 12, 120] {
        let (coarse, _) = snaps_at(&f, steps);
        same_snaps(&coarse, &fine, 1e-3, &format!("{steps} steps"));
    }
    // ftl_coarse_snap_missed.toml: 3 snaps at 5 steps, 4 at 50 and 500.
    let f = repro("ftl_coarse_snap_missed.toml");
    let (fine, _) = snaps_at(&f, 50);
    assert!(!fine.is_empty());
    for steps in [5, 10] {
        let (coarse, _) = snaps_at(&f, steps);
        same_snaps(&coarse, &fine, 1e-3, &format!("{steps} steps"));
    }
}

#[test]
fn a_step_grid_too_coarse_to_rule_snaps_out_says_so() {
    // At 6 steps the rotations of ftl_coarse_snap_missed_2.toml move several radians per
    // step: those steps are unresolved (never "snaps: none" for them).
    let f = repro("ftl_coarse_snap_missed_2.toml");
    let (_, unresolved) = snaps_at(&f, 6);
    assert!(!unresolved.is_empty());
    // A slow deployment of the paper pair moves its inputs little per step: resolved.
    let paper = cannula::io::load(&PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/paper-pair.toml"
    )))
    .unwrap();
    let (snaps, unresolved) = snaps_at(&paper, 200);
    assert!(snaps.is_empty() && unresolved.is_empty(), "{unresolved:?}");
}

fn small(steps: usize, samples: usize, knots: usize, budget: usize, seed: u64) -> OptimizeSettings {
    OptimizeSettings {
        knots,
        budget,
        seed,
        steps,
        samples,
        ..OptimizeSettings::default()
    }
}

#[test]
fn an_excluded_plan_baseline_says_that_it_snaps_and_where() {
    let f = open("optimize_plan_snaps.toml");
    let target = f.configuration.clone().unwrap();
    let o = SolverOptions::default();
    let r = optimize(&f.robot, &target, &small(12, 30, 1, 6, 1), &f.model, &o).unwrap();
    let p = plan(&f.robot, &target, 12, 30, &f.model, &o).unwrap();
    let snaps = &p.report.run.snaps;
    assert!(!snaps.is_empty() && snaps.iter().all(|s| s.resolved));
    let why = r.baseline.plan_excluded.as_deref().expect("plan_excluded");
    let at = 0.5 * (snaps[0].between[0] + snaps[0].between[1]);
    assert_eq!(why, format!("snaps at t = {at:.4}"));
    // The plan's E is still given, and the result may be worse than it (it is here); it is
    // never worse than a baseline that is a candidate.
    assert_eq!(r.baseline.plan, Some(p.report.error.value));
    assert!(r.ftl_error > p.report.error.value);
    assert_eq!(r.baseline.together_excluded, None);
    assert!(r.ftl_error <= r.baseline.together.unwrap());
    assert!(r.report.run.snaps.is_empty());
    assert_ne!(r.origin, Origin::Plan);
}

#[test]
fn optimize_is_never_worse_than_a_baseline_that_is_a_candidate() {
    // optimize_worse_than_baseline.toml with its command's settings (`--budget 42 --steps 6
    // --samples 52 --knots 3 --seed 939078`): E = 105 mm under a plan of 47.1 mm that
    // snapped, unsaid. The plan of 47.1 mm was a jump the refined steps do not make: it is
    // now a candidate (E = 49.7 mm), and the result is not worse.
    let f = repro("optimize_worse_than_baseline.toml");
    let target = f.configuration.clone().unwrap();
    let o = SolverOptions::default();
    let r = optimize(
        &f.robot,
        &target,
        &small(6, 52, 3, 42, 939078),
        &f.model,
        &o,
    )
    .unwrap();
    for (e, excluded) in [
        (r.baseline.together, &r.baseline.together_excluded),
        (r.baseline.plan, &r.baseline.plan_excluded),
    ] {
        match excluded {
            None => assert!(r.ftl_error <= e.unwrap(), "{} > {e:?}", r.ftl_error),
            Some(why) => assert!(why.starts_with("snaps at t = ") || e.is_none(), "{why}"),
        }
    }
    assert!(r.report.run.snaps.is_empty());
}

/// The loaded model at zero load against the torsion model: the largest distance between
/// their backbones over 1 001 arc lengths (m).
fn zero_load_gap(robot: &Robot, config: &Configuration, o: &SolverOptions) -> f64 {
    let a = LoadedSolver::new(o.clone(), Loads::default())
        .unwrap()
        .solve(robot, config)
        .unwrap();
    let b = cannula::solve(robot, config, o).unwrap();
    assert_eq!(a.length(), b.length());
    (0..=1000)
        .map(|i| {
            let s = a.length() * f64::from(i) / 1000.0;
            (a.position(s) - b.position(s)).norm()
        })
        .fold(0.0, f64::max)
}

#[test]
fn the_loaded_model_at_zero_load_differs_from_the_torsion_model_by_the_grid_alone() {
    // loads_zero_vs_torsion.toml: 1.6e-12 m apart where docs/loads.md said 1e-12 m. The two
    // models integrate different equations on the same grid; their truncation errors differ
    // (docs/loads.md: within 1e-10 m). A grid of half the angle per step brings them
    // within 1e-14 m: the difference is the grid's, not the models'.
    let f = repro("loads_zero_vs_torsion.toml");
    let config = f.configuration.as_ref().unwrap();
    let default = zero_load_gap(&f.robot, config, &SolverOptions::default());
    let finer = SolverOptions {
        max_step_angle: 0.15,
        ..SolverOptions::default()
    };
    let fine = zero_load_gap(&f.robot, config, &finer);
    eprintln!("loads_zero_vs_torsion.toml: {default:.2e} m apart, {fine:.2e} m on the finer grid");
    assert!(default <= 1e-10, "{default:e} m");
    assert!(fine <= 1e-14, "{fine:e} m");
}

fn tube(i: usize) -> Tube {
    let l = 0.5 - 0.05 * i as f64;
    Tube::new(l, 5.0, 1.0 + i as f64, (1.0 + i as f64) / 1.3)
}

#[test]
fn more_tubes_than_the_limit_are_refused_up_front() {
    let six: Vec<Tube> = (0..limits::MAX_TUBES).map(tube).collect();
    assert!(Robot::new(six).is_ok());
    let seven: Vec<Tube> = (0..=limits::MAX_TUBES).map(tube).collect();
    assert_eq!(
        Robot::new(seven).unwrap_err(),
        ModelError::TooManyTubes {
            count: limits::MAX_TUBES + 1,
            limit: limits::MAX_TUBES
        }
    );
    let mut text = String::new();
    for i in 0..300 {
        text += &format!(
            "[[tubes]]\nlength = {}\ncurvature = 5.0\nbending_stiffness = 1.0\n\
             torsional_stiffness = 0.77\n",
            0.5 - 0.001 * f64::from(i)
        );
    }
    let err = parse_str(&text, Format::Toml, "many.toml").unwrap_err();
    let message = err.to_string();
    assert!(
        message.starts_with("many.toml: tubes: 300 tubes are more than the maximum of 6"),
        "{message}"
    );
}

const PAIR: &str = "[[tubes]]\nlength = 0.3\ncurvature = 12.0\nbending_stiffness = 1.0\n\
                    torsional_stiffness = 0.77\n[[tubes]]\nlength = 0.3\ncurvature = 12.0\n\
                    bending_stiffness = 1.0\ntorsional_stiffness = 0.77\n";

/// The pair at `extension`, with `extra` under `[configuration]`.
fn pair_with(extension: &str, extra: &str) -> String {
    format!("{PAIR}[configuration]\nextension = {extension}\nrotation = [0.0, 1.0]\n{extra}")
}

fn numbers(count: usize) -> String {
    let mut s = String::with_capacity(5 * count + 2);
    s.push('[');
    for _ in 0..count {
        s.push_str("1.0, ");
    }
    s.push(']');
    s
}

#[test]
fn an_input_longer_than_the_limit_is_refused_unread() {
    let mut text = pair_with("[0.1, 0.1]", "");
    let pad = limits::MAX_INPUT_BYTES as usize + 1 - text.len();
    text.push_str(&"#".repeat(pad));
    for format in [Format::Toml, Format::Json] {
        match parse_str(&text, format, "big.toml") {
            Err(InputError::TooLarge { file, size, limit }) => {
                assert_eq!(file, "big.toml");
                assert_eq!(size, Some(limits::MAX_INPUT_BYTES + 1));
                assert_eq!(limit, limits::MAX_INPUT_BYTES);
            }
            other => panic!("{format:?}: {:?}", other.map(|_| ())),
        }
    }
    text.pop();
    assert!(parse_str(&text, Format::Toml, "big.toml").is_ok());
}

#[test]
fn an_unknown_key_with_a_huge_array_is_named_and_its_values_not_counted() {
    // The 100 MB input held 20·2²⁰ numbers under an unknown key; 5 million (25 MB,
    // more than the values an input may have) are skipped unbuilt and the key is named.
    let text = pair_with("[0.1, 0.1]", &format!("extra = {}\n", numbers(5_000_000)));
    assert!(text.len() as u64 <= limits::MAX_INPUT_BYTES);
    let message = parse_str(&text, Format::Toml, "extra.toml")
        .unwrap_err()
        .to_string();
    assert!(
        message.starts_with("extra.toml: configuration: unknown key `extra`"),
        "{}",
        &message[..message.len().min(300)]
    );
}

#[test]
fn more_values_than_the_limit_are_refused_before_they_are_built() {
    let count = limits::MAX_INPUT_VALUES + 1;
    let text = pair_with(&numbers(count), "");
    for (format, text) in [
        (Format::Toml, text),
        (
            Format::Json,
            format!(
                "{{\"configuration\": {{\"extension\": {}}}}}",
                numbers(count).replace(", ]", "]")
            ),
        ),
    ] {
        match parse_str(&text, format, "values.toml") {
            Err(InputError::TooManyValues { file, limit }) => {
                assert_eq!(file, "values.toml");
                assert_eq!(limit, limits::MAX_INPUT_VALUES);
            }
            other => panic!("{format:?}: {:?}", other.map(|_| ())),
        }
    }
}

#[test]
fn the_second_scan_finds_the_stable_equilibrium_the_first_misses() {
    // From a cold start Newton lands on an unstable equilibrium; the scan of 64 relative tip
    // angles finds no stable one, the second (1 024) does: it is returned.
    let f = open("unstable_first_scan.toml");
    let config = f.configuration.clone().unwrap();
    let sol = cannula::solve(&f.robot, &config, &SolverOptions::default()).unwrap();
    assert!(sol.stability().stable, "{:?}", sol.stability());
    assert!(sol.stats().restarts > 0);
    // Where no grid finds one, the unstable equilibrium is returned, flagged, with the
    // starts tried.
    let f = open("unstable_only.toml");
    let config = f.configuration.clone().unwrap();
    let sol = cannula::solve(&f.robot, &config, &SolverOptions::default()).unwrap();
    assert!(!sol.stability().stable);
    assert!(sol.stats().restarts > 0);
}

#[test]
fn a_sweep_whose_progress_callback_unwinds_stops_the_jobs_not_yet_begun() {
    // Python's Ctrl-C stops a sweep by unwinding from its progress callback; rayon would run
    // the other jobs to their end (about 40 s for the 4 000 of the Python test). Only the
    // jobs in progress when the callback unwinds may still finish: the jobs done stay within
    // the stop plus one per thread.
    use cannula::study::sweep::{linspace, run_sweep, Sweep};
    use std::sync::atomic::{AtomicUsize, Ordering};
    let f = load(&PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/paper-pair.toml"
    )))
    .unwrap();
    let jobs = 200;
    let sweep = Sweep::new(
        f,
        "configuration.rotation[2]".parse().unwrap(),
        linspace(0.0, 3.0, jobs),
    )
    .unwrap();
    let most = AtomicUsize::new(0);
    let stop = |done: usize, _: usize| {
        most.fetch_max(done, Ordering::Relaxed);
        if done >= 2 {
            std::panic::resume_unwind(Box::new("stop"));
        }
    };
    let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        run_sweep(&sweep, &SolverOptions::default(), &stop)
    }));
    let payload = r.expect_err("the unwind reaches the caller");
    assert_eq!(payload.downcast_ref::<&str>(), Some(&"stop"));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let done = most.into_inner();
    assert!(
        done <= 2 + threads,
        "{done} of {jobs} jobs done after the stop at 2"
    );
}

//! Parameter sweeps: one input of an input file varied over a list of values, each variant
//! evaluated (in parallel) for its follow-the-leader error E or its tip position.
//!
//! A parameter is named by a *path* into the file, spelt as the file's keys are and with
//! indices counted from 1, as everywhere in this project's messages:
//!
//! | path | what it sets |
//! | --- | --- |
//! | `tubes[I].FIELD` | a number of tube I: `length`, `curved_length`, `curvature`, `torsion`, `bending_stiffness`, `torsional_stiffness` |
//! | `tubes[I].segments[K].length` | the length of segment K of tube I (the tube's length follows) |
//! | `tubes[I].segments[K].precurvature[J]` | component J (x, y, z = 1, 2, 3) of segment K's u* |
//! | `tubes[I].profile.arc_length[K]` | σ of sample K of tube I's profile (the last: the tube's length follows) |
//! | `tubes[I].profile.precurvature[K][J]` | component J of sample K's u* |
//! | `tubes[I].key_angle` | the key angle of keyed tube I (rad; the keyed tubes' rotations follow) |
//! | `configuration.KEY[J]` | joint J of the `[configuration]`: `extension`, `rotation`, `actuator_rotation` |
//! | `deployment.waypoints[W].KEY[J]` | joint J of waypoint W of the `[deployment]` (same keys) |
//! | `deployment.waypoints[W].t` | the time of waypoint W |
//! | `loads.KEY[J]` | component J (x, y, z = 1, 2, 3) of a `[loads]` vector: `tip_force`, `tip_moment`, `distributed_force`, `gravity` |
//!
//! A file with non-zero `[loads]` is evaluated with the loaded model (the tip under load, or E
//! of the deployment under load); a load path on a file without `[loads]` starts from zero
//! loads.
//!
//! Leaving an index out sets every one: `tubes.curvature` is the curvature of every tube,
//! `deployment.waypoints.rotation[2]` the rotation of tube 2 in every waypoint (a rotation held
//! fixed through the deployment), `deployment.waypoints[2].extension` the extension of every
//! tube at waypoint 2.
//!
//! Every variant is validated as a loaded file is ([`apply`]); a value that makes the file
//! invalid is an error naming the path, the value and the problem. What is evaluated follows
//! from the path ([`Measure::for_path`]): E (eq. 14) of the deployment for a deployment path, the
//! tip position for a configuration path, and for a tube path E if the file has a
//! `[deployment]`, else the tip position.
//!
//! ```
//! use cannula::study::sweep::{apply, linspace, ParamPath};
//! let text = r#"
//! [[tubes]]
//! length = 0.3
//! curvature = 12
//! bending_stiffness = 1
//! torsional_stiffness = 0.77
//!
//! [configuration]
//! extension = [0.1]
//! rotation = [0.0]
//! "#;
//! let file = cannula::io::parse_str(text, cannula::io::Format::Toml, "robot.toml").unwrap();
//! let path: ParamPath = "configuration.rotation[1]".parse().unwrap();
//! let turned = apply(&file, &path, 1.5).unwrap();
//! assert_eq!(turned.configuration.unwrap().rotation.values(), &[1.5]);
//! // Tube 1 is 0.3 m long: an extension of 0.4 m makes the file invalid.
//! let err = apply(&file, &"configuration.extension[1]".parse().unwrap(), 0.4).unwrap_err();
//! assert!(err.to_string().starts_with("configuration.extension[1] = 0.4: "));
//! assert_eq!(linspace(0.0, 1.0, 5), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
//! ```
//!
//! The module is split by what each part does: `path.rs` (the parameter paths, their text
//! form and the values they cover), `shape.rs` (the paths into segments, profiles and
//! keys), `apply.rs` (a variant of a file, validated), `evaluate.rs`
//! (what is computed for one variant), `run.rs` (sweeps and their parallel run) and
//! `error.rs` (their errors).

mod apply;
mod error;
mod evaluate;
mod path;
mod run;
mod shape;

pub use apply::apply;
pub use error::{EvaluateError, SweepError};
pub use evaluate::{evaluate, Measure, Outcome, SweepPoint};
pub use path::{JointKey, LoadKey, ParamPath, VALID_FORMS};
pub use run::{linspace, run_sweep, run_sweeps, Progress, Sweep};
pub use shape::{follow_keys, ShapeField};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mechanics::SolverOptions;
    use crate::study::Scenario;
    use nalgebra::Vector3;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[test]
    fn paths_round_trip() {
        for p in [
            "tubes[1].curvature",
            "tubes.bending_stiffness",
            "tubes[1].segments[2].precurvature[1]",
            "tubes[1].segments[2].length",
            "tubes.segments.precurvature",
            "tubes[2].profile.arc_length[3]",
            "tubes[2].profile.precurvature[3][2]",
            "tubes[2].profile.precurvature",
            "tubes[1].key_angle",
            "tubes.key_angle",
            "configuration.rotation[2]",
            "configuration.extension",
            "deployment.waypoints[2].rotation[2]",
            "deployment.waypoints.rotation[2]",
            "deployment.waypoints[2].extension",
            "deployment.waypoints[3].t",
        ] {
            let path: ParamPath = p.parse().unwrap();
            assert_eq!(path.to_string(), p);
        }
    }

    #[test]
    fn bad_paths_are_named() {
        for p in [
            "tubes[1].colour",
            "configuration",
            "foo.bar",
            "tubes[0].curvature",
            "tubes[x].curvature",
            "deployment.waypoints.t",
            "deployment.steps",
        ] {
            let e = p.parse::<ParamPath>().unwrap_err().to_string();
            assert!(e.starts_with(p), "{e}");
        }
        let e = "foo".parse::<ParamPath>().unwrap_err().to_string();
        assert!(e.contains("tubes[I].FIELD"), "{e}");
    }

    fn file(deployment: bool) -> Scenario {
        let mut text = String::from(
            "[[tubes]]\nlength = 0.3\ncurvature = 12\nbending_stiffness = 1\n\
             torsional_stiffness = 0.77\n\n[[tubes]]\nlength = 0.3\ncurvature = 12\n\
             bending_stiffness = 1\ntorsional_stiffness = 0.77\n\n[configuration]\n\
             extension = [0.1, 0.1]\nrotation = [0.0, 2.0]\n",
        );
        if deployment {
            text.push_str(
                "\n[deployment]\nsteps = 10\nsamples = 20\n[[deployment.waypoints]]\nt = 0\n\
                 extension = [0, 0]\nrotation = [0, 2.0]\n[[deployment.waypoints]]\nt = 1\n\
                 extension = [0.1, 0.1]\nrotation = [0, 2.0]\n",
            );
        }
        crate::io::parse_str(&text, crate::io::Format::Toml, "f.toml").unwrap()
    }

    #[test]
    fn apply_sets_and_validates() {
        let f = file(true);
        let p: ParamPath = "deployment.waypoints.rotation[2]".parse().unwrap();
        let g = apply(&f, &p, 1.0).unwrap();
        assert_eq!(p.values_in(&g).unwrap(), vec![1.0, 1.0]);
        assert_eq!(g.configuration, f.configuration);

        let p: ParamPath = "tubes.curvature".parse().unwrap();
        let g = apply(&f, &p, 5.0).unwrap();
        assert!(g
            .robot
            .tubes()
            .iter()
            .all(|t| t.precurvature.constant_form().unwrap().curvature == 5.0));

        // A whole-length precurved tube stays so when its length changes.
        let p: ParamPath = "tubes[1].length".parse().unwrap();
        let g = apply(&f, &p, 0.2).unwrap();
        assert_eq!(
            g.robot.tubes()[0]
                .precurvature
                .constant_form()
                .unwrap()
                .curved_length,
            0.2
        );

        // Too short for its extension: the problem and its key are named.
        let p: ParamPath = "tubes[2].length".parse().unwrap();
        let e = apply(&f, &p, 0.05).unwrap_err().to_string();
        assert!(e.starts_with("tubes[2].length = 0.05: "), "{e}");
        assert!(e.contains("configuration.extension[2]"), "{e}");
        let e = apply(&f, &p, -1.0).unwrap_err().to_string();
        assert!(e.contains("must be positive"), "{e}");

        let p: ParamPath = "deployment.waypoints[2].t".parse().unwrap();
        let e = apply(&f, &p, 0.5).unwrap_err().to_string();
        assert!(e.contains("t = 1"), "{e}");

        // Paths that do not fit the file.
        for (path, problem) in [
            ("tubes[3].curvature", "there is no tube 3"),
            ("configuration.actuator_rotation[1]", "gives `rotation`"),
            (
                "deployment.waypoints[5].extension",
                "there is no waypoint 5",
            ),
        ] {
            let p: ParamPath = path.parse().unwrap();
            let e = apply(&f, &p, 0.1).unwrap_err().to_string();
            assert!(e.starts_with(path) && e.contains(problem), "{e}");
        }
        let p: ParamPath = "deployment.waypoints[1].extension".parse().unwrap();
        assert!(Sweep::new(file(false), p, vec![0.0]).is_err());
    }

    #[test]
    fn measures_follow_the_path() {
        let f = file(true);
        let m = |p: &str| Measure::for_path(&f, &p.parse().unwrap()).unwrap();
        assert_eq!(m("tubes.curvature"), Measure::FtlError);
        assert_eq!(m("configuration.rotation[2]"), Measure::TipPosition);
        assert_eq!(m("deployment.waypoints.rotation[2]"), Measure::FtlError);
        let g = file(false);
        let p: ParamPath = "tubes.curvature".parse().unwrap();
        assert_eq!(Measure::for_path(&g, &p).unwrap(), Measure::TipPosition);
    }

    #[test]
    fn sweeps_run_in_order_and_share_points() {
        let f = file(true);
        let a = Sweep::new(
            f.clone(),
            "configuration.rotation[2]".parse().unwrap(),
            linspace(0.0, 3.0, 4),
        )
        .unwrap();
        let b = Sweep::new(
            f,
            "deployment.waypoints.rotation[2]".parse().unwrap(),
            vec![0.0, 2.0, 2.0],
        )
        .unwrap();
        let calls = AtomicUsize::new(0);
        let out = run_sweeps(&[a, b], &SolverOptions::default(), &|_, total| {
            calls.fetch_add(1, Ordering::Relaxed);
            assert_eq!(total, 4 + 2);
        })
        .unwrap();
        // Once at the start, then before and after each of the 6 distinct jobs.
        assert_eq!(calls.load(Ordering::Relaxed), 1 + 2 * 6);
        let tips: Vec<Vector3<f64>> = out[0].iter().map(|p| p.outcome.tip().unwrap()).collect();
        assert_eq!(
            out[0].iter().map(|p| p.value).collect::<Vec<_>>(),
            linspace(0.0, 3.0, 4)
        );
        assert!((tips[0] - tips[3]).norm() > 1e-3);
        let e: Vec<f64> = out[1]
            .iter()
            .map(|p| p.outcome.ftl_error().unwrap())
            .collect();
        assert!(e[0] < 1e-9 && e[1] > 1e-5, "{e:?}");
        assert_eq!(out[1][1], out[1][2]);
    }
}

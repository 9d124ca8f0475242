//! `cannula solve FILE`: the equilibrium shape of the file's `[configuration]`.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use cannula::{solve, Backbone, Solution};
use nalgebra::Matrix3;
use serde_json::{json, Value};

use super::{load_input, tube_label};
use crate::error::CliError;
use crate::output::{ensure_finite, exact, fixed, write_file};

/// Arguments of `cannula solve`.
#[derive(Debug, clap::Args)]
pub struct SolveArgs {
    /// Input file (.toml or .json) with the tubes and a [configuration]
    pub file: PathBuf,
    /// Print the result as JSON (keys of CONVENTIONS.md) instead of a summary
    #[arg(long)]
    pub json: bool,
    /// Number of evenly spaced backbone points, ends included (JSON and CSV)
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub points: usize,
    /// Also write the sampled backbone (s, position, frame) to this CSV file
    #[arg(long, value_name = "OUT.csv")]
    pub csv: Option<PathBuf>,
    #[command(flatten)]
    pub solver: super::SolverArgs,
}

/// The CSV header: arc length, position and the frame R(s) row by row.
pub const CSV_HEADER: &str = "s,x,y,z,r11,r12,r13,r21,r22,r23,r31,r32,r33";

/// Runs `cannula solve`; returns the text for standard output.
pub fn run(args: &SolveArgs) -> Result<String, CliError> {
    if args.points < 2 {
        return Err(CliError::flag(
            "points",
            format!("must be at least 2, got {}", args.points),
        ));
    }
    let options = args.solver.options()?;
    let label = args.file.display().to_string();
    let file = load_input(&args.file)?;
    let config = file.configuration.as_ref().ok_or_else(|| {
        CliError::new(format!(
            "{label}: configuration: missing table `[configuration]` (with `extension` and \
             `rotation` or `actuator_rotation`), which `cannula solve` needs"
        ))
    })?;

    let start = Instant::now();
    let solution = solve(&file.robot, config, &options).map_err(|source| CliError::Solve {
        file: label.clone(),
        source,
    })?;
    let elapsed = start.elapsed();

    let backbone = solution.sample(args.points);
    let frames: Vec<Matrix3<f64>> = match args.csv {
        Some(_) => backbone.s.iter().map(|&s| solution.frame(s)).collect(),
        None => Vec::new(),
    };
    let tip = solution.tip_position();
    let rot = solution.tip_rotation();
    let twist = solution.base_twist();
    let what = format!("{label}: the solution");
    ensure_finite(
        &what,
        tip.iter().chain(rot.iter()).chain(twist.iter().flatten()),
    )?;
    ensure_finite(
        &what,
        backbone
            .s
            .iter()
            .chain(backbone.position.iter().flat_map(|p| p.iter())),
    )?;
    ensure_finite(&what, frames.iter().flat_map(|r| r.iter()))?;

    let text = if args.json {
        let mut s = serde_json::to_string_pretty(&json_report(&solution, &backbone))
            .expect("JSON of finite numbers");
        s.push('\n');
        s
    } else {
        summary(&label, &file, &solution, elapsed)
    };
    if let Some(path) = &args.csv {
        write_file(path, csv(&backbone, &frames).as_bytes())?;
    }
    Ok(text)
}

fn rows(m: &Matrix3<f64>) -> Vec<Vec<f64>> {
    (0..3)
        .map(|i| (0..3).map(|j| m[(i, j)]).collect())
        .collect()
}

fn finite_or_null(x: Option<f64>) -> Value {
    match x {
        Some(v) if v.is_finite() => json!(v),
        _ => Value::Null,
    }
}

/// The `--json` report: the stable keys of CONVENTIONS.md plus `length` and `stats`.
fn json_report(solution: &Solution, backbone: &Backbone) -> Value {
    let tip = solution.tip_position();
    json!({
        "tip_position": [tip.x, tip.y, tip.z],
        "tip_rotation": rows(&solution.tip_rotation()),
        "base_twist": solution.base_twist().into_iter().map(finite_or_null).collect::<Vec<_>>(),
        "backbone": backbone,
        "length": solution.length(),
        "stats": solution.stats(),
    })
}

fn summary(
    label: &str,
    file: &cannula::io::InputFile,
    solution: &Solution,
    elapsed: Duration,
) -> String {
    let mm = |x: f64| fixed(x * 1e3, 6);
    let n = file.robot.len();
    let mut out = String::new();
    let tubes = if n == 1 {
        "1 tube".to_owned()
    } else {
        format!("{n} tubes")
    };
    let _ = writeln!(
        out,
        "{label}: {tubes}, robot length {} mm",
        mm(solution.length())
    );
    let tip = solution.tip_position();
    let _ = writeln!(
        out,
        "tip position (mm):  x = {}, y = {}, z = {}",
        mm(tip.x),
        mm(tip.y),
        mm(tip.z)
    );
    let d = solution.tip_rotation().column(2).into_owned();
    let _ = writeln!(
        out,
        "tip direction:      [{}, {}, {}]",
        fixed(d.x, 9),
        fixed(d.y, 9),
        fixed(d.z, 9)
    );
    let _ = writeln!(out, "base twist u_z(0) (rad/m):");
    let labels: Vec<String> = (0..n)
        .map(|i| format!("{}:", tube_label(file, i)))
        .collect();
    let width = labels.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    for (label, twist) in labels.iter().zip(solution.base_twist()) {
        let value = match twist {
            Some(u) => format!("{:>13}", fixed(u, 9)),
            None => "not present at s = 0 (extension <= 0)".to_owned(),
        };
        let _ = writeln!(out, "  {label:<width$}  {value}");
    }
    let st = solution.stats();
    let mut line = format!(
        "solver: {} Newton iteration{}, residual {:.2e} rad, {} RK steps, {} integration{}",
        st.iterations,
        if st.iterations == 1 { "" } else { "s" },
        st.residual,
        st.steps,
        st.integrations,
        if st.integrations == 1 { "" } else { "s" },
    );
    if st.continuation_stages > 0 {
        let _ = write!(line, ", {} continuation stages", st.continuation_stages);
    }
    let _ = writeln!(out, "{line}, {:.3} ms", elapsed.as_secs_f64() * 1e3);
    out
}

fn csv(backbone: &Backbone, frames: &[Matrix3<f64>]) -> String {
    let mut out = String::with_capacity(256 * backbone.s.len());
    out.push_str(CSV_HEADER);
    out.push('\n');
    for ((s, p), r) in backbone.s.iter().zip(&backbone.position).zip(frames) {
        let mut fields = vec![exact(*s), exact(p.x), exact(p.y), exact(p.z)];
        for i in 0..3 {
            for j in 0..3 {
                fields.push(exact(r[(i, j)]));
            }
        }
        out.push_str(&fields.join(","));
        out.push('\n');
    }
    out
}

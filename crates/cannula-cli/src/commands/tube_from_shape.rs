//! `cannula tube-from-shape POINTS.csv --length L …`: the `[[tubes]]` table, with a
//! `[tubes.profile]`, of a tube whose free centreline was measured (docs/tube-from-shape.md).
//! The fit is the library's (`cannula::study::fit`); this file reads the CSV, resolves the
//! stiffness flags, writes the TOML and tells the residual on standard error.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use cannula::io::to_toml_string;
use cannula::model::{Precurvature, StiffnessError, StiffnessKeys};
use cannula::study::fit::{fit_profile, FitError, FitOptions, ProfileFit, Smoothing};
use cannula::{Robot, Tube};
use nalgebra::Vector3;

use crate::error::CliError;
use crate::output::{ensure_finite, reading_length, write_file};

/// Arguments of `cannula tube-from-shape`.
#[derive(Debug, clap::Args)]
pub struct TubeFromShapeArgs {
    /// CSV file of the measured centreline of the free tube, from its proximal end: a header
    /// `x,y,z` and one row per point, in metres, in any frame
    pub points: PathBuf,
    /// The tube's length L (m)
    #[arg(long, value_name = "L", allow_negative_numbers = true)]
    pub length: f64,
    /// Bending stiffness EI (N·m²)
    #[arg(long, value_name = "EI", allow_negative_numbers = true)]
    pub bending_stiffness: Option<f64>,
    /// Torsional stiffness GJ (N·m²)
    #[arg(long, value_name = "GJ", allow_negative_numbers = true)]
    pub torsional_stiffness: Option<f64>,
    /// Young's modulus E (Pa), instead of the stiffnesses
    #[arg(long, value_name = "E", allow_negative_numbers = true)]
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio ν, with --youngs-modulus
    #[arg(long, value_name = "NU", allow_negative_numbers = true)]
    pub poisson_ratio: Option<f64>,
    /// Shear modulus G (Pa), with --youngs-modulus instead of --poisson-ratio
    #[arg(long, value_name = "G", allow_negative_numbers = true)]
    pub shear_modulus: Option<f64>,
    /// Outer diameter (m)
    #[arg(long, value_name = "OD", allow_negative_numbers = true)]
    pub outer_diameter: Option<f64>,
    /// Inner diameter (m)
    #[arg(long, value_name = "ID", allow_negative_numbers = true)]
    pub inner_diameter: Option<f64>,
    /// The tube's name in the written table
    #[arg(long)]
    pub name: Option<String>,
    /// Smoothing length S (m): wiggles of the points shorter than about S are taken as noise
    /// (one of wavenumber 1/S is halved); `auto` chooses S by generalised cross-validation
    /// [default: auto]
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub smoothing: Option<String>,
    /// Write the TOML here (`-`: standard output) [default: standard output]
    #[arg(short = 'o', long = "output", value_name = "OUT.toml")]
    pub output: Option<PathBuf>,
}

/// Fewest points beyond the fit's effective parameters (n − tr H) for its noise estimate
/// to be told.
const MIN_FREE: f64 = 3.0;

/// The points of a CSV file and, for each, its line number in the file.
struct Points {
    points: Vec<Vector3<f64>>,
    lines: Vec<usize>,
}

/// Runs `cannula tube-from-shape`: writes the TOML, tells the fit on standard error, and
/// returns nothing for standard output.
pub fn run(args: &TubeFromShapeArgs) -> Result<String, CliError> {
    let label = args.points.display().to_string();
    let stiffness = stiffness_keys(args).resolve().map_err(stiffness_error)?;
    let smoothing = smoothing(args.smoothing.as_deref())?;
    if !(args.length > 0.0 && args.length.is_finite()) {
        return Err(CliError::flag(
            "length",
            format!("must be a positive finite number (m), got {}", args.length),
        ));
    }
    let points = read_points(&args.points, &label)?;
    let options = FitOptions {
        length: args.length,
        smoothing,
    };
    let fit = fit_profile(&points.points, &options).map_err(|e| fit_error(&label, &points, e))?;
    let r = &fit.residual;
    ensure_finite(
        &format!("{label}: the fit's residual"),
        [
            &r.rms,
            &r.max,
            &fit.smoothing,
            &fit.measured_length,
            &fit.noise,
        ],
    )?;
    let mut tube = Tube::with_stiffness(
        args.length,
        Precurvature::Profile(fit.profile.clone()),
        &stiffness,
    );
    tube.name = args.name.clone();
    let robot = Robot::new(vec![tube])
        .map_err(|e| CliError::new(format!("{label}: the fitted tube is not valid: {e}")))?;
    let toml = format!(
        "{}{}",
        header(&label, &points, &fit),
        to_toml_string(&robot, None, None)
    );
    let out = args.output.clone().unwrap_or_else(|| PathBuf::from("-"));
    write_file(&out, toml.as_bytes())?;
    eprint!("{}", summary(&label, &points, &fit, &out));
    Ok(String::new())
}

fn stiffness_keys(args: &TubeFromShapeArgs) -> StiffnessKeys {
    StiffnessKeys {
        bending_stiffness: args.bending_stiffness,
        torsional_stiffness: args.torsional_stiffness,
        youngs_modulus: args.youngs_modulus,
        poisson_ratio: args.poisson_ratio,
        shear_modulus: args.shear_modulus,
        outer_diameter: args.outer_diameter,
        inner_diameter: args.inner_diameter,
    }
}

/// The library's message about stiffness keys, with the keys written as this command's flags.
fn stiffness_error(e: StiffnessError) -> CliError {
    let flag = |key: &str| format!("--{}", key.replace('_', "-"));
    let mut message = e.to_string().replace("missing key ", "missing ");
    for key in [
        "bending_stiffness",
        "torsional_stiffness",
        "youngs_modulus",
        "poisson_ratio",
        "shear_modulus",
        "outer_diameter",
        "inner_diameter",
    ] {
        message = message.replace(&format!("`{key}`"), &format!("`{}`", flag(key)));
    }
    match e.key() {
        Some(key) => CliError::flag(key.replace('_', "-"), message),
        None => CliError::new(message),
    }
}

/// `--smoothing`: `auto` (the default) or a length ≥ 0 (m).
fn smoothing(flag: Option<&str>) -> Result<Smoothing, CliError> {
    let text = match flag.map(str::trim) {
        None => return Ok(Smoothing::Auto),
        Some(t) if t.eq_ignore_ascii_case("auto") => return Ok(Smoothing::Auto),
        Some(t) => t,
    };
    match text.parse::<f64>() {
        Ok(s) if s >= 0.0 && s.is_finite() => Ok(Smoothing::Length(s)),
        _ => Err(CliError::flag(
            "smoothing",
            format!("must be `auto` or a finite length ≥ 0 (m), got `{text}`"),
        )),
    }
}

/// Reads the CSV: a header `x,y,z`, then rows of three numbers (blank lines skipped, fields
/// trimmed). Three numeric fields need no quoting, so the lines are split at commas.
fn read_points(path: &Path, label: &str) -> Result<Points, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::new(format!("{label}: cannot read the file: {e}")))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(&text);
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty());
    let at =
        |line: usize, problem: String| CliError::new(format!("{label}: line {line}: {problem}"));
    match lines.next() {
        None => {
            return Err(CliError::new(format!(
                "{label}: the file is empty; expected a header `x,y,z` and rows of points"
            )))
        }
        Some((line, header)) => {
            let fields: Vec<String> = header
                .split(',')
                .map(|f| f.trim().to_ascii_lowercase())
                .collect();
            if fields != ["x", "y", "z"] {
                return Err(at(
                    line,
                    format!("the header must be `x,y,z`, got `{header}`"),
                ));
            }
        }
    }
    let mut points = Points {
        points: Vec::new(),
        lines: Vec::new(),
    };
    for (line, row) in lines {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != 3 {
            return Err(at(
                line,
                format!(
                    "point {}: has {} fields, expected 3 (x,y,z)",
                    points.points.len() + 1,
                    fields.len()
                ),
            ));
        }
        let mut p = Vector3::zeros();
        for (i, field) in fields.iter().enumerate() {
            p[i] = field.parse::<f64>().map_err(|_| {
                at(
                    line,
                    format!(
                        "point {}: `{}` is not a number: `{field}`",
                        points.points.len() + 1,
                        ["x", "y", "z"][i]
                    ),
                )
            })?;
        }
        points.points.push(p);
        points.lines.push(line);
    }
    Ok(points)
}

/// A fit error, with the file and, for an error about one point, its line.
fn fit_error(label: &str, points: &Points, e: FitError) -> CliError {
    match e.point().and_then(|i| points.lines.get(i)) {
        Some(line) => CliError::new(format!("{label}: line {line}: {e}")),
        None => CliError::new(format!("{label}: {e}")),
    }
}

/// The comment lines that open the written file.
/// A positive `x` to read: two decimals from 0.01 up, else with an exponent.
fn reading_number(x: f64) -> String {
    if x >= 0.01 {
        format!("{x:.2}")
    } else {
        format!("{x:.1e}")
    }
}

fn header(label: &str, points: &Points, fit: &ProfileFit) -> String {
    let clean = |s: &str| s.replace(|c: char| c.is_control(), " ");
    let mut out = String::new();
    let _ = writeln!(
        out,
        "# Fitted by `cannula tube-from-shape` from {} ({} points)",
        clean(label),
        points.points.len()
    );
    let _ = writeln!(
        out,
        "# smoothing S = {}{}; {} profile samples; residual RMS {}, max {}",
        reading_length(fit.smoothing),
        if fit.automatic { " (automatic)" } else { "" },
        fit.profile.arc_length.len(),
        reading_length(fit.residual.rms),
        reading_length(fit.residual.max)
    );
    out
}

/// What goes to standard error: warnings, the fit and its residual, where the file went.
fn summary(label: &str, points: &Points, fit: &ProfileFit, out: &Path) -> String {
    let mut s = String::new();
    for w in &fit.warnings {
        let _ = writeln!(s, "warning: {label}: {w}");
    }
    let _ = writeln!(
        s,
        "{label}: {} points, fitted centreline {} long",
        points.points.len(),
        reading_length(fit.measured_length)
    );
    let _ = writeln!(
        s,
        "smoothing S = {} ({}), {:.1} effective parameters per coordinate; {} profile samples",
        reading_length(fit.smoothing),
        if fit.automatic {
            "chosen by generalised cross-validation"
        } else {
            "given"
        },
        fit.effective_parameters,
        fit.profile.arc_length.len()
    );
    let worst = fit.residual.worst;
    let _ = writeln!(
        s,
        "residual: RMS {}, max {} (point {}, line {}) from the free shape, after the best rigid \
         alignment",
        reading_length(fit.residual.rms),
        reading_length(fit.residual.max),
        worst + 1,
        points.lines.get(worst).copied().unwrap_or(0)
    );
    s.push_str(&noise_line(points.points.len(), fit));
    let _ = writeln!(s, "wrote {}", crate::destination::shown(out));
    s
}

/// The line on the points' noise and the noise it leaves in u* (eq. F7), or that there are
/// too few points to tell it.
fn noise_line(n: usize, fit: &ProfileFit) -> String {
    let free = n as f64 - fit.effective_parameters;
    let mut s = String::new();
    if free < MIN_FREE {
        let _ = writeln!(
            s,
            "noise of the points: not estimated ({free:.1} points beyond the fit's parameters)"
        );
    } else {
        let _ = write!(
            s,
            "noise of the points: {} per coordinate (estimated from the residual)",
            reading_length(fit.noise)
        );
        match fit.precurvature_noise {
            Some(u) => {
                let _ = writeln!(
                    s,
                    "; it leaves about {} 1/m (RMS) of noise in u*_x, u*_y, more within S of \
                     the ends (docs/tube-from-shape.md)",
                    reading_number(u)
                );
            }
            None => {
                let _ = writeln!(s);
            }
        }
    }
    s
}

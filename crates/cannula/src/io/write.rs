//! Writing input files: TOML with numbers that read back exactly.

use crate::mechanics::Model;
use nalgebra::Vector3;

use crate::model::{
    Configuration, Deployment, Friction, Loads, Precurvature, Robot, Tube, TubeField,
};

fn toml_float(x: f64) -> String {
    toml::Value::Float(x).to_string()
}

fn toml_floats(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|&x| toml_float(x)).collect();
    format!("[{}]", items.join(", "))
}

fn toml_vector(v: &Vector3<f64>) -> String {
    toml_floats(v.as_slice())
}

/// `keyed` and `key_angle` of a keyed tube.
fn write_key(out: &mut String, t: &Tube) {
    if let Some(angle) = t.key {
        out.push_str(&format!(
            "keyed = true\nkey_angle = {}\n",
            toml_float(angle)
        ));
    }
}

/// The `[[tubes.segments]]` or `[tubes.profile]` of a tube not of the constant form (whose
/// keys [`TubeField`] writes).
fn write_precurvature(out: &mut String, p: &Precurvature) {
    match p {
        Precurvature::Segments(segments) => {
            for s in segments {
                out.push_str(&format!(
                    "\n[[tubes.segments]]\nlength = {}\nprecurvature = {}\n",
                    toml_float(s.length),
                    toml_vector(&s.precurvature)
                ));
            }
        }
        Precurvature::Profile(profile) => {
            let rows: Vec<String> = profile.precurvature.iter().map(toml_vector).collect();
            out.push_str(&format!(
                "\n[tubes.profile]\narc_length = {}\nprecurvature = [{}]\n",
                toml_floats(&profile.arc_length),
                rows.join(", ")
            ));
        }
        _ => {}
    }
}

fn write_joints(out: &mut String, c: &Configuration) {
    out.push_str(&format!("extension = {}\n", toml_floats(&c.extension)));
    out.push_str(&format!(
        "{} = {}\n",
        c.rotation.key(),
        toml_floats(c.rotation.values())
    ));
}

/// The TOML input file (the keys of docs/file-format.md) of a robot and, optionally, a configuration and a
/// deployment. Stiffness is written directly (`bending_stiffness`, `torsional_stiffness`),
/// with the diameters when known; numbers are written so that they read back exactly, so
/// `parse_str(&to_toml_string(r, c, d), Format::Toml, _)` gives back `r`, `c` and `d`.
pub fn to_toml_string(
    robot: &Robot,
    configuration: Option<&Configuration>,
    deployment: Option<&Deployment>,
) -> String {
    let mut out = String::from("# cannula input file; tubes innermost first, SI units\n");
    for t in robot.tubes() {
        out.push_str("\n[[tubes]]\n");
        if let Some(name) = &t.name {
            out.push_str(&format!("name = {}\n", toml::Value::String(name.clone())));
        }
        for field in TubeField::ALL {
            if let Some(x) = field.get(t) {
                out.push_str(&format!("{} = {}\n", field.key(), toml_float(x)));
            }
        }
        write_key(&mut out, t);
        write_precurvature(&mut out, &t.precurvature);
    }
    if let Some(c) = configuration {
        out.push_str("\n[configuration]\n");
        write_joints(&mut out, c);
    }
    if let Some(d) = deployment {
        out.push_str(&format!(
            "\n[deployment]\nsteps = {}\nsamples = {}\n",
            d.steps, d.samples
        ));
        for w in &d.waypoints {
            out.push_str(&format!(
                "\n[[deployment.waypoints]]\nt = {}\n",
                toml_float(w.t)
            ));
            write_joints(&mut out, &w.configuration);
        }
    }
    out
}

/// The `[loads]` table of `loads` in the file format (numbers written to read back exactly),
/// to append to [`to_toml_string`]'s text; empty when every load is zero.
pub fn loads_to_toml_string(loads: &Loads) -> String {
    if loads.is_zero() {
        return String::new();
    }
    let vector = |v: &nalgebra::Vector3<f64>| {
        format!(
            "[{}, {}, {}]",
            toml_float(v.x),
            toml_float(v.y),
            toml_float(v.z)
        )
    };
    let mut out = String::from("\n[loads]\n");
    let zero = nalgebra::Vector3::zeros();
    for (key, v) in [
        ("tip_force", &loads.tip_force),
        ("tip_moment", &loads.tip_moment),
        ("distributed_force", &loads.distributed_force),
        ("gravity", &loads.gravity),
    ] {
        if *v != zero {
            out.push_str(&format!("{key} = {}\n", vector(v)));
        }
    }
    for p in &loads.point_forces {
        out.push_str(&format!(
            "\n[[loads.point_forces]]\ns = {}\nforce = {}\n",
            toml_float(p.s),
            vector(&p.force)
        ));
    }
    out
}

/// The `[friction]` table of `friction` in the file format (numbers written to read back
/// exactly), to append to [`to_toml_string`]'s text; empty when there is no friction.
pub fn friction_to_toml_string(friction: &Friction) -> String {
    if friction.is_zero() {
        return String::new();
    }
    format!(
        "\n[friction]\ntorque_per_length = {}\nmoment_jump_coefficient = {}\ninitial = \"{}\"\n",
        toml_float(friction.torque_per_length),
        toml_float(friction.moment_jump_coefficient),
        friction.initial.key()
    )
}

/// The input file a command writes for a deployment it found (`plan`, `optimize`), for
/// `cannula ftl`: `comments` as `# …` lines ([`crate::io::text::commented`]), then the tubes,
/// `target` as `[configuration]`, `deployment` and the model's table (`[loads]` or
/// `[friction]`), so that the file analyses as reported.
pub fn deployment_file(
    comments: &[String],
    robot: &Robot,
    model: &Model,
    target: &Configuration,
    deployment: &Deployment,
) -> String {
    let mut body = to_toml_string(robot, Some(target), Some(deployment));
    body.push_str(&model_to_toml_string(model));
    crate::io::text::commented(comments, &body)
}

/// The tables of `model` in the file format (`[loads]` for the loaded model, `[friction]`
/// for the friction model; nothing for the torsion model), to append to [`to_toml_string`]'s
/// text: every file a command writes for a robot keeps the model it was given.
pub fn model_to_toml_string(model: &Model) -> String {
    match model {
        Model::Loaded(loads) => loads_to_toml_string(loads),
        Model::Friction(friction) => friction_to_toml_string(friction),
        _ => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_written_as_toml_floats() {
        assert_eq!(toml_float(1.0), "1.0");
        assert_eq!(toml_float(0.3), "0.3");
        let tiny = toml_float(1e-300);
        assert_eq!(tiny.parse::<f64>().unwrap(), 1e-300);
    }
}

//! One `[[tubes]]` (or `[[catalog]]`) table: geometry, precurvature and stiffness, given
//! directly or from the material and cross-section.

use crate::io::error::InputError;
use crate::io::tree::Node;
use crate::io::walker::{kind, Table, Walker};
use crate::model::{Precurvature, Profile, Segment, Stiffness, StiffnessKeys, Tube, TubeField};

impl Walker<'_> {
    pub(crate) fn tube(&self, node: &Node, index: usize) -> Result<Tube, InputError> {
        self.tube_in(node, "tubes", index)
    }

    /// Tube `index` (0-based) of the array of tables `section` (`tubes`, or a design task's
    /// `catalog`), with the keys of `[[tubes]]`.
    pub(crate) fn tube_in(
        &self,
        node: &Node,
        section: &str,
        index: usize,
    ) -> Result<Tube, InputError> {
        let t = self.table(
            node,
            format!("{section}[{}]", index + 1),
            &format!("a table ([[{section}]])"),
        )?;
        self.check_keys(&t, &TubeField::input_keys())?;
        let name = match t.get("name") {
            None => None,
            Some(Node::Str(s)) => Some(s.clone()),
            Some(other) => {
                return Err(self.invalid(
                    t.key("name"),
                    format!("must be a string, got {}", kind(other)),
                ))
            }
        };
        let length = self.req_number(&t, "length")?;
        let precurvature = self.precurvature(&t, length)?;
        let stiffness = self.stiffness(&t)?;
        let mut tube = Tube::with_stiffness(length, precurvature, &stiffness);
        tube.name = name;
        tube.density = self.opt_number(&t, "density")?;
        tube.key = self.key(&t)?;
        Ok(tube)
    }

    /// The tube's precurvature in exactly one of its three forms (docs/tubes.md): the
    /// constant form (`curvature`, optional `curved_length` and `torsion`),
    /// `[[tubes.segments]]` or `[tubes.profile]`.
    fn precurvature(&self, t: &Table, length: f64) -> Result<Precurvature, InputError> {
        let given: Vec<&str> = ["curvature", "segments", "profile"]
            .into_iter()
            .filter(|k| t.get(k).is_some())
            .collect();
        if given.len() > 1 {
            return Err(self.invalid(
                t.path.clone(),
                format!(
                    "give the precurvature in one form only: `curvature` (with `curved_length`, \
                     `torsion`), `[[{0}.segments]]` or `[{0}.profile]`; found `{1}` and `{2}`",
                    t.path, given[0], given[1]
                ),
            ));
        }
        match given.first().copied() {
            Some("segments") | Some("profile") => {
                for key in ["curved_length", "torsion"] {
                    if t.get(key).is_some() {
                        return Err(self.invalid(
                            t.key(key),
                            format!(
                                "belongs to the constant form (`curvature`), not to `{}`",
                                given[0]
                            ),
                        ));
                    }
                }
                match given[0] {
                    "segments" => self.segments(t),
                    _ => self.profile(t),
                }
            }
            _ => {
                let curvature = self.req_number(t, "curvature")?;
                let curved_length = self.opt_number(t, "curved_length")?;
                let torsion = self.opt_number(t, "torsion")?.unwrap_or(0.0);
                Ok(Precurvature::constant(
                    curved_length.unwrap_or(length),
                    curvature,
                    torsion,
                ))
            }
        }
    }

    /// `[[tubes.segments]]`: `length` and an optional `precurvature` [u*_x, u*_y, u*_z]
    /// (straight when left out), proximal first.
    fn segments(&self, t: &Table) -> Result<Precurvature, InputError> {
        let node = t.get("segments").unwrap_or(&Node::Null);
        let Node::Array(items) = node else {
            return Err(self.invalid(
                t.key("segments"),
                format!(
                    "must be an array of tables ([[{}.segments]]), got {}",
                    t.path,
                    kind(node)
                ),
            ));
        };
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let s = self.table(item, format!("{}.segments[{}]", t.path, i + 1), "a table")?;
            self.check_keys(&s, &["length", "precurvature"])?;
            let length = self.req_number(&s, "length")?;
            let precurvature = match s.get("precurvature") {
                Some(n) => self.vector3(n, &s.key("precurvature"))?,
                None => nalgebra::Vector3::zeros(),
            };
            out.push(Segment {
                length,
                precurvature,
            });
        }
        Ok(Precurvature::Segments(out))
    }

    /// `[tubes.profile]`: `arc_length` [σ …] and `precurvature` [[u*_x, u*_y, u*_z] …].
    fn profile(&self, t: &Table) -> Result<Precurvature, InputError> {
        let node = t.get("profile").unwrap_or(&Node::Null);
        let p = self.table(node, t.key("profile"), "a table ([tubes.profile])")?;
        self.check_keys(&p, &["arc_length", "precurvature"])?;
        let arc_length =
            self.number_array(self.required(&p, "arc_length")?, &p.key("arc_length"))?;
        let rows = self.required(&p, "precurvature")?;
        let Node::Array(rows) = rows else {
            return Err(self.invalid(
                p.key("precurvature"),
                format!(
                    "must be an array of [u*_x, u*_y, u*_z] rows, got {}",
                    kind(rows)
                ),
            ));
        };
        let precurvature = rows
            .iter()
            .enumerate()
            .map(|(i, r)| self.vector3(r, &format!("{}[{}]", p.key("precurvature"), i + 1)))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Precurvature::Profile(Profile {
            arc_length,
            precurvature,
        }))
    }

    /// `keyed` (boolean) and `key_angle` (an angle: rad, or ° under `[units] angle =
    /// "degree"`; default 0, only with `keyed = true`).
    fn key(&self, t: &Table) -> Result<Option<f64>, InputError> {
        let keyed = match t.get("keyed") {
            None => false,
            Some(Node::Bool(b)) => *b,
            Some(other) => {
                return Err(self.invalid(
                    t.key("keyed"),
                    format!("must be a boolean, got {}", kind(other)),
                ))
            }
        };
        let angle = self.opt_angle(t, "key_angle")?;
        match (keyed, angle) {
            (false, Some(_)) => Err(self.invalid(
                t.key("key_angle"),
                "needs `keyed = true` (a key angle of a tube that is not keyed)",
            )),
            (false, None) => Ok(None),
            (true, a) => Ok(Some(a.unwrap_or(0.0))),
        }
    }

    /// The stiffness keys of tube table `t`, resolved by the model's rules
    /// ([`StiffnessKeys::resolve`]); a bad value is named by its key.
    fn stiffness(&self, t: &Table) -> Result<Stiffness, InputError> {
        let get = |key| self.opt_number(t, key);
        let keys = StiffnessKeys {
            bending_stiffness: get("bending_stiffness")?,
            torsional_stiffness: get("torsional_stiffness")?,
            youngs_modulus: get("youngs_modulus")?,
            poisson_ratio: get("poisson_ratio")?,
            shear_modulus: get("shear_modulus")?,
            outer_diameter: get("outer_diameter")?,
            inner_diameter: get("inner_diameter")?,
        };
        keys.resolve().map_err(|e| match e.key() {
            Some(key) => self.invalid(t.key(key), e.to_string()),
            None => self.invalid(t.path.clone(), e.to_string()),
        })
    }
}

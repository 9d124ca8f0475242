//! One `[[tubes]]` (or `[[catalog]]`) table: geometry, precurvature and stiffness, given
//! directly or from the material and cross-section.

use crate::io::error::InputError;
use crate::io::tree::Node;
use crate::io::walker::{kind, Table, Walker};
use crate::model::{Precurvature, Stiffness, StiffnessKeys, Tube, TubeField};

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
        let curvature = self.req_number(&t, "curvature")?;
        let curved_length = self.opt_number(&t, "curved_length")?;
        let torsion = self.opt_number(&t, "torsion")?.unwrap_or(0.0);
        let precurvature =
            Precurvature::constant(curved_length.unwrap_or(length), curvature, torsion);
        let stiffness = self.stiffness(&t)?;
        let mut tube = Tube::with_stiffness(length, precurvature, &stiffness);
        tube.name = name;
        tube.density = self.opt_number(&t, "density")?;
        Ok(tube)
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

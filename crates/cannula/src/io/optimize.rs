//! The `[optimize]` table of an input file (`study::optimize`): absent keys keep their
//! defaults.

use crate::io::error::InputError;
use crate::io::tree::Node;
use crate::io::walker::{kind, show, Walker};
use crate::model::Robot;
use crate::study::optimize::OptimizeSettings;

impl Walker<'_> {
    /// A non-negative integer.
    fn count(&self, node: &Node, key: &str) -> Result<u64, InputError> {
        match node {
            Node::Int(i) => u64::try_from(*i)
                .map_err(|_| self.invalid(key, format!("must be a non-negative integer, got {i}"))),
            Node::Float(x) if x.fract() == 0.0 && (0.0..9.007e15).contains(x) => Ok(*x as u64),
            other => Err(self.invalid(
                key,
                format!(
                    "must be a non-negative integer, got {}",
                    match other {
                        Node::Float(x) => show(*x),
                        o => kind(o).to_owned(),
                    }
                ),
            )),
        }
    }

    pub(crate) fn optimize(
        &self,
        node: &Node,
        robot: &Robot,
    ) -> Result<OptimizeSettings, InputError> {
        let t = self.table(node, "optimize".into(), "a table ([optimize])")?;
        self.check_keys(&t, OptimizeSettings::KEYS)?;
        let mut o = OptimizeSettings::default();
        let int = |key: &str| -> Result<Option<u64>, InputError> {
            t.get(key).map(|n| self.count(n, &t.key(key))).transpose()
        };
        let size = |v: u64| usize::try_from(v).unwrap_or(usize::MAX);
        for (key, field) in [
            ("knots", &mut o.knots),
            ("budget", &mut o.budget),
            ("steps", &mut o.steps),
            ("samples", &mut o.samples),
            ("coarse_steps", &mut o.coarse_steps),
            ("coarse_samples", &mut o.coarse_samples),
        ] {
            if let Some(v) = int(key)? {
                *field = size(v);
            }
        }
        if let Some(v) = int("seed")? {
            o.seed = v;
        }
        for (key, field) in [
            ("refine_share", &mut o.refine_share),
            ("step_size", &mut o.step_size),
        ] {
            if let Some(v) = self.opt_number(&t, key)? {
                *field = v;
            }
        }
        o.max_rotation_excursion = self.opt_angle(&t, "max_rotation_excursion")?;
        match t.get("insertion_only") {
            None => {}
            Some(Node::Bool(b)) => o.insertion_only = *b,
            Some(other) => {
                return Err(self.invalid(
                    t.key("insertion_only"),
                    format!("must be a boolean, got {}", kind(other)),
                ))
            }
        }
        if let Some(node) = t.get("fixed_rotation") {
            let key = t.key("fixed_rotation");
            let Node::Array(items) = node else {
                return Err(self.invalid(
                    key,
                    format!("must be an array of tube numbers, got {}", kind(node)),
                ));
            };
            o.fixed_rotation = items
                .iter()
                .enumerate()
                .map(|(i, n)| self.count(n, &format!("{key}[{}]", i + 1)).map(size))
                .collect::<Result<_, _>>()?;
        }
        o.validate(robot)
            .map_err(|e| self.invalid(format!("optimize.{}", e.key), e.problem))?;
        Ok(o)
    }
}

//! The model as data: what a file or a caller describes selects a model once, here, and this
//! file alone turns it into a solver ([`ModelSolver`]) and a shape type ([`ModelShape`]).
//!
//! Every command, study and the Python package take a [`Model`] and go through these types,
//! so none of them can answer for another model than the one it was given. Adding a model is
//! one module under `mechanics/`, one arm of each enum below, and one file key in `io/`
//! (docs/architecture.md, "Adding a model").

use nalgebra::{Matrix3, Vector3};

use super::friction::{FrictionOptions, FrictionSolution, FrictionSolver};
use super::loaded::sensitivity::Sensitivity;
use super::loaded::{LoadedSolution, LoadedSolver};
use super::torsion::{Solution, Solver};
use super::{Equilibrium, Mechanics, SolveError, SolverOptions, Stability, Stats};
use crate::geometry::{DenseCurve, PolynomialPiece};
use crate::model::{Configuration, Friction, Loads, ModelError, Robot};

/// The mechanics of a robot, as data: the model and its parameters.
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub enum Model {
    /// The torsion model of eq. 7–9: no external load (the default, and the model of every
    /// file without `[loads]`).
    #[default]
    Torsion,
    /// The Cosserat-rod model of concentric tubes under external loads (`[loads]`,
    /// docs/loads.md). [`Model::with_loads`] makes it only for loads that are not all zero;
    /// built directly with zero loads, it solves the loaded equations at zero load.
    Loaded(Loads),
    /// The torsion model with Coulomb friction between adjacent tubes (`[friction]`,
    /// docs/friction.md): quasi-static and path-dependent, each step of a deployment the
    /// equilibrium reached from the previous one. [`Model::of_file`] makes it only for
    /// friction that is not all zero; built directly with zero friction, it hands every solve
    /// to the torsion model (the same results bit for bit).
    Friction(Friction),
}

impl Model {
    /// The model of a file's optional `[loads]` and `[friction]`: [`Model::Friction`] for
    /// friction that is not all zero, else [`Model::with_loads`]. Friction and loads together
    /// are not modelled yet: both not all zero is an error naming `friction`.
    pub fn of_file(loads: Option<Loads>, friction: Option<Friction>) -> Result<Model, ModelError> {
        match friction {
            Some(f) if !f.is_zero() => match loads {
                Some(l) if !l.is_zero() => Err(ModelError::Friction {
                    key: "friction".into(),
                    problem: "friction together with `[loads]` is not modelled yet (the friction \
                              model is the torsion model's, without external loads): give one \
                              of the two tables"
                        .into(),
                }),
                _ => Ok(Model::Friction(f)),
            },
            _ => Ok(Model::with_loads(loads)),
        }
    }

    /// The friction, for the friction model.
    pub fn friction(&self) -> Option<&Friction> {
        match self {
            Model::Friction(f) => Some(f),
            _ => None,
        }
    }

    /// What the baseline analysis without the model's extra effect is called, in keys such as
    /// `unloaded_ftl_error` and `frictionless_ftl_error`; `None` for the torsion model.
    pub fn baseline_name(&self) -> Option<&'static str> {
        match self {
            Model::Torsion => None,
            Model::Loaded(_) => Some("unloaded"),
            Model::Friction(_) => Some("frictionless"),
        }
    }
    /// The model of optional loads: [`Model::Loaded`] for loads that are not all zero,
    /// [`Model::Torsion`] otherwise (without loads the torsion model applies, docs/loads.md).
    pub fn with_loads(loads: Option<Loads>) -> Model {
        match loads {
            Some(l) if !l.is_zero() => Model::Loaded(l),
            _ => Model::Torsion,
        }
    }

    /// The loads, for the loaded model.
    pub fn loads(&self) -> Option<&Loads> {
        match self {
            Model::Loaded(l) => Some(l),
            _ => None,
        }
    }

    /// This model with its loads replaced by `loads` (the torsion model for loads all zero,
    /// as for a file without `[loads]`): what a sweep over a load path makes of each value.
    /// Under friction, loads that are not all zero are the error of [`Model::of_file`].
    pub fn with_loads_replaced(&self, loads: Loads) -> Result<Model, ModelError> {
        Model::of_file(Some(loads), self.friction().copied())
    }

    /// This model with its friction replaced by `friction` (the file's other tables kept):
    /// what a sweep over a `friction.…` path makes of each value.
    pub fn with_friction_replaced(&self, friction: Friction) -> Result<Model, ModelError> {
        Model::of_file(self.loads().cloned(), Some(friction))
    }

    /// Whether this is the torsion model (no effect beyond eq. 7–9).
    pub fn is_torsion(&self) -> bool {
        matches!(self, Model::Torsion)
    }

    /// A short name: `torsion`, `loaded`.
    pub fn name(&self) -> &'static str {
        match self {
            Model::Torsion => "torsion",
            Model::Loaded(_) => "loaded",
            Model::Friction(_) => "friction",
        }
    }

    /// What the model is, for messages: "the torsion model (no external load)".
    pub fn description(&self) -> &'static str {
        match self {
            Model::Torsion => "the torsion model (no external load)",
            Model::Loaded(_) => "the loaded model (Cosserat rods under `[loads]`)",
            Model::Friction(_) => {
                "the friction model (torsion with friction between tubes, `[friction]`)"
            }
        }
    }

    /// Checks the model's parameters against `robot` (loads: finite, point forces at s > 0,
    /// densities and diameters where gravity needs them).
    pub fn validate(&self, robot: &Robot) -> Result<(), ModelError> {
        match self {
            Model::Torsion => Ok(()),
            Model::Loaded(l) => l.validate(robot),
            Model::Friction(f) => f.validate(),
        }
    }

    /// A solver of this model for single configurations (a point force beyond the tip is an
    /// error).
    pub fn solver(&self, options: &SolverOptions) -> Result<ModelSolver, SolveError> {
        Ok(match self {
            Model::Torsion => ModelSolver::Torsion(Solver::new(options.clone())?),
            Model::Loaded(l) => ModelSolver::Loaded(LoadedSolver::new(options.clone(), l.clone())?),
            Model::Friction(f) => ModelSolver::Friction(FrictionSolver::new(
                *f,
                FrictionOptions {
                    frictionless: options.clone(),
                    ..FrictionOptions::default()
                },
            )?),
        })
    }

    /// A solver of this model for the steps of a deployment (docs/loads.md: a point force
    /// acts at the steps where its s ≤ L(t), and is left out at the others).
    pub fn deployment_solver(&self, options: &SolverOptions) -> Result<ModelSolver, SolveError> {
        Ok(match self.solver(options)? {
            ModelSolver::Loaded(s) => ModelSolver::Loaded(s.for_deployment()),
            other => other,
        })
    }

    /// Solves `config` of `robot` under this model from its default start.
    pub fn solve(
        &self,
        robot: &Robot,
        config: &Configuration,
        options: &SolverOptions,
    ) -> Result<ModelShape, SolveError> {
        self.solver(options)?.solve(robot, config)
    }
}

/// The shape's most used methods without the traits in scope (each is the trait's).
impl ModelShape {
    /// `count` evenly spaced samples of the backbone from 0 to L, ends included.
    pub fn sample(&self, count: usize) -> crate::geometry::Backbone {
        crate::geometry::Backbone::of(self, count)
    }

    /// The robot's length L (m): [`DenseCurve::length`].
    pub fn length(&self) -> f64 {
        DenseCurve::length(self)
    }

    /// Position p(s) (m): [`DenseCurve::position`].
    pub fn position(&self, s: f64) -> Vector3<f64> {
        DenseCurve::position(self, s)
    }

    /// The frame R(s): [`Equilibrium::frame`].
    pub fn frame(&self, s: f64) -> Matrix3<f64> {
        Equilibrium::frame(self, s)
    }

    /// Tube `tube`'s angle ψ_i(s): [`Equilibrium::psi`].
    pub fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        Equilibrium::psi(self, tube, s)
    }

    /// Every tube's angle at its end: [`Equilibrium::tip_angles`].
    pub fn tip_angles(&self) -> Vec<Option<f64>> {
        Equilibrium::tip_angles(self)
    }

    /// Tip position p(L): [`Equilibrium::tip_position`].
    pub fn tip_position(&self) -> Vector3<f64> {
        Equilibrium::tip_position(self)
    }

    /// Tip frame R(L): [`Equilibrium::tip_rotation`].
    pub fn tip_rotation(&self) -> Matrix3<f64> {
        Equilibrium::tip_rotation(self)
    }

    /// u_iz(0) per tube: [`Equilibrium::base_twist`].
    pub fn base_twist(&self) -> Vec<Option<f64>> {
        Equilibrium::base_twist(self)
    }

    /// The solve's counters: [`Equilibrium::stats`].
    pub fn stats(&self) -> &Stats {
        Equilibrium::stats(self)
    }

    /// The stability test's verdict, where the model has one: [`Equilibrium::stability`].
    pub fn stability(&self) -> Option<&Stability> {
        Equilibrium::stability(self)
    }
}

/// A solver of a [`Model`]: one arm per model, each keeping its scratch space between solves.
// The arms are as large as their solvers' scratch space; a solver is made once per study and
// moved rarely, so boxing would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum ModelSolver {
    /// [`Model::Torsion`].
    Torsion(Solver),
    /// [`Model::Loaded`].
    Loaded(LoadedSolver),
    /// [`Model::Friction`].
    Friction(FrictionSolver),
}

impl ModelSolver {
    /// The tip compliance and actuation Jacobian of `shape` (docs/loads.md, "Compliance and
    /// actuation Jacobian"), solved at `config` of `robot`: under loads from the loaded
    /// solution itself; for the torsion model from the loaded model at zero load (the same
    /// equilibrium to about 1e-12 m), since the torsion model has no forces to vary.
    pub fn sensitivity(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        shape: &ModelShape,
    ) -> Result<Sensitivity, SolveError> {
        match (self, shape) {
            (ModelSolver::Loaded(s), ModelShape::Loaded(sol)) => s.sensitivity(sol),
            (ModelSolver::Loaded(s), _) => {
                let sol = s.solve(robot, config)?;
                s.sensitivity(&sol)
            }
            (ModelSolver::Torsion(t), _) => {
                let mut s = LoadedSolver::new(t.options().clone(), Loads::default())?;
                let sol = s.solve(robot, config)?;
                s.sensitivity(&sol)
            }
            (ModelSolver::Friction(_), _) => Err(SolveError::Unsupported {
                model: Model::Friction(Friction::default()).description(),
                problem: "has no tip compliance or actuation Jacobian: a stuck pair does not \
                          respond smoothly to a small change (docs/friction.md)"
                    .into(),
            }),
        }
    }
}

impl Mechanics for ModelSolver {
    type Shape = ModelShape;

    fn solve(&mut self, robot: &Robot, config: &Configuration) -> Result<ModelShape, SolveError> {
        Ok(match self {
            ModelSolver::Torsion(s) => ModelShape::Torsion(s.solve(robot, config)?),
            ModelSolver::Loaded(s) => ModelShape::Loaded(s.solve(robot, config)?),
            ModelSolver::Friction(s) => ModelShape::Friction(s.solve(robot, config)?),
        })
    }

    /// Warm-starts from `previous` when it is a shape of the same model, else solves cold.
    fn solve_warm(
        &mut self,
        robot: &Robot,
        config: &Configuration,
        previous: &ModelShape,
        previous_config: &Configuration,
    ) -> Result<ModelShape, SolveError> {
        Ok(match (self, previous) {
            (ModelSolver::Torsion(s), ModelShape::Torsion(p)) => {
                ModelShape::Torsion(Mechanics::solve_warm(s, robot, config, p, previous_config)?)
            }
            (ModelSolver::Loaded(s), ModelShape::Loaded(p)) => {
                ModelShape::Loaded(Mechanics::solve_warm(s, robot, config, p, previous_config)?)
            }
            (ModelSolver::Friction(s), ModelShape::Friction(p)) => {
                ModelShape::Friction(s.solve_step(robot, config, p, previous_config)?)
            }
            (s, _) => s.solve(robot, config)?,
        })
    }
}

/// A solved equilibrium of any [`Model`]: one arm per model.
// A loaded shape carries its fixed-size state inline; shapes are returned once per solve and
// matched on everywhere, so a box would cost an allocation and a deref for no gain.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
#[non_exhaustive]
pub enum ModelShape {
    /// A shape of [`Model::Torsion`].
    Torsion(Solution),
    /// A shape of [`Model::Loaded`].
    Loaded(LoadedSolution),
    /// A shape of [`Model::Friction`].
    Friction(FrictionSolution),
}

/// Calls `$body` on the shape inside `$self`, whichever model it is of.
macro_rules! each {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            ModelShape::Torsion($s) => $body,
            ModelShape::Loaded($s) => $body,
            ModelShape::Friction($s) => $body,
        }
    };
}

impl ModelShape {
    /// The torsion model's solution, if this is one.
    pub fn as_torsion(&self) -> Option<&Solution> {
        match self {
            ModelShape::Torsion(s) => Some(s),
            _ => None,
        }
    }

    /// The loaded model's solution, if this is one.
    pub fn as_loaded(&self) -> Option<&LoadedSolution> {
        match self {
            ModelShape::Loaded(s) => Some(s),
            _ => None,
        }
    }

    /// The friction model's solution, if this is one.
    pub fn as_friction(&self) -> Option<&FrictionSolution> {
        match self {
            ModelShape::Friction(s) => Some(s),
            _ => None,
        }
    }
}

impl DenseCurve for ModelShape {
    fn length(&self) -> f64 {
        each!(self, s => DenseCurve::length(s))
    }

    fn position(&self, s: f64) -> Vector3<f64> {
        each!(self, c => DenseCurve::position(c, s))
    }

    fn sample_positions(&self, count: usize, out: &mut Vec<Vector3<f64>>) {
        each!(self, c => c.sample_positions(count, out))
    }

    fn polynomial_pieces(&self, out: &mut Vec<PolynomialPiece>) -> bool {
        each!(self, c => c.polynomial_pieces(out))
    }
}

impl Equilibrium for ModelShape {
    fn tube_count(&self) -> usize {
        each!(self, s => Equilibrium::tube_count(s))
    }

    fn frame(&self, s: f64) -> Matrix3<f64> {
        each!(self, c => Equilibrium::frame(c, s))
    }

    fn psi(&self, tube: usize, s: f64) -> Option<f64> {
        each!(self, c => Equilibrium::psi(c, tube, s))
    }

    fn psi_all(&self, s: f64) -> Vec<Option<f64>> {
        each!(self, c => Equilibrium::psi_all(c, s))
    }

    fn tip_angles(&self) -> Vec<Option<f64>> {
        each!(self, s => Equilibrium::tip_angles(s))
    }

    fn stats(&self) -> &Stats {
        each!(self, s => Equilibrium::stats(s))
    }

    fn tip_position(&self) -> Vector3<f64> {
        each!(self, s => Equilibrium::tip_position(s))
    }

    fn tip_rotation(&self) -> Matrix3<f64> {
        each!(self, s => Equilibrium::tip_rotation(s))
    }

    fn base_twist(&self) -> Vec<Option<f64>> {
        each!(self, s => Equilibrium::base_twist(s))
    }

    fn base_force(&self) -> Vector3<f64> {
        each!(self, s => Equilibrium::base_force(s))
    }

    fn base_moment(&self) -> Vector3<f64> {
        each!(self, s => Equilibrium::base_moment(s))
    }

    fn stability(&self) -> Option<&Stability> {
        each!(self, s => Equilibrium::stability(s))
    }
}

//! A design task (docs/design.md, "Design tasks"): a catalog of pre-made tubes, a target, and
//! what the shaft must keep clear of.

use nalgebra::Vector3;

use crate::model::{Friction, Tube};

/// Default `[target].tolerance` (m).
pub const DEFAULT_TOLERANCE: f64 = 1e-3;
/// Default `[target].direction_tolerance` (rad).
pub const DEFAULT_DIRECTION_TOLERANCE: f64 = 0.1;
/// Default `[design].max_tubes`.
pub const DEFAULT_MAX_TUBES: usize = 2;
/// Default `[design].stability_margin`: λ must stay below π²/4 minus this.
pub const DEFAULT_STABILITY_MARGIN: f64 = 0.25;
/// Default number of shapes of a design's deployment.
pub const DEFAULT_STEPS: usize = 200;
/// Default samples per shape of a design's deployment: 500, half the paper's 1000, because
/// the check's eq. 14 metric cannot prune an exact deployment and costs in proportion to the
/// samples, while an exact deployment's E (about 1e-13 m) does not depend on them.
pub const DEFAULT_SAMPLES: usize = 500;

/// Where the tip must go.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// The point (m, base frame).
    pub point: Vector3<f64>,
    /// Largest accepted distance of the tip from `point` (m).
    pub tolerance: f64,
    /// The wanted tip tangent, normalised, if any.
    pub direction: Option<Vector3<f64>>,
    /// Largest accepted angle between the tip tangent and `direction` (rad).
    pub direction_tolerance: f64,
}

/// A sphere the shaft must keep clear of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Obstacle {
    /// Centre (m, base frame).
    pub center: Vector3<f64>,
    /// Radius (m).
    pub radius: f64,
}

/// A tube of `radius` around the polyline `centreline` that the shaft must stay inside.
#[derive(Debug, Clone, PartialEq)]
pub struct Lumen {
    /// The polyline's points (m, base frame), at least two.
    pub centreline: Vec<Vector3<f64>>,
    /// The lumen's radius (m).
    pub radius: f64,
}

/// The `[design]` options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DesignOptions {
    /// Margin kept from obstacles and the lumen wall (m).
    pub clearance: f64,
    /// Largest number of tubes in a design (1 to 3).
    pub max_tubes: usize,
    /// Opposed pairs need λ < π²/4 − this.
    pub stability_margin: f64,
    /// Shapes of the written deployment.
    pub steps: usize,
    /// Samples per shape of the written deployment.
    pub samples: usize,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            clearance: 0.0,
            max_tubes: DEFAULT_MAX_TUBES,
            stability_margin: DEFAULT_STABILITY_MARGIN,
            steps: DEFAULT_STEPS,
            samples: DEFAULT_SAMPLES,
        }
    }
}

/// A whole design task, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignTask {
    /// The pre-made tubes, each named (names unique).
    pub catalog: Vec<Tube>,
    /// The target.
    pub target: Target,
    /// Spheres to keep clear of.
    pub obstacles: Vec<Obstacle>,
    /// The lumen to stay inside, if any.
    pub lumen: Option<Lumen>,
    /// The options.
    pub design: DesignOptions,
    /// Friction between the tubes (`[friction]`; zero without the table): a design must then
    /// keep its clearance over the whole band of reachable shapes at every step of its
    /// deployment (docs/design.md, "Under friction").
    pub friction: Friction,
}

impl DesignTask {
    /// A task with the defaults: no obstacles, no lumen, default options.
    pub fn new(catalog: Vec<Tube>, point: Vector3<f64>) -> Self {
        DesignTask {
            catalog,
            target: Target {
                point,
                tolerance: DEFAULT_TOLERANCE,
                direction: None,
                direction_tolerance: DEFAULT_DIRECTION_TOLERANCE,
            },
            obstacles: Vec::new(),
            lumen: None,
            design: DesignOptions::default(),
            friction: Friction::default(),
        }
    }

    /// The name of catalog tube `i` (`tube i+1` if it has none).
    pub fn name(&self, i: usize) -> String {
        self.catalog[i]
            .name
            .clone()
            .unwrap_or_else(|| format!("tube {}", i + 1))
    }
}

//! What one input file describes, as data: the robot and what to do with it. The file format
//! (`io`) reads and writes it; the studies (sweeps over its named parameters, the paper's
//! study) work on it without depending on the format.

use crate::mechanics::Model;
use crate::model::{Configuration, Deployment, Robot};
use crate::study::optimize::OptimizeSettings;

/// A robot with its model, its optional configuration and deployment, and optimisation
/// settings: the contents of an input file, validated (`io::InputFile` is this type).
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The tubes.
    pub robot: Robot,
    /// The `[configuration]` table, if given (validated against the robot).
    pub configuration: Option<Configuration>,
    /// The `[deployment]` table, if given (validated against the robot).
    pub deployment: Option<Deployment>,
    /// The mechanics the file describes, chosen once when it is read: the torsion model, or
    /// the loaded model when `[loads]` is given and not all zero (validated against the
    /// robot; point forces are checked against the robot's length where it is solved).
    /// Every command and study takes it from here.
    pub model: Model,
    /// The `[optimize]` table, if given (validated against the robot), its absent keys at
    /// their defaults.
    pub optimize: Option<OptimizeSettings>,
}

//! The page of `cannula optimize`'s result: the optimised deployment as the deployment page
//! draws it (its shapes, and beside them each tube's extension and base rotation against t,
//! the search's waypoints marked), with E against the baselines' in the title. The shapes are
//! the optimiser's own analysis ([`Optimized::report`]); the numbers those of
//! `cannula optimize --json`.

use cannula::study::optimize::{Optimized, Origin};
use cannula::Robot;
use serde_json::Value;

use super::deployment::{self, Extras};
use super::Page;
use crate::error::CliError;
use crate::output::reading_length;

fn baseline(name: &str, e: Option<f64>, best: f64) -> String {
    match e {
        Some(b) if b > 0.0 => format!(
            "{name} E = {} (E / baseline = {:.3})",
            reading_length(b),
            best / b
        ),
        Some(b) => format!("{name} E = {}", reading_length(b)),
        None => format!("{name}: failed"),
    }
}

/// The page of an optimised deployment of `robot`. `label` names the input file; `json` is
/// the result as `cannula optimize --json` prints it.
pub fn page(label: &str, robot: &Robot, r: &Optimized, json: Value) -> Result<Page, CliError> {
    let from = match r.origin {
        Origin::Search => "found by the search",
        Origin::Together => "no better than the all-together baseline",
        Origin::Plan => "no better than the plan baseline",
    };
    let extras = Extras {
        kind: Some("optimize"),
        title: vec![
            format!(
                "optimised by cannula optimize ({from}, {} E evaluations)",
                r.evaluations
            ),
            format!(
                "baselines: {}; {}",
                baseline("all together (Fig. 4)", r.baseline.together, r.ftl_error),
                baseline("cannula plan", r.baseline.plan, r.ftl_error),
            ),
        ],
        data: [("optimize".to_owned(), json)].into_iter().collect(),
        ..Default::default()
    };
    deployment::page(label, robot, &r.deployment, &r.report, extras)
}

//! The keys of every table of the input and task files, by key path: the [`Schema`] the
//! document tree is built with, so that the value of a key no table knows is skipped unread
//! (a huge unknown array costs no memory) and the walker then names the key.
//!
//! The lists are the walker's own (`check_keys` uses the same constants), so the tree and
//! the walker agree on what is unknown. A path not listed here (the tubes' tables, whose
//! keys are the model's, and any table added later) keeps every key: the walker checks it.

use crate::io::scenario::{
    CONFIGURATION_KEYS, DEPLOYMENT_KEYS, FRICTION_KEYS, LOADS_KEYS, POINT_FORCE_KEYS, TOP_KEYS,
    WAYPOINT_KEYS,
};
use crate::io::task::{DESIGN_KEYS, LUMEN_KEYS, OBSTACLE_KEYS, TARGET_KEYS, TASK_TOP_KEYS};
use crate::io::tree::Schema;
use crate::io::units::UNITS_KEYS;
use crate::study::optimize::OptimizeSettings;

/// The keys of an input file's tables ([`Schema`]).
pub(crate) fn input_keys(path: &[String]) -> Option<&'static [&'static str]> {
    let path: Vec<&str> = path.iter().map(String::as_str).collect();
    Some(match path.as_slice() {
        [] => TOP_KEYS,
        ["configuration"] => CONFIGURATION_KEYS,
        ["deployment"] => DEPLOYMENT_KEYS,
        ["deployment", "waypoints"] => WAYPOINT_KEYS,
        ["loads"] => LOADS_KEYS,
        ["loads", "point_forces"] => POINT_FORCE_KEYS,
        ["friction"] => FRICTION_KEYS,
        ["optimize"] => OptimizeSettings::KEYS,
        ["units"] => UNITS_KEYS,
        _ => return None,
    })
}

/// The keys of a design task file's tables ([`Schema`]); the catalog's tubes keep every key
/// (the walker checks them as `[[tubes]]`).
pub(crate) fn task_keys(path: &[String]) -> Option<&'static [&'static str]> {
    let path: Vec<&str> = path.iter().map(String::as_str).collect();
    Some(match path.as_slice() {
        [] => TASK_TOP_KEYS,
        ["target"] => TARGET_KEYS,
        ["obstacles"] => OBSTACLE_KEYS,
        ["lumen"] => LUMEN_KEYS,
        ["design"] => DESIGN_KEYS,
        ["friction"] => FRICTION_KEYS,
        ["units"] => UNITS_KEYS,
        _ => return None,
    })
}

/// A [`Schema`] that keeps the top-level keys and none of their values (enough to tell a
/// task file from an input file).
pub(crate) fn top_level_only(path: &[String]) -> Option<&'static [&'static str]> {
    path.is_empty().then_some(&[])
}

/// The schemas, typed (a check that each is a [`Schema`]).
const _: [Schema; 3] = [input_keys, task_keys, top_level_only];

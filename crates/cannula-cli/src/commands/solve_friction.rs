//! What `cannula solve` adds under `[friction]`: the band of reachable shapes (the two
//! equilibria with friction saturated one way, docs/friction.md), in the summary and as
//! `friction_band` in the JSON.

use std::fmt::Write as _;

use cannula::mechanics::friction::{relative_tip_angle, FrictionBand, FrictionSolution};
use cannula::model::Friction;
use cannula::Equilibrium;
use serde_json::{json, Value};

use crate::output::fixed;

/// `friction_band` of `cannula solve --json`: `low` and `high`, each with `tip_angles` and
/// `tip_position`.
pub(super) fn band_json(band: &FrictionBand) -> Value {
    let side = |s: &FrictionSolution| {
        let p = s.tip_position();
        json!({
            "tip_angles": s.tip_angles(),
            "tip_position": [p.x, p.y, p.z],
        })
    };
    json!({ "low": side(&band.low), "high": side(&band.high) })
}

/// Every number of the band, for the check that nothing printed is NaN.
pub(super) fn band_numbers(band: &FrictionBand) -> Vec<f64> {
    [&band.low, &band.high]
        .iter()
        .flat_map(|s| {
            let p = s.tip_position();
            s.tip_angles()
                .into_iter()
                .flatten()
                .chain([p.x, p.y, p.z])
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The summary's friction lines: the bounds, this state's relative tip angle within the band,
/// and how far apart the band's tip positions are.
pub(super) fn friction_lines<S: Equilibrium>(
    out: &mut String,
    friction: &Friction,
    solution: &S,
    band: &FrictionBand,
) {
    let _ = writeln!(
        out,
        "friction: τ = {} N·m/m along the common lengths, μ_c = {} at moment jumps, from the \
         \"{}\" state",
        friction.torque_per_length,
        friction.moment_jump_coefficient,
        friction.initial.key()
    );
    let deg = |x: f64| fixed(x.to_degrees(), 3);
    let (low, high) = (
        relative_tip_angle(&band.low.tip_angles()),
        relative_tip_angle(&band.high.tip_angles()),
    );
    let here = relative_tip_angle(&solution.tip_angles());
    let _ = writeln!(
        out,
        "friction band (every history ends in it): ψ_N − ψ_1 at the tip from {}° to {}° \
         (width {}°), this state {}°",
        deg(low),
        deg(high),
        deg(high - low),
        deg(here)
    );
    let gap = (band.high.tip_position() - band.low.tip_position()).norm();
    let _ = writeln!(
        out,
        "  the band's two tip positions are {} mm apart",
        fixed(gap * 1e3, 6)
    );
}

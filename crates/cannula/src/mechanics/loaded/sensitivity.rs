//! Tip compliance and actuation Jacobian of a loaded equilibrium, by the implicit-function
//! theorem on the variational solution (docs/loads.md `tip_compliance`,
//! `actuation_jacobian`).
//!
//! With r(x, λ) = 0 the shooting residuals, dx/dλ = −(∂r/∂x)⁻¹ ∂r/∂λ and the tip pose
//! changes by Y_x dx/dλ + Y_λ, Y the variational columns at the tip: position δp(L) and
//! rotation vector δθ = vex(δB Bᵀ) + t δψ_f (δR = \[δθ\]× R, R = B R_z(ψ_f)). Rotation inputs
//! are variational columns seeded at s = 0. An extension moves break points: where the
//! right-hand side jumps from f⁻ to f⁺ at a moving s_b, the variation jumps by (f⁻ − f⁺) δs_b;
//! at a tube's end the growing side is used (the tube present alone beyond the tubes it
//! was level with), so the derivative is one-sided there; a moving tip adds f(L⁻) δL.

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

use super::moving::Extensions;
use super::problem::{LoadedProblem, BF, MM, NF, P, PSI};
use super::shooting::{residual, shoot, triple, Grid, Pass, Workspace, CM, CPHI, CPSI};
use super::solution::LoadedSolution;
use crate::mechanics::SolveError;

/// The tip compliance (6×6) and actuation Jacobian (6×2N) of an equilibrium.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensitivity {
    /// ∂[tip position; tip rotation vector] / ∂[tip_force; tip_moment].
    pub tip_compliance: Matrix6<f64>,
    /// ∂[tip position; tip rotation vector] / ∂[extension_1..N, rotation_1..N].
    pub actuation_jacobian: DMatrix<f64>,
}

/// Both matrices of `sol` from one integration of the variational equations
/// ([`crate::mechanics::loaded::LoadedSolver::sensitivity`] reuses its scratch space).
pub fn sensitivity(sol: &LoadedSolution) -> Result<Sensitivity, SolveError> {
    sensitivity_in(sol, &mut Workspace::default())
}

/// [`sensitivity`] with the scratch space `ws`.
pub(crate) fn sensitivity_in(
    sol: &LoadedSolution,
    ws: &mut Workspace,
) -> Result<Sensitivity, SolveError> {
    sensitivity_with(sol, rotation_symmetric(&sol.problem), ws)
}

/// [`sensitivity`], with the last rotation's column from the rigid rotation
/// ([`rotation_by_symmetry`]) when `symmetric` (which the loads must allow:
/// [`rotation_symmetric`]) instead of integrated.
fn sensitivity_with(
    sol: &LoadedSolution,
    symmetric: bool,
    ws: &mut Workspace,
) -> Result<Sensitivity, SolveError> {
    let p = &sol.problem;
    let n = p.n();
    let n_tubes = p.base.n_tubes;
    let mut out = Sensitivity {
        tip_compliance: Matrix6::zeros(),
        actuation_jacobian: DMatrix::zeros(6, 2 * n_tubes),
    };
    if n == 0 {
        return Ok(out);
    }
    let d = p.dim();
    let unk = p.unknowns();
    // Columns: the unknowns, the bodies' rotation inputs (ψ_b(0) moves with α_b, either
    // input), then every present tube's extension. An extension's seed is a multiple of its
    // body's rotation's (with an actuator input the held length d_j = length_j − e_j
    // shrinks, moving ψ_j(0)), so its column is that multiple of the rotation's plus the
    // response to its break points' jumps alone: that response waits, zero and not
    // integrated, until its first jump (or a segment that forces it), and is never
    // integrated for a tube whose only break point is the tip. A rotation column found by
    // the symmetry comes last and is never integrated.
    let derived = usize::from(symmetric);
    let integrated = n - derived;
    let mut ext = Extensions::new(p, unk + integrated);
    let ne = ext.tubes.len();
    let cols = unk + n + ne;
    let rot_col: Vec<usize> = (0..n)
        .map(|j| if j < integrated { unk + j } else { cols - 1 })
        .collect();
    let mut extra = vec![vec![0.0; d]; n + ne];
    for (j, e) in extra.iter_mut().take(integrated).enumerate() {
        e[PSI + j] = 1.0;
    }
    let seed_multiple: Vec<f64> = ext
        .tubes
        .iter()
        .map(|&(_, j)| match p.actuator {
            // The held part's twist moves with it (behind s = 0).
            true => -sol.x[5 + j] / p.scale_w - p.held_rate[j],
            false => 0.0,
        })
        .collect();
    {
        let slides = std::mem::take(&mut ext.slides);
        let mut hook = |si: usize, ws: &mut Workspace| ext.break_jumps(p, si, ws);
        let pass = Pass {
            grid: Grid::Fine,
            jacobian: true,
            extra: &extra,
            record: false,
            cuts: false,
            positions: true,
            fixed: 0,
            waiting: ne + derived,
            slides: &slides,
        };
        shoot(p, &sol.x, 1.0, pass, ws, Some(&mut hook));
    }
    ws.start(cols - 1);
    if symmetric {
        rotation_by_symmetry(p, &sol.x, ws, &rot_col);
    }
    for (e, &(_, j)) in ext.tubes.iter().enumerate() {
        ws.col_axpy(ext.col[e], seed_multiple[e], rot_col[j]);
    }
    ext.tip_jumps(p, ws);
    ext.adjust_ends(ws);
    implicit_derivatives(p, ws, &ext, &rot_col, &mut out)?;
    Ok(out)
}

/// The matrices by the implicit-function theorem from the columns at the tip (`ws`, after
/// the integration and the jumps): one LU solve of ∂r/∂x for every right-hand side, then
/// Y_x dx + Y_λ into `out`. A keyed chain's rotation is one input: its column goes to its
/// root (outermost) tube's rotation, its other members' stay zero, so that J δq is the
/// change of the tip for any δq that keeps the keys.
fn implicit_derivatives(
    p: &LoadedProblem,
    ws: &Workspace,
    ext: &Extensions,
    rot_col: &[usize],
    out: &mut Sensitivity,
) -> Result<(), SolveError> {
    let n = p.n();
    let ne = ext.tubes.len();
    let n_tubes = p.base.n_tubes;
    let unk = p.unknowns();
    let cols = ws.cols;
    let mut r = Vec::new();
    let mut jac = Vec::new();
    residual(p, ws, 1.0, &mut r, Some((&mut jac, cols)));
    let jfull = DMatrix::from_row_slice(unk, cols, &jac);
    // One solve for every right-hand side: ∂r/∂[F; M], then each tube's extension column
    // and each body's rotation column.
    let mut rhs = DMatrix::zeros(unk, 6 + ne + n);
    rhs.columns_mut(0, 6).copy_from(&compliance_rhs(p, ws));
    for (e, &c) in ext.col.iter().enumerate() {
        rhs.column_mut(6 + e).copy_from(&jfull.column(c));
    }
    for (j, &c) in rot_col.iter().enumerate() {
        rhs.column_mut(6 + ne + j).copy_from(&jfull.column(c));
    }
    let dx = jfull
        .columns(0, unk)
        .into_owned()
        .lu()
        .solve(&(-rhs))
        .ok_or(SolveError::Singular {
            what: "tip compliance and actuation Jacobian",
        })?;
    let tc = p.tip_carrier;
    let yx: Vec<Vector6<f64>> = (0..unk).map(|c| pose_column(tc, ws, c)).collect();
    // Y_x dx of right-hand side `at`.
    let through = |at: usize| {
        yx.iter()
            .enumerate()
            .fold(Vector6::zeros(), |acc, (c, y)| acc + y * dx[(c, at)])
    };
    for at in 0..6 {
        out.tip_compliance.set_column(at, &through(at));
    }
    for (e, &(tube, j)) in ext.tubes.iter().enumerate() {
        // A tube grown past the tip tube it was level with becomes the tip tube: the
        // one-sided derivative is that of its material frame.
        let f = if p.base.tube_ext[tube] == p.base.length {
            j
        } else {
            tc
        };
        let column = pose_column(f, ws, ext.col[e]) + through(6 + e);
        out.actuation_jacobian.column_mut(tube).copy_from(&column);
    }
    for (j, &c) in rot_col.iter().enumerate() {
        let column = pose_column(tc, ws, c) + through(6 + ne + j);
        out.actuation_jacobian
            .column_mut(n_tubes + p.base.active[j])
            .copy_from(&column);
    }
    Ok(())
}

/// Whether the shooting map commutes with a rotation of the whole robot about the base's
/// z axis: every line force (distributed force, weight) and point force below the tip
/// along that axis, so that the rotation leaves them as they are. Tip force and moment may
/// be anything: that they do not rotate along is the compliance's part
/// ([`rotation_by_symmetry`]). Exactly along it: the least lateral part (gravity given
/// slightly off the axis) integrates every column, which costs time, not accuracy.
fn rotation_symmetric(p: &LoadedProblem) -> bool {
    let axial = |f: &Vector3<f64>| f.x == 0.0 && f.y == 0.0;
    p.segs
        .iter()
        .all(|s| axial(&s.line_force) && axial(&s.jump))
}

/// The column of the last rotation input, `rot_col[n − 1]`, without integrating it: turning
/// every tube by the same δα (ψ_j(0) += δα) and the base state with it (n(0) and m(0)
/// about e₃) turns the whole solution rigidly when the loads allow it
/// ([`rotation_symmetric`]), so the sum of all the rotations' columns is the rigid
/// rotation's at the tip, δp = e₃ × p, φ = Bᵀe₃ − e₃ (δB = \[e₃\]× B − B \[e₃\]×, the Bishop
/// frame's start held), δn = e₃ × n, δm = e₃ × m, δψ_j = 1, δw_j = 0, less the unknowns'
/// columns times the base state's turn (n(0) and m_xy(0) about e₃). Exact for the
/// differential equations, and as close as the columns themselves for their Runge–Kutta
/// solution (the scheme commutes with the rotation, which is linear in the state).
fn rotation_by_symmetry(p: &LoadedProblem, x: &[f64], ws: &mut Workspace, rot_col: &[usize]) {
    let n = p.n();
    let dst = rot_col[n - 1];
    let y = ws.y[..p.dim()].to_vec();
    let mut v = vec![0.0; ws.lay.dim()];
    v[CPHI..CPHI + 3].copy_from_slice(&[y[BF + 6], y[BF + 7], y[BF + 8] - 1.0]);
    v[CM..CM + 3].copy_from_slice(&[-y[MM + 1], y[MM], 0.0]);
    v[CPSI..CPSI + n].fill(1.0);
    for (i, value) in v.iter().enumerate() {
        let at = ws.at(dst, i);
        ws.y[at] = *value;
    }
    for (r, (n, p)) in [(-y[NF + 1], -y[P + 1]), (y[NF], y[P]), (0.0, 0.0)]
        .into_iter()
        .enumerate()
    {
        ws.dn[triple(dst, r)] = n;
        if ws.lay.positions {
            ws.dp[triple(dst, r)] = p;
        }
    }
    let stride = ws.cols + 1;
    for j in 0..ws.ends.len() / stride {
        ws.ends[j * stride + 1 + dst] = 0.0;
    }
    for &c in &rot_col[..n - 1] {
        ws.col_axpy(dst, -1.0, c);
    }
    // The unknowns' turn: n(0) (scaled, x_0..2) and m_xy(0) (x_3, x_4) about e₃.
    let turn = [-x[1], x[0], 0.0, -x[4], x[3]];
    for (c, a) in turn.iter().enumerate() {
        ws.col_axpy(dst, -a, c);
    }
}

/// ∂r/∂[F; M] (unknowns × 6): F enters n(L) = F, M the bending rows and the tip carrier's
/// torsion row.
fn compliance_rhs(p: &LoadedProblem, ws: &Workspace) -> DMatrix<f64> {
    let unk = p.unknowns();
    let b = Matrix3::from_row_slice(&ws.y[BF..BF + 9]);
    let t = b.column(2).into_owned();
    let mut m = DMatrix::zeros(unk, 6);
    for i in 0..3 {
        m[(i, i)] = -p.scale_f;
        let e = Vector3::ith(i, 1.0);
        let q = b.transpose() * e;
        m[(3, 3 + i)] = -q[0] * p.scale_m;
        m[(4, 3 + i)] = -q[1] * p.scale_m;
        m[(5 + p.tip_carrier, 3 + i)] = -e.dot(&t) / p.base.tors[p.tip_carrier] * p.scale_w;
    }
    m
}

/// [δp(L); δθ(L)] of variational column `c` at the tip.
fn pose_column(frame: usize, ws: &Workspace, c: usize) -> Vector6<f64> {
    let b = Matrix3::from_row_slice(&ws.y[BF..BF + 9]);
    // δB Bᵀ = B [φ]× Bᵀ = [B φ]×.
    let v = |i: usize| ws.col_value(c, i);
    let phi = Vector3::new(v(CPHI), v(CPHI + 1), v(CPHI + 2));
    let th = b * phi + b.column(2) * v(CPSI + frame);
    let dp = ws.col_p(c);
    Vector6::new(dp[0], dp[1], dp[2], th[0], th[1], th[2])
}

#[cfg(test)]
pub(crate) mod tests {
    use nalgebra::Vector3;

    use super::{rotation_symmetric, sensitivity_with, Workspace};
    use crate::mechanics::loaded::LoadedSolver;
    use crate::model::{Loads, PointForce};
    use crate::test_problems::{nitinol_three, pair_tip_load, paper_configuration, paper_pair};
    use crate::{Configuration, Robot, SolverOptions};

    fn heavy(robot: &Robot) -> Robot {
        Robot::new(
            robot
                .tubes()
                .iter()
                .map(|t| t.clone().with_density(6450.0))
                .collect(),
        )
        .unwrap()
    }

    /// Robots under loads that leave the rotation about the base axis a symmetry.
    fn symmetric_cases() -> Vec<(&'static str, Robot, Configuration, Loads)> {
        let (nit, nit_config) = nitinol_three();
        let nit = heavy(&nit);
        let axial = Loads {
            tip_force: Vector3::new(0.2, -0.1, 0.3),
            tip_moment: Vector3::new(0.004, 0.002, -0.003),
            gravity: Vector3::new(0.0, 0.0, -9.81),
            distributed_force: Vector3::new(0.0, 0.0, 0.4),
            point_forces: vec![PointForce {
                s: 0.07,
                force: Vector3::new(0.0, 0.0, -0.2),
            }],
        };
        // The two inner tubes level at the tip: growing one makes it the tip tube.
        let mut level = nit_config.clone();
        level.extension[1] = level.extension[0];
        let one = Robot::new(vec![nit.tubes()[0].clone()]).unwrap();
        let two = Robot::new(nit.tubes()[..2].to_vec()).unwrap();
        let one_config = Configuration::with_base_rotation(vec![0.12], vec![0.7]);
        vec![
            (
                "paper pair, tip force",
                paper_pair(12.0),
                paper_configuration(0.1, 160f64.to_radians()),
                pair_tip_load(),
            ),
            (
                "three tubes, actuator, axial line and point forces",
                nit.clone(),
                nit_config,
                axial.clone(),
            ),
            (
                "three tubes, two level at the tip",
                nit.clone(),
                level,
                axial.clone(),
            ),
            ("one tube", one, one_config, axial.clone()),
            (
                // Growing the outer tube (the rotation found by symmetry) makes it the tip
                // tube, whose frame its extension's column is read in.
                "two tubes level at the tip, actuator",
                two,
                Configuration::with_actuator_rotation(vec![0.1, 0.1], vec![0.3, 2.0]),
                axial.clone(),
            ),
            (
                "a keyed profile, a segmented tube, a circular one",
                general_robot(),
                general_configuration(),
                axial,
            ),
        ]
    }

    /// A profiled tube keyed to a segmented one (u*_y ≠ 0, a jump of u*_z), beside a
    /// circular tube: general segments, a keyed chain, forced extension columns.
    pub(crate) fn general_robot() -> Robot {
        use crate::model::{Precurvature, Profile, Segment};
        let profile = Precurvature::Profile(Profile {
            arc_length: vec![0.0, 0.28, 0.34, 0.40],
            precurvature: vec![
                Vector3::zeros(),
                Vector3::zeros(),
                Vector3::new(8.0, 0.0, 0.0),
                Vector3::new(20.0, 3.0, -5.0),
            ],
        });
        let segments = Precurvature::Segments(vec![
            Segment {
                length: 0.2,
                precurvature: Vector3::zeros(),
            },
            Segment {
                length: 0.06,
                precurvature: Vector3::new(10.0, 0.0, 0.0),
            },
            Segment {
                length: 0.04,
                precurvature: Vector3::new(3.0, -8.0, 20.0),
            },
        ]);
        let tubes = vec![
            crate::Tube::new(0.4, 0.0, 1.4, 1.1)
                .with_precurvature(profile)
                .with_key(0.7),
            crate::Tube::new(0.3, 0.0, 1.0, 0.77).with_precurvature(segments),
            crate::Tube::new(0.25, 6.0, 2.0, 1.5).with_curved_length(0.07),
        ];
        let sized = tubes.into_iter().enumerate().map(|(i, t)| {
            let od = 1.2e-3 + 0.5e-3 * i as f64;
            t.with_diameters(od, od - 0.3e-3).with_density(6450.0)
        });
        Robot::new(sized.collect()).unwrap()
    }

    /// A configuration of [`general_robot`] whose rotations agree with its key.
    pub(crate) fn general_configuration() -> Configuration {
        Configuration::with_base_rotation(vec![0.14, 0.11, 0.05], vec![1.7, 1.0, -2.5])
    }

    #[test]
    fn the_rotation_found_by_symmetry_is_the_integrated_one() {
        for (name, robot, config, loads) in symmetric_cases() {
            let sol = LoadedSolver::new(SolverOptions::default(), loads)
                .unwrap()
                .solve(&robot, &config)
                .unwrap();
            assert!(rotation_symmetric(&sol.problem), "{name}");
            let mut ws = Workspace::default();
            let by_symmetry = sensitivity_with(&sol, true, &mut ws).unwrap();
            let integrated = sensitivity_with(&sol, false, &mut ws).unwrap();
            let c = &integrated.tip_compliance;
            let err = (by_symmetry.tip_compliance - c).abs().max();
            assert!(err <= 1e-10 * c.abs().max(), "{name}: compliance {err:e}");
            let j = &integrated.actuation_jacobian;
            let err = (&by_symmetry.actuation_jacobian - j).abs().max();
            assert!(err <= 1e-10 * j.abs().max(), "{name}: Jacobian {err:e}");
        }
    }

    #[test]
    fn lateral_line_and_point_forces_break_the_symmetry() {
        let (robot, config) = (
            paper_pair(12.0),
            paper_configuration(0.1, 160f64.to_radians()),
        );
        let lateral = [
            Loads {
                distributed_force: Vector3::new(0.0, 0.1, 0.0),
                ..pair_tip_load()
            },
            Loads {
                point_forces: vec![PointForce {
                    s: 0.05,
                    force: Vector3::new(1e-3, 0.0, 0.0),
                }],
                ..pair_tip_load()
            },
        ];
        for loads in lateral {
            let sol = LoadedSolver::new(SolverOptions::default(), loads)
                .unwrap()
                .solve(&robot, &config)
                .unwrap();
            assert!(!rotation_symmetric(&sol.problem));
        }
    }
}

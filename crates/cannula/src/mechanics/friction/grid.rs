//! The spectral-element grid of one configuration (docs/friction.md, section 3): elements that
//! subdivide the torsion model's segments, their Gauss–Lobatto–Legendre nodes, and the
//! unknowns ψ_j at every node (node by node, compact tubes within a node).

use std::sync::Arc;

use super::gll::Gll;
use crate::mechanics::torsion::problem::Problem;
use crate::model::{Robot, Rotation};

/// One element: an interval of one segment.
#[derive(Debug, Clone)]
pub(crate) struct Element {
    /// The torsion problem's segment it lies on.
    pub seg: usize,
    /// Lower end (m).
    pub s0: f64,
    /// Length (m).
    pub h: f64,
    /// Global index of its first node (its nodes are `first..first + p + 1`).
    pub first: usize,
}

/// What holds a tube's angle at s = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum BaseCondition {
    /// ψ_j(0) is given (`rotation`, or `actuator_rotation` with nothing held behind the base).
    Fixed(f64),
    /// The straight transmission behind the base: energy ½ k (ψ_j(0) − rest)², k = G_jJ_j/d_j,
    /// rest = α_j + ∫u*_jz over the held part.
    Spring { stiffness: f64, rest: f64 },
}

/// Every tube's precurvature on every segment, as the equations use it (per segment and compact
/// tube, `seg * n + j`): E_jI_j [u*_x, u*_y] and u*_z.
#[derive(Debug, Clone, Default)]
pub(crate) struct Precurvature {
    /// E_jI_j [u*_jx, u*_jy] (0 where the tube is absent).
    pub kxy: Vec<[f64; 2]>,
    /// u*_jz.
    pub uz: Vec<f64>,
    /// E_jI_j [u*_jx, u*_jy] of the held part just behind the base (s = 0⁻), per compact tube.
    pub behind_base: Vec<[f64; 2]>,
}

impl Precurvature {
    /// Reads the precurvature through the torsion model's segments, which are classic (every
    /// tube's u* = [κ, 0, τ] constant on each: the constant form's arc, or planar segments;
    /// `seg_k` = E_jI_jκ_j, `seg_tau` = τ_j): this is the one place that knows, so a general
    /// u* changes only this function. The held part behind the base is read from `robot`.
    pub fn of(p: &Problem, robot: &Robot) -> Self {
        let n = p.n();
        let mut out = Precurvature::default();
        for si in 0..p.segments.len() {
            for j in 0..n {
                out.kxy.push([p.seg_k[si * n + j], 0.0]);
                out.uz.push(p.seg_tau[si * n + j]);
            }
        }
        out.behind_base = behind_base(p, robot);
        out
    }
}

/// E_jI_j [u*_x, u*_y] of every compact tube just behind the base (s = 0⁻): its precurvature a
/// hair beyond e_j from its distal end — where a piece's boundary sits exactly at the base, the
/// piece behind it.
fn behind_base(p: &Problem, robot: &Robot) -> Vec<[f64; 2]> {
    let tubes = robot.tubes();
    p.active
        .iter()
        .map(|&i| {
            let t = &tubes[i];
            let e = p.tube_ext[i];
            let pieces = t.precurvature.pieces(t.length);
            let behind = pieces.iter().find(|piece| piece.near <= e && e < piece.far);
            behind.map_or([0.0, 0.0], |piece| {
                let span = piece.far - piece.near;
                let w = if span > 0.0 {
                    (e - piece.near) / span
                } else {
                    0.0
                };
                let u = piece.u_near + (piece.u_far - piece.u_near) * w;
                [t.bending_stiffness * u.x, t.bending_stiffness * u.y]
            })
        })
        .collect()
}

/// The grid: elements, nodes and unknowns of one configuration.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    /// The torsion model's problem (segments, stiffness, compact order, inputs).
    pub problem: Arc<Problem>,
    /// The GLL rule of every element.
    pub gll: Arc<Gll>,
    /// K_ref[q][r] = Σ_m w_m D_mq D_mr: ∫₀¹ ℓ_q′ ℓ_r′ dt (exact).
    pub stiffness: Vec<f64>,
    /// Precurvatures per segment.
    pub pre: Precurvature,
    /// Elements in increasing s.
    pub elements: Vec<Element>,
    /// Arc length of every node.
    pub node_s: Vec<f64>,
    /// Tubes at every node: compact tubes `0..node_np[k]` (present on either neighbouring element).
    pub node_np: Vec<usize>,
    /// Index of the first unknown of every node.
    pub node_dof: Vec<usize>,
    /// Number of unknowns (ψ at every node of every tube there).
    pub n_dof: usize,
    /// Half-bandwidth of the Hessian in this ordering.
    pub bandwidth: usize,
    /// The condition at s = 0 of every compact tube.
    pub base: Vec<BaseCondition>,
}

impl Grid {
    /// The grid of `problem` (built with the element rules as its step rules: `seg.steps`
    /// elements per segment) with elements of degree `degree`.
    pub fn new(problem: Arc<Problem>, gll: Arc<Gll>, actuator: bool, robot: &Robot) -> Self {
        let m = gll.len();
        let (elements, node_s, node_np) = mesh(&problem, &gll);
        let mut node_dof = Vec::with_capacity(node_s.len());
        let mut n_dof = 0;
        for &np in &node_np {
            node_dof.push(n_dof);
            n_dof += np;
        }
        let bandwidth = elements
            .iter()
            .map(|e| {
                let last = e.first + m - 1;
                node_dof[last] + node_np[last] - node_dof[e.first] - 1
            })
            .max()
            .unwrap_or(0);
        Grid {
            pre: Precurvature::of(&problem, robot),
            stiffness: element_stiffness(&gll),
            base: base_conditions(&problem, actuator),
            problem,
            gll,
            elements,
            node_s,
            node_np,
            node_dof,
            n_dof,
            bandwidth,
        }
    }

    /// Whether the configuration's rotation input is `actuator_rotation`.
    pub fn is_actuator(rotation: &Rotation) -> bool {
        matches!(rotation, Rotation::Actuator(_))
    }

    /// Number of present tubes.
    pub fn n(&self) -> usize {
        self.problem.n()
    }

    /// Nodes per element (p + 1).
    pub fn per_element(&self) -> usize {
        self.gll.len()
    }

    /// The unknown of compact tube `j` at node `k` (j < node_np[k]).
    #[inline]
    pub fn dof(&self, k: usize, j: usize) -> usize {
        self.node_dof[k] + j
    }

    /// The value ψ_j(0) is held at, if it is held (node 0's unknowns are the first n).
    pub fn fixed_value(&self, dof: usize) -> Option<f64> {
        match self.base.get(dof) {
            Some(BaseCondition::Fixed(v)) if dof < self.node_np.first().copied().unwrap_or(0) => {
                Some(*v)
            }
            _ => None,
        }
    }

    /// E_jI_j [u*_x, u*_y] of compact tube j on segment `seg`.
    #[inline]
    pub fn kxy(&self, seg: usize, j: usize) -> [f64; 2] {
        self.pre.kxy[seg * self.n() + j]
    }

    /// u*_z of compact tube j on segment `seg`.
    #[inline]
    pub fn uz(&self, seg: usize, j: usize) -> f64 {
        self.pre.uz[seg * self.n() + j]
    }

    /// The element that holds arc length s (clamped to [0, L]) for compact tube `tube`: the
    /// last element starting at or below s on which the tube is present; `None` if the tube
    /// is absent at s or there is no element.
    pub fn element_of(&self, s: f64, tube: Option<usize>) -> Option<usize> {
        if self.elements.is_empty() {
            return None;
        }
        let e = self
            .elements
            .partition_point(|el| el.s0 + el.h < s)
            .min(self.elements.len() - 1);
        let Some(j) = tube else {
            return Some(e);
        };
        let present = |e: usize| self.problem.segments[self.elements[e].seg].np > j;
        if present(e) {
            return Some(e);
        }
        // At (or within rounding of) the tube's end the element below holds it.
        let tiny = 1e-12 * self.problem.length.max(1e-9);
        (e > 0 && present(e - 1) && self.elements[e - 1].s0 + self.elements[e - 1].h >= s - tiny)
            .then(|| e - 1)
    }

    /// ψ of compact tube `j` at s on element `e` by its Lagrange interpolant, from the nodal
    /// values `psi`; `basis` is scratch of p + 1 values.
    pub fn interpolate(&self, psi: &[f64], e: usize, j: usize, s: f64, basis: &mut [f64]) -> f64 {
        let el = &self.elements[e];
        let t = ((s - el.s0) / el.h).clamp(0.0, 1.0);
        self.gll.basis(t, basis);
        (0..self.per_element())
            .map(|q| basis[q] * psi[self.dof(el.first + q, j)])
            .sum()
    }

    /// dψ/ds of compact tube `j` at s on element `e`.
    pub fn derivative(&self, psi: &[f64], e: usize, j: usize, s: f64, basis: &mut [f64]) -> f64 {
        let el = &self.elements[e];
        let t = ((s - el.s0) / el.h).clamp(0.0, 1.0);
        self.gll.basis_derivative(t, basis);
        (0..self.per_element())
            .map(|q| basis[q] * psi[self.dof(el.first + q, j)])
            .sum::<f64>()
            / el.h
    }
}

/// The elements of `p` (`seg.steps` per segment, none on a segment of rounding length) and
/// their GLL nodes: each node's arc length and the number of tubes present there (the larger
/// of the two elements' at a shared node).
fn mesh(p: &Problem, gll: &Gll) -> (Vec<Element>, Vec<f64>, Vec<usize>) {
    let m = gll.len();
    let mut elements = Vec::new();
    let mut node_s = Vec::new();
    let mut node_np: Vec<usize> = Vec::new();
    // Segments far shorter than the robot (cuts that differ by rounding, e.g. a tube's end
    // and another's precurvature step computed as e − curved_length) get no element: an
    // element of length 1e-17 m would give the Newton systems a stiffness G J/h of 1e17.
    for (si, seg) in p.segments.iter().enumerate() {
        if super::contacts::is_tiny(p, si) {
            if let Some(last) = node_np.last_mut() {
                *last = (*last).max(seg.np);
            }
            continue;
        }
        for e in 0..seg.steps {
            let s0 = seg.s0 + (seg.s1 - seg.s0) * e as f64 / seg.steps as f64;
            let s1 = if e + 1 == seg.steps {
                seg.s1
            } else {
                seg.s0 + (seg.s1 - seg.s0) * (e + 1) as f64 / seg.steps as f64
            };
            let first = node_s.len().saturating_sub(1);
            if node_s.is_empty() {
                node_s.push(s0);
                node_np.push(seg.np);
            } else {
                node_np[first] = node_np[first].max(seg.np);
            }
            for q in 1..m {
                node_s.push(if q + 1 == m {
                    s1
                } else {
                    s0 + (s1 - s0) * gll.nodes[q]
                });
                node_np.push(seg.np);
            }
            elements.push(Element {
                seg: si,
                s0,
                h: s1 - s0,
                first,
            });
        }
    }
    (elements, node_s, node_np)
}

/// The reference element's stiffness ∫ φ_q′ φ_r′ by the GLL rule, row-major m × m.
fn element_stiffness(gll: &Gll) -> Vec<f64> {
    let m = gll.len();
    (0..m * m)
        .map(|qr| {
            let (q, r) = (qr / m, qr % m);
            (0..m)
                .map(|k| gll.weights[k] * gll.diff[k * m + q] * gll.diff[k * m + r])
                .sum()
        })
        .collect()
}

/// The condition at s = 0 of every compact tube: its angle held at the target (plus the held
/// transmission's own twist), or, under `actuator_rotation` with a transmission of length
/// d > 0, a torsion spring GJ/d about that angle.
fn base_conditions(p: &Problem, actuator: bool) -> Vec<BaseCondition> {
    (0..p.n())
        .map(|j| {
            let rest = p.target[j] + p.held_twist[j];
            if actuator && p.held[j] > 0.0 {
                BaseCondition::Spring {
                    stiffness: p.tors[j] / p.held[j],
                    rest,
                }
            } else {
                BaseCondition::Fixed(rest)
            }
        })
        .collect()
}

//! The subproblem of one proximal Newton iteration (docs/friction.md, section 4):
//!
//! ```text
//! min_d  gᵀd + ½ dᵀHd + Σ_c b_c |Δφ_c + d_b − d_a|
//! ```
//!
//! over the free unknowns, solved exactly by a primal–dual active-set method: for a guess of
//! the stick set and the slip signs, the stuck pairs of every node are joined (one unknown per
//! cluster of tubes that move as one), the slipping pairs carry f = ±b, the reduced banded
//! system is solved, the stuck torques are recovered node by node from the equilibrium
//! equations, and the sets are updated until they no longer change.

use super::banded::Band;
use super::contacts::Contact;
use super::grid::Grid;

/// The state of one contact in the step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Slip {
    /// The pair sticks: no relative slip at this node in this step, |f| ≤ b.
    #[default]
    Stick,
    /// The outer tube slips forward relative to the inner one (Δφ > 0), f = +b.
    Forward,
    /// The outer tube slips backward (Δφ < 0), f = −b.
    Backward,
}

impl Slip {
    /// +1, −1 or 0.
    pub fn sign(self) -> f64 {
        match self {
            Slip::Stick => 0.0,
            Slip::Forward => 1.0,
            Slip::Backward => -1.0,
        }
    }

    pub(crate) fn of(x: f64) -> Slip {
        if x > 0.0 {
            Slip::Forward
        } else {
            Slip::Backward
        }
    }
}

/// What one contact does in the subproblem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    /// No friction to solve for: no bound, or both angles held.
    Off,
    /// Friction with relative insertion: the smooth term b√(Δφ² + ζ²), part of G.
    Smooth,
    /// The non-smooth term b|Δφ|, solved for here.
    Sharp,
    /// Friction saturated one way (the band): the constant torque σb, part of G.
    Saturated,
}

/// Scratch space of the active-set method.
#[derive(Debug, Clone, Default)]
pub(crate) struct ActiveSet {
    /// Per unknown: its reduced index (`usize::MAX` when its cluster is held) and its offset.
    red: Vec<usize>,
    offset: Vec<f64>,
    /// Per contact: whether its stick constraint is imposed (part of a cluster's tree).
    imposed: Vec<bool>,
    rhs: Vec<f64>,
    hd: Vec<f64>,
    acc: Vec<f64>,
    open: Vec<usize>,
    done: Vec<bool>,
    reduced: Band,
    /// Contacts of each node: `node_contacts[k]..node_contacts[k + 1]`.
    pub node_contacts: Vec<usize>,
    /// Per contact, the contact of the same pair at the next node and at the previous one
    /// (`usize::MAX` where there is none).
    next_pair: Vec<usize>,
    prev_pair: Vec<usize>,
    known: Vec<bool>,
    interior: super::interior::Interior,
}

/// Active-set iterations after which the sets are re-estimated by the interior-point method
/// (once per subproblem). The bounded release of runs ([`release_run`]) moves a slip front
/// most of the way in the first iterations (after a reversal, to within a node or two), so
/// the estimate is left for the subproblems where that has not settled the sets.
const INTERIOR_AFTER: usize = 6;

/// Active-set iterations in which a stuck contact that starts to slip takes the run of stuck
/// contacts of its pair beyond it along (see [`update`]).
const RELEASE_RUNS: usize = 3;

/// Only a contact whose torque exceeds its bound this many times over (a front's first stuck
/// node, which carries the whole step's relative turn) takes its run along.
const RUN_EXCESS: f64 = 2.0;

/// A stuck contact slips when its torque exceeds its bound by more than this fraction. Where a
/// stuck region sits exactly at its bound (the far side of a reversal holds the torque of the
/// slip before it), the recovered torques carry rounding of a few parts in 10¹²; this keeps it
/// from flickering between stick and slip.
const STICK_SLACK: f64 = 1e-9;

/// The data of one subproblem.
pub(crate) struct Subproblem<'a> {
    pub grid: &'a Grid,
    pub contacts: &'a [Contact],
    pub role: &'a [Role],
    pub bound: &'a [f64],
    /// Δφ_c = φ_c(ψ) − φ̄_c at the current iterate.
    pub slip: &'a [f64],
    /// Whether each unknown is held (ψ_j(0) given).
    pub held: &'a [bool],
    pub grad: &'a [f64],
    pub hess: &'a Band,
}

/// The result of [`ActiveSet::solve`].
pub(crate) struct Outcome {
    /// Active-set iterations.
    pub iterations: usize,
    /// Whether the sets settled (the subproblem is solved exactly).
    pub settled: bool,
    /// Whether a reduced system was not positive definite (the caller shifts the Hessian).
    pub indefinite: bool,
}

impl ActiveSet {
    /// Indexes the contacts by node (they are sorted by node).
    pub fn index(&mut self, grid: &Grid, contacts: &[Contact]) {
        self.node_contacts.clear();
        let mut c = 0;
        for k in 0..=grid.node_s.len() {
            while c < contacts.len() && contacts[c].node < k {
                c += 1;
            }
            self.node_contacts.push(c);
        }
        self.next_pair.clear();
        self.next_pair.resize(contacts.len(), usize::MAX);
        self.prev_pair.clear();
        self.prev_pair.resize(contacts.len(), usize::MAX);
        for (c, ct) in contacts.iter().enumerate() {
            let k = ct.node + 1;
            if k >= grid.node_s.len() {
                continue;
            }
            let range = self.node_contacts[k]..self.node_contacts[k + 1];
            if let Some(n) = range
                .into_iter()
                .find(|&n| contacts[n].a == ct.a && contacts[n].b == ct.b)
            {
                self.next_pair[c] = n;
                self.prev_pair[n] = c;
            }
        }
    }

    /// Solves the subproblem from the sets in `state`, leaving the settled sets there, the
    /// step in `d` and the friction torques in `force` (f = ±b where slipping, the
    /// multiplier where stuck; Sharp contacts only).
    pub fn solve(
        &mut self,
        sp: &Subproblem,
        state: &mut [Slip],
        d: &mut Vec<f64>,
        force: &mut [f64],
    ) -> Outcome {
        let n = sp.grid.n_dof;
        d.clear();
        d.resize(n, 0.0);
        let max_iterations = 8 + 2 * sp.contacts.len().min(200);
        for it in 1..=max_iterations {
            let count = self.clusters(sp, state);
            if !self.reduced_step(sp, state, count, d) {
                return Outcome {
                    iterations: it,
                    settled: false,
                    indefinite: true,
                };
            }
            self.recover(sp, state, d, force);
            let runs = (it <= RELEASE_RUNS).then_some((&self.next_pair[..], &self.prev_pair[..]));
            if !update(sp, state, force, d, &self.imposed, runs) {
                return Outcome {
                    iterations: it,
                    settled: true,
                    indefinite: false,
                };
            }
            if it == INTERIOR_AFTER {
                self.interior.estimate(sp, state, d);
            }
        }
        Outcome {
            iterations: max_iterations,
            settled: false,
            indefinite: false,
        }
    }

    /// Joins the unknowns of every node along its stuck Sharp contacts: a spanning forest (a
    /// contact that would close a cycle, or join two held clusters, is not imposed), each tree
    /// rooted at its held unknown if it has one. Sets each unknown's reduced index and offset
    /// (d_i = δ_cluster + offset_i satisfies the imposed constraints d_b − d_a = −Δφ_c).
    /// Returns the number of reduced unknowns.
    fn clusters(&mut self, sp: &Subproblem, state: &[Slip]) -> usize {
        let grid = sp.grid;
        let n = grid.n_dof;
        self.red.clear();
        self.red.resize(n, usize::MAX);
        self.offset.clear();
        self.offset.resize(n, 0.0);
        self.imposed.clear();
        self.imposed.resize(sp.contacts.len(), false);
        let mut next = 0;
        let mut parent = Vec::new();
        for k in 0..grid.node_s.len() {
            parent.clear();
            parent.extend(0..grid.node_np[k]);
            if self.join_node(sp, state, k, &mut parent) {
                self.node_offsets(sp, k, &mut parent);
            }
            next = self.number_node(sp, k, &mut parent, next);
        }
        next
    }

    /// Joins node `k`'s unknowns along its stuck Sharp contacts (union–find in `parent`, the
    /// root of a set its held member when it has one), marking the contacts imposed; whether
    /// any was.
    fn join_node(
        &mut self,
        sp: &Subproblem,
        state: &[Slip],
        k: usize,
        parent: &mut [usize],
    ) -> bool {
        let d0 = sp.grid.node_dof[k];
        let held = |x: usize| sp.held[d0 + x];
        let mut any = false;
        let range = self.node_contacts[k]..self.node_contacts[k + 1];
        for c in range {
            let ct = &sp.contacts[c];
            if sp.role[c] != Role::Sharp || state[c] != Slip::Stick {
                continue;
            }
            let (ra, rb) = (find(parent, ct.a), find(parent, ct.b));
            if ra == rb || (held(ra) && held(rb)) {
                continue;
            }
            if held(rb) {
                parent[ra] = rb;
            } else {
                parent[rb] = ra;
            }
            self.imposed[c] = true;
            any = true;
        }
        any
    }

    /// The offsets of node `k`'s unknowns from their roots along the imposed contacts (a few
    /// passes: trees are small).
    fn node_offsets(&mut self, sp: &Subproblem, k: usize, parent: &mut [usize]) {
        let (d0, np) = (sp.grid.node_dof[k], sp.grid.node_np[k]);
        let range = self.node_contacts[k]..self.node_contacts[k + 1];
        let mut known = std::mem::take(&mut self.known);
        known.clear();
        known.extend((0..np).map(|j| find(parent, j) == j));
        let mut changed = true;
        while changed {
            changed = false;
            for c in range.clone() {
                if !self.imposed[c] {
                    continue;
                }
                let ct = &sp.contacts[c];
                let (a, b) = (d0 + ct.a, d0 + ct.b);
                if known[ct.a] && !known[ct.b] {
                    self.offset[b] = self.offset[a] - sp.slip[c];
                    known[ct.b] = true;
                    changed = true;
                } else if known[ct.b] && !known[ct.a] {
                    self.offset[a] = self.offset[b] + sp.slip[c];
                    known[ct.a] = true;
                    changed = true;
                }
            }
        }
        self.known = known;
    }

    /// Reduced indices of node `k`'s unknowns from `next` on: one per free root, shared by
    /// the members of its set (held sets have none). Returns the next free index.
    fn number_node(
        &mut self,
        sp: &Subproblem,
        k: usize,
        parent: &mut [usize],
        mut next: usize,
    ) -> usize {
        let (d0, np) = (sp.grid.node_dof[k], sp.grid.node_np[k]);
        let held = |x: usize| sp.held[d0 + x];
        for j in 0..np {
            if find(parent, j) == j && !held(j) {
                self.red[d0 + j] = next;
                next += 1;
            }
        }
        for j in 0..np {
            let r = find(parent, j);
            if r != j && !held(r) {
                self.red[d0 + j] = self.red[d0 + r];
            }
        }
        next
    }

    /// Solves the reduced system for δ and sets d = Zδ + offsets; `false` if the reduced matrix
    /// is not positive definite.
    fn reduced_step(
        &mut self,
        sp: &Subproblem,
        state: &[Slip],
        count: usize,
        d: &mut [f64],
    ) -> bool {
        let (h, n) = (sp.hess, sp.grid.n_dof);
        // rhs = −Zᵀ(g + H·offset + Bᵀ f_slip).
        self.hd.resize(n, 0.0);
        h.mul(&self.offset, &mut self.hd);
        self.acc.clear();
        self.acc.extend((0..n).map(|i| sp.grad[i] + self.hd[i]));
        for (c, ct) in sp.contacts.iter().enumerate() {
            if sp.role[c] == Role::Sharp && state[c] != Slip::Stick {
                let f = state[c].sign() * sp.bound[c];
                self.acc[ct.db] += f;
                self.acc[ct.da] -= f;
            }
        }
        self.rhs.clear();
        self.rhs.resize(count, 0.0);
        for i in 0..n {
            if self.red[i] != usize::MAX {
                self.rhs[self.red[i]] -= self.acc[i];
            }
        }
        let w = h.w;
        self.reduced.reset(count, w);
        for i in 0..n {
            let ci = self.red[i];
            if ci == usize::MAX {
                continue;
            }
            for k in 0..=w.min(i) {
                let j = i - k;
                let cj = self.red[j];
                if cj == usize::MAX {
                    continue;
                }
                let v = h.a[i * (w + 1) + k];
                let v = if k > 0 && ci == cj { 2.0 * v } else { v };
                self.reduced.add(ci, cj, v);
            }
        }
        if !self.reduced.cholesky() {
            return false;
        }
        self.reduced.solve(&mut self.rhs);
        for ((di, &o), &r) in d.iter_mut().zip(&self.offset).zip(&self.red) {
            *di = o + if r == usize::MAX { 0.0 } else { self.rhs[r] };
        }
        true
    }

    /// The friction torques: ±b where slipping, and where stuck the multipliers that make every
    /// free unknown's equation hold, g + Hd + Bᵀf = 0, found leaf by leaf up each tree.
    fn recover(&mut self, sp: &Subproblem, state: &[Slip], d: &[f64], force: &mut [f64]) {
        let (grid, n) = (sp.grid, sp.grid.n_dof);
        sp.hess.mul(d, &mut self.hd);
        self.acc.clear();
        self.acc.extend((0..n).map(|i| sp.grad[i] + self.hd[i]));
        for (c, ct) in sp.contacts.iter().enumerate() {
            force[c] = 0.0;
            if sp.role[c] == Role::Sharp && state[c] != Slip::Stick {
                force[c] = state[c].sign() * sp.bound[c];
                self.acc[ct.db] += force[c];
                self.acc[ct.da] -= force[c];
            }
        }
        self.open.clear();
        self.open.resize(grid.n(), 0);
        self.done.clear();
        self.done.resize(sp.contacts.len(), false);
        let (open, done) = (&mut self.open, &mut self.done);
        for k in 0..grid.node_s.len() {
            let range = self.node_contacts[k]..self.node_contacts[k + 1];
            let (d0, np) = (grid.node_dof[k], grid.node_np[k]);
            let mut left = 0;
            for c in range.clone().filter(|&c| self.imposed[c]) {
                open[sp.contacts[c].a] += 1;
                open[sp.contacts[c].b] += 1;
                left += 1;
            }
            while left > 0 {
                let before = left;
                for c in range.clone() {
                    if !self.imposed[c] || done[c] {
                        continue;
                    }
                    let ct = &sp.contacts[c];
                    // A free leaf's equation fixes its one open contact: acc ∓ f = 0.
                    let (leaf, sign) = if open[ct.a] == 1 && !sp.held[d0 + ct.a] {
                        (ct.a, -1.0)
                    } else if open[ct.b] == 1 && !sp.held[d0 + ct.b] {
                        (ct.b, 1.0)
                    } else {
                        continue;
                    };
                    force[c] = -self.acc[d0 + leaf] / sign;
                    self.acc[ct.db] += force[c];
                    self.acc[ct.da] -= force[c];
                    open[ct.a] -= 1;
                    open[ct.b] -= 1;
                    done[c] = true;
                    left -= 1;
                }
                if left == before {
                    break;
                }
            }
            open[..np].iter_mut().for_each(|v| *v = 0);
        }
    }
}

/// Updates the sets from the step and torques; `true` if any changed. A stuck contact whose
/// torque exceeds its bound slips that way; a slipping one whose slip would reverse sticks; a
/// stuck contact not imposed (closing a cycle) slips if its constraint fails.
///
/// With `runs` (the next and previous contact of each pair), a contact that starts to slip
/// by far (more than [`RUN_EXCESS`] times its bound) also takes along stuck contacts of its
/// pair beyond it, as many as its excess torque calls for ([`release_run`]). A stuck chain
/// passes a torque on one node at a time, so without this a slip front would advance by one
/// node per iteration; released too far (the whole run), the contacts whose slip then
/// reverses all stick again at once in the next iteration.
fn update(
    sp: &Subproblem,
    state: &mut [Slip],
    force: &[f64],
    d: &[f64],
    imposed: &[bool],
    runs: Option<(&[usize], &[usize])>,
) -> bool {
    let mut changed = false;
    let mut released = Vec::new();
    for (c, ct) in sp.contacts.iter().enumerate() {
        if sp.role[c] != Role::Sharp {
            continue;
        }
        let after = sp.slip[c] + d[ct.db] - d[ct.da];
        let next = match state[c] {
            Slip::Stick if imposed[c] => {
                if force[c].abs() > sp.bound[c] * (1.0 + STICK_SLACK) {
                    if force[c].abs() > RUN_EXCESS * sp.bound[c] {
                        released.push(c);
                    }
                    Slip::of(force[c])
                } else {
                    Slip::Stick
                }
            }
            Slip::Stick => {
                if after.abs() > 1e-13 {
                    Slip::of(after)
                } else {
                    Slip::Stick
                }
            }
            s => {
                if s.sign() * after < -1e-14 {
                    Slip::Stick
                } else {
                    s
                }
            }
        };
        if next != state[c] {
            state[c] = next;
            changed = true;
        }
    }
    if let Some((next, prev)) = runs {
        for &c in &released {
            release_run(sp, state, force, c, [next, prev]);
        }
    }
    changed
}

/// Releases the stuck contacts of `c`'s pair beyond it (along both `links`), each to slip as
/// `c` now does, until they absorb its excess E = |f_c| − b_c: a released contact k takes
/// a_k = |σ b_k − f_k| of it (its torque moves from f_k to the bound σ b_k).
///
/// Behind a stuck chain the torque of a front that lies too near is passed on to the chain's
/// first node, so E measures how far the front must move (releasing the whole run overshoots).
/// Where `c` already continues a slip of the same sign behind it, the slope of the relative
/// angle jumps at c, and the released contacts take E itself: Σ a_k ≥ E. Where nothing slips
/// behind it (a reversal, a held pair), the relative angle itself jumps at c, the front lies
/// where the quadratic profile of the new slip, g Δθ″ = Δf, meets the old angle, and E grows
/// as the square of its distance: release until (Σ a_k)² ≥ 4 b_c E.
fn release_run(sp: &Subproblem, state: &mut [Slip], force: &[f64], c: usize, links: [&[usize]; 2]) {
    let sigma = state[c].sign();
    let excess = force[c].abs() - sp.bound[c];
    for (side, link) in links.iter().enumerate() {
        let behind = links[1 - side][c];
        let kink =
            behind != usize::MAX && sp.role[behind] == Role::Sharp && state[behind] == state[c];
        let enough = |a: f64| {
            if kink {
                a >= excess
            } else {
                a * a >= 4.0 * sp.bound[c] * excess
            }
        };
        let mut absorbed = 0.0;
        let mut k = link[c];
        while k != usize::MAX
            && sp.role[k] == Role::Sharp
            && state[k] == Slip::Stick
            && !enough(absorbed)
        {
            state[k] = state[c];
            absorbed += (sigma * sp.bound[k] - force[k]).abs();
            k = link[k];
        }
    }
}

/// The root of `x`'s set in the union–find forest `parent`, halving the path.
fn find(parent: &mut [usize], mut x: usize) -> usize {
    while parent[x] != x {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    x
}

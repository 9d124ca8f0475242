//! The search of one step (item 4 of the algorithm): the pairs' root bounds, best first from
//! a max-heap of nodes, then depth first below [`DEPTH_FIRST_LEVEL`], until no bound left
//! beats the best exact value found.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::context::Context;
use super::result::StepBest;
use super::tolerance;
use super::tree::{Node, LEAF_SHIFT};
use crate::geometry::DenseCurve;

/// Tree level from which on a node taken from the best-first heap is resolved depth first
/// (cheaper than the heap when nothing can be pruned, i.e. for deployments that follow the
/// leader).
pub(super) const DEPTH_FIRST_LEVEL: usize = 3;

/// A heap entry: node `node` at `level` of the shorter shape's tree, for the pair (partner,
/// step).
#[derive(Debug, Clone, Copy)]
struct Item {
    bound: f64,
    partner: u32,
    level: u32,
    node: u32,
}

impl PartialEq for Item {
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other) == Ordering::Equal
    }
}
impl Eq for Item {}
impl PartialOrd for Item {
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Item {
    #[inline]
    fn cmp(&self, other: &Self) -> Ordering {
        self.bound.total_cmp(&other.bound)
    }
}

impl<C: DenseCurve> Context<'_, C> {
    /// Whether no tree bound against shape b as the longer one can be below `best`: with
    /// the sample bounds, while `best` is below b's smallest lens radius (as in deployments
    /// that follow the leader), so that bounds are not worth computing; never with exact
    /// bounds.
    #[inline]
    fn stuck(&self, b: usize, best: f64) -> bool {
        !self.exact && (0.0..self.shapes[b].min_rho + self.margin).contains(&best)
    }

    /// Whether an upper bound can still beat `best` by more than the tolerance.
    #[inline]
    fn worth(&self, bound: f64, best: f64) -> bool {
        bound > best + tolerance(best, self.relative)
    }

    /// (shorter, longer) of the pair of active shapes (i, k), i < k; the earlier on ties.
    #[inline]
    fn roles(&self, i: usize, k: usize) -> (usize, usize) {
        if self.shapes[i].len <= self.shapes[k].len {
            (i, k)
        } else {
            (k, i)
        }
    }

    /// Upper bound of |p_a − p_b| at a's sample arc lengths in node (level, q) of a's tree.
    fn bound(&self, trees: &[Vec<Vec<Node>>], a: usize, b: usize, level: usize, q: usize) -> f64 {
        let na = &trees[a][level][q];
        let nodes = &trees[b][level];
        let same = self.shapes[a].len == self.shapes[b].len;
        let x = na.s0 * self.shapes[b].scale;
        let mut qb = ((x as usize) >> (LEAF_SHIFT as usize + level)).min(nodes.len() - 1);
        while qb > 0 && nodes[qb].s0 > na.s0 {
            qb -= 1;
        }
        while qb + 1 < nodes.len() && nodes[qb].s1 < na.s0 {
            qb += 1;
        }
        let mut best = 0.0f64;
        loop {
            let nb = &nodes[qb];
            let (lo, hi) = (na.s0.max(nb.s0), na.s1.min(nb.s1));
            if lo <= hi {
                let d2 = (na.chord(lo) - nb.chord(lo))
                    .norm_squared()
                    .max((na.chord(hi) - nb.chord(hi)).norm_squared());
                let rb = if same { nb.res_a } else { nb.res_b };
                best = best.max(d2.sqrt() + na.res_a + rb);
            }
            if nb.s1 >= na.s1 || qb + 1 == nodes.len() {
                break;
            }
            qb += 1;
        }
        best + self.margin
    }

    /// Resolves node (level, q) of a against b depth first, the child with the higher bound
    /// first, skipping children whose bound does not beat `best`.
    #[allow(clippy::too_many_arguments)]
    fn depth_first(
        &self,
        trees: &[Vec<Vec<Node>>],
        a: usize,
        b: usize,
        level: usize,
        q: usize,
        best: &mut (f64, f64),
        queue: &mut Vec<(f64, usize)>,
        touched: &mut bool,
    ) {
        if level == 0 {
            *touched = true;
            self.leaf(a, b, &trees[a][0][q], best, queue);
            return;
        }
        if self.stuck(b, best.0) {
            // Every bound exceeds the best value (as in deployments that follow the leader):
            // bounds cannot dismiss anything, resolve the leaves directly.
            let leaves = &trees[a][0];
            *touched = true;
            for leaf in &leaves[q << level..((q + 1) << level).min(leaves.len())] {
                self.leaf(a, b, leaf, best, queue);
            }
            return;
        }
        let (c0, c1) = (2 * q, 2 * q + 1);
        let b0 = self.bound(trees, a, b, level - 1, c0);
        let b1 = if c1 < trees[a][level - 1].len() {
            self.bound(trees, a, b, level - 1, c1)
        } else {
            f64::NEG_INFINITY
        };
        let order = if b1 > b0 {
            [(c1, b1), (c0, b0)]
        } else {
            [(c0, b0), (c1, b1)]
        };
        for (c, bound) in order {
            if self.worth(bound, best.0) {
                self.depth_first(trees, a, b, level - 1, c, best, queue, touched);
            }
        }
    }

    /// d(t_k) for active shape k: (value, (partner, s) of the maximum, pairs touched).
    #[inline(never)]
    pub(super) fn step(&self, k: usize) -> StepBest {
        let trees = &self.groups[self.group_of[k]].trees;
        let top = trees[k].len() - 1;
        let roots: Vec<f64> = (0..k)
            .map(|i| {
                let (a, b) = self.roles(i, k);
                self.bound(trees, a, b, top, 0)
            })
            .collect();
        let mut touched = vec![false; k];
        let mut queue = Vec::with_capacity((1 << LEAF_SHIFT) + 1);
        // Seed the best value with one exact candidate, the tip of the shorter shape of the
        // pair of the highest root bound, so that the roots it dismisses never enter the heap.
        let seed = (0..k).fold(0, |m, i| if roots[i] > roots[m] { i } else { m });
        let (a, b) = self.roles(seed, k);
        let (d2, s) = self.candidate2(a, b, self.count - 1);
        let mut best = (d2.sqrt(), s);
        let mut arg = Some((seed, best.1));
        let mut heap = BinaryHeap::with_capacity(4 * k);
        for (i, &bound) in roots.iter().enumerate() {
            if self.worth(bound, best.0) {
                heap.push(Item {
                    bound,
                    partner: i as u32,
                    level: top as u32,
                    node: 0,
                });
            }
        }
        while let Some(item) = heap.pop() {
            if !self.worth(item.bound, best.0) {
                break;
            }
            let i = item.partner as usize;
            let (a, b) = self.roles(i, k);
            let (level, q) = (item.level as usize, item.node as usize);
            if level <= DEPTH_FIRST_LEVEL || self.stuck(b, best.0) {
                let before = best.0;
                self.depth_first(
                    trees,
                    a,
                    b,
                    level,
                    q,
                    &mut best,
                    &mut queue,
                    &mut touched[i],
                );
                if best.0 > before {
                    arg = Some((i, best.1));
                }
                continue;
            }
            let below = trees[a][level - 1].len();
            for c in [2 * q, 2 * q + 1] {
                if c < below {
                    let bound = self.bound(trees, a, b, level - 1, c);
                    if self.worth(bound, best.0) {
                        heap.push(Item {
                            bound,
                            partner: i as u32,
                            level: (level - 1) as u32,
                            node: c as u32,
                        });
                    }
                }
            }
        }
        (best.0, arg, touched.iter().filter(|&&t| t).count())
    }
}

//! Neighbour search: a port of RVO2's agent k-D tree (`KdTree.cc`, agents only).
//!
//! The tree (leaf size 10) keeps its persistent agent permutation, so that the
//! neighbour order (and hence the ORCA line order) is identical to RVO2's,
//! ties included. The selection semantics are those of
//! `Agent::insertAgentNeighbor` ([`insert_agent_neighbor`]): the `max_neighbors` nearest agents with
//! squared distance strictly below `neighbor_dist^2`, sorted by increasing
//! squared distance, ties kept in visiting order; once the list is full
//! the search range shrinks to the current furthest neighbour. The tree's
//! box pruning is exact in floating point (rounding is monotone), so the
//! neighbour *set* equals a brute-force scan's except for ties at the
//! boundary, but the *order* of equal distances (and the boundary tie) is the
//! tree's visiting order. Equal squared distances do occur in f32 in the
//! symmetric Circle scenario: replacing the tree by a brute-force scan in
//! index order reproduces RVO2 bit-for-bit only for the first 568 steps of
//! the 250-agent Circle (it diverges at step 569). With the tree, the whole
//! run is bit-identical.

use super::agent::{insert_agent_neighbor, Agent};
use super::real::Real;
use super::vector2::V2;

const MAX_LEAF_SIZE: usize = 10;

#[derive(Debug, Clone, Copy)]
struct Node<F> {
    begin: usize,
    end: usize,
    left: usize,
    right: usize,
    max_x: F,
    max_y: F,
    min_x: F,
    min_y: F,
}

/// Port of RVO2's agent k-D tree (`KdTree::buildAgentTree`,
/// `KdTree::queryAgentTreeRecursive`). The agent order is kept between
/// builds, as in RVO2 (each build re-partitions the previous order).
#[derive(Debug, Clone, Default)]
pub struct KdTree<F> {
    order: Vec<usize>,
    nodes: Vec<Node<F>>,
}

impl<F: Real> KdTree<F> {
    /// An empty tree.
    pub fn new() -> Self {
        KdTree {
            order: Vec::new(),
            nodes: Vec::new(),
        }
    }

    /// Rebuild over `agents` (new agents are appended to the order).
    pub fn build(&mut self, agents: &[Agent<F>]) {
        if self.order.len() < agents.len() {
            let n0 = self.order.len();
            self.order.extend(n0..agents.len());
            let zero = Node {
                begin: 0,
                end: 0,
                left: 0,
                right: 0,
                max_x: F::ZERO,
                max_y: F::ZERO,
                min_x: F::ZERO,
                min_y: F::ZERO,
            };
            self.nodes.resize(2 * self.order.len() - 1, zero);
        }
        if !self.order.is_empty() {
            self.build_recursive(agents, 0, self.order.len(), 0);
        }
    }

    fn build_recursive(&mut self, agents: &[Agent<F>], begin: usize, end: usize, node: usize) {
        let pos = |k: usize, order: &[usize]| agents[order[k]].position;
        let p = pos(begin, &self.order);
        let (mut max_x, mut min_x, mut max_y, mut min_y) = (p[0], p[0], p[1], p[1]);
        for i in begin + 1..end {
            let p = pos(i, &self.order);
            max_x = max_x.max(p[0]);
            min_x = min_x.min(p[0]);
            max_y = max_y.max(p[1]);
            min_y = min_y.min(p[1]);
        }
        let nd = &mut self.nodes[node];
        nd.begin = begin;
        nd.end = end;
        nd.max_x = max_x;
        nd.min_x = min_x;
        nd.max_y = max_y;
        nd.min_y = min_y;

        if end - begin > MAX_LEAF_SIZE {
            // No leaf node.
            let is_vertical = max_x - min_x > max_y - min_y;
            let axis = if is_vertical { 0 } else { 1 };
            let split_value = F::from_f64(0.5)
                * if is_vertical {
                    max_x + min_x
                } else {
                    max_y + min_y
                };

            let mut left = begin;
            let mut right = end;
            while left < right {
                while left < right && pos(left, &self.order)[axis] < split_value {
                    left += 1;
                }
                while right > left && pos(right - 1, &self.order)[axis] >= split_value {
                    right -= 1;
                }
                if left < right {
                    self.order.swap(left, right - 1);
                    left += 1;
                    right -= 1;
                }
            }
            if left == begin {
                left += 1;
            }

            let left_node = node + 1;
            let right_node = node + 2 * (left - begin);
            self.nodes[node].left = left_node;
            self.nodes[node].right = right_node;
            self.build_recursive(agents, begin, left, left_node);
            self.build_recursive(agents, left, end, right_node);
        }
    }

    /// Squared distance from `p` to the bounding box of `node`
    /// (RVO2's `distSqLeft`/`distSqRight`).
    #[inline]
    fn box_dist_sq(&self, node: usize, p: V2<F>) -> F {
        let nd = &self.nodes[node];
        let a = F::ZERO.max(nd.min_x - p[0]);
        let b = F::ZERO.max(p[0] - nd.max_x);
        let c = F::ZERO.max(nd.min_y - p[1]);
        let d = F::ZERO.max(p[1] - nd.max_y);
        a * a + b * b + c * c + d * d
    }

    /// `Agent::computeNeighbors` (agent part) for agent `me`: fills
    /// `out` with `(squared distance, agent index)`, nearest first.
    pub fn neighbours(&self, agents: &[Agent<F>], me: usize, out: &mut Vec<(F, usize)>) {
        out.clear();
        let a = &agents[me];
        if a.max_neighbors > 0 && !self.order.is_empty() {
            let mut range_sq = a.neighbor_dist * a.neighbor_dist;
            self.query_recursive(agents, me, &mut range_sq, 0, out);
        }
    }

    fn query_recursive(
        &self,
        agents: &[Agent<F>],
        me: usize,
        range_sq: &mut F,
        node: usize,
        out: &mut Vec<(F, usize)>,
    ) {
        let nd = &self.nodes[node];
        if nd.end - nd.begin <= MAX_LEAF_SIZE {
            for &j in &self.order[nd.begin..nd.end] {
                insert_agent_neighbor(agents, me, j, range_sq, out);
            }
        } else {
            let p = agents[me].position;
            let dist_sq_left = self.box_dist_sq(nd.left, p);
            let dist_sq_right = self.box_dist_sq(nd.right, p);
            if dist_sq_left < dist_sq_right {
                if dist_sq_left < *range_sq {
                    self.query_recursive(agents, me, range_sq, nd.left, out);
                    if dist_sq_right < *range_sq {
                        self.query_recursive(agents, me, range_sq, nd.right, out);
                    }
                }
            } else if dist_sq_right < *range_sq {
                self.query_recursive(agents, me, range_sq, nd.right, out);
                if dist_sq_left < *range_sq {
                    self.query_recursive(agents, me, range_sq, nd.left, out);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::orca::testing::Rng;

    /// The k-D tree returns the same neighbour lists as a brute-force scan
    /// with RVO2's insertion semantics (ties aside, which are measure-zero
    /// here).
    #[test]
    fn kd_tree_neighbours_match_brute_force() {
        let mut rng = Rng(12345);
        let agents: Vec<Agent<f64>> = (0..300)
            .map(|_| {
                let p = [rng.range(-40.0, 40.0), rng.range(-40.0, 40.0)];
                Agent::new(p, 8.0, 10, 10.0, 0.5, 1.0)
            })
            .collect();
        let mut tree = KdTree::new();
        tree.build(&agents);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for i in 0..agents.len() {
            tree.neighbours(&agents, i, &mut a);
            b.clear();
            let mut range_sq = 64.0;
            for j in 0..agents.len() {
                insert_agent_neighbor(&agents, i, j, &mut range_sq, &mut b);
            }
            assert_eq!(a, b);
        }
    }
}

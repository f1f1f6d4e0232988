//! RRT-Connect between two free configurations in a `PlanningWorld`, then shortcutting and
//! smoothing of the path found. Seeded through the caller's random source; bounded in nodes
//! and in time.

use std::time::{Duration, Instant};

use rand::Rng;

use super::PlanningWorld;

/// Bounds and resolution of one RRT-Connect search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RrtSettings {
    /// Largest step of an extension (rad, Euclidean in joint space).
    pub step_rad: f64,
    /// Resolution of segment checks (rad, largest joint change between checks).
    pub edge_step_rad: f64,
    /// Most nodes over both trees.
    pub max_nodes: usize,
    /// Longest the search may take.
    pub max_time: Duration,
    /// Shortcut attempts after a path is found.
    pub shortcuts: usize,
}

impl Default for RrtSettings {
    fn default() -> Self {
        Self {
            step_rad: 0.15,
            edge_step_rad: 0.02,
            max_nodes: 20_000,
            max_time: Duration::from_secs(2),
            shortcuts: 100,
        }
    }
}

/// Joint-space (Euclidean) distance (rad).
pub(super) fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A tree: node configurations (flat, `dof` values each, so that the nearest-node scan runs
/// over one array) and each node's parent (the root is its own). An insert-only k-d tree was
/// tried and measured slower: the samples are drawn over the whole box, far from trees grown
/// as chains, and its search then visits most of a deep, lopsided tree (a random walk of
/// 20,000 nodes in 7 joints queried at uniform samples: 1.5 s against the scan's 0.43 s).
struct Tree {
    dof: usize,
    points: Vec<f64>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: &[f64]) -> Self {
        Self {
            dof: root.len().max(1),
            points: root.to_vec(),
            parent: vec![0],
        }
    }

    fn len(&self) -> usize {
        self.parent.len()
    }

    fn node(&self, i: usize) -> &[f64] {
        &self.points[i * self.dof..(i + 1) * self.dof]
    }

    /// The node nearest `to` (the first of equally near ones) and its distance (rad).
    fn nearest(&self, to: &[f64]) -> (usize, f64) {
        let mut best = (0, f64::INFINITY);
        for (i, q) in self.points.chunks_exact(self.dof).enumerate() {
            let d2: f64 = q.iter().zip(to).map(|(a, b)| (a - b) * (a - b)).sum();
            if d2 < best.1 {
                best = (i, d2);
            }
        }
        (best.0, best.1.sqrt())
    }

    /// Adds a node one step from the nearest node toward `to`; its index, or `None` if the
    /// segment is blocked.
    fn extend(&mut self, world: &mut PlanningWorld, to: &[f64], s: &RrtSettings) -> Option<usize> {
        let (near, d) = self.nearest(to);
        let from = self.node(near);
        let new: Vec<f64> = if d <= s.step_rad {
            to.to_vec()
        } else {
            from.iter()
                .zip(to)
                .map(|(a, b)| a + (b - a) * s.step_rad / d)
                .collect()
        };
        if world.segment_free(from, &new, s.edge_step_rad) {
            self.points.extend_from_slice(&new);
            self.parent.push(near);
            Some(self.len() - 1)
        } else {
            None
        }
    }

    /// Configurations from node `i` back to the root.
    fn trace(&self, mut i: usize) -> Vec<Vec<f64>> {
        let mut out = vec![self.node(i).to_vec()];
        while i != 0 {
            i = self.parent[i];
            out.push(self.node(i).to_vec());
        }
        out
    }
}

/// A collision-free joint path from `start` to `goal` (both included), or `None` when the
/// bounds run out first. `goal` must be free; `start` may sit inside the margin (an arm held
/// against an obstacle): the search then leaves it along whatever free segment it finds.
/// Samples are drawn uniformly inside the joint limits (within `2 pi` of zero), within `pi`
/// of the box spanned by `start` and `goal`: a joint turning more than a half turn beyond
/// both ends is never needed, and a tree that wanders there makes a path that swings wide.
pub fn rrt_connect(
    world: &mut PlanningWorld,
    start: &[f64],
    goal: &[f64],
    settings: &RrtSettings,
    rng: &mut impl Rng,
) -> Option<Vec<Vec<f64>>> {
    let started = Instant::now();
    if world.segment_free(start, goal, settings.edge_step_rad) {
        return Some(vec![start.to_vec(), goal.to_vec()]);
    }
    let bounds: Vec<(f64, f64)> = world
        .model()
        .joints()
        .iter()
        .zip(start.iter().zip(goal))
        .map(|(j, (a, b))| {
            let (tau, pi) = (std::f64::consts::TAU, std::f64::consts::PI);
            let (lo, hi) = (a.min(*b) - pi, a.max(*b) + pi);
            (j.lower.max(-tau).max(lo), j.upper.min(tau).min(hi))
        })
        .collect();
    let mut a = Tree::new(start);
    let mut b = Tree::new(goal);
    let mut a_is_start = true;
    let mut sample = vec![0.0; start.len()];
    while a.len() + b.len() < settings.max_nodes && started.elapsed() < settings.max_time {
        for (v, (lo, hi)) in sample.iter_mut().zip(&bounds) {
            *v = if lo < hi {
                rng.random_range(*lo..=*hi)
            } else {
                *lo
            };
        }
        if let Some(new_a) = a.extend(world, &sample, settings) {
            let target = a.node(new_a).to_vec();
            // Connect: grow b toward the new node until it is blocked or reaches it.
            while let Some(nb) = b.extend(world, &target, settings) {
                if dist(b.node(nb), &target) < 1e-12 {
                    let (sa, sb, ia, ib) = if a_is_start {
                        (&a, &b, new_a, nb)
                    } else {
                        (&b, &a, nb, new_a)
                    };
                    let mut path = sa.trace(ia);
                    path.reverse();
                    path.extend(sb.trace(ib).into_iter().skip(1));
                    return Some(path);
                }
                if started.elapsed() >= settings.max_time {
                    break;
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    None
}

/// Shortens `path` (random shortcuts: a free straight segment replaces the waypoints between
/// its ends; then from each waypoint kept, the farthest one it reaches straight), then
/// smooths it: each interior waypoint moves halfway toward the midpoint of its
/// neighbours where both new segments stay free (a few passes). The ends never move.
pub fn shortcut_and_smooth(
    world: &mut PlanningWorld,
    mut path: Vec<Vec<f64>>,
    settings: &RrtSettings,
    rng: &mut impl Rng,
) -> Vec<Vec<f64>> {
    for _ in 0..settings.shortcuts {
        if path.len() < 3 {
            break;
        }
        let i = rng.random_range(0..path.len() - 2);
        let j = rng.random_range(i + 2..path.len());
        if world.segment_free(&path[i], &path[j], settings.edge_step_rad) {
            path.drain(i + 1..j);
        }
    }
    // Greedy: from each kept waypoint, straight on to the farthest one it sees.
    let mut i = 0;
    while i + 2 < path.len() {
        if let Some(j) = (i + 2..path.len())
            .rev()
            .find(|&j| world.segment_free(&path[i], &path[j], settings.edge_step_rad))
        {
            path.drain(i + 1..j);
        }
        i += 1;
    }
    for _ in 0..4 {
        for i in 1..path.len().saturating_sub(1) {
            let moved: Vec<f64> = (0..path[i].len())
                .map(|k| 0.5 * path[i][k] + 0.25 * (path[i - 1][k] + path[i + 1][k]))
                .collect();
            if world.segment_free(&path[i - 1], &moved, settings.edge_step_rad)
                && world.segment_free(&moved, &path[i + 1], settings.edge_step_rad)
            {
                path[i] = moved;
            }
        }
    }
    path
}

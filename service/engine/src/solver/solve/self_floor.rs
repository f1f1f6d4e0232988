//! Self-collision floors: the pairs that overlap at the configuration the solver started or
//! was re-synced at may only not get closer; rebasing them and listing them.

use super::Solver;
use crate::optimizer::BoxOptimizer;

/// A checked self-collision pair that overlapped at the last rebase (and has not left the
/// self-collision margin since): it never pushes the arm away, it only keeps it from getting
/// closer.
#[derive(Debug, Clone, PartialEq)]
pub struct FlooredSelfPair {
    /// One link of the pair.
    pub link_a: String,
    /// The other link.
    pub link_b: String,
    /// The pair's floor: its distance at the rebase, or the farthest since (m); negative when
    /// they overlap.
    pub distance_m: f64,
}

impl<O: BoxOptimizer> Solver<O> {
    /// Takes the distances of the checked self-collision pairs at the current configuration
    /// ([`Solver::current`]) as their floors: a pair that overlaps there costs nothing at
    /// that distance and rises only if it gets closer; the others are ordinary pairs. Each solve raises a floor to the pair's distance at its
    /// output if that is farther (a floored pair may come back to no closer than it has been;
    /// once out of the margin it is a pair like any other). Done at construction; call it
    /// after moving the solver to a measured configuration. Allocation-free.
    pub fn rebase_self_collision(&mut self) {
        self.objective.rebase_self_collision(&self.model, &self.q);
    }

    /// How many pairs [`Solver::floored_self_pairs`] lists. Allocation-free.
    #[must_use]
    pub fn floored_self_pair_count(&self) -> usize {
        self.floored_pairs().count()
    }

    /// The checked pairs (capsule indices) whose floor is below the self-collision margin,
    /// with that floor.
    fn floored_pairs(&self) -> impl Iterator<Item = (&(usize, usize), &f64)> {
        let margin_m = self.objective.terms.self_collision.margin_m;
        let pairs = self.objective.self_pairs();
        pairs
            .iter()
            .zip(self.objective.self_floors_m())
            .filter(move |(_, d)| **d < margin_m)
    }

    /// The floored pairs (overlapping at the last rebase, and not yet out of the margin
    /// since), closest first, with their floor.
    /// Allocates: call it off the real-time path.
    #[must_use]
    pub fn floored_self_pairs(&self) -> Vec<FlooredSelfPair> {
        let capsules = self.objective.capsules();
        let links = self.model.links();
        let mut out: Vec<FlooredSelfPair> = self
            .floored_pairs()
            .map(|(&(i, j), &distance_m)| FlooredSelfPair {
                link_a: links[capsules[i].link].name.clone(),
                link_b: links[capsules[j].link].name.clone(),
                distance_m,
            })
            .collect();
        out.sort_by(|a, b| a.distance_m.total_cmp(&b.distance_m));
        out
    }
}

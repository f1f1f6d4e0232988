//! The weighted sum of all terms, evaluated with its gradient at one configuration.

use glam::{DMat3, DVec3};

use super::context::{ChainState, EvalContext, History, TermBuild};
use super::ee_orientation::rotation_error;
use super::term::{Term, TermValues, Terms, Weights};
use crate::robot::{Kinematics, RobotModel};
use crate::scene::{EnvPair, LinkCapsule};

/// The per-instant objective `sum_j w_j * term_j(q)`, with every buffer it needs.
///
/// Built once per robot; [`Objective::evaluate`] allocates nothing.
#[derive(Debug, Clone)]
pub struct Objective {
    pub(super) kin: Kinematics,
    pub(super) chains: Vec<ChainState>,
    pub(crate) history: History,
    /// Weight per term as used (after the mode is applied).
    pub(crate) weights: Weights,
    /// Values of the last evaluation.
    pub(crate) values: TermValues,
    /// Every term's object (its parameters, e.g. a groove), one field per term.
    pub terms: Terms,
    pub(super) capsules: Vec<LinkCapsule>,
    /// Each capsule's core segment in the base frame at the last evaluation (filled when the
    /// self-collision term is evaluated), and its bounding radius about the segment's
    /// midpoint (m): half the segment plus the radius.
    pub(super) capsule_world: Vec<(DVec3, DVec3)>,
    pub(super) capsule_bound_m: Vec<f64>,
    pub(super) self_pairs: Vec<(usize, usize)>,
    /// Distance of each checked pair at the last rebase (m), aligned with `self_pairs`.
    pub(super) self_floors_m: Vec<f64>,
    pub(super) env_pairs: Vec<EnvPair>,
    /// Scratch of [`Objective::hessian_estimate`]: one row and one sum, `dof` each.
    pub(super) estimate_scratch: (Vec<f64>, Vec<f64>),
    /// Scratch of the estimate's null-space damping: the tips' Jacobian rows stacked
    /// (`6 chains x dof`), their Gram matrix (`6 chains` squared) and the Gram matrix's
    /// inverse applied to the rows (`6 chains x dof`).
    pub(super) null_space_scratch: (Vec<f64>, Vec<f64>, Vec<f64>),
    /// The tips' null-space projector of the last [`Objective::update_null_projector`]
    /// (`dof x dof`), and whether it holds one.
    pub(super) null_projector: Vec<f64>,
    pub(super) null_projector_valid: bool,
}

impl Objective {
    /// An objective for `model`, its history filled with `q0`, goals at the pose of `q0`.
    ///
    /// `log_manipulability_floor[c]` is the singularity threshold `ln m_min` of chain `c`.
    #[must_use]
    pub fn new(
        model: &RobotModel,
        q0: &[f64],
        weights: Weights,
        log_manipulability_floor: Vec<f64>,
    ) -> Self {
        let n = model.dof();
        let mut kin = Kinematics::new(model);
        let _ = kin.update(model, q0);
        let chains = model
            .chains()
            .iter()
            .map(|c| {
                let pose = *kin.link_pose(c.tip);
                ChainState {
                    tip: c.tip,
                    position: pose.translation,
                    rotation: pose.rotation,
                    jacobian: vec![[0.0; 6]; n],
                    goal_position: pose.translation,
                    goal_rotation: pose.rotation,
                }
            })
            .collect();
        Self {
            kin,
            chains,
            history: History::new(q0),
            weights,
            values: TermValues::default(),
            terms: Terms::new(&TermBuild {
                dof: n,
                log_manipulability_floor: &log_manipulability_floor,
            }),
            capsules: Vec::new(),
            capsule_world: Vec::new(),
            capsule_bound_m: Vec::new(),
            self_pairs: Vec::new(),
            self_floors_m: Vec::new(),
            env_pairs: Vec::new(),
            estimate_scratch: (vec![0.0; n], vec![0.0; n]),
            null_space_scratch: {
                let m = 6 * model.chains().len();
                (vec![0.0; m * n], vec![0.0; m * m], vec![0.0; m * n])
            },
            null_projector: vec![0.0; n * n],
            null_projector_valid: false,
        }
    }

    /// Sets the link capsules and the capsule pairs the self-collision term checks, and
    /// sizes the active-pair storage for `max_env_pairs`. Allocates: call at set-up. No pair
    /// has a floor until [`Objective::rebase_self_collision`].
    pub fn set_collision_model(
        &mut self,
        capsules: Vec<LinkCapsule>,
        self_pairs: Vec<(usize, usize)>,
        max_env_pairs: usize,
    ) {
        self.capsule_world = vec![(DVec3::ZERO, DVec3::ZERO); capsules.len()];
        self.capsule_bound_m = capsules
            .iter()
            .map(|c| 0.5 * c.a.distance(c.b) + c.radius_m)
            .collect();
        self.capsules = capsules;
        self.self_floors_m = vec![f64::INFINITY; self_pairs.len()];
        self.self_pairs = self_pairs;
        self.env_pairs = Vec::with_capacity(max_env_pairs);
    }

    /// Takes each checked pair that overlaps at `q` (the start, or a measured configuration)
    /// as floored at its distance there: it costs nothing at that distance and only as it gets
    /// closer (see [`super::SelfCollision`]). The other pairs, those inside the margin
    /// included, are ordinary: they are apart, so keeping them from closing in is the term's
    /// plain job, and flooring them would change how every arm that starts near a margin
    /// moves. Allocation-free.
    ///
    /// # Panics
    /// If `q` does not have one entry per dof.
    pub fn rebase_self_collision(&mut self, model: &RobotModel, q: &[f64]) {
        self.kin.update(model, q).expect("q has one value per dof");
        for (floor, &(i, j)) in self.self_floors_m.iter_mut().zip(&self.self_pairs) {
            let d = self.capsules[i].distance_to_m(&self.capsules[j], &self.kin);
            *floor = if d < 0.0 { d } else { f64::INFINITY };
        }
    }

    /// Raises each floor below the self-collision margin to the pair's distance at the last
    /// evaluated configuration, if that is farther: a floored pair may come back to no closer
    /// than it has been since the rebase, and once it has left the margin it is a pair like
    /// any other. Allocation-free; only the floored pairs are measured.
    pub fn raise_self_floors(&mut self) {
        let margin_m = self.terms.self_collision.margin_m;
        for (floor, &(i, j)) in self.self_floors_m.iter_mut().zip(&self.self_pairs) {
            if *floor < margin_m {
                let d = self.capsules[i].distance_to_m(&self.capsules[j], &self.kin);
                *floor = floor.max(d);
            }
        }
    }

    /// Distance (m) of each checked pair at the last rebase, aligned with
    /// [`Objective::self_pairs`]; `+inf` before the first.
    #[must_use]
    pub fn self_floors_m(&self) -> &[f64] {
        &self.self_floors_m
    }

    /// Sets the active environment pairs for the next evaluations. Allocation-free up to the
    /// capacity given to [`Objective::set_collision_model`]; pairs beyond it are dropped.
    pub fn set_env_pairs(&mut self, pairs: &[EnvPair]) {
        self.env_pairs.clear();
        let room = self.env_pairs.capacity();
        self.env_pairs
            .extend_from_slice(&pairs[..pairs.len().min(room)]);
    }

    /// The link capsules of the collision terms.
    #[must_use]
    pub fn capsules(&self) -> &[LinkCapsule] {
        &self.capsules
    }

    /// The capsule pairs (indices into [`Objective::capsules`]) the self-collision term checks.
    #[must_use]
    pub fn self_pairs(&self) -> &[(usize, usize)] {
        &self.self_pairs
    }

    /// Smallest distance (m) between two checked link capsules at the last evaluation.
    #[must_use]
    pub fn self_distance_m(&self) -> f64 {
        self.self_pairs
            .iter()
            .map(|&(i, j)| self.capsules[i].distance_to_m(&self.capsules[j], &self.kin))
            .fold(f64::INFINITY, f64::min)
    }

    /// Shifts `q` into the motion history as the newest solution.
    pub fn record(&mut self, q: &[f64]) {
        self.history.push(q);
    }

    /// Sets the goal of chain `c` (base frame).
    pub fn set_goal(&mut self, c: usize, position: DVec3, rotation: DMat3) {
        self.chains[c].goal_position = position;
        self.chains[c].goal_rotation = rotation;
    }

    /// Weights in use.
    #[must_use]
    pub fn weights(&self) -> &Weights {
        &self.weights
    }

    /// Sets the weights in use.
    pub fn set_weights(&mut self, weights: Weights) {
        self.weights = weights;
    }

    /// Unweighted term values of the last evaluation.
    #[must_use]
    pub fn values(&self) -> &TermValues {
        &self.values
    }

    /// Kinematics of the last evaluated configuration.
    #[must_use]
    pub fn kinematics(&self) -> &Kinematics {
        &self.kin
    }

    /// Tip position error (m) and rotation error (rad) of chain `c` at the last evaluation.
    #[must_use]
    pub fn chain_error(&self, c: usize) -> (f64, f64) {
        let s = &self.chains[c];
        let e = rotation_error(s.rotation * s.goal_rotation.transpose());
        ((s.position - s.goal_position).length(), e.length())
    }

    /// Objective value at `q`; writes its gradient into `grad`.
    ///
    /// # Panics
    /// If `q` or `grad` does not have one entry per dof.
    pub fn evaluate(&mut self, model: &RobotModel, q: &[f64], grad: &mut [f64]) -> f64 {
        self.evaluate_terms(model, q, grad, &Term::ALL)
    }

    /// Like [`Objective::evaluate`] but over `terms` only (each still at its weight), e.g. to
    /// check one term's gradient alone.
    ///
    /// # Panics
    /// If `q` or `grad` does not have one entry per dof.
    pub fn evaluate_terms(
        &mut self,
        model: &RobotModel,
        q: &[f64],
        grad: &mut [f64],
        terms: &[Term],
    ) -> f64 {
        assert_eq!(q.len(), model.dof(), "one value per dof");
        assert_eq!(grad.len(), model.dof(), "one gradient entry per dof");
        self.kin
            .update(model, q)
            .expect("q has one value per dof (checked above)");
        let need_jacobian = terms
            .iter()
            .any(|t| t.reads_tip_jacobians() && self.weights.get(*t) > 0.0);
        for chain in &mut self.chains {
            let pose = self.kin.link_pose(chain.tip);
            chain.position = pose.translation;
            chain.rotation = pose.rotation;
            if need_jacobian {
                self.kin
                    .jacobian(model, chain.tip, chain.position, &mut chain.jacobian);
            }
        }
        if terms.contains(&Term::SelfCollision) && self.weights.get(Term::SelfCollision) > 0.0 {
            for (w, c) in self.capsule_world.iter_mut().zip(&self.capsules) {
                *w = c.world_segment(self.kin.link_pose(c.link));
            }
        }
        grad.fill(0.0);
        self.values = TermValues::default();
        let ctx = EvalContext {
            model,
            kin: &self.kin,
            q,
            history: &self.history,
            chains: &self.chains,
            capsules: &self.capsules,
            capsule_world: &self.capsule_world,
            capsule_bound_m: &self.capsule_bound_m,
            self_pairs: &self.self_pairs,
            self_floors_m: &self.self_floors_m,
            env_pairs: &self.env_pairs,
            null_projector: self
                .null_projector_valid
                .then_some(self.null_projector.as_slice()),
        };
        let mut total = 0.0;
        for &term in terms {
            let w = self.weights.get(term);
            if w <= 0.0 {
                continue;
            }
            let v = self.terms.eval(term, &ctx, w, grad);
            self.values.0[term as usize] = v;
            total += w * v;
        }
        total
    }
}

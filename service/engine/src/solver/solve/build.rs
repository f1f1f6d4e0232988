//! Building a `Solver`: from a model and capsules, or from a loaded robot (its disabled
//! self-collision pairs dropped); everything the solves use is allocated here.

use super::Solver;
use super::set_configuration::check_configuration;
use crate::config::Robot;
use crate::objective::{Objective, Singularity};
use crate::optimizer::{BoxOptimizer, ProjectedLbfgs};
use crate::robot::{Kinematics, LinkId, Pose, RobotModel};
use crate::scene::{CollisionScene, LinkCapsule, fit_link_capsules, self_collision_pairs};
use crate::solver::{SetConfigurationError, SolverCreateError, SolverSettings};

impl Solver<ProjectedLbfgs> {
    /// A solver for `model` starting at configuration `start`.
    ///
    /// # Errors
    /// [`SolverCreateError`] for invalid settings, a start outside the limits, or a robot
    /// without joints.
    pub fn new(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
    ) -> Result<Self, SolverCreateError> {
        let capsules = fit_link_capsules(&model, |_| 0.05, |_| None);
        Self::with_capsules(model, start, settings, capsules)
    }

    /// A solver with the given link capsules (see [`fit_link_capsules`]).
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn with_capsules(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
        capsules: Vec<LinkCapsule>,
    ) -> Result<Self, SolverCreateError> {
        let mut optimizer = ProjectedLbfgs::new(model.dof(), settings.lbfgs_memory);
        optimizer.gradient_tolerance = settings.gradient_tolerance;
        Solver::with_optimizer(model, start, settings, capsules, optimizer)
    }

    /// A solver for a loaded robot: its starting configuration and `cik.toml` weights.
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn for_robot(robot: &Robot, settings: SolverSettings) -> Result<Self, SolverCreateError> {
        let mut optimizer = ProjectedLbfgs::new(robot.model.dof(), settings.lbfgs_memory);
        optimizer.gradient_tolerance = settings.gradient_tolerance;
        Solver::for_robot_with_optimizer(robot, settings, optimizer)
    }
}

impl<O: BoxOptimizer> Solver<O> {
    /// A solver with the given link capsules and optimizer.
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn with_optimizer(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
        capsules: Vec<LinkCapsule>,
        optimizer: O,
    ) -> Result<Self, SolverCreateError> {
        Self::build(model, start, settings, capsules, optimizer, &[])
    }

    /// The solver, the self-collision pairs between the links of `disabled` never checked.
    fn build(
        model: RobotModel,
        start: &[f64],
        settings: SolverSettings,
        capsules: Vec<LinkCapsule>,
        optimizer: O,
        disabled: &[(LinkId, LinkId)],
    ) -> Result<Self, SolverCreateError> {
        settings.validate()?;
        let n = model.dof();
        if n == 0 {
            return Err(SolverCreateError::NoJoint);
        }
        check_configuration(&model, start)?;
        let mut kin = Kinematics::new(&model);
        kin.update(&model, start)
            .map_err(SetConfigurationError::from)?;
        let start_poses: Vec<Pose> = model
            .chains()
            .iter()
            .map(|c| *kin.link_pose(c.tip))
            .collect();
        // Singularity floor per chain: a fraction of the starting manipulability. With fewer
        // than six joints J J^T is always singular, so the term is off (floor -inf).
        let mut jac = vec![[0.0; 6]; n];
        let floors = model
            .chains()
            .iter()
            .map(|c| {
                kin.jacobian(&model, c.tip, kin.link_pose(c.tip).translation, &mut jac);
                match Singularity::log_manipulability(&jac, 1e-9) {
                    Some((s, _))
                        if c.dofs.len() >= 6 && settings.manipulability_floor_ratio > 0.0 =>
                    {
                        s + settings.manipulability_floor_ratio.ln()
                    }
                    _ => f64::NEG_INFINITY,
                }
            })
            .collect();
        let mut objective = Objective::new(&model, start, settings.weights, floors);
        objective.set_weights(settings.mode.effective_weights(
            &settings.weights,
            &settings,
            f64::INFINITY,
        ));
        let mut self_pairs = self_collision_pairs(
            &model,
            &capsules,
            settings.acm_samples,
            settings.acm_never_m,
        );
        self_pairs.retain(|&(i, j)| {
            let (a, b) = (capsules[i].link, capsules[j].link);
            !disabled.contains(&(a, b)) && !disabled.contains(&(b, a))
        });
        objective.set_collision_model(
            capsules.clone(),
            self_pairs,
            2 * settings.scene.max_active * capsules.len(),
        );
        // A pair closer than the margin at the start may only not get closer.
        objective.rebase_self_collision(&model, start);
        let scene = CollisionScene::new(capsules, settings.scene);
        let reach = super::flags::chain_reaches(&model, &kin);
        Ok(Self {
            model,
            objective,
            optimizer,
            start_poses: start_poses.clone(),
            q: start.to_vec(),
            lower: vec![0.0; n],
            upper: vec![0.0; n],
            grad: vec![0.0; n],
            grad_pose: vec![0.0; n],
            grad_collision: vec![0.0; n],
            reach,
            min_distance_m: f64::INFINITY,
            scene,
            kin_prev: kin,
            scene_seen: None,
            solves_since_reset: 0,
            tips: start_poses.iter().map(|p| (*p, *p)).collect(),
            goals: start_poses
                .iter()
                .map(|p| (p.translation, p.rotation))
                .collect(),
            redundant: n > 6 * start_poses.len(),
            jac: vec![[0.0; 6]; n * start_poses.len()],
            jjt: vec![0.0; 36 * start_poses.len() * start_poses.len()],
            jd: vec![0.0; 6 * start_poses.len()],
            smooth_step: vec![0.0; n],
            hessian: vec![0.0; n * n],
            last_q: vec![f64::NAN; n],
            last_grad: vec![0.0; n],
            attraction_weight: 0.0,
            settings,
        })
    }

    /// A solver for a loaded robot with the given optimizer.
    ///
    /// # Errors
    /// As [`Solver::new`].
    pub fn for_robot_with_optimizer(
        robot: &Robot,
        mut settings: SolverSettings,
        optimizer: O,
    ) -> Result<Self, SolverCreateError> {
        settings.weights = robot.config.weights.to_weights();
        let capsules = robot.link_capsules();
        let model = &robot.model;
        let disabled: Vec<(LinkId, LinkId)> = robot
            .disabled_pairs
            .iter()
            .filter_map(|[a, b]| Some((model.link_id(a)?, model.link_id(b)?)))
            .collect();
        Self::build(
            robot.model.clone(),
            &robot.config.start,
            settings,
            capsules,
            optimizer,
            &disabled,
        )
    }
}

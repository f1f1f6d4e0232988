//! The escape mechanism in the service: the engine's `Escape` on the solver thread, and the
//! planner on a thread of its own. The two talk through bounded channels: the loop sends one
//! job at a time (a buffer allocated once, filled without allocating: the start, the goals
//! and a snapshot of the obstacles, whose shapes are shared, not copied) and takes replies
//! with `try_recv`; it never waits. Replies and what they hold go back to the planner to be
//! freed there.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError};
use std::time::Duration;

use cik_engine::glam::{DMat3, DVec3};
use cik_engine::{
    EeGoal, Escape, EscapePhase, EscapeRequest, EscapeSettings, JointPath, Obstacle, PathCheck,
    Planner, PlanningWorld, SolveStatus, Solver,
};
use cik_schemas::{LoopStats, SolutionFlags};

/// Obstacles a job's snapshot holds (more are left out of the plan's world).
const SNAPSHOT_OBSTACLES: usize = 1024;

/// How often the idle planner looks for a job. It polls rather than blocks so that the
/// solver thread's `try_send` never has a sleeping receiver to wake (a wake takes a lock).
const PLANNER_POLL: Duration = Duration::from_millis(2);

/// What a job asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum JobKind {
    /// A way out from `start` to `goals`.
    Plan,
    /// Whether the last path is still free from waypoint `next`; if not, a new way out.
    Check,
    /// The goals' configuration on the arm's branch, from `start` (after an arrival).
    Retarget,
}

/// One request, in a buffer that travels to the planner and back.
#[derive(Debug)]
struct Job {
    kind: JobKind,
    start: Vec<f64>,
    goals: Vec<(DVec3, DMat3)>,
    obstacles: Vec<Obstacle>,
    next: usize,
}

/// The planner's answer.
#[derive(Debug)]
enum Answer {
    Path(JointPath),
    Clear,
    /// No way out was found (or an IK goal, or a free start).
    Failed,
    /// A retarget's way to the goals' configuration.
    Retargeted(JointPath),
    /// A retarget found no configuration on the arm's branch.
    NoRetarget,
}

/// A reply: the answer and the job's buffer, handed back for the next request.
#[derive(Debug)]
struct Reply {
    answer: Answer,
    job: Option<Box<Job>>,
}

/// The solver side: the state machine and the planner's channels.
pub struct EscapeLink {
    escape: Escape,
    /// The service's default (`--escape`), for goals that do not choose.
    default_on: bool,
    /// The job buffer while no job is out.
    job: Option<Box<Job>>,
    jobs: SyncSender<Box<Job>>,
    replies: Receiver<Box<Reply>>,
    recycle: SyncSender<Box<Reply>>,
    /// Goals handed to the solver (the caller's, or the followed path's sub-goals).
    solve_goals: Vec<EeGoal>,
    /// A reply the planner's full queue could not take yet.
    held: Option<Box<Reply>>,
}

impl std::fmt::Debug for EscapeLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EscapeLink")
            .field("phase", &self.escape.phase())
            .finish_non_exhaustive()
    }
}

impl EscapeLink {
    /// The escape mechanism for `solver` (on if `on`) and its planner thread, which runs
    /// until `stop` is set or this side is dropped. Allocates: call at start-up.
    ///
    /// # Errors
    /// If the thread cannot be spawned.
    pub fn start(
        solver: &Solver,
        on: bool,
        stop: Arc<AtomicBool>,
        avoid_cpu: Option<usize>,
    ) -> anyhow::Result<(Self, std::thread::JoinHandle<()>)> {
        let settings = EscapeSettings::default();
        let mut escape = Escape::new(solver, settings)?;
        escape.set_enabled(on);
        let (jobs_tx, jobs_rx) = std::sync::mpsc::sync_channel::<Box<Job>>(1);
        let (replies_tx, replies_rx) = std::sync::mpsc::sync_channel::<Box<Reply>>(2);
        let (recycle_tx, recycle_rx) = std::sync::mpsc::sync_channel::<Box<Reply>>(4);
        let planner = Planner::new(PlanningWorld::from_solver(solver, 0.0), settings, 0x0E5C);
        let handle = std::thread::Builder::new()
            .name("cik-escape".into())
            .spawn(move || {
                if let Some(cpu) = avoid_cpu {
                    let _ = cik_rt::avoid_cpu(cpu);
                }
                run_planner(planner, &jobs_rx, &replies_tx, &recycle_rx, &stop);
            })?;
        let chains = solver.model().chains().len();
        let job = Box::new(Job {
            kind: JobKind::Plan,
            start: vec![0.0; solver.model().dof()],
            goals: vec![(DVec3::ZERO, DMat3::IDENTITY); chains],
            obstacles: Vec::with_capacity(SNAPSHOT_OBSTACLES),
            next: 0,
        });
        Ok((
            Self {
                escape,
                default_on: on,
                job: Some(job),
                jobs: jobs_tx,
                replies: replies_rx,
                recycle: recycle_tx,
                solve_goals: vec![EeGoal::HOLD_START; chains],
                held: None,
            },
            handle,
        ))
    }

    /// Switches the mechanism on or off for a goal: its own choice, or the service's
    /// default when it has none. Switching off ends an escape under way.
    pub fn set_for_goal(&mut self, on: Option<bool>) {
        self.escape.set_enabled(on.unwrap_or(self.default_on));
    }

    /// Forgets any escape (a configuration was set).
    pub fn reset(&mut self) {
        self.escape.reset();
    }

    /// Whether the solver should keep solving although the arm may have settled: a plan is
    /// being computed or a path followed, or a dead end may be closing.
    pub fn active(&self) -> bool {
        self.escape.needs_solves()
    }

    /// The solution flags of the escape's phase.
    pub fn flags(&self) -> u32 {
        match self.escape.phase() {
            EscapePhase::Planning => SolutionFlags::ESCAPE_PLANNING,
            EscapePhase::Following => SolutionFlags::ESCAPE_FOLLOWING,
            EscapePhase::Failed => SolutionFlags::ESCAPE_FAILED,
            EscapePhase::Off | EscapePhase::Idle | EscapePhase::Arrived => 0,
        }
    }

    /// The solve's position error to the caller's goals (m): the status's own while no path
    /// is followed, else the escape's measure (the solve's goals were sub-goals).
    pub fn position_error_m(&self, status: &SolveStatus) -> f64 {
        if self.escape.phase() == EscapePhase::Following {
            self.escape.goal_error_m()
        } else {
            status.position_error_m
        }
    }

    /// Writes the counts since the start into the status's statistics.
    pub fn write_stats(&self, stats: &mut LoopStats) {
        let c = self.escape.counts();
        stats.escape_dead_ends = c.dead_ends;
        stats.escape_planned = c.plans;
        stats.escape_succeeded = c.completed;
        stats.escape_failed = c.failures;
        stats.escape_replans = c.replans;
    }

    /// Takes the planner's replies (allocation-free: their memory goes back to the planner).
    pub fn poll(&mut self) {
        if let Some(r) = self.held.take()
            && let Err(std::sync::mpsc::TrySendError::Full(r)) = self.recycle.try_send(r)
        {
            self.held = Some(r);
        }
        while let Ok(mut reply) = self.replies.try_recv() {
            if let Some(job) = reply.job.take() {
                self.job = Some(job);
            }
            match &reply.answer {
                Answer::Path(path) => {
                    let _ = self.escape.accept_path(path.as_flat());
                }
                Answer::Clear => self.escape.check_passed(),
                Answer::Failed => self.escape.plan_failed(),
                Answer::Retargeted(path) => {
                    let _ = self.escape.accept_retarget(path.as_flat());
                }
                Answer::NoRetarget => self.escape.retarget_failed(),
            }
            // Freed on the planner's thread; if its queue is full the reply is held until the
            // next poll rather than dropped here (one job is out at a time, so one slot does).
            if let Err(std::sync::mpsc::TrySendError::Full(r)) = self.recycle.try_send(reply) {
                self.held = Some(r);
            }
        }
    }

    /// Before a solve: the goals the solver should solve for (the caller's `goals`, or the
    /// followed path's sub-goals), and the joint attraction set or cleared.
    pub fn prepare(&mut self, solver: &mut Solver, goals: &[EeGoal]) -> &[EeGoal] {
        self.escape.prepare(solver, goals, &mut self.solve_goals);
        &self.solve_goals
    }

    /// After a solve: updates the state machine and sends the job it asks for, if the job
    /// buffer is home (one job is out at a time).
    pub fn observe(&mut self, solver: &Solver, status: &SolveStatus, dt_s: f64) {
        let kind = match self.escape.observe(solver, status, dt_s) {
            EscapeRequest::None => return,
            EscapeRequest::Plan => JobKind::Plan,
            EscapeRequest::Check => JobKind::Check,
            EscapeRequest::Retarget => JobKind::Retarget,
        };
        let Some(mut job) = self.job.take() else {
            return;
        };
        job.kind = kind;
        job.start.copy_from_slice(solver.current());
        job.goals.copy_from_slice(self.escape.goals());
        job.next = self.escape.next_waypoint();
        job.obstacles.clear();
        let room = job.obstacles.capacity();
        job.obstacles.extend(solver.scene().obstacles().take(room));
        match self.jobs.try_send(job) {
            Ok(()) => match kind {
                JobKind::Plan => self.escape.planning_started(),
                JobKind::Check => self.escape.check_started(),
                JobKind::Retarget => self.escape.retarget_started(),
            },
            Err(e) => {
                let mut job = match e {
                    std::sync::mpsc::TrySendError::Full(j)
                    | std::sync::mpsc::TrySendError::Disconnected(j) => j,
                };
                // The snapshot's shapes are shared with the scene: letting go of them here
                // frees nothing.
                job.obstacles.clear();
                self.job = Some(job);
            }
        }
    }
}

/// The planner thread: takes jobs, answers them, frees what the solver thread hands back.
fn run_planner(
    mut planner: Planner,
    jobs: &Receiver<Box<Job>>,
    replies: &SyncSender<Box<Reply>>,
    recycle: &Receiver<Box<Reply>>,
    stop: &AtomicBool,
) {
    let mut last_path: Option<JointPath> = None;
    while !stop.load(Ordering::Relaxed) {
        while recycle.try_recv().is_ok() {}
        let mut job = match jobs.try_recv() {
            Ok(job) => job,
            Err(TryRecvError::Empty) => {
                std::thread::sleep(PLANNER_POLL);
                continue;
            }
            Err(TryRecvError::Disconnected) => return,
        };
        planner.world_mut().set_obstacles(job.obstacles.iter());
        // The last reference to a removed obstacle's shape may be this snapshot's: freed here.
        job.obstacles.clear();
        let answer = match job.kind {
            JobKind::Retarget => match planner.retarget(&job.start, &job.goals) {
                Some(path) => {
                    last_path = Some(path.clone());
                    Answer::Retargeted(path)
                }
                None => Answer::NoRetarget,
            },
            JobKind::Check => {
                let check = last_path
                    .as_ref()
                    .map(|p| planner.check(p, job.next, &job.start, &job.goals));
                match check {
                    Some(PathCheck::Clear) => Answer::Clear,
                    Some(PathCheck::Shortcut(path)) => {
                        last_path = Some(path.clone());
                        Answer::Path(path)
                    }
                    Some(PathCheck::Blocked) | None => plan(&mut planner, &job, &mut last_path),
                }
            }
            JobKind::Plan => plan(&mut planner, &job, &mut last_path),
        };
        let reply = Box::new(Reply {
            answer,
            job: Some(job),
        });
        if replies.send(reply).is_err() {
            return;
        }
    }
}

/// A way out for `job` (its start and goals), kept as the last path when found.
fn plan(planner: &mut Planner, job: &Job, last_path: &mut Option<JointPath>) -> Answer {
    match planner.plan(&job.start, &job.goals) {
        Ok(path) => {
            *last_path = Some(path.clone());
            Answer::Path(path)
        }
        Err(_) => Answer::Failed,
    }
}

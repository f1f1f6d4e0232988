//! The paper's tasks as data: a goal pose per instant and obstacles with a pose per instant,
//! all placed relative to the robot's starting end-effector pose, varied by a seed.

use std::f64::consts::FRAC_PI_2;

use anyhow::{Context, bail};
use cik_engine::glam::{DMat3, DQuat, DVec3};
use cik_engine::{ObstacleShape, Pose};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Time between instants (s): the animation files' 10 ms frames.
pub const DT_S: f64 = 0.01;

/// Which task.
#[derive(Debug, Clone, PartialEq)]
pub enum TaskKind {
    /// Driven down through a table near its edge, then sideways below it.
    AroundTable,
    /// Experiment 2: the same path through the table's centre.
    TableCentre,
    /// A square traced twice; a cube moves into the first edge.
    SquareTracing,
    /// 90-degree rotations about x, y, z at a fixed position; three spheres move in.
    IsolatedRotations,
    /// A goal file in the reference format (`t;x,y,z;qw,qx,qy,qz`, offsets from the start).
    Animation(std::path::PathBuf),
}

impl TaskKind {
    /// Short name used in file names and tables.
    pub fn name(&self) -> String {
        match self {
            Self::AroundTable => "around-table".into(),
            Self::TableCentre => "table-centre".into(),
            Self::SquareTracing => "square-tracing".into(),
            Self::IsolatedRotations => "isolated-rotations".into(),
            Self::Animation(p) => format!(
                "animation-{}",
                p.file_name().map_or("file".into(), |f| f.to_string_lossy())
            ),
        }
    }
}

/// Every parameter of the three tasks, in one place (the report prints them).
pub const PARAMETERS: &str = "\
All positions are relative to the starting end-effector pose (p0, R0); u is the horizontal \
unit vector from the base towards p0, v = z x u, z is up. One instant is 10 ms.
- Around Table (8 s): R0 held; the goal descends 0.30 m below p0 (smoothstep, 0-4 s), then \
moves 0.15 m along v (4-8 s). Table: a 0.30 x 0.40 x 0.02 m box (u, v, z), top 0.12 m below \
p0, extending along +u from its near (base-side) edge, which lies d = 0-1 cm (seeded) \
behind the path: the path runs through the table at its edge, so the tip and wrist would cut \
the table and must go around the edge. (Measured on ur5: with d = 2 cm or more, CIK stays \
above the table, the local minimum of Experiment 2.) Seeded: d, top height +-1 cm, phase \
timing +-0.3 s.
- Table Centre (Experiment 2): the same path and table, the table centred on the path.
- Square Tracing (8 s): R0 held; the goal traces the square p0 -> p0 + 0.2v -> p0 + 0.2v + \
0.2z -> p0 + 0.2z -> p0 twice (1 s per edge, linear). A cube of 0.10 m edge starts 0.45 m \
beyond the square along +u and moves in (0.5-2.5 s, +-0.3 s seeded) to sit on the midpoint \
of the first edge (+-2 cm seeded in u and z): the path runs through it.
- Isolated Rotations (12 s): p0 held; the goal rotates R0 by 90 degrees about the base x \
axis and back, then y, then z (1 s out, 1 s back, smoothstep, each twice in a row). Three \
spheres (radius 0.05, 0.06, 0.07 m) start 0.6 m out and move in (1-3 s, +-0.3 s seeded) to \
4 cm (+-1 cm seeded) from the link capsules at 40 %, 65 % and 85 % of the chain, on the \
+v, -v and +z sides; they stay there.";

/// An obstacle and its pose at every instant.
#[derive(Debug, Clone)]
pub struct TaskObstacle {
    pub id: u32,
    pub shape: ObstacleShape,
    /// Pose per instant (one entry: static).
    pub poses: Vec<Pose>,
}

impl TaskObstacle {
    pub fn pose_at(&self, k: usize) -> Pose {
        self.poses[k.min(self.poses.len() - 1)]
    }

    pub fn is_static(&self) -> bool {
        self.poses.len() == 1
    }
}

/// A task instance for one robot and seed.
#[derive(Debug, Clone)]
pub struct Task {
    pub kind: TaskKind,
    pub seed: u64,
    /// Goal (position m, rotation) of the first chain at every instant, base frame.
    pub goals: Vec<(DVec3, DQuat)>,
    pub obstacles: Vec<TaskObstacle>,
}

/// Where a task is placed: the start pose and points along the arm at the start.
#[derive(Debug, Clone)]
pub struct Anchor {
    pub start: Pose,
    /// (centre, radius) of link capsules along the chain at the start, base to tip.
    pub arm: Vec<(DVec3, f64)>,
}

fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A value in `[lo, hi]` drawn from `rng`.
fn jitter(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo..=hi)
}

impl Task {
    /// Builds `kind` for the robot whose start is `anchor`, varied by `seed`.
    pub fn build(kind: &TaskKind, anchor: &Anchor, seed: u64) -> anyhow::Result<Self> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p0 = anchor.start.translation;
        let r0 = DQuat::from_mat3(&anchor.start.rotation).normalize();
        let horizontal = DVec3::new(p0.x, p0.y, 0.0);
        let u = if horizontal.length() > 0.05 {
            horizontal.normalize()
        } else {
            DVec3::X
        };
        let v = DVec3::Z.cross(u);
        let frame = DMat3::from_cols(u, v, DVec3::Z);
        let (goals, obstacles) = match kind {
            TaskKind::AroundTable | TaskKind::TableCentre => {
                let n = 800;
                let shift = jitter(&mut rng, -0.3, 0.3);
                let goals = (0..n)
                    .map(|k| {
                        let t = k as f64 * DT_S;
                        let down = 0.30 * smoothstep((t - shift.max(0.0)) / 4.0);
                        let side = 0.15 * smoothstep((t - 4.0 - shift) / 4.0);
                        (p0 - DVec3::Z * down + v * side, r0)
                    })
                    .collect();
                let top = 0.12 + jitter(&mut rng, -0.01, 0.01);
                let half = DVec3::new(0.15, 0.20, 0.01);
                let along = if *kind == TaskKind::TableCentre {
                    0.0
                } else {
                    half.x - jitter(&mut rng, 0.0, 0.01)
                };
                let centre = p0 + u * along - DVec3::Z * (top + half.z);
                let table = TaskObstacle {
                    id: 1,
                    shape: ObstacleShape::Box {
                        half_extents_m: half,
                    },
                    poses: vec![Pose::new(frame, centre)],
                };
                (goals, vec![table])
            }
            TaskKind::SquareTracing => {
                let n = 800;
                let corners = [
                    p0,
                    p0 + v * 0.2,
                    p0 + v * 0.2 + DVec3::Z * 0.2,
                    p0 + DVec3::Z * 0.2,
                ];
                let goals = (0..n)
                    .map(|k| {
                        let t = (k as f64 * DT_S) % 4.0;
                        let edge = (t as usize).min(3);
                        let f = t - edge as f64;
                        let a = corners[edge];
                        let b = corners[(edge + 1) % 4];
                        (a + (b - a) * f, r0)
                    })
                    .collect();
                let t_in = 0.5 + jitter(&mut rng, -0.3, 0.3);
                let target = p0
                    + v * 0.1
                    + u * jitter(&mut rng, -0.02, 0.02)
                    + DVec3::Z * jitter(&mut rng, -0.02, 0.02);
                let from = target + u * 0.45;
                let poses = (0..n)
                    .map(|k| {
                        let f = ((k as f64 * DT_S - t_in) / 2.0).clamp(0.0, 1.0);
                        Pose::new(frame, from + (target - from) * f)
                    })
                    .collect();
                let cube = TaskObstacle {
                    id: 1,
                    shape: ObstacleShape::Box {
                        half_extents_m: DVec3::splat(0.05),
                    },
                    poses,
                };
                (goals, vec![cube])
            }
            TaskKind::IsolatedRotations => {
                let n = 1200;
                let axes = [DVec3::X, DVec3::Y, DVec3::Z];
                let goals = (0..n)
                    .map(|k| {
                        let t = k as f64 * DT_S;
                        let seg = ((t / 4.0) as usize).min(2);
                        let local = t - 4.0 * seg as f64;
                        let phase = local % 2.0;
                        let angle = FRAC_PI_2
                            * if phase < 1.0 {
                                smoothstep(phase)
                            } else {
                                1.0 - smoothstep(phase - 1.0)
                            };
                        (
                            p0,
                            (DQuat::from_axis_angle(axes[seg], angle) * r0).normalize(),
                        )
                    })
                    .collect();
                if anchor.arm.len() < 2 {
                    bail!("the chain has too few link capsules to place the spheres");
                }
                let mut spheres = Vec::new();
                for (i, (frac, radius, side)) in
                    [(0.40, 0.05, v), (0.65, 0.06, -v), (0.85, 0.07, DVec3::Z)]
                        .into_iter()
                        .enumerate()
                {
                    let at = ((anchor.arm.len() - 1) as f64 * frac).round() as usize;
                    let (centre, link_r) = anchor.arm[at];
                    let gap = 0.04 + jitter(&mut rng, -0.01, 0.01);
                    let target = centre + side * (link_r + radius + gap);
                    let from = target + side * 0.6;
                    let t_in = 1.0 + jitter(&mut rng, -0.3, 0.3);
                    let poses = (0..n)
                        .map(|k| {
                            let f = smoothstep((k as f64 * DT_S - t_in) / 2.0);
                            Pose::new(DMat3::IDENTITY, from + (target - from) * f)
                        })
                        .collect();
                    spheres.push(TaskObstacle {
                        id: i as u32 + 1,
                        shape: ObstacleShape::Sphere { radius_m: radius },
                        poses,
                    });
                }
                (goals, spheres)
            }
            TaskKind::Animation(path) => {
                let goals = read_animation(path, &anchor.start)?;
                (goals, Vec::new())
            }
        };
        Ok(Self {
            kind: kind.clone(),
            seed,
            goals,
            obstacles,
        })
    }
}

/// Reads a goal file in the reference format: `t;x,y,z;qw,qx,qy,qz` per 10 ms frame, a
/// position offset (base frame) and a rotation applied to the start orientation.
pub fn read_animation(path: &std::path::Path, start: &Pose) -> anyhow::Result<Vec<(DVec3, DQuat)>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let r0 = DQuat::from_mat3(&start.rotation).normalize();
    let mut goals = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(';').collect();
        let nums = |s: &str| -> anyhow::Result<Vec<f64>> {
            s.split(',')
                .map(|v| v.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .with_context(|| format!("{}:{}: bad number in `{s}`", path.display(), i + 1))
        };
        if fields.len() != 3 {
            bail!(
                "{}:{}: expected `t;x,y,z;qw,qx,qy,qz`",
                path.display(),
                i + 1
            );
        }
        let p = nums(fields[1])?;
        let q = nums(fields[2])?;
        if p.len() != 3 || q.len() != 4 || p.iter().chain(&q).any(|v| !v.is_finite()) {
            bail!(
                "{}:{}: expected 3 + 4 finite numbers",
                path.display(),
                i + 1
            );
        }
        let rot = DQuat::from_xyzw(q[1], q[2], q[3], q[0]);
        if rot.length() < 1e-6 {
            bail!("{}:{}: zero quaternion", path.display(), i + 1);
        }
        goals.push((
            start.translation + DVec3::new(p[0], p[1], p[2]),
            (rot.normalize() * r0).normalize(),
        ));
    }
    if goals.is_empty() {
        bail!("{}: no frames", path.display());
    }
    Ok(goals)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn anchor() -> Anchor {
        Anchor {
            start: Pose::new(DMat3::IDENTITY, DVec3::new(0.5, 0.1, 0.4)),
            arm: vec![
                (DVec3::new(0.0, 0.0, 0.2), 0.06),
                (DVec3::new(0.2, 0.0, 0.5), 0.05),
                (DVec3::new(0.4, 0.1, 0.45), 0.04),
            ],
        }
    }

    #[test]
    fn tasks_are_deterministic_per_seed_and_vary_across_seeds() {
        for kind in [
            TaskKind::AroundTable,
            TaskKind::SquareTracing,
            TaskKind::IsolatedRotations,
        ] {
            let a = Task::build(&kind, &anchor(), 3).unwrap();
            let b = Task::build(&kind, &anchor(), 3).unwrap();
            let c = Task::build(&kind, &anchor(), 4).unwrap();
            let last = |t: &Task| t.obstacles[0].pose_at(usize::MAX).translation;
            assert_eq!(last(&a), last(&b), "{kind:?}");
            assert_ne!(last(&a), last(&c), "{kind:?}");
            assert_eq!(a.goals.len(), b.goals.len());
        }
    }

    #[test]
    fn the_table_path_crosses_the_table_inside_its_edge_or_centre() {
        let an = anchor();
        for (kind, centred) in [
            (TaskKind::AroundTable, false),
            (TaskKind::TableCentre, true),
        ] {
            let t = Task::build(&kind, &an, 1).unwrap();
            let table = t.obstacles[0].pose_at(0);
            let ObstacleShape::Box { half_extents_m: h } = t.obstacles[0].shape else {
                panic!("table is a box");
            };
            // The path's vertical line in the table's frame.
            let local = table.inverse().transform_point(an.start.translation);
            assert!(
                local.x.abs() <= h.x + 1e-9 && local.y.abs() <= h.y,
                "{kind:?} misses the table"
            );
            if centred {
                assert!(local.x.abs() < 1e-9);
            } else {
                assert!(
                    (-1e-9..=0.010_001).contains(&(h.x + local.x)),
                    "{}",
                    h.x + local.x
                );
            }
            let lowest = t.goals.iter().map(|g| g.0.z).fold(f64::INFINITY, f64::min);
            assert!(
                lowest < table.translation.z - h.z,
                "the path goes below the table"
            );
        }
    }

    #[test]
    fn animation_files_read_w_first_and_reject_garbage() {
        let dir = std::env::temp_dir().join(format!("cik-anim-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let good = dir.join("good");
        std::fs::write(
            &good,
            "0.0;0.0,0.0,0.0;1.0,0.0,0.0,0.0\n0.01;0.1,0,0;0.7071068,0,0,0.7071068\n",
        )
        .unwrap();
        let start = Pose::new(DMat3::IDENTITY, DVec3::new(1.0, 0.0, 0.0));
        let g = read_animation(&good, &start).unwrap();
        assert_eq!(g.len(), 2);
        assert!((g[1].0 - DVec3::new(1.1, 0.0, 0.0)).length() < 1e-12);
        let yaw = g[1].1.to_euler(cik_engine::glam::EulerRot::ZYX).0;
        assert!((yaw - FRAC_PI_2).abs() < 1e-6, "w comes first: yaw {yaw}");
        let bad = dir.join("bad");
        std::fs::write(&bad, "0.0;0.0,nan,0.0;1.0,0.0,0.0,0.0\n").unwrap();
        assert!(read_animation(&bad, &start).is_err());
        std::fs::write(&bad, "0.0;0.0,0.0;1.0,0.0,0.0,0.0\n").unwrap();
        assert!(read_animation(&bad, &start).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}

//! `--describe`: the robot as the solver sees it (joints, start pose, link capsules and the
//! self-collision pairs checked), as a table or as one JSON object (`--json`).

use cik_engine::{JointKind, Kinematics, LinkCapsule, LinkGeometry, Robot, RobotModel, Solver};
use serde_json::{Value, json};

/// Prints the description of `robot` with the collision model `solver` was built with.
pub(crate) fn print(robot: &Robot, solver: &Solver, as_json: bool) -> anyhow::Result<()> {
    if as_json {
        println!("{}", serde_json::to_string_pretty(&to_json(robot, solver))?);
        return Ok(());
    }
    let model = &robot.model;
    println!(
        "robot {} ({}): {} dof, {} links, {} chain(s), schema v{}",
        robot.config.name,
        robot.dir.display(),
        model.dof(),
        model.links().len(),
        model.chains().len(),
        cik_schemas::SCHEMA_VERSION
    );
    println!(
        "{:<24} {:>10} {:>10} {:>10} {:>10}",
        "joint", "lower", "upper", "vmax", "start"
    );
    for (joint, q0) in model.joints().iter().zip(&robot.config.start) {
        println!(
            "{:<24} {:>10.4} {:>10.4} {:>10.4} {:>10.4}",
            joint.name, joint.lower, joint.upper, joint.velocity_limit, q0
        );
    }
    let mut kin = Kinematics::new(model);
    kin.update(model, &robot.config.start)?;
    println!("forward kinematics at the starting configuration (base frame):");
    for chain in model.chains() {
        for &link in &chain.links {
            let pose = kin.link_pose(link);
            let (p, q) = (pose.translation, pose.quaternion());
            println!(
                "  {:<28} p = [{:>8.4} {:>8.4} {:>8.4}] m  q(xyzw) = [{:>7.4} {:>7.4} {:>7.4} {:>7.4}]",
                model.links()[link].name,
                p.x,
                p.y,
                p.z,
                q.x,
                q.y,
                q.z,
                q.w
            );
        }
    }
    let capsules = solver.objective().capsules();
    println!("collision capsules (link frame):");
    for (id, link) in model.links().iter().enumerate() {
        let mine: Vec<&LinkCapsule> = capsules.iter().filter(|c| c.link == id).collect();
        if mine.is_empty() {
            println!("  {:<28} none", link.name);
        }
        for c in mine {
            let mesh = mesh_of(model, c)
                .map(|m| format!("  mesh {m}"))
                .unwrap_or_default();
            println!(
                "  {:<28} a = [{:>8.4} {:>8.4} {:>8.4}] b = [{:>8.4} {:>8.4} {:>8.4}] m  r = {:.4} m  {}{mesh}",
                link.name,
                c.a.x,
                c.a.y,
                c.a.z,
                c.b.x,
                c.b.y,
                c.b.z,
                c.radius_m,
                c.source.name(),
            );
        }
    }
    let pairs = pair_names(model, solver);
    println!("self-collision pairs checked ({}):", pairs.len());
    for (a, b) in pairs {
        println!("  {a} - {b}");
    }
    let floored = solver.floored_self_pairs();
    if !floored.is_empty() {
        println!(
            "overlapping at the start, may only not get closer ({}):",
            floored.len()
        );
        for p in floored {
            let overlap_mm = -p.distance_m * 1e3;
            println!("  {} - {}  overlap {overlap_mm:.1} mm", p.link_a, p.link_b);
        }
    }
    let held = model.held_joints();
    if !held.is_empty() {
        println!("joints off the chains, held (rad or m):");
        for j in held {
            println!("  {:<28} {:>10.4}", j.name, j.value);
        }
    }
    Ok(())
}

/// The mesh file(s) a capsule was fitted to, `;`-separated, if any.
fn mesh_of(model: &RobotModel, capsule: &LinkCapsule) -> Option<String> {
    let elements = &model.links()[capsule.link].collision;
    let meshes: Vec<String> = elements
        .iter()
        .enumerate()
        .filter(|(i, _)| capsule.element.is_none_or(|e| e == *i))
        .filter_map(|(_, e)| match &e.geometry {
            LinkGeometry::Mesh { path, .. } => Some(path.display().to_string()),
            _ => None,
        })
        .collect();
    (!meshes.is_empty()).then(|| meshes.join(";"))
}

/// The self-collision pairs the solver checks, as link names.
fn pair_names(model: &RobotModel, solver: &Solver) -> Vec<(String, String)> {
    let capsules = solver.objective().capsules();
    let name = |i: usize| model.links()[capsules[i].link].name.clone();
    solver
        .objective()
        .self_pairs()
        .iter()
        .map(|&(i, j)| (name(i), name(j)))
        .collect()
}

/// The description as one JSON object. Infinite joint limits (continuous joints) are `null`.
fn to_json(robot: &Robot, solver: &Solver) -> Value {
    let model = &robot.model;
    let capsules = solver.objective().capsules();
    let links: Vec<Value> = model
        .links()
        .iter()
        .enumerate()
        .map(|(id, link)| {
            let mine: Vec<Value> = capsules
                .iter()
                .filter(|c| c.link == id)
                .map(|c| {
                    json!({
                        "a_m": c.a.to_array(),
                        "b_m": c.b.to_array(),
                        "radius_m": c.radius_m,
                        "source": c.source.name(),
                        "mesh": mesh_of(model, c),
                    })
                })
                .collect();
            json!({ "name": link.name, "capsules": mine })
        })
        .collect();
    let finite = |v: f64| v.is_finite().then_some(v);
    let joints: Vec<Value> = model
        .joints()
        .iter()
        .zip(&robot.config.start)
        .map(|(j, q0)| {
            let kind = match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Continuous => "continuous",
                JointKind::Prismatic => "prismatic",
            };
            json!({
                "name": j.name,
                "kind": kind,
                "lower": finite(j.lower),
                "upper": finite(j.upper),
                "velocity_limit": finite(j.velocity_limit),
                "start": q0,
            })
        })
        .collect();
    let chains: Vec<Value> = model
        .chains()
        .iter()
        .map(|c| {
            let names: Vec<&str> = c
                .links
                .iter()
                .map(|&l| model.links()[l].name.as_str())
                .collect();
            json!({
                "base": model.links()[c.base].name,
                "tip": model.links()[c.tip].name,
                "links": names,
            })
        })
        .collect();
    let pairs: Vec<[String; 2]> = pair_names(model, solver)
        .into_iter()
        .map(|(a, b)| [a, b])
        .collect();
    json!({
        "name": robot.config.name,
        "dof": model.dof(),
        "links": links,
        "joints": joints,
        "chains": chains,
        "self_collision_pairs": pairs,
        "floored_self_pairs": solver
            .floored_self_pairs()
            .into_iter()
            .map(|p| json!({ "a": p.link_a, "b": p.link_b, "distance_m": p.distance_m }))
            .collect::<Vec<_>>(),
        "held_joints": model
            .held_joints()
            .iter()
            .map(|j| json!({ "name": j.name, "value": j.value }))
            .collect::<Vec<_>>(),
    })
}

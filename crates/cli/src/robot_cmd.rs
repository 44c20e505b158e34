//! `interplay robot info <h1|file.urdf|file.yaml>`: joints, limits, gains, masses, keypoints.

use std::fmt::Write as _;

use anyhow::Result;
use interplay_robot::{Robot, RobotModel, RobotTarget};
use serde_json::{Value, json};

/// Resolves `target` (see [`interplay_robot::RobotTarget`]).
fn load(target: &str) -> Result<RobotTarget> {
    Ok(RobotTarget::resolve(target)?)
}

/// `interplay robot list`: each built-in robot's name and description.
pub fn list() -> String {
    let mut s = String::new();
    for r in interplay_robot::BUILTIN {
        let _ = writeln!(s, "{:<6} {}", r.name, r.description);
    }
    s
}

fn fmt_axis(joint: &interplay_robot::Joint) -> String {
    let a = joint.axis;
    format!("({:.3}, {:.3}, {:.3})", a.x, a.y, a.z)
}

/// A human-readable description of a robot: joints in `q` order with type, axis, limits,
/// effort, velocity (and kp/kd/default when a config is known), links with masses, total
/// mass and keypoints.
pub fn info(target: &str) -> Result<String> {
    let t = load(target)?;
    let m = &t.model;
    let mut s = String::new();
    writeln!(s, "robot: {} ({})", m.name, t.source)?;
    writeln!(
        s,
        "{} joints ({} actuated), {} links, total mass: {:.3} kg",
        m.joints.len(),
        m.dof(),
        m.links.len(),
        m.total_mass()
    )?;
    write_joints(&mut s, &t)?;
    write_links(&mut s, m)?;
    if let Some(robot) = &t.robot {
        write_keypoints(&mut s, robot)?;
    }
    Ok(s)
}

fn write_joints(s: &mut String, t: &RobotTarget) -> Result<()> {
    let m = &t.model;
    writeln!(s, "\njoints (q order):")?;
    write!(
        s,
        "  {:>3}  {:<28} {:<10} {:<24} {:>8} {:>8} {:>8} {:>8}",
        "q", "name", "type", "axis", "lower", "upper", "effort", "velocity"
    )?;
    if t.robot.is_some() {
        write!(s, " {:>7} {:>6} {:>8}", "kp", "kd", "default")?;
    }
    writeln!(s)?;
    for (i, joint) in m.joints.iter().enumerate() {
        let dof = m.dof_of_joint(i);
        let q = dof.map_or("-".to_string(), |d| d.to_string());
        write!(
            s,
            "  {:>3}  {:<28} {:<10} {:<24} {:>8.3} {:>8.3} {:>8.1} {:>8.1}",
            q,
            joint.name,
            joint.kind.as_str(),
            fmt_axis(joint),
            joint.limit.lower,
            joint.limit.upper,
            joint.limit.effort,
            joint.limit.velocity
        )?;
        if let (Some(robot), Some(d)) = (&t.robot, dof) {
            let r = robot.resolved();
            write!(
                s,
                " {:>7.1} {:>6.1} {:>8.3}",
                r.kp[d], r.kd[d], r.default_q[d]
            )?;
        }
        writeln!(s)?;
    }
    Ok(())
}

fn write_links(s: &mut String, m: &RobotModel) -> Result<()> {
    writeln!(s, "\nlinks:")?;
    writeln!(
        s,
        "  {:>3}  {:<28} {:>9}  {:>10}  parent joint",
        "#", "name", "mass (kg)", "collisions"
    )?;
    for (i, link) in m.links.iter().enumerate() {
        let parent = link
            .parent_joint
            .map_or("(floating base)", |j| m.joints[j].name.as_str());
        writeln!(
            s,
            "  {:>3}  {:<28} {:>9.3}  {:>10}  {}",
            i,
            link.name,
            link.inertial.mass,
            link.collisions.len(),
            parent
        )?;
    }
    writeln!(s, "  total mass: {:.3} kg", m.total_mass())?;
    Ok(())
}

fn write_keypoints(s: &mut String, robot: &Robot) -> Result<()> {
    let kps = robot.keypoints();
    let m = &robot.model;
    writeln!(
        s,
        "\nkeypoints ({}: {} links + {} extended):",
        kps.len(),
        m.links.len(),
        kps.len() - m.links.len()
    )?;
    for p in kps.points.iter().skip(m.links.len()) {
        let o = p.offset;
        writeln!(
            s,
            "  {:<20} = {} + ({}, {}, {})",
            p.name, m.links[p.link].name, o.x, o.y, o.z
        )?;
    }
    let r = robot.resolved();
    writeln!(s, "anchor body: {}", m.links[r.anchor_link].name)?;
    let feet: Vec<&str> = r.feet.iter().map(|&l| m.links[l].name.as_str()).collect();
    writeln!(s, "feet: {}", feet.join(", "))?;
    writeln!(s, "action scale: {}", robot.config.action_scale)?;
    Ok(())
}

/// The same information as [`info`], as JSON.
pub fn info_json(target: &str) -> Result<Value> {
    let t = load(target)?;
    let m = &t.model;
    let resolved = t.robot.as_ref().map(Robot::resolved);
    let joints: Vec<Value> = m
        .joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let dof = m.dof_of_joint(i);
            let mut v = json!({
                "name": j.name,
                "type": j.kind.as_str(),
                "q_index": dof,
                "axis": [j.axis.x, j.axis.y, j.axis.z],
                "lower": finite(j.limit.lower),
                "upper": finite(j.limit.upper),
                "effort": j.limit.effort,
                "velocity": j.limit.velocity,
            });
            if let (Some(r), Some(d)) = (resolved, dof) {
                v["kp"] = json!(r.kp[d]);
                v["kd"] = json!(r.kd[d]);
                v["default_pos"] = json!(r.default_q[d]);
            }
            v
        })
        .collect();
    let links: Vec<Value> = m
        .links
        .iter()
        .map(|l| {
            json!({
                "name": l.name,
                "mass": l.inertial.mass,
                "parent_joint": l.parent_joint.map(|j| m.joints[j].name.clone()),
                "collisions": l.collisions.len(),
            })
        })
        .collect();
    let keypoints: Option<Vec<Value>> = t.robot.as_ref().map(|r| {
        r.keypoints()
            .points
            .iter()
            .map(|p| {
                json!({
                    "name": p.name,
                    "link": m.links[p.link].name,
                    "offset": [p.offset.x, p.offset.y, p.offset.z],
                })
            })
            .collect()
    });
    Ok(json!({
        "name": m.name,
        "source": t.source,
        "dof": m.dof(),
        "joints": joints,
        "links": links,
        "total_mass": m.total_mass(),
        "keypoints": keypoints,
    }))
}

/// JSON has no infinity: unbounded limits are written as `null`.
fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn info_h1_lists_19_joints_and_total_mass() {
        let text = info("h1").expect("info");
        assert!(text.contains("19 joints"), "{text}");
        assert!(text.contains("total mass: 51.437 kg"), "{text}");
        assert!(text.contains("left_hip_pitch_joint"), "{text}");
        assert!(text.contains("left_hand_link"), "{text}");
        assert!(text.contains("anchor body: torso_link"), "{text}");
    }

    #[test]
    fn info_json_h1_has_gains_and_keypoints() {
        let v = info_json("h1").expect("json");
        assert_eq!(v["dof"], 19);
        assert_eq!(v["joints"].as_array().map(Vec::len), Some(19));
        assert_eq!(v["joints"][0]["name"], "left_hip_yaw_joint");
        assert_eq!(v["joints"][0]["kp"], 150.0);
        assert_eq!(v["keypoints"].as_array().map(Vec::len), Some(25));
        let mass = v["total_mass"].as_f64().expect("mass");
        assert!((mass - 51.437).abs() < 1e-9);
    }

    #[test]
    fn info_urdf_path_with_and_without_sibling_config() {
        let dir = tempfile::tempdir().expect("tempdir");
        let urdf = dir.path().join("myh1.urdf");
        std::fs::write(&urdf, interplay_robot::H1_URDF).expect("write");
        let path = urdf.display().to_string();
        let bare = info(&path).expect("info");
        assert!(
            bare.contains("19 joints") && !bare.contains("keypoints ("),
            "{bare}"
        );
        std::fs::write(
            dir.path().join("myh1.yaml"),
            interplay_robot::H1_CONFIG_YAML,
        )
        .expect("write");
        let with_config = info(&path).expect("info");
        assert!(with_config.contains("keypoints (25"), "{with_config}");
    }

    #[test]
    fn unknown_target_is_an_error() {
        let err = info("no_such_robot").expect_err("must fail");
        assert!(err.to_string().contains("unknown robot 'no_such_robot'"));
    }
}

//! URDF import (through the `urdf-rs` crate).
//!
//! Conventions, matching Pinocchio's: the root link is the fixed world; links attached by fixed
//! joints are merged into their parent body and kept as frames; movable joints are numbered in
//! depth-first order from the root, the child joints of a link in the order of their names (as
//! urdfdom, and so Pinocchio, orders them; for a serial chain this is the file order).
//! Limits: `effort` or `velocity` of 0 (or a missing `<limit>`) mean no limit; continuous joints
//! have no position limits; `<dynamics damping friction>` become viscous and Coulomb friction.

use crate::Real;
use crate::actuator::Actuator;
use crate::error::{ModelError, Result};
use crate::model::{Joint, JointKind, JointLimits, Model, ModelBuilder, Parent};
use crate::spatial::{SpatialInertia, Transform, rpy_to_matrix};
use nalgebra::{Matrix3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// Loads a URDF file.
pub fn model_from_urdf_file(path: impl AsRef<Path>) -> Result<Model> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|e| ModelError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    model_from_urdf_named(&text, &path.display().to_string())
}

/// Loads a URDF document from a string.
pub fn model_from_urdf_str(text: &str) -> Result<Model> {
    model_from_urdf_named(text, "<string>")
}

fn model_from_urdf_named(text: &str, source: &str) -> Result<Model> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| ModelError::UrdfSyntax {
        path: source.to_string(),
        message: describe_urdf_error(&e.to_string()),
    })?;
    build(&robot)
}

/// urdf-rs reports serde's messages; say which element they concern where we can.
fn describe_urdf_error(message: &str) -> String {
    let hint = if message.contains("missing field `mass`")
        || message.contains("missing field `inertia`")
    {
        " (an <inertial> element needs <mass> and <inertia>)"
    } else if message.contains("missing field `velocity`") {
        " (a joint's <limit> element needs a velocity attribute)"
    } else if message.contains("missing field `parent`")
        || message.contains("missing field `child`")
    {
        " (every <joint> needs <parent link=...> and <child link=...>)"
    } else {
        ""
    };
    format!("{message}{hint}")
}

fn pose(p: &urdf_rs::Pose) -> Transform {
    Transform::from_xyz_rpy(p.xyz.0, p.rpy.0)
}

fn link_inertia(link: &urdf_rs::Link) -> SpatialInertia {
    let i = &link.inertial;
    let r = rpy_to_matrix(i.origin.rpy.0);
    let t = &i.inertia;
    let local = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    SpatialInertia::from_com(
        i.mass.value,
        Vector3::from(i.origin.xyz.0),
        r * local * r.transpose(),
    )
}

fn limit_or_inf(v: Real) -> Real {
    if v == 0.0 { Real::INFINITY } else { v }
}

fn build(robot: &urdf_rs::Robot) -> Result<Model> {
    if robot.links.is_empty() {
        return Err(ModelError::BadTree {
            reason: "the URDF has no <link> elements".into(),
        });
    }
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    if links.len() != robot.links.len() {
        return Err(ModelError::BadTree {
            reason: "two <link> elements have the same name".into(),
        });
    }
    let mut parent_of: HashMap<&str, &str> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        match j.joint_type {
            urdf_rs::JointType::Revolute
            | urdf_rs::JointType::Continuous
            | urdf_rs::JointType::Prismatic
            | urdf_rs::JointType::Fixed => {}
            ref other => {
                return Err(ModelError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                });
            }
        }
        if j.mimic.is_some() && j.joint_type != urdf_rs::JointType::Fixed {
            return Err(ModelError::UnsupportedJoint {
                joint: j.name.clone(),
                kind: "mimic".into(),
            });
        }
        for (role, l) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(l.as_str()) {
                return Err(ModelError::BadTree {
                    reason: format!(
                        "joint '{}' names {role} link '{l}', which is not defined",
                        j.name
                    ),
                });
            }
        }
        if let Some(prev) = parent_of.insert(j.child.link.as_str(), j.name.as_str()) {
            return Err(ModelError::BadTree {
                reason: format!(
                    "link '{}' is the child of two joints ('{prev}' and '{}')",
                    j.child.link, j.name
                ),
            });
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    for kids in children.values_mut() {
        kids.sort_by(|a, b| a.name.cmp(&b.name));
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_of.contains_key(n))
        .collect();
    let root = match roots.as_slice() {
        [r] => *r,
        [] => {
            return Err(ModelError::BadTree {
                reason: "every link is the child of a joint: the joints form a cycle".into(),
            });
        }
        many => {
            return Err(ModelError::BadTree {
                reason: format!("the URDF has several root links: {}", many.join(", ")),
            });
        }
    };

    let mut builder = ModelBuilder::new(&robot.name, root);
    crate::model::validate_inertia(root, &link_inertia(links[root]))?;
    let mut visited = 1usize;
    // Depth-first, numbering each joint when it is reached (Pinocchio's order): the stack holds joints still to add, with the body their parent link belongs to
    // and that link's placement in the body.
    let mut stack: Vec<(&urdf_rs::Joint, Parent, Transform)> = Vec::new();
    push_children(
        &mut stack,
        &children,
        root,
        Parent::World,
        Transform::identity(),
    );
    while let Some((j, parent, placement)) = stack.pop() {
        let child = j.child.link.as_str();
        let origin = placement.compose(&pose(&j.origin));
        let inertia = link_inertia(links[child]);
        visited += 1;
        if j.joint_type == urdf_rs::JointType::Fixed {
            builder.add_fixed_link(parent, origin, child, inertia)?;
            push_children(&mut stack, &children, child, parent, origin);
        } else {
            let joint = urdf_joint(j, origin);
            let index = builder.add_joint(parent, joint, child, inertia)?;
            push_children(
                &mut stack,
                &children,
                child,
                Parent::Body(index),
                Transform::identity(),
            );
        }
    }
    if visited != robot.links.len() {
        return Err(ModelError::BadTree {
            reason: format!(
                "only {visited} of {} links are connected to the root link '{root}'",
                robot.links.len()
            ),
        });
    }
    builder.build()
}

/// Pushes the child joints of `link` onto the depth-first stack, in reverse so that the first
/// child (by name) is popped first.
fn push_children<'a>(
    stack: &mut Vec<(&'a urdf_rs::Joint, Parent, Transform)>,
    children: &HashMap<&str, Vec<&'a urdf_rs::Joint>>,
    link: &str,
    parent: Parent,
    placement: Transform,
) {
    if let Some(kids) = children.get(link) {
        stack.extend(kids.iter().rev().map(|j| (*j, parent, placement)));
    }
}

fn urdf_joint(j: &urdf_rs::Joint, origin: Transform) -> Joint {
    let (kind, continuous) = match j.joint_type {
        urdf_rs::JointType::Prismatic => (JointKind::Prismatic, false),
        urdf_rs::JointType::Continuous => (JointKind::Revolute, true),
        _ => (JointKind::Revolute, false),
    };
    let l = &j.limit;
    let (lower, upper) = if continuous || (l.lower == 0.0 && l.upper == 0.0) {
        (Real::NEG_INFINITY, Real::INFINITY)
    } else {
        (l.lower, l.upper)
    };
    let mut actuator = Actuator::default();
    if let Some(d) = &j.dynamics {
        actuator.viscous_friction = d.damping;
        actuator.coulomb_friction = d.friction;
    }
    Joint {
        name: j.name.clone(),
        kind,
        axis: Vector3::from(j.axis.xyz.0),
        origin,
        limits: JointLimits {
            lower,
            upper,
            velocity: limit_or_inf(l.velocity),
            acceleration: limit_or_inf(l.acceleration),
            effort: limit_or_inf(l.effort),
        },
        actuator,
    }
}

//! The scene graph: node transforms (matrix or TRS) composed down from the default scene's roots.
//!
//! The walk uses an explicit stack (a deep chain of nodes cannot overflow the call stack) and
//! refuses a node reached twice: either a cycle (the node is its own ancestor) or a node with two
//! parents, neither of which glTF allows.

use glam::{Mat4, Quat, Vec3};
use gltf::json;

use super::animation::Pose;

/// A node's name for messages: `node 3 ('Arm')` or `node 3`.
pub fn node_label(root: &json::Root, index: usize) -> String {
    match root.nodes.get(index).and_then(|n| n.name.as_deref()) {
        Some(name) => format!("node {index} ('{name}')"),
        None => format!("node {index}"),
    }
}

/// The name of an object a node refers to: its own, else the node's, else "`kind` `index`".
pub fn object_name(
    root: &json::Root,
    node: usize,
    own: Option<&String>,
    kind: &str,
    index: usize,
) -> String {
    own.cloned()
        .or_else(|| root.nodes.get(node).and_then(|n| n.name.clone()))
        .unwrap_or_else(|| format!("{kind} {index}"))
}

/// The node's transform relative to its parent, with its animated properties (`pose`) in place
/// of its own.
fn local_transform(
    root: &json::Root,
    index: usize,
    node: &json::Node,
    pose: &Pose,
) -> Result<Mat4, String> {
    let m = if let Some(matrix) = node.matrix {
        Mat4::from_cols_array(&matrix)
    } else {
        let t = pose
            .translation
            .unwrap_or_else(|| node.translation.map_or(Vec3::ZERO, Vec3::from_array));
        let s = pose
            .scale
            .unwrap_or_else(|| node.scale.map_or(Vec3::ONE, Vec3::from_array));
        let q = pose.rotation.unwrap_or_else(|| {
            node.rotation
                .map_or(Quat::IDENTITY, |r| Quat::from_array(r.0))
        });
        // Writers round their quaternions; a zero one is taken as no rotation.
        let q = if q.is_finite() && q.length_squared() > 1e-12 {
            q.normalize()
        } else if q.is_finite() {
            Quat::IDENTITY
        } else {
            q
        };
        Mat4::from_scale_rotation_translation(s, q, t)
    };
    if !m.is_finite() {
        return Err(format!(
            "{} has a non-finite transform",
            node_label(root, index)
        ));
    }
    Ok(m)
}

/// The roots to walk: the default scene's (or scene 0's) nodes; with no scenes at all, every
/// node that is nobody's child (with a warning).
fn roots(root: &json::Root, warnings: &mut Vec<String>) -> Result<Vec<usize>, String> {
    if let Some(scene) = root.scene {
        let index = scene.value();
        let scene = root
            .scenes
            .get(index)
            .ok_or_else(|| format!("the default scene {index} does not exist"))?;
        return Ok(scene.nodes.iter().map(|n| n.value()).collect());
    }
    if let Some(scene) = root.scenes.first() {
        return Ok(scene.nodes.iter().map(|n| n.value()).collect());
    }
    let mut is_child = vec![false; root.nodes.len()];
    for node in &root.nodes {
        for child in node.children.iter().flatten() {
            if let Some(flag) = is_child.get_mut(child.value()) {
                *flag = true;
            }
        }
    }
    if !root.nodes.is_empty() {
        warnings.push("the file has no scene: rendering every node that has no parent".to_string());
    }
    Ok((0..root.nodes.len()).filter(|&i| !is_child[i]).collect())
}

/// True when `node` is `from` or one of its ancestors in the walk so far.
fn is_ancestor(parent: &[Option<usize>], node: usize, from: usize) -> bool {
    let mut current = Some(from);
    // Every node has at most one recorded parent and the recorded tree has no cycle, so the
    // chain ends; the bound only guards against a logic error.
    for _ in 0..=parent.len() {
        match current {
            Some(c) if c == node => return true,
            Some(c) => current = parent.get(c).copied().flatten(),
            None => return false,
        }
    }
    false
}

/// Every node's world transform (`None` for nodes outside the rendered scene) in the pose
/// `poses` (one per node; empty for the rest pose), and warnings.
pub fn world_transforms(
    root: &json::Root,
    poses: &[Pose],
) -> Result<(Vec<Option<Mat4>>, Vec<String>), String> {
    let mut warnings = Vec::new();
    let count = root.nodes.len();
    let mut world: Vec<Option<Mat4>> = vec![None; count];
    let mut parent: Vec<Option<usize>> = vec![None; count];
    let mut visited = vec![false; count];
    let mut stack: Vec<(usize, Option<usize>)> = roots(root, &mut warnings)?
        .into_iter()
        .rev()
        .map(|n| (n, None))
        .collect();
    while let Some((index, from)) = stack.pop() {
        let Some(node) = root.nodes.get(index) else {
            return Err(format!("node {index} does not exist"));
        };
        if visited[index] {
            let label = node_label(root, index);
            return Err(match from {
                Some(from) if is_ancestor(&parent, index, from) => format!(
                    "node cycle: {label} is its own ancestor (reached again from {})",
                    node_label(root, from)
                ),
                Some(from) => format!(
                    "{label} has two parents ({} and {}); glTF nodes must form a tree",
                    parent[index]
                        .map_or_else(|| "a scene root".to_string(), |p| node_label(root, p)),
                    node_label(root, from)
                ),
                None => format!("{label} is listed twice, or is a scene root and a child"),
            });
        }
        visited[index] = true;
        parent[index] = from;
        let parent_world = from.and_then(|p| world[p]).unwrap_or(Mat4::IDENTITY);
        let pose = poses.get(index).copied().unwrap_or_default();
        let m = parent_world * local_transform(root, index, node, &pose)?;
        if !m.is_finite() {
            return Err(format!(
                "{}: its world transform overflows",
                node_label(root, index)
            ));
        }
        world[index] = Some(m);
        for child in node.children.iter().flatten().rev() {
            stack.push((child.value(), Some(index)));
        }
    }
    Ok((world, warnings))
}

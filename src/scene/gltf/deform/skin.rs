//! Skins (glTF 2.0 §3.7.3): each joint's matrix is its node's world transform at the frame's
//! pose times its inverse bind matrix (the identity when the skin has none), and a vertex moves
//! by the blend Σ wᵢ·J[jᵢ] over every JOINTS_n/WEIGHTS_n set, the weights divided by their sum
//! when it is not 1 (quantized weights seldom sum exactly). The result is in world space: the
//! skinned mesh node's own transform is not applied. Normals move by the blend's inverse
//! transpose, tangents by the blend itself; where the blend mirrors, a vertex says so.

use glam::{Mat3, Mat4};
use gltf::json::{self, mesh::Semantic, validation::Checked};

use super::Vertices;
use crate::scene::gltf::buffers::Buffers;
use crate::scene::gltf::graph::node_label;
use crate::scene::gltf::{Res, accessor};

/// The joint matrices of skin `skin` in the pose whose world transforms are `world`.
pub fn joint_matrices(
    root: &json::Root,
    buffers: &Buffers,
    skin: usize,
    world: &[Option<Mat4>],
) -> Res<Vec<Mat4>> {
    let json = root
        .skins
        .get(skin)
        .ok_or_else(|| format!("skin {skin} does not exist"))?;
    let label = match &json.name {
        Some(name) => format!("skin {skin} ('{name}')"),
        None => format!("skin {skin}"),
    };
    if json.joints.is_empty() {
        return Err(format!("{label} has no joints"));
    }
    let inverse_binds = match json.inverse_bind_matrices {
        Some(a) => accessor::read_matrices(root, buffers, a.value())
            .map_err(|e| format!("{label}: inverseBindMatrices: {e}"))?,
        None => vec![Mat4::IDENTITY.to_cols_array(); json.joints.len()],
    };
    if inverse_binds.len() < json.joints.len() {
        return Err(format!(
            "{label}: {} inverse bind matrices for {} joints",
            inverse_binds.len(),
            json.joints.len()
        ));
    }
    json.joints
        .iter()
        .zip(&inverse_binds)
        .map(|(joint, inverse_bind)| {
            let node = joint.value();
            let joint_world = world.get(node).copied().flatten().ok_or_else(|| {
                format!(
                    "{label}: joint {} is not in the rendered scene",
                    node_label(root, node)
                )
            })?;
            let m = joint_world * Mat4::from_cols_array(inverse_bind);
            if !m.is_finite() {
                return Err(format!(
                    "{label}: the joint matrix of {} is not finite",
                    node_label(root, node)
                ));
            }
            Ok(m)
        })
        .collect()
}

/// Every vertex's joint weights: (joint, weight) pairs over all sets, weights normalised.
pub struct Influences {
    /// `per_vertex` pairs a vertex, vertex after vertex.
    pairs: Vec<(u16, f32)>,
    per_vertex: usize,
    /// How many vertices have no weight at all (placed by the node's transform instead).
    pub unweighted: usize,
}

/// The JOINTS_n/WEIGHTS_n sets of `primitive` (`None` without any) for `vertex_count`
/// vertices and `joint_count` joints, checked: matching sets and counts, joints that exist
/// where their weight is not zero, weights finite and non-negative. A vertex whose weights
/// are all zero (the validator's own test files have them) follows no joint.
pub fn influences(
    root: &json::Root,
    buffers: &Buffers,
    primitive: &json::mesh::Primitive,
    label: &str,
    (vertex_count, joint_count): (usize, usize),
) -> Res<Option<Influences>> {
    let sets = sets_of(primitive, label)?;
    if sets.is_empty() {
        return Ok(None);
    }
    let per_vertex = 4 * sets.len();
    let mut pairs = vec![(0u16, 0.0f32); vertex_count * per_vertex];
    for (s, (joints_accessor, weights_accessor)) in sets.into_iter().enumerate() {
        let joints = accessor::read_joints(root, buffers, joints_accessor)
            .map_err(|e| format!("{label}: JOINTS_{s}: {e}"))?;
        let weights = accessor::read_weights(root, buffers, weights_accessor)
            .map_err(|e| format!("{label}: WEIGHTS_{s}: {e}"))?;
        if joints.len() != vertex_count || weights.len() != vertex_count {
            return Err(format!(
                "{label}: JOINTS_{s} has {} elements and WEIGHTS_{s} {}, but POSITION has \
                 {vertex_count}",
                joints.len(),
                weights.len()
            ));
        }
        for (v, (j4, w4)) in joints.iter().zip(&weights).enumerate() {
            for (k, (&j, &w)) in j4.iter().zip(w4).enumerate() {
                if !(w.is_finite() && w >= 0.0) {
                    return Err(format!(
                        "{label}: vertex {v}: WEIGHTS_{s} has weight {w}, not a finite number ≥ 0"
                    ));
                }
                if w > 0.0 && usize::from(j) >= joint_count {
                    return Err(format!(
                        "{label}: vertex {v}: JOINTS_{s} names joint {j}, but the skin has \
                         {joint_count} joints"
                    ));
                }
                pairs[v * per_vertex + 4 * s + k] = (j, w);
            }
        }
    }
    let mut unweighted = 0;
    for (v, vertex) in pairs.chunks_exact_mut(per_vertex).enumerate() {
        let sum: f32 = vertex.iter().map(|&(_, w)| w).sum();
        if !sum.is_finite() {
            return Err(format!("{label}: vertex {v}'s joint weights sum to {sum}"));
        }
        if sum == 0.0 {
            unweighted += 1;
        } else if sum != 1.0 {
            vertex.iter_mut().for_each(|(_, w)| *w /= sum);
        }
    }
    Ok(Some(Influences {
        pairs,
        per_vertex,
        unweighted,
    }))
}

/// The accessors of each (JOINTS_n, WEIGHTS_n) set, n = 0, 1, …; an error when a set lacks
/// one of the pair or a number is skipped.
fn sets_of(primitive: &json::mesh::Primitive, label: &str) -> Res<Vec<(usize, usize)>> {
    let mut highest = None;
    for semantic in primitive.attributes.keys() {
        if let Checked::Valid(Semantic::Joints(n) | Semantic::Weights(n)) = semantic {
            highest = highest.max(Some(*n));
        }
    }
    let Some(highest) = highest else {
        return Ok(Vec::new());
    };
    let get = |s| {
        primitive
            .attributes
            .get(&Checked::Valid(s))
            .map(|a| a.value())
    };
    (0..=highest)
        .map(
            |n| match (get(Semantic::Joints(n)), get(Semantic::Weights(n))) {
                (Some(j), Some(w)) => Ok((j, w)),
                (Some(_), None) => Err(format!("{label}: JOINTS_{n} has no WEIGHTS_{n}")),
                (None, Some(_)) => Err(format!("{label}: WEIGHTS_{n} has no JOINTS_{n}")),
                (None, None) => Err(format!(
                    "{label}: JOINTS_{highest} is there but JOINTS_{n} is not"
                )),
            },
        )
        .collect()
}

impl Influences {
    /// Moves `vertices` from the mesh's space to the world by each vertex's blend of `joints`
    /// (tangents' handedness flipped where the blend mirrors), a vertex without weights by
    /// `unweighted` (the node's world transform); returns which vertices' blends mirror
    /// (negative determinant).
    pub fn apply(&self, joints: &[Mat4], unweighted: Mat4, vertices: Vertices) -> Vec<bool> {
        let Vertices {
            positions,
            mut normals,
            mut tangents,
        } = vertices;
        let mut mirrored = vec![false; positions.len()];
        for (v, vertex) in self.pairs.chunks_exact(self.per_vertex).enumerate() {
            let mut blend = Mat4::ZERO;
            for &(j, w) in vertex.iter().filter(|&&(_, w)| w > 0.0) {
                // `influences` checked every joint with a weight.
                blend += joints[usize::from(j)] * w;
            }
            if vertex.iter().all(|&(_, w)| w == 0.0) {
                blend = unweighted;
            }
            positions[v] = blend.transform_point3(positions[v]);
            let linear = Mat3::from_mat4(blend);
            let det = linear.determinant();
            mirrored[v] = det < 0.0;
            if let Some(n) = normals.as_deref_mut().and_then(|n| n.get_mut(v)) {
                *n = inverse_transpose_direction(linear, det) * *n;
            }
            if let Some(t) = tangents.as_deref_mut().and_then(|t| t.get_mut(v)) {
                let w = if det < 0.0 { -t.w } else { t.w };
                *t = (linear * t.truncate()).extend(w);
            }
        }
        mirrored
    }
}

/// A matrix along the inverse transpose of `m` (determinant `det`), up to a positive factor:
/// the cofactor matrix [b×c, c×a, a×b] of m's columns a, b, c, signed by the determinant, so a
/// nearly singular blend still gives its normals a direction.
fn inverse_transpose_direction(m: Mat3, det: f32) -> Mat3 {
    let (a, b, c) = (m.x_axis, m.y_axis, m.z_axis);
    let cofactor = Mat3::from_cols(b.cross(c), c.cross(a), a.cross(b));
    if det < 0.0 { -cofactor } else { cofactor }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    #[test]
    fn the_cofactor_is_along_the_inverse_transpose() {
        let m = Mat3::from_cols(
            Vec3::new(2.0, 0.5, 0.0),
            Vec3::new(0.0, 1.0, 0.3),
            Vec3::new(0.1, 0.0, -3.0),
        );
        let det = m.determinant();
        let expected = m.inverse().transpose();
        let found = inverse_transpose_direction(m, det) * (1.0 / det.abs());
        assert!(found.abs_diff_eq(expected, 1e-6), "{found} vs {expected}");
    }
}

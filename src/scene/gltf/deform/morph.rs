//! Morph targets (glTF 2.0 §3.7.2.2): a primitive's POSITION, NORMAL and TANGENT displaced by
//! the weighted sum of its targets' deltas, p = p₀ + Σᵢ wᵢ·Δpᵢ (tangents' xyz only, the
//! handedness kept). The weights are the animated ones at the frame's time, else the node's
//! `weights`, else the mesh's, else zero; a target of weight zero is not read.

use glam::Vec3;
use gltf::json;

use super::Vertices;
use crate::scene::gltf::buffers::Buffers;
use crate::scene::gltf::graph::node_label;
use crate::scene::gltf::{Res, accessor};

/// How many morph targets glTF mesh `mesh` has: the most of any of its primitives (glTF asks
/// them all to have the same number).
pub fn target_count(mesh: &json::Mesh) -> usize {
    mesh.primitives
        .iter()
        .map(|p| p.targets.as_ref().map_or(0, Vec::len))
        .max()
        .unwrap_or(0)
}

/// The morph weights node `node` gives glTF mesh `mesh`: `animated` (this frame's), else the
/// node's, else the mesh's, else zeros; one a target, every one finite.
pub fn node_weights(
    root: &json::Root,
    node: usize,
    mesh: &json::Mesh,
    animated: Option<&[f32]>,
) -> Res<Vec<f32>> {
    let count = target_count(mesh);
    let json_node = root.nodes.get(node);
    let (weights, whose) = match (animated, json_node.and_then(|n| n.weights.as_deref())) {
        (Some(w), _) => (w, "its animation's"),
        (None, Some(w)) => (w, "its"),
        (None, None) => match mesh.weights.as_deref() {
            Some(w) => (w, "its mesh's"),
            None => return Ok(vec![0.0; count]),
        },
    };
    let label = node_label(root, node);
    if weights.len() != count {
        return Err(format!(
            "{label}: {whose} {} morph weights do not match the mesh's {count} morph targets",
            weights.len()
        ));
    }
    if let Some(i) = weights.iter().position(|w| !w.is_finite()) {
        return Err(format!("{label}: {whose} morph weight {i} is not finite"));
    }
    Ok(weights.to_vec())
}

/// Adds `primitive`'s targets, weighted by `weights`, to `vertices` (in the primitive's own
/// space). Errors name `label`.
pub fn apply(
    root: &json::Root,
    buffers: &Buffers,
    primitive: &json::mesh::Primitive,
    label: &str,
    weights: &[f32],
    vertices: &mut Vertices,
) -> Res<()> {
    let Vertices {
        positions,
        normals,
        tangents,
    } = vertices;
    let targets = primitive.targets.as_deref().unwrap_or(&[]);
    let vertex_count = positions.len();
    for (t, (target, &w)) in targets.iter().zip(weights).enumerate() {
        if w == 0.0 {
            continue;
        }
        let what = |attribute: &str| format!("{label}: morph target {t} {attribute}");
        let read = |accessor: Option<json::Index<json::Accessor>>,
                    attribute: &str,
                    reader: fn(&json::Root, &Buffers, usize) -> Result<Vec<Vec3>, String>|
         -> Res<Option<Vec<Vec3>>> {
            let Some(a) = accessor else {
                return Ok(None);
            };
            let deltas = reader(root, buffers, a.value())
                .map_err(|e| format!("{}: {e}", what(attribute)))?;
            if deltas.len() != vertex_count {
                return Err(format!(
                    "{}: {} deltas for {vertex_count} vertices",
                    what(attribute),
                    deltas.len(),
                ));
            }
            if let Some(i) = deltas.iter().position(|d| !d.is_finite()) {
                return Err(format!(
                    "{}: the delta of vertex {i} is not finite",
                    what(attribute)
                ));
            }
            Ok(Some(deltas))
        };
        if let Some(deltas) = read(target.positions, "POSITION", accessor::read_positions)? {
            add(positions, &deltas, w);
        }
        if let Some(normals) = normals.as_deref_mut()
            && let Some(deltas) = read(target.normals, "NORMAL", accessor::read_normals)?
        {
            add(normals, &deltas, w);
        }
        if let Some(tangents) = tangents.as_deref_mut()
            && let Some(deltas) = read(target.tangents, "TANGENT", accessor::read_normals)?
        {
            for (tangent, d) in tangents.iter_mut().zip(&deltas) {
                *tangent += (*d * w).extend(0.0);
            }
        }
    }
    Ok(())
}

/// `values[i] += w·deltas[i]`.
fn add(values: &mut [Vec3], deltas: &[Vec3], w: f32) {
    for (v, d) in values.iter_mut().zip(deltas) {
        *v += *d * w;
    }
}

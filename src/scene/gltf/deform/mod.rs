//! A node's deformation of its mesh, before the mesh is placed: the morph targets at the node's
//! weights (`morph`), then its skin (`skin`), glTF 2.0 §3.7.2.2 and §3.7.3, in that order.

mod morph;
mod skin;

use glam::{Mat4, Vec3, Vec4};
use gltf::json;

use super::Res;
use super::buffers::Buffers;

pub use morph::{node_weights, target_count};
pub use skin::joint_matrices;

/// How a node deforms its mesh at the frame being built.
pub struct Deform {
    /// One morph weight a target of the mesh.
    pub weights: Vec<f32>,
    /// The joint matrices of the node's skin, if it has one.
    pub joints: Option<Vec<Mat4>>,
    /// The node's world transform, for skinned vertices without weights.
    pub node_world: Mat4,
}

/// What deforming one primitive did.
#[derive(Default)]
pub struct Deformed {
    /// True when the primitive was skinned: its vertices are in world space.
    pub skinned: bool,
    /// For a skinned primitive, which vertices' blends mirror.
    pub mirrored: Vec<bool>,
    /// What the user should hear about.
    pub warning: Option<String>,
}

/// The vertex attributes a deformation moves.
pub struct Vertices<'a> {
    /// POSITION.
    pub positions: &'a mut [Vec3],
    /// NORMAL, if the primitive has it.
    pub normals: Option<&'a mut [Vec3]>,
    /// TANGENT, if read.
    pub tangents: Option<&'a mut [Vec4]>,
}

/// Morphs then skins `primitive`'s `attributes` as `deform` says. Errors name `label`.
pub fn apply(
    root: &json::Root,
    buffers: &Buffers,
    primitive: &json::mesh::Primitive,
    label: &str,
    deform: &Deform,
    mut vertices: Vertices,
) -> Res<Deformed> {
    morph::apply(
        root,
        buffers,
        primitive,
        label,
        &deform.weights,
        &mut vertices,
    )?;
    let Some(joints) = &deform.joints else {
        return Ok(Deformed::default());
    };
    let counts = (vertices.positions.len(), joints.len());
    let Some(influences) = skin::influences(root, buffers, primitive, label, counts)? else {
        return Ok(Deformed {
            warning: Some(format!(
                "{label}: its node has a skin but the primitive has no JOINTS_0/WEIGHTS_0: \
                 placed by the node's transform"
            )),
            ..Deformed::default()
        });
    };
    let mirrored = influences.apply(joints, deform.node_world, vertices);
    let warning = (influences.unweighted > 0).then(|| {
        format!(
            "{label}: {} vertices have joint weights that are all zero: placed by the node's \
             transform",
            influences.unweighted
        )
    });
    Ok(Deformed {
        skinned: true,
        mirrored,
        warning,
    })
}

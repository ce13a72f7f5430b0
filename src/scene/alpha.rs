//! Surface alpha of glTF materials (factor × base-colour texture × COLOR_0) and the cut-out set of MASK triangles that the visibility filters consult.

use glam::Vec2;

use super::{PrimNumbering, PrimRef, Scene};
use crate::material::{AlphaMode, Material};
use crate::texture::Texture;

/// glTF's alpha: the base colour factor's alpha × the base-colour texture's alpha at `uv` (when
/// the material has the texture and the point its coordinates) × the vertex alpha.
pub fn coverage(
    base_alpha: f32,
    texture: Option<&Texture>,
    uv: Option<Vec2>,
    vertex_alpha: f32,
) -> f32 {
    let texel = match (texture, uv) {
        (Some(t), Some(uv)) => t.sample(uv).w,
        _ => 1.0,
    };
    base_alpha * texel * vertex_alpha
}

/// The alpha of `material` (of `scene`) at a point, or 1 where the material does not read alpha
/// (TOML materials, glTF OPAQUE).
pub fn alpha_at(scene: &Scene, material: &Material, uv: Option<Vec2>, vertex_alpha: f32) -> f32 {
    match material.gltf() {
        Some(m) if m.alpha_mode != AlphaMode::Opaque => coverage(
            m.base_alpha,
            material.base_color_texture.map(|t| &scene.textures[t]),
            uv,
            vertex_alpha,
        ),
        _ => 1.0,
    }
}

/// A mesh of a MASK material, with what its alpha needs.
#[derive(Clone, Debug)]
struct MaskedMesh {
    first_id: u32,
    triangles: Vec<[u32; 3]>,
    texcoords: Option<Vec<Vec2>>,
    alphas: Option<Vec<f32>>,
    base_alpha: f32,
    cutoff: f32,
    /// Index into `Cutout::textures`.
    texture: Option<usize>,
}

/// The triangles of MASK materials, by primitive id: a bit per triangle, looked at only when a
/// candidate hit is found, and what decides whether a point of a flagged one is cut out.
#[derive(Clone, Debug)]
pub struct Cutout {
    flagged: Vec<u64>,
    meshes: Vec<MaskedMesh>,
    textures: Vec<Texture>,
}

impl Cutout {
    /// The cut-out set of `scene` numbered by `numbering`; `None` when no mesh has a MASK material.
    pub fn new(scene: &Scene, numbering: &PrimNumbering) -> Option<Cutout> {
        let mut cutout = Cutout {
            flagged: Vec::new(),
            meshes: Vec::new(),
            textures: Vec::new(),
        };
        let mut texture_of: Vec<(usize, usize)> = Vec::new();
        for (index, mesh) in scene.meshes.iter().enumerate() {
            let material = &scene.materials[mesh.material];
            let Some(AlphaMode::Mask { cutoff }) = material.gltf().map(|m| m.alpha_mode) else {
                continue;
            };
            let texture = material.base_color_texture.map(|t| {
                if let Some(&(_, own)) =
                    texture_of.iter().find(|(scene_index, _)| *scene_index == t)
                {
                    own
                } else {
                    cutout.textures.push(scene.textures[t].clone());
                    texture_of.push((t, cutout.textures.len() - 1));
                    cutout.textures.len() - 1
                }
            });
            let first_id = numbering.id(PrimRef::Triangle {
                mesh: index,
                triangle: 0,
            });
            let end = first_id as usize + mesh.triangles.len();
            cutout.flagged.resize(end.div_ceil(64), 0);
            for id in first_id as usize..end {
                cutout.flagged[id / 64] |= 1 << (id % 64);
            }
            cutout.meshes.push(MaskedMesh {
                first_id,
                triangles: mesh.triangles.clone(),
                texcoords: mesh.texcoords.clone(),
                alphas: mesh.alphas.clone(),
                base_alpha: material.gltf().map_or(1.0, |m| m.base_alpha),
                cutoff,
                texture,
            });
        }
        (!cutout.meshes.is_empty()).then_some(cutout)
    }

    /// True when primitive `prim` is a triangle of a MASK material.
    #[inline(always)]
    pub fn is_flagged(&self, prim: u32) -> bool {
        let id = prim as usize;
        self.flagged
            .get(id / 64)
            .is_some_and(|word| word >> (id % 64) & 1 != 0)
    }

    /// True when the point at barycentrics `bary` of flagged triangle `prim` has an alpha below
    /// its material's cutoff: the surface is not there.
    #[inline(never)]
    pub fn cuts_out(&self, prim: u32, bary: [f32; 3]) -> bool {
        let m = self.meshes.partition_point(|m| m.first_id <= prim);
        let Some(mesh) = m.checked_sub(1).map(|m| &self.meshes[m]) else {
            return false;
        };
        let Some(triangle) = mesh.triangles.get((prim - mesh.first_id) as usize) else {
            return false;
        };
        let interpolate = |v: [f32; 3]| v[0] * bary[0] + v[1] * bary[1] + v[2] * bary[2];
        let uv = mesh.texcoords.as_ref().map(|uv| {
            let [a, b, c] = triangle.map(|i| uv[i as usize]);
            a * bary[0] + b * bary[1] + c * bary[2]
        });
        let vertex_alpha = mesh
            .alphas
            .as_ref()
            .map_or(1.0, |a| interpolate(triangle.map(|i| a[i as usize])));
        let texture = mesh.texture.map(|t| &self.textures[t]);
        coverage(mesh.base_alpha, texture, uv, vertex_alpha) < mesh.cutoff
    }
}

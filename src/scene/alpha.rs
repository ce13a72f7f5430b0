//! Surface alpha of glTF materials (factor × base-colour texture × COLOR_0) and the cut-out set of MASK triangles that the visibility filters consult.

use glam::Vec2;

use super::{Mesh, PrimNumbering, PrimRef, Scene};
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
        Cutout::of_meshes(scene, &scene.meshes, |mesh| {
            numbering.id(PrimRef::Triangle { mesh, triangle: 0 })
        })
    }

    /// The cut-out set of a prototype's meshes (object space), numbered as the prototype's own
    /// BVH numbers them: the triangles mesh after mesh from 0.
    pub fn of_prototype(scene: &Scene, meshes: &[Mesh]) -> Option<Cutout> {
        let firsts: Vec<u32> = meshes
            .iter()
            .scan(0u32, |next, mesh| {
                let first = *next;
                *next += mesh.triangles.len() as u32;
                Some(first)
            })
            .collect();
        Cutout::of_meshes(scene, meshes, |mesh| firsts[mesh])
    }

    /// The cut-out set of `meshes`, the first triangle of mesh `i` numbered `first_id(i)`.
    fn of_meshes(
        scene: &Scene,
        meshes: &[Mesh],
        first_id: impl Fn(usize) -> u32,
    ) -> Option<Cutout> {
        let mut cutout = Cutout {
            flagged: Vec::new(),
            meshes: Vec::new(),
            textures: Vec::new(),
        };
        let mut texture_of: Vec<(usize, usize)> = Vec::new();
        for (index, mesh) in meshes.iter().enumerate() {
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
            let first_id = first_id(index);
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

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;
    use crate::material::MetallicRoughness;
    use crate::scene::Mesh;

    /// One triangle whose vertex alphas are 1, 0, 0, with a MASK material of factor alpha
    /// `base_alpha` and cutoff 0.5.
    fn triangle(base_alpha: f32) -> Scene {
        let parameters = MetallicRoughness {
            base_alpha,
            alpha_mode: AlphaMode::Mask { cutoff: 0.5 },
            ..MetallicRoughness::default()
        };
        Scene {
            meshes: vec![Mesh {
                positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
                triangles: vec![[0, 1, 2]],
                alphas: Some(vec![1.0, 0.0, 0.0]),
                ..Mesh::default()
            }],
            materials: vec![Material::metallic_roughness("m".into(), parameters)],
            ..Scene::default()
        }
    }

    #[test]
    fn the_cutoff_compares_the_factor_times_the_interpolated_vertex_alpha() {
        let scene = triangle(1.0);
        let cutout = Cutout::new(&scene, &PrimNumbering::new(&scene)).unwrap();
        assert!(cutout.is_flagged(0) && !cutout.is_flagged(1));
        // alpha = the first barycentric weight.
        assert!(!cutout.cuts_out(0, [0.6, 0.2, 0.2]));
        assert!(cutout.cuts_out(0, [0.4, 0.3, 0.3]));
        // Halved by the factor: 0.9 × 0.5 < 0.5, and exactly the cutoff stays.
        let half = triangle(0.5);
        let cutout = Cutout::new(&half, &PrimNumbering::new(&half)).unwrap();
        assert!(cutout.cuts_out(0, [0.9, 0.05, 0.05]));
        assert!(!cutout.cuts_out(0, [1.0, 0.0, 0.0]));
        let m = &half.materials[0];
        assert_eq!(alpha_at(&half, m, None, 0.5), 0.25);
    }

    #[test]
    fn opaque_and_blend_materials_are_not_flagged() {
        for mode in [AlphaMode::Opaque, AlphaMode::Blend] {
            let mut scene = triangle(0.0);
            if let crate::material::Model::MetallicRoughness(m) = &mut scene.materials[0].model {
                m.alpha_mode = mode;
            }
            assert!(Cutout::new(&scene, &PrimNumbering::new(&scene)).is_none());
            let expected = if mode == AlphaMode::Opaque { 1.0 } else { 0.0 };
            assert_eq!(alpha_at(&scene, &scene.materials[0], None, 1.0), expected);
        }
    }
}

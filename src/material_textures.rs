//! Every per-hit lookup of a material's textures, one function per channel: base colour, emission, normal, occlusion, metallic-roughness, specular, specular colour and transmission.
//!
//! All of them read a texel through [`texel`], the one place where a texture is sampled for
//! shading, so a filtered lookup can replace it there.

use glam::{Vec2, Vec3, Vec4};

use crate::material::{Map, Material, MetallicRoughness};
use crate::texture::Texture;

/// The texel of `texture` at `uv`.
fn texel(textures: &[Texture], texture: usize, uv: Vec2) -> Vec4 {
    textures[texture].sample(uv)
}

/// The texel of a per-hit map at a point whose map coordinates are `uvs` (`None` when the point
/// has no coordinates for it).
fn map_texel(textures: &[Texture], map: Option<Map>, uvs: &[Option<Vec2>]) -> Option<Vec4> {
    let map = map?;
    let uv = uvs.get(map.texcoords).copied().flatten()?;
    Some(texel(textures, map.texture, uv))
}

/// The base-colour texture's colour at `uv` (white without one).
pub fn base_color(textures: &[Texture], material: &Material, uv: Option<Vec2>) -> Vec3 {
    match (material.base_color_texture, uv) {
        (Some(t), Some(uv)) => texel(textures, t, uv).truncate(),
        _ => Vec3::ONE,
    }
}

/// The light a glTF material emits at emissive coordinates `uv`: emissiveFactor × strength ×
/// the emissive texture.
pub fn emission(textures: &[Texture], m: &MetallicRoughness, uv: Option<Vec2>) -> Vec3 {
    match (m.emissive_texture, uv) {
        (Some(t), Some(uv)) => m.emission * texel(textures, t, uv).truncate(),
        _ => m.emission,
    }
}

/// The normal map's tangent-space normal (2·rgb − 1)·(scale, scale, 1), not normalised;
/// `None` without a normal map.
pub fn tangent_space_normal(
    textures: &[Texture],
    m: &MetallicRoughness,
    uvs: &[Option<Vec2>],
) -> Option<Vec3> {
    let (map, scale) = m.maps.normal?;
    let rgb = map_texel(textures, Some(map), uvs)?.truncate();
    Some((2.0 * rgb - Vec3::ONE) * Vec3::new(scale, scale, 1.0))
}

/// What the occlusion map leaves of light from all around: 1 + strength·(R − 1) (1 without
/// one).
pub fn occlusion(textures: &[Texture], m: &MetallicRoughness, uvs: &[Option<Vec2>]) -> f32 {
    let Some((map, strength)) = m.maps.occlusion else {
        return 1.0;
    };
    map_texel(textures, Some(map), uvs).map_or(1.0, |t| 1.0 + strength * (t.x - 1.0))
}

/// Metallic and roughness: the factors times the metallic-roughness texture's blue and green.
pub fn metallic_roughness(
    textures: &[Texture],
    m: &MetallicRoughness,
    uvs: &[Option<Vec2>],
) -> (f32, f32) {
    match map_texel(textures, m.maps.metallic_roughness, uvs) {
        Some(t) => (
            (m.metallic * t.z).clamp(0.0, 1.0),
            (m.roughness * t.y).clamp(0.0, 1.0),
        ),
        None => (m.metallic, m.roughness),
    }
}

/// KHR_materials_specular's strength: specularFactor times its texture's alpha.
pub fn specular(textures: &[Texture], m: &MetallicRoughness, uvs: &[Option<Vec2>]) -> f32 {
    match map_texel(textures, m.maps.specular, uvs) {
        Some(t) => (m.specular * t.w).clamp(0.0, 1.0),
        None => m.specular,
    }
}

/// KHR_materials_specular's colour: specularColorFactor times its (sRGB) texture's colour.
pub fn specular_color(textures: &[Texture], m: &MetallicRoughness, uvs: &[Option<Vec2>]) -> Vec3 {
    match map_texel(textures, m.maps.specular_color, uvs) {
        Some(t) => (m.specular_color * t.truncate()).max(Vec3::ZERO),
        None => m.specular_color,
    }
}

/// What scales KHR_materials_transmission's share: its texture's red channel (1 without one).
pub fn transmission(textures: &[Texture], m: &MetallicRoughness, uvs: &[Option<Vec2>]) -> f32 {
    map_texel(textures, m.maps.transmission, uvs).map_or(1.0, |t| t.x.clamp(0.0, 1.0))
}

/// The material's parameters at a point: `m` with metallic, roughness, specular and specular
/// colour read from their textures, and the share transmitted there (factor × texture ×
/// (1 − metallic)).
pub fn parameters_at(
    textures: &[Texture],
    m: &MetallicRoughness,
    uvs: &[Option<Vec2>],
) -> MetallicRoughness {
    let (metallic, roughness) = metallic_roughness(textures, m, uvs);
    MetallicRoughness {
        metallic,
        roughness,
        specular: specular(textures, m, uvs),
        specular_color: specular_color(textures, m, uvs),
        transmission: (m.transmission * transmission(textures, m, uvs) * (1.0 - metallic))
            .clamp(0.0, 1.0),
        ..*m
    }
}

//! Every per-hit lookup of a material's textures, one function per channel: base colour, emission, normal, occlusion, metallic-roughness, specular, specular colour, transmission, the clearcoat and sheen layers', the anisotropy's and the iridescence's.
//!
//! All of them read a texel through [`texel`], the one place where a texture is sampled for
//! shading: filtered over the pixel's footprint where the point carries one (the changes of its
//! coordinates across the pixel), else bilinear at the point. The normal map is always read at
//! the point, as pbrt-v4 reads it: averaging normals over a footprint would flatten the bumps.

use glam::{Vec2, Vec3, Vec4};

use crate::material::{
    Anisotropy, DiffuseTransmission, Iridescence, Layers, MAP_KINDS, Map, Material,
    MetallicRoughness, Model,
};
use crate::texture::Texture;

/// How a point's texture coordinates change across its pixel: (du, dv) along x and along y.
pub type UvChange = (Vec2, Vec2);

/// Where a point reads its per-hit maps: the coordinates of each of the mesh's
/// `map_texcoords` arrays, and their changes across the pixel when the ray carried them.
#[derive(Clone, Copy)]
pub struct MapCoordinates<'a> {
    /// The coordinates by `Map::texcoords`.
    pub uvs: &'a [Option<Vec2>; MAP_KINDS],
    /// Their changes across the pixel.
    pub changes: Option<&'a [UvChange; MAP_KINDS]>,
}

/// The texel of `texture` at `uv`, filtered over the footprint `change` where given.
fn texel(textures: &[Texture], texture: usize, uv: Vec2, change: Option<UvChange>) -> Vec4 {
    match change {
        Some((duv_dx, duv_dy)) => textures[texture].sample_footprint(uv, duv_dx, duv_dy),
        None => textures[texture].sample(uv),
    }
}

/// The texel of a per-hit map at a point (`None` when the point has no coordinates for it);
/// filtered over the footprint when `filtered` and the point has one.
fn map_texel(
    textures: &[Texture],
    map: Option<Map>,
    at: MapCoordinates,
    filtered: bool,
) -> Option<Vec4> {
    let map = map?;
    let uv = at.uvs.get(map.texcoords).copied().flatten()?;
    let change = at
        .changes
        .filter(|_| filtered)
        .and_then(|c| c.get(map.texcoords).copied());
    Some(texel(textures, map.texture, uv, change))
}

/// The base-colour texture's colour at `uv` (white without one).
pub fn base_color(
    textures: &[Texture],
    material: &Material,
    uv: Option<Vec2>,
    change: Option<UvChange>,
) -> Vec3 {
    match (material.base_color_texture, uv) {
        (Some(t), Some(uv)) => texel(textures, t, uv, change).truncate(),
        _ => Vec3::ONE,
    }
}

/// The light any material emits at emissive coordinates `uv`: a glTF material's [`emission`],
/// a lecture material's `emission`.
pub fn material_emission(textures: &[Texture], material: &Material, uv: Option<Vec2>) -> Vec3 {
    match &material.model {
        Model::MetallicRoughness(m) => emission(textures, m, uv, None),
        Model::Lecture => material.emission,
    }
}

/// The light a glTF material emits at emissive coordinates `uv`: emissiveFactor × strength ×
/// the emissive texture.
pub fn emission(
    textures: &[Texture],
    m: &MetallicRoughness,
    uv: Option<Vec2>,
    change: Option<UvChange>,
) -> Vec3 {
    match (m.emissive_texture, uv) {
        (Some(t), Some(uv)) => m.emission * texel(textures, t, uv, change).truncate(),
        _ => m.emission,
    }
}

/// A normal map's (the base's `normalTexture`, or the clear coat's) tangent-space normal
/// (2·rgb − 1)·(scale, scale, 1), not normalised; `None` without the map.
pub fn tangent_space_normal(
    textures: &[Texture],
    normal_map: Option<(Map, f32)>,
    at: MapCoordinates,
) -> Option<Vec3> {
    let (map, scale) = normal_map?;
    let rgb = map_texel(textures, Some(map), at, false)?.truncate();
    Some((2.0 * rgb - Vec3::ONE) * Vec3::new(scale, scale, 1.0))
}

/// What the occlusion map leaves of light from all around: 1 + strength·(R − 1) (1 without
/// one).
pub fn occlusion(textures: &[Texture], m: &MetallicRoughness, at: MapCoordinates) -> f32 {
    let Some((map, strength)) = m.maps.occlusion else {
        return 1.0;
    };
    map_texel(textures, Some(map), at, true).map_or(1.0, |t| 1.0 + strength * (t.x - 1.0))
}

/// Metallic and roughness: the factors times the metallic-roughness texture's blue and green.
pub fn metallic_roughness(
    textures: &[Texture],
    m: &MetallicRoughness,
    at: MapCoordinates,
) -> (f32, f32) {
    match map_texel(textures, m.maps.metallic_roughness, at, true) {
        Some(t) => (
            (m.metallic * t.z).clamp(0.0, 1.0),
            (m.roughness * t.y).clamp(0.0, 1.0),
        ),
        None => (m.metallic, m.roughness),
    }
}

/// KHR_materials_specular's strength: specularFactor times its texture's alpha.
pub fn specular(textures: &[Texture], m: &MetallicRoughness, at: MapCoordinates) -> f32 {
    match map_texel(textures, m.maps.specular, at, true) {
        Some(t) => (m.specular * t.w).clamp(0.0, 1.0),
        None => m.specular,
    }
}

/// KHR_materials_specular's colour: specularColorFactor times its (sRGB) texture's colour.
pub fn specular_color(textures: &[Texture], m: &MetallicRoughness, at: MapCoordinates) -> Vec3 {
    match map_texel(textures, m.maps.specular_color, at, true) {
        Some(t) => (m.specular_color * t.truncate()).max(Vec3::ZERO),
        None => m.specular_color,
    }
}

/// What scales KHR_materials_transmission's share: its texture's red channel (1 without one).
pub fn transmission(textures: &[Texture], m: &MetallicRoughness, at: MapCoordinates) -> f32 {
    map_texel(textures, m.maps.transmission, at, true).map_or(1.0, |t| t.x.clamp(0.0, 1.0))
}

/// The clear coat and sheen at a point: each factor times its texture's channel (clearcoat's
/// red, its roughness's green, the sheen colour's sRGB colour, its roughness's alpha).
pub fn layers(textures: &[Texture], m: &MetallicRoughness, at: MapCoordinates) -> Layers {
    let l = &m.layers;
    if l.is_empty() {
        return *l;
    }
    let maps = &m.maps;
    let read = |map: Option<Map>| map_texel(textures, map, at, true);
    Layers {
        clearcoat: read(maps.clearcoat).map_or(l.clearcoat, |t| l.clearcoat * t.x.clamp(0.0, 1.0)),
        clearcoat_roughness: read(maps.clearcoat_roughness).map_or(l.clearcoat_roughness, |t| {
            l.clearcoat_roughness * t.y.clamp(0.0, 1.0)
        }),
        sheen_color: read(maps.sheen_color).map_or(l.sheen_color, |t| {
            l.sheen_color * t.truncate().max(Vec3::ZERO)
        }),
        sheen_roughness: read(maps.sheen_roughness).map_or(l.sheen_roughness, |t| {
            l.sheen_roughness * t.w.clamp(0.0, 1.0)
        }),
    }
}

/// KHR_materials_anisotropy at a point: the strength times the texture's blue channel, and in
/// `rotation` the unit direction of increased roughness in tangent space, the texture's
/// (2·rg − 1, normalised; the tangent without a texture) turned by anisotropyRotation. The
/// world direction is left for the caller, who knows the tangent frame.
pub fn anisotropy(
    textures: &[Texture],
    m: &MetallicRoughness,
    at: MapCoordinates,
) -> Option<Anisotropy> {
    let a = m.anisotropy?;
    let Some(t) = map_texel(textures, m.maps.anisotropy, at, true) else {
        return Some(a);
    };
    let local = (2.0 * Vec2::new(t.x, t.y) - Vec2::ONE).normalize_or(Vec2::X);
    let (c, s) = (a.rotation.x, a.rotation.y);
    Some(Anisotropy {
        strength: (a.strength * t.z).clamp(0.0, 1.0),
        rotation: Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y),
        ..a
    })
}

/// KHR_materials_iridescence at a point: the factor times its texture's red channel, the
/// thickness mix(minimum, maximum, the thickness texture's green) (the maximum without one).
pub fn iridescence(
    textures: &[Texture],
    m: &MetallicRoughness,
    at: MapCoordinates,
) -> Option<Iridescence> {
    let i = m.iridescence?;
    let read = |map: Option<Map>| map_texel(textures, map, at, true);
    let (low, high) = i.thickness_range;
    Some(Iridescence {
        factor: read(m.maps.iridescence).map_or(i.factor, |t| i.factor * t.x.clamp(0.0, 1.0)),
        thickness: read(m.maps.iridescence_thickness)
            .map_or(i.thickness, |t| low + (high - low) * t.y.clamp(0.0, 1.0)),
        ..i
    })
}

/// KHR_materials_diffuse_transmission at a point: the factor times the texture's alpha, the
/// colour times the colour texture's.
pub fn diffuse_transmission(
    textures: &[Texture],
    m: &MetallicRoughness,
    at: MapCoordinates,
) -> Option<DiffuseTransmission> {
    let d = m.diffuse_transmission?;
    let read = |map: Option<Map>| map_texel(textures, map, at, true);
    Some(DiffuseTransmission {
        factor: read(m.maps.diffuse_transmission)
            .map_or(d.factor, |t| d.factor * t.w.clamp(0.0, 1.0)),
        color: read(m.maps.diffuse_transmission_color)
            .map_or(d.color, |t| d.color * t.truncate().max(Vec3::ZERO)),
    })
}

/// The material's parameters at a point: `m` with metallic, roughness, specular, specular
/// colour and the layers read from their textures, and the share transmitted there (factor ×
/// texture × (1 − metallic)).
pub fn parameters_at(
    textures: &[Texture],
    m: &MetallicRoughness,
    at: MapCoordinates,
) -> MetallicRoughness {
    let (metallic, roughness) = metallic_roughness(textures, m, at);
    MetallicRoughness {
        metallic,
        roughness,
        specular: specular(textures, m, at),
        specular_color: specular_color(textures, m, at),
        transmission: (m.transmission * transmission(textures, m, at) * (1.0 - metallic))
            .clamp(0.0, 1.0),
        layers: layers(textures, m, at),
        anisotropy: anisotropy(textures, m, at),
        iridescence: iridescence(textures, m, at),
        diffuse_transmission: diffuse_transmission(textures, m, at),
        ..*m
    }
}

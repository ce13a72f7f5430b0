//! glTF metallic-roughness materials for the spec's BRDF, with their textures.
//!
//! baseColorFactor, metallicFactor, roughnessFactor, emissiveFactor and every texture are used
//! per texel: base colour, emissive, normal (with its scale), occlusion (with its strength),
//! metallic-roughness, KHR_materials_specular's two and KHR_materials_transmission's; with
//! KHR_materials_ior, _emissive_strength and _unlit, and KHR_materials_transmission / ior /
//! volume as a dielectric; alphaMode (with alphaCutoff and the factor's alpha) and doubleSided;
//! the clearcoat and sheen layers with their textures (read by [`super::layers`]).

use glam::{Vec2, Vec3};
use gltf::json::texture::Info;

use gltf::json::material::AlphaMode as JsonAlphaMode;
use gltf::json::validation::Checked;

use super::{Loader, Res};
use crate::material::{AlphaMode, Dielectric, MAP_KINDS, Map, Maps, Material, MetallicRoughness};

/// Which textures of a material its primitive can apply (it has their texture coordinates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Textured {
    /// The base-colour texture.
    pub base: bool,
    /// The emissive texture.
    pub emissive: bool,
    /// For each kind of per-hit map, in the order of [`Maps`]' fields, the index of the mesh's
    /// `map_texcoords` array it reads (`None`: no such map, or not its coordinates).
    pub maps: [Option<usize>; MAP_KINDS],
}

/// The per-hit maps' names, in the order of [`Maps`]' fields, for messages.
const MAP_NAMES: [&str; MAP_KINDS] = [
    "normal",
    "occlusion",
    "metallic-roughness",
    "specular",
    "specular-colour",
    "transmission",
    "clearcoat",
    "clearcoat-roughness",
    "clearcoat-normal",
    "sheen-colour",
    "sheen-roughness",
    "anisotropy",
    "iridescence",
    "iridescence-thickness",
    "diffuse-transmission",
    "diffuse-transmission-colour",
];

/// Which per-hit maps' texels are sRGB colours (the specular colour), in the same order.
const MAP_IS_SRGB: [bool; MAP_KINDS] = [
    false, false, false, false, true, false, false, false, false, true, false, false, false, false,
    false, true,
];

/// The texture coordinate arrays a primitive keeps for its material's per-hit maps.
#[derive(Clone, Debug, PartialEq, Default)]
pub(super) struct MapTexcoords {
    /// The distinct (TEXCOORD set, transform) pairs the maps read, in the order of the mesh's
    /// `map_texcoords`.
    pub arrays: Vec<(u32, UvTransform)>,
    /// Which array each kind of map reads (see [`Textured::maps`]).
    pub of_map: [Option<usize>; MAP_KINDS],
}

/// Every texture a material refers to, with whether its colour is sRGB-encoded: base colour,
/// emissive, then the per-hit maps (what [`super::Loader::texture`] may be asked for; a
/// reference the material cannot read is left out, and fails where the material is built).
pub(super) fn texture_references(json: &gltf::json::Material) -> Vec<(usize, bool)> {
    let colour = [
        json.pbr_metallic_roughness.base_color_texture.as_ref(),
        json.emissive_texture.as_ref(),
    ];
    let colour = colour
        .into_iter()
        .flatten()
        .map(|t| (t.index.value(), true));
    let maps = map_infos(json).unwrap_or_default();
    let maps = maps
        .into_iter()
        .zip(MAP_IS_SRGB)
        .filter_map(|(info, srgb)| info.map(|i| (i.index.value(), srgb)));
    colour.chain(maps).collect()
}

/// The texture references of a material's per-hit maps, in the order of [`Maps`]' fields.
fn map_infos(json: &gltf::json::Material) -> Res<[Option<Info>; MAP_KINDS]> {
    let normal = json.normal_texture.as_ref().map(|t| {
        super::layers::as_info(
            t.index,
            t.tex_coord,
            t.extensions.as_ref().map(|e| &e.others),
        )
    });
    let occlusion = json.occlusion_texture.as_ref().map(|t| {
        super::layers::as_info(
            t.index,
            t.tex_coord,
            t.extensions.as_ref().map(|e| &e.others),
        )
    });
    let ext = json.extensions.as_ref();
    let specular = ext.and_then(|e| e.specular.as_ref());
    let (
        [
            coat,
            coat_roughness,
            coat_normal,
            sheen_color,
            sheen_roughness,
        ],
        _,
    ) = super::layers::layer_infos(json)?;
    let [iridescence, iridescence_thickness] = super::layers::iridescence_infos(json)?;
    let [diffuse_transmission, diffuse_transmission_color] =
        super::diffuse_transmission::infos(json)?;
    Ok([
        normal.transpose()?,
        occlusion.transpose()?,
        json.pbr_metallic_roughness
            .metallic_roughness_texture
            .clone(),
        specular.and_then(|s| s.specular_texture.clone()),
        specular.and_then(|s| s.specular_color_texture.clone()),
        ext.and_then(|e| e.transmission.as_ref())
            .and_then(|t| t.transmission_texture.clone()),
        coat,
        coat_roughness,
        coat_normal,
        sheen_color,
        sheen_roughness,
        super::layers::anisotropy_info(json)?,
        iridescence,
        iridescence_thickness,
        diffuse_transmission,
        diffuse_transmission_color,
    ])
}

/// A texture reference's KHR_texture_transform: uv ↦ offset + R(rotation)·(scale ⊙ uv), the
/// rotation turning the UVs counter-clockwise in the image's y-down frame (u' = cos·u + sin·v,
/// v' = −sin·u + cos·v; the extension's example, offset (0, 1), rotation 90° and scale ½, then
/// maps the unit square onto the lower-left quadrant). Affine, so it is applied to a mesh's
/// texture coordinates once, at load, and interpolates exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UvTransform {
    offset: Vec2,
    rotation: f32,
    scale: Vec2,
}

impl UvTransform {
    /// The transform of a textureInfo (identity without the extension); `None` when a value is
    /// not finite.
    fn of(info: &gltf::json::texture::Info) -> Option<UvTransform> {
        let Some(t) = info
            .extensions
            .as_ref()
            .and_then(|e| e.texture_transform.as_ref())
        else {
            return Some(UvTransform::IDENTITY);
        };
        let transform = UvTransform {
            offset: Vec2::from_array(t.offset.0),
            rotation: t.rotation.0,
            scale: Vec2::from_array(t.scale.0),
        };
        (transform.offset.is_finite()
            && transform.rotation.is_finite()
            && transform.scale.is_finite())
        .then_some(transform)
    }

    /// No change.
    pub const IDENTITY: UvTransform = UvTransform {
        offset: Vec2::ZERO,
        rotation: 0.0,
        scale: Vec2::ONE,
    };

    /// The transformed coordinates of `uv`.
    pub fn apply(&self, uv: Vec2) -> Vec2 {
        let s = uv * self.scale;
        let (sin, cos) = self.rotation.sin_cos();
        self.offset + Vec2::new(cos * s.x + sin * s.y, -sin * s.x + cos * s.y)
    }
}

/// A texture reference's TEXCOORD set (the extension's `texCoord` overrides it) and transform.
fn texcoord_of(info: &gltf::json::texture::Info) -> Res<(u32, UvTransform)> {
    let set = info
        .extensions
        .as_ref()
        .and_then(|e| e.texture_transform.as_ref())
        .and_then(|t| t.tex_coord)
        .unwrap_or(info.tex_coord);
    let transform = UvTransform::of(info)
        .ok_or_else(|| "KHR_texture_transform has a non-finite value".to_string())?;
    Ok((set, transform))
}

impl Loader<'_> {
    /// The TEXCOORD set and transform the base-colour texture of glTF material `material` uses,
    /// when it has one.
    pub(super) fn base_color_texcoord(
        &self,
        material: Option<usize>,
    ) -> Res<Option<(u32, UvTransform)>> {
        let Some(json) = material.and_then(|m| self.root.materials.get(m)) else {
            return Ok(None);
        };
        json.pbr_metallic_roughness
            .base_color_texture
            .as_ref()
            .map(texcoord_of)
            .transpose()
    }

    /// The TEXCOORD set and transform the emissive texture of glTF material `material` uses,
    /// when it has one.
    pub(super) fn emissive_texcoord(
        &self,
        material: Option<usize>,
    ) -> Res<Option<(u32, UvTransform)>> {
        let Some(json) = material.and_then(|m| self.root.materials.get(m)) else {
            return Ok(None);
        };
        json.emissive_texture.as_ref().map(texcoord_of).transpose()
    }

    /// The texture coordinate arrays the per-hit maps of glTF material `material` read, on a
    /// primitive that has the TEXCOORD sets `has_set` accepts (a map whose set it lacks is not
    /// applied, with a warning naming `label`).
    pub(super) fn map_texcoords(
        &mut self,
        material: Option<usize>,
        has_set: impl Fn(u32) -> bool,
        label: &str,
    ) -> Res<MapTexcoords> {
        let mut out = MapTexcoords::default();
        let Some(json) = material.and_then(|m| self.root.materials.get(m)) else {
            return Ok(out);
        };
        let infos = map_infos(json).map_err(|e| {
            let name = json
                .name
                .clone()
                .unwrap_or_else(|| format!("material {}", material.unwrap_or_default()));
            format!("material '{name}': {e}")
        })?;
        for (kind, info) in infos.iter().enumerate() {
            let Some(info) = info else { continue };
            let (set, transform) =
                texcoord_of(info).map_err(|e| format!("{} texture: {e}", MAP_NAMES[kind]))?;
            if !has_set(set) {
                self.warn(format!(
                    "{label}: its {} texture uses TEXCOORD_{set}, which the primitive lacks: \
                     the texture is not applied",
                    MAP_NAMES[kind]
                ));
                continue;
            }
            let array = match out.arrays.iter().position(|a| *a == (set, transform)) {
                Some(i) => i,
                None => {
                    out.arrays.push((set, transform));
                    out.arrays.len() - 1
                }
            };
            out.of_map[kind] = Some(array);
        }
        Ok(out)
    }

    /// The scene material for glTF material `material` (`None`: glTF's default material), with
    /// the textures `textured` allows; converted once per combination.
    pub(super) fn material(&mut self, material: Option<usize>, textured: Textured) -> Res<usize> {
        let key = (material, textured);
        if let Some(&(_, index)) = self.material_cache.iter().find(|(k, _)| *k == key) {
            return Ok(index);
        }
        let converted = match material {
            // glTF 2.0 §3.9.6: a primitive without a material gets the defaults (white,
            // metallic 1, roughness 1).
            None => Material::metallic_roughness(
                "default (glTF)".to_string(),
                MetallicRoughness::default(),
            ),
            Some(index) => self.convert_material(index, textured)?,
        };
        let index = self.scene.materials.len();
        self.scene.materials.push(converted);
        self.material_cache.push((key, index));
        Ok(index)
    }

    fn convert_material(&mut self, index: usize, textured: Textured) -> Res<Material> {
        let root = self.root;
        let json = root
            .materials
            .get(index)
            .ok_or_else(|| format!("material {index} does not exist"))?;
        let name = json
            .name
            .clone()
            .unwrap_or_else(|| format!("material {index}"));
        let pbr = &json.pbr_metallic_roughness;
        let [r, g, b, alpha] = pbr.base_color_factor.0;
        let ext = json.extensions.as_ref();
        let strength = ext
            .and_then(|e| e.emissive_strength.as_ref())
            .map_or(1.0, |s| s.emissive_strength.0);
        let emission = Vec3::from_array(json.emissive_factor.0) * strength;
        let cutoff = json.alpha_cutoff.map_or(0.5, |c| c.0);
        let factors = [
            r,
            g,
            b,
            alpha,
            cutoff,
            pbr.metallic_factor.0,
            pbr.roughness_factor.0,
        ];
        if factors.iter().any(|f| !f.is_finite()) || !emission.is_finite() || strength < 0.0 {
            return Err(format!("material '{name}' has a non-finite factor"));
        }
        // Textures scale the factors per texel (`material::textures`).
        let metallic = pbr.metallic_factor.0.clamp(0.0, 1.0);
        let roughness = pbr.roughness_factor.0.clamp(0.0, 1.0);
        let base = Vec3::new(r, g, b).max(Vec3::ZERO);
        let ior = ext.and_then(|e| e.ior.as_ref()).map_or(1.5, |i| i.ior.0);
        if !(ior.is_finite() && ior >= 1.0) {
            return Err(format!(
                "material '{name}': KHR_materials_ior's ior must be ≥ 1, found {ior}"
            ));
        }
        // KHR_materials_specular: the strength and colour of the dielectric's specular layer
        // (their textures, alpha and sRGB colour, scale them per texel).
        let (specular, specular_color) = match ext.and_then(|e| e.specular.as_ref()) {
            Some(s) => {
                let factor = s.specular_factor.0;
                let tint = Vec3::from_array(s.specular_color_factor.0);
                if !factor.is_finite() || !tint.is_finite() {
                    return Err(format!(
                        "material '{name}': KHR_materials_specular has a non-finite factor"
                    ));
                }
                (factor.clamp(0.0, 1.0), tint.max(Vec3::ZERO))
            }
            None => (1.0, Vec3::ONE),
        };
        let alpha_mode = match json.alpha_mode {
            Checked::Valid(JsonAlphaMode::Opaque) => AlphaMode::Opaque,
            Checked::Valid(JsonAlphaMode::Mask) => AlphaMode::Mask { cutoff },
            Checked::Valid(JsonAlphaMode::Blend) => AlphaMode::Blend,
            Checked::Invalid => {
                return Err(format!(
                    "material '{name}': alphaMode must be OPAQUE, MASK or BLEND"
                ));
            }
        };
        let dielectric = self.transmission(json, &name, base, metallic, ior)?;
        let emissive_texture = match (&json.emissive_texture, textured.emissive) {
            (Some(info), true) => self
                .texture(info.index.value(), true)
                .map_err(|e| format!("material '{name}': {e}"))?,
            _ => None,
        };
        let maps = self
            .maps(json, textured)
            .map_err(|e| format!("material '{name}': {e}"))?;
        let parameters = MetallicRoughness {
            base_color: base,
            metallic,
            roughness,
            ior,
            specular,
            specular_color,
            transmission: dielectric.map_or(0.0, |(_, factor)| factor),
            emission: emission.max(Vec3::ZERO),
            emissive_texture,
            unlit: ext.is_some_and(|e| e.unlit.is_some()),
            base_alpha: alpha.clamp(0.0, 1.0),
            alpha_mode,
            double_sided: json.double_sided,
            maps,
            layers: super::layers::layers(json).map_err(|e| format!("material '{name}': {e}"))?,
            anisotropy: super::layers::anisotropy(json)
                .map_err(|e| format!("material '{name}': {e}"))?,
            iridescence: super::layers::iridescence(json)
                .map_err(|e| format!("material '{name}': {e}"))?,
            diffuse_transmission: super::diffuse_transmission::parameters(json)
                .map_err(|e| format!("material '{name}': {e}"))?,
        };
        let mut material = Material::metallic_roughness(name, parameters);
        material.dielectric = dielectric.map(|(glass, _)| glass);
        if textured.base
            && let Some(info) = &pbr.base_color_texture
        {
            material.base_color_texture = self
                .texture(info.index.value(), true)
                .map_err(|e| format!("material '{}': {e}", material.name))?;
        }
        Ok(material)
    }

    /// The per-hit maps of material `json` that `textured` lets its primitive apply.
    fn maps(&mut self, json: &gltf::json::Material, textured: Textured) -> Res<Maps> {
        let infos = map_infos(json)?;
        let mut map = |kind: usize| -> Res<Option<Map>> {
            let (Some(info), Some(texcoords)) = (&infos[kind], textured.maps[kind]) else {
                return Ok(None);
            };
            let texture = self
                .texture(info.index.value(), MAP_IS_SRGB[kind])
                .map_err(|e| format!("{} texture: {e}", MAP_NAMES[kind]))?;
            Ok(texture.map(|texture| Map { texture, texcoords }))
        };
        let scale = json.normal_texture.as_ref().map_or(1.0, |t| t.scale);
        let strength = json
            .occlusion_texture
            .as_ref()
            .map_or(1.0, |t| t.strength.0);
        let coat_scale = super::layers::layer_infos(json)?.1;
        if !scale.is_finite() || !strength.is_finite() {
            return Err(
                "the normal texture's scale or the occlusion's strength is not finite".to_string(),
            );
        }
        Ok(Maps {
            normal: map(0)?.map(|m| (m, scale)),
            occlusion: map(1)?.map(|m| (m, strength.clamp(0.0, 1.0))),
            metallic_roughness: map(2)?,
            specular: map(3)?,
            specular_color: map(4)?,
            transmission: map(5)?,
            clearcoat: map(6)?,
            clearcoat_roughness: map(7)?,
            clearcoat_normal: map(8)?.map(|m| (m, coat_scale)),
            sheen_color: map(9)?,
            sheen_roughness: map(10)?,
            anisotropy: map(11)?,
            iridescence: map(12)?,
            iridescence_thickness: map(13)?,
            diffuse_transmission: map(14)?,
            diffuse_transmission_color: map(15)?,
        })
    }

    /// KHR_materials_transmission (its factor; metals do not transmit: the share is
    /// factor × (1 − metallic), per texel where a metallic-roughness or transmission texture
    /// varies it), with KHR_materials_ior and KHR_materials_volume: a thin wall without a
    /// volume (glTF's default), else a refracting medium whose attenuation colour c remains
    /// after the attenuation distance d (σ = −ln c / d). `None` for an opaque material (no
    /// texel transmits); with the glass (its colour at the factors), transmissionFactor.
    fn transmission(
        &self,
        json: &gltf::json::Material,
        name: &str,
        base: Vec3,
        metallic: f32,
        ior: f32,
    ) -> Res<Option<(Dielectric, f32)>> {
        let Some(ext) = json.extensions.as_ref() else {
            return Ok(None);
        };
        let Some(t) = ext.transmission.as_ref() else {
            return Ok(None);
        };
        let factor = t.transmission_factor.0;
        let share = (factor * (1.0 - metallic)).clamp(0.0, 1.0);
        // A metallic-roughness texture can make a texel less metallic than the factor.
        let varies = json
            .pbr_metallic_roughness
            .metallic_roughness_texture
            .is_some();
        if !share.is_finite() || !(share > 0.0 || varies && factor > 0.0) {
            return Ok(None);
        }
        let (thin_walled, absorption) = match &ext.volume {
            Some(v) if v.thickness_factor.0 > 0.0 => {
                let c = Vec3::from_array(v.attenuation_color.0);
                let d = v.attenuation_distance.0;
                if !(c.is_finite() && c.cmpgt(Vec3::ZERO).all() && c.cmple(Vec3::ONE).all())
                    || d.is_nan()
                    || d <= 0.0
                {
                    return Err(format!(
                        "material '{name}': KHR_materials_volume needs an attenuationColor in \
                         (0, 1] and an attenuationDistance > 0"
                    ));
                }
                // An infinite distance is clear.
                (false, -c.map(f32::ln) / d)
            }
            _ => (true, Vec3::ZERO),
        };
        // Dispersion bends the colours apart inside a volume; a thin wall bends nothing.
        let dispersion =
            super::dispersion::dispersion(json).map_err(|e| format!("material '{name}': {e}"))?;
        let glass = Dielectric {
            ior,
            transmission: base.clamp(Vec3::ZERO, Vec3::ONE) * share,
            absorption,
            thin_walled,
            dispersion: if thin_walled { 0.0 } else { dispersion },
        };
        Ok(Some((glass, factor.clamp(0.0, 1.0))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_extensions_example_maps_the_square_onto_the_lower_left_quadrant() {
        // offset (0, 1), rotation 90°, scale ½: "only the lower left quadrant of the source
        // image, rotated clockwise 90°".
        let t = UvTransform {
            offset: Vec2::new(0.0, 1.0),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::splat(0.5),
        };
        for (uv, expected) in [
            ((0.0, 0.0), (0.0, 1.0)),
            ((1.0, 0.0), (0.0, 0.5)),
            ((0.0, 1.0), (0.5, 1.0)),
            ((1.0, 1.0), (0.5, 0.5)),
        ] {
            let got = t.apply(Vec2::new(uv.0, uv.1));
            assert!(
                (got - Vec2::new(expected.0, expected.1)).length() < 1e-6,
                "{uv:?} -> {got}"
            );
        }
        // The other reading of the rotation sends (1, 0) outside the image.
        let (sin, cos) = t.rotation.sin_cos();
        let s = Vec2::new(0.5, 0.0);
        let other = t.offset + Vec2::new(cos * s.x - sin * s.y, sin * s.x + cos * s.y);
        assert!(other.y > 1.0, "{other}");
        assert_eq!(
            UvTransform::IDENTITY.apply(Vec2::new(0.3, 0.7)),
            Vec2::new(0.3, 0.7)
        );
    }

    #[test]
    fn a_transform_and_its_texcoord_override_are_read_from_the_texture_info() {
        let info: gltf::json::texture::Info = serde_json::from_str(
            r#"{"index": 0, "texCoord": 0, "extensions": {"KHR_texture_transform":
                {"offset": [0.25, 0.5], "scale": [2, 2], "texCoord": 1}}}"#,
        )
        .unwrap();
        let (set, t) = texcoord_of(&info).unwrap();
        assert_eq!(set, 1);
        assert_eq!(t.apply(Vec2::new(0.5, 0.25)), Vec2::new(1.25, 1.0));
        let plain: gltf::json::texture::Info =
            serde_json::from_str(r#"{"index": 0, "texCoord": 2}"#).unwrap();
        assert_eq!(texcoord_of(&plain).unwrap(), (2, UvTransform::IDENTITY));
    }
}

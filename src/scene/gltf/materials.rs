//! glTF metallic-roughness materials for the spec's BRDF, with their base-colour and emissive textures.
//!
//! baseColorFactor, metallicFactor, roughnessFactor, emissiveFactor, the base-colour and emissive
//! textures are used per texel; a metallic-roughness map through its mean; KHR_materials_specular
//! (factor, colour, their textures through their means), _ior, _emissive_strength and _unlit; and
//! KHR_materials_transmission / ior / volume as a dielectric. Normal and occlusion maps, alpha and
//! doubleSided are not yet used.

use glam::Vec3;

use super::{Loader, Res};
use crate::material::{Dielectric, Material, MetallicRoughness};

/// Which textures of a material its primitive can apply (it has their texture coordinates).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Textured {
    /// The base-colour texture.
    pub base: bool,
    /// The emissive texture.
    pub emissive: bool,
}

impl Loader<'_> {
    /// The TEXCOORD set the base-colour texture of glTF material `material` uses, when it has one.
    pub(super) fn base_color_texcoord(&self, material: Option<usize>) -> Option<u32> {
        let json = self.root.materials.get(material?)?;
        json.pbr_metallic_roughness
            .base_color_texture
            .as_ref()
            .map(|info| info.tex_coord)
    }

    /// The TEXCOORD set the emissive texture of glTF material `material` uses, when it has one.
    pub(super) fn emissive_texcoord(&self, material: Option<usize>) -> Option<u32> {
        let json = self.root.materials.get(material?)?;
        json.emissive_texture.as_ref().map(|info| info.tex_coord)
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
        let [r, g, b, _alpha] = pbr.base_color_factor.0;
        let ext = json.extensions.as_ref();
        let strength = ext
            .and_then(|e| e.emissive_strength.as_ref())
            .map_or(1.0, |s| s.emissive_strength.0);
        let emission = Vec3::from_array(json.emissive_factor.0) * strength;
        let factors = [r, g, b, pbr.metallic_factor.0, pbr.roughness_factor.0];
        if factors.iter().any(|f| !f.is_finite()) || !emission.is_finite() || strength < 0.0 {
            return Err(format!("material '{name}' has a non-finite factor"));
        }
        let mean = |this: &Self, info: &gltf::json::texture::Info, srgb: bool| {
            this.mean_texel(info.index.value(), srgb)
                .map_err(|e| format!("material '{name}': {e}"))
        };
        // A metallic-roughness map scales the factors per texel; its mean stands in for it.
        let (roughness_scale, metallic_scale) = match &pbr.metallic_roughness_texture {
            Some(info) => {
                let m = mean(self, info, false)?;
                (m.y, m.z)
            }
            None => (1.0, 1.0),
        };
        let metallic = (pbr.metallic_factor.0 * metallic_scale).clamp(0.0, 1.0);
        let roughness = (pbr.roughness_factor.0 * roughness_scale).clamp(0.0, 1.0);
        let base = Vec3::new(r, g, b).max(Vec3::ZERO);
        let ior = ext.and_then(|e| e.ior.as_ref()).map_or(1.5, |i| i.ior.0);
        if !(ior.is_finite() && ior >= 1.0) {
            return Err(format!(
                "material '{name}': KHR_materials_ior's ior must be ≥ 1, found {ior}"
            ));
        }
        // KHR_materials_specular: the strength (alpha of its texture) and colour (sRGB texture)
        // of the dielectric's specular layer, textures through their means.
        let (specular, specular_color) = match ext.and_then(|e| e.specular.as_ref()) {
            Some(s) => {
                let strength = match &s.specular_texture {
                    Some(info) => mean(self, info, false)?.w,
                    None => 1.0,
                };
                let colour = match &s.specular_color_texture {
                    Some(info) => mean(self, info, true)?.truncate(),
                    None => Vec3::ONE,
                };
                let factor = s.specular_factor.0 * strength;
                let tint = Vec3::from_array(s.specular_color_factor.0) * colour;
                if !factor.is_finite() || !tint.is_finite() {
                    return Err(format!(
                        "material '{name}': KHR_materials_specular has a non-finite factor"
                    ));
                }
                (factor.clamp(0.0, 1.0), tint.max(Vec3::ZERO))
            }
            None => (1.0, Vec3::ONE),
        };
        let dielectric = self.transmission(json, &name, base, metallic, ior)?;
        let emissive_texture = match (&json.emissive_texture, textured.emissive) {
            (Some(info), true) => self
                .texture(info.index.value())
                .map_err(|e| format!("material '{name}': {e}"))?,
            _ => None,
        };
        let parameters = MetallicRoughness {
            base_color: base,
            metallic,
            roughness,
            ior,
            specular,
            specular_color,
            transmission: dielectric.map_or(0.0, |(_, share)| share),
            emission: emission.max(Vec3::ZERO),
            emissive_texture,
            unlit: ext.is_some_and(|e| e.unlit.is_some()),
        };
        let mut material = Material::metallic_roughness(name, parameters);
        material.dielectric = dielectric.map(|(glass, _)| glass);
        if textured.base
            && let Some(info) = &pbr.base_color_texture
        {
            material.base_color_texture = self
                .texture(info.index.value())
                .map_err(|e| format!("material '{}': {e}", material.name))?;
        }
        Ok(material)
    }

    /// KHR_materials_transmission (factor × the mean of its texture's red channel; metals do not
    /// transmit), with KHR_materials_ior and KHR_materials_volume: a thin wall without a volume
    /// (glTF's default), else a refracting medium whose attenuation colour c remains after the
    /// attenuation distance d (σ = −ln c / d). `None` for an opaque material; with the glass,
    /// the share of light transmitted.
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
        let scale = match &t.transmission_texture {
            Some(info) => {
                self.mean_texel(info.index.value(), false)
                    .map_err(|e| format!("material '{name}': {e}"))?
                    .x
            }
            None => 1.0,
        };
        let share = (t.transmission_factor.0 * scale * (1.0 - metallic)).clamp(0.0, 1.0);
        if !share.is_finite() || share <= 0.0 {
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
        let glass = Dielectric {
            ior,
            transmission: base.clamp(Vec3::ZERO, Vec3::ONE) * share,
            absorption,
            thin_walled,
        };
        Ok(Some((glass, share)))
    }
}

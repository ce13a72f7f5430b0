//! glTF metallic-roughness materials mapped onto the lecture's model, with their base-colour texture.
//!
//! baseColorFactor, metallicFactor, roughnessFactor and the base-colour texture are used, a
//! metallic-roughness map through its mean, and KHR_materials_transmission / ior / volume as a
//! dielectric; normal, occlusion and emissive maps, alpha and doubleSided are not yet used.

use glam::Vec3;

use super::{Loader, Res};
use crate::material::{Dielectric, Material};

impl Loader<'_> {
    /// The TEXCOORD set the base-colour texture of glTF material `material` uses, when it has one.
    pub(super) fn base_color_texcoord(&self, material: Option<usize>) -> Option<u32> {
        let json = self.root.materials.get(material?)?;
        json.pbr_metallic_roughness
            .base_color_texture
            .as_ref()
            .map(|info| info.tex_coord)
    }

    /// The scene material for glTF material `material` (`None`: the default material), with or
    /// without its base-colour texture; converted once per combination.
    pub(super) fn material(&mut self, material: Option<usize>, textured: bool) -> Res<usize> {
        let key = (material, textured);
        if let Some(&(_, index)) = self.material_cache.iter().find(|(k, _)| *k == key) {
            return Ok(index);
        }
        let converted = match material {
            // glTF's default material is base colour 1, metallic 1, roughness 1: a rough white
            // metal, which renders nearly black under the lecture's model. A light grey Lambert
            // surface (0.8, metallic 0, roughness 1) looks like what the file's author saw.
            None => Material::from_metallic_roughness(
                "default (glTF)".to_string(),
                Vec3::splat(0.8),
                0.0,
                1.0,
            ),
            Some(index) => self.convert_material(index, textured)?,
        };
        let index = self.scene.materials.len();
        self.scene.materials.push(converted);
        self.material_cache.push((key, index));
        Ok(index)
    }

    fn convert_material(&mut self, index: usize, textured: bool) -> Res<Material> {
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
        let factors = [r, g, b, pbr.metallic_factor.0, pbr.roughness_factor.0];
        if factors.iter().any(|f| !f.is_finite()) {
            return Err(format!("material '{name}' has a non-finite factor"));
        }
        // A metallic-roughness map scales the factors per texel; the lecture's model has one
        // k_s and n per material, so the map's mean stands in for it.
        let (roughness_scale, metallic_scale) = match &pbr.metallic_roughness_texture {
            Some(info) => {
                let mean = self
                    .mean_texel(info.index.value())
                    .map_err(|e| format!("material '{name}': {e}"))?;
                (mean.y, mean.z)
            }
            None => (1.0, 1.0),
        };
        let metallic = (pbr.metallic_factor.0 * metallic_scale).clamp(0.0, 1.0);
        let base = Vec3::new(r, g, b);
        let dielectric = self.transmission(json, &name, base, metallic)?;
        let mut material = Material::from_metallic_roughness(
            name,
            base,
            metallic,
            pbr.roughness_factor.0 * roughness_scale,
        );
        if let Some((glass, transmission)) = dielectric {
            // The transmitted share takes its part of the diffuse lobe (glTF's mix).
            material.diffuse *= 1.0 - transmission;
            material.dielectric = Some(glass);
        }
        if textured && let Some(info) = &pbr.base_color_texture {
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
    ) -> Res<Option<(Dielectric, f32)>> {
        let Some(ext) = json.extensions.as_ref() else {
            return Ok(None);
        };
        let Some(t) = ext.transmission.as_ref() else {
            return Ok(None);
        };
        let scale = match &t.transmission_texture {
            Some(info) => {
                self.mean_texel(info.index.value())
                    .map_err(|e| format!("material '{name}': {e}"))?
                    .x
            }
            None => 1.0,
        };
        let share = (t.transmission_factor.0 * scale * (1.0 - metallic)).clamp(0.0, 1.0);
        if !share.is_finite() || share <= 0.0 {
            return Ok(None);
        }
        let ior = ext.ior.as_ref().map_or(1.5, |i| i.ior.0);
        if !(ior.is_finite() && ior >= 1.0) {
            return Err(format!(
                "material '{name}': KHR_materials_ior's ior must be ≥ 1, found {ior}"
            ));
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

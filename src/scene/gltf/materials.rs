//! glTF metallic-roughness materials mapped onto the lecture's model, with their base-colour texture.
//!
//! baseColorFactor, metallicFactor, roughnessFactor and the base-colour texture are used, and a
//! metallic-roughness map through its mean; normal, occlusion and emissive maps, alpha and
//! doubleSided are ignored on purpose (the model has no terms for them), without warnings.

use glam::Vec3;

use super::{Loader, Res};
use crate::material::Material;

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
            Some(info) => self
                .mean_metallic_roughness(info.index.value())
                .map_err(|e| format!("material '{name}': {e}"))?,
            None => (1.0, 1.0),
        };
        let mut material = Material::from_metallic_roughness(
            name,
            Vec3::new(r, g, b),
            pbr.metallic_factor.0 * metallic_scale,
            pbr.roughness_factor.0 * roughness_scale,
        );
        if textured && let Some(info) = &pbr.base_color_texture {
            let texture = self
                .texture(info.index.value())
                .map_err(|e| format!("material '{}': {e}", material.name))?;
            material.base_color_texture = Some(texture);
        }
        Ok(material)
    }
}

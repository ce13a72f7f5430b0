//! KHR_materials_diffuse_transmission read from the extension object the gltf crate leaves
//! untyped: its factor (finite, clamped to [0, 1]), its colour (finite, at least 0) and its two
//! textures' references.

use glam::Vec3;
use gltf::json::texture::Info;

use super::Res;
use crate::material::DiffuseTransmission;

/// The extension's name.
const NAME: &str = "KHR_materials_diffuse_transmission";

/// The extension as the file writes it, with its defaults.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase", default)]
struct DiffuseTransmissionJson {
    diffuse_transmission_factor: f32,
    diffuse_transmission_texture: Option<Info>,
    diffuse_transmission_color_factor: [f32; 3],
    diffuse_transmission_color_texture: Option<Info>,
}

impl Default for DiffuseTransmissionJson {
    fn default() -> Self {
        DiffuseTransmissionJson {
            diffuse_transmission_factor: 0.0,
            diffuse_transmission_texture: None,
            diffuse_transmission_color_factor: [1.0; 3],
            diffuse_transmission_color_texture: None,
        }
    }
}

/// The extension of material `json`, parsed; `None` where the material lacks it.
fn read(json: &gltf::json::Material) -> Res<Option<DiffuseTransmissionJson>> {
    let Some(value) = json.extensions.as_ref().and_then(|e| e.others.get(NAME)) else {
        return Ok(None);
    };
    serde_json::from_value(value.clone())
        .map(Some)
        .map_err(|e| format!("{NAME}: {e}"))
}

/// The references of the factor's and the colour's textures of material `json`.
pub(super) fn infos(json: &gltf::json::Material) -> Res<[Option<Info>; 2]> {
    Ok(read(json)?.map_or([None, None], |d| {
        [
            d.diffuse_transmission_texture,
            d.diffuse_transmission_color_texture,
        ]
    }))
}

/// The extension's parameters of material `json` (`None` without it).
pub(super) fn parameters(json: &gltf::json::Material) -> Res<Option<DiffuseTransmission>> {
    let Some(d) = read(json)? else {
        return Ok(None);
    };
    let (factor, color) = (
        d.diffuse_transmission_factor,
        Vec3::from_array(d.diffuse_transmission_color_factor),
    );
    if !factor.is_finite() || !color.is_finite() {
        return Err(format!(
            "{NAME}: the factor and colour must be finite (factor {factor}, colour {color})"
        ));
    }
    Ok(Some(DiffuseTransmission {
        factor: factor.clamp(0.0, 1.0),
        color: color.max(Vec3::ZERO),
    }))
}

//! The material layers of KHR_materials_clearcoat and KHR_materials_sheen, the lobe of
//! KHR_materials_anisotropy and the film of KHR_materials_iridescence, read from the extension
//! objects the gltf crate leaves untyped: their factors (checked finite and clamped to their
//! ranges) and their eight textures'
//! references; and the textureInfo of a normal or occlusion texture (the base's, the coat's).

use glam::{Vec2, Vec3};
use gltf::json::material::NormalTexture;
use gltf::json::texture::Info;

use super::Res;
use crate::material::{Anisotropy, Iridescence, Layers};

/// The extensions' names.
const ANISOTROPY: &str = "KHR_materials_anisotropy";
const IRIDESCENCE: &str = "KHR_materials_iridescence";

/// KHR_materials_clearcoat as the file writes it.
#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "camelCase", default)]
struct Clearcoat {
    clearcoat_factor: f32,
    clearcoat_texture: Option<Info>,
    clearcoat_roughness_factor: f32,
    clearcoat_roughness_texture: Option<Info>,
    clearcoat_normal_texture: Option<NormalTexture>,
}

/// KHR_materials_sheen as the file writes it.
#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "camelCase", default)]
struct Sheen {
    sheen_color_factor: [f32; 3],
    sheen_color_texture: Option<Info>,
    sheen_roughness_factor: f32,
    sheen_roughness_texture: Option<Info>,
}

/// KHR_materials_anisotropy as the file writes it.
#[derive(serde::Deserialize, Default)]
#[serde(rename_all = "camelCase", default)]
struct AnisotropyJson {
    anisotropy_strength: f32,
    anisotropy_rotation: f32,
    anisotropy_texture: Option<Info>,
}

/// KHR_materials_iridescence as the file writes it, with the extension's defaults.
#[derive(serde::Deserialize)]
#[serde(rename_all = "camelCase", default)]
struct IridescenceJson {
    iridescence_factor: f32,
    iridescence_texture: Option<Info>,
    iridescence_ior: f32,
    iridescence_thickness_minimum: f32,
    iridescence_thickness_maximum: f32,
    iridescence_thickness_texture: Option<Info>,
}

impl Default for IridescenceJson {
    fn default() -> Self {
        IridescenceJson {
            iridescence_factor: 0.0,
            iridescence_texture: None,
            iridescence_ior: 1.3,
            iridescence_thickness_minimum: 100.0,
            iridescence_thickness_maximum: 400.0,
            iridescence_thickness_texture: None,
        }
    }
}

/// A normal or occlusion texture reference as a textureInfo, its KHR_texture_transform read
/// from the extensions the gltf crate leaves untyped there.
pub(super) fn as_info(
    index: gltf::json::Index<gltf::json::Texture>,
    tex_coord: u32,
    extensions: Option<&serde_json::Map<String, serde_json::Value>>,
) -> Res<Info> {
    let transform = match extensions.and_then(|e| e.get("KHR_texture_transform")) {
        Some(value) => Some(
            serde_json::from_value(value.clone())
                .map_err(|e| format!("KHR_texture_transform: {e}"))?,
        ),
        None => None,
    };
    Ok(Info {
        index,
        tex_coord,
        extensions: transform.map(|t| gltf::json::extensions::texture::Info {
            texture_transform: Some(t),
            others: Default::default(),
        }),
        extras: Default::default(),
    })
}

/// The extension `name` of material `json`, parsed; `None` where the material lacks it.
fn extension<T: serde::de::DeserializeOwned>(
    json: &gltf::json::Material,
    name: &str,
) -> Res<Option<T>> {
    let Some(value) = json.extensions.as_ref().and_then(|e| e.others.get(name)) else {
        return Ok(None);
    };
    serde_json::from_value(value.clone())
        .map(Some)
        .map_err(|e| format!("{name}: {e}"))
}

/// The references of the layers' textures, in the order of [`crate::material::Maps`]' layer
/// fields (clearcoat, its roughness, its normal, sheen colour, sheen roughness), the normal's
/// as a textureInfo with its scale.
pub(super) fn layer_infos(json: &gltf::json::Material) -> Res<([Option<Info>; 5], f32)> {
    let coat: Clearcoat = extension(json, "KHR_materials_clearcoat")?.unwrap_or_default();
    let sheen: Sheen = extension(json, "KHR_materials_sheen")?.unwrap_or_default();
    let (normal, scale) = match coat.clearcoat_normal_texture {
        Some(t) => {
            let info = as_info(
                t.index,
                t.tex_coord,
                t.extensions.as_ref().map(|e| &e.others),
            )?;
            (Some(info), t.scale)
        }
        None => (None, 1.0),
    };
    if !scale.is_finite() {
        return Err("KHR_materials_clearcoat: the normal texture's scale is not finite".into());
    }
    let infos = [
        coat.clearcoat_texture,
        coat.clearcoat_roughness_texture,
        normal,
        sheen.sheen_color_texture,
        sheen.sheen_roughness_texture,
    ];
    Ok((infos, scale))
}

/// The layers' factors of material `json` (all off without the extensions).
pub(super) fn layers(json: &gltf::json::Material) -> Res<Layers> {
    let coat: Clearcoat = extension(json, "KHR_materials_clearcoat")?.unwrap_or_default();
    let sheen: Sheen = extension(json, "KHR_materials_sheen")?.unwrap_or_default();
    let color = Vec3::from_array(sheen.sheen_color_factor);
    let factors = [
        coat.clearcoat_factor,
        coat.clearcoat_roughness_factor,
        sheen.sheen_roughness_factor,
    ];
    if factors.iter().any(|f| !f.is_finite()) || !color.is_finite() {
        return Err("KHR_materials_clearcoat or _sheen has a non-finite factor".into());
    }
    Ok(Layers {
        clearcoat: coat.clearcoat_factor.clamp(0.0, 1.0),
        clearcoat_roughness: coat.clearcoat_roughness_factor.clamp(0.0, 1.0),
        sheen_color: color.clamp(Vec3::ZERO, Vec3::ONE),
        sheen_roughness: sheen.sheen_roughness_factor.clamp(0.0, 1.0),
    })
}

/// Whether material `json` carries KHR_materials_anisotropy (its primitives then need tangents).
pub(super) fn is_anisotropic(json: &gltf::json::Material) -> bool {
    json.extensions
        .as_ref()
        .is_some_and(|e| e.others.contains_key(ANISOTROPY))
}

/// The anisotropy texture's reference of material `json`.
pub(super) fn anisotropy_info(json: &gltf::json::Material) -> Res<Option<Info>> {
    let read: Option<AnisotropyJson> = extension(json, ANISOTROPY)?;
    Ok(read.and_then(|a| a.anisotropy_texture))
}

/// KHR_materials_anisotropy of material `json` (`None` without it): the strength clamped to
/// [0, 1], the rotation as its cosine and sine.
pub(super) fn anisotropy(json: &gltf::json::Material) -> Res<Option<Anisotropy>> {
    let Some(read) = extension::<AnisotropyJson>(json, ANISOTROPY)? else {
        return Ok(None);
    };
    let (strength, rotation) = (read.anisotropy_strength, read.anisotropy_rotation);
    if !strength.is_finite() || !rotation.is_finite() {
        return Err(format!(
            "{ANISOTROPY} has a non-finite strength or rotation"
        ));
    }
    Ok(Some(Anisotropy {
        strength: strength.clamp(0.0, 1.0),
        rotation: Vec2::new(rotation.cos(), rotation.sin()),
        direction: Vec3::ZERO,
    }))
}

/// The iridescence textures' references of material `json` (factor, thickness).
pub(super) fn iridescence_infos(json: &gltf::json::Material) -> Res<[Option<Info>; 2]> {
    let read: Option<IridescenceJson> = extension(json, IRIDESCENCE)?;
    Ok(read.map_or([None, None], |i| {
        [i.iridescence_texture, i.iridescence_thickness_texture]
    }))
}

/// KHR_materials_iridescence of material `json` (`None` without it): the factor clamped to
/// [0, 1]; the film's index and thickness range finite, the index above 0 and the range not
/// negative.
pub(super) fn iridescence(json: &gltf::json::Material) -> Res<Option<Iridescence>> {
    let Some(read) = extension::<IridescenceJson>(json, IRIDESCENCE)? else {
        return Ok(None);
    };
    let (low, high) = (
        read.iridescence_thickness_minimum,
        read.iridescence_thickness_maximum,
    );
    let values = [read.iridescence_factor, read.iridescence_ior, low, high];
    if values.iter().any(|v| !v.is_finite())
        || read.iridescence_ior <= 0.0
        || low < 0.0
        || high < 0.0
    {
        return Err(format!(
            "{IRIDESCENCE}: the factor, ior and thicknesses must be finite, the ior above 0 and \
             the thicknesses at least 0 (factor {}, ior {}, thickness {low} to {high} nm)",
            read.iridescence_factor, read.iridescence_ior
        ));
    }
    Ok(Some(Iridescence {
        factor: read.iridescence_factor.clamp(0.0, 1.0),
        ior: read.iridescence_ior,
        thickness_range: (low, high),
        thickness: high,
    }))
}

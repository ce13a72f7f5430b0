//! KHR_materials_dispersion read from the extension object the gltf crate leaves untyped: its
//! `dispersion` (20/V_d), finite and at least 0 (the schema's minimum), 0 without it.

use super::Res;

/// The extension's name.
const NAME: &str = "KHR_materials_dispersion";

/// The extension as the file writes it.
#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct DispersionJson {
    dispersion: f32,
}

/// The dispersion of material `json` (0 without the extension).
pub(super) fn dispersion(json: &gltf::json::Material) -> Res<f32> {
    let Some(value) = json.extensions.as_ref().and_then(|e| e.others.get(NAME)) else {
        return Ok(0.0);
    };
    let read: DispersionJson =
        serde_json::from_value(value.clone()).map_err(|e| format!("{NAME}: {e}"))?;
    let d = read.dispersion;
    if !d.is_finite() || d < 0.0 {
        return Err(format!(
            "{NAME}: dispersion must be finite and at least 0 (it is {d})"
        ));
    }
    Ok(d)
}

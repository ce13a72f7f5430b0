//! The glTF JSON document: lenient parsing of valid files, the required extensions raio accepts, and reference validation.
//!
//! The `gltf` crate's types are stricter than the glTF schema in a few places; a document they
//! refuse is normalised first (integers written as floats, `extras` that are not objects, scenes
//! without `nodes`, animation channels that target no node) and deserialised again.

use gltf::json::{self, mesh::Semantic, validation::Checked, validation::Validate};
use serde_json::Value;

/// Required extensions raio implements.
const SUPPORTED: &[&str] = &[
    "KHR_lights_punctual",
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_draco_mesh_compression",
    "EXT_texture_webp",
    "KHR_texture_basisu",
    "KHR_texture_transform",
    "KHR_materials_variants",
];

/// Required extensions raio may ignore and still render a faithful enough picture.
const IGNORABLE: &[&str] = &["KHR_materials_emissive_strength"];

/// Validation errors listed in a message before "and N more".
const ERRORS_SHOWN: usize = 5;

/// Parses and validates the JSON of a glTF asset; with it, warnings about what was left out.
pub fn parse(bytes: &[u8]) -> Result<(json::Root, Vec<String>), String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err("the glTF JSON is empty".to_string());
    }
    let mut warnings = Vec::new();
    let root = match json::Root::from_slice(bytes) {
        Ok(root) => root,
        Err(strict) => {
            lenient(bytes, &mut warnings).ok_or_else(|| format!("invalid glTF JSON: {strict}"))?
        }
    };
    check_version(&root)?;
    check_extensions(&root)?;
    let unknown = validate(&root)?;
    if !unknown.is_empty() {
        let raw: Option<Value> = serde_json::from_slice(bytes).ok();
        for path in unknown {
            warnings.push(unknown_type_warning(&path, raw.as_ref()));
        }
    }
    Ok((root, warnings))
}

/// The document deserialised after normalising what the glTF schema allows and the `gltf`
/// crate's types do not; `None` when it is invalid all the same.
fn lenient(bytes: &[u8], warnings: &mut Vec<String>) -> Option<json::Root> {
    let mut value: Value = serde_json::from_slice(bytes).ok()?;
    normalise(&mut value);
    let object = value.as_object_mut()?;
    if let Some(Value::Array(scenes)) = object.get_mut("scenes") {
        for scene in scenes.iter_mut().filter_map(Value::as_object_mut) {
            scene
                .entry("nodes")
                .or_insert_with(|| Value::Array(Vec::new()));
        }
    }
    if let Some(Value::Array(animations)) = object.get_mut("animations") {
        for (a, animation) in animations.iter_mut().enumerate() {
            if let Some(Value::Array(channels)) = animation.get_mut("channels") {
                let before = channels.len();
                channels.retain(|c| c.get("target").is_none_or(|t| t.get("node").is_some()));
                if channels.len() < before {
                    warnings.push(format!(
                        "animation {a}: {} channel(s) target no node and are skipped",
                        before - channels.len()
                    ));
                }
            }
        }
    }
    serde_json::from_value(value).ok()
}

/// Integers written as floats (`1.0`) become integers, and `extras` that are not objects (which
/// raio does not read) are dropped, everywhere in the document. serde_json limits the nesting
/// to 128 levels, which bounds the recursion.
fn normalise(value: &mut Value) {
    // Integers up to 2^53 are exact in a float.
    const EXACT: f64 = 9_007_199_254_740_992.0;
    match value {
        Value::Number(n) if n.is_f64() => {
            if let Some(f) = n.as_f64()
                && f.fract() == 0.0
                && f.abs() <= EXACT
            {
                *value = if f >= 0.0 {
                    Value::from(f as u64)
                } else {
                    Value::from(f as i64)
                };
            }
        }
        Value::Array(items) => items.iter_mut().for_each(normalise),
        Value::Object(map) => {
            if map.get("extras").is_some_and(|e| !e.is_object()) {
                map.remove("extras");
            }
            map.values_mut().for_each(normalise);
        }
        _ => {}
    }
}

fn check_version(root: &json::Root) -> Result<(), String> {
    let major = |v: &str| v.split('.').next().map(str::trim).map(str::to_owned);
    let version = root
        .asset
        .min_version
        .as_deref()
        .unwrap_or(&root.asset.version);
    if major(version).as_deref() != Some("2") {
        return Err(format!(
            "glTF version {version} is not supported (only glTF 2.x)"
        ));
    }
    Ok(())
}

/// Rejects required extensions raio cannot honour.
fn check_extensions(root: &json::Root) -> Result<(), String> {
    if let Some(unknown) = root
        .extensions_required
        .iter()
        .find(|e| !SUPPORTED.contains(&e.as_str()) && !IGNORABLE.contains(&e.as_str()))
    {
        return Err(format!(
            "requires extension {unknown}, which raio does not support"
        ));
    }
    Ok(())
}

/// Validation errors the loader tolerates: a primitive without POSITION is skipped with a
/// warning, POSITION's min/max are never used, and the required extensions are checked by raio
/// itself (an accessor without a bufferView, zeros, is let through where the errors are listed).
fn tolerated(path: &str) -> bool {
    const POSITION: &str = "attributes[\"POSITION\"]";
    path.ends_with(POSITION)
        || path.starts_with("extensionsRequired")
        || path
            .strip_suffix(".min")
            .or_else(|| path.strip_suffix(".max"))
            .is_some_and(|p| p.ends_with(POSITION))
}

/// The places where the validator only warns about a type it does not know: an accessor's
/// `type` (e.g. `accessors[3].type`) or a KHR_lights_punctual light's. The object is skipped:
/// nothing reads such an accessor (one that is read is an error there), no light is made.
fn unknown_type(path: &str) -> Option<(&'static str, &'static str, &str)> {
    let of = |prefix: &str| {
        path.strip_prefix(prefix)?
            .strip_suffix("].type")
            .filter(|i| i.bytes().all(|b| b.is_ascii_digit()))
    };
    if let Some(i) = of("accessors[") {
        return Some(("accessor", "/accessors/", i));
    }
    of("extensions.khrLightsPunctual.lights[")
        .map(|i| ("light", "/extensions/KHR_lights_punctual/lights/", i))
}

/// The warning for the object of unknown type at `path` (see [`unknown_type`]), naming its type
/// as the file (`raw`) writes it.
fn unknown_type_warning(path: &str, raw: Option<&Value>) -> String {
    let Some((what, pointer, index)) = unknown_type(path) else {
        return format!("{path}: unknown type, skipped");
    };
    let written = raw
        .and_then(|v| v.pointer(&format!("{pointer}{index}/type")))
        .map_or_else(|| "?".to_string(), |t| t.to_string());
    format!("{what} {index} has the unknown type {written}: skipped")
}

/// Checks every index in the document (the `gltf` crate's validation), with a clear message;
/// returns the paths of the objects of unknown type it lets through (see [`unknown_type`]).
fn validate(root: &json::Root) -> Result<Vec<String>, String> {
    // gltf-json's primitive hook indexes `root.accessors` by the POSITION index without a bounds
    // check (a panic on a bad index), so that index is checked here first.
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions));
            if let Some(index) = position
                && index.value() >= root.accessors.len()
            {
                let mesh = match &mesh.name {
                    Some(name) => format!("mesh '{name}'"),
                    None => format!("mesh {m}"),
                };
                return Err(format!(
                    "{mesh} primitive {p}: POSITION uses accessor {}, but the file has only {} \
                     accessors",
                    index.value(),
                    root.accessors.len()
                ));
            }
        }
    }
    let mut errors = Vec::new();
    let mut unknown = Vec::new();
    root.validate(root, json::Path::new, &mut |path, error| {
        let path = path();
        if error == json::validation::Error::Invalid && unknown_type(path.as_str()).is_some() {
            unknown.push(path.as_str().to_string());
            return;
        }
        // An accessor without a bufferView is zeros (then its sparse values).
        let zeros = error == json::validation::Error::Missing
            && path.as_str().starts_with("accessors[")
            && path.as_str().ends_with("].bufferView");
        if !zeros && !tolerated(path.as_str()) {
            errors.push(format!("{path}: {}", describe(error)));
        }
    });
    if errors.is_empty() {
        return Ok(unknown);
    }
    let total = errors.len();
    let mut message = format!(
        "invalid glTF: {}",
        errors
            .iter()
            .take(ERRORS_SHOWN)
            .cloned()
            .collect::<Vec<_>>()
            .join("; ")
    );
    if total > ERRORS_SHOWN {
        message.push_str(&format!(" (and {} more)", total - ERRORS_SHOWN));
    }
    Err(message)
}

fn describe(error: json::validation::Error) -> &'static str {
    use json::validation::Error as E;
    match error {
        E::IndexOutOfBounds => "refers to something the file does not have (index out of range)",
        E::Invalid => "invalid value",
        E::Missing => "missing a required value",
        E::Oversize => "a size or offset too large for this machine",
        E::Unsupported => "unsupported extension",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tolerates_only_position_problems() {
        assert!(tolerated(
            "meshes[0].primitives[1].attributes[\"POSITION\"]"
        ));
        assert!(tolerated(
            "meshes[0].primitives[1].attributes[\"POSITION\"].min"
        ));
        assert!(!tolerated("meshes[0].primitives[1].indices"));
    }

    #[test]
    fn bad_position_index_is_an_error_not_a_panic() {
        let json = br#"{"asset":{"version":"2.0"},"meshes":[{"primitives":[{"attributes":{"POSITION":7}}]}]}"#;
        assert!(
            parse(json)
                .unwrap_err()
                .contains("mesh 0 primitive 0: POSITION uses accessor 7")
        );
    }
}

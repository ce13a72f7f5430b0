//! The glTF JSON document: parsing, the required extensions raio accepts, and reference validation.

use gltf::json::{self, mesh::Semantic, validation::Checked, validation::Validate};

/// Required extensions raio implements.
const SUPPORTED: &[&str] = &["KHR_lights_punctual"];

/// Required extensions raio may ignore and still render a faithful enough picture.
const IGNORABLE: &[&str] = &["KHR_materials_emissive_strength", "KHR_texture_transform"];

/// Validation errors listed in a message before "and N more".
const ERRORS_SHOWN: usize = 5;

/// Parses and validates the JSON of a glTF asset.
pub fn parse(bytes: &[u8]) -> Result<json::Root, String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err("the glTF JSON is empty".to_string());
    }
    let mut root = json::Root::from_slice(bytes).map_err(|e| format!("invalid glTF JSON: {e}"))?;
    check_version(&root)?;
    check_extensions(&mut root)?;
    validate(&root)?;
    Ok(root)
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

/// Rejects required extensions raio cannot honour, and drops the ignorable ones from the list so
/// that the `gltf` crate (built without them) validates the rest.
fn check_extensions(root: &mut json::Root) -> Result<(), String> {
    if let Some(unknown) = root
        .extensions_required
        .iter()
        .find(|e| !SUPPORTED.contains(&e.as_str()) && !IGNORABLE.contains(&e.as_str()))
    {
        return Err(format!(
            "requires extension {unknown}, which raio does not support"
        ));
    }
    root.extensions_required
        .retain(|e| !IGNORABLE.contains(&e.as_str()));
    Ok(())
}

/// Index errors the loader tolerates: a primitive without POSITION is skipped with a warning, and
/// POSITION's min/max are never used.
fn tolerated(path: &str) -> bool {
    const POSITION: &str = "attributes[\"POSITION\"]";
    path.ends_with(POSITION)
        || path
            .strip_suffix(".min")
            .or_else(|| path.strip_suffix(".max"))
            .is_some_and(|p| p.ends_with(POSITION))
}

/// Checks every index in the document (the `gltf` crate's validation), with a clear message.
fn validate(root: &json::Root) -> Result<(), String> {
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
    root.validate(root, json::Path::new, &mut |path, error| {
        let path = path();
        if !tolerated(path.as_str()) {
            errors.push(format!("{path}: {}", describe(error)));
        }
    });
    if errors.is_empty() {
        return Ok(());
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

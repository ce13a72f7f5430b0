//! KHR_materials_variants: the file's named material variants (a product's colours, say) and
//! each primitive's mappings from variants to materials, read from the extension objects the
//! gltf crate leaves untyped. With a variant chosen, a primitive takes the material its mapping
//! names for that variant, else its own `material`; without one every primitive keeps its own
//! `material`, which the extension calls the default a viewer shows first.

use gltf::json;

use super::Res;

/// The extension's name.
const EXTENSION: &str = "KHR_materials_variants";

/// The root's list of variants.
#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct RootVariants {
    variants: Vec<Variant>,
}

/// One variant: only its name is read.
#[derive(serde::Deserialize)]
struct Variant {
    #[serde(default)]
    name: Option<String>,
}

/// A primitive's mappings.
#[derive(serde::Deserialize, Default)]
#[serde(default)]
struct PrimitiveVariants {
    mappings: Vec<Mapping>,
}

/// A material and the variants that give a primitive it.
#[derive(serde::Deserialize)]
struct Mapping {
    material: usize,
    variants: Vec<usize>,
}

/// The names of the file's variants, in order (`None` for one without a name).
pub(super) fn names(root: &json::Root) -> Res<Vec<Option<String>>> {
    let Some(value) = root
        .extensions
        .as_ref()
        .and_then(|e| e.others.get(EXTENSION))
    else {
        return Ok(Vec::new());
    };
    let parsed: RootVariants =
        serde_json::from_value(value.clone()).map_err(|e| format!("{EXTENSION}: {e}"))?;
    Ok(parsed.variants.into_iter().map(|v| v.name).collect())
}

/// The material of `primitive` (`label` names it in messages) under variant `variant` (`None`:
/// none chosen): the one its mapping names, else its own; an error where the mapping names a
/// material the file lacks.
pub(super) fn material_of(
    root: &json::Root,
    primitive: &json::mesh::Primitive,
    label: &str,
    variant: Option<usize>,
) -> Res<Option<usize>> {
    let own = primitive.material.map(|m| m.value());
    let Some(variant) = variant else {
        return Ok(own);
    };
    let Some(value) = primitive
        .extensions
        .as_ref()
        .and_then(|e| e.others.get(EXTENSION))
    else {
        return Ok(own);
    };
    let parsed: PrimitiveVariants =
        serde_json::from_value(value.clone()).map_err(|e| format!("{label}: {EXTENSION}: {e}"))?;
    let Some(mapping) = parsed
        .mappings
        .iter()
        .find(|m| m.variants.contains(&variant))
    else {
        return Ok(own);
    };
    if mapping.material >= root.materials.len() {
        return Err(format!(
            "{label}: {EXTENSION} maps variant {variant} to material {}, which does not exist \
             (the file has {})",
            mapping.material,
            root.materials.len()
        ));
    }
    Ok(Some(mapping.material))
}

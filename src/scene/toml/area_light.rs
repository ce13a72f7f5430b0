//! The area-light fields of `[[light]]`: a rect's `axis1`/`axis2`, a disk's or sphere's `radius`,
//! `intensity` (POV-Ray's spread point light) or `radiance` or `power` (a Lambertian emitter),
//! and `samples` or a regular `grid`.

use glam::Vec3;

use super::schema::{LightTable, LightType, vec3};
use super::{positive, reject};
use crate::light::area::{
    AreaLight, AreaSampling, AreaShape, DEFAULT_AREA_SAMPLES, Emission, MAX_AREA_SAMPLES,
};

/// Fails on an area-light field given to a point, spot or directional light.
pub(super) fn reject_area_fields(what: &str, t: &LightTable) -> Result<(), String> {
    let why = "it only applies to the area lights (type = \"rect\", \"disk\" or \"sphere\")";
    for (field, given) in [
        ("axis1", t.axis1.is_some()),
        ("axis2", t.axis2.is_some()),
        ("radius", t.radius.is_some()),
        ("radiance", t.radiance.is_some()),
        ("power", t.power.is_some()),
        ("samples", t.samples.is_some()),
        ("grid", t.grid.is_some()),
    ] {
        reject(what, field, given, why)?;
    }
    Ok(())
}

/// The area light of a `[[light]]` of `kind` (rect, disk or sphere) facing `direction` (a disk's),
/// with the factor its colour is multiplied by: the intensity, or the radiance.
pub(super) fn area_light(
    what: &str,
    kind: LightType,
    direction: Vec3,
    t: &LightTable,
) -> Result<(AreaLight, f32), String> {
    let shape = match kind {
        LightType::Rect => {
            let why = "a rect light has edges axis1 and axis2, not a radius";
            reject(what, "radius", t.radius.is_some(), why)?;
            let (Some(a1), Some(a2)) = (t.axis1, t.axis2) else {
                return Err(format!(
                    "{what}: a rect light needs `axis1` and `axis2`, its two edges as vectors"
                ));
            };
            let (axis1, axis2) = (vec3(a1), vec3(a2));
            let spanned = axis1.cross(axis2).length();
            if spanned.is_nan() || spanned <= 1e-6 * axis1.length() * axis2.length() {
                return Err(format!(
                    "{what}: `axis1` and `axis2` must span a rectangle (not zero, not parallel)"
                ));
            }
            AreaShape::Rect { axis1, axis2 }
        }
        _ => {
            let why = "only a rect light has edges";
            reject(what, "axis1", t.axis1.is_some(), why)?;
            reject(what, "axis2", t.axis2.is_some(), why)?;
            let Some(radius) = t.radius else {
                return Err(format!("{what}: a {} light needs a `radius`", name(kind)));
            };
            let radius = positive(what, "radius", radius.0)?;
            if kind == LightType::Disk {
                AreaShape::Disk {
                    normal: direction,
                    radius,
                }
            } else {
                AreaShape::Sphere { radius }
            }
        }
    };
    let sampling = match (t.samples, t.grid) {
        (Some(_), Some(_)) => {
            return Err(format!(
                "{what}: give `samples` (stratified) or `grid` (regular), not both"
            ));
        }
        (_, Some([n1, n2])) => {
            if kind != LightType::Rect {
                return Err(format!(
                    "{what}: `grid` applies to rect lights only (POV-Ray's area_light)"
                ));
            }
            if n1 == 0 || n2 == 0 || u64::from(n1) * u64::from(n2) > u64::from(MAX_AREA_SAMPLES) {
                return Err(format!(
                    "{what}: `grid` needs 1 ≤ n1·n2 ≤ {MAX_AREA_SAMPLES}, found {n1} × {n2}"
                ));
            }
            AreaSampling::Grid { n1, n2 }
        }
        (count, None) => {
            let count = count.unwrap_or(DEFAULT_AREA_SAMPLES);
            if count == 0 || count > MAX_AREA_SAMPLES {
                return Err(format!(
                    "{what}: `samples` must be 1 to {MAX_AREA_SAMPLES}, found {count}"
                ));
            }
            AreaSampling::Stratified { count }
        }
    };
    let given = [
        ("intensity", t.intensity),
        ("radiance", t.radiance),
        ("power", t.power),
    ];
    let stated: Vec<_> = given.iter().filter(|(_, v)| v.is_some()).collect();
    if stated.len() > 1 {
        return Err(format!(
            "{what}: give one of `intensity`, `radiance` and `power`, not {}",
            stated
                .iter()
                .map(|(f, _)| format!("`{f}`"))
                .collect::<Vec<_>>()
                .join(" and ")
        ));
    }
    let (field, value) = stated
        .first()
        .map_or(("intensity", 1.0), |(f, v)| (*f, v.map_or(1.0, |v| v.0)));
    if value < 0.0 {
        return Err(format!("{what}: `{field}` must be ≥ 0, found {value}"));
    }
    let emission = if field == "intensity" {
        Emission::Spread
    } else {
        Emission::Radiance
    };
    let light = AreaLight {
        shape,
        emission,
        sampling,
    };
    let factor = if field == "power" {
        light.radiance_of_power(Vec3::splat(value)).x
    } else {
        value
    };
    Ok((light, factor))
}

fn name(kind: LightType) -> &'static str {
    match kind {
        LightType::Disk => "disk",
        LightType::Sphere => "sphere",
        _ => "rect",
    }
}

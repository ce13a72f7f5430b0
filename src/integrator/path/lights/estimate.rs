//! What each emitter is worth to the light choice, and where it is: the box around an area
//! light, the emission bounds the light tree keeps, and an emissive triangle's mean emission
//! (its texture filtered over the triangle).

use glam::Vec3;

use crate::geometry::bounds::Bounds;
use crate::light::area::{AreaShape, Emission};
use crate::light::cone::EmissionBounds;
use crate::light::{Light, LightKind};
use crate::material::textures;
use crate::scene::Scene;

use super::{Emitter, TriangleSource};

/// About the mean emission over `triangle`: its material's, times the emissive texture filtered
/// over the triangle's footprint in the texture (a coarse mip level about its centroid). Where
/// that is black the triangle is never drawn by light sampling, and BSDF sampling alone finds
/// what it emits (its multiple importance weight is then 1): no light is lost.
pub(super) fn mean_emission(scene: &Scene, source: TriangleSource, triangle: usize) -> Vec3 {
    let mesh = source.mesh(scene).0;
    let material = &scene.materials[mesh.material];
    let Some(m) = material.gltf() else {
        return material.emission;
    };
    let uv = mesh.emissive_texcoords.as_ref().map(|t| {
        let [a, b, c] = mesh.triangles[triangle].map(|i| t[i as usize]);
        ((a + b + c) / 3.0, (b - a, c - a))
    });
    match uv {
        Some((centroid, edges)) => {
            textures::emission(&scene.textures, m, Some(centroid), Some(edges))
        }
        None => m.emission,
    }
}

/// The box around an area light (`None`: not one).
pub(super) fn area_box(light: &Light) -> Option<Bounds> {
    let LightKind::Area(area) = light.kind else {
        return None;
    };
    let half = match area.shape {
        AreaShape::Rect { axis1, axis2 } => 0.5 * (axis1.abs() + axis2.abs()),
        AreaShape::Disk { radius, .. } | AreaShape::Sphere { radius } => Vec3::splat(radius),
    };
    Some(Bounds {
        min: light.position - half,
        max: light.position + half,
    })
}

/// Where `emitter` is and how it shines, for the light tree (`None`: at infinity).
pub(super) fn emission_bounds(scene: &Scene, emitter: &Emitter) -> Option<EmissionBounds> {
    match *emitter {
        Emitter::Punctual(i) => {
            let light = &scene.lights[i];
            let at = Bounds {
                min: light.position,
                max: light.position,
            };
            match light.kind {
                LightKind::Directional => None,
                LightKind::Spot { cos_outer, .. } => Some(EmissionBounds::spot(
                    light.position,
                    light.direction,
                    cos_outer,
                    0.0,
                )),
                _ => Some(EmissionBounds::everywhere(at, 0.0)),
            }
        }
        Emitter::Area(i) => {
            let light = &scene.lights[i];
            let LightKind::Area(area) = light.kind else {
                return None;
            };
            let bounds = area_box(light)?;
            let normal = match area.shape {
                AreaShape::Rect { axis1, axis2 } => axis1.cross(axis2).try_normalize(),
                AreaShape::Disk { normal, .. } => Some(normal),
                AreaShape::Sphere { .. } => None,
            };
            Some(match (area.emission, normal) {
                (Emission::Radiance, Some(n)) => EmissionBounds::surface(bounds, n, false, 0.0),
                _ => EmissionBounds::everywhere(bounds, 0.0),
            })
        }
        Emitter::Triangle {
            source, triangle, ..
        } => {
            let mut bounds = Bounds::EMPTY;
            for p in source.corners(scene, triangle) {
                bounds.grow(p);
            }
            let n = source.front(scene, triangle);
            let both = scene.materials[source.mesh(scene).0.material].emits_both_ways();
            Some(EmissionBounds::surface(bounds, n, both, 0.0))
        }
        Emitter::Environment => None,
    }
}

//! KHR_lights_punctual lights (point, spot, directional) placed by their node, and the default light and ambient term.

use glam::{Mat4, Vec3};
use gltf::json::{self, extensions::scene::khr_lights_punctual::Type, validation::Checked};

use super::graph::node_label;
use crate::camera::view::{GLTF_FRAMING_DIRECTION, framing_camera_along};
use crate::job::limits::DEFAULT_ASPECT;
use crate::light::{Light, LightKind};
use crate::scene::Scene;

/// The direction the default light travels in, in camera space: right, down and away from the
/// viewer, as from a lamp over their left shoulder.
const DEFAULT_DIRECTION: Vec3 = Vec3::new(0.35, -0.5, -1.0);

/// Radiance of the uniform, unoccluded ambient light added with the default light (glTF
/// materials take it through their BRDF's albedo): faces the key light misses show at a quarter
/// of their base colour.
pub const DEFAULT_AMBIENT: f32 = 0.25;

/// Illuminance of the default directional light, in lux (glTF's unit for directional lights):
/// a white Lambert surface facing it has radiance 3/π ≈ 1.
const DEFAULT_LUX: f32 = 3.0;

/// The light `light` of the file's KHR_lights_punctual list, placed at node `node`; `None` for
/// a light of a type the extension does not define (the validator only warns about one).
///
/// `range` is ignored: the renderer's falloff is the plain inverse square law.
pub fn light(
    root: &json::Root,
    node: usize,
    light: usize,
    world: Mat4,
) -> Result<Option<Light>, String> {
    let json = root
        .extensions
        .as_ref()
        .and_then(|e| e.khr_lights_punctual.as_ref())
        .and_then(|l| l.lights.get(light))
        .ok_or_else(|| {
            format!(
                "{} uses light {light}, which does not exist",
                node_label(root, node)
            )
        })?;
    let name = super::graph::object_name(root, node, json.name.as_ref(), "light", light);
    let kind = match (json.type_, &json.spot) {
        (Checked::Valid(Type::Point), _) => LightKind::Point,
        (Checked::Valid(Type::Directional), _) => LightKind::Directional,
        (Checked::Valid(Type::Spot), spot) => {
            let (inner, outer) = spot
                .as_ref()
                .map_or((0.0, std::f32::consts::FRAC_PI_4), |s| {
                    (s.inner_cone_angle, s.outer_cone_angle)
                });
            if !(inner.is_finite() && outer.is_finite()) {
                return Err(format!("light '{name}': its cone angles are not finite"));
            }
            LightKind::Spot {
                cos_inner: inner.cos(),
                cos_outer: outer.cos(),
            }
        }
        (Checked::Invalid, _) => return Ok(None),
    };
    Ok(Some(Light {
        name,
        kind,
        position: world.w_axis.truncate(),
        direction: world
            .transform_vector3(Vec3::NEG_Z)
            .normalize_or(Vec3::NEG_Z),
        intensity: Light::from_photometric(Vec3::from_array(json.color) * json.intensity),
        casts_shadows: true,
    }))
}

/// The light added to a file that has none: a white directional light over the left shoulder of
/// the viewer whose camera-to-world transform is `world_from_camera`, so that what the camera
/// sees is lit and the shadows fall away from it.
pub fn default_light(world_from_camera: &Mat4) -> Light {
    let direction = world_from_camera
        .transform_vector3(DEFAULT_DIRECTION)
        .try_normalize()
        .unwrap_or(Vec3::NEG_Y);
    Light {
        name: "default".to_string(),
        kind: LightKind::Directional,
        position: Vec3::ZERO,
        direction,
        intensity: Light::from_photometric(Vec3::splat(DEFAULT_LUX)),
        casts_shadows: true,
    }
}

/// Lights `scene` the way a glTF file without lights is lit: the default light, placed for its
/// first camera (or the camera that frames it), and the default ambient term. Path mode takes
/// them away again (`settings.default_light` says they were added).
pub fn add_default_light(scene: &mut Scene) {
    let view = match scene.cameras.first() {
        Some(camera) => camera.world_from_camera,
        None => {
            framing_camera_along(&scene.bounds(), DEFAULT_ASPECT, GLTF_FRAMING_DIRECTION)
                .world_from_camera
        }
    };
    scene.lights.push(default_light(&view));
    scene.settings.default_light = true;
    scene.settings.ambient = Vec3::splat(DEFAULT_AMBIENT);
}

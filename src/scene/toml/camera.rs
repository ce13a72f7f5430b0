//! `[camera]` / `[[camera]]`: an eye looking at a target through a perspective projection (by
//! field of view, or by the lecture's picture-plane distance and window) or an orthographic one.

use glam::Vec3;

use super::schema::{CameraTable, ProjectionName, vec3};
use super::{positive, reject};
use crate::camera::look_at;
use crate::projection::Projection;
use crate::scene::CameraSpec;

/// Default eye position.
pub const DEFAULT_EYE: Vec3 = Vec3::new(0.0, 0.0, 5.0);
/// Default vertical field of view, degrees.
pub const DEFAULT_FOV: f32 = 45.0;
/// Default orthographic view-volume height.
pub const DEFAULT_HEIGHT: f32 = 2.0;
/// Default near-plane distance.
pub const DEFAULT_NEAR: f32 = 0.01;

/// The camera a table describes; `what` labels it in messages, `name` is used when the table
/// has none.
pub fn camera(t: CameraTable, what: &str, name: String) -> Result<CameraSpec, String> {
    let eye = t.eye.map_or(DEFAULT_EYE, vec3);
    let target = t.target.map_or(Vec3::ZERO, vec3);
    let up = t.up.map_or(Vec3::Y, vec3);
    let forward = target - eye;
    if forward.length() < 1e-6 {
        return Err(format!("{what}: `eye` and `target` are the same point"));
    }
    if forward.normalize().cross(up).length() < 1e-6 {
        return Err(format!(
            "{what}: `up` is zero or parallel to the view direction (target − eye)"
        ));
    }
    let projection = match t.projection.unwrap_or(ProjectionName::Perspective) {
        ProjectionName::Perspective => {
            let why = "it only applies to projection = \"orthographic\"";
            reject(what, "height", t.height.is_some(), why)?;
            match (t.fov, t.plane_distance, t.window_height) {
                (fov, None, None) => {
                    let fov = fov.map_or(DEFAULT_FOV, |f| f.0);
                    if !(fov > 0.0 && fov < 180.0) {
                        return Err(format!(
                            "{what}: `fov` must be between 0 and 180 degrees, found {fov}"
                        ));
                    }
                    Projection::Perspective {
                        yfov: fov.to_radians(),
                    }
                }
                (Some(_), _, _) => {
                    return Err(format!(
                        "{what}: give either `fov` or `plane_distance` with `window_height`, not both"
                    ));
                }
                (None, Some(d), Some(h)) => Projection::PerspectivePlane {
                    distance: positive(what, "plane_distance", d.0)?,
                    window_height: positive(what, "window_height", h.0)?,
                },
                (None, _, _) => {
                    return Err(format!(
                        "{what}: `plane_distance` and `window_height` must be given together"
                    ));
                }
            }
        }
        ProjectionName::Orthographic => {
            let why = "it only applies to projection = \"perspective\"";
            reject(what, "fov", t.fov.is_some(), why)?;
            reject(what, "plane_distance", t.plane_distance.is_some(), why)?;
            reject(what, "window_height", t.window_height.is_some(), why)?;
            Projection::Orthographic {
                height: positive(what, "height", t.height.map_or(DEFAULT_HEIGHT, |h| h.0))?,
            }
        }
    };
    let znear = positive(what, "near", t.near.map_or(DEFAULT_NEAR, |n| n.0))?;
    let zfar = match t.far {
        Some(far) if far.0 <= znear => {
            return Err(format!(
                "{what}: `far` ({}) must be beyond `near` ({znear})",
                far.0
            ));
        }
        far => far.map(|f| f.0),
    };
    Ok(CameraSpec {
        name: t.name.unwrap_or(name),
        world_from_camera: look_at(eye, target, up),
        projection,
        aspect: None,
        znear,
        zfar,
    })
}

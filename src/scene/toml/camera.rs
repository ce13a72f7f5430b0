//! `[camera]` / `[[camera]]`: an eye looking at a target through one of the lecture's
//! projections — perspective (by field of view, or by the picture-plane distance d and window;
//! optionally a 1-, 2- or 3-point preset), orthographic (optionally the top, front or side view),
//! isometric, dimetric, trimetric, or oblique (cavalier, cabinet, or general l and α).

use glam::Vec3;

use super::schema::{CameraTable, Num, ProjectionName, ViewName, vec3};
use super::{positive, reject};
use crate::camera::projection::{CABINET_LENGTH, CAVALIER_LENGTH, OBLIQUE_PRESET_ANGLE};
use crate::camera::view::{
    Axonometric, DEFAULT_DIMETRIC_ELEVATION_DEG, DEFAULT_FOV_DEG, DEFAULT_TRIMETRIC_AZIMUTH_DEG,
    DEFAULT_TRIMETRIC_ELEVATION_DEG, PerspectiveSize, PrincipalView, ProjectionKind,
};
use crate::camera::{CameraSpec, ThinLens, look_at};

/// Default eye position.
pub const DEFAULT_EYE: Vec3 = Vec3::new(0.0, 0.0, 5.0);
/// Default orthographic view-volume height.
pub const DEFAULT_HEIGHT: f32 = 2.0;
/// Default near-plane distance.
pub const DEFAULT_NEAR: f32 = 0.01;
/// Default distance from the target of a view whose direction is preset.
pub const DEFAULT_DISTANCE: f32 = 10.0;
/// Default receding length l of the general oblique projection.
pub const DEFAULT_OBLIQUE_LENGTH: f32 = 1.0;
/// Default receding angle α of the general oblique projection, degrees.
pub const DEFAULT_OBLIQUE_ANGLE: f32 = 45.0;

/// Rejects the fields that do not apply to the projection named.
fn reject_inapplicable(t: &CameraTable, what: &str, name: ProjectionName) -> Result<(), String> {
    use ProjectionName as P;
    let conical = name == P::Perspective;
    let oblique = name == P::Oblique;
    let angled = matches!(name, P::Dimetric | P::Trimetric);
    // Each field that was given, whether it applies here, and where it would.
    let fields = [
        ("fov", t.fov.is_some(), conical),
        ("plane_distance", t.plane_distance.is_some(), conical),
        ("window_height", t.window_height.is_some(), conical),
        ("vanishing_points", t.vanishing_points.is_some(), conical),
        ("aperture", t.aperture.is_some(), conical),
        ("focus_distance", t.focus_distance.is_some(), conical),
        ("focal_point", t.focal_point.is_some(), conical),
        ("height", t.height.is_some(), !conical),
        ("view", t.view.is_some(), name == P::Orthographic),
        ("elevation", t.elevation.is_some(), angled),
        ("azimuth", t.azimuth.is_some(), name == P::Trimetric),
        ("oblique_length", t.oblique_length.is_some(), oblique),
        ("oblique_angle", t.oblique_angle.is_some(), oblique),
    ];
    for (field, given, applies) in fields {
        let why = match field {
            "height" => {
                "it only applies to the parallel projections (orthographic, isometric, dimetric, trimetric, oblique, cavalier, cabinet)"
            }
            "view" => "it only applies to projection = \"orthographic\"",
            "elevation" => "it only applies to projection = \"dimetric\" or \"trimetric\"",
            "azimuth" => "it only applies to projection = \"trimetric\"",
            "oblique_length" | "oblique_angle" => {
                "it only applies to projection = \"oblique\" (cavalier and cabinet fix l and α)"
            }
            _ => "it only applies to projection = \"perspective\"",
        };
        reject(what, field, given && !applies, why)?;
    }
    Ok(())
}

/// The projection kind a table names, with its parameters checked.
fn kind(t: &CameraTable, what: &str, name: ProjectionName) -> Result<ProjectionKind, String> {
    let deg = |v: Option<Num>, default: f32| v.map_or(default, |n| n.0).to_radians();
    Ok(match name {
        ProjectionName::Perspective => {
            let size = match (t.fov, t.plane_distance, t.window_height) {
                (fov, None, None) => {
                    let fov = fov.map_or(DEFAULT_FOV_DEG, |f| f.0);
                    if !(fov > 0.0 && fov < 180.0) {
                        return Err(format!(
                            "{what}: `fov` must be between 0 and 180 degrees, found {fov}"
                        ));
                    }
                    PerspectiveSize::Fov(Some(fov.to_radians()))
                }
                (Some(_), _, _) => {
                    return Err(format!(
                        "{what}: give either `fov` or `plane_distance` with `window_height`, not both"
                    ));
                }
                (None, Some(d), Some(h)) => PerspectiveSize::Plane {
                    distance: positive(what, "plane_distance", d.0)?,
                    window_height: Some(positive(what, "window_height", h.0)?),
                },
                (None, _, _) => {
                    return Err(format!(
                        "{what}: `plane_distance` and `window_height` must be given together"
                    ));
                }
            };
            match t.vanishing_points {
                None => ProjectionKind::Perspective(size),
                Some(count @ 1..=3) => ProjectionKind::VanishingPoints { count, size },
                Some(n) => {
                    return Err(format!(
                        "{what}: `vanishing_points` must be 1, 2 or 3, found {n}"
                    ));
                }
            }
        }
        ProjectionName::Orthographic => match t.view {
            None => ProjectionKind::Orthographic,
            Some(view) => ProjectionKind::Principal(match view {
                ViewName::Top => PrincipalView::Top,
                ViewName::Front => PrincipalView::Front,
                ViewName::Side => PrincipalView::Side,
            }),
        },
        ProjectionName::Isometric => ProjectionKind::Axonometric(Axonometric::Isometric),
        ProjectionName::Dimetric => ProjectionKind::Axonometric(
            Axonometric::dimetric(deg(t.elevation, DEFAULT_DIMETRIC_ELEVATION_DEG))
                .map_err(|e| format!("{what}: {e}"))?,
        ),
        ProjectionName::Trimetric => ProjectionKind::Axonometric(
            Axonometric::trimetric(
                deg(t.azimuth, DEFAULT_TRIMETRIC_AZIMUTH_DEG),
                deg(t.elevation, DEFAULT_TRIMETRIC_ELEVATION_DEG),
            )
            .map_err(|e| format!("{what}: {e}"))?,
        ),
        ProjectionName::Oblique => ProjectionKind::Oblique {
            length: positive(
                what,
                "oblique_length",
                t.oblique_length.map_or(DEFAULT_OBLIQUE_LENGTH, |l| l.0),
            )?,
            angle: deg(t.oblique_angle, DEFAULT_OBLIQUE_ANGLE),
        },
        ProjectionName::Cavalier => ProjectionKind::Oblique {
            length: CAVALIER_LENGTH,
            angle: OBLIQUE_PRESET_ANGLE,
        },
        ProjectionName::Cabinet => ProjectionKind::Oblique {
            length: CABINET_LENGTH,
            angle: OBLIQUE_PRESET_ANGLE,
        },
    })
}

/// The camera a table describes; `what` labels it in messages, `name` is used when the table
/// has none.
pub fn camera(t: CameraTable, what: &str, name: String) -> Result<CameraSpec, String> {
    let projection_name = t.projection.unwrap_or(ProjectionName::Perspective);
    reject_inapplicable(&t, what, projection_name)?;
    let kind = kind(&t, what, projection_name)?;
    let target = t.target.map_or(Vec3::ZERO, vec3);
    let (eye, up) = match kind.preset_direction() {
        Some((toward_eye, up)) => {
            let why = "this view fixes the direction: place it with `target` and `distance`";
            reject(what, "eye", t.eye.is_some(), why)?;
            reject(what, "up", t.up.is_some(), why)?;
            let distance = positive(
                what,
                "distance",
                t.distance.map_or(DEFAULT_DISTANCE, |d| d.0),
            )?;
            (target + toward_eye * distance, up)
        }
        None => {
            let why = "it only applies to views with a preset direction (view, vanishing_points, isometric, dimetric, trimetric)";
            reject(what, "distance", t.distance.is_some(), why)?;
            (t.eye.map_or(DEFAULT_EYE, vec3), t.up.map_or(Vec3::Y, vec3))
        }
    };
    let forward = target - eye;
    if forward.length() < 1e-6 {
        return Err(format!("{what}: `eye` and `target` are the same point"));
    }
    if forward.normalize().cross(up).length() < 1e-6 {
        return Err(format!(
            "{what}: `up` is zero or parallel to the view direction (target − eye)"
        ));
    }
    let height = positive(what, "height", t.height.map_or(DEFAULT_HEIGHT, |h| h.0))?;
    let projection = kind.projection(height, forward.length());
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
    let lens = lens(&t, what, eye, forward)?;
    Ok(CameraSpec {
        name: t.name.unwrap_or(name),
        world_from_camera: look_at(eye, target, up),
        projection,
        aspect: None,
        znear,
        zfar,
        lens,
    })
}

/// The thin lens of a perspective camera at `eye` looking along `forward`: `aperture` (the lens
/// diameter) focused at `focus_distance`, or at the depth of `focal_point` (POV-Ray's), else at
/// the target.
fn lens(t: &CameraTable, what: &str, eye: Vec3, forward: Vec3) -> Result<Option<ThinLens>, String> {
    let Some(aperture) = t.aperture else {
        let why = "it only applies to a camera with an `aperture` (depth of field)";
        reject(what, "focus_distance", t.focus_distance.is_some(), why)?;
        reject(what, "focal_point", t.focal_point.is_some(), why)?;
        return Ok(None);
    };
    let aperture = positive(what, "aperture", aperture.0)?;
    let axis = forward.normalize();
    let focus_distance = match (t.focus_distance, t.focal_point) {
        (Some(_), Some(_)) => {
            return Err(format!(
                "{what}: give `focus_distance` or `focal_point`, not both"
            ));
        }
        (Some(d), None) => positive(what, "focus_distance", d.0)?,
        (None, Some(p)) => {
            let depth = (vec3(p) - eye).dot(axis);
            if depth.is_nan() || depth <= 0.0 {
                return Err(format!(
                    "{what}: `focal_point` must lie in front of the eye"
                ));
            }
            depth
        }
        (None, None) => forward.length(),
    };
    Ok(Some(ThinLens {
        aperture,
        focus_distance,
    }))
}

//! The lecture's projection kinds as a user names them — perspective (by field of view or plane
//! distance d; 1-, 2- and 3-point presets), orthographic (top, front and side views),
//! axonometric (isometric, dimetric, trimetric) and oblique (cavalier, cabinet, general) — each
//! turned into a picture-plane orientation and a [`Projection`] matrix. The TOML `[camera]`
//! table, `--projection` and `raio project` all go through here.

use glam::Vec3;

use crate::camera::projection::{
    CABINET_LENGTH, CAVALIER_LENGTH, OBLIQUE_PRESET_ANGLE, Projection, isometric_elevation,
    plane_normal,
};
use crate::camera::{CameraSpec, look_at};
use crate::geometry::bounds::Bounds;

/// Default vertical field of view of conical views that do not fix one, degrees.
pub const DEFAULT_FOV_DEG: f32 = 40.0;
/// Elevation of a dimetric view when none is given, degrees.
pub const DEFAULT_DIMETRIC_ELEVATION_DEG: f32 = 20.0;
/// The direction, from the target towards the eye, of framed views whose kind and scene fix none:
/// from the front, a little to the right and above.
pub const FRAMING_DIRECTION: Vec3 = Vec3::new(0.35, 0.45, 1.0);
/// The direction, from the target towards the eye, of a glTF file's framed view: from the front
/// (+Z, glTF's forward-facing side) and slightly above (about 17°), as glTF viewers look.
pub const GLTF_FRAMING_DIRECTION: Vec3 = Vec3::new(0.0, 0.3, 1.0);
/// How much room a framed view leaves around the scene's bounding sphere.
const FRAMING_MARGIN: f32 = 1.05;
/// Azimuth of a trimetric view when none is given, degrees.
pub const DEFAULT_TRIMETRIC_AZIMUTH_DEG: f32 = 30.0;
/// Elevation of a trimetric view when none is given, degrees.
pub const DEFAULT_TRIMETRIC_ELEVATION_DEG: f32 = 20.0;

/// How a conical projection is sized.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PerspectiveSize {
    /// By vertical field of view, radians; `None` takes the default.
    Fov(Option<f32>),
    /// The lecture's way: the picture plane at `distance` from the eye, with a window
    /// `window_height` tall on it; without a window, the default field of view sizes it.
    Plane {
        distance: f32,
        window_height: Option<f32>,
    },
}

/// The three principal views of an orthographic drawing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrincipalView {
    /// Looking down −Y from above; the scene's +Z (its front) at the bottom of the picture.
    Top,
    /// Looking down −Z from the front.
    Front,
    /// Looking down −X from the right-hand side.
    Side,
}

/// The axonometric views: parallel projections onto a plane that cuts all three principal axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Axonometric {
    /// The plane's normal makes equal angles with the three axes.
    Isometric,
    /// Equal angles with X and Z (azimuth 45°) at the given elevation, radians.
    Dimetric { elevation: f32 },
    /// Three different angles: the plane turned by `azimuth` and tilted by `elevation`, radians.
    Trimetric { azimuth: f32, elevation: f32 },
}

/// A projection kind of the lecture, with its parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ProjectionKind {
    /// Conical projection in a direction of view the camera chooses.
    Perspective(PerspectiveSize),
    /// Conical projection whose picture plane cuts `count` (1, 2 or 3) principal axes, so
    /// parallel edges along those axes meet in that many vanishing points.
    VanishingPoints { count: u8, size: PerspectiveSize },
    /// Parallel projection along the direction of view the camera chooses.
    Orthographic,
    /// Orthographic top, front or side view.
    Principal(PrincipalView),
    /// Isometric, dimetric or trimetric parallel projection.
    Axonometric(Axonometric),
    /// Oblique parallel projection with receding length l and angle α (radians).
    Oblique { length: f32, angle: f32 },
}

impl Axonometric {
    /// The dimetric view at `elevation` (radians), checked: strictly between 0 and 90° and not the
    /// isometric elevation.
    pub fn dimetric(elevation: f32) -> Result<Axonometric, String> {
        let deg = elevation.to_degrees();
        if !(deg > 0.0 && deg < 90.0) {
            return Err(format!(
                "dimetric elevation must be between 0 and 90 degrees, found {deg}"
            ));
        }
        if (elevation - isometric_elevation()).abs() < 1e-4 {
            return Err(format!(
                "dimetric elevation {deg}° is the isometric one: use the isometric projection"
            ));
        }
        Ok(Axonometric::Dimetric { elevation })
    }

    /// The trimetric view, checked: both angles strictly between 0 and 90° and the three
    /// foreshortenings different (otherwise the view is dimetric or isometric).
    pub fn trimetric(azimuth: f32, elevation: f32) -> Result<Axonometric, String> {
        let (a, e) = (azimuth.to_degrees(), elevation.to_degrees());
        if !(a > 0.0 && a < 90.0 && e > 0.0 && e < 90.0) {
            return Err(format!(
                "trimetric azimuth and elevation must be between 0 and 90 degrees, found {a} and {e}"
            ));
        }
        let n = plane_normal(azimuth, elevation).abs();
        let close = |p: f32, q: f32| (p - q).abs() < 1e-3;
        if close(n.x, n.y) || close(n.y, n.z) || close(n.x, n.z) {
            return Err(format!(
                "trimetric azimuth {a}° and elevation {e}° foreshorten two axes equally: that view is dimetric"
            ));
        }
        Ok(Axonometric::Trimetric { azimuth, elevation })
    }

    /// The unit normal of the picture plane, towards the viewer.
    pub fn normal(self) -> Vec3 {
        let quarter = std::f32::consts::FRAC_PI_4;
        match self {
            Axonometric::Isometric => plane_normal(quarter, isometric_elevation()),
            Axonometric::Dimetric { elevation } => plane_normal(quarter, elevation),
            Axonometric::Trimetric { azimuth, elevation } => plane_normal(azimuth, elevation),
        }
    }
}

impl ProjectionKind {
    /// The kind a `--projection` argument names: `KIND` or `KIND:key=value,...`, where KIND is
    /// perspective (fov=DEG | d=D[,window=H]), one-point / two-point / three-point (same keys),
    /// orthographic, top, front, side, isometric, dimetric (elevation=DEG), trimetric
    /// (azimuth=DEG,elevation=DEG), oblique (l=L,angle=DEG), cavalier or cabinet.
    pub fn parse(spec: &str) -> Result<ProjectionKind, String> {
        let (name, params) = spec.split_once(':').unwrap_or((spec, ""));
        let mut values: Vec<(&str, f32)> = Vec::new();
        for pair in params.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = pair
                .split_once('=')
                .ok_or_else(|| format!("{spec}: expected key=value, found '{pair}'"))?;
            let value: f32 = value
                .trim()
                .parse()
                .ok()
                .filter(|v: &f32| v.is_finite())
                .ok_or_else(|| format!("{spec}: '{key}' needs a finite number"))?;
            values.push((key.trim(), value));
        }
        let mut take = |key: &str| -> Option<f32> {
            let i = values.iter().position(|(k, _)| *k == key)?;
            Some(values.remove(i).1)
        };
        let kind = match name.trim() {
            "perspective" => ProjectionKind::Perspective(perspective_size(spec, &mut take)?),
            "one-point" | "two-point" | "three-point" => ProjectionKind::VanishingPoints {
                count: match name.trim() {
                    "one-point" => 1,
                    "two-point" => 2,
                    _ => 3,
                },
                size: perspective_size(spec, &mut take)?,
            },
            "orthographic" => ProjectionKind::Orthographic,
            "front" => ProjectionKind::Principal(PrincipalView::Front),
            "top" => ProjectionKind::Principal(PrincipalView::Top),
            "side" => ProjectionKind::Principal(PrincipalView::Side),
            "isometric" => ProjectionKind::Axonometric(Axonometric::Isometric),
            "dimetric" => ProjectionKind::Axonometric(
                Axonometric::dimetric(
                    take("elevation")
                        .unwrap_or(DEFAULT_DIMETRIC_ELEVATION_DEG)
                        .to_radians(),
                )
                .map_err(|e| format!("{spec}: {e}"))?,
            ),
            "trimetric" => {
                let azimuth = take("azimuth").unwrap_or(DEFAULT_TRIMETRIC_AZIMUTH_DEG);
                let elevation = take("elevation").unwrap_or(DEFAULT_TRIMETRIC_ELEVATION_DEG);
                ProjectionKind::Axonometric(
                    Axonometric::trimetric(azimuth.to_radians(), elevation.to_radians())
                        .map_err(|e| format!("{spec}: {e}"))?,
                )
            }
            "oblique" => {
                let length = take("l").unwrap_or(CAVALIER_LENGTH);
                if length <= 0.0 {
                    return Err(format!("{spec}: l must be > 0, found {length}"));
                }
                let angle = take("angle").map_or(OBLIQUE_PRESET_ANGLE, f32::to_radians);
                ProjectionKind::Oblique { length, angle }
            }
            "cavalier" => ProjectionKind::Oblique {
                length: CAVALIER_LENGTH,
                angle: OBLIQUE_PRESET_ANGLE,
            },
            "cabinet" => ProjectionKind::Oblique {
                length: CABINET_LENGTH,
                angle: OBLIQUE_PRESET_ANGLE,
            },
            other => {
                return Err(format!(
                    "unknown projection '{other}': expected perspective, one-point, two-point, three-point, orthographic, top, front, side, isometric, dimetric, trimetric, oblique, cavalier or cabinet"
                ));
            }
        };
        if let Some((key, _)) = values.first() {
            return Err(format!("{spec}: '{key}' does not apply to this projection"));
        }
        Ok(kind)
    }

    /// True for the conical kinds.
    pub fn is_conical(&self) -> bool {
        matches!(
            self,
            ProjectionKind::Perspective(_) | ProjectionKind::VanishingPoints { .. }
        )
    }

    /// The orientation the kind itself fixes: the unit vector from the target towards the eye
    /// and the up vector. `None` when the camera chooses the direction of view.
    pub fn preset_direction(&self) -> Option<(Vec3, Vec3)> {
        let yaw = 30f32.to_radians();
        match self {
            ProjectionKind::Perspective(_)
            | ProjectionKind::Orthographic
            | ProjectionKind::Oblique { .. } => None,
            // The picture plane parallel to XY cuts only Z; turned about Y it also cuts X;
            // tilted as well it cuts all three.
            ProjectionKind::VanishingPoints { count, .. } => Some((
                match count {
                    1 => Vec3::Z,
                    2 => plane_normal(yaw, 0.0),
                    _ => plane_normal(yaw, 30f32.to_radians()),
                },
                Vec3::Y,
            )),
            ProjectionKind::Principal(view) => Some(match view {
                PrincipalView::Top => (Vec3::Y, Vec3::NEG_Z),
                PrincipalView::Front => (Vec3::Z, Vec3::Y),
                PrincipalView::Side => (Vec3::X, Vec3::Y),
            }),
            ProjectionKind::Axonometric(a) => Some((a.normal(), Vec3::Y)),
        }
    }

    /// The projection matrix kind: `height` sizes parallel views (scene units on the picture
    /// plane), `plane_distance` is the distance from the eye to the oblique picture plane.
    pub fn projection(&self, height: f32, plane_distance: f32) -> Projection {
        let default_fov = DEFAULT_FOV_DEG.to_radians();
        match *self {
            ProjectionKind::Perspective(size) | ProjectionKind::VanishingPoints { size, .. } => {
                match size {
                    PerspectiveSize::Fov(fov) => Projection::Perspective {
                        yfov: fov.unwrap_or(default_fov),
                    },
                    PerspectiveSize::Plane {
                        distance,
                        window_height,
                    } => Projection::PerspectivePlane {
                        distance,
                        window_height: window_height
                            .unwrap_or(2.0 * distance * (0.5 * default_fov).tan()),
                    },
                }
            }
            ProjectionKind::Orthographic
            | ProjectionKind::Principal(_)
            | ProjectionKind::Axonometric(_) => Projection::Orthographic { height },
            ProjectionKind::Oblique { length, angle } => Projection::Oblique {
                height,
                length,
                angle,
                plane_distance,
            },
        }
    }

    /// A camera of this kind that frames `bounds` for an image of `aspect` (width / height).
    /// Kinds that fix their direction use it; the others look the way `base` looks (the
    /// scene's camera), or from the front-right and above when there is none.
    pub fn framing_camera(
        &self,
        bounds: &Bounds,
        aspect: f32,
        base: Option<&CameraSpec>,
    ) -> CameraSpec {
        let (toward_eye, up) = self.preset_direction().unwrap_or_else(|| match base {
            Some(c) => (
                c.world_from_camera.z_axis.truncate().normalize_or(Vec3::Z),
                c.world_from_camera.y_axis.truncate().normalize_or(Vec3::Y),
            ),
            None => (FRAMING_DIRECTION.normalize(), Vec3::Y),
        });
        self.framed_along(bounds, aspect, toward_eye, up)
    }

    /// A view of this kind framing `bounds` for an image of `aspect`, its eye along unit
    /// `toward_eye` from the centre, `up` upwards.
    fn framed_along(&self, bounds: &Bounds, aspect: f32, toward_eye: Vec3, up: Vec3) -> CameraSpec {
        let (center, radius) = if bounds.is_empty() {
            (Vec3::ZERO, 1.0)
        } else {
            (bounds.center(), bounds.radius().max(1e-6))
        };
        let margin = FRAMING_MARGIN;
        if self.is_conical() {
            let projection = self.projection(1.0, 1.0);
            let yfov = projection.yfov().unwrap_or(DEFAULT_FOV_DEG.to_radians());
            let half_fov = 0.5 * yfov.min(2.0 * ((0.5 * yfov).tan() * aspect).atan());
            let distance = radius / half_fov.sin() * margin;
            return CameraSpec {
                name: self.name().to_string(),
                world_from_camera: look_at(center + toward_eye * distance, center, up),
                projection,
                aspect: Some(aspect),
                znear: (distance - radius).max(distance * 1e-4) * 0.5,
                zfar: None,
                lens: None,
            };
        }
        // A sphere of radius r seen along an oblique direction spreads over r·√(1 + l²).
        let spread = match self {
            ProjectionKind::Oblique { length, .. } => (1.0 + length * length).sqrt(),
            _ => 1.0,
        };
        let height = 2.0 * radius * spread * margin / aspect.min(1.0);
        let distance = 3.0 * radius;
        CameraSpec {
            name: self.name().to_string(),
            world_from_camera: look_at(center + toward_eye * distance, center, up),
            projection: self.projection(height, distance),
            aspect: Some(aspect),
            znear: radius,
            // Far enough that an infinite floor reaches past the picture's edge.
            zfar: Some(distance + 100.0 * radius),
            lens: None,
        }
    }

    /// The kind's name, as `--projection` takes it.
    pub fn name(&self) -> &'static str {
        match self {
            ProjectionKind::Perspective(_) => "perspective",
            ProjectionKind::VanishingPoints { count: 1, .. } => "one-point",
            ProjectionKind::VanishingPoints { count: 2, .. } => "two-point",
            ProjectionKind::VanishingPoints { .. } => "three-point",
            ProjectionKind::Orthographic => "orthographic",
            ProjectionKind::Principal(PrincipalView::Top) => "top",
            ProjectionKind::Principal(PrincipalView::Front) => "front",
            ProjectionKind::Principal(PrincipalView::Side) => "side",
            ProjectionKind::Axonometric(Axonometric::Isometric) => "isometric",
            ProjectionKind::Axonometric(Axonometric::Dimetric { .. }) => "dimetric",
            ProjectionKind::Axonometric(Axonometric::Trimetric { .. }) => "trimetric",
            ProjectionKind::Oblique { length, angle }
                if *angle == OBLIQUE_PRESET_ANGLE && *length == CAVALIER_LENGTH =>
            {
                "cavalier"
            }
            ProjectionKind::Oblique { length, angle }
                if *angle == OBLIQUE_PRESET_ANGLE && *length == CABINET_LENGTH =>
            {
                "cabinet"
            }
            ProjectionKind::Oblique { .. } => "oblique",
        }
    }
}

/// The camera of a scene that has none: the default perspective view, framed to fit `bounds` for
/// an image of `aspect`, looking along [`FRAMING_DIRECTION`]; named "framing".
pub fn framing_camera(bounds: &Bounds, aspect: f32) -> CameraSpec {
    framing_camera_along(bounds, aspect, FRAMING_DIRECTION)
}

/// [`framing_camera`] with its eye along `toward_eye` (any length) from the scene's centre.
pub fn framing_camera_along(bounds: &Bounds, aspect: f32, toward_eye: Vec3) -> CameraSpec {
    let kind = ProjectionKind::Perspective(PerspectiveSize::Fov(None));
    CameraSpec {
        name: "framing".to_string(),
        ..kind.framed_along(bounds, aspect, toward_eye.normalize_or(Vec3::Z), Vec3::Y)
    }
}

/// The perspective size keys of a `--projection` spec: fov=DEG, or d=D with an optional window=H.
fn perspective_size(
    spec: &str,
    take: &mut impl FnMut(&str) -> Option<f32>,
) -> Result<PerspectiveSize, String> {
    match (take("fov"), take("d"), take("window")) {
        (Some(fov), None, None) if fov > 0.0 && fov < 180.0 => {
            Ok(PerspectiveSize::Fov(Some(fov.to_radians())))
        }
        (Some(fov), None, None) => Err(format!(
            "{spec}: fov must be between 0 and 180 degrees, found {fov}"
        )),
        (None, None, None) => Ok(PerspectiveSize::Fov(None)),
        (None, Some(d), window) if d > 0.0 && window.is_none_or(|h| h > 0.0) => {
            Ok(PerspectiveSize::Plane {
                distance: d,
                window_height: window,
            })
        }
        (None, Some(_), _) => Err(format!("{spec}: d and window must be > 0")),
        (None, None, Some(_)) => Err(format!("{spec}: window needs the plane distance d")),
        (Some(_), _, _) => Err(format!("{spec}: give fov or d, not both")),
    }
}

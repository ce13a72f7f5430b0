//! The lecture's projections as 4x4 matrices, shared by the ray tracer (which unprojects them) and
//! the rasterizer (which uses them as its clip-from-camera matrix), and the picture-plane
//! orientations that make a parallel projection axonometric or a perspective one 1-, 2- or
//! 3-point.
//!
//! Camera space is right-handed, +Y up, the camera looking down −Z (glTF's convention). Clip space
//! after the divide: x and y in [−1, 1] (+y up), depth in [0, 1] with 0 on the near plane. The
//! lecture's z is the depth in front of the eye, −z in camera space.

use glam::{Mat4, Vec2, Vec3, Vec4};

/// A projection of camera space onto the picture plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Conical projection with the centre of projection at the eye, given by its vertical field
    /// of view in radians.
    Perspective { yfov: f32 },
    /// Conical projection given, as in the lecture, by the distance d from the eye to the picture
    /// plane and the height of the picture window on that plane (same units as the scene).
    PerspectivePlane { distance: f32, window_height: f32 },
    /// Parallel projection along the view direction; `height` is the height of the view volume.
    Orthographic { height: f32 },
    /// The lecture's oblique parallel projection: a point at depth z behind the picture plane
    /// (which lies `plane_distance` in front of the eye) lands at x_p = x + z·l·cos α,
    /// y_p = y + z·l·sin α, with l = `length` and α = `angle` (radians, from the picture's +x
    /// towards +y). Faces parallel to the plane keep their true size; `height` is the height of
    /// the view on the picture plane.
    Oblique {
        height: f32,
        length: f32,
        angle: f32,
        plane_distance: f32,
    },
}

impl Projection {
    /// The vertical field of view of a conical projection, `None` for a parallel one.
    pub fn yfov(self) -> Option<f32> {
        match self {
            Projection::Perspective { yfov } => Some(yfov),
            Projection::PerspectivePlane {
                distance,
                window_height,
            } => Some(2.0 * (0.5 * window_height / distance).atan()),
            Projection::Orthographic { .. } | Projection::Oblique { .. } => None,
        }
    }

    /// Half the width and height of the picture window, in the picture plane's units: on the
    /// plane at distance 1 for a perspective given by its field of view, on the plane at
    /// distance d for one given the lecture's way, and in scene units for parallel projections.
    /// Normalised device x and y times these are coordinates on the picture plane.
    pub fn picture_half_extent(self, aspect: f32) -> Vec2 {
        let half_height = match self {
            Projection::Perspective { yfov } => (0.5 * yfov).tan(),
            Projection::PerspectivePlane { window_height, .. } => 0.5 * window_height,
            Projection::Orthographic { height } | Projection::Oblique { height, .. } => {
                0.5 * height
            }
        };
        Vec2::new(half_height * aspect, half_height)
    }

    /// The clip-from-camera matrix for an image of the given aspect ratio (width / height).
    /// `zfar = None` puts the far plane at infinity (conical projections only).
    pub fn clip_from_camera(self, aspect: f32, znear: f32, zfar: Option<f32>) -> Mat4 {
        match self {
            Projection::Orthographic { height } => {
                orthographic(aspect * height, height, znear, zfar.unwrap_or(1.0e6))
            }
            Projection::Oblique {
                height,
                length,
                angle,
                plane_distance,
            } => {
                orthographic(aspect * height, height, znear, zfar.unwrap_or(1.0e6))
                    * oblique(length, angle, plane_distance)
            }
            conical => perspective(conical.yfov().unwrap_or(1.0), aspect, znear, zfar),
        }
    }
}

/// The lecture's projection onto the plane z = d, with the eye at the origin looking along +z:
/// (x, y, z) ↦ (x·d/z, y·d/z, d) after the homogeneous divide.
pub fn onto_plane_z(d: f32) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 1.0, 0.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0 / d),
        Vec4::new(0.0, 0.0, 0.0, 0.0),
    )
}

/// Perspective clip-from-camera matrix: the picture plane at distance 1 has half-height
/// tan(yfov/2); x' = x / (−z · tan(yfov/2) · aspect), y' = y / (−z · tan(yfov/2)); depth maps
/// the near plane to 0 and the far plane (or infinity) to 1.
pub fn perspective(yfov: f32, aspect: f32, znear: f32, zfar: Option<f32>) -> Mat4 {
    let f = 1.0 / (0.5 * yfov).tan();
    // depth = (a·z + b) / (−z) with depth(−near) = 0 and depth(−far) = 1.
    let (a, b) = match zfar {
        Some(far) => (far / (znear - far), znear * far / (znear - far)),
        None => (-1.0, -znear),
    };
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, a, -1.0),
        Vec4::new(0.0, 0.0, b, 0.0),
    )
}

/// Orthographic clip-from-camera matrix for a view volume `width` × `height` centred on the
/// view axis, between the near and far planes.
pub fn orthographic(width: f32, height: f32, znear: f32, zfar: f32) -> Mat4 {
    let depth = zfar - znear;
    Mat4::from_cols(
        Vec4::new(2.0 / width, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 2.0 / height, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -1.0 / depth, 0.0),
        Vec4::new(0.0, 0.0, -znear / depth, 1.0),
    )
}

/// The lecture's oblique projection as a shear of camera space: a point at depth
/// z = −z_camera − `plane_distance` behind the picture plane moves by z·l·(cos α, sin α) within
/// its own depth, x_p = x + z·l·cos α and y_p = y + z·l·sin α, so projecting the result
/// orthographically gives the oblique picture. Points on the picture plane do not move.
pub fn oblique(length: f32, angle: f32, plane_distance: f32) -> Mat4 {
    let (sin, cos) = angle.sin_cos();
    let shift = Vec2::new(length * cos, length * sin);
    // depth behind the plane = −z − plane_distance.
    Mat4::from_cols(
        Vec4::X,
        Vec4::Y,
        Vec4::new(-shift.x, -shift.y, 1.0, 0.0),
        Vec4::new(
            -plane_distance * shift.x,
            -plane_distance * shift.y,
            0.0,
            1.0,
        ),
    )
}

/// The off-axis (asymmetric-frustum) form of a conical clip-from-camera matrix, for one eye of a
/// stereo pair: the eye sits `eye_offset` along camera +x from the centre of the pair, and the
/// frustum is sheared so that the plane at distance `convergence` projects to the same place in
/// both eyes (zero parallax). In the eye's own camera space, x_ndc = P₀₀·(x/d + s/C) for a point
/// at distance d: the usual projection plus a horizontal shift P₀₀·s/C of the window. A point at
/// distance d then shows a parallax x_right − x_left = P₀₀·e·(1/C − 1/d) in normalised device
/// units for eyes e apart.
pub fn off_axis(clip_from_camera: Mat4, eye_offset: f32, convergence: f32) -> Mat4 {
    let shift = clip_from_camera.x_axis.x * eye_offset / convergence;
    // x_clip += shift · w_clip, which after the divide adds `shift` to x_ndc.
    let window_shift = Mat4::from_cols(Vec4::X, Vec4::Y, Vec4::Z, Vec4::new(shift, 0.0, 0.0, 1.0));
    window_shift * clip_from_camera
}

/// The receding length l of the cavalier projection (α = 45°): depth keeps its true length.
pub const CAVALIER_LENGTH: f32 = 1.0;
/// The receding length l of the cabinet projection (α = 45°): depth is halved.
pub const CABINET_LENGTH: f32 = 0.5;
/// The receding angle α of the cavalier and cabinet projections, radians (45°).
pub const OBLIQUE_PRESET_ANGLE: f32 = std::f32::consts::FRAC_PI_4;

/// The unit normal of a picture plane turned `azimuth` about +Y (from +Z towards +X) and then
/// tilted up by `elevation` (radians), pointing from the scene towards the viewer:
/// (cos e · sin a, sin e, cos e · cos a). Its components are the cosines of the angles it makes
/// with the principal axes, and a unit segment along axis i projects onto the plane with
/// length √(1 − n_i²) (its foreshortening).
pub fn plane_normal(azimuth: f32, elevation: f32) -> Vec3 {
    let (sin_a, cos_a) = azimuth.sin_cos();
    let (sin_e, cos_e) = elevation.sin_cos();
    Vec3::new(cos_e * sin_a, sin_e, cos_e * cos_a)
}

/// The elevation of the isometric view, where (with azimuth 45°) the normal makes equal angles
/// with the three principal axes: tan e = 1/√2, e ≈ 35.26° (the lecture's β = 54.73° is its
/// complement, the angle from the vertical).
pub fn isometric_elevation() -> f32 {
    std::f32::consts::FRAC_1_SQRT_2.atan()
}

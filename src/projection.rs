//! The lecture's projections as 4x4 matrices, shared by the ray tracer (which unprojects them) and
//! the rasterizer (which uses them as its clip-from-camera matrix).
//!
//! Camera space is right-handed, +Y up, the camera looking down −Z (glTF's convention). Clip space
//! after the divide: x and y in [−1, 1] (+y up), depth in [0, 1] with 0 on the near plane.

use glam::{Mat4, Vec4};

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
            Projection::Orthographic { .. } => None,
        }
    }

    /// The clip-from-camera matrix for an image of the given aspect ratio (width / height).
    /// `zfar = None` puts the far plane at infinity (conical projections only).
    pub fn clip_from_camera(self, aspect: f32, znear: f32, zfar: Option<f32>) -> Mat4 {
        match self {
            Projection::Orthographic { height } => {
                orthographic(aspect * height, height, znear, zfar.unwrap_or(1.0e6))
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

//! Stereo pairs: two eyes a given separation apart along the camera's x axis, each with the
//! off-axis perspective of [`crate::camera::projection::off_axis`] converging at a given distance, and
//! the ways to show the pair — side by side, as a red-cyan anaglyph (Dubois' least-squares
//! matrices), or as a two-view EXR ([`crate::film::write_exr_views`]).

use glam::{Mat3, Mat4, Vec3};

use crate::camera::projection::off_axis;
use crate::camera::{Camera, CameraSpec};
use crate::error::{Error, Result};
use crate::film::Film;
use crate::geometry::bounds::Bounds;

/// Stereographers' rule of thumb: the eyes 1/30 of the convergence distance apart.
pub const SEPARATION_PER_CONVERGENCE: f32 = 1.0 / 30.0;

/// How the pair is shot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StereoRig {
    /// Distance between the two eyes, scene units.
    pub eye_separation: f32,
    /// Distance from the eyes to the plane of zero parallax, scene units.
    pub convergence: f32,
}

impl StereoRig {
    /// The rig for `camera` looking at `bounds` where the user gave no numbers: converging on the
    /// scene's centre (its distance along the view direction; the bounding radius when the
    /// centre is not in front), the eyes [`SEPARATION_PER_CONVERGENCE`] of that apart.
    pub fn for_view(
        camera: &CameraSpec,
        bounds: &Bounds,
        eye_separation: Option<f32>,
        convergence: Option<f32>,
    ) -> StereoRig {
        let eye = camera.world_from_camera.w_axis.truncate();
        let forward = -camera
            .world_from_camera
            .z_axis
            .truncate()
            .normalize_or(Vec3::Z);
        let along = if bounds.is_empty() {
            0.0
        } else {
            (bounds.center() - eye).dot(forward)
        };
        let fallback = if bounds.is_empty() {
            1.0
        } else {
            bounds.radius().max(1e-3)
        };
        let convergence = convergence.unwrap_or(if along > camera.znear {
            along
        } else {
            fallback
        });
        StereoRig {
            eye_separation: eye_separation.unwrap_or(convergence * SEPARATION_PER_CONVERGENCE),
            convergence,
        }
    }

    /// Checks that both numbers are finite and positive.
    pub fn check(&self) -> Result<()> {
        let ok = |v: f32| v.is_finite() && v > 0.0;
        if !ok(self.eye_separation) || !ok(self.convergence) {
            return Err(Error::invalid(format!(
                "stereo needs an eye separation and a convergence distance > 0, found {} and {}",
                self.eye_separation, self.convergence
            )));
        }
        Ok(())
    }

    /// The left and right eyes' cameras for an image of `width` × `height` pixels.
    pub fn eyes(&self, spec: &CameraSpec, width: u32, height: u32) -> Result<[Camera; 2]> {
        self.check()?;
        if spec.projection.yfov().is_none() {
            return Err(Error::invalid(format!(
                "camera '{}': stereo needs a perspective (conical) camera, not a parallel projection",
                spec.name
            )));
        }
        let clip_from_camera =
            spec.projection
                .clip_from_camera(width as f32 / height as f32, spec.znear, spec.zfar);
        let half = 0.5 * self.eye_separation;
        Ok([-half, half].map(|offset| {
            let world_from_eye =
                spec.world_from_camera * Mat4::from_translation(Vec3::new(offset, 0.0, 0.0));
            let clip_from_eye = off_axis(clip_from_camera, offset, self.convergence);
            Camera::from_matrices(world_from_eye, clip_from_eye, width, height)
        }))
    }
}

/// How a stereo pair is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StereoLayout {
    /// Left view on the left, right view on the right, in one image twice as wide.
    SideBySide,
    /// One red-cyan anaglyph image.
    Anaglyph,
    /// Both views in one EXR file, as layers "left" and "right".
    Views,
}

impl StereoLayout {
    /// The layout of a command-line name.
    pub fn from_name(name: &str) -> Option<StereoLayout> {
        match name {
            "side-by-side" => Some(StereoLayout::SideBySide),
            "anaglyph" => Some(StereoLayout::Anaglyph),
            "views" => Some(StereoLayout::Views),
            _ => None,
        }
    }
}

/// The two views side by side (same size each).
pub fn side_by_side(left: &Film, right: &Film) -> Film {
    let (w, h) = (left.width, left.height);
    let aov = left.depth.is_some();
    let mut film = Film::new(2 * w, h, aov);
    for (x0, view) in [(0, left), (w, right)] {
        for y in 0..h {
            for x in 0..w {
                film.set(x0 + x, y, &view.get(x, y));
            }
        }
    }
    film
}

/// Dubois' least-squares red-cyan matrices (E. Dubois, "A projection method to generate anaglyph
/// stereo images", ICASSP 2001), rows applied to the left and the right view's RGB.
const DUBOIS_LEFT: [[f32; 3]; 3] = [
    [0.437, 0.449, 0.164],
    [-0.062, -0.062, -0.024],
    [-0.048, -0.050, -0.017],
];
const DUBOIS_RIGHT: [[f32; 3]; 3] = [
    [-0.011, -0.032, -0.007],
    [0.377, 0.761, 0.009],
    [-0.026, -0.093, 1.234],
];

/// The red-cyan anaglyph of the pair: Dubois' matrices on linear RGB, clamped to [0, 1].
pub fn anaglyph(left: &Film, right: &Film) -> Film {
    let matrix = |rows: [[f32; 3]; 3]| Mat3::from_cols_array_2d(&rows).transpose();
    let (l, r) = (matrix(DUBOIS_LEFT), matrix(DUBOIS_RIGHT));
    let mut film = Film::new(left.width, left.height, false);
    for (out, (a, b)) in film
        .color
        .iter_mut()
        .zip(left.color.iter().zip(&right.color))
    {
        *out = (l * *a + r * *b).clamp(Vec3::ZERO, Vec3::ONE);
    }
    film
}

//! The camera: a world-from-camera transform and a clip-from-camera projection matrix. Rays are
//! made by unprojecting a raster position at two depths, so every projection works unchanged.
//!
//! The folder: the projection matrices (`projection`), the projection kinds a user names (`view`),
//! stereo pairs (`stereo`) and the lecture's wireframe exercise (`wireframe`); the [`Camera`] here
//! is what both render paths see through.

pub mod projection;
pub mod stereo;
pub mod view;
pub mod wireframe;

use glam::{DMat3, DMat4, DVec3, DVec4, Mat4, Vec2, Vec3};

use crate::camera::projection::Projection;
use crate::geometry::ray::{NO_PRIM, Ray};
use crate::sampler::concentric_disk;
use crate::texture::differential::RayDifferential;

/// A camera as a scene describes it: where it is and how it projects.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraSpec {
    /// Name, for `--camera NAME`.
    pub name: String,
    /// Camera-to-world transform (the camera looks down its local −Z, +Y up).
    pub world_from_camera: Mat4,
    /// The projection.
    pub projection: Projection,
    /// Aspect ratio the scene asks for, when it gives one.
    pub aspect: Option<f32>,
    /// Near plane distance (> 0).
    pub znear: f32,
    /// Far plane distance; `None` is infinitely far.
    pub zfar: Option<f32>,
    /// A thin lens for depth of field; `None` is a pinhole (everything sharp).
    pub lens: Option<ThinLens>,
}

/// A thin lens in front of a perspective camera's centre of projection: a camera ray leaves from a
/// point of the lens disk towards where the pinhole ray meets the plane in focus, so points on that
/// plane stay sharp and a point at depth z blurs to a circle of confusion of diameter
/// A·|z − F|/z on it (A the aperture, F the focus distance).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinLens {
    /// Lens diameter A, world units (> 0).
    pub aperture: f32,
    /// Distance F from the lens to the plane in focus, along the view direction (> 0).
    pub focus_distance: f32,
}

/// A camera fixed to an image size.
#[derive(Clone, Debug)]
pub struct Camera {
    /// Camera-to-world transform.
    pub world_from_camera: Mat4,
    /// The projection matrix (see [`crate::camera::projection`] for the clip-space conventions).
    pub clip_from_camera: Mat4,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The thin lens, if any (perspective cameras only; see [`Camera::lens_ray`]).
    pub lens: Option<ThinLens>,
    clip_from_world: DMat4,
    world_from_clip: DMat4,
    center_of_projection: Option<DVec3>,
}

impl Camera {
    /// The camera a scene describes, for an image of `width` × `height` pixels.
    pub fn new(spec: &CameraSpec, width: u32, height: u32) -> Camera {
        let aspect = width as f32 / height as f32;
        let clip_from_camera = spec
            .projection
            .clip_from_camera(aspect, spec.znear, spec.zfar);
        let mut camera =
            Camera::from_matrices(spec.world_from_camera, clip_from_camera, width, height);
        camera.lens = spec.lens;
        camera
    }

    /// A camera from explicit matrices.
    pub fn from_matrices(
        world_from_camera: Mat4,
        clip_from_camera: Mat4,
        width: u32,
        height: u32,
    ) -> Camera {
        let clip_from_world = clip_from_camera.as_dmat4() * world_from_camera.as_dmat4().inverse();
        Camera {
            world_from_camera,
            clip_from_camera,
            width,
            height,
            lens: None,
            clip_from_world,
            world_from_clip: clip_from_world.inverse(),
            center_of_projection: center_of_projection(&clip_from_world),
        }
    }

    /// The matrix that takes world points to clip space (what a rasterizer needs).
    pub fn clip_from_world(&self) -> Mat4 {
        self.clip_from_world.as_mat4()
    }

    /// [`Camera::clip_from_world`] in double precision, as the camera computed it.
    pub fn clip_from_world_f64(&self) -> DMat4 {
        self.clip_from_world
    }

    /// The eye's position (the camera-space origin) in world space.
    pub fn position(&self) -> Vec3 {
        self.world_from_camera.w_axis.truncate()
    }

    /// The centre of projection of a conical projection (the eye), `None` for parallel ones.
    pub fn center_of_projection(&self) -> Option<Vec3> {
        self.center_of_projection.map(|c| c.as_vec3())
    }

    /// The ray through raster position (x, y): (0, 0) is the top-left corner of the image and
    /// pixel (i, j)'s centre is (i + 0.5, j + 0.5). The direction comes from unprojecting the
    /// position at two depths and is unit length, so t is a distance. A conical projection's ray
    /// starts at the centre of projection with t_min at the near plane; a parallel projection's
    /// starts on the near plane. A finite far plane ends the ray (t_max), as it bounds the
    /// rasterizer's depth range.
    pub fn ray(&self, x: f64, y: f64) -> Ray {
        let ndc_x = 2.0 * x / f64::from(self.width) - 1.0;
        let ndc_y = 1.0 - 2.0 * y / f64::from(self.height);
        // The clip-space points differ only in depth, so one product serves all three.
        let m = &self.world_from_clip;
        let at_near = m.x_axis * ndc_x + m.y_axis * ndc_y + m.w_axis;
        let per_depth = m.z_axis;
        let point = |h: DVec4| h.truncate() / h.w;
        let near = point(at_near);
        let mid = point(at_near + 0.5 * per_depth);
        let far = point(at_near + per_depth);
        let dir = (mid - near).normalize_or_zero();
        let origin = self.center_of_projection.unwrap_or(near);
        let t_max = if far.is_finite() {
            (far - origin).dot(dir) as f32
        } else {
            f32::INFINITY
        };
        Ray {
            origin: origin.as_vec3(),
            dir: dir.as_vec3(),
            t_min: (near - origin).length() as f32,
            t_max,
            leaving: NO_PRIM,
        }
    }
}

impl Camera {
    /// The differentials of the ray through raster position (x, y): the pinhole rays one pixel to
    /// the right and one below, as offsets from the pinhole ray, times `scale` (see
    /// [`crate::texture::differential::spp_scale`]). Any projection the camera's matrices hold gets its
    /// own; a thin lens's rays get the pinhole's (as pbrt-v4 gives them).
    pub fn ray_differential(&self, x: f64, y: f64, scale: f32) -> RayDifferential {
        let ray = self.ray(x, y);
        RayDifferential::between(&ray, &self.ray(x + 1.0, y), &self.ray(x, y + 1.0), scale)
    }

    /// The raster position world point `p` projects to, `None` behind a conical camera or where
    /// the projection is not finite.
    pub fn raster_position(&self, p: Vec3) -> Option<glam::DVec2> {
        let clip = self.clip_from_world * p.as_dvec3().extend(1.0);
        if clip.w.is_nan() || clip.w <= 0.0 {
            return None;
        }
        let ndc = clip.truncate().truncate() / clip.w;
        let raster = glam::DVec2::new(
            0.5 * (ndc.x + 1.0) * f64::from(self.width),
            0.5 * (1.0 - ndc.y) * f64::from(self.height),
        );
        raster.is_finite().then_some(raster)
    }

    /// pbrt-v4's fallback for a ray without differentials (after a glossy bounce): the offsets
    /// (dp/dx, dp/dy) on the tangent plane at `p` (normal `n`) of the camera ray that sees `p`
    /// directly, its differentials scaled by `scale`.
    pub fn approximate_footprint(&self, p: Vec3, n: Vec3, scale: f32) -> Option<(Vec3, Vec3)> {
        let raster = self.raster_position(p)?;
        self.ray_differential(raster.x, raster.y, scale).on_plane(
            &self.ray(raster.x, raster.y),
            p,
            n,
        )
    }
}

impl Camera {
    /// The same camera without its lens (everything sharp).
    pub fn pinhole(&self) -> Camera {
        Camera {
            lens: None,
            ..self.clone()
        }
    }

    /// The ray through raster position (x, y) from lens point `lens` (the unit square, mapped
    /// onto the lens disk by the concentric map): aimed at where the pinhole ray [`Camera::ray`]
    /// meets the plane in focus, with the same near and far planes. Without a lens, or for a
    /// parallel projection (which has no centre to put a lens at), the pinhole ray.
    pub fn lens_ray(&self, x: f64, y: f64, lens: Vec2) -> Ray {
        let pinhole = self.ray(x, y);
        let Some(ThinLens {
            aperture,
            focus_distance,
        }) = self.lens
        else {
            return pinhole;
        };
        if self.center_of_projection.is_none() {
            return pinhole;
        }
        let forward = -self.world_from_camera.z_axis.truncate().normalize_or_zero();
        let right = self.world_from_camera.x_axis.truncate().normalize_or_zero();
        let up = self.world_from_camera.y_axis.truncate().normalize_or_zero();
        let cos = pinhole.dir.dot(forward);
        if cos.is_nan() || cos <= 0.0 {
            return pinhole;
        }
        let in_focus = pinhole.origin + pinhole.dir * (focus_distance / cos);
        let d = concentric_disk(lens) * (0.5 * aperture);
        let origin = pinhole.origin + d.x * right + d.y * up;
        let dir = (in_focus - origin).normalize_or_zero();
        let new_cos = dir.dot(forward).max(f32::MIN_POSITIVE);
        // The same near and far planes: depths along the view axis carried over.
        Ray {
            origin,
            dir,
            t_min: pinhole.t_min * cos / new_cos,
            t_max: pinhole.t_max * cos / new_cos,
            leaving: NO_PRIM,
        }
    }
}

/// The world point that every projection ray passes through: where clip x = y = w = 0. Parallel
/// projections have none (their w does not depend on the point).
fn center_of_projection(clip_from_world: &DMat4) -> Option<DVec3> {
    let rows = [0, 1, 3].map(|i| clip_from_world.row(i));
    let a = DMat3::from_cols(
        DVec3::new(rows[0].x, rows[1].x, rows[2].x),
        DVec3::new(rows[0].y, rows[1].y, rows[2].y),
        DVec3::new(rows[0].z, rows[1].z, rows[2].z),
    );
    let scale = rows.iter().map(|r| r.truncate().length()).product::<f64>();
    let det = a.determinant();
    if det.is_nan() || det.abs() <= 1e-9 * scale {
        return None;
    }
    let p = a.inverse() * -DVec3::new(rows[0].w, rows[1].w, rows[2].w);
    p.is_finite().then_some(p)
}

/// The world-from-camera transform of an eye at `eye` looking at `target`, `up` roughly up.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let forward = (target - eye).normalize_or(Vec3::NEG_Z);
    let mut right = forward.cross(up);
    if right.length_squared() < 1e-12 {
        right = forward.any_orthonormal_vector();
    }
    let right = right.normalize();
    let true_up = right.cross(forward);
    Mat4::from_cols(
        right.extend(0.0),
        true_up.extend(0.0),
        (-forward).extend(0.0),
        eye.extend(1.0),
    )
}

//! `translate`, `rotate` and `scale` of meshes and placed glTF files (and `rotate` of a torus),
//! and applying the resulting affine transform to geometry, lights and cameras.
//!
//! The transform is M = T · Rz · Ry · Rx · S: scale first, then rotate about the world X axis,
//! then about Y, then about Z (angles in degrees, counter-clockwise looking down the axis
//! towards the origin), then translate.

use glam::{Mat3, Mat4, Vec3};

use crate::camera::CameraSpec;
use crate::camera::projection::Projection;
use crate::geometry::curved::{CurvedKind, CurvedShape};
use crate::light::area::AreaShape;
use crate::light::{Light, LightKind};
use crate::scene::{Mesh, Plane, Sphere};

/// An affine transform with what normals and winding need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// The point transform M.
    pub matrix: Mat4,
    /// The inverse transpose of M's linear part, for normals.
    normal_matrix: Mat3,
    /// det(M): negative means a mirroring, which turns the triangles' winding around.
    det: f32,
}

impl Transform {
    /// T · Rz · Ry · Rx · S from the file's fields; `rotate_degrees` is (x, y, z). Each scale
    /// component must be non-zero (the caller checks).
    pub fn new(translate: Vec3, rotate_degrees: Vec3, scale: Vec3) -> Transform {
        let r = rotate_degrees * (std::f32::consts::PI / 180.0);
        let rotation =
            Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x);
        let linear = rotation * Mat3::from_diagonal(scale);
        let mut matrix = Mat4::from_mat3(linear);
        matrix.w_axis = translate.extend(1.0);
        Transform {
            matrix,
            normal_matrix: linear.inverse().transpose(),
            det: linear.determinant(),
        }
    }

    /// True for the identity, which is skipped so that untransformed data stays bit-exact.
    pub fn is_identity(&self) -> bool {
        self.matrix == Mat4::IDENTITY
    }

    /// The mean scale factor |det|^(1/3) (exact for uniform scales).
    pub fn mean_scale(&self) -> f32 {
        self.det.abs().cbrt()
    }

    fn point(&self, p: Vec3) -> Vec3 {
        self.matrix.transform_point3(p)
    }

    fn vector(&self, v: Vec3) -> Vec3 {
        self.matrix.transform_vector3(v)
    }

    fn normal(&self, n: Vec3) -> Vec3 {
        (self.normal_matrix * n).normalize_or_zero()
    }

    /// Transforms a mesh: positions by M, normals by the inverse transpose (renormalised), and
    /// the winding reversed when M mirrors.
    pub fn apply_mesh(&self, mesh: &mut Mesh) {
        if self.is_identity() {
            return;
        }
        for p in &mut mesh.positions {
            *p = self.point(*p);
        }
        if let Some(normals) = &mut mesh.normals {
            for n in normals {
                *n = self.normal(*n);
            }
        }
        let mirrors = self.det < 0.0;
        if let Some(tangents) = &mut mesh.tangents {
            // A mirror flips the bitangent N × T would give: the handedness turns too.
            let handedness = if mirrors { -1.0 } else { 1.0 };
            for t in tangents.iter_mut().flatten() {
                let along = self.vector(t.truncate()).normalize_or(t.truncate());
                *t = along.extend(t.w * handedness);
            }
        }
        if mirrors {
            for t in &mut mesh.triangles {
                t.swap(1, 2);
            }
            for t in mesh.tangents.iter_mut().flatten() {
                t.swap(1, 2);
            }
        }
    }

    /// Transforms a sphere; its radius scales by [`Transform::mean_scale`] (a non-uniform scale
    /// cannot keep a sphere a sphere).
    pub fn apply_sphere(&self, sphere: &mut Sphere) {
        sphere.center = self.point(sphere.center);
        sphere.radius *= self.mean_scale();
    }

    /// Transforms a curved shape: its frame moves and turns with M (kept orthonormal and
    /// right-handed: the shapes are symmetric about their axis, so a mirroring changes nothing
    /// but the frame's handedness), its lengths scale by [`Transform::mean_scale`], as a
    /// sphere's radius does. A Bézier patch's piece moves with its control points (an affine map
    /// of the net is the same map of the surface, non-uniform scales included); a curve's piece
    /// with its control points, its radii by [`Transform::mean_scale`].
    pub fn apply_curved(&self, shape: &mut CurvedShape) {
        if self.is_identity() {
            return;
        }
        if let CurvedKind::Patch(piece) = &shape.kind {
            shape.kind = CurvedKind::Patch(piece.mapped(|p| self.point(p)));
            return;
        }
        if let CurvedKind::Curve(piece) = &shape.kind {
            shape.kind = CurvedKind::Curve(piece.mapped(|p| self.point(p), self.mean_scale()));
            return;
        }
        let y = self.vector(shape.axes[1]).normalize_or_zero();
        let x = self.vector(shape.axes[0]);
        let x = (x - x.dot(y) * y).normalize_or_zero();
        shape.origin = self.point(shape.origin);
        shape.axes = [x, y, x.cross(y)];
        shape.kind = shape.kind.scaled(self.mean_scale());
    }

    /// Transforms a plane.
    pub fn apply_plane(&self, plane: &mut Plane) {
        plane.point = self.point(plane.point);
        plane.normal = self.normal(plane.normal);
    }

    /// Transforms a light's position and direction, and an area light's surface (its edges as
    /// vectors, a disk's normal, radii by [`Transform::mean_scale`]); its intensity is kept.
    pub fn apply_light(&self, light: &mut Light) {
        light.position = self.point(light.position);
        light.direction = self.vector(light.direction).normalize_or_zero();
        if let LightKind::Area(area) = &mut light.kind {
            area.shape = match area.shape {
                // A mirroring would turn the emitting side (axis1 × axis2) away: swap the edges.
                AreaShape::Rect { axis1, axis2 } if self.det < 0.0 => AreaShape::Rect {
                    axis1: self.vector(axis2),
                    axis2: self.vector(axis1),
                },
                AreaShape::Rect { axis1, axis2 } => AreaShape::Rect {
                    axis1: self.vector(axis1),
                    axis2: self.vector(axis2),
                },
                AreaShape::Disk { normal, radius } => AreaShape::Disk {
                    normal: self.normal(normal),
                    radius: radius * self.mean_scale(),
                },
                AreaShape::Sphere { radius } => AreaShape::Sphere {
                    radius: radius * self.mean_scale(),
                },
            };
        }
    }

    /// Moves and turns a camera with the geometry; the camera frame stays orthonormal and the
    /// projection's lengths (near, far, orthographic height, picture-plane distance and window)
    /// scale by [`Transform::mean_scale`], so a uniformly scaled scene is framed the same.
    pub fn apply_camera(&self, camera: &mut CameraSpec) {
        let c = camera.world_from_camera;
        let eye = self.point(c.w_axis.truncate());
        // Keep the view direction and rebuild an orthonormal right-handed frame around it (under
        // a mirroring the camera then sees the mirrored world, as a real camera in it would).
        let back = self.vector(c.z_axis.truncate()).normalize_or_zero();
        let up_hint = self.vector(c.y_axis.truncate());
        let right = up_hint.cross(back).normalize_or_zero();
        let up = back.cross(right);
        camera.world_from_camera = Mat4::from_cols(
            right.extend(0.0),
            up.extend(0.0),
            back.extend(0.0),
            eye.extend(1.0),
        );
        let s = self.mean_scale();
        camera.znear *= s;
        camera.zfar = camera.zfar.map(|f| f * s);
        camera.projection = match camera.projection {
            Projection::Orthographic { height } => Projection::Orthographic { height: height * s },
            Projection::PerspectivePlane {
                distance,
                window_height,
            } => Projection::PerspectivePlane {
                distance: distance * s,
                window_height: window_height * s,
            },
            Projection::Oblique {
                height,
                length,
                angle,
                plane_distance,
            } => Projection::Oblique {
                height: height * s,
                length,
                angle,
                plane_distance: plane_distance * s,
            },
            p @ Projection::Perspective { .. } => p,
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_apply_about_x_then_y_then_z() {
        let t = Transform::new(Vec3::ZERO, Vec3::new(90.0, 90.0, 0.0), Vec3::ONE);
        // About X, Y → Z; then about Y, Z → X. (The other order would give Z.)
        assert!(t.point(Vec3::Y).abs_diff_eq(Vec3::X, 1e-6));
        assert!(t.point(Vec3::X).abs_diff_eq(Vec3::NEG_Z, 1e-6));
        let t = Transform::new(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(0.0, 0.0, 90.0),
            Vec3::splat(2.0),
        );
        // Scale, then rotate, then translate.
        assert!(t.point(Vec3::X).abs_diff_eq(Vec3::new(1.0, 4.0, 3.0), 1e-6));
        assert!((t.mean_scale() - 2.0).abs() < 1e-6);
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        // Stretching x by 4 tilts the normal of the plane x + y = 0 towards y.
        let t = Transform::new(Vec3::ZERO, Vec3::ZERO, Vec3::new(4.0, 1.0, 1.0));
        let n = t.normal(Vec3::new(1.0, 1.0, 0.0).normalize());
        let tangent = t.vector(Vec3::new(1.0, -1.0, 0.0));
        assert!(n.dot(tangent).abs() < 1e-6);
        assert!((n.length() - 1.0).abs() < 1e-6);
        assert!(Transform::new(Vec3::ZERO, Vec3::ZERO, Vec3::ONE).is_identity());
    }
}

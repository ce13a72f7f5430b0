//! The footprint of a ray's differentials at its hit: dp/dx and dp/dy on the tangent plane, and
//! from the surface's parametrisation the changes of the texture coordinates and of the normal
//! (pbrt-v4's `ComputeDifferentials`).

use glam::{DVec3, Vec2, Vec3};

use crate::integrator::surface::{Face, SurfacePoint, plane_axes, sphere_uv};
use crate::integrator::visibility::Visibility;
use crate::scene::{Hit, PrimRef, Scene};
use crate::texture::differential::SurfaceFootprint;

/// A change of periodic surface coordinates taken the short way round (a footprint across a
/// sphere's seam is small, not nearly a whole turn).
fn short_way(delta: Vec2) -> Vec2 {
    delta - delta.round()
}

/// The changes (db1, db2) of the barycentric weights of vertices 1 and 2 of `face` along a
/// move `dp` in its plane (least squares against the edges from vertex 0); `None` for a
/// degenerate triangle.
fn barycentric_change(face: &Face, dp: Vec3) -> Option<(f32, f32)> {
    let [p0, p1, p2] = face.positions.map(|p| p.as_dvec3());
    let (e1, e2) = (p1 - p0, p2 - p0);
    let (a, b, c) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
    let det = a * c - b * b;
    if det.is_nan() || det <= 1e-12 * a * c {
        return None;
    }
    let dp = dp.as_dvec3();
    let (r1, r2) = (e1.dot(dp), e2.dot(dp));
    Some((
        ((c * r1 - b * r2) / det) as f32,
        ((a * r2 - b * r1) / det) as f32,
    ))
}

/// How `values` at the vertices change along barycentric change (db1, db2).
fn interpolated_change<T>(values: [T; 3], (b1, b2): (f32, f32)) -> T
where
    T: Copy
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f32, Output = T>
        + std::ops::Add<Output = T>,
{
    (values[1] - values[0]) * b1 + (values[2] - values[0]) * b2
}

/// The footprint at `sp` (the point `hit` found) of the offsets (dp/dx, dp/dy) on its tangent
/// plane (from [`crate::texture::differential::RayDifferential::on_plane`]): the changes of its texture
/// coordinates and normal. `None` where the triangle is degenerate or a change is not finite.
pub fn surface_footprint(
    scene: &Scene,
    accel: &impl Visibility,
    hit: &Hit,
    sp: &SurfacePoint,
    (dpdx, dpdy): (Vec3, Vec3),
) -> Option<SurfaceFootprint> {
    let mut f = SurfaceFootprint {
        dpdx,
        dpdy,
        ..SurfaceFootprint::default()
    };
    // The normal's orientation was turned to the ray: so are its changes.
    let side = if sp.front_face { 1.0 } else { -1.0 };
    match accel.prim_ref(hit.prim) {
        prim @ (PrimRef::Triangle { .. } | PrimRef::Instanced { .. }) => {
            // The face's corners and normals are in world space (an instance's moved there);
            // its coordinates are the mesh's own.
            let face = sp.face.as_ref()?;
            let (mesh, triangle) = match prim {
                PrimRef::Instanced {
                    instance,
                    mesh,
                    triangle,
                } => {
                    let prototype = scene.instances[instance].prototype;
                    (&scene.prototypes[prototype].meshes[mesh], triangle)
                }
                PrimRef::Triangle { mesh, triangle } => (&scene.meshes[mesh], triangle),
                _ => return None,
            };
            let idx = mesh.triangles[triangle].map(|i| i as usize);
            let (bx, by) = (
                barycentric_change(face, dpdx)?,
                barycentric_change(face, dpdy)?,
            );
            // `face.normals` are already turned to the ray.
            if mesh.normals.is_some() {
                f.dndx = interpolated_change(face.normals, bx);
                f.dndy = interpolated_change(face.normals, by);
            }
            if let Some(uv) = &mesh.texcoords {
                let uv = idx.map(|i| uv[i]);
                (f.duv_dx, f.duv_dy) = (interpolated_change(uv, bx), interpolated_change(uv, by));
            }
            for (change, uv) in f.map_duv.iter_mut().zip(&mesh.map_texcoords) {
                let uv = idx.map(|i| uv[i]);
                *change = (interpolated_change(uv, bx), interpolated_change(uv, by));
            }
            if let Some(uv) = &mesh.emissive_texcoords {
                let uv = idx.map(|i| uv[i]);
                f.emissive_duv_dx = interpolated_change(uv, bx);
                f.emissive_duv_dy = interpolated_change(uv, by);
            }
        }
        PrimRef::Sphere(i) => {
            let s = &scene.spheres[i];
            f.dndx = dpdx / s.radius;
            f.dndy = dpdy / s.radius;
            if let Some(uv) = sp.uv {
                let moved = |dp: Vec3| {
                    short_way(sphere_uv((sp.p + dp - s.center).normalize_or(Vec3::Z)) - uv)
                };
                (f.duv_dx, f.duv_dy) = (moved(dpdx), moved(dpdy));
                (f.emissive_duv_dx, f.emissive_duv_dy) = (f.duv_dx, f.duv_dy);
            }
            (f.dndx, f.dndy) = (f.dndx * side, f.dndy * side);
        }
        prim @ (PrimRef::Curved(_)
        | PrimRef::InstancedCurved { .. }
        | PrimRef::Csg { .. }
        | PrimRef::InstancedCsg { .. }) => {
            let surface = |p: DVec3| match scene.analytic_surface(prim, p, None) {
                Some((point, _, _)) => point,
                None => unreachable!("a curved shape or CSG solid"),
            };
            let here = surface(sp.p.as_dvec3());
            let moved = |dp: Vec3| surface(sp.p.as_dvec3() + DVec3::from(dp));
            let (x, y) = (moved(dpdx), moved(dpdy));
            f.dndx = (x.normal - here.normal).as_vec3() * side;
            f.dndy = (y.normal - here.normal).as_vec3() * side;
            if sp.uv.is_some() {
                f.duv_dx = short_way((x.uv - here.uv).as_vec2());
                f.duv_dy = short_way((y.uv - here.uv).as_vec2());
                (f.emissive_duv_dx, f.emissive_duv_dy) = (f.duv_dx, f.duv_dy);
            }
        }
        PrimRef::Plane(i) => {
            let (tangent, bitangent) = plane_axes(scene.planes[i].normal);
            let along = |dp: Vec3| Vec2::new(dp.dot(tangent), dp.dot(bitangent));
            (f.duv_dx, f.duv_dy) = (along(dpdx), along(dpdy));
            (f.emissive_duv_dx, f.emissive_duv_dy) = (f.duv_dx, f.duv_dy);
        }
    }
    let finite = [f.dndx, f.dndy].iter().all(|v| v.is_finite())
        && [f.duv_dx, f.duv_dy, f.emissive_duv_dx, f.emissive_duv_dy]
            .iter()
            .all(|v| v.is_finite())
        && f.map_duv
            .iter()
            .all(|(x, y)| x.is_finite() && y.is_finite());
    finite.then_some(f)
}

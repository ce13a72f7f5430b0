//! The full description of a hit surface point — position with its error bound, normals, texture
//! coordinates, colour — computed only for the hit that shading actually uses.

use glam::{DVec3, Mat3, Vec2, Vec3, Vec4};

use crate::geometry::ray::{NO_PRIM, Ray};
use crate::geometry::robust::{gamma, transform_point_with_error};
use crate::integrator::visibility::Visibility;
use crate::material::textures::{MapCoordinates, tangent_space_normal};
use crate::material::{MAP_KINDS, Map};
use crate::scene::{Hit, PrimRef};
use crate::scene::{Instance, Mesh, Scene};
use crate::texture::differential::SurfaceFootprint;

/// The triangle a point lies on, for shading methods that evaluate at the vertices.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Face {
    /// Vertex positions, world space.
    pub positions: [Vec3; 3],
    /// Vertex normals, oriented to the same side as the point's geometric normal.
    pub normals: [Vec3; 3],
    /// Barycentric weights of the point.
    pub bary: [f32; 3],
}

/// A shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Position, world space.
    pub p: Vec3,
    /// Per-component bound on the absolute error of `p`.
    pub p_error: Vec3,
    /// Unit geometric normal, turned to face the incoming ray.
    pub geometric_normal: Vec3,
    /// Unit shading normal (interpolated for smooth meshes), on the same side as the geometric one.
    pub shading_normal: Vec3,
    /// The clear coat's unit normal (KHR_materials_clearcoat): its own normal map's where it has
    /// one, else the shading normal before the base's normal map.
    pub coat_normal: Vec3,
    /// Texture coordinates, when the material is textured.
    pub uv: Option<Vec2>,
    /// The emissive texture's coordinates, when a glTF material has one.
    pub emissive_uv: Option<Vec2>,
    /// The mesh's tangent at the point (xyz interpolated from the corners', w the bitangent's
    /// handedness), where the mesh carries tangents.
    pub tangent: Option<Vec4>,
    /// The coordinates of a glTF material's per-hit maps (see `Mesh::map_texcoords`).
    pub map_uvs: [Option<Vec2>; MAP_KINDS],
    /// Vertex colour, white when the mesh has none.
    pub vertex_color: Vec3,
    /// Vertex alpha (kept for materials that read alpha), 1 when the mesh has none.
    pub vertex_alpha: f32,
    /// Index into `Scene::materials`.
    pub material: usize,
    /// The triangle, for meshes.
    pub face: Option<Face>,
    /// The primitive id of the flat triangle the point lies on ([`NO_PRIM`] on other
    /// surfaces, which a ray leaving them may meet again): rays spawned here skip it.
    pub leaving: u32,
    /// True when the ray hit the surface's front (its outward side: the side a mesh's
    /// counter-clockwise normal, a sphere's radius, a curved shape's outward normal — a disk's
    /// given normal — or a plane's normal points to).
    pub front_face: bool,
    /// What the ray's differentials span here, when the tracer filters textures over it (filled
    /// by [`crate::texture::footprint::surface_footprint`]; `None` samples textures at the point).
    pub footprint: Option<SurfaceFootprint>,
}

fn weighted<T>(values: [T; 3], b: [f32; 3]) -> T
where
    T: Copy + std::ops::Mul<f32, Output = T> + std::ops::Add<Output = T>,
{
    values[0] * b[0] + values[1] * b[1] + values[2] * b[2]
}

impl SurfacePoint {
    /// The unit world direction of tangent-space `local` (x along the tangent, y along the
    /// bitangent B = w·(N × T)) in the plane of the shading normal; the frame is any where the
    /// point has no tangent.
    pub fn tangent_direction(&self, local: Vec2) -> Vec3 {
        let n = self.shading_normal;
        let (t, w) = match self.tangent {
            Some(t) => (t.truncate(), t.w),
            None => (n.any_orthonormal_vector(), 1.0),
        };
        let t = (t - n * n.dot(t)).normalize_or(n.any_orthonormal_vector());
        let b = if w < 0.0 { -n.cross(t) } else { n.cross(t) };
        (t * local.x + b * local.y).normalize_or(t)
    }

    /// The point shadow rays of a smoothly shaded triangle start from: the hit moved towards the
    /// curved surface the vertex normals describe (Hanika, *Ray Tracing Gems II* ch. 4). Without
    /// it, a coarse mesh lit by its interpolated normals shadows itself along the terminator in
    /// facet-shaped steps. Each vertex's tangent plane pulls the point; the pulls are blended by
    /// the barycentrics, and only a move away from the face is kept. Returns (point, error bound).
    pub fn terminator_safe_point(&self) -> (Vec3, Vec3) {
        let Some(face) = &self.face else {
            return (self.p, self.p_error);
        };
        let mut shifted = Vec3::ZERO;
        for k in 0..3 {
            // Distance the point lies below vertex k's tangent plane (zero when above it).
            let n = face.normals[k];
            let below = (face.positions[k] - self.p).dot(n).max(0.0);
            shifted += face.bary[k] * below * n;
        }
        let lift = shifted.dot(self.geometric_normal);
        if lift.is_nan() || lift <= 0.0 {
            return (self.p, self.p_error);
        }
        let q = self.p + shifted;
        (q, self.p_error + gamma(4) * q.abs())
    }
}

/// A sphere's texture coordinates at unit normal `normal`: longitude and colatitude over [0, 1].
pub fn sphere_uv(normal: Vec3) -> Vec2 {
    Vec2::new(
        0.5 + normal.z.atan2(normal.x) / std::f32::consts::TAU,
        normal.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI,
    )
}

/// The axes of an infinite plane's texture coordinates (unit, perpendicular to `normal`).
pub fn plane_axes(normal: Vec3) -> (Vec3, Vec3) {
    let tangent = normal.any_orthonormal_vector();
    (tangent, normal.cross(tangent))
}

/// A mapped normal is kept at least this cosine from the plane the viewer sees it edge-on in
/// (≈ 87°): a texel tilted past it would face away from the viewer and shade black.
pub const MAPPED_NORMAL_MIN_COS: f32 = 0.05;

/// The normal a normal map's tangent-space normal `local` gives at a point with barycentrics
/// `b` of a triangle with corner tangents `corners` and shading normal `n`:
/// normalize(T·x + B·y + N·z), T made perpendicular to N and B = w·(N × T). Where it would face
/// away from the viewer (`to_viewer`, on the side of `geometric` the ray came from), it is
/// turned towards the viewer in the plane of both until its cosine is
/// [`MAPPED_NORMAL_MIN_COS`].
fn mapped_normal(
    corners: [Vec4; 3],
    b: [f32; 3],
    n: Vec3,
    local: Vec3,
    geometric: Vec3,
    to_viewer: Vec3,
) -> Vec3 {
    let t = weighted(corners.map(|c| c.truncate()), b);
    let t = (t - n * n.dot(t)).normalize_or(n.any_orthonormal_vector());
    let w = weighted(corners.map(|c| c.w), b);
    let bitangent = if w < 0.0 { -n.cross(t) } else { n.cross(t) };
    let mapped = (t * local.x + bitangent * local.y + n * local.z).normalize_or(n);
    // The viewer's side of the surface.
    let v = if geometric.dot(to_viewer) < 0.0 {
        -to_viewer
    } else {
        to_viewer
    };
    let cos = mapped.dot(v);
    if cos >= MAPPED_NORMAL_MIN_COS {
        return mapped;
    }
    let across = (mapped - cos * v).normalize_or(geometric);
    let sin = (1.0 - MAPPED_NORMAL_MIN_COS * MAPPED_NORMAL_MIN_COS).sqrt();
    (sin * across + MAPPED_NORMAL_MIN_COS * v).normalize_or(n)
}

/// True when `material` samples a texture (only then are texture coordinates worth computing).
fn textured(scene: &Scene, material: usize) -> bool {
    let m = &scene.materials[material];
    m.base_color_texture.is_some() || m.gltf().is_some_and(|g| g.emissive_texture.is_some())
}

/// The shading point at barycentrics `b` of triangle `triangle` of `mesh`, which lies in world
/// space, or in the object space of `instance`. An instanced point is computed in object space
/// and moved to world space with its error bound carried through the transform; its normals go
/// through the inverse transpose (the geometric one in f64).
fn triangle_point(
    scene: &Scene,
    mesh: &Mesh,
    (triangle, b): (usize, [f32; 3]),
    instance: Option<&Instance>,
    ray_dir: Vec3,
) -> SurfacePoint {
    let idx = mesh.triangles[triangle].map(|i| i as usize);
    let object = idx.map(|i| mesh.positions[i]);
    let mut p = weighted(object, b);
    let mut p_error =
        gamma(7) * ((object[0] * b[0]).abs() + (object[1] * b[1]).abs() + (object[2] * b[2]).abs());
    let [p0, p1, p2] = object;
    // In f64, where the edge differences and their products are (nearly) exact: the f32
    // cross product of a sliver's long edges can point well off the true normal, and the
    // spawned rays' offset relies on it.
    let (q0, q1, q2) = (p0.as_dvec3(), p1.as_dvec3(), p2.as_dvec3());
    let mut normal = (q1 - q0).cross(q2 - q0);
    let mut positions = object;
    let mut normals = mesh.normals.as_ref().map(|n| idx.map(|i| n[i]));
    let mut tangents = mesh.tangents.as_ref().map(|t| t[triangle]);
    if let Some(instance) = instance {
        let world = instance.world_from_object;
        let linear = Mat3::from_mat4(world);
        (p, p_error) = transform_point_with_error(&linear, world.w_axis.truncate(), p, p_error);
        positions = object.map(|v| instance.point(v));
        normal = linear.as_dmat3().inverse().transpose() * normal;
        let normal_matrix = instance.normal_matrix();
        normals = normals.map(|n| n.map(|v| (normal_matrix * v).normalize_or_zero()));
        // Tangents move with the surface; a mirroring instance turns the bitangent's side.
        let handedness = if instance.mirrors() { -1.0 } else { 1.0 };
        tangents = tangents.map(|t| t.map(|c| (linear * c.truncate()).extend(c.w * handedness)));
    }
    let geometric_normal = normal.normalize_or(glam::DVec3::Z).as_vec3();
    let normals = normals.unwrap_or([geometric_normal; 3]);
    let shading_normal = weighted(normals, b).normalize_or(geometric_normal);
    let mut map_uvs = [None; MAP_KINDS];
    for (slot, uv) in map_uvs.iter_mut().zip(&mesh.map_texcoords) {
        *slot = Some(weighted(idx.map(|i| uv[i]), b));
    }
    let material = scene.materials[mesh.material].gltf();
    let at = MapCoordinates {
        uvs: &map_uvs,
        changes: None,
    };
    let map_normal = |normal_map: Option<(Map, f32)>| {
        let local = tangent_space_normal(&scene.textures, normal_map, at);
        match (local, tangents) {
            (Some(local), Some(corners)) => mapped_normal(
                corners,
                b,
                shading_normal,
                local,
                geometric_normal,
                -ray_dir.normalize_or(Vec3::Z),
            ),
            _ => shading_normal,
        }
    };
    let coat_normal = map_normal(material.and_then(|m| m.maps.clearcoat_normal));
    let shading_normal = map_normal(material.and_then(|m| m.maps.normal));
    SurfacePoint {
        p,
        p_error,
        geometric_normal,
        shading_normal,
        coat_normal,
        tangent: tangents.map(|corners| {
            weighted(corners.map(|c| c.truncate()), b).extend(weighted(corners.map(|c| c.w), b))
        }),
        uv: mesh
            .texcoords
            .as_ref()
            .map(|uv| weighted(idx.map(|i| uv[i]), b)),
        emissive_uv: mesh
            .emissive_texcoords
            .as_ref()
            .map(|uv| weighted(idx.map(|i| uv[i]), b)),
        map_uvs,
        vertex_color: mesh
            .colors
            .as_ref()
            .map_or(Vec3::ONE, |c| weighted(idx.map(|i| c[i]), b)),
        vertex_alpha: mesh
            .alphas
            .as_ref()
            .map_or(1.0, |a| weighted(idx.map(|i| a[i]), b)),
        material: mesh.material,
        face: Some(Face {
            positions,
            normals,
            bary: b,
        }),
        leaving: NO_PRIM,
        front_face: true,
        footprint: None,
    }
}

/// The hit point of `ray` at `hit.t`, in f64.
fn hit_point_f64(ray: &Ray, hit: &Hit) -> DVec3 {
    ray.origin.as_dvec3() + f64::from(hit.t) * ray.dir.as_dvec3()
}

/// The shading point of a point (with its error bound) on an exact surface — a sphere, a curved
/// shape, a CSG solid, a plane — of unit normal `normal`, its texture coordinates from `uv`.
fn exact_point(
    scene: &Scene,
    (p, p_error): (Vec3, Vec3),
    normal: Vec3,
    uv: impl FnOnce() -> Vec2,
    material: usize,
) -> SurfacePoint {
    let uv = textured(scene, material).then(uv);
    SurfacePoint {
        p,
        p_error,
        geometric_normal: normal,
        shading_normal: normal,
        coat_normal: normal,
        tangent: None,
        uv,
        emissive_uv: uv,
        map_uvs: [None; MAP_KINDS],
        vertex_color: Vec3::ONE,
        vertex_alpha: 1.0,
        material,
        face: None,
        leaving: NO_PRIM,
        front_face: true,
        footprint: None,
    }
}

/// The shading point of a hit on a curved shape or a CSG leaf, of the world or of an instance:
/// projected onto the exact surface in f64, so that its error is the rounding to f32 and of the
/// shape's own f32 numbers (and of the instance's transform), not t's.
fn analytic_point(scene: &Scene, prim: PrimRef, ray: &Ray, hit: &Hit) -> SurfacePoint {
    let dir = ray.dir.as_dvec3();
    let Some((point, material, instance)) =
        scene.analytic_surface(prim, hit_point_f64(ray, hit), Some(dir))
    else {
        // Not reached: the other primitive kinds have arms of their own.
        return exact_point(
            scene,
            (ray.at(hit.t), Vec3::ZERO),
            -ray.dir,
            || Vec2::ZERO,
            0,
        );
    };
    let p = point.p.as_vec3();
    // The shape's own magnitude, the normal to fall back on, and the rounding steps.
    let (size, fallback, steps) = match (scene.curved_of(prim), scene.csg_of(prim)) {
        (Some((c, _)), _) if instance.is_none() => (c.shape.origin.abs(), c.shape.axes[1], 5),
        (Some((c, _)), _) => (box_magnitude(c.shape.bounds()), c.shape.axes[1], 5),
        (None, Some((c, _, _))) => (box_magnitude(c.csg.bounds()), Vec3::Z, 8),
        (None, None) => (Vec3::ZERO, Vec3::Z, 8),
    };
    let p_error = match instance {
        None => gamma(steps) * (p.abs() + size),
        // Moved by the transform: its rounding on the object point's size, and the result's.
        Some(i) => {
            let linear = Mat3::from_mat4(i.world_from_object);
            let abs = Mat3::from_cols(
                linear.x_axis.abs(),
                linear.y_axis.abs(),
                linear.z_axis.abs(),
            );
            let moved = abs * size + i.world_from_object.w_axis.truncate().abs();
            gamma(steps + 6) * (p.abs() + moved)
        }
    };
    let normal = point.normal.as_vec3().normalize_or(fallback);
    let uv = || point.uv.as_vec2();
    exact_point(scene, (p, p_error), normal, uv, material)
}

/// The largest coordinate magnitudes of the box (min, max), per axis.
fn box_magnitude((lo, hi): (Vec3, Vec3)) -> Vec3 {
    lo.abs().max(hi.abs())
}

/// Completes a preliminary hit of `ray` into a shading point.
pub fn surface_point(scene: &Scene, accel: &impl Visibility, ray: &Ray, hit: &Hit) -> SurfacePoint {
    let prim = accel.prim_ref(hit.prim);
    let mut sp = match prim {
        PrimRef::Triangle { mesh, triangle } => triangle_point(
            scene,
            &scene.meshes[mesh],
            (triangle, hit.bary),
            None,
            ray.dir,
        ),
        PrimRef::Instanced {
            instance,
            mesh,
            triangle,
        } => {
            let instance = &scene.instances[instance];
            let mesh = &scene.prototypes[instance.prototype].meshes[mesh];
            triangle_point(scene, mesh, (triangle, hit.bary), Some(instance), ray.dir)
        }
        PrimRef::Sphere(i) => {
            let s = &scene.spheres[i];
            let raw = ray.at(hit.t) - s.center;
            let normal = raw.normalize_or(Vec3::Z);
            // Re-project onto the sphere: the error then no longer depends on t's error.
            let offset = normal * s.radius;
            let p = s.center + offset;
            let p_error = gamma(5) * (offset.abs() + s.center.abs());
            exact_point(
                scene,
                (p, p_error),
                normal,
                || sphere_uv(normal),
                s.material,
            )
        }
        prim @ (PrimRef::Curved(_)
        | PrimRef::InstancedCurved { .. }
        | PrimRef::Csg { .. }
        | PrimRef::InstancedCsg { .. }) => analytic_point(scene, prim, ray, hit),
        PrimRef::Plane(i) => {
            let plane = &scene.planes[i];
            let raw = ray.at(hit.t);
            let p = raw - (raw - plane.point).dot(plane.normal) * plane.normal;
            let p_error = gamma(6) * (p.abs() + plane.point.abs());
            let uv = || {
                let (tangent, bitangent) = plane_axes(plane.normal);
                let rel = p - plane.point;
                Vec2::new(rel.dot(tangent), rel.dot(bitangent))
            };
            exact_point(scene, (p, p_error), plane.normal, uv, plane.material)
        }
    };
    if let PrimRef::Triangle { .. } | PrimRef::Instanced { .. } = prim {
        sp.leaving = hit.prim;
    }
    // Two-sided shading: both normals face the side the ray came from.
    if sp.geometric_normal.dot(ray.dir) > 0.0 {
        sp.front_face = false;
        sp.geometric_normal = -sp.geometric_normal;
        sp.shading_normal = -sp.shading_normal;
        sp.coat_normal = -sp.coat_normal;
        if let Some(face) = &mut sp.face {
            face.normals = face.normals.map(|n| -n);
        }
    }
    if sp.shading_normal.dot(sp.geometric_normal) < 0.0 {
        // An interpolated normal on the wrong side would light the back: use the face's.
        sp.shading_normal = sp.geometric_normal;
    }
    if sp.coat_normal.dot(sp.geometric_normal) < 0.0 {
        sp.coat_normal = sp.geometric_normal;
    }
    sp
}

//! The acceleration structure and the only code that talks to obvhs: a CWBVH over the scene's
//! triangles and spheres (infinite planes are tested beside it), with closest-hit and any-hit
//! queries that use raio's own robust primitive and node tests.

mod node;
pub mod sphere;
pub mod triangle;

use std::time::{Duration, Instant};

use glam::{UVec2, Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::cwbvh::CwBvh;
use obvhs::{BvhBuildParams, traverse};

use crate::ray::Ray;
use crate::scene::Scene;
use node::{NodeRay, intersect_node};
use sphere::intersect_sphere;
use triangle::{ShearedRay, intersect_triangle};

/// The obvhs build presets, from fastest build to fastest traversal.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BuildPreset {
    /// PLOC with the smallest search radius, no reinsertion.
    Fastest,
    /// PLOC, minimal search, a little reinsertion.
    VeryFast,
    /// PLOC, low search radius.
    Fast,
    /// obvhs's "about Embree's build time, faster traversal" preset.
    #[default]
    Medium,
    /// Spatial pre-splits, wide search.
    Slow,
    /// Spatial pre-splits, full reinsertion.
    VerySlow,
}

impl BuildPreset {
    /// All presets, fastest build first.
    pub const ALL: [BuildPreset; 6] = [
        BuildPreset::Fastest,
        BuildPreset::VeryFast,
        BuildPreset::Fast,
        BuildPreset::Medium,
        BuildPreset::Slow,
        BuildPreset::VerySlow,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            BuildPreset::Fastest => "fastest",
            BuildPreset::VeryFast => "very-fast",
            BuildPreset::Fast => "fast",
            BuildPreset::Medium => "medium",
            BuildPreset::Slow => "slow",
            BuildPreset::VerySlow => "very-slow",
        }
    }

    /// The preset of a command-line name.
    pub fn from_name(name: &str) -> Option<BuildPreset> {
        BuildPreset::ALL.into_iter().find(|p| p.name() == name)
    }

    fn params(self) -> BvhBuildParams {
        match self {
            BuildPreset::Fastest => BvhBuildParams::fastest_build(),
            BuildPreset::VeryFast => BvhBuildParams::very_fast_build(),
            BuildPreset::Fast => BvhBuildParams::fast_build(),
            BuildPreset::Medium => BvhBuildParams::medium_build(),
            BuildPreset::Slow => BvhBuildParams::slow_build(),
            BuildPreset::VerySlow => BvhBuildParams::very_slow_build(),
        }
    }
}

/// What a primitive id refers to in the scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PrimRef {
    /// Triangle `triangle` of mesh `mesh`.
    Triangle { mesh: usize, triangle: usize },
    /// `Scene::spheres[i]`.
    Sphere(usize),
    /// `Scene::planes[i]`.
    Plane(usize),
}

/// A preliminary hit: enough to pick the closest one; the surface is computed later.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter.
    pub t: f32,
    /// Primitive id (triangles first, in mesh order, then spheres, then planes).
    pub prim: u32,
    /// Barycentric weights of a triangle's vertices 0, 1, 2 (zero for other primitives).
    pub bary: [f32; 3],
}

#[derive(Clone, Copy, Debug)]
enum Shape {
    Triangle([Vec3; 3]),
    Sphere { center: Vec3, radius: f32 },
}

#[derive(Clone, Copy, Debug)]
struct Primitive {
    shape: Shape,
    id: u32,
}

#[derive(Clone, Copy, Debug)]
struct InfinitePlane {
    point: Vec3,
    normal: Vec3,
    id: u32,
}

/// The BVH and the primitives it indexes, in BVH order.
pub struct Accel {
    bvh: Option<CwBvh>,
    primitives: Vec<Primitive>,
    planes: Vec<InfinitePlane>,
    mesh_first_id: Vec<u32>,
    triangle_count: u32,
    sphere_count: u32,
    preset: BuildPreset,
    build_time: Duration,
}

/// Ray parameter window of a query, and the ray prepared for both tests (the sheared ray also
/// carries the plain origin and direction, for spheres and planes).
struct Query {
    sheared: ShearedRay,
    node_ray: NodeRay,
    t_min: f32,
    t_max: f32,
}

impl Query {
    fn new(ray: &Ray) -> Option<Query> {
        ray.is_valid().then(|| Query {
            sheared: ShearedRay::new(ray.origin, ray.dir),
            node_ray: NodeRay::new(ray.origin.into(), ray.dir.into(), ray.t_min.max(0.0)),
            // Nothing behind the origin is ever hit, whatever the interval says.
            t_min: ray.t_min.max(0.0),
            t_max: ray.t_max,
        })
    }

    #[inline]
    fn primitive(&self, prim: &Primitive) -> Option<(f32, [f32; 3])> {
        match prim.shape {
            Shape::Triangle(p) => {
                intersect_triangle(&self.sheared, &p, self.t_min, self.t_max).map(|h| (h.t, h.bary))
            }
            Shape::Sphere { center, radius } => intersect_sphere(
                self.sheared.origin,
                self.sheared.dir,
                center,
                radius,
                self.t_min,
                self.t_max,
            )
            .map(|t| (t, [0.0; 3])),
        }
    }

    fn plane(&self, plane: &InfinitePlane) -> Option<f32> {
        let denom = self.sheared.dir.dot(plane.normal);
        let t = (plane.point - self.sheared.origin).dot(plane.normal) / denom;
        (t > self.t_min && t < self.t_max).then_some(t)
    }
}

impl Accel {
    /// Builds the BVH over the scene's geometry with the given preset.
    pub fn build(scene: &Scene, preset: BuildPreset) -> Accel {
        let start = Instant::now();
        let mut shapes = Vec::with_capacity(scene.triangle_count() + scene.spheres.len());
        let mut mesh_first_id = Vec::with_capacity(scene.meshes.len());
        for mesh in &scene.meshes {
            mesh_first_id.push(shapes.len() as u32);
            shapes.extend(
                mesh.triangles
                    .iter()
                    .map(|t| Shape::Triangle(t.map(|i| mesh.positions[i as usize]))),
            );
        }
        let triangle_count = shapes.len() as u32;
        shapes.extend(scene.spheres.iter().map(|s| Shape::Sphere {
            center: s.center,
            radius: s.radius,
        }));
        let aabbs: Vec<Aabb> = shapes.iter().map(shape_bounds).collect();
        let (bvh, primitives) = if aabbs.is_empty() {
            (None, Vec::new())
        } else {
            let bvh = build_cwbvh(&aabbs, preset.params());
            let primitives = bvh
                .primitive_indices
                .iter()
                .map(|&i| Primitive {
                    shape: shapes[i as usize],
                    id: i,
                })
                .collect();
            (Some(bvh), primitives)
        };
        let first_plane = shapes.len() as u32;
        let planes = scene
            .planes
            .iter()
            .enumerate()
            .map(|(i, p)| InfinitePlane {
                point: p.point,
                normal: p.normal,
                id: first_plane + i as u32,
            })
            .collect();
        Accel {
            bvh,
            primitives,
            planes,
            mesh_first_id,
            triangle_count,
            sphere_count: scene.spheres.len() as u32,
            preset,
            build_time: start.elapsed(),
        }
    }

    /// The preset the BVH was built with.
    pub fn preset(&self) -> BuildPreset {
        self.preset
    }

    /// Wall time of the build, including the primitive bounds.
    pub fn build_time(&self) -> Duration {
        self.build_time
    }

    /// Number of BVH nodes (eight-wide).
    pub fn node_count(&self) -> usize {
        self.bvh.as_ref().map_or(0, |b| b.nodes.len())
    }

    /// What a primitive id refers to.
    pub fn prim_ref(&self, prim: u32) -> PrimRef {
        if prim < self.triangle_count {
            let mesh = self.mesh_first_id.partition_point(|&first| first <= prim) - 1;
            PrimRef::Triangle {
                mesh,
                triangle: (prim - self.mesh_first_id[mesh]) as usize,
            }
        } else if prim < self.triangle_count + self.sphere_count {
            PrimRef::Sphere((prim - self.triangle_count) as usize)
        } else {
            PrimRef::Plane((prim - self.triangle_count - self.sphere_count) as usize)
        }
    }

    /// The closest hit in (t_min, t_max); ties go to the lower primitive id, so the answer does
    /// not depend on traversal order. Invalid rays (NaN, zero direction) miss.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let query = Query::new(ray)?;
        let mut best = Hit {
            t: f32::INFINITY,
            prim: u32::MAX,
            bary: [0.0; 3],
        };
        let mut consider = |t: f32, prim: u32, bary: [f32; 3]| {
            if t < best.t || (t == best.t && prim < best.prim) {
                best = Hit { t, prim, bary };
            }
        };
        if let Some(bvh) = &self.bvh {
            let mut state = bvh.new_traversal(Vec3A::from(ray.dir));
            let mut node;
            let mut t_bound = ray.t_max;
            traverse!(
                bvh,
                node,
                state,
                intersect_node(node, &query.node_ray, t_bound, state.oct_inv4),
                {
                    let prim = &self.primitives[state.primitive_id as usize];
                    if let Some((t, bary)) = query.primitive(prim) {
                        consider(t, prim.id, bary);
                        t_bound = t_bound.min(t);
                    }
                }
            );
        }
        for plane in &self.planes {
            if let Some(t) = query.plane(plane) {
                consider(t, plane.id, [0.0; 3]);
            }
        }
        (best.prim != u32::MAX).then_some(best)
    }

    /// True when anything lies on the ray in (t_min, t_max) (shadow rays).
    pub fn occluded(&self, ray: &Ray) -> bool {
        let Some(query) = Query::new(ray) else {
            return false;
        };
        if self.planes.iter().any(|p| query.plane(p).is_some()) {
            return true;
        }
        let Some(bvh) = &self.bvh else {
            return false;
        };
        let mut state = bvh.new_traversal(Vec3A::from(ray.dir));
        let mut node;
        let mut hit = false;
        traverse!(
            bvh,
            node,
            state,
            intersect_node(node, &query.node_ray, ray.t_max, state.oct_inv4),
            {
                if query
                    .primitive(&self.primitives[state.primitive_id as usize])
                    .is_some()
                {
                    hit = true;
                    break;
                }
            }
        );
        hit
    }
}

fn shape_bounds(shape: &Shape) -> Aabb {
    match *shape {
        Shape::Triangle([a, b, c]) => {
            let min = a.min(b).min(c);
            let max = a.max(b).max(c);
            Aabb::new(min.into(), max.into())
        }
        Shape::Sphere { center, radius } => {
            let r = Vec3::splat(radius);
            Aabb::new((center - r).into(), (center + r).into())
        }
    }
}

fn build_cwbvh(aabbs: &[Aabb], params: BvhBuildParams) -> CwBvh {
    let mut core_time = Duration::ZERO;
    obvhs::cwbvh::builder::build_cwbvh(aabbs, params, &mut core_time)
}

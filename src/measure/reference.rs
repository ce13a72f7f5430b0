//! The f64 reference: the scene's own primitives intersected by brute force in double precision,
//! independent of obvhs and of every f32 rounding, to measure the error of the f32 BVH path.
//!
//! No BVH: primitives are tested in id order. The only shortcut is a double-precision box around
//! each run of 32 consecutive primitives (and around each group of 32 runs), padded by 1e-9
//! relative, far beyond its rounding; a run whose box the ray misses is skipped. Meshes come in
//! spatially coherent order, so the knot's million triangles cost a few thousand box tests per
//! ray instead of a million triangle tests. Curved shapes (cylinders, cones, disks, tori) are
//! already f64 in the BVH path: the reference calls the same code
//! ([`CurvedShape::intersect_f64`]) on the exact f64 ray.

use std::sync::Arc;

use glam::{DAffine3, DVec3};

use crate::accel::triangle::intersect_triangle_f64;
use crate::geometry::bounds::box_corners_f64;
use crate::geometry::csg::Csg;
use crate::geometry::curved::CurvedShape;
use crate::geometry::ray::Ray;
use crate::integrator::visibility::Visibility;
use crate::scene::alpha::Cutout;
use crate::scene::{Hit, PrimNumbering, PrimRef};
use crate::scene::{Instance, Scene};

/// Primitives per run, the unit of the first box level.
const RUN: usize = 32;
/// Runs per group, the unit of the second box level.
const GROUP: usize = 32;
/// Relative growth of every box, far beyond the f64 rounding of the slab test.
const BOX_MARGIN: f64 = 1e-9;

#[derive(Clone, Debug)]
// `Curved` is large for a Bézier piece (its 16 control points).
#[allow(clippy::large_enum_variant)]
enum Shape {
    Triangle([DVec3; 3]),
    Sphere {
        center: DVec3,
        radius: f64,
    },
    Curved(CurvedShape),
    /// A leaf of a CSG solid: its hits are the solid's hits on that leaf's surface.
    CsgLeaf(Arc<Csg>, u32),
    /// An instance's curved shape or CSG leaf: its object-space shape, met by the ray moved
    /// into object space (the same parameters), and its world box.
    Placed(Box<Placed>),
}

/// A shape of an instance's prototype, in its object space.
#[derive(Clone, Debug)]
struct Placed {
    object_from_world: DAffine3,
    world_bounds: Bounds64,
    shape: Shape,
}

impl Placed {
    /// `shape` (object space) placed by `world_from_object`.
    fn shape(world_from_object: DAffine3, shape: Shape) -> Shape {
        let object = Bounds64::of(&shape);
        let mut world_bounds = Bounds64::EMPTY;
        for corner in box_corners_f64(object.min, object.max) {
            let p = world_from_object.transform_point3(corner);
            world_bounds = world_bounds.union(Bounds64 { min: p, max: p });
        }
        Shape::Placed(Box::new(Placed {
            object_from_world: world_from_object.inverse(),
            world_bounds,
            shape,
        }))
    }
}

#[derive(Clone, Copy, Debug)]
struct Bounds64 {
    min: DVec3,
    max: DVec3,
}

impl Bounds64 {
    const EMPTY: Bounds64 = Bounds64 {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    fn of(shape: &Shape) -> Bounds64 {
        match *shape {
            Shape::Placed(ref placed) => placed.world_bounds,
            Shape::CsgLeaf(ref csg, _) => {
                let (min, max) = csg.bounds();
                Bounds64 {
                    min: min.as_dvec3(),
                    max: max.as_dvec3(),
                }
            }
            Shape::Triangle([a, b, c]) => Bounds64 {
                min: a.min(b).min(c),
                max: a.max(b).max(c),
            },
            Shape::Sphere { center, radius } => Bounds64 {
                min: center - DVec3::splat(radius),
                max: center + DVec3::splat(radius),
            },
            Shape::Curved(shape) => {
                let (min, max) = shape.bounds();
                Bounds64 {
                    min: min.as_dvec3(),
                    max: max.as_dvec3(),
                }
            }
        }
    }

    fn union(self, other: Bounds64) -> Bounds64 {
        Bounds64 {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    fn padded(self) -> Bounds64 {
        let pad = BOX_MARGIN * ((self.max - self.min) + self.min.abs().max(self.max.abs()))
            + DVec3::splat(f64::MIN_POSITIVE);
        Bounds64 {
            min: self.min - pad,
            max: self.max + pad,
        }
    }

    /// True when the ray's segment (t_min, t_max) meets the box.
    fn entered(&self, ray: &Ray64, t_max: f64) -> bool {
        let mut near = ray.t_min;
        let mut far = t_max;
        for k in 0..3 {
            let (o, d) = (ray.origin[k], ray.dir[k]);
            if d == 0.0 {
                if o < self.min[k] || o > self.max[k] {
                    return false;
                }
                continue;
            }
            let a = (self.min[k] - o) / d;
            let b = (self.max[k] - o) / d;
            near = near.max(a.min(b));
            far = far.min(a.max(b));
        }
        near <= far
    }
}

/// The f32 ray, converted exactly to f64.
struct Ray64 {
    origin: DVec3,
    dir: DVec3,
    t_min: f64,
    t_max: f64,
}

impl Ray64 {
    fn new(ray: &Ray) -> Option<Ray64> {
        ray.is_valid().then(|| Ray64 {
            origin: ray.origin.as_dvec3(),
            dir: ray.dir.as_dvec3(),
            t_min: f64::from(ray.t_min).max(0.0),
            t_max: f64::from(ray.t_max),
        })
    }
}

/// A reference hit, in double precision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceHit {
    /// Ray parameter.
    pub t: f64,
    /// Primitive id, numbered as [`crate::accel::Accel`] numbers them.
    pub prim: u32,
    /// Barycentric weights of a triangle's vertices (zero for other primitives).
    pub bary: [f64; 3],
}

/// The scene's primitives in f64, in primitive-id order, with the boxes of their runs.
pub struct Reference {
    shapes: Vec<Shape>,
    run_bounds: Vec<Bounds64>,
    group_bounds: Vec<Bounds64>,
    planes: Vec<(DVec3, DVec3)>,
    numbering: PrimNumbering,
    /// The triangles of MASK materials, whose cut-out points are not there.
    cutout: Option<Cutout>,
}

/// The smallest t of the f64 ray/sphere intersection in (t_min, t_max), in the stable form
/// (discriminant from the closest approach, smaller root from c/q).
fn intersect_sphere_f64(ray: &Ray64, center: DVec3, radius: f64, t_max: f64) -> Option<f64> {
    let f = ray.origin - center;
    let a = ray.dir.length_squared();
    let b_half = -f.dot(ray.dir);
    let closest = f + (b_half / a) * ray.dir;
    let r2 = radius * radius;
    let discriminant = a * (r2 - closest.length_squared());
    if discriminant.is_nan() || discriminant < 0.0 {
        return None;
    }
    let c = f.length_squared() - r2;
    let q = b_half + b_half.signum() * discriminant.sqrt();
    let (t0, t1) = if q == 0.0 {
        (b_half / a, b_half / a)
    } else {
        let (x, y) = (c / q, q / a);
        (x.min(y), x.max(y))
    };
    [t0, t1].into_iter().find(|&t| t > ray.t_min && t < t_max)
}

/// The hit of `shape` in (t_min, t_max) of `ray`, with a triangle's barycentrics.
fn hit_f64(shape: &Shape, ray: &Ray64, t_max: f64) -> Option<(f64, [f64; 3])> {
    match *shape {
        Shape::CsgLeaf(ref csg, leaf) => csg
            .intersect_f64(ray.origin, ray.dir, ray.t_min, t_max)
            .filter(|&(_, hit)| hit == leaf)
            .map(|(t, _)| (t, [0.0; 3])),
        Shape::Triangle(p) => intersect_triangle_f64(ray.origin, ray.dir, &p, ray.t_min, t_max),
        Shape::Sphere { center, radius } => {
            intersect_sphere_f64(ray, center, radius, t_max).map(|t| (t, [0.0; 3]))
        }
        Shape::Curved(shape) => shape
            .intersect_f64(ray.origin, ray.dir, ray.t_min, t_max)
            .map(|t| (t, [0.0; 3])),
        Shape::Placed(ref placed) => {
            let m = &placed.object_from_world;
            let object = Ray64 {
                origin: m.transform_point3(ray.origin),
                dir: m.transform_vector3(ray.dir),
                ..*ray
            };
            hit_f64(&placed.shape, &object, t_max)
        }
    }
}

/// An instance's curved shapes and CSG leaves, in id order, placed.
fn placed_shapes<'a>(scene: &'a Scene, instance: &Instance) -> impl Iterator<Item = Shape> + 'a {
    let prototype = &scene.prototypes[instance.prototype];
    let world = DAffine3::from_mat4(instance.world_from_object.as_dmat4());
    let curved = prototype.curved.iter().map(|c| Shape::Curved(c.shape));
    let leaves = prototype.csg.iter().flat_map(|c| {
        (0..c.csg.solids.len() as u32).map(|leaf| Shape::CsgLeaf(Arc::clone(&c.csg), leaf))
    });
    curved
        .chain(leaves)
        .map(move |shape| Placed::shape(world, shape))
}

impl Reference {
    /// Converts the scene's triangles, spheres, curved shapes and planes to f64.
    pub fn new(scene: &Scene) -> Reference {
        let mut shapes =
            Vec::with_capacity(scene.triangle_count() + scene.spheres.len() + scene.curved.len());
        for mesh in &scene.meshes {
            shapes.extend(
                mesh.triangles
                    .iter()
                    .map(|t| Shape::Triangle(t.map(|i| mesh.positions[i as usize].as_dvec3()))),
            );
        }
        shapes.extend(scene.spheres.iter().map(|s| Shape::Sphere {
            center: s.center.as_dvec3(),
            radius: f64::from(s.radius),
        }));
        shapes.extend(scene.curved.iter().map(|c| Shape::Curved(c.shape)));
        for c in &scene.csg {
            let leaves = 0..c.csg.solids.len() as u32;
            shapes.extend(leaves.map(|leaf| Shape::CsgLeaf(Arc::clone(&c.csg), leaf)));
        }
        for (k, instance) in scene.instances.iter().enumerate() {
            for (m, mesh) in scene.prototypes[instance.prototype]
                .meshes
                .iter()
                .enumerate()
            {
                shapes.extend((0..mesh.triangles.len()).filter_map(|t| {
                    let prim = PrimRef::Instanced {
                        instance: k,
                        mesh: m,
                        triangle: t,
                    };
                    scene.triangle_corners_f64(prim).map(Shape::Triangle)
                }));
            }
            shapes.extend(placed_shapes(scene, instance));
        }
        let run_bounds: Vec<Bounds64> = shapes
            .chunks(RUN)
            .map(|run| {
                run.iter()
                    .map(Bounds64::of)
                    .fold(Bounds64::EMPTY, Bounds64::union)
                    .padded()
            })
            .collect();
        let group_bounds = run_bounds
            .chunks(GROUP)
            .map(|g| g.iter().copied().fold(Bounds64::EMPTY, Bounds64::union))
            .collect();
        Reference {
            shapes,
            run_bounds,
            group_bounds,
            planes: scene
                .planes
                .iter()
                .map(|p| (p.point.as_dvec3(), p.normal.as_dvec3()))
                .collect(),
            numbering: PrimNumbering::new(scene),
            cutout: Cutout::new(scene, &PrimNumbering::new(scene)),
        }
    }

    /// The hit of primitive `id` in (t_min, t_max), unless it falls on a cut-out texel.
    fn shape_hit(&self, id: usize, ray: &Ray64, t_max: f64) -> Option<(f64, [f64; 3])> {
        let hit = self.surface_hit(id, ray, t_max)?;
        let cut = self.cutout.as_ref().is_some_and(|c| {
            c.is_flagged(id as u32) && c.cuts_out(id as u32, hit.1.map(|b| b as f32))
        });
        (!cut).then_some(hit)
    }

    fn surface_hit(&self, id: usize, ray: &Ray64, t_max: f64) -> Option<(f64, [f64; 3])> {
        hit_f64(&self.shapes[id], ray, t_max)
    }

    fn plane_hit(&self, i: usize, ray: &Ray64, t_max: f64) -> Option<f64> {
        let (point, normal) = self.planes[i];
        let t = (point - ray.origin).dot(normal) / ray.dir.dot(normal);
        (t > ray.t_min && t < t_max).then_some(t)
    }

    /// Calls `visit(id, t_max)` for every primitive whose boxes the ray enters before `t_max`;
    /// `visit` may lower `t_max` (a closer hit) and returns true to stop.
    fn visit_candidates(
        &self,
        ray: &Ray64,
        mut t_max: f64,
        mut visit: impl FnMut(usize, &mut f64) -> bool,
    ) {
        for (g, group) in self.group_bounds.iter().enumerate() {
            if !group.entered(ray, t_max) {
                continue;
            }
            for r in g * GROUP..((g + 1) * GROUP).min(self.run_bounds.len()) {
                if !self.run_bounds[r].entered(ray, t_max) {
                    continue;
                }
                for id in r * RUN..((r + 1) * RUN).min(self.shapes.len()) {
                    if visit(id, &mut t_max) {
                        return;
                    }
                }
            }
        }
    }

    /// The closest hit in (max(t_min, 0), t_max); ties go to the lower primitive id. Invalid
    /// rays miss.
    pub fn closest(&self, ray: &Ray) -> Option<ReferenceHit> {
        let ray = Ray64::new(ray)?;
        let mut best = None;
        self.visit_candidates(&ray, ray.t_max, |id, t_max| {
            // Ids rise, so a later hit at the same t never wins the tie: the open bound drops it.
            if let Some((t, bary)) = self.shape_hit(id, &ray, *t_max) {
                best = Some(ReferenceHit {
                    t,
                    prim: id as u32,
                    bary,
                });
                *t_max = t;
            }
            false
        });
        let first_plane = self.shapes.len() as u32;
        for i in 0..self.planes.len() {
            let t_max = best.map_or(ray.t_max, |h: ReferenceHit| h.t);
            if let Some(t) = self.plane_hit(i, &ray, t_max) {
                best = Some(ReferenceHit {
                    t,
                    prim: first_plane + i as u32,
                    bary: [0.0; 3],
                });
            }
        }
        best
    }

    /// True when any primitive lies on the ray in (max(t_min, 0), t_max).
    pub fn any_hit(&self, ray: &Ray) -> bool {
        let Some(ray) = Ray64::new(ray) else {
            return false;
        };
        if (0..self.planes.len()).any(|i| self.plane_hit(i, &ray, ray.t_max).is_some()) {
            return true;
        }
        let mut hit = false;
        self.visit_candidates(&ray, ray.t_max, |id, t_max| {
            hit = self.shape_hit(id, &ray, *t_max).is_some();
            hit
        });
        hit
    }
}

impl Visibility for Reference {
    fn intersect(&self, ray: &Ray) -> Option<Hit> {
        self.closest(ray).map(|h| Hit {
            t: h.t as f32,
            prim: h.prim,
            bary: h.bary.map(|b| b as f32),
        })
    }

    fn occluded(&self, ray: &Ray) -> bool {
        self.any_hit(ray)
    }

    fn prim_ref(&self, prim: u32) -> PrimRef {
        self.numbering.prim_ref(prim)
    }
}

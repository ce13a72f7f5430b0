//! What the path integrator lights a point with, as one list of emitters (chosen by a light tree
//! or by power, [`crate::integrator::path::light_choice`]): the
//! punctual lights (point, spot, directional: deltas), area lights (rectangles, disks, spheres,
//! sampled uniformly by area), the triangles of emissive materials (glTF's and TOML's, in the
//! scene's meshes and in every instance's prototype meshes, placed by its transform), and the environment
//! (its map importance-sampled, a uniform one over the sphere). Each draw gives a direction,
//! the radiance arriving along it and its density per solid angle, so that next-event
//! estimation and BSDF sampling can be weighed against each other (multiple importance
//! sampling).
//!
//! Units: a punctual light's radiant intensity is π·I_p (I_p as the lecture's model reads it, so
//! glTF's candela and lux come back exactly); an area light of `Radiance` emission shines its
//! radiance from its front (a sphere outwards), one of `Spread` emission (POV-Ray's) spreads π·I_p
//! over its area, each point an isotropic emitter.

mod estimate;

use std::collections::HashMap;
use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use crate::geometry::bounds::Bounds;
use crate::geometry::ray::Ray;
use crate::integrator::path::light_choice::{LightChoice, LightSampler};
use crate::light::area::{AreaLight, AreaShape, Emission};
use crate::light::area_tree::AreaTree;
use crate::light::cone::EmissionBounds;
use crate::light::environment::{Environment, EnvironmentRadiance};
use crate::light::power::PowerTable;
use crate::light::{Light, LightKind};
use crate::material::bsdf::luminance;
use crate::material::textures;
use crate::scene::PrimNumbering;
use crate::scene::PrimRef;
use crate::scene::{Instance, Mesh, Scene};
use estimate::{area_box, emission_bounds, mean_emission};

/// One emitter of the list.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Emitter {
    /// `scene.lights[i]`, a point, spot or directional light.
    Punctual(usize),
    /// `scene.lights[i]`, an area light.
    Area(usize),
    /// Triangle `triangle` of a mesh (`source`), of world-space `area`.
    Triangle {
        source: TriangleSource,
        triangle: usize,
        area: f32,
    },
    /// The environment.
    Environment,
}

/// Where an emissive triangle's mesh is: the scene's own meshes, or a prototype's drawn by an
/// instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TriangleSource {
    /// `scene.meshes[i]`, in world space.
    Mesh(usize),
    /// Mesh `mesh` of the prototype of `scene.instances[instance]`, placed by its transform.
    Instanced { instance: usize, mesh: usize },
}

impl TriangleSource {
    /// The mesh, and the instance that places it (`None`: already in world space).
    fn mesh(self, scene: &Scene) -> (&Mesh, Option<&Instance>) {
        match self {
            TriangleSource::Mesh(i) => (&scene.meshes[i], None),
            TriangleSource::Instanced { instance, mesh } => {
                let instance = &scene.instances[instance];
                let prototype = &scene.prototypes[instance.prototype];
                (&prototype.meshes[mesh], Some(instance))
            }
        }
    }

    /// The primitive id the BVH reports for `triangle` of this mesh.
    fn prim(self, numbering: &PrimNumbering, triangle: usize) -> u32 {
        numbering.id(match self {
            TriangleSource::Mesh(mesh) => PrimRef::Triangle { mesh, triangle },
            TriangleSource::Instanced { instance, mesh } => PrimRef::Instanced {
                instance,
                mesh,
                triangle,
            },
        })
    }

    /// The unit normal of `triangle`'s front in world space (a mirroring instance turns the
    /// corners' winding: its front stays where the mesh's was).
    fn front(self, scene: &Scene, triangle: usize) -> Vec3 {
        let [a, b, c] = self.corners(scene, triangle);
        let handedness = if self.mesh(scene).1.is_some_and(Instance::mirrors) {
            -1.0
        } else {
            1.0
        };
        handedness * (b - a).cross(c - a).normalize_or_zero()
    }

    /// The world-space corners of `triangle`.
    fn corners(self, scene: &Scene, triangle: usize) -> [Vec3; 3] {
        let (mesh, instance) = self.mesh(scene);
        let corners = mesh.triangles[triangle].map(|i| mesh.positions[i as usize]);
        match instance {
            Some(instance) => corners.map(|p| instance.point(p)),
            None => corners,
        }
    }
}

/// The emissive meshes of `scene`: its own, then each instance's prototype meshes.
fn emissive_sources(scene: &Scene) -> Vec<TriangleSource> {
    let emits = |mesh: &Mesh| scene.materials[mesh.material].emits();
    let own = (0..scene.meshes.len())
        .filter(|&i| emits(&scene.meshes[i]))
        .map(TriangleSource::Mesh);
    let instanced = scene
        .instances
        .iter()
        .enumerate()
        .flat_map(|(instance, inst)| {
            let meshes = &scene.prototypes[inst.prototype].meshes;
            (0..meshes.len())
                .filter(|&mesh| emits(&meshes[mesh]))
                .map(move |mesh| TriangleSource::Instanced { instance, mesh })
        });
    own.chain(instanced).collect()
}

/// A direction towards a light from a shading point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightSample {
    /// Unit direction from the shading point.
    pub wi: Vec3,
    /// The light's point (`None`: at infinity along `wi`).
    pub point: Option<Vec3>,
    /// The radiance (for a delta light: the irradiance-making intensity/d²) arriving along `wi`.
    pub radiance: Vec3,
    /// The density per solid angle, times the probability of choosing the light; for a delta
    /// light, the probability alone.
    pub pdf: f32,
    /// Whether the light is a delta (no BSDF-sampled ray can find it).
    pub delta: bool,
}

/// The scene's emitters and how one is chosen.
#[derive(Clone, Debug)]
pub struct PathLights {
    emitters: Vec<Emitter>,
    choice: LightChoice,
    /// Where each emissive triangle's primitive id stands in `emitters`.
    by_prim: HashMap<u32, usize>,
    /// Where the area lights stand in `emitters` (each ray looks for them).
    areas: Vec<usize>,
    /// The area lights' boxes, in the order of `areas`.
    area_tree: AreaTree,
    /// Where the environment stands in `emitters`, if the scene has one.
    environment: Option<usize>,
    /// Radius of the scene's bounds (for the power of lights at infinity).
    radius: f32,
}

impl PathLights {
    /// The emitters of `scene`, chosen by `sampler`.
    pub fn new(scene: &Scene, sampler: LightSampler) -> PathLights {
        let bounds = scene.bounds();
        let radius = if bounds.min.cmple(bounds.max).all() {
            (0.5 * (bounds.max - bounds.min).length()).max(1e-3)
        } else {
            1.0
        };
        let mut emitters = Vec::new();
        for (i, light) in scene.lights.iter().enumerate() {
            emitters.push(match light.kind {
                LightKind::Area(_) => Emitter::Area(i),
                _ => Emitter::Punctual(i),
            });
        }
        let numbering = PrimNumbering::new(scene);
        let mut by_prim = HashMap::new();
        for source in emissive_sources(scene) {
            for triangle in 0..source.mesh(scene).0.triangles.len() {
                let [a, b, c] = source.corners(scene, triangle);
                let area = 0.5 * (b - a).cross(c - a).length();
                if area > 0.0 {
                    by_prim.insert(source.prim(&numbering, triangle), emitters.len());
                    emitters.push(Emitter::Triangle {
                        source,
                        triangle,
                        area,
                    });
                }
            }
        }
        if scene.settings.environment.is_some() {
            emitters.push(Emitter::Environment);
        }
        let areas: Vec<usize> = (0..emitters.len())
            .filter(|&i| matches!(emitters[i], Emitter::Area(_)))
            .collect();
        let environment = emitters.iter().position(|e| *e == Emitter::Environment);
        let area_boxes: Vec<Bounds> = areas
            .iter()
            .filter_map(|&i| match emitters[i] {
                Emitter::Area(l) => area_box(&scene.lights[l]),
                _ => None,
            })
            .collect();
        let mut lights = PathLights {
            emitters,
            choice: LightChoice::Power(PowerTable::new(&[])),
            by_prim,
            areas,
            area_tree: AreaTree::new(&area_boxes),
            environment,
            radius,
        };
        let powers: Vec<f32> = lights
            .emitters
            .iter()
            .map(|e| lights.power(scene, e))
            .collect();
        let bounds: Vec<Option<EmissionBounds>> = lights
            .emitters
            .iter()
            .map(|e| emission_bounds(scene, e))
            .collect();
        lights.choice = LightChoice::new(sampler, &powers, &bounds);
        lights
    }

    /// Whether there is nothing to sample.
    pub fn is_empty(&self) -> bool {
        self.emitters.is_empty()
    }

    /// An estimate of an emitter's power (luminance), for the table.
    fn power(&self, scene: &Scene, emitter: &Emitter) -> f32 {
        let disk = PI * self.radius * self.radius;
        match *emitter {
            Emitter::Punctual(i) => {
                let light = &scene.lights[i];
                let intensity = PI * luminance(light.intensity);
                match light.kind {
                    LightKind::Directional => disk * intensity,
                    _ => 4.0 * PI * intensity,
                }
            }
            Emitter::Area(i) => {
                let light = &scene.lights[i];
                let LightKind::Area(area) = light.kind else {
                    return 0.0;
                };
                match area.emission {
                    Emission::Radiance => PI * luminance(light.intensity) * area.area(),
                    Emission::Spread => 4.0 * PI * PI * luminance(light.intensity),
                }
            }
            Emitter::Triangle {
                source,
                triangle,
                area,
            } => {
                let material = &scene.materials[source.mesh(scene).0.material];
                let sides = if material.emits_both_ways() { 2.0 } else { 1.0 };
                sides * PI * luminance(mean_emission(scene, source, triangle)) * area
            }
            Emitter::Environment => {
                match scene.settings.environment.as_ref().map(|e| &e.radiance) {
                    Some(EnvironmentRadiance::Uniform(l)) => disk * PI * luminance(*l),
                    Some(EnvironmentRadiance::Map(map)) => disk * PI * luminance(map.mean()),
                    None => 0.0,
                }
            }
        }
    }

    /// The emitter drawn for the point `x` of unit normal `n` (zero: none) by the number `u`
    /// gives (its index and probability); where there is no choice no number is drawn.
    pub fn choose(&self, x: Vec3, n: Vec3, u: impl FnOnce() -> f32) -> Option<(usize, f32)> {
        self.choice.choose(x, n, u)
    }

    /// The light of the emitter `(index, chosen)` ([`PathLights::choose`]) for the point `x` (a
    /// viewer `path_length` along the path from the eye, for the lecture's attenuation): its
    /// point or direction by the numbers `u` gives, which a punctual light does not draw.
    pub fn sample(
        &self,
        scene: &Scene,
        (index, chosen): (usize, f32),
        (x, path_length): (Vec3, f32),
        u: impl FnOnce() -> Vec2,
    ) -> Option<LightSample> {
        let mut sample = match self.emitters[index] {
            Emitter::Punctual(i) => punctual(scene, &scene.lights[i], x, path_length),
            Emitter::Area(i) => {
                let light = &scene.lights[i];
                let LightKind::Area(area) = light.kind else {
                    return None;
                };
                area_sample(&area, light, x, u())
            }
            Emitter::Triangle {
                source,
                triangle,
                area,
            } => triangle_sample(scene, (source, triangle, area), x, u()),
            Emitter::Environment => environment_sample(scene.settings.environment.as_ref()?, u()),
        }?;
        sample.pdf *= chosen;
        Some(sample)
    }

    /// The density (per solid angle, times the choice) with which [`PathLights::sample`] draws
    /// the point `p` of emissive triangle `prim`, of unit geometric normal `n`, from `x` (of
    /// unit normal `nx`).
    pub fn triangle_pdf(&self, prim: u32, (x, nx): (Vec3, Vec3), p: Vec3, n: Vec3) -> f32 {
        let Some(&index) = self.by_prim.get(&prim) else {
            return 0.0;
        };
        let Emitter::Triangle { area, .. } = self.emitters[index] else {
            return 0.0;
        };
        self.choice.probability(index, x, nx) * solid_angle_density(x, p, n, area)
    }

    /// The density with which the environment is drawn along unit `d`.
    pub fn environment_pdf(&self, scene: &Scene, d: Vec3) -> f32 {
        let Some(index) = self.environment else {
            return 0.0;
        };
        let density = match scene.settings.environment.as_ref().map(|e| &e.radiance) {
            Some(EnvironmentRadiance::Map(map)) => map.pdf(d),
            Some(EnvironmentRadiance::Uniform(_)) => 1.0 / (4.0 * PI),
            None => 0.0,
        };
        // The environment's choice does not depend on the point.
        self.choice.probability(index, Vec3::ZERO, Vec3::ZERO) * density
    }

    /// What the first area light `ray` meets before `t_max` shows it, with the density of
    /// drawing that point by light sampling from the ray's origin (of unit normal `n`):
    /// (t, radiance, pdf).
    pub fn area_hit(
        &self,
        scene: &Scene,
        (ray, n_origin): (&Ray, Vec3),
        t_max: f32,
    ) -> Option<(f32, Vec3, f32)> {
        // The nearest light the ray meets; at equal distances the first in the list:
        // (t, its place in `areas`, the normal there, the radiance it shows, its area).
        let mut best: Option<(f32, usize, Vec3, Vec3, f32)> = None;
        let span = (ray.t_min, t_max.min(ray.t_max));
        let d = ray.dir.normalize_or_zero();
        self.area_tree.visit((ray.origin, ray.dir), span, |k, _| {
            let Emitter::Area(i) = self.emitters[self.areas[k]] else {
                return None;
            };
            let light = &scene.lights[i];
            let LightKind::Area(area) = light.kind else {
                return None;
            };
            let (t, n) = intersect_area(&area, light.position, ray, t_max)?;
            let radiance = area_radiance(&area, light, n, -d)?;
            if best.is_none_or(|(bt, bk, ..)| t < bt || t == bt && k < bk) {
                best = Some((t, k, n, radiance, area.area()));
            }
            Some(t)
        });
        let (t, k, n, radiance, area) = best?;
        let pdf = self.choice.probability(self.areas[k], ray.origin, n_origin)
            * solid_angle_density(ray.origin, ray.at(t), n, area);
        Some((t, radiance, pdf))
    }
}

/// The density per solid angle at `x` of a uniform point `p` (unit normal `n`) of a surface of
/// `area`: d²/(A·|cos θ|).
fn solid_angle_density(x: Vec3, p: Vec3, n: Vec3, area: f32) -> f32 {
    let to = p - x;
    let d2 = to.length_squared();
    let cos = n.dot(to).abs() / d2.sqrt().max(f32::MIN_POSITIVE);
    if cos <= 0.0 || area <= 0.0 {
        return 0.0;
    }
    d2 / (area * cos)
}

/// The sample of a point `p` of an emitting surface seen along unit `wi` with `radiance`, drawn
/// with density `pdf` per solid angle (`None` where it vanishes: seen edge-on).
fn surface_light(wi: Vec3, p: Vec3, radiance: Vec3, pdf: f32) -> Option<LightSample> {
    (pdf > 0.0).then_some(LightSample {
        wi,
        point: Some(p),
        radiance,
        pdf,
        delta: false,
    })
}

/// A point, spot or directional light seen from `x`.
fn punctual(scene: &Scene, light: &Light, x: Vec3, path_length: f32) -> Option<LightSample> {
    let attenuation = scene.settings.attenuation;
    let (wi, point, distance) = match light.kind {
        LightKind::Directional => (-light.direction, None, None),
        _ => {
            let to = light.position - x;
            let d = to.length();
            (to / d.max(f32::MIN_POSITIVE), Some(light.position), Some(d))
        }
    };
    let radiance =
        PI * light.intensity * light.cone_factor(-wi) * attenuation.factor(path_length, distance);
    (radiance.max_element() > 0.0).then_some(LightSample {
        wi,
        point,
        radiance,
        pdf: 1.0,
        delta: true,
    })
}

/// The radiance an area light shows along `towards_viewer` (unit, from the light) at a point of
/// normal `n`: `None` from behind a one-sided emitter.
fn area_radiance(area: &AreaLight, light: &Light, n: Vec3, towards_viewer: Vec3) -> Option<Vec3> {
    let cos = n.dot(towards_viewer);
    match area.emission {
        Emission::Radiance => (cos > 0.0).then_some(light.intensity),
        Emission::Spread => {
            let cos = cos.abs();
            (cos > 1e-6).then(|| PI * light.intensity / (area.area() * cos))
        }
    }
}

/// A uniform point of an area light, seen from `x`.
fn area_sample(area: &AreaLight, light: &Light, x: Vec3, u: Vec2) -> Option<LightSample> {
    let (p, normal) = area.surface_point(light.position, u);
    let n = normal?;
    let to = p - x;
    let wi = to.normalize_or_zero();
    let radiance = area_radiance(area, light, n, -wi)?;
    surface_light(wi, p, radiance, solid_angle_density(x, p, n, area.area()))
}

/// A uniform point of an emissive triangle (mesh, triangle, area), seen from `x`.
fn triangle_sample(
    scene: &Scene,
    (source, triangle, area): (TriangleSource, usize, f32),
    x: Vec3,
    u: Vec2,
) -> Option<LightSample> {
    let mesh = source.mesh(scene).0;
    let material = &scene.materials[mesh.material];
    let idx = mesh.triangles[triangle].map(|i| i as usize);
    let [a, b, c] = source.corners(scene, triangle);
    let s = u.x.sqrt();
    let bary = [1.0 - s, s * (1.0 - u.y), s * u.y];
    let p = a * bary[0] + b * bary[1] + c * bary[2];
    let n = source.front(scene, triangle);
    let wi = (p - x).normalize_or_zero();
    if !material.emits_both_ways() && n.dot(-wi) <= 0.0 {
        return None;
    }
    let uv = mesh.emissive_texcoords.as_ref().map(|t| {
        let [ta, tb, tc] = idx.map(|i| t[i]);
        ta * bary[0] + tb * bary[1] + tc * bary[2]
    });
    let radiance = textures::material_emission(&scene.textures, material, uv);
    surface_light(wi, p, radiance, solid_angle_density(x, p, n, area))
}

/// A direction of the environment: by its map's luminance, or uniform over the sphere.
fn environment_sample(environment: &Environment, u: Vec2) -> Option<LightSample> {
    let (wi, pdf) = match &environment.radiance {
        EnvironmentRadiance::Map(map) => map.sample(u),
        EnvironmentRadiance::Uniform(_) => {
            let z = 1.0 - 2.0 * u.x;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = 2.0 * PI * u.y;
            (Vec3::new(r * phi.cos(), r * phi.sin(), z), 1.0 / (4.0 * PI))
        }
    };
    (pdf > 0.0).then(|| LightSample {
        wi,
        point: None,
        radiance: environment.radiance(wi),
        pdf,
        delta: false,
    })
}

/// Where `ray` meets an area light centred at `center` before `t_max`: (t, the unit normal
/// there).
fn intersect_area(area: &AreaLight, center: Vec3, ray: &Ray, t_max: f32) -> Option<(f32, Vec3)> {
    let within = |t: f32| t > ray.t_min && t < t_max && t < ray.t_max;
    match area.shape {
        AreaShape::Rect { axis1, axis2 } => {
            let n = axis1.cross(axis2).try_normalize()?;
            let t = (center - ray.origin).dot(n) / ray.dir.dot(n);
            let q = ray.at(t) - center;
            let inside = |axis: Vec3| (q.dot(axis) / axis.length_squared()).abs() <= 0.5;
            (within(t) && inside(axis1) && inside(axis2)).then_some((t, n))
        }
        AreaShape::Disk { normal, radius } => {
            let t = (center - ray.origin).dot(normal) / ray.dir.dot(normal);
            let inside = (ray.at(t) - center).length_squared() <= radius * radius;
            (within(t) && inside).then_some((t, normal))
        }
        AreaShape::Sphere { radius } => {
            let oc = ray.origin - center;
            let a = ray.dir.length_squared();
            let half_b = oc.dot(ray.dir);
            let c = oc.length_squared() - radius * radius;
            let disc = half_b * half_b - a * c;
            if disc < 0.0 {
                return None;
            }
            let root = disc.sqrt();
            [(-half_b - root) / a, (-half_b + root) / a]
                .into_iter()
                .find(|&t| within(t))
                .map(|t| (t, (ray.at(t) - center) / radius))
        }
    }
}

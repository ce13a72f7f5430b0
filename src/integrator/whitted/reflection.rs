//! The Whitted tree's reflection rays: one mirror ray for a smooth surface (the lecture's k_r,
//! or glTF's Fresnel weight), or rays drawn from the GGX normals visible from the viewer for a
//! rough one, each weighted by Smith's masking and its Fresnel term; a glTF material's clear
//! coat reflects by its own rays about its own normal, over the base's (darkened by the layers).

use glam::{Vec2, Vec3};

use crate::geometry::ray::Ray;
use crate::integrator::shade::{base_color, parameters_at};
use crate::integrator::surface::SurfacePoint;
use crate::integrator::visibility::Visibility;
use crate::integrator::whitted::{Branch, Leaving};
use crate::integrator::{CONTRIBUTION_CUTOFF, RayCounts, Tracer};
use crate::material::brdf::layered::Stack;
use crate::material::brdf::{self, anisotropy};
use crate::material::dielectric::Media;
use crate::material::glossy::{
    MIRROR_ROUGHNESS, sample_visible_normal_anisotropic, smith_masking, smith_masking_anisotropic,
};
use crate::material::{MetallicRoughness, Model};
use crate::sampler::{PixelRng, jittered_grid};
use crate::texture::differential::RayDifferential;

impl<V: Visibility> Tracer<'_, V> {
    /// What the reflection rays of the opaque surface the branch leaves `at` bring back, by its
    /// material: `None` where it does not reflect.
    pub(super) fn reflections(
        &self,
        at: &Leaving<impl Fn(Vec3, Media) -> Branch>,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Option<Vec3> {
        let (sp, d, branch, next) = (at.sp, at.d, at.branch, at.next);
        let material = &self.scene.materials[sp.material];
        match &material.model {
            Model::Lecture if material.is_reflective() => {
                let kr = material.reflectivity;
                Some(self.reflection(
                    sp,
                    d,
                    mirror_direction(sp, d),
                    (kr, self.scene.settings.glossy_samples),
                    Glossy::isotropic(material.roughness),
                    |_| Vec3::ONE,
                    branch,
                    next,
                    rng,
                    counts,
                ))
            }
            Model::MetallicRoughness(m) if !m.unlit => {
                let base = m.base_color * base_color(self.scene, sp);
                let m = &parameters_at(self.scene, sp, m);
                if m.layers.is_empty() {
                    return self.gltf_reflections(at, m, base, rng, counts);
                }
                // The base's reflections under the layers, and the coat's own.
                let v = -d;
                let n_dot_v = v.dot(sp.shading_normal).max(0.0);
                let stack = Stack::at(&m.layers, v.dot(sp.coat_normal), n_dot_v, n_dot_v);
                let under = self.gltf_reflections(at, m, base, rng, counts);
                let coat = self.coat_reflection(at, m, stack.coat, rng, counts);
                match (under, coat) {
                    (None, None) => None,
                    _ => Some(
                        under.unwrap_or(Vec3::ZERO) * stack.under() + coat.unwrap_or(Vec3::ZERO),
                    ),
                }
            }
            _ => None,
        }
    }

    /// What the reflection rays of a glTF material's base (`m` at the point, of base colour
    /// `base`) bring back: the mirror at roughness ≤ [`MIRROR_ROUGHNESS`], else its GGX lobe.
    fn gltf_reflections(
        &self,
        at: &Leaving<impl Fn(Vec3, Media) -> Branch>,
        m: &MetallicRoughness,
        base: Vec3,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Option<Vec3> {
        let (sp, d, branch, next) = (at.sp, at.d, at.branch, at.next);
        if brdf::is_mirror(m) {
            // A smooth surface mirrors by its Fresnel weight at H = N.
            let n_dot_v = (-d).dot(sp.shading_normal).max(0.0);
            let kr = brdf::mirror_weight(m, base, n_dot_v);
            Some(self.reflection(
                sp,
                d,
                mirror_direction(sp, d),
                (kr, 1),
                Glossy::isotropic(0.0),
                |_| Vec3::ONE,
                branch,
                next,
                rng,
                counts,
            ))
        } else {
            // A rough surface reflects through the GGX lobe, each ray by the Fresnel
            // mix of both layers at its microfacet (conductor_fresnel for the metal,
            // the dielectric's specular layer for the rest). A dielectric's lobe carries
            // a few per cent of the light: one ray per hit is enough for it, and its
            // tree stops at the contribution cut-off like glass.
            let n_dot_v = (-d).dot(sp.shading_normal).max(0.0);
            let expected = brdf::mirror_weight(m, base, n_dot_v);
            if (branch.weight * expected).max_element() >= CONTRIBUTION_CUTOFF {
                let fresnel = |v_dot_h: f32| brdf::mirror_weight(m, base, v_dot_h);
                let rays = if m.metallic > 0.0 {
                    self.scene.settings.glossy_samples
                } else {
                    1
                };
                let lobe = Branch {
                    weight: branch.weight * expected,
                    ..*branch
                };
                Some(self.reflection(
                    sp,
                    d,
                    mirror_direction(sp, d),
                    (Vec3::ONE, rays),
                    Glossy::of(m, sp.shading_normal),
                    fresnel,
                    &lobe,
                    next,
                    rng,
                    counts,
                ))
            } else {
                None
            }
        }
    }

    /// What the clear coat's reflection rays bring back, times its share `coat` (= c·F_c): a
    /// mirror about the coat's normal, or rays of its GGX lobe about it.
    fn coat_reflection(
        &self,
        at: &Leaving<impl Fn(Vec3, Media) -> Branch>,
        m: &MetallicRoughness,
        coat: f32,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Option<Vec3> {
        let (d, branch, next) = (at.d, at.branch, at.next);
        let kr = Vec3::splat(coat);
        if coat <= 0.0 || (branch.weight * kr).max_element() < CONTRIBUTION_CUTOFF {
            return None;
        }
        let sp = &SurfacePoint {
            shading_normal: at.sp.coat_normal,
            ..*at.sp
        };
        let roughness = m.layers.clearcoat_roughness;
        let rays = if roughness <= MIRROR_ROUGHNESS {
            1
        } else {
            self.scene.settings.glossy_samples
        };
        Some(self.reflection(
            sp,
            d,
            mirror_direction(sp, d),
            (kr, rays),
            Glossy::isotropic(roughness),
            |_| Vec3::ONE,
            branch,
            next,
            rng,
            counts,
        ))
    }

    /// What the reflection rays of `sp` (hit along unit `d`) bring back, times `kr`: one ray
    /// along `mirror` at roughness ≤ [`MIRROR_ROUGHNESS`], else `rays` rays (one deeper in the
    /// tree) drawn from the GGX normals visible from the viewer, each weighted by Smith's G1 of
    /// its direction and by `fresnel` of its V·H.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn reflection(
        &self,
        sp: &SurfacePoint,
        d: Vec3,
        mirror: Vec3,
        (kr, rays): (Vec3, u32),
        lobe: Glossy,
        fresnel: impl Fn(f32) -> Vec3,
        branch: &Branch,
        next: &impl Fn(Vec3, Media) -> Branch,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Vec3 {
        if lobe.is_mirror() {
            let next_ray =
                Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, mirror).leaving(sp.leaving);
            counts.reflection += 1;
            let next = Branch {
                differential: mirrored(branch, sp, d, mirror),
                ..next(branch.weight, branch.media)
            };
            let seen = self.radiance(&next_ray, &next, rng, counts, &mut None);
            return kr * seen;
        }
        let count = if branch.depth == 0 { rays.max(1) } else { 1 };
        let n = sp.shading_normal;
        let (t, b, alpha) = lobe.frame(n);
        let to_viewer = -d;
        let v = Vec3::new(to_viewer.dot(t), to_viewer.dot(b), to_viewer.dot(n));
        let share = 1.0 / count as f32;
        let weight = next(branch.weight * kr * share, branch.media);
        let mut seen = Vec3::ZERO;
        jittered_grid(rng, count, |u, rng| {
            let h = sample_visible_normal_anisotropic(v.with_z(v.z.max(1e-4)), alpha, u);
            let l = 2.0 * v.dot(h) * h - v;
            let masking = lobe.weight(alpha, v.with_z(v.z.max(1e-4)), l);
            let f = fresnel(v.dot(h));
            let l = l.x * t + l.y * b + l.z * n;
            // Directions under the surface (or masked) are lost to the lobe.
            if masking <= 0.0 || l.dot(sp.geometric_normal) <= 0.0 {
                return;
            }
            let ray = Ray::spawn(sp.p, sp.p_error, sp.geometric_normal, l).leaving(sp.leaving);
            counts.reflection += 1;
            seen += masking * self.radiance(&ray, &weight, rng, counts, &mut None) * f;
        });
        kr * seen * share
    }
}

/// The GGX lobe a reflection samples: its perceptual roughness (α = roughness²), and
/// KHR_materials_anisotropy's direction (world, perpendicular to the shading normal) and widths
/// where the material stretches it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Glossy {
    roughness: f32,
    stretched: Option<(Vec3, Vec2)>,
}

impl Glossy {
    /// The round lobe of `roughness`.
    fn isotropic(roughness: f32) -> Glossy {
        Glossy {
            roughness,
            stretched: None,
        }
    }

    /// The lobe of glTF material `m` (at a point) about the unit normal `n`.
    fn of(m: &MetallicRoughness, n: Vec3) -> Glossy {
        Glossy {
            roughness: m.roughness,
            stretched: m.anisotropy.as_ref().map(|a| {
                (
                    anisotropy::direction(a, n),
                    anisotropy::widths(m.roughness, a),
                )
            }),
        }
    }

    /// Whether one mirror ray stands for the lobe.
    fn is_mirror(&self) -> bool {
        self.roughness <= MIRROR_ROUGHNESS && self.stretched.is_none()
    }

    /// The lobe's frame about the unit normal `n` (its direction and n × it, any pair for a
    /// round lobe) and its widths along both.
    fn frame(&self, n: Vec3) -> (Vec3, Vec3, Vec2) {
        match self.stretched {
            Some((t, widths)) => (t, n.cross(t), widths),
            None => {
                let (t, b) = n.any_orthonormal_pair();
                (t, b, Vec2::splat(self.roughness * self.roughness))
            }
        }
    }

    /// What a ray along `l` (local: the lobe's frame) drawn by the normals visible from `v`
    /// brings back before its Fresnel term: f·cos/pdf. The round lobe's separable masking
    /// leaves G1(l); the stretched lobe's height-correlated V leaves 4·V·(n·v)(n·l)/G1(v).
    fn weight(&self, alpha: Vec2, v: Vec3, l: Vec3) -> f32 {
        if self.stretched.is_none() {
            return smith_masking(l.z, alpha.x);
        }
        if l.z <= 0.0 {
            return 0.0;
        }
        let g1 = smith_masking_anisotropic(v, alpha);
        let visibility = anisotropy::visibility(alpha, Vec3::Z, Vec3::X, v, l);
        4.0 * visibility * v.z * l.z / g1.max(f32::MIN_POSITIVE)
    }
}

/// The mirror direction of unit `d` about `sp`'s shading normal, or about the face's where a
/// smoothed normal would send it into the surface.
pub(super) fn mirror_direction(sp: &SurfacePoint, d: Vec3) -> Vec3 {
    let n = sp.shading_normal;
    let reflected = d - 2.0 * d.dot(n) * n;
    if reflected.dot(sp.geometric_normal) > 0.0 {
        reflected
    } else {
        let n = sp.geometric_normal;
        d - 2.0 * d.dot(n) * n
    }
}

/// The differentials of the ray mirrored at `sp` into `mirror` (the incoming ray along unit
/// `d`, with the branch's differentials): about the shading normal, with its changes, or about
/// the face's where [`Tracer`] fell back to it.
pub(super) fn mirrored(
    branch: &Branch,
    sp: &SurfacePoint,
    d: Vec3,
    mirror: Vec3,
) -> Option<RayDifferential> {
    let (differential, f) = (branch.differential?, sp.footprint?);
    let n = sp.shading_normal;
    let about_shading = mirror == d - 2.0 * d.dot(n) * n;
    let (n, dn) = if about_shading {
        (n, (f.dndx, f.dndy))
    } else {
        (sp.geometric_normal, (Vec3::ZERO, Vec3::ZERO))
    };
    Some(differential.reflected(d, n, &f, dn))
}

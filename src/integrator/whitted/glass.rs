//! The Whitted tree at a dielectric surface: the exact Fresnel reflectance splits the ray into
//! a reflected and a refracted one (Snell's law; total internal reflection), each travelling in
//! the media on its side of the interface (a thin wall has the same medium on both).

use glam::Vec3;

use crate::geometry::ray::Ray;
use crate::integrator::shade::film_at;
use crate::integrator::surface::SurfacePoint;
use crate::integrator::visibility::Visibility;
use crate::integrator::whitted::reflection::{mirror_direction, mirrored};
use crate::integrator::whitted::{Branch, Leaving};
use crate::integrator::{CONTRIBUTION_CUTOFF, RayCounts, Tracer};
use crate::material::Dielectric;
use crate::material::brdf::iridescence::glass_reflectance;
use crate::material::dielectric::{Media, refract};
use crate::sampler::PixelRng;
use crate::texture::differential::RayDifferential;

impl<V: Visibility> Tracer<'_, V> {
    /// `color` (the local shading where the branch leaves `at`) plus what the reflected and the
    /// refracted rays of the `glass` there bring back, each weighted by its share.
    pub(super) fn through_glass(
        &self,
        mut color: Vec3,
        glass: &Dielectric,
        at: &Leaving<impl Fn(Vec3, Media) -> Branch>,
        rng: &mut PixelRng,
        counts: &mut RayCounts,
    ) -> Vec3 {
        let (sp, d, branch, next) = (at.sp, at.d, at.branch, at.next);
        // Which media lie on either side: entering the front of the surface goes into the
        // material's medium, leaving through its back returns to the one around it.
        let outside = branch.media;
        let inside = outside.beyond(glass, sp.material, sp.front_face);
        let (n1, n2) = if glass.thin_walled {
            (outside.ior(), glass.ior)
        } else {
            (outside.ior(), inside.ior())
        };
        let n = sp.geometric_normal;
        let cos_i = -d.dot(n);
        let reflectance = glass_reflectance(film_at(self.scene, sp, glass).as_ref(), cos_i, n1, n2);
        let reflected_weight = branch.weight * reflectance;
        if reflected_weight.max_element() >= CONTRIBUTION_CUTOFF {
            let dir = mirror_direction(sp, d);
            let ray = Ray::spawn(sp.p, sp.p_error, n, dir).leaving(sp.leaving);
            counts.reflection += 1;
            let next = Branch {
                differential: mirrored(branch, sp, d, dir),
                ..next(reflected_weight, outside)
            };
            let seen = self.radiance(&ray, &next, rng, counts, &mut None);
            color += reflectance * seen;
        }
        let transmitted = (1.0 - reflectance.max_element()) * glass.transmission;
        let transmitted_weight = branch.weight * transmitted;
        let crossing = if glass.thin_walled {
            Some(d)
        } else {
            refract(d, n, n1, n2)
        };
        if let Some(t) = crossing
            && transmitted_weight.max_element() >= CONTRIBUTION_CUTOFF
        {
            let ray = Ray::spawn(sp.p, sp.p_error, n, t).leaving(sp.leaving);
            counts.refraction += 1;
            let eta = if glass.thin_walled { 1.0 } else { n2 / n1 };
            let next = Branch {
                differential: refracted(branch, sp, (d, t), eta),
                ..next(transmitted_weight, inside)
            };
            let seen = self.radiance(&ray, &next, rng, counts, &mut None);
            color += transmitted * seen;
        }
        color
    }
}

/// The differentials of the ray refracted at `sp` from unit `d` into `t`, `eta` the ratio of
/// the indices: about the geometric normal the refraction uses, which changes only on analytic
/// surfaces (a triangle's is constant).
fn refracted(
    branch: &Branch,
    sp: &SurfacePoint,
    (d, t): (Vec3, Vec3),
    eta: f32,
) -> Option<RayDifferential> {
    let (differential, f) = (branch.differential?, sp.footprint?);
    let dn = match sp.face {
        Some(_) => (Vec3::ZERO, Vec3::ZERO),
        None => (f.dndx, f.dndy),
    };
    Some(differential.refracted((d, t.normalize_or_zero()), sp.geometric_normal, eta, &f, dn))
}

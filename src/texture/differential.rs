//! Ray differentials as pbrt-v4 carries them: the rays through the neighbouring pixel positions,
//! kept as offsets from a ray, and what they span on the surface the ray hits (the footprint a
//! texture is filtered over), carried on through mirror reflection and refraction.

use glam::{Vec2, Vec3};

use crate::geometry::ray::Ray;
use crate::material::MAP_KINDS;

/// The offset of a neighbouring ray from a ray: its origin minus the ray's, its direction minus
/// the ray's unit direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Offset {
    /// Origin offset.
    pub origin: Vec3,
    /// Direction offset (against the unit direction).
    pub dir: Vec3,
}

impl Offset {
    fn scaled(self, s: f32) -> Offset {
        Offset {
            origin: self.origin * s,
            dir: self.dir * s,
        }
    }

    /// Where the neighbouring ray of `ray` meets the plane through `p` with normal `n`, less `p`;
    /// `None` where it runs along the plane.
    fn on_plane(self, ray: &Ray, p: Vec3, n: Vec3) -> Option<Vec3> {
        let origin = ray.origin + self.origin;
        let dir = ray.dir.normalize_or_zero() + self.dir;
        let t = n.dot(p - origin) / n.dot(dir);
        let q = origin + t * dir;
        (t.is_finite() && q.is_finite()).then_some(q - p)
    }
}

/// The neighbouring rays of a ray: through the raster position one sample spacing to the right
/// (x) and one below (y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayDifferential {
    /// Towards +x on the raster.
    pub x: Offset,
    /// Towards +y on the raster.
    pub y: Offset,
}

/// pbrt-v4's scale of the differentials of a pixel's `spp` samples: one pixel apart at 1 spp,
/// 1/√spp (the spacing of the samples) for more, but not below 1/8, so that supersampling does not
/// also blur the texture.
pub fn spp_scale(spp: u32) -> f32 {
    (1.0 / (spp.max(1) as f32).sqrt()).max(0.125)
}

/// What a ray's differentials span where it hits a surface: the position's, the normal's and the
/// texture coordinates' change from one sample to its neighbours (pbrt's dp/dx, dn/dx, du/dx,
/// dv/dx and their y partners).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceFootprint {
    /// dp/dx on the tangent plane.
    pub dpdx: Vec3,
    /// dp/dy on the tangent plane.
    pub dpdy: Vec3,
    /// Change of the (oriented, shading) normal along dp/dx.
    pub dndx: Vec3,
    /// Change of the normal along dp/dy.
    pub dndy: Vec3,
    /// (du/dx, dv/dx) of the texture coordinates.
    pub duv_dx: Vec2,
    /// (du/dy, dv/dy).
    pub duv_dy: Vec2,
    /// The same for the emissive texture's coordinates.
    pub emissive_duv_dx: Vec2,
    /// The same for the emissive texture's coordinates.
    pub emissive_duv_dy: Vec2,
    /// The same for each of the mesh's `map_texcoords` arrays (glTF materials' other maps).
    pub map_duv: [(Vec2, Vec2); MAP_KINDS],
}

impl RayDifferential {
    /// The differentials of `ray` given the rays `rx` and `ry` through the raster positions one
    /// pixel to the right and one below it (all with unit directions), scaled by `scale` (see
    /// [`spp_scale`]).
    pub fn between(ray: &Ray, rx: &Ray, ry: &Ray, scale: f32) -> RayDifferential {
        let offset = |r: &Ray| {
            Offset {
                origin: r.origin - ray.origin,
                dir: r.dir - ray.dir,
            }
            .scaled(scale)
        };
        RayDifferential {
            x: offset(rx),
            y: offset(ry),
        }
    }

    /// (dp/dx, dp/dy): where the neighbouring rays of `ray` meet the tangent plane at `p` (normal
    /// `n`), less `p`.
    pub fn on_plane(&self, ray: &Ray, p: Vec3, n: Vec3) -> Option<(Vec3, Vec3)> {
        Some((self.x.on_plane(ray, p, n)?, self.y.on_plane(ray, p, n)?))
    }

    /// The differentials of the ray mirrored at a point with footprint `f` and unit normal `n`
    /// (the normal it is mirrored about; `dn`: its changes along x and y), the incoming ray
    /// travelling along unit `d` with these differentials: pbrt-v4's reflected differentials,
    /// wi' = wi − dwo + 2·((wo·n)·dn + d(wo·n)·n) with wo = −d and d(wo·n) = dwo·n + wo·dn.
    pub fn reflected(&self, d: Vec3, n: Vec3, f: &SurfaceFootprint, dn: (Vec3, Vec3)) -> Self {
        let wo = -d;
        let mirror = |offset: Offset, dp: Vec3, dn: Vec3| {
            let dwo = -offset.dir;
            let dwo_dot_n = dwo.dot(n) + wo.dot(dn);
            Offset {
                origin: dp,
                dir: -dwo + 2.0 * (wo.dot(n) * dn + dwo_dot_n * n),
            }
        };
        RayDifferential {
            x: mirror(self.x, f.dpdx, dn.0),
            y: mirror(self.y, f.dpdy, dn.1),
        }
    }

    /// The differentials of the ray refracted at a point with footprint `f` into the unit
    /// direction `wi`, the incoming ray along unit `d`, `n` the unit normal on its side (`dn` its
    /// changes) and `eta` the ratio of the indices (far side over near side). From Snell's law
    /// wi = −wo/η + μ·n with μ = cos θi/η − cos θt, differentiated: dwi = −dwo/η + μ·dn + dμ·n,
    /// dμ = (1/η − cos θi/(η² cos θt))·d(cos θi), d(cos θi) = dwo·n + wo·dn (as pbrt-v4 does).
    pub fn refracted(
        &self,
        (d, wi): (Vec3, Vec3),
        n: Vec3,
        eta: f32,
        f: &SurfaceFootprint,
        dn: (Vec3, Vec3),
    ) -> Self {
        let wo = -d;
        let cos_i = wo.dot(n);
        let cos_t = wi.dot(n).abs().max(1e-6);
        let mu = cos_i / eta - cos_t;
        let dmu_dcos = 1.0 / eta - cos_i / (eta * eta * cos_t);
        let bend = |offset: Offset, dp: Vec3, dn: Vec3| {
            let dwo = -offset.dir;
            let dcos_i = dwo.dot(n) + wo.dot(dn);
            Offset {
                origin: dp,
                dir: -dwo / eta + mu * dn + dmu_dcos * dcos_i * n,
            }
        };
        RayDifferential {
            x: bend(self.x, f.dpdx, dn.0),
            y: bend(self.y, f.dpdy, dn.1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(v: Vec3) -> Vec3 {
        v.normalize()
    }

    /// Refracting the neighbouring rays themselves (Snell's law exactly, through the normal
    /// moved along dp) and differencing agrees with the differentiated formula to first order:
    /// at a tenth of the offset, within 1% of its size.
    #[test]
    fn refracted_differentials_match_refracting_the_neighbours() {
        let refract = |d: Vec3, n: Vec3, eta: f32| {
            let cos_i = -d.dot(n);
            let cos_t = (1.0 - (1.0 - cos_i * cos_i) / (eta * eta)).sqrt();
            d / eta + (cos_i / eta - cos_t) * n
        };
        let d = unit(Vec3::new(0.3, -1.0, 0.2));
        let n = Vec3::Y;
        let eta = 1.5;
        let wi = refract(d, n, eta);
        // A curved surface: the normal tilts as the point moves along x.
        let f = SurfaceFootprint {
            dpdx: Vec3::new(0.01, 0.0, 0.0),
            dpdy: Vec3::new(0.0, 0.0, 0.01),
            ..SurfaceFootprint::default()
        };
        let dn = (Vec3::new(0.02, 0.0, 0.0), Vec3::ZERO);
        // Direction offsets across d, as between unit directions to first order.
        let across = |v: Vec3| v - v.dot(d) * d;
        let incoming = RayDifferential {
            x: Offset {
                origin: Vec3::ZERO,
                dir: across(Vec3::new(0.01, 0.0, -0.005)),
            },
            y: Offset {
                origin: Vec3::ZERO,
                dir: across(Vec3::new(0.0, 0.003, 0.01)),
            },
        };
        let got = incoming.refracted((d, wi), n, eta, &f, dn);
        let h = 0.1;
        for (offset, dn, got) in [(incoming.x, dn.0, got.x), (incoming.y, dn.1, got.y)] {
            let d2 = unit(d + h * offset.dir);
            let n2 = unit(n + h * dn);
            let want = (refract(d2, n2, eta) - wi) / h;
            assert!(
                (want - got.dir).length() < 0.01 * want.length() + 1e-5,
                "{want} vs {}",
                got.dir
            );
        }
    }
}

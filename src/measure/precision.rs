//! The f32 path's intersection error, measured against the f64 reference on the rays a render
//! casts: the distribution of |Δt|/t over camera rays, how often the two disagree on hit or miss
//! and on which primitive is hit, and how often they disagree on the shadow rays from the hits.

use rayon::prelude::*;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::integrator::shade::{LightTarget, shadow_ray};
use crate::integrator::surface::surface_point;
use crate::material::Shading;
use crate::measure::reference::Reference;
use crate::sampler::pixel_center;
use crate::scene::Scene;

/// Quantiles of a set of non-negative errors.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Distribution {
    /// Number of values.
    pub count: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// 99th percentile.
    pub p99: f64,
    /// 99.9th percentile.
    pub p999: f64,
    /// Largest value.
    pub max: f64,
}

impl Distribution {
    /// The quantiles of `values` (sorted in place; NaN counts as +∞).
    pub fn of(values: &mut [f64]) -> Distribution {
        if values.is_empty() {
            return Distribution::default();
        }
        values.sort_by(|a, b| a.total_cmp(b));
        let n = values.len();
        let at = |q: f64| values[((q * (n - 1) as f64).round() as usize).min(n - 1)];
        Distribution {
            count: n,
            mean: values.iter().sum::<f64>() / n as f64,
            median: at(0.5),
            p99: at(0.99),
            p999: at(0.999),
            max: values[n - 1],
        }
    }
}

/// What the f32 path and the f64 reference disagree on.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrecisionReport {
    /// Camera rays compared.
    pub camera_rays: u64,
    /// Camera rays both paths hit.
    pub both_hit: u64,
    /// Camera rays one path hits and the other misses.
    pub hit_mismatch: u64,
    /// Camera rays both hit, on different primitives (a shared edge can give either, correctly).
    pub prim_mismatch: u64,
    /// |t32 − t64| / t64 over the rays both hit.
    pub relative_t_error: Distribution,
    /// Shadow rays compared (from each f32 camera hit to each shadow-casting light).
    pub shadow_rays: u64,
    /// Shadow rays that one path finds occluded and the other does not.
    pub shadow_mismatch: u64,
}

/// Compares the camera rays through the centres of at most `max_rays` pixels (every k-th pixel
/// of every k-th row, k as small as that allows), and the shadow rays from their hits. Runs on
/// the current rayon pool.
pub fn measure(
    scene: &Scene,
    accel: &Accel,
    reference: &Reference,
    camera: &Camera,
    max_rays: usize,
) -> PrecisionReport {
    let pixels = u64::from(camera.width) * u64::from(camera.height);
    let stride = ((pixels as f64 / max_rays.max(1) as f64).sqrt().ceil() as u32).max(1);
    let rows: Vec<u32> = (0..camera.height).step_by(stride as usize).collect();
    let casts_shadows = scene.settings.shadows;
    let per_row: Vec<(PrecisionReport, Vec<f64>)> = rows
        .par_iter()
        .map(|&y| {
            let mut report = PrecisionReport::default();
            let mut errors = Vec::new();
            for x in (0..camera.width).step_by(stride as usize) {
                let centre = pixel_center(x, y);
                let ray = camera.ray(centre.x, centre.y);
                report.camera_rays += 1;
                let (fast, exact) = (accel.intersect(&ray), reference.closest(&ray));
                let hit = match (fast, exact) {
                    (Some(fast), Some(exact)) => {
                        report.both_hit += 1;
                        report.prim_mismatch += u64::from(fast.prim != exact.prim);
                        errors.push((f64::from(fast.t) - exact.t).abs() / exact.t);
                        fast
                    }
                    (None, None) => continue,
                    _ => {
                        report.hit_mismatch += 1;
                        continue;
                    }
                };
                if !casts_shadows {
                    continue;
                }
                let sp = surface_point(scene, accel, &ray, &hit);
                let smooth = scene.shading_of(sp.material) != Shading::Flat;
                for light in scene.lights.iter().filter(|l| l.casts_shadows) {
                    let shadow = shadow_ray(LightTarget::of(light), &sp, smooth);
                    report.shadow_rays += 1;
                    report.shadow_mismatch +=
                        u64::from(accel.occluded(&shadow) != reference.any_hit(&shadow));
                }
            }
            (report, errors)
        })
        .collect();
    let mut total = PrecisionReport::default();
    let mut errors = Vec::new();
    for (r, e) in per_row {
        total.camera_rays += r.camera_rays;
        total.both_hit += r.both_hit;
        total.hit_mismatch += r.hit_mismatch;
        total.prim_mismatch += r.prim_mismatch;
        total.shadow_rays += r.shadow_rays;
        total.shadow_mismatch += r.shadow_mismatch;
        errors.extend(e);
    }
    total.relative_t_error = Distribution::of(&mut errors);
    total
}

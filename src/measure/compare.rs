//! Ray tracing against rasterization (SPEC §8): both paths render the same scene, camera,
//! materials, lights and shading code, and this module measures where they differ — which
//! primitive each pixel sees and at what depth (one sample at each pixel centre), and how the
//! images differ (mean FLIP through `nv-flip`, PSNR) — and draws the FLIP heat-map.

use std::path::Path;

use rayon::prelude::*;

use crate::accel::Accel;
use crate::camera::Camera;
use crate::error::Result;
use crate::film::Film;
use crate::film::sample_buffer::{NO_PRIM, SampleBuffer};
use crate::film::window::PixelWindow;
use crate::job::options::RenderOptions;
use crate::job::render::{RenderStats, render};
use crate::measure::image_metrics::{ImageDifference, image_difference};
use crate::raster::{RasterOptions, RasterStats, raster, visibility};
use crate::sampler::Samples;
use crate::scene::PrimRef;
use crate::scene::Scene;

/// Neighbouring pixels whose depths differ by more than this fraction lie across an occlusion
/// boundary (a silhouette within one surface), not on one continuous surface.
pub const DEPTH_JUMP: f32 = 0.05;

/// The largest barycentric weight of the third vertex at which a point still counts as on the
/// edge two triangles share (float rounding of the two paths' edge tests is ~1e-7).
pub const EDGE_TIE: f32 = 1e-6;

/// One pixel centre's answer: primitive, ray distance, barycentrics.
type Seen = (u32, f32, [f32; 3]);

fn seen(ids: &SampleBuffer, i: usize) -> Seen {
    (ids.prim(i), ids.depth(i), ids.bary(i))
}

/// How well the two paths agree on visibility.
#[derive(Clone, Debug, PartialEq)]
pub struct Coverage {
    /// Pixels compared.
    pub pixels: usize,
    /// Pixels where both see the same primitive (or both the background).
    pub agreeing: usize,
    /// Disagreeing pixels within 1 px of a silhouette in either image.
    pub silhouette: usize,
    /// Other disagreeing pixels whose centre lies on the edge two adjacent triangles share, to
    /// rounding: both paths see the same point, and which triangle owns it is decided by the
    /// last bits of two different computations.
    pub edge_ties: usize,
    /// 99th percentile of |depth_raster − depth_trace| / depth_trace over agreeing hit pixels
    /// (`None` when no pixel hits anything).
    pub depth_rel_err_p99: Option<f64>,
    /// The largest of those relative depth errors.
    pub depth_rel_err_max: Option<f64>,
    /// The disagreeing pixels away from every silhouette (x, y within the window).
    pub interior: Vec<(u32, u32)>,
}

impl Coverage {
    /// Fraction of pixels whose primitive id agrees.
    pub fn agreement(&self) -> f64 {
        self.agreeing as f64 / self.pixels.max(1) as f64
    }

    /// Disagreeing pixels neither on a silhouette nor on a shared edge: each one is a visibility
    /// bug (or geometry that z-fights in the scene itself).
    pub fn interior_disagreements(&self) -> usize {
        self.interior.len()
    }
}

/// Everything `raio compare` reports.
pub struct Comparison {
    /// The ray-traced image.
    pub trace: Film,
    /// The rasterized image.
    pub raster: Film,
    /// Tracer cost.
    pub trace_stats: RenderStats,
    /// Rasterizer cost, levels of detail and fragment counts.
    pub raster_stats: RasterStats,
    /// Visibility agreement at the pixel centres.
    pub coverage: Coverage,
    /// Image difference.
    pub difference: ImageDifference,
    /// What the tracer sees at each pixel centre (one sample per pixel, row by row).
    pub trace_ids: SampleBuffer,
    /// What the rasterizer sees at each pixel centre (one sample per pixel, row by row).
    pub raster_ids: SampleBuffer,
}

impl Comparison {
    /// The numbers `raio compare --json` prints (and `raio.compare` returns), for the scene
    /// from `source` at `spp` samples, with or without secondary effects and back faces.
    pub fn metrics(
        &self,
        source: &Path,
        spp: u32,
        secondary_effects: bool,
        cull_back_faces: bool,
    ) -> serde_json::Value {
        let cov = &self.coverage;
        let raster = &self.raster_stats;
        serde_json::json!({
            "scene": source.display().to_string(),
            "width": self.trace.width,
            "height": self.trace.height,
            "spp": spp,
            "secondary_effects": secondary_effects,
            "cull_back_faces": cull_back_faces,
            "pixels": cov.pixels,
            "coverage_agreement": cov.agreement(),
            "disagreeing_pixels": cov.pixels - cov.agreeing,
            "silhouette_pixels": cov.silhouette,
            "edge_ties": cov.edge_ties,
            "interior_disagreements": cov.interior_disagreements(),
            "depth_rel_err_p99": cov.depth_rel_err_p99,
            "depth_rel_err_max": cov.depth_rel_err_max,
            "mean_flip": self.difference.mean_flip,
            "psnr_db": self.difference.psnr_db,
            "trace_seconds": self.trace_stats.time.as_secs_f64(),
            "raster_seconds": (raster.raster_time + raster.shade_time).as_secs_f64(),
            "triangles": raster.triangles,
            "fragments": raster.fragments,
            "method": raster.method.name(),
            "edges": raster.scan.edges,
            "scan_lines": raster.scan.scan_lines,
            "spans": raster.scan.spans,
            "areas": raster.areas.areas,
            "areas_subdivided": raster.areas.subdivided,
            "spheres": raster.spheres,
        })
    }
}

/// The tracer's primitive and depth at every pixel centre of `window`, row by row.
pub fn trace_ids(accel: &Accel, camera: &Camera, window: PixelWindow) -> SampleBuffer {
    let mut ids = SampleBuffer::new(camera, window.rows(), &Samples::CENTRES);
    let row = window.width() as usize;
    ids.rays
        .par_chunks(row)
        .zip(ids.hits.par_chunks_mut(row))
        .for_each(|(rays, hits)| accel.intersect_batch(rays, hits));
    ids
}

/// The rasterizer's primitive and depth at every pixel centre of `window`, row by row.
pub fn raster_ids(
    scene: &Scene,
    camera: &Camera,
    window: PixelWindow,
    options: &RasterOptions,
) -> SampleBuffer {
    visibility(scene, camera, window, &Samples::CENTRES, options).0
}

/// True when the two paths saw two triangles sharing an edge (two bit-identical vertices) and
/// both hit points lie on it to rounding (weight at most [`EDGE_TIE`] on the third vertex).
fn on_shared_edge(scene: &Scene, accel: &Accel, a: Seen, b: Seen) -> bool {
    let corners = |prim: u32| {
        let corners = scene.triangle_corners(accel.prim_ref(prim))?;
        Some(corners.map(|p| p.to_array().map(f32::to_bits)))
    };
    if a.0 == NO_PRIM || b.0 == NO_PRIM {
        return false;
    }
    let (Some(ta), Some(tb)) = (corners(a.0), corners(b.0)) else {
        return false;
    };
    // The vertex of each triangle that the other lacks must carry no weight.
    let lone = |t: &[[u32; 3]; 3], other: &[[u32; 3]; 3]| -> Vec<usize> {
        (0..3).filter(|&k| !other.contains(&t[k])).collect()
    };
    let (la, lb) = (lone(&ta, &tb), lone(&tb, &ta));
    la.len() == 1 && lb.len() == 1 && a.2[la[0]] <= EDGE_TIE && b.2[lb[0]] <= EDGE_TIE
}

/// The surface a primitive belongs to: a mesh, a sphere or a plane (or the background).
fn surface(accel: &Accel, prim: u32) -> Option<PrimRef> {
    (prim != NO_PRIM).then(|| accel.prim_ref(prim).surface())
}

/// Pixels on a silhouette: a 4-neighbour sees another surface (or the background), or the same
/// surface across a depth jump of more than [`DEPTH_JUMP`].
fn silhouettes(accel: &Accel, ids: &SampleBuffer, (w, h): (usize, usize)) -> Vec<bool> {
    let surfaces: Vec<Option<PrimRef>> = (0..ids.len())
        .map(|i| surface(accel, ids.prim(i)))
        .collect();
    let mut mask = vec![false; w * h];
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            let mut neighbours = [None; 4];
            if x > 0 {
                neighbours[0] = Some(i - 1);
            }
            if x + 1 < w {
                neighbours[1] = Some(i + 1);
            }
            if y > 0 {
                neighbours[2] = Some(i - w);
            }
            if y + 1 < h {
                neighbours[3] = Some(i + w);
            }
            mask[i] = neighbours.into_iter().flatten().any(|j| {
                if surfaces[i] != surfaces[j] {
                    return true;
                }
                let (a, b) = (ids.depth(i), ids.depth(j));
                a.is_finite() && b.is_finite() && (a - b).abs() > DEPTH_JUMP * a.min(b)
            });
        }
    }
    mask
}

/// True when some pixel within 1 px (the 3×3 block) of (x, y) is set in `mask`.
fn near(mask: &[bool], w: usize, h: usize, x: usize, y: usize) -> bool {
    (y.saturating_sub(1)..(y + 2).min(h))
        .any(|j| (x.saturating_sub(1)..(x + 2).min(w)).any(|i| mask[j * w + i]))
}

/// Compares the two paths' primitive ids and depths over `window` (both buffers hold its pixel
/// centres row by row).
pub fn coverage(
    scene: &Scene,
    accel: &Accel,
    window: PixelWindow,
    trace: &SampleBuffer,
    raster: &SampleBuffer,
) -> Coverage {
    let (w, h) = (window.width() as usize, window.height() as usize);
    let trace_edges = silhouettes(accel, trace, (w, h));
    let raster_edges = silhouettes(accel, raster, (w, h));
    let mut agreeing = 0;
    let mut silhouette = 0;
    let mut edge_ties = 0;
    let mut interior = Vec::new();
    let mut errors = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if trace.prim(i) == raster.prim(i) {
                agreeing += 1;
                let (d_trace, d_raster) = (f64::from(trace.depth(i)), f64::from(raster.depth(i)));
                if d_trace.is_finite() {
                    errors.push((d_raster - d_trace).abs() / d_trace.abs().max(f64::MIN_POSITIVE));
                }
            } else if near(&trace_edges, w, h, x, y) || near(&raster_edges, w, h, x, y) {
                silhouette += 1;
            } else if on_shared_edge(scene, accel, seen(trace, i), seen(raster, i)) {
                edge_ties += 1;
            } else {
                interior.push((x as u32, y as u32));
            }
        }
    }
    errors.sort_by(f64::total_cmp);
    let p99 = (!errors.is_empty()).then(|| {
        let rank = (0.99 * errors.len() as f64).ceil() as usize;
        errors[rank.clamp(1, errors.len()) - 1]
    });
    Coverage {
        pixels: w * h,
        agreeing,
        silhouette,
        edge_ties,
        depth_rel_err_p99: p99,
        depth_rel_err_max: errors.last().copied(),
        interior,
    }
}

/// Renders the scene through both paths with the same options and measures the difference.
pub fn compare(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    options: &RenderOptions,
    raster_options: &RasterOptions,
) -> Result<Comparison> {
    // A cross-check of visibility: the tracer draws as the rasterizer can, through the pinhole
    // and with every pixel's full sample set.
    let camera = &camera.pinhole();
    let options = &RenderOptions {
        adaptive: None,
        ..options.clone()
    };
    let (trace_film, trace_stats) = render(scene, accel, camera, options)?;
    let (raster_film, raster_stats) = raster(scene, accel, camera, options, raster_options)?;
    let window = options.window(camera);
    let pool = options.thread_pool()?;
    let (traced, rasterized) = pool.install(|| {
        (
            trace_ids(accel, camera, window),
            raster_ids(scene, camera, window, raster_options),
        )
    });
    let difference = image_difference(&trace_film, &raster_film)?;
    Ok(Comparison {
        coverage: coverage(scene, accel, window, &traced, &rasterized),
        trace_ids: traced,
        raster_ids: rasterized,
        trace: trace_film,
        raster: raster_film,
        trace_stats,
        raster_stats,
        difference,
    })
}

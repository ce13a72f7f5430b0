//! Ray tracing against rasterization (SPEC §8): both paths render the same scene, camera,
//! materials, lights and shading code, and this module measures where they differ — which
//! primitive each pixel sees and at what depth (one sample at each pixel centre), and how the
//! images differ (mean FLIP through `nv-flip`, PSNR) — and draws the FLIP heat-map.

use rayon::prelude::*;

use crate::accel::{Accel, PrimRef};
use crate::camera::Camera;
use crate::error::Result;
use crate::film::Film;
use crate::raster::{NO_PRIM, RasterOptions, RasterStats, Samples, raster, visibility};
use crate::render::{PixelWindow, RenderOptions, RenderStats, render};
use crate::scene::Scene;

/// Neighbouring pixels whose depths differ by more than this fraction lie across an occlusion
/// boundary (a silhouette within one surface), not on one continuous surface.
pub const DEPTH_JUMP: f32 = 0.05;

/// The largest barycentric weight of the third vertex at which a point still counts as on the
/// edge two triangles share (float rounding of the two paths' edge tests is ~1e-7).
pub const EDGE_TIE: f32 = 1e-6;

/// What one path sees at each pixel centre: primitive id and ray distance.
#[derive(Clone, Debug, PartialEq)]
pub struct IdBuffer {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Primitive ids, [`NO_PRIM`] for the background.
    pub prim: Vec<u32>,
    /// Ray distance of the hit, +∞ for the background.
    pub depth: Vec<f32>,
    /// Barycentric weights of the hit on a triangle.
    pub bary: Vec<[f32; 3]>,
}

/// One pixel centre's answer: primitive, ray distance, barycentrics.
type Seen = (u32, f32, [f32; 3]);

impl IdBuffer {
    fn seen(&self, i: usize) -> Seen {
        (self.prim[i], self.depth[i], self.bary[i])
    }

    fn new(window: PixelWindow, seen: impl Iterator<Item = Seen>) -> IdBuffer {
        let mut ids = IdBuffer {
            width: window.x1 - window.x0,
            height: window.y1 - window.y0,
            prim: Vec::new(),
            depth: Vec::new(),
            bary: Vec::new(),
        };
        for (prim, depth, bary) in seen {
            ids.prim.push(prim);
            ids.depth.push(depth);
            ids.bary.push(bary);
        }
        ids
    }
}

/// Nothing seen.
const MISS: Seen = (NO_PRIM, f32::INFINITY, [0.0; 3]);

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

/// How the two images differ.
#[derive(Clone, Debug, PartialEq)]
pub struct ImageDifference {
    /// Mean FLIP error (0 identical, 1 most different).
    pub mean_flip: f64,
    /// PSNR of the 8-bit sRGB images, dB; `None` when they are identical.
    pub psnr_db: Option<f64>,
    /// The FLIP error map through the magma colour map, 8-bit RGB rows from the top.
    pub heat_map: Vec<u8>,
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
    /// What the tracer sees at each pixel centre.
    pub trace_ids: IdBuffer,
    /// What the rasterizer sees at each pixel centre.
    pub raster_ids: IdBuffer,
}

/// The tracer's primitive and depth at every pixel centre of `window`.
pub fn trace_ids(accel: &Accel, camera: &Camera, window: PixelWindow) -> IdBuffer {
    let rows: Vec<Vec<Seen>> = (window.y0..window.y1)
        .into_par_iter()
        .map(|y| {
            (window.x0..window.x1)
                .map(|x| {
                    let ray = camera.ray(f64::from(x) + 0.5, f64::from(y) + 0.5);
                    accel
                        .intersect(&ray)
                        .map_or(MISS, |h| (h.prim, h.t * ray.dir.length(), h.bary))
                })
                .collect()
        })
        .collect();
    IdBuffer::new(window, rows.into_iter().flatten())
}

/// The rasterizer's primitive and depth at every pixel centre of `window`.
pub fn raster_ids(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    window: PixelWindow,
    options: &RasterOptions,
) -> IdBuffer {
    let (vis, _) = visibility(scene, camera, window, &Samples::CENTRES, options);
    let seen = (0..vis.prim.len()).map(|i| match vis.hit(scene, accel, camera, i) {
        (ray, Some(hit)) => (hit.prim, hit.t * ray.dir.length(), hit.bary),
        (_, None) => MISS,
    });
    IdBuffer::new(window, seen)
}

/// True when the two paths saw two triangles sharing an edge (two bit-identical vertices) and
/// both hit points lie on it to rounding (weight at most [`EDGE_TIE`] on the third vertex).
fn on_shared_edge(scene: &Scene, accel: &Accel, a: Seen, b: Seen) -> bool {
    let corners = |prim: u32| match accel.prim_ref(prim) {
        PrimRef::Triangle { mesh, triangle } => {
            let m = &scene.meshes[mesh];
            Some(
                m.triangles[triangle].map(|k| m.positions[k as usize].to_array().map(f32::to_bits)),
            )
        }
        _ => None,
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
    (prim != NO_PRIM).then(|| match accel.prim_ref(prim) {
        PrimRef::Triangle { mesh, .. } => PrimRef::Triangle { mesh, triangle: 0 },
        other => other,
    })
}

/// Pixels on a silhouette: a 4-neighbour sees another surface (or the background), or the same
/// surface across a depth jump of more than [`DEPTH_JUMP`].
fn silhouettes(accel: &Accel, ids: &IdBuffer) -> Vec<bool> {
    let (w, h) = (ids.width as usize, ids.height as usize);
    let surfaces: Vec<Option<PrimRef>> = ids.prim.iter().map(|&p| surface(accel, p)).collect();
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
                let (a, b) = (ids.depth[i], ids.depth[j]);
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

/// Compares the two paths' primitive ids and depths.
pub fn coverage(scene: &Scene, accel: &Accel, trace: &IdBuffer, raster: &IdBuffer) -> Coverage {
    let (w, h) = (trace.width as usize, trace.height as usize);
    let trace_edges = silhouettes(accel, trace);
    let raster_edges = silhouettes(accel, raster);
    let mut agreeing = 0;
    let mut silhouette = 0;
    let mut edge_ties = 0;
    let mut interior = Vec::new();
    let mut errors = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let i = y * w + x;
            if trace.prim[i] == raster.prim[i] {
                agreeing += 1;
                let (d_trace, d_raster) = (f64::from(trace.depth[i]), f64::from(raster.depth[i]));
                if d_trace.is_finite() {
                    errors.push((d_raster - d_trace).abs() / d_trace.abs().max(f64::MIN_POSITIVE));
                }
            } else if near(&trace_edges, w, h, x, y) || near(&raster_edges, w, h, x, y) {
                silhouette += 1;
            } else if on_shared_edge(scene, accel, trace.seen(i), raster.seen(i)) {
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

/// Mean FLIP, PSNR and the FLIP heat-map of `test` against `reference` (same size).
pub fn image_difference(reference: &Film, test: &Film) -> Result<ImageDifference> {
    let (mean_flip, heat_map) = crate::image_metrics::flip(test, reference)?;
    let (a, b) = (reference.to_srgb8(), test.to_srgb8());
    let squared: f64 = a
        .iter()
        .zip(&b)
        .map(|(&p, &q)| (f64::from(p) - f64::from(q)).powi(2))
        .sum();
    let mse = squared / a.len().max(1) as f64;
    let psnr_db = (mse > 0.0).then(|| 10.0 * (255.0 * 255.0 / mse).log10());
    Ok(ImageDifference {
        mean_flip,
        psnr_db,
        heat_map,
    })
}

/// Renders the scene through both paths with the same options and measures the difference.
pub fn compare(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    options: &RenderOptions,
    raster_options: &RasterOptions,
) -> Result<Comparison> {
    let (trace_film, trace_stats) = render(scene, accel, camera, options)?;
    let (raster_film, raster_stats) = raster(scene, accel, camera, options, raster_options)?;
    let window = options.window(camera);
    let pool = options.thread_pool()?;
    let (traced, rasterized) = pool.install(|| {
        (
            trace_ids(accel, camera, window),
            raster_ids(scene, accel, camera, window, raster_options),
        )
    });
    let difference = image_difference(&trace_film, &raster_film)?;
    Ok(Comparison {
        coverage: coverage(scene, accel, &traced, &rasterized),
        trace_ids: traced,
        raster_ids: rasterized,
        trace: trace_film,
        raster: raster_film,
        trace_stats,
        raster_stats,
        difference,
    })
}

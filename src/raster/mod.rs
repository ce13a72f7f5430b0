//! The z-buffer rasterizer, the independent cross-check of what the ray tracer sees. Every
//! triangle — mesh triangles, analytic spheres and curved shapes tessellated at a level of detail
//! chosen from their projected size, infinite planes as four triangles with vertices at infinity — goes through
//! the camera's clip-from-world matrix, is clipped in homogeneous space against the near plane
//! and the frustum (widened by the sample filter's reach) before the divide, and covers the same
//! sample positions the tracer traces under a top-left fill rule. A reversed-Z float depth
//! buffer, initialised to the far value, keeps the nearest fragment; ties go to the lower
//! primitive id, as in the tracer. Back faces (N = v1 × v2 from counter-clockwise edges
//! pointing away from the viewer) are removed when asked.
//!
//! The result is the same [`SampleBuffer`] the ray caster fills: per sample, which primitive it
//! sees and where (perspective-correct barycentrics; for planes, plane coordinates turned into a
//! ray parameter). From there on the code is the tracer's: [`crate::integrator::develop::shade`] builds the
//! surface point and shades it, with shadow and reflection rays through the shared BVH. Triangles
//! and planes take their point from the rasterizer's interpolation; a sphere or curved shape takes
//! it from the exact surface under the sample (its tessellation decides only what is visible, and
//! its geometric error is reported).

mod abuffer;
mod clip;
mod instanced;
mod scanline;
mod sources;
mod triangle;
mod warnock;
mod zbuffer;

use std::ops::Range;
use std::time::{Duration, Instant};

use glam::{DMat4, DVec2, DVec3};
use rayon::prelude::*;

use crate::accel::Accel;
use crate::accel::sphere::intersect_sphere;
use crate::camera::Camera;
use crate::error::Result;
use crate::film::Film;
use crate::film::sample_buffer::{NO_PRIM, SampleBuffer, sample_positions};
use crate::film::window::PixelWindow;
use crate::geometry::ray::Ray;
use crate::geometry::tessellate::{
    CurvedLod, SphereLod, Viewer, choose_curved_lod, choose_lod, tessellate, tessellate_curved,
};
use crate::integrator::RayCounts;
use crate::integrator::develop::{Shaded, shade};
use crate::job::options::RenderOptions;
use crate::sampler::Samples;
use crate::scene::alpha::Cutout;
use crate::scene::{Hit, PrimNumbering, PrimRef, Scene};
use clip::view_volume;
use instanced::{along_in, object_ray};
pub use scanline::ScanCounts;
use sources::Frame;
pub use sources::plane_frame;
use triangle::{TriangleCounts, screen_triangles};
pub use warnock::AreaCounts;
use zbuffer::{Band, band_rows, rasterize_band};

/// The most samples one z-buffer band holds; larger images are rasterized in bands of rows.
const BAND_SAMPLES: usize = 1 << 22;

/// The image-space hidden-surface methods of the lecture that fill the sample buffer from
/// projected polygons (the fourth, ray casting, is [`crate::job::render`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// A depth buffer over all samples; each triangle keeps the samples where it is nearest.
    #[default]
    ZBuffer,
    /// Scan line by scan line, with an edge table, an active edge list and in/out flags.
    ScanLine,
    /// Warnock's recursive area subdivision.
    Warnock,
}

impl Method {
    /// Every method, in the order the lecture gives them.
    pub const ALL: [Method; 3] = [Method::ZBuffer, Method::ScanLine, Method::Warnock];

    /// The name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::ZBuffer => "zbuffer",
            Method::ScanLine => "scanline",
            Method::Warnock => "warnock",
        }
    }

    /// The method of a name.
    pub fn from_name(name: &str) -> Option<Method> {
        Method::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// Rasterizer switches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterOptions {
    /// Which hidden-surface method decides what each sample sees.
    pub method: Method,
    /// Remove faces whose normal points away from the viewer (object-space back-face removal).
    pub cull_back_faces: bool,
    /// The largest geometric error a sphere's tessellation may show, pixels.
    pub sphere_tolerance_px: f64,
}

impl Default for RasterOptions {
    fn default() -> Self {
        RasterOptions {
            method: Method::default(),
            cull_back_faces: false,
            sphere_tolerance_px: 0.1,
        }
    }
}

/// What the rasterizer did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RasterStats {
    /// Triangles submitted (mesh, sphere tessellations and plane fans).
    pub triangles: u64,
    /// Triangles removed as back faces.
    pub back_faces: u64,
    /// Triangles entirely outside the view volume.
    pub outside: u64,
    /// Triangles cut by a clip plane.
    pub clipped: u64,
    /// Samples covered by drawn triangles (each depth-tested once: a forward renderer's fragments).
    pub fragments: u64,
    /// Fragments that passed the depth test.
    pub depth_writes: u64,
    /// The method used.
    pub method: Method,
    /// The scan-line method's edges, scan lines and spans.
    pub scan: ScanCounts,
    /// The area subdivision's areas.
    pub areas: AreaCounts,
    /// The level of detail and error of each sphere.
    pub spheres: Vec<SphereLod>,
    /// The level of detail and error of each curved shape.
    pub curved: Vec<CurvedLod>,
    /// Shadow and reflection rays cast while shading.
    pub rays: RayCounts,
    /// Wall time of visibility (z-buffer) work.
    pub raster_time: Duration,
    /// Wall time of shading.
    pub shade_time: Duration,
    /// Threads used.
    pub threads: usize,
}

/// The projected radius in pixels of a sphere, measured at six points of its rim along the
/// camera's axes; `None` when part of it reaches the eye plane.
fn projected_radius_px(camera: &Camera, m: &DMat4, center: DVec3, radius: f64) -> Option<f64> {
    let half = DVec2::new(f64::from(camera.width), f64::from(camera.height)) * 0.5;
    let screen = |p: DVec3| {
        let c = *m * p.extend(1.0);
        (c.w > 0.0 && c.z >= 0.0).then(|| DVec2::new(c.x / c.w, c.y / c.w) * half)
    };
    let middle = screen(center)?;
    let axes = [0, 1, 2].map(|k| camera.world_from_camera.col(k).truncate().as_dvec3());
    let mut largest = 0.0f64;
    for axis in axes {
        for sign in [1.0, -1.0] {
            let rim = screen(center + axis.normalize_or_zero() * radius * sign)?;
            largest = largest.max((rim - middle).length());
        }
    }
    Some(largest)
}

/// The z-buffer pass: what each sample of `window` sees, as a [`SampleBuffer`] (pixels row by
/// row). `threads` bands are rasterized in parallel on the current rayon pool; the result does
/// not depend on how many.
pub fn visibility(
    scene: &Scene,
    camera: &Camera,
    window: PixelWindow,
    samples: &Samples,
    options: &RasterOptions,
) -> (SampleBuffer, RasterStats) {
    let (zbuffer, mut stats) = draw(scene, camera, window, samples, options);
    let start = Instant::now();
    let buffer = zbuffer.sample_buffer(scene, camera, 0..window.height());
    stats.raster_time += start.elapsed();
    (buffer, stats)
}

/// The z-buffer of `window`: every triangle of the scene drawn over its sample positions.
fn draw(
    scene: &Scene,
    camera: &Camera,
    window: PixelWindow,
    samples: &Samples,
    options: &RasterOptions,
) -> (ZBuffer, RasterStats) {
    let start = Instant::now();
    let clip_from_world = camera.clip_from_world_f64();
    let viewer = viewer(camera);
    let (spheres, curved) = levels_of_detail(scene, (camera, viewer), &clip_from_world, options);
    let reach = samples.reach();
    let mut frame = frame(
        scene,
        camera,
        clip_from_world,
        (&spheres, &curved),
        reach,
        options.cull_back_faces,
    );
    let (seen, tolerance) = ((camera, viewer), options.sphere_tolerance_px);
    frame.csg = abuffer::tessellate_csg(scene, seen, &frame.numbering, tolerance);
    frame.instanced_curved = instanced::instanced_curved(scene, seen, &frame.numbering, tolerance);
    let spp = samples.spp.max(1) as usize;
    let positions = sample_positions(&window.rows(), samples);
    let (prim, bary, results) =
        draw_in_bands(&frame, window, spp, &positions, reach, options.method);
    let mut stats = RasterStats {
        spheres,
        curved,
        method: options.method,
        threads: rayon::current_num_threads(),
        ..RasterStats::default()
    };
    add_band_counts(&mut stats, &results);
    stats.raster_time = start.elapsed();
    let zbuffer = ZBuffer {
        window,
        spp,
        numbering: frame.numbering,
        positions,
        prim,
        bary,
    };
    (zbuffer, stats)
}

/// The tessellation level of each sphere and curved shape, from its projected size, so that
/// its geometric error stays within the options' tolerance.
fn levels_of_detail(
    scene: &Scene,
    (camera, viewer): (&Camera, Viewer),
    clip_from_world: &DMat4,
    options: &RasterOptions,
) -> (Vec<SphereLod>, Vec<CurvedLod>) {
    let spheres: Vec<SphereLod> = scene
        .spheres
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (center, radius) = (s.center.as_dvec3(), f64::from(s.radius));
            let size = projected_radius_px(camera, clip_from_world, center, radius);
            choose_lod(i, radius, size, options.sphere_tolerance_px)
        })
        .collect();
    let curved: Vec<CurvedLod> = scene
        .curved
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let (center, radius) = c.shape.bounding_sphere();
            let size = projected_radius_px(camera, clip_from_world, center, radius);
            choose_curved_lod(i, &c.shape, (size, viewer), options.sphere_tolerance_px)
        })
        .collect();
    (spheres, curved)
}

/// The camera's viewer: the eye of a conical projection, the direction of the centre ray of a
/// parallel one (every ray's).
fn viewer(camera: &Camera) -> Viewer {
    match camera.center_of_projection() {
        Some(eye) => Viewer::Eye(eye.as_dvec3()),
        None => {
            let centre = camera.ray(
                0.5 * f64::from(camera.width),
                0.5 * f64::from(camera.height),
            );
            Viewer::Direction(centre.dir.as_dvec3())
        }
    }
}

/// What every band draws from: the projection, the view volume widened by the filter's
/// `reach`, the viewer (for back faces, removed when `cull`), and the spheres and curved
/// shapes tessellated at their levels of detail `lods`.
fn frame<'a>(
    scene: &'a Scene,
    camera: &Camera,
    clip_from_world: DMat4,
    lods: (&[SphereLod], &[CurvedLod]),
    reach: f64,
    cull: bool,
) -> Frame<'a> {
    let (spheres, curved) = lods;
    let viewer = viewer(camera);
    // The frustum, widened so that samples up to `reach` outside the image stay inside it.
    let gx = 1.0 + 2.0 * (reach + 1.0) / f64::from(camera.width);
    let gy = 1.0 + 2.0 * (reach + 1.0) / f64::from(camera.height);
    Frame {
        scene,
        numbering: PrimNumbering::new(scene),
        clip_from_world,
        width: f64::from(camera.width),
        height: f64::from(camera.height),
        planes: view_volume(gx, gy),
        viewer,
        cull,
        cutout: Cutout::new(scene, &PrimNumbering::new(scene)),
        spheres: scene
            .spheres
            .iter()
            .zip(spheres)
            .map(|(s, lod)| {
                tessellate(s.center.as_dvec3(), f64::from(s.radius), lod.level.segments)
            })
            .collect(),
        curved: scene
            .curved
            .iter()
            .zip(curved)
            .map(|(c, lod)| {
                tessellate_curved(&c.shape, lod.level.segments, lod.level.rings, viewer)
            })
            .collect(),
        instanced_curved: Vec::new(),
        csg: Vec::new(),
    }
}

/// Draws `frame` over the samples `positions` (`spp` a pixel) of `window` with `method`, in
/// bands of rows in parallel: the primitive and barycentrics each sample keeps, and each
/// band's counts.
fn draw_in_bands(
    frame: &Frame,
    window: PixelWindow,
    spp: usize,
    positions: &[DVec2],
    reach: f64,
    method: Method,
) -> (Vec<u32>, Vec<[f32; 3]>, Vec<BandCounts>) {
    let n = positions.len();
    let mut depth = vec![0.0f32; n];
    let mut prim = vec![NO_PRIM; n];
    let mut bary = vec![[0.0f32; 3]; n];
    let row = window.width() as usize * spp;
    let rows = window.height() as usize;
    let bands = rayon::current_num_threads()
        .max(n.div_ceil(BAND_SAMPLES))
        .min(rows);
    let rows_per_band = rows.div_ceil(bands);
    let chunk = rows_per_band * row;
    let results: Vec<BandCounts> = positions
        .par_chunks(chunk)
        .zip(depth.par_chunks_mut(chunk))
        .zip(prim.par_chunks_mut(chunk))
        .zip(bary.par_chunks_mut(chunk))
        .enumerate()
        .map(|(b, (((positions, depth), prim), bary))| {
            let y0 = window.y0 + (b * rows_per_band) as u32;
            let mut band = Band {
                window: PixelWindow {
                    x0: window.x0,
                    x1: window.x1,
                    y0,
                    y1: y0 + (positions.len() / row) as u32,
                },
                spp,
                positions,
                depth,
                prim,
                bary,
                fragments: 0,
                depth_writes: 0,
            };
            draw_band(frame, &mut band, reach, method)
        })
        .collect();
    (prim, bary, results)
}

/// Adds the bands' counts `results` to `stats`.
fn add_band_counts(stats: &mut RasterStats, results: &[BandCounts]) {
    // Every band sees every source triangle, so the triangle counts are those of one band.
    if let Some(first) = results.first() {
        stats.triangles = first.triangles.triangles;
        stats.back_faces = first.triangles.back_faces;
        stats.outside = first.triangles.outside;
        stats.clipped = first.triangles.clipped;
    }
    for band in results {
        stats.fragments += band.fragments;
        stats.depth_writes += band.depth_writes;
        stats.scan.edges += band.scan.edges;
        stats.scan.scan_lines += band.scan.scan_lines;
        stats.scan.spans += band.scan.spans;
        stats.areas.areas += band.areas.areas;
        stats.areas.subdivided += band.areas.subdivided;
        stats.areas.leaves += band.areas.leaves;
    }
}

/// What one band's method did.
#[derive(Default)]
struct BandCounts {
    triangles: TriangleCounts,
    fragments: u64,
    depth_writes: u64,
    scan: ScanCounts,
    areas: AreaCounts,
}

/// Resolves one band of samples with `method`: the z-buffer draws triangle by triangle; the
/// scan-line and area-subdivision methods first gather the band's polygon table.
fn draw_band(frame: &Frame, band: &mut Band, reach: f64, method: Method) -> BandCounts {
    if method == Method::ZBuffer {
        let triangles = rasterize_band(frame, band, reach);
        abuffer::draw_csg(frame, band, band_rows(band, reach), reach);
        return BandCounts {
            triangles,
            fragments: band.fragments,
            depth_writes: band.depth_writes,
            ..BandCounts::default()
        };
    }
    let mut polygons = Vec::new();
    let triangles = screen_triangles(frame, band_rows(band, reach), |t| polygons.push(t));
    // Triangles of MASK materials need a depth test per fragment (a discarded fragment shows
    // what lies behind): the z-buffer draws them over the method's result.
    let cutout = frame.cutout.as_ref();
    let (masked, polygons): (Vec<_>, Vec<_>) = polygons
        .into_iter()
        .partition(|t| cutout.is_some_and(|c| c.is_flagged(t.prim)));
    let mut counts = BandCounts {
        triangles,
        ..BandCounts::default()
    };
    match method {
        Method::ScanLine => counts.scan = scanline::scan_band(&polygons, band),
        _ => counts.areas = warnock::subdivide_band(&polygons, band),
    }
    for t in &masked {
        band.draw(t, reach, cutout);
    }
    abuffer::draw_csg(frame, band, band_rows(band, reach), reach);
    counts
}

/// What the z-buffer pass leaves for every sample of its window (row by row): its position, the
/// primitive drawn there ([`NO_PRIM`]: none) and the barycentrics of the point on it.
struct ZBuffer {
    window: PixelWindow,
    spp: usize,
    numbering: PrimNumbering,
    positions: Vec<DVec2>,
    prim: Vec<u32>,
    bary: Vec<[f32; 3]>,
}

impl ZBuffer {
    /// Rows `rows` of the window (counted from its top) as the shared sample buffer: each
    /// sample's camera ray, and the hit the z-buffer found on it in the tracer's terms.
    fn sample_buffer(&self, scene: &Scene, camera: &Camera, rows: Range<u32>) -> SampleBuffer {
        let w = &self.window;
        let per_row = w.width() as usize * self.spp;
        let samples = rows.start as usize * per_row..rows.end as usize * per_row;
        let pixels = PixelWindow {
            y0: w.y0 + rows.start,
            y1: w.y0 + rows.end,
            ..*w
        }
        .rows();
        let positions = self.positions[samples.clone()].to_vec();
        let mut buffer = SampleBuffer::with_positions(camera, pixels, self.spp as u32, positions);
        for (k, i) in samples.enumerate() {
            if self.prim[i] != NO_PRIM {
                let ray = &buffer.rays[k];
                buffer.hits[k] = Some(resolve(
                    scene,
                    &self.numbering,
                    ray,
                    self.prim[i],
                    self.bary[i],
                ));
            }
        }
        buffer
    }
}

/// The rasterizer's answer for one sample in the tracer's terms: the ray parameter of the
/// rasterized point on triangles and planes, of the exact surface under the sample on spheres
/// and curved shapes.
fn resolve(scene: &Scene, numbering: &PrimNumbering, ray: &Ray, prim: u32, bary: [f32; 3]) -> Hit {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let along = |q: DVec3| (q - o).dot(d) / d.length_squared();
    let t = match numbering.prim_ref(prim) {
        prim @ (PrimRef::Triangle { .. } | PrimRef::Instanced { .. }) => {
            let corners = scene.triangle_corners_f64(prim).unwrap_or_default();
            let q = corners
                .iter()
                .zip(bary)
                .map(|(c, b)| *c * f64::from(b))
                .sum::<DVec3>();
            along(q)
        }
        PrimRef::Sphere(s) => {
            let s = &scene.spheres[s];
            intersect_sphere(
                ray.origin, ray.dir, s.center, s.radius, ray.t_min, ray.t_max,
            )
            .map_or_else(|| along(s.center.as_dvec3()), f64::from)
        }
        r @ (PrimRef::Curved(_) | PrimRef::InstancedCurved { .. }) => {
            let Some((c, instance)) = scene.curved_of(r) else {
                return Hit { t: 0.0, prim, bary };
            };
            let (o, d) = object_ray(instance, o, d);
            let t = match instance {
                // The world's shapes keep the tracer's f32 entry point (and its bytes).
                None => (c.shape)
                    .intersect(ray.origin, ray.dir, ray.t_min, ray.t_max)
                    .map(f64::from),
                Some(_) => {
                    let range = (f64::from(ray.t_min), f64::from(ray.t_max));
                    c.shape.intersect_f64(o, d, range.0, range.1)
                }
            };
            t.unwrap_or_else(|| along_in(o, d, c.shape.bounding_sphere().0))
        }
        r @ (PrimRef::Csg { .. } | PrimRef::InstancedCsg { .. }) => {
            let Some((c, leaf, instance)) = scene.csg_of(r) else {
                return Hit { t: 0.0, prim, bary };
            };
            // The A-buffer chose the leaf; its exact surface nearest the fragment is the point.
            let fragment = along(glam::Vec3::from_array(bary).as_dvec3());
            let (o, d) = object_ray(instance, o, d);
            c.csg
                .events(o, d)
                .iter()
                .filter(|e| e.leaf == leaf as u32)
                .map(|e| e.t)
                .min_by(|a, b| (a - fragment).abs().total_cmp(&(b - fragment).abs()))
                .unwrap_or(fragment)
        }
        PrimRef::Plane(k) => {
            let (point, tangent, bitangent) = plane_frame(&scene.planes[k]);
            let [u, v, w] = bary.map(f64::from);
            along(point + tangent * (u / w) + bitangent * (v / w))
        }
    };
    Hit {
        t: t as f32,
        prim,
        bary,
    }
}

/// Rasterizes the scene through `camera` and shades every sample with the tracer's code: the
/// same image the tracer makes wherever both see the same thing.
pub fn raster(
    scene: &Scene,
    accel: &Accel,
    camera: &Camera,
    options: &RenderOptions,
    raster_options: &RasterOptions,
) -> Result<(Film, RasterStats)> {
    options.check(camera)?;
    let window = options.window(camera);
    let pool = options.thread_pool()?;
    let samples = options.samples();
    let tracer = options.tracer(scene, accel, camera);
    let (film, stats) = pool.install(|| {
        let (zbuffer, mut stats) = draw(scene, camera, window, &samples, raster_options);
        let start = Instant::now();
        // Row by row: the shared buffer of one row at a time, shaded as the tracer shades.
        let rows: Vec<Shaded> = (0..window.height())
            .into_par_iter()
            .map(|j| {
                let buffer = zbuffer.sample_buffer(scene, camera, j..j + 1);
                shade(&tracer, &buffer, 0..buffer.pixels.len())
            })
            .collect();
        let mut film = Film::new(window.width(), window.height(), options.aov);
        for row in &rows {
            row.write_to(&mut film, &window);
            stats.rays.add(&row.rays);
        }
        stats.shade_time = start.elapsed();
        (film, stats)
    });
    Ok((film, stats))
}

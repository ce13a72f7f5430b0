//! The z-buffer rasterizer, the independent cross-check of what the ray tracer sees. Every
//! triangle — mesh triangles, analytic spheres tessellated at a level of detail chosen from their
//! projected size, infinite planes as four triangles with vertices at infinity — goes through
//! the camera's clip-from-world matrix, is clipped in homogeneous space against the near plane
//! and the frustum (widened by the sample filter's reach) before the divide, and covers the same
//! sample positions the tracer traces under a top-left fill rule. A reversed-Z float depth
//! buffer, initialised to the far value, keeps the nearest fragment; ties go to the lower
//! primitive id, as in the tracer. Back faces (N = v1 × v2 from counter-clockwise edges
//! pointing away from the viewer) are removed when asked.
//!
//! The result is, per sample, which primitive it sees and where (perspective-correct
//! barycentrics, or plane coordinates). From there on the code is the tracer's:
//! [`Tracer::shade_hit`] builds the surface point and shades it, with shadow and reflection rays
//! through the shared BVH. Triangles and planes take their point from the rasterizer's
//! interpolation; a sphere takes it from the exact sphere under the sample (its tessellation
//! decides only what is visible, and its geometric error is reported).

use std::time::{Duration, Instant};

use glam::{DMat4, DVec2, DVec3, DVec4, Vec2, Vec3};
use rayon::prelude::*;

use crate::accel::sphere::intersect_sphere;
use crate::accel::{Accel, Hit, PrimRef};
use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::film::Film;
use crate::ray::Ray;
use crate::render::{PixelWindow, RenderOptions, check_size};
use crate::sampler::{PixelFilter, SamplePattern, pixel_offsets};
use crate::scene::{Plane, Scene};
use crate::tessellate::{SphereLod, choose_lod, tessellate};
use crate::trace::{RayCounts, Tracer};

/// No primitive: the sample sees the background.
pub const NO_PRIM: u32 = u32::MAX;
/// The most samples one z-buffer band holds; larger images are rasterized in bands of rows.
const BAND_SAMPLES: usize = 1 << 22;

/// Rasterizer switches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RasterOptions {
    /// Remove faces whose normal points away from the viewer (object-space back-face removal).
    pub cull_back_faces: bool,
    /// The largest geometric error a sphere's tessellation may show, pixels.
    pub sphere_tolerance_px: f64,
}

impl Default for RasterOptions {
    fn default() -> Self {
        RasterOptions {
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
    /// The level of detail and error of each sphere.
    pub spheres: Vec<SphereLod>,
    /// Shadow and reflection rays cast while shading.
    pub rays: RayCounts,
    /// Wall time of visibility (z-buffer) work.
    pub raster_time: Duration,
    /// Wall time of shading.
    pub shade_time: Duration,
    /// Threads used.
    pub threads: usize,
}

/// The z-buffer pass over a window of the image: per sample, its raster position, the reversed
/// depth (1 on the near plane, 0 on the far plane, 0 where nothing was drawn), the primitive
/// seen and the barycentrics of the point on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Visibility {
    /// The pixels covered.
    pub window: PixelWindow,
    /// Samples per pixel; sample `s` of pixel (x, y) is at index ((y − y0)·w + x − x0)·spp + s.
    pub spp: u32,
    /// Raster positions of the samples ((0, 0) the image's top-left corner).
    pub positions: Vec<DVec2>,
    /// Reversed depth, 1 − z_ndc.
    pub depth: Vec<f32>,
    /// Primitive ids (the BVH's numbering), [`NO_PRIM`] for the background.
    pub prim: Vec<u32>,
    /// Where on the primitive: barycentric weights of a mesh triangle's vertices; for a plane,
    /// homogeneous coordinates (u·w, v·w, w) of the point P + u·T + v·B in the plane's frame
    /// ([`plane_frame`]); unused for spheres.
    pub bary: Vec<[f32; 3]>,
}

/// Where the samples are: the tracer's sample positions ([`pixel_offsets`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Samples {
    /// Samples per pixel.
    pub spp: u32,
    /// Seed of the pattern.
    pub seed: u64,
    /// Stratified or centre-and-grid.
    pub pattern: SamplePattern,
    /// Reconstruction filter the stratified samples are placed by.
    pub filter: PixelFilter,
}

impl Samples {
    /// One sample at each pixel centre.
    pub const CENTRES: Samples = Samples {
        spp: 1,
        seed: 0,
        pattern: SamplePattern::Stratified,
        filter: PixelFilter::Tent,
    };

    /// How far (pixels) a sample may lie from its pixel's centre.
    fn reach(&self) -> f64 {
        match (self.spp, self.pattern, self.filter) {
            (0 | 1, _, _) => 0.0,
            (_, SamplePattern::CenterGrid, _) | (_, _, PixelFilter::Box) => 0.5,
            (_, _, PixelFilter::Tent) => 1.0,
        }
    }
}

/// A vertex during clipping: clip coordinates and its weights over the source triangle's three
/// homogeneous vertices (both linear in 4-space, so clipping interpolates them alike).
#[derive(Clone, Copy, Debug)]
struct ClipVertex {
    clip: DVec4,
    weights: DVec3,
}

/// A vertex after the divide: raster position, reversed depth, 1/w and the weights over w.
#[derive(Clone, Copy, Debug)]
struct ScreenVertex {
    p: DVec2,
    depth: f64,
    inv_w: f64,
    weights: DVec3,
}

/// A triangle to draw: its primitive id, homogeneous world vertices, the attribute each vertex
/// carries (interpolated perspective-correctly into [`Visibility::bary`]) and whether back-face
/// removal may discard it.
struct Source {
    prim: u32,
    vertices: [DVec4; 3],
    attributes: [DVec3; 3],
    cullable: bool,
}

/// Barycentric basis: a triangle's vertex k carries the k-th unit vector.
const BARYCENTRIC: [DVec3; 3] = [DVec3::X, DVec3::Y, DVec3::Z];

/// A point of the plane and two unit tangents T, B spanning it (B = N × T).
pub fn plane_frame(plane: &Plane) -> (DVec3, DVec3, DVec3) {
    let normal = plane.normal.as_dvec3();
    let tangent = normal.any_orthonormal_vector();
    (plane.point.as_dvec3(), tangent, normal.cross(tangent))
}

/// Where the viewer is, for back-face removal: the eye of a conical projection, or the
/// direction of projection of a parallel one.
#[derive(Clone, Copy, Debug)]
enum Viewer {
    Eye(DVec3),
    Direction(DVec3),
}

/// Everything the triangle loop needs, fixed for one frame.
struct Frame<'a> {
    scene: &'a Scene,
    clip_from_world: DMat4,
    width: f64,
    height: f64,
    planes: [DVec4; 6],
    viewer: Viewer,
    cull: bool,
    spheres: Vec<(Vec<DVec3>, Vec<[u32; 3]>)>,
}

impl Frame<'_> {
    /// Calls `draw` with every triangle of the scene, in primitive-id order.
    fn for_each_source(&self, mut draw: impl FnMut(&Source)) {
        let mut prim = 0u32;
        for mesh in &self.scene.meshes {
            for tri in &mesh.triangles {
                let vertices = tri.map(|i| mesh.positions[i as usize].as_dvec3().extend(1.0));
                draw(&Source {
                    prim,
                    vertices,
                    attributes: BARYCENTRIC,
                    cullable: true,
                });
                prim += 1;
            }
        }
        for (positions, triangles) in &self.spheres {
            for tri in triangles {
                let vertices = tri.map(|i| positions[i as usize].extend(1.0));
                draw(&Source {
                    prim,
                    vertices,
                    attributes: BARYCENTRIC,
                    cullable: true,
                });
            }
            prim += 1;
        }
        for plane in &self.scene.planes {
            // The whole plane as four triangles fanned around a point, each reaching two
            // vertices at infinity (w = 0): homogeneous clipping cuts them to what is seen.
            // Each vertex carries its plane coordinates homogeneously, (u·w, v·w, w).
            let (point, tangent, bitangent) = plane_frame(plane);
            let center = point.extend(1.0);
            let dirs = [tangent, bitangent, -tangent, -bitangent].map(|d| d.extend(0.0));
            let uv = [DVec3::X, DVec3::Y, DVec3::NEG_X, DVec3::NEG_Y];
            for k in 0..4 {
                draw(&Source {
                    prim,
                    vertices: [center, dirs[k], dirs[(k + 1) % 4]],
                    attributes: [DVec3::Z, uv[k], uv[(k + 1) % 4]],
                    cullable: false,
                });
            }
            prim += 1;
        }
    }

    /// True when the triangle faces away from the viewer (the lecture's v·N ≥ 0).
    fn is_back_face(&self, v: &[DVec4; 3]) -> bool {
        let [p0, p1, p2] = v.map(|p| p.truncate());
        let normal = (p1 - p0).cross(p2 - p0);
        let view = match self.viewer {
            Viewer::Eye(eye) => p0 - eye,
            Viewer::Direction(d) => d,
        };
        view.dot(normal) >= 0.0
    }
}

/// Clips the polygon in `poly` against `plane` (inside where plane · clip ≥ 0), into `out`.
fn clip_polygon(poly: &[ClipVertex], plane: DVec4, out: &mut Vec<ClipVertex>) {
    out.clear();
    for (i, &a) in poly.iter().enumerate() {
        let b = poly[(i + 1) % poly.len()];
        let da = plane.dot(a.clip);
        let db = plane.dot(b.clip);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            out.push(ClipVertex {
                clip: a.clip + (b.clip - a.clip) * t,
                weights: a.weights + (b.weights - a.weights) * t,
            });
        }
    }
}

/// The signed doubled area of (a, b, p), computed with the edge's endpoints in a fixed order so
/// that the two triangles sharing an edge see exactly opposite values (no gaps, no overlaps).
fn edge_function(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let orient = |a: DVec2, b: DVec2| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    if (a.x, a.y) < (b.x, b.y) {
        orient(a, b)
    } else {
        -orient(b, a)
    }
}

/// The top-left rule for a triangle of positive area in raster space (y down): a sample exactly
/// on an edge belongs to it only when the edge is a top edge (horizontal, going right) or a left
/// edge (going up).
fn owns_edge(a: DVec2, b: DVec2) -> bool {
    (a.y == b.y && b.x > a.x) || b.y < a.y
}

/// One band of the z-buffer: samples of rows y0..y1 of the window.
struct Band<'a> {
    window: PixelWindow,
    spp: usize,
    positions: &'a [DVec2],
    depth: &'a mut [f32],
    prim: &'a mut [u32],
    bary: &'a mut [[f32; 3]],
    fragments: u64,
    depth_writes: u64,
}

impl Band<'_> {
    /// Draws one screen triangle of primitive `prim`.
    fn draw(&mut self, prim: u32, tri: [ScreenVertex; 3], reach: f64) {
        let mut v = tri;
        let mut area = edge_function(v[0].p, v[1].p, v[2].p);
        if area.is_nan() || area == 0.0 {
            return;
        }
        if area < 0.0 {
            v.swap(1, 2);
            area = -area;
        }
        let min = v[0].p.min(v[1].p).min(v[2].p);
        let max = v[0].p.max(v[1].p).max(v[2].p);
        let w = self.window;
        // Pixel (x, y)'s samples lie within `reach` of (x + 0.5, y + 0.5).
        let x0 = ((min.x - 0.5 - reach).floor().max(f64::from(w.x0))) as u32;
        let y0 = ((min.y - 0.5 - reach).floor().max(f64::from(w.y0))) as u32;
        let x1 = ((max.x - 0.5 + reach).ceil() + 1.0).min(f64::from(w.x1)) as u32;
        let y1 = ((max.y - 0.5 + reach).ceil() + 1.0).min(f64::from(w.y1)) as u32;
        let owns = [
            owns_edge(v[1].p, v[2].p),
            owns_edge(v[2].p, v[0].p),
            owns_edge(v[0].p, v[1].p),
        ];
        let inside = |e: f64, k: usize| e > 0.0 || (e == 0.0 && owns[k]);
        let row_pixels = (w.x1 - w.x0) as usize;
        for y in y0..y1 {
            for x in x0..x1 {
                let first = ((y - w.y0) as usize * row_pixels + (x - w.x0) as usize) * self.spp;
                for i in first..first + self.spp {
                    let p = self.positions[i];
                    let e = [
                        edge_function(v[1].p, v[2].p, p),
                        edge_function(v[2].p, v[0].p, p),
                        edge_function(v[0].p, v[1].p, p),
                    ];
                    if !(inside(e[0], 0) && inside(e[1], 1) && inside(e[2], 2)) {
                        continue;
                    }
                    self.fragments += 1;
                    let l = e.map(|e| e / area);
                    let depth = (l[0] * v[0].depth + l[1] * v[1].depth + l[2] * v[2].depth) as f32;
                    let stored = self.depth[i];
                    if depth < stored || (depth == stored && prim >= self.prim[i]) {
                        continue;
                    }
                    self.depth_writes += 1;
                    // Perspective-correct: screen-space weights over w, rescaled (for barycentrics,
                    // which are ≥ 0 inside, to sum to 1).
                    let c = v[0].weights * (l[0] * v[0].inv_w)
                        + v[1].weights * (l[1] * v[1].inv_w)
                        + v[2].weights * (l[2] * v[2].inv_w);
                    let scale = c.abs().element_sum();
                    let b = if scale > 0.0 { c / scale } else { c };
                    self.depth[i] = depth;
                    self.prim[i] = prim;
                    self.bary[i] = [b.x as f32, b.y as f32, b.z as f32];
                }
            }
        }
    }
}

/// Counts of what happened to source triangles (kept for one band only).
#[derive(Default)]
struct TriangleCounts {
    triangles: u64,
    back_faces: u64,
    outside: u64,
    clipped: u64,
}

/// Clips, projects and draws every triangle of the frame into `band`.
fn rasterize_band(frame: &Frame, band: &mut Band, reach: f64) -> TriangleCounts {
    let mut counts = TriangleCounts::default();
    let mut poly = Vec::with_capacity(12);
    let mut scratch = Vec::with_capacity(12);
    let band_top = f64::from(band.window.y0) - 1.0 - reach;
    let band_bottom = f64::from(band.window.y1) + 1.0 + reach;
    frame.for_each_source(|source| {
        counts.triangles += 1;
        if frame.cull && source.cullable && frame.is_back_face(&source.vertices) {
            counts.back_faces += 1;
            return;
        }
        let corners: [ClipVertex; 3] = std::array::from_fn(|k| ClipVertex {
            clip: frame.clip_from_world * source.vertices[k],
            weights: source.attributes[k],
        });
        let outside_of = |plane: &DVec4| corners.iter().all(|c| plane.dot(c.clip) < 0.0);
        if frame.planes.iter().any(outside_of) {
            counts.outside += 1;
            return;
        }
        poly.clear();
        poly.extend_from_slice(&corners);
        let mut cut = false;
        for plane in &frame.planes {
            if poly.iter().all(|c| plane.dot(c.clip) >= 0.0) {
                continue;
            }
            cut = true;
            clip_polygon(&poly, *plane, &mut scratch);
            std::mem::swap(&mut poly, &mut scratch);
            if poly.len() < 3 {
                break;
            }
        }
        counts.clipped += u64::from(cut);
        if poly.len() < 3 {
            return;
        }
        let screen: Vec<ScreenVertex> = poly
            .iter()
            .map(|c| {
                let inv_w = 1.0 / c.clip.w;
                ScreenVertex {
                    p: DVec2::new(
                        (c.clip.x * inv_w + 1.0) * 0.5 * frame.width,
                        (1.0 - c.clip.y * inv_w) * 0.5 * frame.height,
                    ),
                    depth: (c.clip.w - c.clip.z) * inv_w,
                    inv_w,
                    weights: c.weights,
                }
            })
            .collect();
        let (top, bottom) = screen
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(t, b), v| {
                (t.min(v.p.y), b.max(v.p.y))
            });
        if bottom < band_top || top > band_bottom {
            return;
        }
        for k in 1..screen.len() - 1 {
            band.draw(source.prim, [screen[0], screen[k], screen[k + 1]], reach);
        }
    });
    counts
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

/// The sample positions of every pixel of `window`, in the tracer's pattern.
fn sample_positions(window: &PixelWindow, samples: &Samples) -> Vec<DVec2> {
    let spp = samples.spp.max(1);
    let n = (window.x1 - window.x0) as usize * (window.y1 - window.y0) as usize * spp as usize;
    let mut positions = Vec::with_capacity(n);
    let mut offsets: Vec<Vec2> = Vec::with_capacity(spp as usize);
    for y in window.y0..window.y1 {
        for x in window.x0..window.x1 {
            pixel_offsets(
                samples.seed,
                (x, y),
                spp,
                (samples.pattern, samples.filter),
                &mut offsets,
            );
            for o in &offsets {
                positions.push(DVec2::new(
                    f64::from(x) + 0.5 + f64::from(o.x),
                    f64::from(y) + 0.5 + f64::from(o.y),
                ));
            }
        }
    }
    positions
}

/// The z-buffer pass: what each sample of `window` sees. `threads` bands are rasterized in
/// parallel on the current rayon pool; the result does not depend on how many.
pub fn visibility(
    scene: &Scene,
    camera: &Camera,
    window: PixelWindow,
    samples: &Samples,
    options: &RasterOptions,
) -> (Visibility, RasterStats) {
    let start = Instant::now();
    let clip_from_world =
        camera.clip_from_camera.as_dmat4() * camera.world_from_camera.as_dmat4().inverse();
    let spheres: Vec<SphereLod> = scene
        .spheres
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let (center, radius) = (s.center.as_dvec3(), f64::from(s.radius));
            let size = projected_radius_px(camera, &clip_from_world, center, radius);
            choose_lod(i, radius, size, options.sphere_tolerance_px)
        })
        .collect();
    let viewer = match camera.center_of_projection() {
        Some(eye) => Viewer::Eye(eye.as_dvec3()),
        None => {
            let centre = camera.ray(
                0.5 * f64::from(camera.width),
                0.5 * f64::from(camera.height),
            );
            Viewer::Direction(centre.dir.as_dvec3())
        }
    };
    let reach = samples.reach();
    // The frustum, widened so that samples up to `reach` outside the image stay inside it.
    let gx = 1.0 + 2.0 * (reach + 1.0) / f64::from(camera.width);
    let gy = 1.0 + 2.0 * (reach + 1.0) / f64::from(camera.height);
    let frame = Frame {
        scene,
        clip_from_world,
        width: f64::from(camera.width),
        height: f64::from(camera.height),
        planes: [
            DVec4::new(0.0, 0.0, 1.0, 0.0),
            DVec4::new(0.0, 0.0, -1.0, 1.0),
            DVec4::new(1.0, 0.0, 0.0, gx),
            DVec4::new(-1.0, 0.0, 0.0, gx),
            DVec4::new(0.0, 1.0, 0.0, gy),
            DVec4::new(0.0, -1.0, 0.0, gy),
        ],
        viewer,
        cull: options.cull_back_faces,
        spheres: scene
            .spheres
            .iter()
            .zip(&spheres)
            .map(|(s, lod)| tessellate(s.center.as_dvec3(), f64::from(s.radius), lod.segments))
            .collect(),
    };
    let spp = samples.spp.max(1) as usize;
    let positions = sample_positions(&window, samples);
    let n = positions.len();
    let mut depth = vec![0.0f32; n];
    let mut prim = vec![NO_PRIM; n];
    let mut bary = vec![[0.0f32; 3]; n];
    let row = (window.x1 - window.x0) as usize * spp;
    let rows = (window.y1 - window.y0) as usize;
    let bands = rayon::current_num_threads()
        .max(n.div_ceil(BAND_SAMPLES))
        .min(rows);
    let rows_per_band = rows.div_ceil(bands);
    let chunk = rows_per_band * row;
    let results: Vec<(TriangleCounts, u64, u64)> = positions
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
            let counts = rasterize_band(&frame, &mut band, reach);
            (counts, band.fragments, band.depth_writes)
        })
        .collect();
    let mut stats = RasterStats {
        spheres,
        threads: rayon::current_num_threads(),
        ..RasterStats::default()
    };
    if let Some((counts, _, _)) = results.first() {
        stats.triangles = counts.triangles;
        stats.back_faces = counts.back_faces;
        stats.outside = counts.outside;
        stats.clipped = counts.clipped;
    }
    for (_, fragments, writes) in &results {
        stats.fragments += fragments;
        stats.depth_writes += writes;
    }
    stats.raster_time = start.elapsed();
    let visibility = Visibility {
        window,
        spp: spp as u32,
        positions,
        depth,
        prim,
        bary,
    };
    (visibility, stats)
}

impl Visibility {
    /// The camera ray through sample `i` and the hit the rasterizer found on it, in the tracer's
    /// terms (`None` for the background): the ray parameter of the rasterized point on
    /// triangles and planes, of the exact sphere under the sample on spheres.
    pub fn hit(
        &self,
        scene: &Scene,
        accel: &Accel,
        camera: &Camera,
        i: usize,
    ) -> (Ray, Option<Hit>) {
        let p = self.positions[i];
        let ray = camera.ray(p.x, p.y);
        let prim = self.prim[i];
        if prim == NO_PRIM {
            return (ray, None);
        }
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let along = |q: DVec3| (q - o).dot(d) / d.length_squared();
        let bary = self.bary[i];
        let t = match accel.prim_ref(prim) {
            PrimRef::Triangle { mesh, triangle } => {
                let mesh = &scene.meshes[mesh];
                let corners = mesh.triangles[triangle].map(|k| mesh.positions[k as usize]);
                let q = corners
                    .iter()
                    .zip(bary)
                    .map(|(c, b)| c.as_dvec3() * f64::from(b))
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
            PrimRef::Plane(k) => {
                let (point, tangent, bitangent) = plane_frame(&scene.planes[k]);
                let [u, v, w] = bary.map(f64::from);
                along(point + tangent * (u / w) + bitangent * (v / w))
            }
        };
        let hit = Hit {
            t: t as f32,
            prim,
            bary,
        };
        (ray, Some(hit))
    }
}

/// One shaded row of the window: mean colour, depth and normal per pixel, and the rays cast.
struct ShadedRow {
    color: Vec<Vec3>,
    depth: Vec<f32>,
    normal: Vec<Vec3>,
    rays: RayCounts,
}

/// Shades every sample of row `j` with the tracer's code and averages each pixel's samples as
/// the tracer's render loop does.
fn shade_row(
    tracer: &Tracer,
    camera: &Camera,
    vis: &Visibility,
    j: usize,
    width: usize,
) -> ShadedRow {
    let spp = vis.spp as usize;
    let mut row = ShadedRow {
        color: Vec::with_capacity(width),
        depth: Vec::with_capacity(width),
        normal: Vec::with_capacity(width),
        rays: RayCounts::default(),
    };
    for i in 0..width {
        let first = (j * width + i) * spp;
        let mut color = Vec3::ZERO;
        let mut depth_sum = 0.0f32;
        let mut hits = 0u32;
        let mut normal = Vec3::ZERO;
        for s in first..first + spp {
            match vis.hit(tracer.scene, tracer.accel, camera, s) {
                (ray, Some(hit)) => {
                    let sample = tracer.shade_hit(&ray, &hit, &mut row.rays);
                    color += sample.color;
                    depth_sum += sample.depth;
                    hits += 1;
                    normal += sample.normal;
                }
                (_, None) => color += tracer.scene.settings.background,
            }
        }
        row.color.push(color / spp as f32);
        row.depth.push(if hits > 0 {
            depth_sum / hits as f32
        } else {
            f32::INFINITY
        });
        row.normal.push(normal.normalize_or_zero());
    }
    row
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
    check_size(camera.width, camera.height, options.spp)?;
    options.pattern.check(options.spp).map_err(Error::invalid)?;
    let window = options.window(camera);
    let pool = options.thread_pool()?;
    let samples = Samples {
        spp: options.spp,
        seed: options.seed,
        pattern: options.pattern,
        filter: options.filter,
    };
    let tracer = Tracer {
        scene,
        accel,
        max_depth: options.max_depth,
    };
    let (film, stats) = pool.install(|| {
        let (vis, mut stats) = visibility(scene, camera, window, &samples, raster_options);
        let start = Instant::now();
        let width = (window.x1 - window.x0) as usize;
        let rows: Vec<ShadedRow> = (0..(window.y1 - window.y0) as usize)
            .into_par_iter()
            .map(|j| shade_row(&tracer, camera, &vis, j, width))
            .collect();
        let mut film = Film::new(window.x1 - window.x0, window.y1 - window.y0, options.aov);
        for (j, row) in rows.into_iter().enumerate() {
            let at = j * width;
            film.color[at..at + width].copy_from_slice(&row.color);
            if let Some(d) = &mut film.depth {
                d[at..at + width].copy_from_slice(&row.depth);
            }
            if let Some(n) = &mut film.normal {
                n[at..at + width].copy_from_slice(&row.normal);
            }
            stats.rays.add(&row.rays);
        }
        stats.shade_time = start.elapsed();
        (film, stats)
    });
    Ok((film, stats))
}

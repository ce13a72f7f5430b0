//! The rasterizer's CSG: an A-buffer (Carpenter, "The A-buffer, an antialiased hidden surface
//! method", SIGGRAPH 1984) over the tessellated solids of each CSG tree. Every leaf's triangles
//! are clipped, divided and scan-converted by the same triangle setup as the other methods
//! (edge functions and the top-left rule, `triangle.rs`), but instead of a depth test each
//! covered sample keeps every fragment: its depth, its leaf, and whether the face looks towards
//! the viewer (the sample's ray enters the leaf there) or away (it leaves). Per sample the
//! fragments, sorted from the eye outwards, are the leaves' events along the sample's ray, and
//! the tree combines them as the tracer combines its exact spans ([`Csg::walk`]); the first
//! surviving event is the CSG's visible fragment, which then takes the z-buffer's depth test
//! against everything else. A leaf the eye lies inside (by the solids' exact inside tests)
//! starts the ray inside it.
//!
//! The fragment carries its world position (as the sample's "barycentrics"), from which
//! `resolve` finds the exact surface of the same leaf under the sample.

use glam::{DAffine3, DVec3, DVec4};

use super::instanced::{CsgDraw, LeafMesh, moved, object_viewer, world_from_object, world_sphere};
use super::projected_radius_px;
use super::sources::{BARYCENTRIC, Frame, Source};
use super::triangle::{ClipBuffers, ScreenTriangle, screen_source};
use super::zbuffer::Band;
use crate::camera::Camera;
use crate::geometry::csg::{Csg, Event, Solid, SolidKind};
use crate::geometry::implicit::cells_for_segments;
use crate::geometry::tessellate::{
    Viewer, choose_curved_lod, choose_lod, tessellate, tessellate_curved,
};
use crate::scene::{PrimNumbering, PrimRef, Scene};

/// One covered sample of one leaf triangle.
#[derive(Clone, Copy, Debug)]
struct Fragment {
    sample: usize,
    depth: f32,
    leaf: u32,
    enters: bool,
    position: [f32; 3],
}

/// The leaves of every CSG tree of the scene and of its instances, tessellated so that their
/// geometric error stays within `tolerance_px` at their projected size (seen by `viewer`).
pub(super) fn tessellate_csg<'a>(
    scene: &'a Scene,
    (camera, viewer): (&Camera, Viewer),
    numbering: &PrimNumbering,
    tolerance_px: f64,
) -> Vec<CsgDraw<'a>> {
    let m = camera.clip_from_world_f64();
    let leaves = |csg: &Csg, placed: Option<&DAffine3>| -> Vec<LeafMesh> {
        let solids = csg.solids.iter().map(|s| {
            let (lo, hi) = s.bounds();
            let (center, radius) = (0.5 * (lo + hi), 0.5 * (hi - lo).max_element());
            let (world_center, world_radius) =
                placed.map_or((center, radius), |p| world_sphere(p, center, radius));
            let size = projected_radius_px(camera, &m, world_center, world_radius);
            let seen = placed.map_or(viewer, |p| object_viewer(p, viewer));
            let mesh = tessellate_solid(s, radius, (size, seen), tolerance_px);
            match placed {
                Some(p) => moved(p, mesh),
                None => mesh,
            }
        });
        solids.collect()
    };
    let mut out: Vec<CsgDraw> = (scene.csg.iter().enumerate())
        .map(|(c, object)| CsgDraw {
            csg: &object.csg,
            first_id: numbering.csg_first_id(c),
            object_from_world: None,
            leaves: leaves(&object.csg, None),
        })
        .collect();
    for (k, instance) in scene.instances.iter().enumerate() {
        let placed = world_from_object(instance);
        for (c, object) in scene.prototypes[instance.prototype].csg.iter().enumerate() {
            let first = PrimRef::InstancedCsg {
                instance: k,
                csg: c,
                leaf: 0,
            };
            out.push(CsgDraw {
                csg: &object.csg,
                first_id: numbering.id(first),
                object_from_world: Some(placed.inverse()),
                leaves: leaves(&object.csg, Some(&placed)),
            });
        }
    }
    out
}

/// One solid as triangles, in the space of `viewer` (the world's, or an instance's).
fn tessellate_solid(
    s: &Solid,
    radius: f64,
    (size, viewer): (Option<f64>, Viewer),
    tolerance_px: f64,
) -> LeafMesh {
    let (positions, triangles) = match &s.kind {
        SolidKind::Sphere { center, radius: r } => {
            let segments = choose_lod(0, radius, size, tolerance_px).level.segments;
            tessellate(*center, *r, segments)
        }
        SolidKind::Box { lo, hi } => box_mesh(*lo, *hi),
        SolidKind::Curved(shape) => {
            let level = choose_curved_lod(0, shape, (size, viewer), tolerance_px).level;
            tessellate_curved(shape, level.segments, level.rings, viewer)
        }
        SolidKind::Implicit(i) => {
            let segments = choose_lod(0, radius, size, tolerance_px).level.segments;
            i.tessellate(cells_for_segments(segments))
        }
        SolidKind::Mesh(mesh) => {
            let positions: Vec<DVec3> = mesh.triangles().iter().flatten().copied().collect();
            let n = mesh.triangles().len() as u32;
            (
                positions,
                (0..n).map(|t| [3 * t, 3 * t + 1, 3 * t + 2]).collect(),
            )
        }
    };
    match &s.transform {
        None => (positions, triangles),
        Some((m, _)) => moved(m, (positions, triangles)),
    }
}

/// The box [lo, hi] as twelve outward triangles.
fn box_mesh(lo: DVec3, hi: DVec3) -> LeafMesh {
    let corner = |k: u32| {
        let pick = |bit: u32, l: f64, h: f64| if k >> bit & 1 == 0 { l } else { h };
        DVec3::new(
            pick(0, lo.x, hi.x),
            pick(1, lo.y, hi.y),
            pick(2, lo.z, hi.z),
        )
    };
    let quads = [
        [0, 2, 6, 4], // −x
        [1, 5, 7, 3], // +x
        [0, 4, 5, 1], // −y
        [2, 3, 7, 6], // +y
        [0, 1, 3, 2], // −z
        [4, 6, 7, 5], // +z
    ];
    let triangles = quads
        .iter()
        .flat_map(|&[a, b, c, d]| [[a, c, b], [a, d, c]])
        .collect();
    ((0..8).map(corner).collect(), triangles)
}

/// Draws every CSG tree of the frame into `band`: per sample, its A-buffer's first surviving
/// fragment, depth-tested against what the band holds.
pub(super) fn draw_csg(frame: &Frame, band: &mut Band, rows: (f64, f64), reach: f64) {
    for draw in &frame.csg {
        let (csg, first_id) = (draw.csg, draw.first_id);
        let mut fragments = gather(frame, band, &draw.leaves, rows, reach);
        fragments.sort_by(|a, b| a.sample.cmp(&b.sample).then(b.depth.total_cmp(&a.depth)));
        let start: Vec<bool> = match frame.viewer {
            Viewer::Eye(eye) => {
                let eye = draw
                    .object_from_world
                    .map_or(eye, |m| m.transform_point3(eye));
                csg.solids.iter().map(|s| s.contains(eye)).collect()
            }
            Viewer::Direction(_) => vec![false; csg.solids.len()],
        };
        for run in fragments.chunk_by(|a, b| a.sample == b.sample) {
            if let Some(f) = first_visible(csg, run, &start) {
                band.keep(f.sample, f.depth, first_id + f.leaf, f.position);
            }
        }
    }
}

/// Every fragment of the leaves' triangles over the band's samples.
fn gather(
    frame: &Frame,
    band: &mut Band,
    leaves: &[LeafMesh],
    rows: (f64, f64),
    reach: f64,
) -> Vec<Fragment> {
    let mut out = Vec::new();
    let mut buffers = ClipBuffers::default();
    for (leaf, (positions, triangles)) in leaves.iter().enumerate() {
        for tri in triangles {
            let vertices: [DVec4; 3] = tri.map(|i| positions[i as usize].extend(1.0));
            let enters = !frame.is_back_face(&vertices);
            let source = Source {
                prim: leaf as u32,
                vertices,
                attributes: BARYCENTRIC,
                cullable: false,
            };
            let world = vertices.map(|v| v.truncate());
            screen_source(
                frame,
                &source,
                rows,
                &mut buffers,
                &mut |t: ScreenTriangle| {
                    for (sample, e) in band.covered(&t, reach) {
                        let w = t.weights(&e);
                        let p = world[0] * f64::from(w[0])
                            + world[1] * f64::from(w[1])
                            + world[2] * f64::from(w[2]);
                        out.push(Fragment {
                            sample,
                            depth: t.depth(&e),
                            leaf: leaf as u32,
                            enters,
                            position: p.as_vec3().to_array(),
                        });
                    }
                },
            );
        }
    }
    band.fragments += out.len() as u64;
    out
}

/// The first fragment of one sample's `run` (sorted from the eye) that the tree keeps.
fn first_visible(csg: &Csg, run: &[Fragment], start: &[bool]) -> Option<Fragment> {
    let (events, _) = csg.walk(&csg.root, &mut |leaf| {
        let events = run
            .iter()
            .enumerate()
            .filter(|(_, f)| f.leaf == leaf)
            .map(|(k, f)| Event {
                // The order from the eye, ties kept: equal depths are one group.
                t: -f64::from(f.depth),
                leaf: k as u32,
                before: !f.enters,
                after: f.enters,
            })
            .collect();
        (events, start[leaf as usize])
    });
    events.first().map(|e| run[e.leaf as usize])
}

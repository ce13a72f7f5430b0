//! glTF alphaMode: a MASK checkerboard covers exactly its opaque fraction (to camera, shadow and
//! mirror rays, and in the rasterizer), a BLEND quad mixes by its alpha, OPAQUE ignores alpha,
//! and a single-sided surface is not seen from behind.

use base64::Engine as _;
use glam::Vec3;
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::film::sample_buffer::NO_PRIM;
use raio::film::window::PixelWindow;
use raio::geometry::ray::Ray;
use raio::integrator::visibility::Visibility;
use raio::integrator::{RayCounts, Tracer};
use raio::measure::compare::{raster_ids, trace_ids};
use raio::measure::reference::Reference;
use raio::raster::{Method, RasterOptions};
use raio::scene::{PrimRef, Scene};
use serde_json::{Value, json};

mod common;

/// A quad of the test files: corners counter-clockwise from the front, the uv of each corner,
/// and its material (JSON).
struct Quad {
    corners: [[f32; 3]; 4],
    material: Value,
}

/// Texture coordinates of a quad's corners: the image's top-left corner (uv (0, 0)) at the
/// fourth corner, so the first corner is its bottom-left.
const UVS: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];

/// A 4 × 4 RGBA checkerboard PNG: white, alpha 1 where the texel's column and row add up to an
/// even number, 0 elsewhere (half the texels), as a data: URI.
fn checkerboard_png() -> String {
    let image = image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([255, 255, 255, if (x + y) % 2 == 0 { 255 } else { 0 }])
    });
    let mut png = std::io::Cursor::new(Vec::new());
    image.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let data = base64::engine::general_purpose::STANDARD.encode(png.into_inner());
    format!("data:image/png;base64,{data}")
}

/// A glTF file of `quads` (each its own mesh and material), the checkerboard as texture 0
/// (nearest filtering) and a directional light straight down (−Z) of `lux`, loaded.
fn load(dir: &std::path::Path, quads: &[Quad], lux: f32) -> Scene {
    let mut bin = Vec::new();
    let (mut views, mut accessors, mut meshes, mut nodes) = (vec![], vec![], vec![], vec![]);
    for (q, quad) in quads.iter().enumerate() {
        let start = bin.len();
        for c in quad.corners.iter().flatten() {
            bin.extend_from_slice(&c.to_le_bytes());
        }
        for uv in UVS.iter().flatten() {
            bin.extend_from_slice(&uv.to_le_bytes());
        }
        for i in [0u16, 1, 2, 0, 2, 3] {
            bin.extend_from_slice(&i.to_le_bytes());
        }
        let lo = (0..3).map(|a| quad.corners.iter().map(|c| c[a]).fold(f32::MAX, f32::min));
        let hi = (0..3).map(|a| quad.corners.iter().map(|c| c[a]).fold(f32::MIN, f32::max));
        views.push(json!({"buffer": 0, "byteOffset": start, "byteLength": 48}));
        views.push(json!({"buffer": 0, "byteOffset": start + 48, "byteLength": 32}));
        views.push(json!({"buffer": 0, "byteOffset": start + 80, "byteLength": 12}));
        accessors.push(
            json!({"bufferView": 3 * q, "componentType": 5126, "count": 4,
            "type": "VEC3", "min": lo.collect::<Vec<_>>(), "max": hi.collect::<Vec<_>>()}),
        );
        accessors.push(
            json!({"bufferView": 3 * q + 1, "componentType": 5126, "count": 4,
            "type": "VEC2"}),
        );
        accessors.push(
            json!({"bufferView": 3 * q + 2, "componentType": 5123, "count": 6,
            "type": "SCALAR"}),
        );
        meshes.push(json!({"primitives": [{"attributes": {"POSITION": 3 * q,
            "TEXCOORD_0": 3 * q + 1}, "indices": 3 * q + 2, "material": q}]}));
        nodes.push(json!({"mesh": q}));
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
    }
    nodes.push(json!({"extensions": {"KHR_lights_punctual": {"light": 0}}}));
    let data = base64::engine::general_purpose::STANDARD.encode(&bin);
    let file = json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_unlit",
            "KHR_materials_specular"],
        "extensions": {"KHR_lights_punctual": {"lights": [
            {"type": "directional", "intensity": lux, "color": [1.0, 1.0, 1.0]}]}},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": quads.iter().map(|q| q.material.clone()).collect::<Vec<_>>(),
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9728}],
        "images": [{"uri": checkerboard_png()}],
        "buffers": [{"uri": format!("data:application/octet-stream;base64,{data}"),
            "byteLength": bin.len()}],
        "bufferViews": views,
        "accessors": accessors,
    });
    let path = dir.join("alpha.gltf");
    std::fs::write(&path, file.to_string()).unwrap();
    let mut scene = Scene::load(&path).unwrap();
    scene.settings.background = Vec3::ZERO;
    scene
}

/// An unlit material of colour `rgb` with `alpha` in its factor, alphaMode `mode`, the
/// checkerboard as base-colour texture when `textured`.
fn unlit(rgb: [f32; 3], alpha: f32, mode: &str, textured: bool) -> Value {
    let mut pbr = json!({"baseColorFactor": [rgb[0], rgb[1], rgb[2], alpha]});
    if textured {
        pbr["baseColorTexture"] = json!({"index": 0});
    }
    json!({"pbrMetallicRoughness": pbr, "alphaMode": mode, "doubleSided": true,
        "extensions": {"KHR_materials_unlit": {}}})
}

/// A white Lambert floor (metallic 0, no specular layer, so it reflects nothing) facing +Z
/// over x, y in [x0, x1].
fn floor(x0: f32, x1: f32) -> Quad {
    Quad {
        corners: [[x0, x0, 0.0], [x1, x0, 0.0], [x1, x1, 0.0], [x0, x1, 0.0]],
        material: json!({"pbrMetallicRoughness": {"metallicFactor": 0.0, "roughnessFactor": 1.0},
            "extensions": {"KHR_materials_specular": {"specularFactor": 0.0}}}),
    }
}

/// The unit square at height z, facing +Z, with `material`.
fn unit_quad(z: f32, material: Value) -> Quad {
    Quad {
        corners: [[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]],
        material,
    }
}

/// The camera of the coverage tests: orthographic, straight down at (0.5, 0.5), 2 units and
/// 128 pixels square, so the unit square covers the 64 × 64 pixels from (32, 32) and each
/// checkerboard cell exactly 16 × 16 of them (cell edges on pixel edges).
fn top_camera() -> Camera {
    let spec = common::orthographic_camera(Vec3::new(0.5, 0.5, 5.0), Vec3::new(0.5, 0.5, 0.0), 2.0);
    Camera::new(&spec, 128, 128)
}

/// Pixels whose camera sample sees mesh `mesh`.
fn pixels_on(accel: &Accel, ids: &raio::film::sample_buffer::SampleBuffer, mesh: usize) -> usize {
    (0..ids.len())
        .filter(|&i| {
            let prim = ids.prim(i);
            prim != NO_PRIM
                && matches!(accel.prim_ref(prim), PrimRef::Triangle { mesh: m, .. } if m == mesh)
        })
        .count()
}

/// Pixel centres over the unit square, one per pixel of [`top_camera`]'s 64 × 64 footprint.
fn square_points() -> impl Iterator<Item = (f32, f32)> {
    (0..64).flat_map(|j| (0..64).map(move |i| ((i as f32 + 0.5) / 64.0, (j as f32 + 0.5) / 64.0)))
}

/// Of the quad's 4096 pixels, the checkerboard leaves exactly half, 2048: every cell edge lies
/// on a pixel edge, half a pixel from the nearest sample, so there is no rounding to allow for
/// (tolerance 0 pixels).
const HALF: usize = 2048;
const ALL: usize = 4096;

/// The red checkerboard quad of alphaMode `mode` at z = 1 over a floor at z = 0, lit from
/// straight above, with its BVH.
fn checkerboard_over_floor(dir: &std::path::Path, mode: &str) -> (Scene, Accel) {
    let quads = [
        unit_quad(1.0, unlit([1.0, 0.0, 0.0], 1.0, mode, true)),
        floor(-1.0, 2.0),
    ];
    let scene = load(dir, &quads, 2.0);
    let accel = Accel::build(&scene, BuildPreset::Medium);
    (scene, accel)
}

#[test]
fn a_masked_checkerboard_covers_its_opaque_fraction_and_so_does_its_shadow() {
    let dir = tempfile::tempdir().unwrap();
    for (mode, expected) in [("MASK", HALF), ("OPAQUE", ALL)] {
        let (scene, accel) = checkerboard_over_floor(dir.path(), mode);
        let (camera, window) = (top_camera(), PixelWindow::whole(128, 128));
        let covered = pixels_on(&accel, &trace_ids(&accel, &camera, window), 0);
        assert_eq!(covered, expected, "{mode}: camera rays");
        // The f64 reference behind the same integrator cuts out the same texels.
        let reference = Reference::new(&scene);
        let by_reference = (0..128u32)
            .flat_map(|j| (0..128u32).map(move |i| (i, j)))
            .filter(|&(i, j)| {
                let ray = camera.ray(f64::from(i) + 0.5, f64::from(j) + 0.5);
                reference.intersect(&ray).is_some_and(|h| {
                    matches!(
                        reference.prim_ref(h.prim),
                        PrimRef::Triangle { mesh: 0, .. }
                    )
                })
            })
            .count();
        assert_eq!(by_reference, expected, "{mode}: the f64 reference");
        // The shadow on the floor, seen by rays that come in from the side under the quad: a
        // floor point is lit (albedo/π·E·cos > 0) or black (nothing else lights it).
        let tracer = Tracer::new(&scene, &accel, 5);
        let mut counts = RayCounts::default();
        let shadowed = square_points()
            .filter(|&(x, y)| {
                let from = Vec3::new(x, y - 0.5, 0.5);
                let ray = Ray::new(from, Vec3::new(x, y, 0.0) - from);
                tracer.trace(&ray, &mut counts).color.max_element() < 1e-6
            })
            .count();
        assert_eq!(shadowed, expected, "{mode}: shadowed floor points");
        // The same shadow rays as one batch (the interleaved any-hit walk).
        let rays: Vec<Ray> = square_points()
            .map(|(x, y)| Ray::new(Vec3::new(x, y, 0.5), Vec3::Z))
            .collect();
        let mut blocked = vec![false; rays.len()];
        accel.occluded_batch(&rays, &mut blocked);
        assert_eq!(blocked.iter().filter(|&&b| b).count(), expected, "{mode}");
        assert_eq!(
            rays.iter().filter(|r| accel.occluded(r)).count(),
            expected,
            "{mode}"
        );
    }
}

#[test]
fn the_rasterizer_cuts_out_the_same_pixels_as_the_ray_tracer() {
    let dir = tempfile::tempdir().unwrap();
    for (mode, expected) in [("MASK", HALF), ("OPAQUE", ALL)] {
        let (scene, accel) = checkerboard_over_floor(dir.path(), mode);
        let (camera, window) = (top_camera(), PixelWindow::whole(128, 128));
        let traced = trace_ids(&accel, &camera, window);
        let mesh_of = |prim: u32| match (prim != NO_PRIM).then(|| accel.prim_ref(prim)) {
            Some(PrimRef::Triangle { mesh, .. }) => Some(mesh),
            _ => None,
        };
        for method in Method::ALL {
            let options = RasterOptions {
                method,
                ..RasterOptions::default()
            };
            let rasterized = raster_ids(&scene, &camera, window, &options);
            assert_eq!(
                pixels_on(&accel, &rasterized, 0),
                expected,
                "{mode} {method:?}"
            );
            let differing = (0..traced.len())
                .filter(|&i| mesh_of(traced.prim(i)) != mesh_of(rasterized.prim(i)))
                .count();
            assert_eq!(differing, 0, "{mode} {method:?}");
        }
    }
}

#[test]
fn a_masked_quad_seen_in_a_mirror_is_cut_out_the_same_way() {
    // A mirror in the plane z = x turns the camera's straight-down rays towards −X, onto a red
    // quad standing at x = −3: camera pixel (x, y) sees the quad's point (y, z = x), so the
    // quad's checkerboard covers the same 64 × 64 pixels as from above.
    let dir = tempfile::tempdir().unwrap();
    for (mode, expected) in [("MASK", HALF), ("OPAQUE", ALL)] {
        let mirror = Quad {
            corners: [
                [-0.5, -0.5, -0.5],
                [1.5, -0.5, 1.5],
                [1.5, 1.5, 1.5],
                [-0.5, 1.5, -0.5],
            ],
            material: json!({"pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0],
                "metallicFactor": 1.0, "roughnessFactor": 0.0}}),
        };
        // Corners (y, z): the quad's texture runs over (y, z) as the unit square's over (x, y).
        let standing = Quad {
            corners: [
                [-3.0, 0.0, 0.0],
                [-3.0, 0.0, 1.0],
                [-3.0, 1.0, 1.0],
                [-3.0, 1.0, 0.0],
            ],
            material: unlit([1.0, 0.0, 0.0], 1.0, mode, true),
        };
        let scene = load(dir.path(), &[mirror, standing], 2.0);
        let accel = Accel::build(&scene, BuildPreset::Medium);
        let camera = top_camera();
        let tracer = Tracer::new(&scene, &accel, 5);
        let mut counts = RayCounts::default();
        let red = (0..128u32)
            .flat_map(|j| (0..128u32).map(move |i| (i, j)))
            .filter(|&(i, j)| {
                let ray = camera.ray(f64::from(i) + 0.5, f64::from(j) + 0.5);
                let c = tracer.trace(&ray, &mut counts).color;
                c.x > 0.5 && c.y < 0.1
            })
            .count();
        assert_eq!(red, expected, "{mode}");
        assert!(counts.reflection >= 128 * 128, "{counts:?}");
    }
}

#[test]
fn a_blend_quad_mixes_its_colour_with_the_background_and_passes_its_share_of_light() {
    let dir = tempfile::tempdir().unwrap();
    let surface = Vec3::new(0.8, 0.4, 0.2);
    let background = Vec3::new(0.1, 0.3, 0.6);
    let quads = [
        unit_quad(1.0, unlit(surface.to_array(), 0.25, "BLEND", false)),
        floor(-1.0, 0.5),
    ];
    let mut scene = load(dir.path(), &quads, 2.0);
    scene.settings.background = background;
    let accel = Accel::build(&scene, BuildPreset::Medium);
    let tracer = Tracer::new(&scene, &accel, 5);
    let mut counts = RayCounts::default();
    // Straight down at (0.75, 0.25): the quad, then nothing but the background.
    let seen = tracer
        .trace(
            &Ray::new(Vec3::new(0.75, 0.25, 3.0), Vec3::NEG_Z),
            &mut counts,
        )
        .color;
    let expected = 0.25 * surface + 0.75 * background;
    assert!(
        (seen - expected).abs().max_element() < 1e-4,
        "{seen} against {expected}"
    );
    // The same quad as OPAQUE shows only its colour (the naive version of the mix).
    let opaque = load(
        dir.path(),
        &[
            unit_quad(1.0, unlit(surface.to_array(), 0.25, "OPAQUE", false)),
            floor(-1.0, 0.5),
        ],
        2.0,
    );
    let opaque_accel = Accel::build(&opaque, BuildPreset::Medium);
    let plain = Tracer::new(&opaque, &opaque_accel, 5)
        .trace(
            &Ray::new(Vec3::new(0.75, 0.25, 3.0), Vec3::NEG_Z),
            &mut counts,
        )
        .color;
    assert!((plain - surface).abs().max_element() < 1e-6, "{plain}");
    // The floor under the quad (x = 0.25) and beside it (x = −0.5), seen from the side under
    // the quad with the same direction: the same BRDF, so the ratio is the shadow's 1 − α.
    let floor_at = |x: f32| {
        let from = Vec3::new(x, -0.25, 0.5);
        let ray = Ray::new(from, Vec3::new(x, 0.25, 0.0) - from);
        tracer.trace(&ray, &mut RayCounts::default()).color
    };
    let (under, beside) = (floor_at(0.25), floor_at(-0.5));
    assert!(beside.min_element() > 0.01, "{beside}");
    let ratio = under / beside;
    assert!(
        (ratio - Vec3::splat(0.75)).abs().max_element() < 1e-4,
        "{ratio}"
    );
}

#[test]
fn a_single_sided_quad_is_not_seen_from_behind_but_still_casts_its_shadow() {
    let dir = tempfile::tempdir().unwrap();
    let red = [1.0, 0.0, 0.0];
    for double_sided in [false, true] {
        let mut material = unlit(red, 1.0, "OPAQUE", false);
        material["doubleSided"] = double_sided.into();
        // The quad at z = 1 faces +Z; the floor below it, then a camera under the floor looking
        // up would see the floor's back: put the floor aside and look up at the quad.
        let scene = load(
            dir.path(),
            &[unit_quad(1.0, material), floor(2.0, 3.0)],
            2.0,
        );
        let accel = Accel::build(&scene, BuildPreset::Medium);
        let tracer = Tracer::new(&scene, &accel, 5);
        let mut counts = RayCounts::default();
        let from_below = tracer
            .trace(&Ray::new(Vec3::new(0.5, 0.5, -2.0), Vec3::Z), &mut counts)
            .color;
        let from_above = tracer
            .trace(
                &Ray::new(Vec3::new(0.5, 0.5, 3.0), Vec3::NEG_Z),
                &mut counts,
            )
            .color;
        assert_eq!(from_above, Vec3::from_array(red));
        let expected = if double_sided {
            Vec3::from_array(red)
        } else {
            Vec3::ZERO
        };
        assert_eq!(from_below, expected, "double-sided {double_sided}");
        // Shadows see both sides: a shadow ray from below is blocked either way.
        assert!(accel.occluded(&Ray::new(Vec3::new(0.5, 0.5, 0.0), Vec3::Z)));
    }
}

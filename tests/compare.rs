//! `compare` on every scene: each projection kind framing the default scene, every camera of
//! every scene in `scenes/` (projections.toml names one of each kind) and every glTF file in
//! `../shared/scenes`, with secondary effects on and off, and for the authored and shared scenes
//! through each image-space method (z-buffer, scan-line, Warnock), must
//! agree on coverage (≥ 0.995, every disagreeing pixel on a silhouette), on depth (p99 relative
//! error ≤ 1e-5) and on the image (mean FLIP ≤ 0.01). A flat curve's strip covers the tracer's
//! ribbon (≥ 0.99 through a pinhole and a parallel projection, where the tube drawn before does
//! not). Also the `raio compare` command line.

mod common;

use std::path::{Path, PathBuf};

use raio::accel::{Accel, BuildPreset};
use raio::camera::view::ProjectionKind;
use raio::camera::view::framing_camera;
use raio::camera::{Camera, CameraSpec};
use raio::film::Film;
use raio::film::sample_buffer::NO_PRIM;
use raio::job::options::RenderOptions;
use raio::measure::compare::{Comparison, compare, coverage, raster_ids, trace_ids};
use raio::measure::image_metrics::image_difference;
use raio::raster::{Method, RasterOptions};
use raio::scene::PrimRef;
use raio::scene::{Scene, builtin};

use common::{assert_refused, assert_success, raio, words};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;

/// The bars of the issue.
const MIN_AGREEMENT: f64 = 0.995;
const MAX_DEPTH_P99: f64 = 1e-5;
const MAX_MEAN_FLIP: f64 = 0.01;

/// Scenes whose own geometry z-fights: overlapping coplanar triangles of one mesh, which both
/// paths resolve by rounding. Their interior disagreements must all be such ties.
const COPLANAR_OVERLAPS: &[&str] = &["BoxAnimated.glb"];

struct Outcome {
    name: String,
    secondary: bool,
    comparison: Comparison,
}

/// Both paths through `method`; the z-buffer with secondary effects on and off, the other
/// methods (which decide only visibility, shaded by the same pass) with them on.
fn run(
    name: &str,
    scene: &Scene,
    camera_spec: &CameraSpec,
    spp: u32,
    method: Method,
) -> Vec<Outcome> {
    let accel = Accel::build(scene, BuildPreset::Medium);
    let camera = Camera::new(camera_spec, WIDTH, HEIGHT);
    let mut out = Vec::new();
    let secondaries: &[bool] = if method == Method::ZBuffer {
        &[true, false]
    } else {
        &[true]
    };
    for &secondary in secondaries {
        let mut scene = scene.clone();
        let mut options = RenderOptions {
            spp,
            max_depth: scene.settings.max_depth,
            ..RenderOptions::default()
        };
        if !secondary {
            scene.settings.shadows = false;
            options.max_depth = 0;
        }
        let raster_options = RasterOptions {
            method,
            ..RasterOptions::default()
        };
        let comparison = compare(&scene, &accel, &camera, &options, &raster_options)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        out.push(Outcome {
            name: format!("{name} ({})", method.name()),
            secondary,
            comparison,
        });
    }
    out
}

/// True when the tracer's and the rasterizer's primitives at pixel `i` are two triangles of one
/// mesh lying in the same plane, seen at the same depth.
fn coplanar_tie(scene: &Scene, accel: &Accel, c: &Comparison, i: usize) -> bool {
    let (a, b) = (c.trace_ids.prim(i), c.raster_ids.prim(i));
    if a == NO_PRIM || b == NO_PRIM {
        return false;
    }
    let (
        PrimRef::Triangle { mesh, triangle: ta },
        PrimRef::Triangle {
            mesh: mb,
            triangle: tb,
        },
    ) = (accel.prim_ref(a), accel.prim_ref(b))
    else {
        return false;
    };
    let m = &scene.meshes[mesh];
    let corners = |t: usize| m.triangles[t].map(|k| m.positions[k as usize].as_dvec3());
    let [p0, p1, p2] = corners(ta);
    let normal = (p1 - p0).cross(p2 - p0).normalize();
    let scale = p0.abs().max_element().max(1.0);
    let in_plane = corners(tb)
        .iter()
        .all(|q| (*q - p0).dot(normal).abs() < 1e-5 * scale);
    let (da, db) = (c.trace_ids.depth(i), c.raster_ids.depth(i));
    mesh == mb && in_plane && ((da - db).abs() as f64) < 1e-5 * f64::from(da)
}

fn check(outcomes: &[Outcome], scene: &Scene, failures: &mut Vec<String>) {
    let accel = Accel::build(scene, BuildPreset::Medium);
    for o in outcomes {
        let c = &o.comparison;
        let cov = &c.coverage;
        let row = format!(
            "{:<48} secondary {:<5} agreement {:.5} disagree {:>4} silhouette {:>4} edge ties {:>3} interior {:>4} depth p99 {:.2e} FLIP {:.5} PSNR {}",
            o.name,
            o.secondary,
            cov.agreement(),
            cov.pixels - cov.agreeing,
            cov.silhouette,
            cov.edge_ties,
            cov.interior.len(),
            cov.depth_rel_err_p99.unwrap_or(0.0),
            c.difference.mean_flip,
            c.difference
                .psnr_db
                .map_or("inf".to_string(), |p| format!("{p:.1}"))
        );
        println!("{row}");
        let exempt = COPLANAR_OVERLAPS.iter().any(|n| o.name.contains(n));
        if exempt {
            let w = c.trace.width;
            let ties = cov
                .interior
                .iter()
                .filter(|(x, y)| coplanar_tie(scene, &accel, c, (y * w + x) as usize))
                .count();
            if ties != cov.interior.len() || cov.interior.is_empty() {
                failures.push(format!(
                    "{row}: {ties} of {} interior disagreements are coplanar ties",
                    cov.interior.len()
                ));
            }
        } else if cov.agreement() < MIN_AGREEMENT || !cov.interior.is_empty() {
            failures.push(format!(
                "{row}: coverage (interior pixels {:?})",
                &cov.interior[..cov.interior.len().min(5)]
            ));
        }
        if cov.depth_rel_err_p99.is_some_and(|e| e > MAX_DEPTH_P99) {
            failures.push(format!("{row}: depth"));
        }
        if c.difference.mean_flip > MAX_MEAN_FLIP {
            failures.push(format!("{row}: FLIP"));
        }
    }
}

fn camera_for(scene: &Scene) -> CameraSpec {
    scene
        .cameras
        .first()
        .cloned()
        .unwrap_or_else(|| framing_camera(&scene.bounds(), WIDTH as f32 / HEIGHT as f32))
}

#[test]
fn every_projection_kind_agrees_on_the_default_scene() {
    let scene = builtin::default_scene();
    let mut failures = Vec::new();
    for spec in [
        "perspective",
        "perspective:d=1.5",
        "one-point",
        "two-point",
        "three-point",
        "orthographic",
        "top",
        "front",
        "side",
        "isometric",
        "dimetric",
        "trimetric",
        "oblique:l=0.7,angle=30",
        "cavalier",
        "cabinet",
    ] {
        let kind = ProjectionKind::parse(spec).unwrap();
        let camera = kind.framing_camera(
            &scene.bounds(),
            WIDTH as f32 / HEIGHT as f32,
            scene.cameras.first(),
        );
        let outcomes = run(spec, &scene, &camera, 4, Method::ZBuffer);
        check(&outcomes, &scene, &mut failures);
    }
    assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
}

#[test]
fn every_authored_scene_agrees() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            matches!(
                p.extension().and_then(|e| e.to_str()),
                Some("toml" | "gltf")
            )
        })
        .collect();
    files.sort();
    assert!(files.len() >= 6, "{files:?}");
    let mut failures = Vec::new();
    let mut cameras = 0;
    let knot_dir = tempfile::tempdir().unwrap();
    for file in &files {
        let name = file.file_name().unwrap().to_string_lossy().into_owned();
        let scene = if name == "spheres_mesh.toml" {
            // It places the generated benchmark knot that lives beside it.
            let Some(copy) = common::knot::with_generated_knot(file, knot_dir.path()) else {
                continue;
            };
            Scene::load(&copy).unwrap()
        } else {
            Scene::load(file).unwrap()
        };
        // Every camera a scene names (projections.toml has one of each kind).
        let specs = if scene.cameras.is_empty() {
            vec![camera_for(&scene)]
        } else {
            scene.cameras.clone()
        };
        for spec in &specs {
            for method in Method::ALL {
                let outcomes = run(&format!("{name} [{}]", spec.name), &scene, spec, 1, method);
                check(&outcomes, &scene, &mut failures);
            }
        }
        cameras += specs.len();
    }
    assert!(cameras >= 20, "{cameras} cameras");
    assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
}

#[test]
fn every_shared_scene_agrees() {
    let Some(root) = common::shared_scenes() else {
        return;
    };
    let files = common::gltf_files(&root);
    assert_eq!(files.len(), 34);
    let mut failures = Vec::new();
    for file in &files {
        let scene = Scene::load(file).unwrap();
        let name = file
            .strip_prefix(&root)
            .unwrap()
            .to_string_lossy()
            .into_owned();
        for method in Method::ALL {
            let outcomes = run(&name, &scene, &camera_for(&scene), 1, method);
            check(&outcomes, &scene, &mut failures);
        }
    }
    assert!(failures.is_empty(), "failed:\n{}", failures.join("\n"));
}

#[test]
fn flip_and_psnr_see_a_difference_and_none_between_equal_images() {
    let mut a = Film::new(32, 32, false);
    for (i, c) in a.color.iter_mut().enumerate() {
        *c = glam::Vec3::splat((i % 7) as f32 / 7.0);
    }
    let same = image_difference(&a, &a.clone()).unwrap();
    assert_eq!(same.mean_flip, 0.0);
    assert_eq!(same.psnr_db, None);
    let mut b = a.clone();
    for c in b.color.iter_mut().take(200) {
        *c = glam::Vec3::new(1.0, 0.0, 0.0);
    }
    let d = image_difference(&a, &b).unwrap();
    assert!(
        d.mean_flip > 0.05 && d.psnr_db.unwrap() < 30.0,
        "{} {:?}",
        d.mean_flip,
        d.psnr_db
    );
    assert_eq!(d.heat_map.len(), 32 * 32 * 3);
    assert!(image_difference(&a, &Film::new(16, 32, false)).is_err());
}

#[test]
fn raio_compare_writes_three_images_and_the_json_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let args = words("compare --width 96 --height 54 --spp 2 --json --quiet --out-dir cmp");
    let out = raio(&args, dir.path());
    assert_success(&out, "compare");
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    for key in [
        "pixels",
        "coverage_agreement",
        "silhouette_pixels",
        "depth_rel_err_p99",
        "mean_flip",
        "psnr_db",
    ] {
        assert!(report.get(key).is_some(), "{key} missing from {report}");
    }
    assert_eq!(report["pixels"], 96 * 54);
    assert!(report["coverage_agreement"].as_f64().unwrap() >= MIN_AGREEMENT);
    for name in ["trace.png", "raster.png", "diff.png"] {
        let image = image::open(dir.path().join("cmp").join(name)).unwrap();
        assert_eq!((image.width(), image.height()), (96, 54), "{name}");
    }
    // `raio raster` takes render's options and writes its image.
    let args =
        words("raster --width 64 --height 36 -o r.png --projection cabinet --cull-back-faces");
    let out = raio(&args, dir.path());
    assert_success(&out, "raster");
    let summary = common::stderr(&out);
    assert!(
        summary.contains("back faces removed") && summary.contains("segments"),
        "{summary}"
    );
    assert!(dir.path().join("r.png").exists());
    let args = words("raster --projection isometric:elevation=3 -o x.png");
    assert_refused(&raio(&args, dir.path()), &[], "isometric:elevation=3");
}

/// A wide S-shaped flat ribbon before a floor, seen through `camera` (TOML lines): its strip
/// must cover what the tracer's ribbon covers. `kind` is "flat" or "round".
fn ribbon_scene(camera: &str, kind: &str) -> String {
    format!(
        r#"
[render]
width = {WIDTH}
height = {HEIGHT}
spp = 1
background = [0.35, 0.45, 0.6]

[camera]
{camera}

[[light]]
position = [-4, 7, 5]
color = [1, 1, 1]

[[plane]]
point = [0, -1.5, 0]

[[curve]]
kind = "{kind}"
points = [[-2.2, -0.6, 0], [-0.8, 2.2, 1.2], [0.8, -2.2, -1.2], [2.2, 0.6, 0]]
radii = [0.45, 0.6, 0.6, 0.5]
"#
    )
}

#[test]
fn a_flat_curve_rasterizes_as_the_ribbon_the_tracer_sees() {
    const MIN_RIBBON_AGREEMENT: f64 = 0.99;
    let cameras = [
        (
            "perspective",
            "eye = [0.5, 1, 6]\ntarget = [0, 0, 0]\nfov = 50",
        ),
        (
            "orthographic",
            "projection = \"orthographic\"\neye = [0.5, 1, 6]\ntarget = [0, 0, 0]\nheight = 5.5\nnear = 0.1\nfar = 40",
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, camera) in cameras {
        let flat = dir.path().join(format!("{name}_flat.toml"));
        let round = dir.path().join(format!("{name}_round.toml"));
        std::fs::write(&flat, ribbon_scene(camera, "flat")).unwrap();
        std::fs::write(&round, ribbon_scene(camera, "round")).unwrap();
        // `raio compare` on the flat ribbon.
        let args = [
            "compare",
            flat.to_str().unwrap(),
            "--json",
            "--out-dir",
            "cmp",
        ];
        let out = raio(&args, dir.path());
        assert_success(&out, "compare");
        let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let agreement = report["coverage_agreement"].as_f64().unwrap();
        // The LOD line names the spans along the curve first, then the slices around.
        let log = common::stderr(&out);
        assert!(
            log.contains("curve (curved shape 0): ") && log.contains(" spans along x "),
            "{log}"
        );
        // The naive variant: the tube the rasterizer drew before (the round curve's own
        // tessellation: the same pieces, so the same primitive ids) against the tracer's ribbon.
        let scene = Scene::load(&flat).unwrap();
        let tube_scene = Scene::load(&round).unwrap();
        let accel = Accel::build(&scene, BuildPreset::Medium);
        let camera = Camera::new(&scene.cameras[0], WIDTH, HEIGHT);
        let window = RenderOptions::default().window(&camera);
        let trace = trace_ids(&accel, &camera, window);
        let tube = raster_ids(&tube_scene, &camera, window, &RasterOptions::default());
        let naive = coverage(&scene, &accel, window, &trace, &tube).agreement();
        println!(
            "{name}: flat ribbon coverage agreement {agreement:.5} (strip), {naive:.5} (tube); \
             mean FLIP {:.5}",
            report["mean_flip"].as_f64().unwrap()
        );
        assert!(agreement >= MIN_RIBBON_AGREEMENT, "{name}: {agreement}");
        assert!(
            naive < MIN_RIBBON_AGREEMENT,
            "{name}: the tube agrees ({naive})"
        );
    }
}

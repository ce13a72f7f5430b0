//! The curved shapes (cylinder, cone, disk, torus) through the public API — the scene's BVH
//! (`Accel::intersect`) and `surface_point` — against closed-form hits: t and the normal on the
//! side, the caps, from inside, through a disk's hole, the torus's four roots and rays grazing
//! its tube; reflected rays that never hit their own surface; the rasterizer's tessellation
//! covering what the tracer sees; and the TOML tables with their error messages.

mod common;

use std::path::Path;

use common::{lambert, perspective_camera, point_light};
use glam::{DVec3, Vec3};
use raio::accel::{Accel, BuildPreset};
use raio::camera::Camera;
use raio::geometry::curved::{Cone, CurvedKind, CurvedShape};
use raio::geometry::ray::Ray;
use raio::integrator::surface::{SurfacePoint, surface_point};
use raio::job::options::RenderOptions;
use raio::measure::compare::compare;
use raio::raster::RasterOptions;
use raio::scene::{Curved, Plane, PrimRef, Scene};

/// Relative tolerance on t for rays that cross the surface at a good angle.
const T_TOLERANCE: f64 = 1e-6;
/// Tolerance on each component of the unit normal.
const NORMAL_TOLERANCE: f32 = 1e-5;

fn scene_of(shapes: &[CurvedShape]) -> Scene {
    let mut scene = Scene::default();
    scene.materials.push(lambert(Vec3::splat(0.8)));
    scene.curved = shapes
        .iter()
        .map(|&shape| Curved { shape, material: 0 })
        .collect();
    scene.validate().expect("valid scene");
    scene
}

/// What the scene's BVH answers for the ray: the prim, t and the surface point.
fn trace(scene: &Scene, accel: &Accel, ray: &Ray) -> Option<(PrimRef, f32, SurfacePoint)> {
    let hit = accel.intersect(ray)?;
    Some((
        accel.prim_ref(hit.prim),
        hit.t,
        surface_point(scene, accel, ray, &hit),
    ))
}

/// Asserts a hit at `t` with the geometric normal `normal` (facing the ray) and `front`.
fn assert_hit(scene: &Scene, ray: &Ray, t: f64, normal: Vec3, front: bool, what: &str) {
    let accel = Accel::build(scene, BuildPreset::default());
    let (prim, got, sp) = trace(scene, &accel, ray).unwrap_or_else(|| panic!("{what}: missed"));
    assert!(matches!(prim, PrimRef::Curved(_)), "{what}: hit {prim:?}");
    let rel = (f64::from(got) - t).abs() / t;
    assert!(
        rel <= T_TOLERANCE,
        "{what}: t {got}, expected {t} ({rel:e})"
    );
    assert!(
        sp.geometric_normal.abs_diff_eq(normal, NORMAL_TOLERANCE),
        "{what}: normal {}, expected {normal}",
        sp.geometric_normal
    );
    assert_eq!(sp.front_face, front, "{what}: front face");
    let on = ray.at(got);
    assert!(
        (sp.p - on).length() <= 1e-5 * (1.0 + on.length()),
        "{what}: point {} far from the ray's {on}",
        sp.p
    );
}

fn assert_miss(scene: &Scene, ray: &Ray, what: &str) {
    let accel = Accel::build(scene, BuildPreset::default());
    if let Some((prim, t, _)) = trace(scene, &accel, ray) {
        panic!("{what}: should miss, hit {prim:?} at {t}");
    }
}

/// A frame off the world axes: the shape's axis and two unit vectors across it.
fn tilted() -> (Vec3, Vec3, Vec3) {
    let axis = Vec3::new(0.3, 1.0, -0.4).normalize();
    let across = axis.any_orthonormal_vector();
    (axis, across, axis.cross(across))
}

fn cone_kind(r0: f32, r1: f32, height: f32, open: bool) -> CurvedKind {
    CurvedKind::Cone(Cone {
        base_radius: r0,
        cap_radius: r1,
        height,
        open,
    })
}

#[test]
fn a_cylinder_is_hit_on_its_side_and_caps_where_the_formulas_say() {
    let (axis, n, m) = tilted();
    let base = Vec3::new(1.0, -2.0, 3.0);
    let (r, h) = (0.75f32, 2.5f32);
    let scene = scene_of(&[CurvedShape::new(cone_kind(r, r, h, false), base, axis)]);
    let mid = base + axis * (0.5 * h);
    // Across the axis at mid-height: t = D − r, normal along the ray back.
    let ray = Ray::new(mid + n * 5.0, -n);
    assert_hit(&scene, &ray, f64::from(5.0 - r), n, true, "side");
    // A ray along the axis from above meets the cap: t = 4, normal +axis.
    let ray = Ray::new(base + axis * (h + 4.0) + m * 0.3, -axis);
    assert_hit(&scene, &ray, 4.0, axis, true, "cap");
    let ray = Ray::new(base - axis * 3.0 + n * 0.5, axis);
    assert_hit(&scene, &ray, 3.0, -axis, true, "base");
    // Beside the side by 1e-3 and beyond the caps' rim: misses.
    assert_miss(
        &scene,
        &Ray::new(mid + n * 5.0 + m * (r + 1e-3), -n),
        "beside",
    );
    assert_miss(
        &scene,
        &Ray::new(base + axis * (h + 4.0) + m * (r + 1e-3), -axis),
        "past the rim",
    );
}

#[test]
fn from_inside_a_closed_cylinder_the_wall_is_seen_from_behind_and_an_open_one_lets_rays_in() {
    let (axis, n, _) = tilted();
    let base = Vec3::new(-1.0, 0.5, 2.0);
    let (r, h) = (0.5f32, 2.0f32);
    let closed = scene_of(&[CurvedShape::new(cone_kind(r, r, h, false), base, axis)]);
    let centre = base + axis * (0.5 * h);
    // From the centre outwards: t = r, the normal turned to face the ray, the back face.
    let ray = Ray::new(centre, n);
    assert_hit(&closed, &ray, f64::from(r), -n, false, "inside wall");
    // From inside up the axis: the cap's back at h/2.
    let ray = Ray::new(centre, axis);
    assert_hit(
        &closed,
        &ray,
        f64::from(0.5 * h),
        -axis,
        false,
        "inside cap",
    );
    // Open: a ray down the axis passes through; a slanted one hits the inside of the wall.
    let open = scene_of(&[CurvedShape::new(cone_kind(r, r, h, true), base, axis)]);
    assert_miss(
        &open,
        &Ray::new(base + axis * (h + 1.0), -axis),
        "down the axis",
    );
    // Starts 0.2 above the top on the axis; per unit t it goes 1 down and 0.5 across.
    let ray = Ray::new(base + axis * (h + 0.2), -axis + n * 0.5);
    assert_hit(&open, &ray, 1.0, -n, false, "inside of the open wall");
}

#[test]
fn a_cone_is_hit_on_its_slanted_side_and_its_caps() {
    let (axis, n, m) = tilted();
    let base = Vec3::new(0.5, 1.0, -1.0);
    let (r0, h) = (1.0f32, 2.0f32);
    // Pointed: the radius at height y is r0 (1 − y/h); the outward normal leans up by r0/h.
    let pointed = scene_of(&[CurvedShape::new(cone_kind(r0, 0.0, h, false), base, axis)]);
    let normal = (n * h + axis * r0).normalize();
    for y in [0.25f32, 1.0, 1.9] {
        let radius = r0 * (1.0 - y / h);
        let ray = Ray::new(base + axis * y + n * 4.0, -n);
        let what = format!("pointed side at y = {y}");
        assert_hit(&pointed, &ray, f64::from(4.0 - radius), normal, true, &what);
    }
    assert_miss(
        &pointed,
        &Ray::new(base + axis * 1.0 + n * 4.0 + m * 0.51, -n),
        "beside the side",
    );
    let ray = Ray::new(base - axis * 2.0 + m * 0.9, axis);
    assert_hit(&pointed, &ray, 2.0, -axis, true, "base");
    // Truncated: the small cap at the top.
    let truncated = scene_of(&[CurvedShape::new(cone_kind(r0, 0.4, h, false), base, axis)]);
    let ray = Ray::new(base + axis * (h + 1.5) + m * 0.3, -axis);
    assert_hit(&truncated, &ray, 1.5, axis, true, "cap");
    assert_miss(
        &truncated,
        &Ray::new(base + axis * (h + 1.5) + m * 1.05, -axis),
        "outside the base circle",
    );
}

#[test]
fn a_disk_is_hit_on_both_sides_and_not_in_its_hole() {
    let (normal, n, m) = tilted();
    let centre = Vec3::new(2.0, -1.0, 0.5);
    let scene = scene_of(&[CurvedShape::new(
        CurvedKind::Disk {
            radius: 1.0,
            hole_radius: 0.4,
        },
        centre,
        normal,
    )]);
    let ray = Ray::new(centre + normal * 3.0 + n * 0.7, -normal);
    assert_hit(&scene, &ray, 3.0, normal, true, "front");
    let ray = Ray::new(centre - normal * 2.0 + m * 0.7, normal * 2.0);
    assert_hit(&scene, &ray, 1.0, -normal, false, "back");
    assert_miss(
        &scene,
        &Ray::new(centre + normal * 3.0 + n * 0.39, -normal),
        "hole",
    );
    assert_miss(
        &scene,
        &Ray::new(centre + normal * 3.0 + m * 1.01, -normal),
        "outside",
    );
    // At an angle through the hole's middle.
    assert_miss(
        &scene,
        &Ray::new(centre + normal + n * 0.2, -normal - n * 0.2),
        "slanted through the hole",
    );
}

const MAJOR: f32 = 2.0;
const MINOR: f32 = 0.5;

fn torus_scene(centre: Vec3, axis: Vec3) -> Scene {
    scene_of(&[CurvedShape::new(
        CurvedKind::Torus {
            major: MAJOR,
            minor: MINOR,
        },
        centre,
        axis,
    )])
}

#[test]
fn a_ray_along_the_major_plane_meets_the_torus_four_times() {
    let (axis, n, _) = tilted();
    let centre = Vec3::new(-1.0, 3.0, 2.0);
    let scene = torus_scene(centre, axis);
    let start = 5.0f32;
    // From −5 along n: roots at ±(R ± r), i.e. t = 5 − 2.5, 5 − 1.5, 5 + 1.5, 5 + 2.5; the
    // normal facing the ray alternates between −n (outer walls) and +n (inner walls).
    let roots = [
        (start - MAJOR - MINOR, -n, true),
        (start - MAJOR + MINOR, -n, false),
        (start + MAJOR - MINOR, -n, true),
        (start + MAJOR + MINOR, -n, false),
    ];
    let mut t_min = 0.0f32;
    for (k, (t, normal, front)) in roots.into_iter().enumerate() {
        let mut ray = Ray::new(centre - n * start, n);
        ray.t_min = t_min;
        assert_hit(
            &scene,
            &ray,
            f64::from(t),
            normal,
            front,
            &format!("root {k}"),
        );
        t_min = t + 0.1;
    }
    let mut ray = Ray::new(centre - n * start, n);
    ray.t_min = t_min;
    assert_miss(&scene, &ray, "after the fourth root");
}

#[test]
fn a_ray_through_the_hole_meets_the_inner_side_of_the_tube() {
    let (axis, n, m) = tilted();
    let centre = Vec3::new(0.5, 0.0, -2.0);
    let scene = torus_scene(centre, axis);
    // From the centre outwards in the major plane: the inner equator at R − r, its outward
    // normal (towards the axis) facing the ray.
    let ray = Ray::new(centre, m);
    assert_hit(
        &scene,
        &ray,
        f64::from(MAJOR - MINOR),
        -m,
        true,
        "inner equator",
    );
    // From above the hole, aimed at the tube's inner point at 45° around it: the point
    // (R − r cos 45°) m + (r sin 45°) axis, normal −cos 45° m + sin 45° axis.
    let (c, s) = (
        std::f32::consts::FRAC_1_SQRT_2,
        std::f32::consts::FRAC_1_SQRT_2,
    );
    let target = centre + m * (MAJOR - MINOR * c) + axis * (MINOR * s);
    let normal = (-m * c + axis * s).normalize();
    let origin = centre + axis * 3.0;
    let ray = Ray::new(origin, target - origin);
    assert_hit(&scene, &ray, 1.0, normal, true, "inner side from above");
    // Straight down the axis: through the hole.
    assert_miss(
        &scene,
        &Ray::new(centre + axis * 3.0, -axis),
        "down the axis",
    );
    let _ = n;
}

/// The ray in the shape's local frame, in f64, its direction made unit.
fn local_ray(shape: &CurvedShape, ray: &Ray) -> (DVec3, DVec3, f64) {
    let o = shape.to_local(ray.origin.as_dvec3());
    let d = shape.to_local(ray.origin.as_dvec3() + ray.dir.as_dvec3()) - o;
    (o, d.normalize(), d.length())
}

#[test]
fn rays_grazing_the_tube_hit_just_inside_the_silhouette_and_miss_just_outside() {
    let (axis, n, m) = tilted();
    let centre = Vec3::new(3.0, -1.0, 1.0);
    let scene = torus_scene(centre, axis);
    let shape = scene.curved[0].shape;
    let accel = Accel::build(&scene, BuildPreset::default());
    let (outer, major, minor) = (f64::from(MAJOR + MINOR), f64::from(MAJOR), f64::from(MINOR));
    for eps in [1e-2f64, 1e-3, 1e-4] {
        // In the major plane, across the outer equator at distance R + r ∓ ε from the centre:
        // the entry of the chord of the outer circle.
        for (offset, hits) in [(outer - eps, true), (outer + eps, false)] {
            let ray = Ray::new(centre - n * 6.0 + m * offset as f32, n);
            let what = format!("outer silhouette at {offset} (ε {eps:e})");
            let found = trace(&scene, &accel, &ray);
            assert_eq!(found.is_some(), hits, "{what}");
            let Some((_, t, sp)) = found else { continue };
            let (o, d, len) = local_ray(&shape, &ray);
            let (a, b) = (d.x * d.x + d.z * d.z, o.x * d.x + o.z * d.z);
            let c = o.x * o.x + o.z * o.z - outer * outer;
            let expected = (-b - (b * b - a * c).sqrt()) / a / len;
            let rel = (f64::from(t) - expected).abs() / expected;
            assert!(rel < 1e-5, "{what}: t {t}, expected {expected} ({rel:e})");
            let p = o + d * expected * len;
            let radial = DVec3::new(p.x, 0.0, p.z).normalize();
            let normal = (shape.to_world(radial) - shape.to_world(DVec3::ZERO)).as_vec3();
            assert!(sp.geometric_normal.abs_diff_eq(normal, 1e-3), "{what}");
        }
        // Over the top of the tube, through the axis at height r ∓ ε: the tube's circle around
        // the near core point is entered r's chord half-width before it.
        for (height, hits) in [(minor - eps, true), (minor + eps, false)] {
            let ray = Ray::new(centre - n * 6.0 + axis * height as f32, n);
            let what = format!("over the tube at height {height} (ε {eps:e})");
            let found = trace(&scene, &accel, &ray);
            assert_eq!(found.is_some(), hits, "{what}");
            let Some((_, t, _)) = found else { continue };
            let (o, d, len) = local_ray(&shape, &ray);
            let along = -(o.x * d.x + o.z * d.z);
            let expected = (along - major - (minor * minor - o.y * o.y).sqrt()) / len;
            let rel = (f64::from(t) - expected).abs() / expected;
            assert!(rel < 1e-5, "{what}: t {t}, expected {expected} ({rel:e})");
        }
    }
}

#[test]
fn reflected_rays_never_hit_their_own_surface() {
    // Far from the origin, where a fixed offset would be too small; every shape convex but the
    // torus, which may meet a reflected ray again, but never within the tube's size.
    let far = Vec3::new(3.0e3, -1.2e3, 2.2e3);
    let (axis, _, _) = tilted();
    let shapes = [
        CurvedShape::new(cone_kind(1.0, 1.0, 2.0, false), far, axis),
        CurvedShape::new(cone_kind(1.0, 0.3, 2.0, false), far, axis),
        CurvedShape::new(
            CurvedKind::Disk {
                radius: 1.5,
                hole_radius: 0.5,
            },
            far,
            axis,
        ),
        CurvedShape::new(
            CurvedKind::Torus {
                major: MAJOR,
                minor: MINOR,
            },
            far,
            axis,
        ),
    ];
    for shape in shapes {
        let scene = scene_of(&[shape]);
        let accel = Accel::build(&scene, BuildPreset::default());
        let (centre, radius) = shape.bounding_sphere();
        let eye = (centre + DVec3::new(0.4, 0.7, 0.6) * 8.0 * radius).as_vec3();
        let (mut hits, mut rehits) = (0, 0);
        for j in 0..48 {
            for i in 0..48 {
                let u = (i as f32 + 0.5) / 24.0 - 1.0;
                let v = (j as f32 + 0.5) / 24.0 - 1.0;
                let forward = (centre.as_vec3() - eye).normalize();
                let side = forward.any_orthonormal_vector();
                let up = forward.cross(side);
                let dir = forward + (side * u + up * v) * 0.13;
                let Some((_, _, sp)) = trace(&scene, &accel, &Ray::new(eye, dir)) else {
                    continue;
                };
                hits += 1;
                let n = sp.geometric_normal;
                let reflected = dir - 2.0 * dir.dot(n) * n;
                let spawned = Ray::spawn(sp.p, sp.p_error, n, reflected);
                if let Some((_, t, _)) = trace(&scene, &accel, &spawned) {
                    let distance = t * spawned.dir.length();
                    assert!(
                        shape.kind.name() == "torus" && distance > 0.1 * MINOR,
                        "{}: the reflected ray hits its own surface at distance {distance}",
                        shape.kind.name()
                    );
                    rehits += 1;
                }
            }
        }
        println!(
            "{}: {hits} hits, {rehits} reflections meet it again",
            shape.kind.name()
        );
        assert!(hits > 300, "{}: only {hits} hits", shape.kind.name());
    }
}

#[test]
fn the_rasterizer_covers_the_pixels_the_tracer_sees() {
    // Every shape, open ones seen into, a disk from behind, on a floor, under a light.
    let (axis, _, _) = tilted();
    let mut scene = scene_of(&[
        CurvedShape::new(
            cone_kind(0.6, 0.6, 1.8, true),
            Vec3::new(-2.2, 0.0, 0.0),
            axis,
        ),
        CurvedShape::new(
            cone_kind(0.8, 0.2, 1.5, false),
            Vec3::new(-0.6, 0.0, 0.8),
            Vec3::Y,
        ),
        CurvedShape::new(
            cone_kind(0.7, 0.0, 1.4, true),
            Vec3::new(0.4, 0.0, -1.0),
            Vec3::Y,
        ),
        CurvedShape::new(
            CurvedKind::Disk {
                radius: 0.9,
                hole_radius: 0.3,
            },
            Vec3::new(1.0, 1.2, 0.5),
            Vec3::new(0.2, 0.3, -1.0),
        ),
        CurvedShape::new(
            CurvedKind::Torus {
                major: 0.8,
                minor: 0.25,
            },
            Vec3::new(2.4, 0.8, 0.0),
            Vec3::new(0.6, 1.0, 0.5),
        ),
    ]);
    scene.planes.push(Plane {
        point: Vec3::ZERO,
        normal: Vec3::Y,
        material: 0,
    });
    scene
        .lights
        .push(point_light(Vec3::new(-3.0, 6.0, 4.0), Vec3::splat(20.0)));
    let accel = Accel::build(&scene, BuildPreset::default());
    let spec = perspective_camera(Vec3::new(0.5, 3.5, 6.0), Vec3::new(0.2, 0.6, 0.0), 45.0);
    let camera = Camera::new(&spec, 200, 140);
    let c = compare(
        &scene,
        &accel,
        &camera,
        &RenderOptions::default(),
        &RasterOptions::default(),
    )
    .expect("compare");
    let cov = &c.coverage;
    println!(
        "agreement {:.5}, silhouette {}, interior {:?}, depth p99 {:?}, FLIP {:.4}",
        cov.agreement(),
        cov.silhouette,
        cov.interior,
        cov.depth_rel_err_p99,
        c.difference.mean_flip
    );
    assert!(cov.agreement() >= 0.995, "agreement {}", cov.agreement());
    assert!(cov.interior.is_empty(), "interior {:?}", cov.interior);
    assert!(cov.depth_rel_err_p99.is_some_and(|e| e <= 1e-5));
    assert!(c.difference.mean_flip <= 0.01);
    // Every shape was drawn at a level of detail within the tolerance.
    let lods = &c.raster_stats.curved;
    assert_eq!(lods.len(), 5);
    assert!(
        lods.iter()
            .all(|l| l.level.error_px.is_some_and(|e| e <= 0.1))
    );
}

fn parse(text: &str) -> Result<Scene, String> {
    raio::scene::toml::parse(text, Path::new("shapes_test.toml")).map_err(|e| e.to_string())
}

#[test]
fn the_toml_tables_place_the_shapes_and_bad_input_names_the_table() {
    let scene = parse(
        r#"
        [[cylinder]]
        base = [0, 0, 0]
        cap = [0, 0, 3]
        radius = 0.5
        open = true
        [[cone]]
        base = [1, 0, 0]
        base_radius = 1
        cap = [1, 2, 0]
        [[disk]]
        center = [0, 1, 0]
        normal = [0, 0, 2]
        radius = 2
        hole_radius = 1
        [[torus]]
        center = [0, 5, 0]
        major_radius = 2
        minor_radius = 0.5
        rotate = [90, 0, 0]
        "#,
    )
    .expect("valid");
    let names: Vec<&str> = scene.curved.iter().map(|c| c.shape.kind.name()).collect();
    assert_eq!(names, ["cylinder", "cone", "disk", "torus"]);
    let cylinder = &scene.curved[0].shape;
    assert!(cylinder.axes[1].abs_diff_eq(Vec3::Z, 1e-6));
    assert_eq!(
        cylinder.kind,
        cone_kind(0.5, 0.5, 3.0, true),
        "height from base to cap"
    );
    assert!(scene.curved[2].shape.axes[1].abs_diff_eq(Vec3::Z, 1e-6));
    // rotate = [90, 0, 0] turns the torus's y axis onto z: a ray down −z through the tube.
    let torus = &scene.curved[3].shape;
    assert!(torus.axes[1].abs_diff_eq(Vec3::Z, 1e-6));
    let t = torus.intersect(Vec3::new(2.0, 5.0, 10.0), Vec3::NEG_Z, 0.0, f32::INFINITY);
    assert!((t.unwrap() - 9.5).abs() < 1e-5, "{t:?}");

    let cases = [
        (
            "[[cylinder]]\nbase = [1, 1, 1]\ncap = [1, 1, 1]",
            "[[cylinder]] #1",
            "distinct",
        ),
        (
            "[[cylinder]]\nradius = 0",
            "[[cylinder]] #1",
            "`radius` must be > 0",
        ),
        ("[[cylinder]]\nradius = nan", "", "nan"),
        (
            "[[cylinder]]\ncap = [3e38, 0, -3e38]",
            "[[cylinder]] #1",
            "finite distance",
        ),
        ("[[cone]]\nbase_radius = 0", "[[cone]] #1", "both be 0"),
        (
            "[[cone]]\ncap_radius = -1",
            "[[cone]] #1",
            "`cap_radius` must be ≥ 0",
        ),
        (
            "[[disk]]\nradius = 1\nhole_radius = 1",
            "[[disk]] #1",
            "hole_radius",
        ),
        ("[[disk]]\nnormal = [0, 0, 0]", "[[disk]] #1", "zero vector"),
        (
            "[[torus]]\nmajor_radius = 1\nminor_radius = 1",
            "[[torus]] #1",
            "ring tori only",
        ),
        (
            "[[torus]]\nminor_radius = -0.1",
            "[[torus]] #1",
            "`minor_radius` must be > 0",
        ),
        ("[[torus]]\nrotate = [0, inf, 0]", "", "inf"),
        ("[[torus]]\nsize = 1", "", "unknown field"),
        (
            "[[cone]]\nmaterial = \"gold\"",
            "[[cone]] #1",
            "unknown material 'gold'",
        ),
    ];
    for (text, table, problem) in cases {
        let e = parse(text).expect_err(text);
        assert!(e.contains("shapes_test.toml"), "{text}: {e}");
        assert!(e.contains(table), "{text}: {e}");
        assert!(e.contains(problem), "{text}: {e}");
    }
}

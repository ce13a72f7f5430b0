//! The lecture's projections, checked against their definitions: the worked perspective example,
//! foreshortening in isometric / dimetric / trimetric views, true length and the l-scaled
//! receding axis in oblique views, the vanishing points of 1-, 2- and 3-point perspective, and
//! parallel rays from the near plane for every parallel kind. Also the TOML `[camera]` kinds
//! and `raio project`.

mod common;

use std::path::Path;

use glam::{DMat4, DVec2, DVec3, Vec3};
use raio::camera::Camera;
use raio::camera::CameraSpec;
use raio::camera::projection::{Projection, isometric_elevation};
use raio::camera::view::ProjectionKind;
use raio::camera::wireframe;
use raio::geometry::bounds::Bounds;

use common::{assert_refused, assert_success, raio};

/// The unit cube [0, 1]³.
fn unit_cube() -> Bounds {
    Bounds {
        min: Vec3::ZERO,
        max: Vec3::ONE,
    }
}

fn kind(spec: &str) -> ProjectionKind {
    ProjectionKind::parse(spec).unwrap_or_else(|e| panic!("{spec}: {e}"))
}

/// A camera of `spec` framing the unit cube, square image.
fn framed(spec: &str) -> CameraSpec {
    kind(spec).framing_camera(&unit_cube(), 1.0, None)
}

fn clip_from_world(spec: &CameraSpec) -> DMat4 {
    spec.projection
        .clip_from_camera(1.0, spec.znear, spec.zfar)
        .as_dmat4()
        * spec.world_from_camera.as_dmat4().inverse()
}

/// Picture-plane coordinates of a world point (normalised device x, y times the window's half
/// extent: scene units for parallel projections).
fn picture(spec: &CameraSpec, p: DVec3) -> DVec2 {
    let c = clip_from_world(spec) * p.extend(1.0);
    let half = spec.projection.picture_half_extent(1.0).as_dvec2();
    DVec2::new(c.x / c.w, c.y / c.w) * half
}

/// The projected lengths of the unit X, Y and Z axes.
fn foreshortening(spec: &CameraSpec) -> [f64; 3] {
    let o = picture(spec, DVec3::ZERO);
    [DVec3::X, DVec3::Y, DVec3::Z].map(|a| (picture(spec, a) - o).length())
}

#[test]
fn the_lectures_example_projects_onto_z_20_through_the_camera_pipeline() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/lecture_wireframe.txt"),
    )
    .unwrap();
    let object = wireframe::parse(&text, Path::new("lecture_wireframe.txt")).unwrap();
    assert_eq!(object.points.len(), 5);
    assert_eq!(object.edges.len(), 8);
    let projected = wireframe::project(&object, &kind("perspective:d=20")).unwrap();
    for ((_, p), (_, q)) in object.points.iter().zip(&projected) {
        // The definition: x' = x·d/z, y' = y·d/z.
        assert!((q.x - p.x * 20.0 / p.z).abs() < 1e-4, "{p} -> {q}");
        assert!((q.y - p.y * 20.0 / p.z).abs() < 1e-4, "{p} -> {q}");
    }
    let csv = wireframe::csv(&projected, 2);
    assert_eq!(
        csv,
        "id,x,y\n1,20,30\n2,40,40\n3,80,40\n4,6.67,13.33\n5,20,11.43\n"
    );
}

#[test]
fn raio_project_prints_the_lectures_answers_and_draws_the_svg() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("wire.svg");
    let args = [
        "project",
        "scenes/lecture_wireframe.txt",
        "--projection",
        "perspective:d=20",
        "--svg",
        svg.to_str().unwrap(),
    ];
    let out = raio(&args, Path::new(env!("CARGO_MANIFEST_DIR")));
    assert_success(&out, "project");
    let stdout = String::from_utf8(out.stdout).unwrap();
    println!("{stdout}");
    assert_eq!(
        stdout,
        "id,x,y\n1,20,30\n2,40,40\n3,80,40\n4,6.67,13.33\n5,20,11.43\n"
    );
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(drawing.matches("<line").count(), 8, "one line per edge");
    assert_eq!(drawing.matches("<circle").count(), 5, "one dot per point");

    // The oblique projections follow the lecture's x_p = x + z·l·cos α, y_p = y + z·l·sin α.
    let object = wireframe::load(Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/lecture_wireframe.txt"
    )))
    .unwrap();
    for (spec, l, alpha) in [
        ("cavalier", 1.0f64, 45f64),
        ("cabinet", 0.5, 45.0),
        ("oblique:l=0.7,angle=30", 0.7, 30.0),
    ] {
        let projected = wireframe::project(&object, &kind(spec)).unwrap();
        let (s, c) = alpha.to_radians().sin_cos();
        for ((_, p), (_, q)) in object.points.iter().zip(&projected) {
            assert!(
                (q.x - (p.x + p.z * l * c)).abs() < 1e-4,
                "{spec}: {p} -> {q}"
            );
            assert!(
                (q.y - (p.y + p.z * l * s)).abs() < 1e-4,
                "{spec}: {p} -> {q}"
            );
        }
    }

    // A bad file names itself and the line.
    common::write(dir.path(), "bad.txt", "points\n1 0 0 1\nedges\n1 1 9\n");
    let out = raio(&["project", "bad.txt"], dir.path());
    assert_refused(&out, &["bad.txt", "line 4", "point 9"], "bad.txt");
}

#[test]
fn isometric_foreshortens_the_three_axes_equally() {
    let spec = framed("isometric");
    let f = foreshortening(&spec);
    println!("isometric foreshortening {f:?}");
    let expected = (2.0f64 / 3.0).sqrt();
    for v in f {
        assert!((v - expected).abs() < 1e-5, "{f:?}");
    }
    // The normal of the picture plane (the camera's back axis) makes equal angles with the axes,
    // the lecture's 54.73°.
    let n = spec.world_from_camera.z_axis.truncate().as_dvec3();
    for axis in [DVec3::X, DVec3::Y, DVec3::Z] {
        let angle = n.dot(axis).acos().to_degrees();
        assert!((angle - 54.7356).abs() < 1e-3, "angle {angle}");
    }
    assert!((f64::from(isometric_elevation()).to_degrees() - 35.2644).abs() < 1e-3);
}

#[test]
fn dimetric_foreshortens_two_axes_equally_and_trimetric_none() {
    let f = foreshortening(&framed("dimetric:elevation=20"));
    println!("dimetric foreshortening {f:?}");
    assert!((f[0] - f[2]).abs() < 1e-5, "x and z: {f:?}");
    assert!((f[1] - f[0]).abs() > 0.05, "y differs: {f:?}");
    let spec = framed("trimetric:azimuth=30,elevation=20");
    let f = foreshortening(&spec);
    println!("trimetric foreshortening {f:?}");
    for (i, j) in [(0, 1), (1, 2), (0, 2)] {
        assert!((f[i] - f[j]).abs() > 0.02, "{f:?}");
    }
    // Each is √(1 − n_i²), n the plane's unit normal.
    let n = spec.world_from_camera.z_axis.truncate().as_dvec3();
    for (k, v) in f.iter().enumerate() {
        assert!((v - (1.0 - n[k] * n[k]).sqrt()).abs() < 1e-5);
    }
    assert!(ProjectionKind::parse("dimetric:elevation=35.26439").is_err());
    assert!(ProjectionKind::parse("trimetric:azimuth=45,elevation=20").is_err());
}

#[test]
fn oblique_keeps_faces_parallel_to_the_plane_true_and_scales_the_receding_axis_by_l() {
    for (spec, l, alpha) in [
        ("cavalier", 1.0f64, 45f64),
        ("cabinet", 0.5, 45.0),
        ("oblique:l=0.75,angle=30", 0.75, 30.0),
    ] {
        let camera = framed(spec);
        let axes = [0, 1, 2].map(|k| camera.world_from_camera.col(k).truncate().as_dvec3());
        let origin = DVec3::new(0.5, 0.5, 0.5);
        let o = picture(&camera, origin);
        // A face parallel to the picture plane: its edges keep their true length and direction.
        let right = picture(&camera, origin + axes[0]) - o;
        let up = picture(&camera, origin + axes[1]) - o;
        assert!((right - DVec2::X).length() < 1e-5, "{spec}: right {right}");
        assert!((up - DVec2::Y).length() < 1e-5, "{spec}: up {up}");
        // A unit step away from the viewer lands l away, at angle α.
        let receding = picture(&camera, origin - axes[2]) - o;
        println!("{spec}: receding unit axis -> {receding}");
        assert!((receding.length() - l).abs() < 1e-5, "{spec}: {receding}");
        let angle = receding.y.atan2(receding.x).to_degrees();
        assert!((angle - alpha).abs() < 1e-3, "{spec}: angle {angle}");
    }
}

/// The vanishing point of direction `d` (`None` when its lines stay parallel on the picture).
fn vanishing_point(m: &DMat4, d: DVec3) -> Option<DVec2> {
    let c = *m * d.extend(0.0);
    (c.w.abs() > 1e-9 * c.length()).then(|| DVec2::new(c.x / c.w, c.y / c.w))
}

fn screen(m: &DMat4, p: DVec3) -> DVec2 {
    let c = *m * p.extend(1.0);
    DVec2::new(c.x / c.w, c.y / c.w)
}

#[test]
fn one_two_and_three_point_perspective_have_that_many_vanishing_points() {
    let cube = [0, 1, 2].map(|axis| {
        // The four edges of the unit cube along `axis`.
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(u, v)| {
            let mut p = DVec3::ZERO;
            p[a] = u;
            p[b] = v;
            let mut q = p;
            q[axis] = 1.0;
            (p, q)
        })
    });
    for (spec, expected) in [("one-point", 1), ("two-point", 2), ("three-point", 3)] {
        let camera = framed(spec);
        let m = clip_from_world(&camera);
        let mut count = 0;
        for (axis, edges) in cube.iter().enumerate() {
            let mut d = DVec3::ZERO;
            d[axis] = 1.0;
            match vanishing_point(&m, d) {
                Some(vp) => {
                    count += 1;
                    // Every projected edge along this axis, extended, passes through it.
                    for (p, q) in edges {
                        let (a, b) = (screen(&m, *p), screen(&m, *q));
                        let miss =
                            (b - a).perp_dot(vp - a) / ((b - a).length() * (vp - a).length());
                        assert!(miss.abs() < 1e-6, "{spec}: axis {axis} edge misses {vp}");
                    }
                }
                None => {
                    // Its edges stay parallel on the picture.
                    let dirs: Vec<DVec2> = edges
                        .iter()
                        .map(|(p, q)| (screen(&m, *q) - screen(&m, *p)).normalize())
                        .collect();
                    for w in dirs.windows(2) {
                        assert!(w[0].perp_dot(w[1]).abs() < 1e-6, "{spec}: axis {axis}");
                    }
                }
            }
        }
        println!("{spec}: {count} vanishing points");
        assert_eq!(count, expected, "{spec}");
    }
}

#[test]
fn every_parallel_kind_casts_parallel_rays_from_the_near_plane() {
    for spec in [
        "orthographic",
        "top",
        "front",
        "side",
        "isometric",
        "dimetric",
        "trimetric",
        "oblique:l=0.6,angle=20",
        "cavalier",
        "cabinet",
    ] {
        let c = framed(spec);
        let camera = Camera::new(&c, 64, 48);
        assert!(camera.center_of_projection().is_none(), "{spec}");
        let eye = c.world_from_camera.w_axis.truncate();
        let back = c.world_from_camera.z_axis.truncate();
        let central = camera.ray(32.0, 24.0);
        for (x, y) in [
            (0.0, 0.0),
            (64.0, 0.0),
            (0.0, 48.0),
            (64.0, 48.0),
            (10.5, 40.25),
        ] {
            let ray = camera.ray(x, y);
            assert!(
                ray.dir.abs_diff_eq(central.dir, 1e-6),
                "{spec}: rays are parallel"
            );
            let depth = (ray.origin - eye).dot(-back);
            assert!(
                (depth - c.znear).abs() < 1e-4 * c.znear.max(1.0),
                "{spec}: origin on the near plane"
            );
        }
        // Orthographic rays are perpendicular to the picture plane, oblique ones lean by atan(l).
        let (d, axis) = (central.dir.as_dvec3(), -back.as_dvec3());
        let lean = d.cross(axis).length().atan2(d.dot(axis)).to_degrees() as f32;
        let expected = match c.projection {
            Projection::Oblique { length, .. } => length.atan().to_degrees(),
            _ => 0.0,
        };
        assert!((lean - expected).abs() < 1e-3, "{spec}: lean {lean}");
    }
    for spec in ["perspective", "one-point", "two-point", "three-point"] {
        let c = framed(spec);
        let camera = Camera::new(&c, 64, 48);
        let eye = c.world_from_camera.w_axis.truncate();
        let centre = camera.center_of_projection().unwrap();
        assert!(centre.abs_diff_eq(eye, 1e-4), "{spec}");
        assert!(camera.ray(3.0, 7.0).origin.abs_diff_eq(eye, 1e-4));
    }
}

#[test]
fn principal_views_look_along_the_axes() {
    // A point in front (+Z), above (+Y) and to the right (+X) of the centre of the unit cube.
    let centre = DVec3::splat(0.5);
    let top = framed("top");
    let d = picture(&top, centre + DVec3::Z) - picture(&top, centre);
    assert!(
        d.abs_diff_eq(DVec2::NEG_Y, 1e-5),
        "top view: the front is down, {d}"
    );
    let d = picture(&top, centre + DVec3::X) - picture(&top, centre);
    assert!(d.abs_diff_eq(DVec2::X, 1e-5));
    let front = framed("front");
    let d = picture(&front, centre + DVec3::Y) - picture(&front, centre);
    assert!(d.abs_diff_eq(DVec2::Y, 1e-5));
    let side = framed("side");
    let d = picture(&side, centre + DVec3::NEG_Z) - picture(&side, centre);
    assert!(
        d.abs_diff_eq(DVec2::X, 1e-5),
        "side view from +X: the back is right"
    );
}

fn toml_camera(body: &str) -> Result<CameraSpec, String> {
    raio::scene::toml::parse(&format!("[camera]\n{body}"), Path::new("cam.toml"))
        .map(|s| s.cameras[0].clone())
        .map_err(|e| e.to_string())
}

#[test]
fn toml_cameras_select_every_kind() {
    let c = toml_camera("projection = \"isometric\"\ntarget = [1, 0, 0]\ndistance = 6\nheight = 3")
        .unwrap();
    let eye = c.world_from_camera.w_axis.truncate();
    assert!(eye.abs_diff_eq(Vec3::new(1.0, 0.0, 0.0) + Vec3::ONE.normalize() * 6.0, 1e-5));
    assert_eq!(c.projection, Projection::Orthographic { height: 3.0 });
    let c = toml_camera("projection = \"orthographic\"\nview = \"top\"").unwrap();
    assert!(
        c.world_from_camera
            .w_axis
            .truncate()
            .abs_diff_eq(Vec3::new(0.0, 10.0, 0.0), 1e-5)
    );
    assert!(
        c.world_from_camera
            .y_axis
            .truncate()
            .abs_diff_eq(Vec3::NEG_Z, 1e-6)
    );
    let c = toml_camera("projection = \"cabinet\"\neye = [0, 0, 4]").unwrap();
    match c.projection {
        Projection::Oblique {
            length,
            angle,
            plane_distance,
            ..
        } => {
            assert_eq!(length, 0.5);
            assert!((angle.to_degrees() - 45.0).abs() < 1e-4);
            assert!(
                (plane_distance - 4.0).abs() < 1e-6,
                "the plane goes through the target"
            );
        }
        p => panic!("cabinet gave {p:?}"),
    }
    let c =
        toml_camera("projection = \"oblique\"\noblique_length = 0.8\noblique_angle = 30").unwrap();
    assert!(matches!(c.projection, Projection::Oblique { length, .. } if length == 0.8));
    let c = toml_camera("vanishing_points = 2\ndistance = 8\nfov = 50").unwrap();
    let eye = c.world_from_camera.w_axis.truncate();
    assert!((eye.length() - 8.0).abs() < 1e-5 && eye.y.abs() < 1e-6 && eye.x > 0.0);
    for kind in [
        "dimetric\"\nelevation = 25",
        "trimetric\"\nazimuth = 20\nelevation = 40",
    ] {
        toml_camera(&format!("projection = \"{kind}")).unwrap();
    }

    for (body, wanted) in [
        ("projection = \"isometric\"\neye = [1, 2, 3]", "`eye`"),
        ("distance = 3", "`distance`"),
        ("height = 3", "`height`"),
        ("projection = \"isometric\"\nfov = 30", "`fov`"),
        ("vanishing_points = 4", "1, 2 or 3"),
        (
            "projection = \"dimetric\"\nelevation = 35.26439",
            "isometric",
        ),
        (
            "projection = \"cavalier\"\noblique_length = 2",
            "`oblique_length`",
        ),
        ("projection = \"perspective\"\nview = \"top\"", "`view`"),
        (
            "projection = \"oblique\"\noblique_length = 0",
            "`oblique_length`",
        ),
        (
            "projection = \"trimetric\"\nazimuth = 45\nelevation = 20",
            "dimetric",
        ),
    ] {
        let err = toml_camera(body).expect_err(body);
        assert!(
            err.contains("cam.toml") && err.contains(wanted),
            "{body}: {err}"
        );
    }
}

#[test]
fn projection_specs_are_checked() {
    for bad in [
        "bogus",
        "oblique:l=-1",
        "perspective:fov=10,d=3",
        "isometric:foo=1",
        "perspective:fov=200",
        "perspective:window=2",
        "oblique:l",
    ] {
        assert!(ProjectionKind::parse(bad).is_err(), "{bad} was accepted");
    }
    for good in [
        "perspective:fov=30",
        "perspective:d=2,window=1",
        "two-point:fov=50",
        "side",
    ] {
        assert_eq!(kind(good).name(), good.split(':').next().unwrap());
    }
}

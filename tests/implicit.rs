//! Implicit surfaces through the public API: the isosurface of x² + y² + z² − 1 (by the
//! Lipschitz bound and by interval arithmetic) against the analytic sphere on random rays; a
//! `max_gradient` that is too small detected and warned about (library and command line), beside
//! a right one that is not; a thin feature that interval bisection finds and a fixed-step march
//! misses, both run in the same test; a one-component blob against the sphere of its threshold
//! radius; the expression parser's errors; and bad TOML tables refused with the file and the
//! problem named.

mod common;

use std::sync::Arc;

use glam::{DAffine3, DVec3};
use raio::geometry::csg::{Csg, Node, Solid, SolidKind};
use raio::geometry::implicit::{Blob, Component, Container, Implicit, Isosurface, compile};

/// A small deterministic generator of numbers in [0, 1).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A point uniformly in the ball of radius `r`.
    fn in_ball(&mut self, r: f64) -> DVec3 {
        loop {
            let p = DVec3::new(self.next(), self.next(), self.next()) * 2.0 - 1.0;
            if p.length_squared() <= 1.0 {
                return p * r;
            }
        }
    }
}

fn tree(implicit: Implicit) -> Csg {
    let solid = Solid::new(SolidKind::Implicit(Arc::new(implicit)), DAffine3::IDENTITY);
    Csg::new(Node::Leaf(0), vec![solid])
}

fn unit_quadric(max_gradient: Option<f64>) -> Isosurface {
    let container = Container::Sphere {
        center: DVec3::ZERO,
        radius: 2.0,
    };
    Isosurface::new("x^2 + y^2 + z^2 - 1", 0.0, container, max_gradient).expect("compiles")
}

/// The first t > 0 where o + t·d meets the sphere of `radius` around the origin (|d| = 1).
fn sphere_hit(o: DVec3, d: DVec3, radius: f64) -> Option<f64> {
    let b = o.dot(d);
    let c = o.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    [-b - disc.sqrt(), -b + disc.sqrt()]
        .into_iter()
        .find(|&t| t > 1e-9)
}

/// Random rays (from outside, 3 to 5 from the centre, and from inside) against the sphere of
/// `radius`: (rays compared, the largest |Δt| and normal error, rays whose hit or miss
/// differs). Grazing rays (within 1e-6 of tangent) are left out.
fn against_sphere(csg: &Csg, radius: f64, n: usize) -> (usize, f64, f64, usize) {
    let mut rng = Rng(7);
    let (mut compared, mut dt, mut dn, mut wrong) = (0, 0.0f64, 0.0f64, 0);
    for k in 0..n {
        let o = if k % 4 == 0 {
            rng.in_ball(0.9 * radius)
        } else {
            rng.in_ball(1.0).normalize() * (3.0 + 2.0 * rng.next())
        };
        let d = (rng.in_ball(1.3 * radius) - o).normalize();
        let closest = (o - o.dot(d) * d).length();
        if (closest - radius).abs() < 1e-6 {
            continue;
        }
        compared += 1;
        let exact = sphere_hit(o, d, radius);
        let got = csg.intersect_f64(o, d, 1e-9, f64::INFINITY);
        match (exact, got) {
            (Some(te), Some((t, leaf))) => {
                dt = dt.max((t - te).abs());
                let point = csg.surface_at(leaf, o + t * d);
                let normal = (o + te * d) / radius;
                dn = dn.max((point.normal - normal).length());
            }
            (None, None) => {}
            _ => wrong += 1,
        }
    }
    (compared, dt, dn, wrong)
}

#[test]
fn the_isosurface_of_the_unit_quadric_is_the_unit_sphere() {
    for (gradient, name) in [(Some(4.0), "max_gradient 4"), (None, "intervals")] {
        let csg = tree(Implicit::Isosurface(unit_quadric(gradient)));
        let (compared, dt, dn, wrong) = against_sphere(&csg, 1.0, 20_000);
        println!(
            "{name}: {compared} rays, max |Δt| {dt:.2e}, max |Δn| {dn:.2e}, {wrong} hit/miss off"
        );
        assert_eq!(wrong, 0, "{name}: hit or miss differs");
        assert!(dt <= 1e-6 && dn <= 1e-6, "{name}: |Δt| {dt}, |Δn| {dn}");
    }
}

#[test]
fn a_blob_of_one_component_is_the_sphere_of_its_threshold_radius() {
    // strength 2 · (1 − r²/1.5²)² = 0.5 where r = 1.5 · √(1 − √(1/4)) = 1.5/√2.
    let component = Component {
        center: DVec3::ZERO,
        radius: 1.5,
        strength: 2.0,
    };
    let radius = 1.5 / 2f64.sqrt();
    let csg = tree(Implicit::Blob(Blob::new(vec![component], 0.5)));
    let (compared, dt, dn, wrong) = against_sphere(&csg, radius, 20_000);
    println!("blob: {compared} rays, max |Δt| {dt:.2e}, max |Δn| {dn:.2e}, {wrong} hit/miss off");
    assert_eq!(wrong, 0);
    assert!(dt <= 1e-6 && dn <= 1e-6, "|Δt| {dt}, |Δn| {dn}");
}

#[test]
fn the_crossings_of_a_blob_of_many_components_lie_on_its_surface() {
    let mut rng = Rng(3);
    let components: Vec<Component> = (0..12)
        .map(|_| Component {
            center: rng.in_ball(1.0),
            radius: 0.4 + 0.4 * rng.next(),
            strength: if rng.next() < 0.2 { -0.5 } else { 1.0 },
        })
        .collect();
    let blob = Blob::new(components, 0.4);
    let (mut crossings, mut worst) = (0, 0.0f64);
    for _ in 0..5000 {
        let o = rng.in_ball(1.0).normalize() * 4.0;
        let d = rng.in_ball(1.5) - o;
        let mut ts = Vec::new();
        blob.crossings(o, d, &mut ts);
        for t in ts {
            crossings += 1;
            worst = worst.max((blob.field(o + t * d) - 0.4).abs());
        }
    }
    println!("{crossings} crossings, largest |field − threshold| {worst:.2e}");
    assert!(
        crossings > 5000 && worst < 1e-9,
        "{crossings} crossings, {worst}"
    );
}

/// 4·f_sphere has |∇f| = 4 everywhere: `max_gradient` 1 is too small, 5 is safe.
fn steep(max_gradient: f64) -> Isosurface {
    let container = Container::Box {
        lo: DVec3::splat(-2.0),
        hi: DVec3::splat(2.0),
    };
    Isosurface::new("4*f_sphere(x, y, z, 1)", 0.0, container, Some(max_gradient)).unwrap()
}

#[test]
fn a_max_gradient_that_is_too_small_is_detected_and_warned_about() {
    let mut misses = [0usize; 2];
    for (slot, g) in [1.0, 5.0].into_iter().enumerate() {
        let mut rng = Rng(11);
        let csg = tree(Implicit::Isosurface(steep(g)));
        for _ in 0..2000 {
            let o = rng.in_ball(1.0).normalize() * 4.0;
            let d = (rng.in_ball(0.9) - o).normalize();
            misses[slot] += usize::from(csg.intersect_f64(o, d, 0.0, 1e9).is_none());
        }
        let traced = isosurface_of(&csg);
        let seen = traced.meter.seen();
        let warning = traced.gradient_warning();
        println!(
            "max_gradient {g}: seen {seen:.4}, {} misses, warning {warning:?}",
            misses[slot]
        );
        assert!(seen > 3.8 && seen <= 4.0 + 1e-9, "seen {seen}");
        assert_eq!(warning.is_some(), g < 4.0, "max_gradient {g}: {warning:?}");
        if let Some(w) = warning {
            assert!(w.contains(&format!("reached {seen:.4}")), "{w}");
        }
    }
    // Every ray aims into the ball: the too-small bound loses surface, the right one none.
    assert!(misses[0] > 0 && misses[1] == 0, "misses {misses:?}");
}

/// The isosurface of a tree of one.
fn isosurface_of(csg: &Csg) -> &Isosurface {
    match &csg.solids[0].kind {
        SolidKind::Implicit(i) => match i.as_ref() {
            Implicit::Isosurface(s) => s,
            Implicit::Blob(_) => panic!("a blob"),
        },
        _ => panic!("not implicit"),
    }
}

#[test]
fn the_render_warns_about_a_max_gradient_that_is_too_small_as_povray_does() {
    let dir = tempfile::tempdir().unwrap();
    for (g, warned) in [(1, true), (5, false)] {
        let scene = format!(
            "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\n[[light]]\nposition = [2, 3, 5]\n\
             [[isosurface]]\nname = \"steep\"\nfunction = \"4*f_sphere(x, y, z, 1)\"\n\
             max_gradient = {g}\ncontained_by = {{ min = [-2, -2, -2], max = [2, 2, 2] }}\n"
        );
        let path = common::write(dir.path(), &format!("steep{g}.toml"), scene);
        let args = [
            "render",
            path.to_str().unwrap(),
            "--width",
            "48",
            "-o",
            "out.png",
        ];
        let out = common::raio(&args, dir.path());
        common::assert_success(&out, "render");
        let said = common::stderr(&out);
        println!("max_gradient {g}: {said}");
        assert_eq!(
            said.contains("warning: isosurface 'steep'"),
            warned,
            "{said}"
        );
        assert_eq!(said.contains("above max_gradient"), warned, "{said}");
    }
}

/// A ball of radius 0.001 at (0.31, 0.17, −0.23) in the box [−1, 1]³ (off the box's planes of
/// symmetry, so that no chord's middle, the first split, lands on it).
fn speck() -> Isosurface {
    let container = Container::Box {
        lo: DVec3::splat(-1.0),
        hi: DVec3::splat(1.0),
    };
    Isosurface::new(
        "f_sphere(x - 0.31, y - 0.17, z + 0.23, 0.001)",
        0.0,
        container,
        None,
    )
    .unwrap()
}

/// The naive method: f sampled at `steps` even steps along the container's chord, a root where
/// two samples differ in sign.
fn march(surface: &Isosurface, o: DVec3, d: DVec3, steps: usize) -> Option<f64> {
    let (t0, t1) = surface.container.span(o, d)?;
    let mut previous = surface.value(o + t0 * d);
    for k in 1..=steps {
        let t = t0 + (t1 - t0) * k as f64 / steps as f64;
        let v = surface.value(o + t * d);
        if (v < 0.0) != (previous < 0.0) {
            return Some(t);
        }
        previous = v;
    }
    None
}

#[test]
fn intervals_find_a_thin_feature_that_a_fixed_step_march_misses() {
    let surface = speck();
    let csg = tree(Implicit::Isosurface(surface.clone()));
    let centre = DVec3::new(0.31, 0.17, -0.23);
    let mut rng = Rng(5);
    let (mut found, mut marched, mut rays) = (0, 0, 0);
    for _ in 0..2000 {
        let o = rng.in_ball(1.0).normalize() * 3.0 + centre;
        let d = (centre + rng.in_ball(0.00095) - o).normalize();
        let exact = sphere_hit(o - centre, d, 0.001).expect("aimed at the speck");
        rays += 1;
        if let Some((t, _)) = csg.intersect_f64(o, d, 0.0, 1e9) {
            found += usize::from((t - exact).abs() < 1e-6);
        }
        marched += usize::from(march(&surface, o, d, 256).is_some());
    }
    println!(
        "a speck of radius 0.001: intervals find {found} of {rays}, a 256-step march {marched}"
    );
    assert_eq!(found, rays, "interval bisection missed the speck");
    assert!(marched < rays / 2, "the march found {marched} of {rays}");
}

#[test]
fn the_parser_compiles_povray_precedence_and_names_its_errors() {
    let at = |text: &str, p: [f64; 3]| compile(text).expect(text).at(p);
    assert_eq!(at("2^3^2", [0.0; 3]), 512.0);
    assert_eq!(at("-x^2", [3.0, 0.0, 0.0]), -9.0);
    assert_eq!(at("1 - 2 - 3", [0.0; 3]), -4.0);
    assert_eq!(at("max(x, min(y, z)) / 2", [1.0, 4.0, 3.0]), 1.5);
    assert!((at("f_torus(x, y, z, 1, 0.25)", [1.0, 0.0, 0.0]) + 0.25).abs() < 1e-15);
    assert!((at("f_sphere(x, y, z, 1)", [3.0, 4.0, 0.0]) - 4.0).abs() < 1e-15);
    let cases = [
        ("x + foo(y)", 5, "unknown name 'foo'"),
        ("(x + y", 1, "unbalanced '('"),
        ("x + y)", 6, "unbalanced ')'"),
        ("sin(x, y)", 1, "sin takes 1 argument, found 2"),
        (
            "f_sphere(x, y, z)",
            1,
            "f_sphere takes 4 arguments, found 3",
        ),
        ("x $ y", 3, "unexpected character '$'"),
        ("x * * y", 5, "expected a value"),
        ("", 1, "empty"),
        ("2 x", 3, "expected an operator"),
    ];
    for (text, column, words) in cases {
        let e = compile(text).expect_err(text);
        println!("{text:?}: {e}");
        assert_eq!(e.column, column, "{text:?}: {e}");
        assert!(e.message.contains(words), "{text:?}: {e}");
    }
    let deep = format!("{}x{}", "(".repeat(1000), ")".repeat(1000));
    assert!(compile(&deep).unwrap_err().message.contains("nested"));
    let long_sum = vec!["x"; 3000].join("+");
    assert!(compile(&long_sum).unwrap_err().message.contains("longer"));
}

/// Bad tables: each case is a file name and the words its refusal must hold (after `|`, split at
/// `;`), then the file's lines, up to a line `---`.
const BAD: &str = r#"
nan.toml | finite
[[isosurface]]
function = "x"
threshold = nan
---
nofunction.toml | [[isosurface]] #1; needs a `function`
[[isosurface]]
max_gradient = 2
---
unknown.toml | column 5; unknown name 'blob'
[[isosurface]]
function = "x + blob(y)"
---
arity.toml | max takes 2 arguments
[[isosurface]]
function = "max(x)"
---
gradient.toml | max_gradient must be finite and > 0
[[isosurface]]
function = "x"
max_gradient = -1
---
both.toml | not both
[[isosurface]]
function = "x"
contained_by = { min = [0, 0, 0], radius = 1 }
---
empty_blob.toml | [[blob]] #1; at least one [[blob.component]]
[[blob]]
threshold = 0.5
---
blob_radius.toml | component 1; radius > 0
[[blob]]
[[blob.component]]
radius = 0
---
negative_blob.toml | no component has a strength > 0
[[blob]]
[[blob.component]]
strength = -1
---
operand.toml | operand 2; unbalanced '('
[[csg]]
operation = "union"
[[csg.operand]]
sphere = {}
[[csg.operand]]
isosurface = { function = "sqrt(" }
"#;

#[test]
fn bad_isosurface_and_blob_tables_are_refused_naming_the_file_and_the_problem() {
    let cases: Vec<(&str, String, Vec<&str>)> = BAD
        .split("---\n")
        .map(|case| {
            let (head, body) = case.trim_start().split_once('\n').unwrap();
            let (name, words) = head.split_once(" | ").unwrap();
            (name, body.to_string(), words.split("; ").collect())
        })
        .collect();
    assert_eq!(cases.len(), 10);
    let dir = tempfile::tempdir().unwrap();
    for (name, body, words) in cases {
        common::write(dir.path(), name, body);
        let out = common::raio(&["render", name, "-o", "out.png", "--quiet"], dir.path());
        let said = common::assert_refused(&out, &words, name);
        assert_eq!(out.status.code(), Some(1), "{name}: {said}");
        assert!(said.contains(name), "{name}: the file is not named: {said}");
    }
}

#[test]
fn an_isosurface_and_a_blob_serve_as_csg_operands() {
    use raio::geometry::csg::Op;
    let ball = Solid::new(
        SolidKind::Sphere {
            center: DVec3::ZERO,
            radius: 1.0,
        },
        DAffine3::IDENTITY,
    );
    let container = Container::Box {
        lo: DVec3::splat(-1.0),
        hi: DVec3::splat(1.0),
    };
    let core = Isosurface::new("x^2 + y^2 + z^2 - 0.25", 0.0, container, None).unwrap();
    let blob = Blob::new(
        vec![Component {
            center: DVec3::new(1.0, 0.0, 0.0),
            radius: 0.6 * 2f64.sqrt(),
            strength: 1.0,
        }],
        0.25,
    );
    let implicit = |i: Implicit| Solid::new(SolidKind::Implicit(Arc::new(i)), DAffine3::IDENTITY);
    // (ball − core) ∪ blob: the blob is the ball of radius 0.6 around (1, 0, 0).
    let hollow = Node::Op(
        Op::Difference,
        Box::new(Node::Leaf(0)),
        Box::new(Node::Leaf(1)),
    );
    let root = Node::Op(Op::Union, Box::new(hollow), Box::new(Node::Leaf(2)));
    let csg = Csg::new(
        root,
        vec![
            ball,
            implicit(Implicit::Isosurface(core)),
            implicit(Implicit::Blob(blob)),
        ],
    );
    let o = DVec3::new(-5.0, 0.0, 0.0);
    let hits: Vec<(f64, u32)> = csg
        .events(o, DVec3::X)
        .iter()
        .map(|e| (e.t, e.leaf))
        .collect();
    println!("(ball − core) ∪ blob along x: {hits:?}");
    let expected: [(f64, u32); 6] = [(4.0, 0), (4.5, 1), (5.4, 2), (5.5, 1), (6.0, 0), (6.6, 2)];
    assert_eq!(hits.len(), expected.len(), "{hits:?}");
    for ((t, leaf), (te, le)) in hits.iter().zip(expected) {
        assert!((t - te).abs() < 1e-9 && *leaf == le, "{hits:?}");
    }
    assert!(!csg.contains(DVec3::ZERO) && csg.contains(DVec3::new(0.7, 0.0, 0.0)));
    let cut = csg.surface_at(1, DVec3::new(-0.5, 0.0, 0.0));
    assert!(cut.normal.abs_diff_eq(DVec3::X, 1e-9), "{cut:?}");
}

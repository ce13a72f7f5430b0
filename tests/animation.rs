//! glTF animations: nodes animated with each sampler type land where the specification's
//! interpolation puts them (values computed here, independently), including a rotation whose
//! keys lie on opposite hemispheres, where a naive blend takes the long way round; the shared
//! animated scenes render frames that differ where they should; `--frames` renders only what is
//! missing, and a skinned figure's frames (the file opened once, posed per frame) are the bytes
//! of single `--time` renders wherever the run starts.

mod common;

use std::path::Path;

use base64::Engine;
use glam::{Quat, Vec3};
use raio::scene::Scene;

use common::{assert_refused, assert_success, raio, rendered};

/// Little-endian bytes of floats.
fn bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_le_bytes()).collect()
}

/// One animation channel: node, path, interpolation, key times, flattened output values.
type ChannelSpec<'a> = (usize, &'a str, &'a str, Vec<f32>, Vec<f32>);

/// A glTF file with two nodes, each holding the same one-triangle mesh, animated by `channels`.
fn animated_gltf(channels: &[ChannelSpec]) -> String {
    let mut buffer = bytes(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]);
    let mut views = vec![serde_json::json!({"buffer": 0, "byteOffset": 0, "byteLength": 36})];
    let mut accessors = vec![serde_json::json!({
        "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
        "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]
    })];
    let mut samplers = Vec::new();
    let mut targets = Vec::new();
    for (k, (node, path, interpolation, times, values)) in channels.iter().enumerate() {
        let width = if *path == "rotation" { 4 } else { 3 };
        for (data, kind, count) in [
            (times.clone(), "SCALAR", times.len()),
            (
                values.clone(),
                if width == 4 { "VEC4" } else { "VEC3" },
                values.len() / width,
            ),
        ] {
            let offset = buffer.len();
            buffer.extend(bytes(&data));
            views.push(serde_json::json!({
                "buffer": 0, "byteOffset": offset, "byteLength": data.len() * 4
            }));
            let mut accessor = serde_json::json!({
                "bufferView": views.len() - 1, "componentType": 5126, "count": count, "type": kind
            });
            if kind == "SCALAR" {
                accessor["min"] = serde_json::json!([data[0]]);
                accessor["max"] = serde_json::json!([data[data.len() - 1]]);
            }
            accessors.push(accessor);
        }
        samplers.push(serde_json::json!({
            "input": accessors.len() - 2, "output": accessors.len() - 1,
            "interpolation": interpolation
        }));
        targets.push(serde_json::json!({"sampler": k, "target": {"node": node, "path": path}}));
    }
    let uri = format!(
        "data:application/octet-stream;base64,{}",
        base64::engine::general_purpose::STANDARD.encode(&buffer)
    );
    serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0, 1]}],
        "nodes": [{"mesh": 0}, {"mesh": 0, "translation": [0.0, 5.0, 0.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
        "buffers": [{"byteLength": buffer.len(), "uri": uri}],
        "bufferViews": views,
        "accessors": accessors,
        "animations": [{"samplers": samplers, "channels": targets}]
    })
    .to_string()
}

/// A node's pose read back from its triangle in world space: translation, the rotation about z
/// (radians) and the scale along x. Both nodes draw mesh 0, so it is instanced: its copies are
/// read from the flattened scene.
fn pose(scene: &Scene, mesh: usize) -> (Vec3, f32, f32) {
    let p = &scene.flattened().meshes[mesh].positions;
    let x_axis = p[1] - p[0];
    (p[0], x_axis.y.atan2(x_axis.x), x_axis.length())
}

#[test]
fn each_sampler_type_lands_where_the_specification_puts_it() {
    let dir = tempfile::tempdir().unwrap();
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let quarter_turn = [0.0, 0.0, half, half]; // 90° about z
    let file = dir.path().join("animated.gltf");
    let channels = [
        // Node 0: translation LINEAR, rotation LINEAR, scale STEP.
        (
            0,
            "translation",
            "LINEAR",
            vec![0.0, 2.0],
            vec![0.0, 0.0, 0.0, 4.0, 0.0, 0.0],
        ),
        (
            0,
            "rotation",
            "LINEAR",
            vec![0.0, 1.0],
            [[0.0, 0.0, 0.0, 1.0], quarter_turn].concat(),
        ),
        (
            0,
            "scale",
            "STEP",
            vec![0.0, 1.0, 2.0],
            vec![1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0, 3.0],
        ),
        // Node 1: translation CUBICSPLINE from 0 (out-tangent 1 along x) to 1 (in-tangent 0),
        // and a rotation to the negated quarter turn (the same rotation, opposite hemisphere).
        (
            1,
            "translation",
            "CUBICSPLINE",
            vec![0.0, 1.0],
            vec![
                0.0, 0.0, 0.0, 0.0, 5.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 5.0, 0.0, 0.0,
                0.0, 0.0,
            ],
        ),
        (
            1,
            "rotation",
            "LINEAR",
            vec![0.0, 1.0],
            [[0.0, 0.0, 0.0, 1.0], quarter_turn.map(|v: f32| -v)].concat(),
        ),
    ];
    std::fs::write(&file, animated_gltf(&channels)).unwrap();
    let close = |a: f32, b: f32| (a - b).abs() < 1e-5;
    for t in [-1.0f32, 0.0, 0.25, 0.5, 1.0, 1.5, 2.0, 3.0] {
        let scene = Scene::load_at(&file, Some(t)).unwrap();
        let (position, angle, scale) = pose(&scene, 0);
        // LINEAR translation over [0, 2], clamped outside.
        let x = 4.0 * (t.clamp(0.0, 2.0) / 2.0);
        assert!(
            position.abs_diff_eq(Vec3::new(x, 0.0, 0.0), 1e-5),
            "t = {t}: {position}"
        );
        // Slerp of a quarter turn: the angle grows linearly.
        let expected_angle = std::f32::consts::FRAC_PI_2 * t.clamp(0.0, 1.0);
        assert!(close(angle, expected_angle), "t = {t}: angle {angle}");
        // STEP: the previous key's value.
        let expected_scale = if t < 1.0 {
            1.0
        } else if t < 2.0 {
            2.0
        } else {
            3.0
        };
        assert!(close(scale, expected_scale), "t = {t}: scale {scale}");
        // The Hermite spline: (2u³−3u²+1)·v0 + Δ(u³−2u²+u)·b0 + (−2u³+3u²)·v1 + Δ(u³−u²)·a1.
        let u = t.clamp(0.0, 1.0);
        let hermite = (u.powi(3) - 2.0 * u * u + u) * 1.0 + (-2.0 * u.powi(3) + 3.0 * u * u) * 1.0;
        let (position, angle, _) = pose(&scene, 1);
        assert!(
            position.abs_diff_eq(Vec3::new(hermite, 5.0, 0.0), 1e-5),
            "t = {t}: cubic {position}, expected x = {hermite}"
        );
        // The shorter arc: a quarter turn, not three quarters the other way.
        assert!(
            close(angle, expected_angle),
            "t = {t}: opposite-hemisphere angle {angle}"
        );
    }
    // The naive blend of the opposite-hemisphere keys (normalized lerp without the sign flip)
    // turns 135° the other way at the half: the test above would catch it.
    let (a, b) = (Quat::IDENTITY, -Quat::from_array(quarter_turn));
    let naive = (a * 0.5 + b * 0.5).normalize();
    let naive_angle = (naive * Vec3::X).y.atan2((naive * Vec3::X).x);
    assert!(
        (naive_angle - std::f32::consts::FRAC_PI_4).abs() > 1.0,
        "{naive_angle}"
    );
    // Without a time, the rest pose.
    let rest = Scene::load(&file).unwrap();
    assert_eq!(pose(&rest, 0), (Vec3::ZERO, 0.0, 1.0));
}

fn shared(path: &str) -> Option<std::path::PathBuf> {
    common::shared_scenes().map(|root| root.join(path))
}

fn frame(dir: &Path, scene: &Path, time: &str, name: &str) -> Vec<u8> {
    let scene = scene.to_str().unwrap();
    let args = [
        "render", scene, "--time", time, "--width", "96", "--height", "72", "--quiet", "-o", name,
    ];
    rendered(&args, dir)
}

#[test]
fn animated_shared_scenes_change_where_they_should() {
    let (Some(triangle), Some(boxes), Some(still)) = (
        shared("khronos/AnimatedTriangle/glTF/AnimatedTriangle.gltf"),
        shared("khronos/BoxAnimated/glTF-Binary/BoxAnimated.glb"),
        shared("khronos/Box/glTF-Binary/Box.glb"),
    ) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // AnimatedTriangle turns once a second: a quarter second moves it, a whole second does not.
    let t0 = frame(d, &triangle, "0", "t0.png");
    assert!(frame(d, &triangle, "0.25", "t1.png") != t0);
    assert!(frame(d, &triangle, "1", "t4.png") == t0);
    // BoxAnimated moves; Box has no animation.
    assert!(frame(d, &boxes, "0", "b0.png") != frame(d, &boxes, "1.5", "b1.png"));
    assert!(frame(d, &still, "0", "s0.png") == frame(d, &still, "1.5", "s1.png"));
}

#[test]
fn frames_render_only_what_is_missing() {
    let Some(triangle) = shared("khronos/AnimatedTriangle/glTF/AnimatedTriangle.gltf") else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let scene = triangle.to_str().unwrap();
    let args = [
        "render",
        scene,
        "--frames",
        "0..3",
        "--fps",
        "8",
        "--width",
        "64",
        "--height",
        "48",
        "-o",
        "out/frame_####.png",
    ];
    let out = raio(&args, d);
    assert_success(&out, "frames");
    let names: Vec<String> = (0..4).map(|f| format!("out/frame_{f:04}.png")).collect();
    let first: Vec<Vec<u8>> = names
        .iter()
        .map(|n| std::fs::read(d.join(n)).unwrap())
        .collect();
    assert!(first[0] != first[1]);
    // Frame f is the image at time f / fps.
    let single = [
        "render", scene, "--time", "0.125", "--width", "64", "--height", "48", "--quiet", "-o",
        "t.png",
    ];
    assert_eq!(rendered(&single, d), first[1]);
    std::fs::remove_file(d.join(&names[2])).unwrap();
    let out = raio(&args, d);
    assert_success(&out, "rerun");
    let stderr = common::stderr(&out);
    assert!(
        stderr.contains("1 frames") && stderr.contains("3 already there"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(d.join(&names[2])).unwrap(), first[2]);
    let out = raio(&["render", scene, "--frames", "0..1", "-o", "plain.png"], d);
    assert_refused(&out, &["run of #"], "--frames without a run of #");
}

#[test]
fn frames_of_a_skinned_figure_match_single_renders_from_any_start() {
    let Some(corpus) = common::shared_folder("gltf-corpus/anim-materials") else {
        return;
    };
    let figure = corpus.join("CesiumMan/CesiumMan.gltf");
    let scene = figure.to_str().unwrap();
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let frames = |range: &str, out: &str| {
        let args = [
            "render", scene, "--frames", range, "--fps", "10", "--width", "64", "--height", "48",
            "--quiet", "-o", out,
        ];
        assert_success(&raio(&args, d), range);
    };
    // One run posing the file again per frame, and a run that starts where a farm task might.
    frames("0..3", "all/f_##.png");
    frames("2..3", "late/f_##.png");
    let read = |name: &str| std::fs::read(d.join(name)).unwrap();
    for f in 0..4 {
        let time = format!("{}", f as f32 / 10.0);
        let framed = read(&format!("all/f_{f:02}.png"));
        let args = [
            "render",
            scene,
            "--time",
            &time,
            "--width",
            "64",
            "--height",
            "48",
            "--quiet",
            "-o",
            "single.png",
        ];
        assert_eq!(
            rendered(&args, d),
            framed,
            "frame {f} against --time {time}"
        );
        if f >= 2 {
            assert_eq!(
                read(&format!("late/f_{f:02}.png")),
                framed,
                "frame {f}, late start"
            );
        }
    }
    // The figure walks: its frames differ.
    assert!(read("all/f_00.png") != read("all/f_03.png"));
}

/// The skinned vertices of the fox at `time` with `animation` playing, and the scene's warnings.
fn fox_at(fox: &Path, time: f32, animation: Option<&str>) -> (Vec<Vec3>, Vec<String>) {
    let scene = Scene::load_chosen(fox, Some(time), animation, None).unwrap();
    let positions = scene
        .meshes
        .iter()
        .flat_map(|m| m.positions.clone())
        .collect();
    (positions, scene.warnings)
}

fn farthest(a: &[Vec3], b: &[Vec3]) -> f32 {
    a.iter()
        .zip(b)
        .map(|(p, q)| p.distance(*q))
        .fold(0.0, f32::max)
}

#[test]
fn one_animation_of_several_plays_alone_when_chosen() {
    let Some(corpus) = common::shared_folder("gltf-corpus") else {
        return;
    };
    // Fox's three animations (Survey, Walk, Run) move the same 21 nodes: played together, as
    // they are stored, the last one written wins and the other two never show.
    let fox = corpus.join("anim-materials/Fox/Fox.glb");
    let (together, warnings) = fox_at(&fox, 0.5, None);
    assert!(
        warnings
            .iter()
            .any(|w| w.contains("3 animations (Survey, Walk, Run) play together")),
        "{warnings:?}"
    );
    let (walk, chosen_warnings) = fox_at(&fox, 0.5, Some("Walk"));
    assert!(!chosen_warnings.iter().any(|w| w.contains("play together")));
    let (run, _) = fox_at(&fox, 0.5, Some("Run"));
    let (survey, _) = fox_at(&fox, 0.5, Some("0"));
    assert_eq!(together, run, "all together is the last animation's pose");
    for (name, pose) in [("Walk", &walk), ("Survey", &survey)] {
        let apart = farthest(pose, &run);
        assert!(apart > 1.0, "{name} against Run: {apart}");
    }
    assert_eq!(
        fox_at(&fox, 0.5, Some("1")).0,
        walk,
        "an index names the same animation"
    );
    let error = Scene::load_chosen(&fox, Some(0.5), Some("Trot"), None)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("Fox.glb")
            && error.contains("no animation 'Trot'")
            && error.contains("0 'Survey', 1 'Walk', 2 'Run'"),
        "{error}"
    );
    let dir = tempfile::tempdir().unwrap();
    let fox_arg = fox.to_str().unwrap();
    let out = raio(
        &[
            "render",
            fox_arg,
            "--time",
            "0.5",
            "--animation",
            "Trot",
            "-o",
            "x.png",
        ],
        dir.path(),
    );
    assert_refused(&out, &["no animation 'Trot'"], "an unknown animation");
    let small = |extra: &[&str], out: &str| {
        let mut args = vec![
            "render", fox_arg, "--time", "0.5", "--width", "64", "--height",
        ];
        args.extend(["48", "--quiet", "-o", out]);
        args.extend(extra);
        rendered(&args, dir.path())
    };
    let walk_cli = small(&["--animation", "Walk"], "walk.png");
    let run_cli = small(&[], "all.png");
    assert_ne!(walk_cli, run_cli);
}

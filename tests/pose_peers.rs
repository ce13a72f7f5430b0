//! Posed vertices against Blender's glTF importer: `benches/pose_peers.py` imported skinned and
//! morphing files of `../shared/gltf-corpus/anim-materials` into Blender 5.0.1, set each time,
//! and kept a deterministic subset of the evaluated vertices (glTF axes) in
//! `tests/data/pose_peers.json` with the whole clouds' symmetric Hausdorff distance. Here raio
//! poses the same files at the same times and every kept Blender vertex must lie within 1e-4 of
//! the bounding-box diagonal of a raio vertex. The check is shown able to fail: raio's rest pose
//! misses the animated files' kept vertices by far more, and the sparse cube unmorphed misses
//! the morphed one.

mod common;

use std::path::{Path, PathBuf};

use glam::Vec3;
use raio::scene::Scene;
use serde_json::Value;

/// Largest distance allowed, as a fraction of the bounding box's diagonal.
const TOLERANCE: f32 = 1e-4;

/// A copy of `path`'s folder in `work` with the entry file's JSON edited as the script did:
/// "first" keeps the first animation only, "weights" drops the animations and sets the first
/// mesh's morph weights to 0.75.
fn edited(path: &Path, edit: &str, work: &Path) -> PathBuf {
    for entry in std::fs::read_dir(path.parent().unwrap()).unwrap() {
        let from = entry.unwrap().path();
        std::fs::copy(&from, work.join(from.file_name().unwrap())).unwrap();
    }
    let change = |document: &mut Value| match edit {
        "first" => document["animations"].as_array_mut().unwrap().truncate(1),
        "weights" => {
            document.as_object_mut().unwrap().remove("animations");
            document["meshes"][0]["weights"] = serde_json::json!([0.75]);
        }
        other => panic!("unknown edit {other}"),
    };
    let data = std::fs::read(path).unwrap();
    let out = work.join(path.file_name().unwrap());
    if !data.starts_with(b"glTF") {
        let mut document: Value = serde_json::from_slice(&data).unwrap();
        change(&mut document);
        std::fs::write(&out, document.to_string()).unwrap();
        return out;
    }
    let length = u32::from_le_bytes(data[12..16].try_into().unwrap()) as usize;
    let mut document: Value = serde_json::from_slice(&data[20..20 + length]).unwrap();
    change(&mut document);
    let mut text = document.to_string().into_bytes();
    text.resize(text.len().next_multiple_of(4), b' ');
    let mut body = (text.len() as u32).to_le_bytes().to_vec();
    body.extend(b"JSON");
    body.extend(&text);
    body.extend(&data[20 + length..]);
    let mut glb = data[..8].to_vec();
    glb.extend(((12 + body.len()) as u32).to_le_bytes());
    glb.extend(body);
    std::fs::write(&out, glb).unwrap();
    out
}

/// Every vertex of the scene in world space, instances drawn out.
fn vertices(scene: &Scene) -> Vec<Vec3> {
    scene
        .flattened()
        .meshes
        .iter()
        .flat_map(|m| m.positions.clone())
        .collect()
}

/// The largest distance from a point of `points` to its nearest vertex of `cloud`.
fn farthest_miss(points: &[Vec3], cloud: &[Vec3]) -> f32 {
    points
        .iter()
        .map(|p| {
            cloud
                .iter()
                .map(|q| p.distance(*q))
                .fold(f32::INFINITY, f32::min)
        })
        .fold(0.0, f32::max)
}

#[test]
fn posed_vertices_match_blenders_importer() {
    let Some(corpus) = common::shared_folder("gltf-corpus/anim-materials") else {
        return;
    };
    let data: Value =
        serde_json::from_str(include_str!("data/pose_peers.json")).expect("pose_peers.json");
    let cases = data["cases"].as_array().unwrap();
    assert!(cases.len() >= 24, "8 files at 3 times each");
    let mut rest_misses = Vec::new();
    for case in cases {
        let file = case["file"].as_str().unwrap();
        let time = case["time"].as_f64().unwrap() as f32;
        let work = tempfile::tempdir().unwrap();
        let path = match case["edit"].as_str() {
            Some(edit) => edited(&corpus.join(file), edit, work.path()),
            None => corpus.join(file),
        };
        let blender: Vec<Vec3> = case["blender_points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| Vec3::from_array(std::array::from_fn(|i| p[i].as_f64().unwrap() as f32)))
            .collect();
        let ours = vertices(&Scene::load_at(&path, Some(time)).unwrap());
        let (lo, hi) = ours.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
        let diagonal = (hi - lo).length();
        let recorded = case["diagonal"].as_f64().unwrap() as f32;
        assert!(
            (diagonal - recorded).abs() <= 1e-4 * recorded,
            "{file}: diagonal {diagonal}"
        );
        let whole = case["hausdorff_over_diagonal"].as_f64().unwrap() as f32;
        assert!(
            whole <= TOLERANCE,
            "{file} at {time} s: Blender's run found {whole:e}"
        );
        let miss = farthest_miss(&blender, &ours) / diagonal;
        println!(
            "{file} at {time} s: {} Blender vertices, farthest {miss:.1e} of the diagonal",
            blender.len()
        );
        assert!(
            miss <= TOLERANCE,
            "{file} at {time} s: a Blender vertex {miss:e} away"
        );
        let rest = vertices(&Scene::load_at(&path, None).unwrap());
        rest_misses.push((file, time, farthest_miss(&blender, &rest) / diagonal));
        if case["edit"] == "weights" {
            // The file as it is, its morph weight 0, misses the morphed cube.
            let unmorphed = vertices(&Scene::load_at(&corpus.join(file), Some(time)).unwrap());
            let miss = farthest_miss(&blender, &unmorphed) / diagonal;
            assert!(
                miss > 100.0 * TOLERANCE,
                "{file}: unmorphed only {miss:e} off"
            );
        }
    }
    // The animated files' rest pose misses Blender's posed vertices: the check can fail.
    for (file, time, miss) in rest_misses {
        let animated = ["SimpleSkin", "CesiumMan", "BrainStem", "AnimatedMorphCube"];
        if animated.iter().any(|a| file.contains(a)) && time > 0.0 {
            assert!(
                miss > 100.0 * TOLERANCE,
                "{file} at {time} s: rest pose only {miss:e} off"
            );
        }
    }
}

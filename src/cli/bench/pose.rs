//! `raio bench pose`: a scene's vertices as loaded at a time — a glTF file's animations, morph
//! targets and skins applied — in world space, one `x y z` line a vertex, mesh after mesh
//! (instances drawn out), for comparing poses with another program's (`benches/pose_peers.py`).

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use raio::film::atomic_write::write_atomically;
use raio::scene::Scene;

/// The arguments of `raio bench pose`.
#[derive(Args)]
pub struct PoseArgs {
    /// The scene file (.gltf or .glb).
    file: PathBuf,
    /// Pose the animations at this time, seconds (default: the rest pose).
    #[arg(long, value_name = "SECONDS")]
    time: Option<f32>,
    /// Write the vertices here (text); default: standard output.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

/// The world-space vertices of `scene`: its meshes', then each instance's.
fn world_vertices(scene: &Scene) -> impl Iterator<Item = glam::Vec3> + '_ {
    let meshes = scene
        .meshes
        .iter()
        .flat_map(|m| m.positions.iter().copied());
    let instanced = scene.instances.iter().flat_map(move |instance| {
        scene.prototypes[instance.prototype]
            .meshes
            .iter()
            .flat_map(move |m| m.positions.iter().map(move |&p| instance.point(p)))
    });
    meshes.chain(instanced)
}

/// Runs `raio bench pose`.
pub fn run(args: &PoseArgs) -> Result<()> {
    let scene = Scene::load_at(&args.file, args.time)?;
    let mut text = String::new();
    for p in world_vertices(&scene) {
        // f32's shortest round-trip form: the numbers read back exactly.
        let _ = writeln!(text, "{} {} {}", p.x, p.y, p.z);
    }
    match &args.output {
        Some(path) => write_atomically(path, |temp| {
            std::fs::write(temp, &text).map_err(|e| e.to_string())
        })?,
        None => print!("{text}"),
    }
    Ok(())
}

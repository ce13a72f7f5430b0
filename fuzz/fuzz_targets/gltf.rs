//! Fuzzes the glTF loader: the input, as a .gltf (first byte even) or a .glb (odd), in its rest
//! pose or (first byte's bit 1 set) posed at t = 0.4 s — animations, morph weights and skins
//! sampled — must load or be refused with an error, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, bytes)) = data.split_first() else {
        return;
    };
    let dir = tempfile::tempdir().expect("a temporary folder");
    let name = if kind % 2 == 0 { "in.gltf" } else { "in.glb" };
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).expect("write the input");
    let time = (kind & 2 != 0).then_some(0.4);
    let _ = raio::scene::Scene::load_at(&path, time);
});

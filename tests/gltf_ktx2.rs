//! KHR_texture_basisu: KTX2 textures (ETC1S and UASTC, made from `tests/data/ktx2/pattern.png`
//! by Basis Universal's own encoder, `tests/data/ktx2/make.sh`) read back their PNG original
//! within the issue's bounds, keep the file's mip levels, fall back to the texture's PNG
//! `source` where the KTX2 cannot be decoded (or are refused naming the image where there is
//! none), and refuse headers whose lengths would make the transcoder allocate absurd sizes.
//! The real JetFighterKTX2 file (three 4096² ETC1S textures) loads with its textures.

mod common;

use std::path::{Path, PathBuf};

use raio::scene::Scene;
use raio::texture::texels::Texels;

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/ktx2")
        .join(name)
}

/// A glTF quad whose base colour texture is `ktx2` through KHR_texture_basisu, with `fallback`
/// as the texture's own `source` when given; written into `dir` with the images beside it.
fn textured_quad(dir: &Path, ktx2: &[u8], fallback: Option<&str>) -> PathBuf {
    std::fs::write(dir.join("texture.ktx2"), ktx2).unwrap();
    std::fs::copy(data("pattern.png"), dir.join("pattern.png")).unwrap();
    let positions: [[f32; 3]; 4] = [[0., 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]];
    let uvs: [[f32; 2]; 4] = [[0., 1.], [1., 1.], [1., 0.], [0., 0.]];
    let indices: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bin: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bin.extend(uvs.iter().flatten().flat_map(|v| v.to_le_bytes()));
    bin.extend(indices.iter().flat_map(|v| v.to_le_bytes()));
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    let mut texture = serde_json::json!({"extensions": {"KHR_texture_basisu": {"source": 0}}});
    let mut images = vec![serde_json::json!({"uri": "texture.ktx2", "mimeType": "image/ktx2"})];
    if let Some(uri) = fallback {
        texture["source"] = 1.into();
        images.push(serde_json::json!({"uri": uri}));
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "extensionsUsed": ["KHR_texture_basisu"],
        "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [texture], "images": images,
        "buffers": [{"uri": "quad.bin", "byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48},
            {"buffer": 0, "byteOffset": 48, "byteLength": 32},
            {"buffer": 0, "byteOffset": 80, "byteLength": 12}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ]
    });
    let path = dir.join("quad.gltf");
    std::fs::write(&path, json.to_string()).unwrap();
    path
}

/// The 8-bit RGBA bytes of a texture's top level.
fn bytes_of(texels: &Texels) -> &[u8] {
    match texels {
        Texels::Bytes { rgba, .. } => rgba,
        Texels::Float(_) => panic!("an 8-bit texture is kept as bytes"),
    }
}

/// The PNG original's RGBA bytes.
fn original() -> Vec<u8> {
    image::open(data("pattern.png"))
        .unwrap()
        .to_rgba8()
        .into_raw()
}

fn mean_abs_difference(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| f64::from(x.abs_diff(*y)))
        .sum::<f64>()
        / a.len() as f64
}

fn loaded(ktx2: &str, fallback: Option<&str>) -> (tempfile::TempDir, raio::Result<Scene>) {
    let dir = tempfile::tempdir().unwrap();
    let bytes = std::fs::read(data(ktx2)).unwrap();
    let path = textured_quad(dir.path(), &bytes, fallback);
    let scene = Scene::load(&path);
    (dir, scene)
}

#[test]
fn ktx2_textures_read_back_their_png_originals_within_the_issues_bounds() {
    let png = original();
    let mut errors = Vec::new();
    for (file, bound) in [("pattern_uastc.ktx2", 3.0), ("pattern_etc1s.ktx2", 12.0)] {
        let (_dir, scene) = loaded(file, None);
        let scene = scene.unwrap();
        assert_eq!(scene.textures.len(), 1, "{file}: its texture is applied");
        let texture = &scene.textures[0];
        assert_eq!((texture.width, texture.height), (64, 64));
        let error = mean_abs_difference(bytes_of(&texture.texels), &png);
        println!("{file}: mean |Δ| {error:.3}/255 against the PNG (bound {bound}/255)");
        assert!(error <= bound, "{file}: mean |Δ| {error}/255");
        // The same bytes read in the wrong order (mirrored rows) are far off: the bound tells.
        let mirrored: Vec<u8> = bytes_of(&texture.texels)
            .chunks(64 * 4)
            .rev()
            .flatten()
            .copied()
            .collect();
        assert!(mean_abs_difference(&mirrored, &png) > 4.0 * bound);
        errors.push(error);
    }
    assert!(
        errors[0] < errors[1],
        "UASTC keeps more than ETC1S: {errors:?}"
    );
}

#[test]
fn a_ktx2_files_own_mip_levels_are_the_textures_pyramid() {
    let (_dir, scene) = loaded("pattern_uastc.ktx2", None);
    let texture = &scene.unwrap().textures[0];
    let file = std::fs::read(data("pattern_uastc.ktx2")).unwrap();
    let transcoder = basisu::Transcoder::new(&file).unwrap();
    assert_eq!(transcoder.level_count(), 7);
    let sizes: Vec<(u32, u32)> = texture.mips.iter().map(|l| (l.width, l.height)).collect();
    assert_eq!(sizes, [(32, 32), (16, 16), (8, 8), (4, 4), (2, 2), (1, 1)]);
    for (k, level) in texture.mips.iter().enumerate() {
        let rgba = transcoder
            .transcode(
                k as u32 + 1,
                basisu::TargetFormat::Rgba32,
                basisu::DecodeFlags::NONE,
            )
            .unwrap();
        let from_file = Texels::Bytes {
            rgba: std::sync::Arc::new(rgba),
            encoding: raio::texture::texels::Encoding::Srgb,
        };
        for (i, texel) in level.texels.iter().enumerate() {
            assert_eq!(*texel, from_file.get(i), "level {} texel {i}", k + 1);
        }
    }
    // raio's own pyramid of the same top level is another picture: the levels are the file's.
    let own = raio::texture::Texture::of_texels("own".into(), 64, 64, texture.texels.clone());
    let differs = own.mips[0]
        .texels
        .iter()
        .zip(&texture.mips[0].texels)
        .any(|(a, b)| (*a - *b).abs().max_element() > 1e-3);
    assert!(
        differs,
        "the file's level 1 is not raio's box filter of level 0"
    );
}

#[test]
fn a_ktx2_image_that_cannot_be_decoded_falls_back_to_the_png_source_or_is_refused_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let mut broken = std::fs::read(data("pattern_etc1s.ktx2")).unwrap();
    broken.truncate(broken.len() / 2);
    let path = textured_quad(dir.path(), &broken, Some("pattern.png"));
    let scene = Scene::load(&path).unwrap();
    let warned = scene.warnings.iter().any(|w| {
        w.contains("texture 0") && w.contains("texture.ktx2") && w.contains("fallback image 1")
    });
    assert!(warned, "warnings: {:?}", scene.warnings);
    assert_eq!(bytes_of(&scene.textures[0].texels), original().as_slice());

    let path = textured_quad(dir.path(), &broken, None);
    let error = Scene::load(&path).unwrap_err().to_string();
    assert!(
        error.contains("quad.gltf") && error.contains("texture.ktx2"),
        "{error}"
    );
}

/// The KTX2 level index entry `field` (0 offset, 1 length, 2 inflated length) of level 0.
fn set_level_field(bytes: &mut [u8], field: usize, value: u64) {
    let at = 80 + 8 * field;
    bytes[at..at + 8].copy_from_slice(&value.to_le_bytes());
}

/// A way to damage a KTX2 file.
type Corruption = Box<dyn Fn(&mut Vec<u8>)>;

#[test]
fn absurd_ktx2_headers_are_refused_before_the_transcoder_sees_them() {
    let good = std::fs::read(data("pattern_uastc.ktx2")).unwrap();
    let cases: [(&str, Corruption, &str); 4] = [
        (
            "inflated length 2⁴⁰",
            Box::new(|b| set_level_field(b, 2, 1 << 40)),
            "inflating to",
        ),
        (
            "level past the end",
            Box::new(|b| set_level_field(b, 0, u64::MAX - 4)),
            "KTX2 level 0",
        ),
        (
            "width 10⁶",
            Box::new(|b| b[20..24].copy_from_slice(&1_000_000u32.to_le_bytes())),
            "larger than raio accepts",
        ),
        ("a cut header", Box::new(|b| b.truncate(60)), "cut short"),
    ];
    for (what, corrupt, expected) in cases {
        let mut bytes = good.clone();
        corrupt(&mut bytes);
        let dir = tempfile::tempdir().unwrap();
        let path = textured_quad(dir.path(), &bytes, None);
        let error = Scene::load(&path).unwrap_err().to_string();
        assert!(
            error.contains(expected) && error.contains("texture.ktx2"),
            "{what}: {error}"
        );
    }
    // The transcoder itself takes the first header as it is (and would try to allocate a
    // terabyte for it, aborting the process): the check is what refuses it.
    let mut huge = good.clone();
    set_level_field(&mut huge, 2, 1 << 40);
    assert!(basisu::Transcoder::new(&huge).is_ok());
}

#[test]
fn the_jet_fighter_loads_with_its_three_ktx2_textures() {
    let Some(corpus) = common::shared_folder("gltf-corpus") else {
        return;
    };
    let path = corpus.join("anim-materials/JetFighterKTX2/jet-fighter.glb");
    let scene = Scene::load(&path).unwrap();
    assert!(
        !scene.warnings.iter().any(|w| w.contains("not applied")),
        "{:?}",
        scene.warnings
    );
    let sizes: Vec<(u32, u32, usize)> = scene
        .textures
        .iter()
        .map(|t| (t.width, t.height, t.mips.len()))
        .collect();
    println!("JetFighterKTX2 textures (width, height, levels below): {sizes:?}");
    assert_eq!(scene.textures.len(), 3);
    assert!(sizes.iter().all(|&s| s == (4096, 4096, 12)), "{sizes:?}");
}

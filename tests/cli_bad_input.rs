//! Bad input through the command line: every kind of malformed scene, missing file and absurd
//! request exits non-zero with a message that names the file and the problem, and leaves no
//! output image (not even a partial one) behind.

mod common;

use std::path::Path;

use common::gltf_files::{TRIANGLE, embedded, glb, triangle_bin, triangle_glb, triangle_json};
use common::{file_names, raio, write};

/// Writes `files` into a fresh folder, runs `raio render <first file> -o out.png <extra>` there
/// and checks the failure: exit code 1, the file named, every word of `words` in the message,
/// and nothing written.
#[track_caller]
fn refused(files: &[(&str, Vec<u8>)], extra: &[&str], words: &[&str]) {
    refused_naming(files, extra, words, true);
}

/// As [`refused`], for a bad command-line value: the message names the value, not the file.
#[track_caller]
fn refused_option(files: &[(&str, Vec<u8>)], extra: &[&str], words: &[&str]) {
    refused_naming(files, extra, words, false);
}

#[track_caller]
fn refused_naming(files: &[(&str, Vec<u8>)], extra: &[&str], words: &[&str], names_file: bool) {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        write(dir.path(), name, bytes);
    }
    let scene = files[0].0;
    let mut args = vec!["render", scene, "-o", "out.png", "--quiet"];
    args.extend_from_slice(extra);
    let out = raio(&args, dir.path());
    let stderr = common::stderr(&out);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{scene}: exit status; stderr: {stderr}"
    );
    assert!(
        !stderr.contains("panicked"),
        "{scene}: raio panicked: {stderr}"
    );
    let named = Path::new(scene).file_name().unwrap().to_str().unwrap();
    let named = if names_file { Some(named) } else { None };
    for word in named.iter().chain(words) {
        assert!(
            stderr.to_lowercase().contains(&word.to_lowercase()),
            "{scene}: the message does not mention '{word}': {stderr}"
        );
    }
    let left: Vec<_> = file_names(dir.path())
        .into_iter()
        .filter(|n| !files.iter().any(|(f, _)| f == n))
        .collect();
    assert!(left.is_empty(), "{scene}: files left behind: {left:?}");
}

fn text(name: &'static str, body: &str) -> (&'static str, Vec<u8>) {
    (name, body.as_bytes().to_vec())
}

#[test]
fn malformed_toml() {
    refused(&[text("bad.toml", "[render\nwidth = 3")], &[], &["line"]);
}

#[test]
fn toml_typo_and_nan() {
    refused(
        &[text("typo.toml", "[render]\nwidht = 30\n")],
        &[],
        &["widht"],
    );
    refused(
        &[text("nan.toml", "[[sphere]]\ncenter = [0, nan, 0]\n")],
        &[],
        &["center"],
    );
}

#[test]
fn malformed_gltf_json() {
    refused(&[text("bad.gltf", "{ \"asset\": ")], &[], &["json"]);
}

#[test]
fn empty_and_truncated_glb() {
    refused(&[("empty.glb", Vec::new())], &[], &["empty"]);
    let data = triangle_glb();
    refused(
        &[("cut.glb", data[..data.len() - 10].to_vec())],
        &[],
        &["truncated"],
    );
}

#[test]
fn glb_header_length_below_12() {
    let mut data = triangle_glb();
    data[8..12].copy_from_slice(&8u32.to_le_bytes());
    refused(&[("short.glb", data)], &[], &["length"]);
}

#[test]
fn missing_scene_and_buffer_files() {
    refused(
        &[text("scene.gltf", &triangle_json(Some("gone.bin"), 44))],
        &[],
        &["gone.bin"],
    );
    // The scene file itself missing: the only file "written" is an unrelated one.
    let dir = tempfile::tempdir().unwrap();
    let out = raio(&["render", "nowhere.glb", "-o", "out.png"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    common::assert_refused(&out, &["nowhere.glb"], "a missing scene");
    assert!(!dir.path().join("out.png").exists());
}

#[test]
fn nan_and_infinite_vertex_data() {
    let nan = [[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]];
    refused(
        &[text("nan.gltf", &embedded(nan, [0, 1, 2]))],
        &[],
        &["not finite"],
    );
    let inf = [[0.0, 0.0, 0.0], [1.0, f32::INFINITY, 0.0], [0.0, 1.0, 0.0]];
    refused(
        &[text("inf.gltf", &embedded(inf, [0, 1, 2]))],
        &[],
        &["not finite"],
    );
}

#[test]
fn indices_out_of_range() {
    refused(
        &[text("index.gltf", &embedded(TRIANGLE, [0, 1, 9]))],
        &[],
        &["vertex 9"],
    );
}

#[test]
fn accessor_count_beyond_its_buffer() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""count": 3, "type": "VEC3""#,
        r#""count": 3000, "type": "VEC3""#,
    );
    refused(&[text("count.gltf", &json)], &[], &["accessor 0"]);
}

#[test]
fn node_cycle() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""nodes": [{"mesh": 0, "name": "tri"}]"#,
        r#""nodes": [{"mesh": 0, "children": [1]}, {"children": [0]}]"#,
    );
    refused(&[text("cycle.gltf", &json)], &[], &["cycle"]);
}

#[test]
fn required_extension_raio_lacks() {
    let json = embedded(TRIANGLE, [0, 1, 2]).replace(
        r#""asset": {"version": "2.0"},"#,
        r#""asset": {"version": "2.0"}, "extensionsUsed": ["EXT_texture_avif"], "extensionsRequired": ["EXT_texture_avif"],"#,
    );
    refused(&[text("avif.gltf", &json)], &[], &["EXT_texture_avif"]);
}

#[test]
fn uris_that_leave_the_scene_folder() {
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    let up = triangle_json(Some("../outside.bin"), bin.len());
    refused(&[text("up.gltf", &up)], &[], &["../outside.bin"]);
    let absolute = triangle_json(Some("/etc/hostname"), bin.len());
    refused(&[text("abs.gltf", &absolute)], &[], &["/etc/hostname"]);
    let toml = "[[gltf]]\nfile = \"../elsewhere/model.glb\"\n";
    refused(
        &[text("place.toml", toml)],
        &[],
        &["../elsewhere/model.glb"],
    );
}

#[test]
fn absurd_resolutions_and_sample_counts() {
    let glb_file = || {
        (
            "tri.glb",
            glb(&triangle_json(None, 44), &triangle_bin(TRIANGLE, [0, 1, 2])),
        )
    };
    refused_option(&[glb_file()], &["--width", "100000"], &["100000"]);
    refused_option(&[glb_file()], &["--width", "0"], &["0x"]);
    refused_option(
        &[glb_file()],
        &["--width", "30000", "--height", "30000"],
        &["pixels"],
    );
    refused_option(&[glb_file()], &["--spp", "0"], &["samples"]);
    refused(
        &[text("huge.toml", "[render]\nwidth = 1000000\n")],
        &[],
        &["width"],
    );
}

#[test]
fn unknown_formats() {
    refused(
        &[text("scene.obj", "v 0 0 0\n")],
        &[],
        &["unknown scene format"],
    );
    let dir = tempfile::tempdir().unwrap();
    let out = raio(&["render", "-o", "image.jpg"], dir.path());
    assert_eq!(out.status.code(), Some(1));
    common::assert_refused(&out, &["image.jpg"], "a .jpg output");
    assert!(file_names(dir.path()).is_empty(), "nothing written");
}

#[test]
fn bad_csg_tables() {
    let open_mesh = "[[csg]]\noperation = \"union\"\n[[csg.operand]]\nsphere = {}\n\
        [[csg.operand]]\nmesh = { name = \"lid\", positions = [[0, 0, 0], [1, 0, 0], [0, 1, 0]], \
        triangles = [[0, 1, 2]] }\n";
    refused(&[text("open.toml", open_mesh)], &[], &["lid", "not closed"]);
    let unknown = "[[csg]]\noperation = \"xor\"\n[[csg.operand]]\nsphere = {}\n\
        [[csg.operand]]\nbox = {}\n";
    refused(&[text("xor.toml", unknown)], &[], &["xor", "difference"]);
    let nan = "[[csg]]\noperation = \"difference\"\n[[csg.operand]]\n\
        box = { min = [0, nan, 0] }\n[[csg.operand]]\nsphere = {}\n";
    refused(&[text("nan_box.toml", nan)], &[], &["finite"]);
    let empty = "[[csg]]\noperation = \"intersection\"\n";
    refused(
        &[text("empty_csg.toml", empty)],
        &[],
        &["at least two operands"],
    );
    let flat = "[[box]]\nmin = [0, 0, 0]\nmax = [1, 0, 1]\n";
    refused(&[text("flat_box.toml", flat)], &[], &["min", "max"]);
    let disk = "[[csg]]\noperation = \"merge\"\n[[csg.operand]]\ndisk = {}\n\
        [[csg.operand]]\nsphere = {}\n";
    refused(&[text("disk.toml", disk)], &[], &["disk", "closed solid"]);
}

#[test]
fn bad_bezier_patches() {
    let points = |n: usize| {
        let p: Vec<String> = (0..n)
            .map(|i| format!("[{}, 0, {}]", i % 4, i / 4))
            .collect();
        format!("[[bezier_patch]]\npoints = [{}]\n", p.join(", "))
    };
    refused(
        &[text("fifteen.toml", &points(15))],
        &[],
        &["bezier_patch", "16 control points", "found 15"],
    );
    let nan = points(16).replacen("[0, 0, 0]", "[0, nan, 0]", 1);
    refused(&[text("nan_patch.toml", &nan)], &[], &["finite"]);
    let both = format!("{}shape = \"teapot\"\n", points(16));
    refused(&[text("both.toml", &both)], &[], &["either", "not both"]);
    let neither = "[[bezier_patch]]\nmaterial = \"x\"\n";
    refused(
        &[text("neither.toml", neither)],
        &[],
        &["16 control points"],
    );
    let unknown = "[[bezier_patch]]\nshape = \"kettle\"\n";
    refused(&[text("kettle.toml", unknown)], &[], &["kettle", "teapot"]);
}

#[test]
fn bad_curves() {
    let curve = |points: usize, extra: &str| {
        let p: Vec<String> = (0..points).map(|i| format!("[{i}, 0, 0]")).collect();
        format!(
            "[[curve]]\npoints = [{}]\nradius = 0.1\n{extra}",
            p.join(", ")
        )
    };
    refused(
        &[text("three.toml", &curve(3, "basis = \"bspline\"\n"))],
        &[],
        &["[[curve]] #1", "at least 4 control points", "found 3"],
    );
    refused(
        &[text("five.toml", &curve(5, ""))],
        &[],
        &["3k + 1", "found 5"],
    );
    let nan = curve(4, "").replacen("[1, 0, 0]", "[1, nan, 0]", 1);
    refused(&[text("nan_curve.toml", &nan)], &[], &["finite"]);
    let negative = curve(4, "").replace("radius = 0.1", "radii = [0.1, -0.2, 0.1, 0.1]");
    refused(
        &[text("negative.toml", &negative)],
        &[],
        &["[[curve]] #1", "must not be negative", "-0.2"],
    );
    let count = curve(4, "").replace("radius = 0.1", "radii = [0.1, 0.1]");
    refused(
        &[text("radii.toml", &count)],
        &[],
        &["one radius per point", "found 2"],
    );
    refused(
        &[text("basis.toml", &curve(4, "basis = \"nurbs\"\n"))],
        &[],
        &["nurbs", "bspline"],
    );
    refused(
        &[text("kind.toml", &curve(4, "kind = \"square\"\n"))],
        &[],
        &["square", "round"],
    );
    refused(
        &[text("neither_curve.toml", "[[curve]]\nradius = 1\n")],
        &[],
        &["`points`", "`file`"],
    );
    let file = "[[curve]]\nfile = \"hair.txt\"\n";
    refused(
        &[
            text("file.toml", file),
            text("hair.txt", "0 0 0 0.1 1 0 0 0.1 2 0 0\n"),
        ],
        &[],
        &["hair.txt line 1", "x y z r", "found 11"],
    );
    refused(
        &[
            text("file_nan.toml", file),
            text(
                "hair.txt",
                "# hair\n0 0 0 0.1 1 0 0 nan 2 0 0 0.1 3 0 0 0.1\n",
            ),
        ],
        &[],
        &["hair.txt line 2", "finite"],
    );
}

#[test]
fn bad_arrays_of_surfaces() {
    let teapots = |count: &str| {
        format!("[[bezier_patch]]\nshape = \"teapot\"\narray = {{ count = {count} }}\n")
    };
    refused(
        &[text("no_copies.toml", &teapots("[0, 1, 1]"))],
        &[],
        &["[[bezier_patch]] #1", "array.count", "1 to 1000000 copies"],
    );
    refused(
        &[text("too_many.toml", &teapots("[1000, 1000, 2]"))],
        &[],
        &["array.count", "1000 × 1000 × 2"],
    );
    let flat = "[[isosurface]]\nfunction = \"x*x + y*y + z*z - 1\"\nscale = [1, 0, 1]\n\
        array = { count = [2, 1, 1] }\n";
    refused(
        &[text("flat_copies.toml", flat)],
        &[],
        &["[[isosurface]] #1", "scale", "zero"],
    );
    let inside = "[[csg]]\noperation = \"union\"\n[[csg.operand]]\nsphere = {}\n\
        [[csg.operand]]\nblob = { component = [{}], array = { count = [2, 1, 1] } }\n";
    refused(
        &[text("operand_array.toml", inside)],
        &[],
        &["operand 2", "`array`", "top-level table"],
    );
}

//! glTF skins and morph targets against answers worked out by hand: a two-bone skin (weights
//! in two JOINTS/WEIGHTS sets, float and normalized-byte, one vertex's weights summing to 0.5),
//! morph targets at the mesh's, the node's and an animation's weights, sparse deltas, and a
//! CUBICSPLINE weights channel. Each test also works out what a naive loader would give — the
//! skinned node's own transform applied, weights left unnormalised, the mesh's weights where
//! the node overrides them, a linear blend where the spline bends — and checks that it differs
//! from the answer by far more than the tolerance, so the test would catch it. Bad skins and
//! morphs are errors that name the file and the problem; a vertex whose weights are all zero
//! (the validator allows it) stays where its node puts it.

use base64::Engine;
use glam::Vec3;
use raio::scene::Scene;
use serde_json::{Value, json};

/// A glTF file being written: one embedded buffer, its views and accessors.
#[derive(Default)]
struct Builder {
    buffer: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    /// Adds `data` as an accessor of `count` elements of `kind` with component type
    /// `component` (normalized if `normalized`); returns its index.
    fn accessor(&mut self, data: &[u8], component: u32, kind: &str, count: usize) -> usize {
        while !self.buffer.len().is_multiple_of(4) {
            self.buffer.push(0);
        }
        self.views.push(json!({
            "buffer": 0, "byteOffset": self.buffer.len(), "byteLength": data.len()
        }));
        self.buffer.extend_from_slice(data);
        self.accessors.push(json!({
            "bufferView": self.views.len() - 1, "componentType": component, "count": count,
            "type": kind
        }));
        self.accessors.len() - 1
    }

    fn floats(&mut self, values: &[f32], kind: &str, width: usize) -> usize {
        let data: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&data, 5126, kind, values.len() / width)
    }

    fn positions(&mut self, points: &[Vec3]) -> usize {
        let flat: Vec<f32> = points.iter().flat_map(|p| p.to_array()).collect();
        let a = self.floats(&flat, "VEC3", 3);
        let (lo, hi) = points.iter().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
        self.accessors[a]["min"] = json!(lo.to_array());
        self.accessors[a]["max"] = json!(hi.to_array());
        a
    }

    fn indices(&mut self, indices: &[u16]) -> usize {
        let data: Vec<u8> = indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        self.accessor(&data, 5123, "SCALAR", indices.len())
    }

    /// The whole file: `document` with the buffer, views and accessors added.
    fn file(&self, mut document: Value) -> String {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64::engine::general_purpose::STANDARD.encode(&self.buffer)
        );
        document["asset"] = json!({"version": "2.0"});
        document["buffers"] = json!([{"byteLength": self.buffer.len(), "uri": uri}]);
        document["bufferViews"] = json!(self.views);
        document["accessors"] = json!(self.accessors);
        document.to_string()
    }
}

/// Loads glTF text at `time`; the folder is kept alive with it.
fn load(text: &str, time: Option<f32>) -> raio::Result<Scene> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deform.gltf");
    std::fs::write(&path, text).unwrap();
    Scene::load_at(&path, time)
}

/// The world-space positions of the scene's one mesh.
fn positions(scene: &Scene) -> Vec<Vec3> {
    assert_eq!(scene.meshes.len(), 1, "one flattened mesh expected");
    scene.meshes[0].positions.clone()
}

#[track_caller]
fn assert_close(found: Vec3, expected: Vec3, what: &str) {
    assert!(
        found.abs_diff_eq(expected, 1e-5),
        "{what}: found {found}, expected {expected}"
    );
}

#[track_caller]
fn assert_far(found: Vec3, naive: Vec3, what: &str) {
    assert!(
        (found - naive).length() > 0.05,
        "{what}: the naive answer {naive} is too close to {found} for the test to tell them apart"
    );
}

/// The rest positions of the two-bone skin's mesh, along y.
const SKIN_REST: [Vec3; 4] = [
    Vec3::new(0.0, 0.0, 0.0),
    Vec3::new(0.0, 2.0, 0.0),
    Vec3::new(0.0, 1.5, 0.0),
    Vec3::new(0.0, 3.0, 0.0),
];

/// A two-bone arm: joint 0 at the origin, joint 1 its child at y = 1 (inverse bind: down 1),
/// which turns about z from 0 to 90° between t = 0 and 1 (LINEAR, so 45° at t = 0.5). The mesh
/// node sits at x = 10, which the skin must ignore. Vertex 0 follows joint 0; vertex 1 joint 1;
/// vertex 2 both with float weights 0.25 and 0.25 (sum 0.5, normalised to a half each); vertex
/// 3 follows joint 1 through the second set (unsigned-byte joints, normalized-byte weights).
/// `edit` changes the document before it is written.
fn two_bone_skin(edit: impl Fn(&mut Value, &mut Builder)) -> String {
    let mut b = Builder::default();
    let position = b.positions(&SKIN_REST);
    let normal = b.floats(&[1.0, 0.0, 0.0].repeat(4), "VEC3", 3);
    let joints0: Vec<u8> = [0u16, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0]
        .iter()
        .flat_map(|j| j.to_le_bytes())
        .collect();
    let joints0 = b.accessor(&joints0, 5123, "VEC4", 4);
    let weights0 = b.floats(
        &[
            1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.25, 0.25, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
        ],
        "VEC4",
        4,
    );
    let joints1 = b.accessor(
        &[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0],
        5121,
        "VEC4",
        4,
    );
    let weights1 = b.accessor(
        &[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 255, 0, 0, 0],
        5121,
        "VEC4",
        4,
    );
    b.accessors[weights1]["normalized"] = json!(true);
    let indices = b.indices(&[0, 1, 2, 1, 3, 2]);
    let mut inverse_binds = glam::Mat4::IDENTITY.to_cols_array().to_vec();
    inverse_binds.extend(glam::Mat4::from_translation(Vec3::new(0.0, -1.0, 0.0)).to_cols_array());
    let inverse_binds = b.floats(&inverse_binds, "MAT4", 16);
    let times = b.floats(&[0.0, 1.0], "SCALAR", 1);
    let half = std::f32::consts::FRAC_1_SQRT_2;
    let turns = b.floats(&[0.0, 0.0, 0.0, 1.0, 0.0, 0.0, half, half], "VEC4", 4);
    let mut document = json!({
        "scene": 0,
        "scenes": [{"nodes": [0, 2]}],
        "nodes": [
            {"children": [1]},
            {"translation": [0.0, 1.0, 0.0]},
            {"mesh": 0, "skin": 0, "translation": [10.0, 0.0, 0.0]}
        ],
        "skins": [{"joints": [0, 1], "inverseBindMatrices": inverse_binds}],
        "meshes": [{"primitives": [{
            "attributes": {
                "POSITION": position, "NORMAL": normal,
                "JOINTS_0": joints0, "WEIGHTS_0": weights0,
                "JOINTS_1": joints1, "WEIGHTS_1": weights1
            },
            "indices": indices
        }]}],
        "animations": [{
            "samplers": [{"input": times, "output": turns, "interpolation": "LINEAR"}],
            "channels": [{"sampler": 0, "target": {"node": 1, "path": "rotation"}}]
        }]
    });
    edit(&mut document, &mut b);
    b.file(document)
}

#[test]
fn a_two_bone_skin_poses_its_vertices_where_the_joints_put_them() {
    let scene = load(&two_bone_skin(|_, _| {}), Some(0.5)).unwrap();
    let p = positions(&scene);
    let h = std::f32::consts::FRAC_1_SQRT_2;
    // Joint 1's matrix: T(0, 1, 0)·Rz(45°)·T(0, −1, 0).
    let joint1 = |v: Vec3| {
        let (x, y) = (v.x, v.y - 1.0);
        Vec3::new(h * x - h * y, h * x + h * y + 1.0, v.z)
    };
    let expected = [
        SKIN_REST[0],
        joint1(SKIN_REST[1]),
        (SKIN_REST[2] + joint1(SKIN_REST[2])) * 0.5,
        joint1(SKIN_REST[3]),
    ];
    for (v, (&found, &want)) in p.iter().zip(&expected).enumerate() {
        assert_close(found, want, &format!("vertex {v}"));
        // Naive: the skinned node's own translation applied on top.
        assert_far(
            found,
            want + Vec3::new(10.0, 0.0, 0.0),
            "node transform not ignored",
        );
    }
    assert_close(
        expected[1],
        Vec3::new(-h, 1.0 + h, 0.0),
        "the hand-worked arm tip",
    );
    // Naive: vertex 2's weights left summing to 0.5.
    let unnormalised = (SKIN_REST[2] + joint1(SKIN_REST[2])) * 0.25;
    assert_far(p[2], unnormalised, "weights not normalised");
    // Naive: only the first JOINTS/WEIGHTS set read leaves vertex 3 without weights.
    assert_far(p[3], SKIN_REST[3], "second set ignored");
    // The normal of vertex 1 turns with joint 1.
    let normals = scene.meshes[0].normals.as_ref().unwrap();
    assert_close(normals[1], Vec3::new(h, h, 0.0), "turned normal");
    // At the rest pose the skin puts the mesh at its bind pose (the node's x = 10 still ignored).
    let rest = positions(&load(&two_bone_skin(|_, _| {}), None).unwrap());
    for (found, want) in rest.iter().zip(SKIN_REST) {
        assert_close(*found, want, "bind pose");
    }
}

/// A triangle with two morph targets: target 0 moves every vertex +1 in z, target 1 moves
/// vertex 2 +2 in x. `mesh_weights` and `node_weights` as given; `edit` changes the document.
fn morphing_triangle(
    mesh_weights: Option<[f32; 2]>,
    node_weights: Option<[f32; 2]>,
    edit: impl Fn(&mut Value, &mut Builder),
) -> String {
    let mut b = Builder::default();
    let position = b.positions(&[Vec3::ZERO, Vec3::X, Vec3::Y]);
    let up = b.floats(&[0.0, 0.0, 1.0].repeat(3), "VEC3", 3);
    let across = b.floats(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0], "VEC3", 3);
    let mut mesh = json!({"primitives": [{
        "attributes": {"POSITION": position},
        "targets": [{"POSITION": up}, {"POSITION": across}]
    }]});
    if let Some(w) = mesh_weights {
        mesh["weights"] = json!(w);
    }
    let mut node = json!({"mesh": 0, "translation": [0.0, 0.0, 5.0]});
    if let Some(w) = node_weights {
        node["weights"] = json!(w);
    }
    let mut document = json!({"scene": 0, "scenes": [{"nodes": [0]}], "nodes": [node],
                              "meshes": [mesh]});
    edit(&mut document, &mut b);
    b.file(document)
}

/// The triangle's vertices at weights `w`, placed by its node (z + 5).
fn morphed(w: [f32; 2]) -> [Vec3; 3] {
    let lift = Vec3::new(0.0, 0.0, 5.0 + w[0]);
    [
        Vec3::ZERO + lift,
        Vec3::X + lift,
        Vec3::new(2.0 * w[1], 1.0, 0.0) + lift,
    ]
}

#[test]
fn morph_targets_take_the_nodes_weights_over_the_meshes() {
    let cases = [
        (Some([0.5, 0.25]), None, [0.5, 0.25]),
        (Some([0.5, 0.25]), Some([1.0, -0.5]), [1.0, -0.5]),
        (None, None, [0.0, 0.0]),
    ];
    for (mesh, node, weights) in cases {
        let scene = load(&morphing_triangle(mesh, node, |_, _| {}), None).unwrap();
        let p = positions(&scene);
        for (v, (&found, want)) in p.iter().zip(morphed(weights)).enumerate() {
            assert_close(found, want, &format!("{mesh:?}/{node:?} vertex {v}"));
        }
        if let (Some(mesh), Some(_)) = (mesh, node) {
            // Naive: the mesh's weights where the node gives its own.
            assert_far(p[2], morphed(mesh)[2], "node weights not taken");
        }
    }
}

#[test]
fn sparse_morph_deltas_move_only_the_vertices_they_name() {
    // Target 1's deltas: no bufferView (zeros), one sparse value (0, 0, 4) at vertex 1.
    let text = morphing_triangle(Some([0.0, 0.5]), None, |document, b| {
        let index = b.indices(&[1]);
        let value = b.floats(&[0.0, 0.0, 4.0], "VEC3", 3);
        let view = |a: usize| b.accessors[a]["bufferView"].clone();
        let sparse = json!({"componentType": 5126, "count": 3, "type": "VEC3", "sparse": {
            "count": 1,
            "indices": {"bufferView": view(index), "componentType": 5123},
            "values": {"bufferView": view(value)}
        }});
        b.accessors.push(sparse);
        document["meshes"][0]["primitives"][0]["targets"][1]["POSITION"] =
            json!(b.accessors.len() - 1);
    });
    let p = positions(&load(&text, None).unwrap());
    let expected = [
        Vec3::new(0.0, 0.0, 5.0),
        Vec3::new(1.0, 0.0, 7.0),
        Vec3::new(0.0, 1.0, 5.0),
    ];
    for (v, (&found, want)) in p.iter().zip(expected).enumerate() {
        assert_close(found, want, &format!("vertex {v}"));
    }
    // Naive: the sparse values read as the whole accessor would move vertex 0 instead.
    assert_far(p[1], Vec3::new(1.0, 0.0, 5.0), "sparse delta not applied");
}

#[test]
fn a_cubic_spline_weights_channel_follows_its_hermite_curve() {
    // Two keys (t = 0 and 2) for both targets: target 0 goes 0 → 1 with out-tangent 2 and
    // in-tangent −1 (per second); target 1 stays 0. Per key: in-tangents, values, out-tangents.
    let text = morphing_triangle(Some([0.0, 0.0]), None, |document, b| {
        let times = b.floats(&[0.0, 2.0], "SCALAR", 1);
        let keys = [0.0, 0.0, 0.0, 0.0, 2.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let values = b.floats(&keys, "SCALAR", 1);
        document["animations"] = json!([{
            "samplers": [{"input": times, "output": values, "interpolation": "CUBICSPLINE"}],
            "channels": [{"sampler": 0, "target": {"node": 0, "path": "weights"}}]
        }]);
    });
    // At t = 0.5: u = 0.25, dt = 2: h = (u³ − 2u² + u)·2·dt + (−2u³ + 3u²)·1 + (u³ − u²)·(−1)·dt.
    let u: f32 = 0.25;
    let (u2, u3) = (u * u, u * u * u);
    let w = (u3 - 2.0 * u2 + u) * 4.0 + (-2.0 * u3 + 3.0 * u2) + (u3 - u2) * -2.0;
    assert!((w - 0.8125).abs() < 1e-6, "the hand-worked weight: {w}");
    let p = positions(&load(&text, Some(0.5)).unwrap());
    assert_close(p[0], morphed([w, 0.0])[0], "vertex 0 at t = 0.5");
    // Naive: a linear blend of the key values gives u = 0.25.
    assert_far(p[0], morphed([u, 0.0])[0], "spline read as linear");
    // After the last key the value holds (1), before the first too (0).
    assert_close(
        positions(&load(&text, Some(9.0)).unwrap())[0],
        morphed([1.0, 0.0])[0],
        "end",
    );
    assert_close(
        positions(&load(&text, Some(-1.0)).unwrap())[0],
        morphed([0.0, 0.0])[0],
        "start",
    );
}

/// Loading `text` fails with a message naming the file and holding every one of `words`.
#[track_caller]
fn assert_refused(text: &str, words: &[&str]) {
    let message = match load(text, Some(0.5)) {
        Ok(_) => panic!("loaded, but should have been refused for {words:?}"),
        Err(e) => e.to_string(),
    };
    assert!(message.contains("deform.gltf"), "{message}");
    for w in words {
        assert!(message.contains(w), "{w:?} not in {message}");
    }
}

#[test]
fn a_skinned_vertex_without_weights_stays_where_its_node_puts_it() {
    // Vertex 3's only weight (in the second set) removed: all its weights are zero, which the
    // validator allows; it is placed by the mesh node's transform (x + 10), with a warning.
    let text = two_bone_skin(|d, b| {
        let weights1 = b.accessor(&[0; 16], 5121, "VEC4", 4);
        b.accessors[weights1]["normalized"] = json!(true);
        d["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_1"] = json!(weights1);
    });
    let scene = load(&text, Some(0.5)).unwrap();
    let p = positions(&scene);
    assert_close(
        p[3],
        SKIN_REST[3] + Vec3::new(10.0, 0.0, 0.0),
        "unweighted vertex",
    );
    assert_far(
        p[3],
        Vec3::ZERO,
        "unweighted vertex collapsed by a zero blend",
    );
    assert!(
        scene
            .warnings
            .iter()
            .any(|w| w.contains("1 vertices have joint weights that are all zero")),
        "{:?}",
        scene.warnings
    );
}

#[test]
fn bad_skins_and_morphs_are_errors_naming_the_problem() {
    let joints = |document: &Value| document["meshes"][0]["primitives"][0]["attributes"].clone();
    // A joint index past the skin's two joints, with a weight.
    assert_refused(
        &two_bone_skin(|d, b| {
            let bad: Vec<u8> = [5u16, 0, 0, 0]
                .repeat(4)
                .iter()
                .flat_map(|j| j.to_le_bytes())
                .collect();
            d["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] =
                json!(b.accessor(&bad, 5123, "VEC4", 4));
        }),
        &["JOINTS_0 names joint 5", "2 joints"],
    );
    // A NaN weight, and a negative one.
    let weights_0 = |first: f32| {
        two_bone_skin(move |d, b| {
            let mut values = vec![first, 1.0, 0.0, 0.0];
            values.extend([0.0; 12]);
            d["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] =
                json!(b.floats(&values, "VEC4", 4));
        })
    };
    assert_refused(
        &weights_0(f32::NAN),
        &["vertex 0", "WEIGHTS_0", "not a finite number"],
    );
    assert_refused(
        &weights_0(-0.5),
        &["vertex 0", "WEIGHTS_0", "not a finite number ≥ 0"],
    );
    assert_refused(
        &two_bone_skin(|d, _| d["skins"][0]["joints"] = json!([])),
        &["no joints"],
    );
    assert_refused(
        &two_bone_skin(|d, b| {
            let a = b.floats(&[0.0; 8], "VEC4", 4);
            d["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_1"] = json!(a);
        }),
        &["JOINTS_1", "WEIGHTS_1", "POSITION has 4"],
    );
    assert_refused(
        &two_bone_skin(|d, _| {
            let mut attributes = joints(d);
            attributes.as_object_mut().unwrap().remove("WEIGHTS_1");
            d["meshes"][0]["primitives"][0]["attributes"] = attributes;
        }),
        &["JOINTS_1 has no WEIGHTS_1"],
    );
    // Morphs: deltas for fewer vertices than the primitive has, and too few node weights.
    assert_refused(
        &morphing_triangle(Some([1.0, 0.0]), None, |d, b| {
            d["meshes"][0]["primitives"][0]["targets"][0]["POSITION"] =
                json!(b.floats(&[0.0; 6], "VEC3", 3));
        }),
        &["morph target 0 POSITION", "2 deltas for 3 vertices"],
    );
    assert_refused(
        &morphing_triangle(None, None, |d, _| d["nodes"][0]["weights"] = json!([1.0])),
        &["1 morph weights", "2 morph targets"],
    );
}

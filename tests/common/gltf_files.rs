//! Tiny glTF files written by the tests: a one-triangle scene as .gltf + .bin, data: URI or .glb.

use base64::Engine as _;

/// A one-triangle buffer: three float positions, then three u16 indices, padded to 4 bytes.
pub fn triangle_bin(positions: [[f32; 3]; 3], indices: [u16; 3]) -> Vec<u8> {
    let mut bin = Vec::new();
    for p in positions.iter().flatten() {
        bin.extend_from_slice(&p.to_le_bytes());
    }
    for i in indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin.extend_from_slice(&[0, 0]);
    bin
}

pub const TRIANGLE: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// The JSON of a one-triangle glTF whose buffer is at `uri` (`None`: the GLB BIN chunk).
pub fn triangle_json(uri: Option<&str>, byte_length: usize) -> String {
    let uri = uri.map_or(String::new(), |u| format!("\"uri\": \"{u}\", "));
    format!(
        r#"{{
  "asset": {{"version": "2.0"}},
  "scene": 0,
  "scenes": [{{"nodes": [0]}}],
  "nodes": [{{"mesh": 0, "name": "tri"}}],
  "meshes": [{{"name": "tri", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "buffers": [{{{uri}"byteLength": {byte_length}}}],
  "bufferViews": [
    {{"buffer": 0, "byteOffset": 0, "byteLength": 36}},
    {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}
  ],
  "accessors": [
    {{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}
  ]
}}"#
    )
}

/// A one-triangle glTF with its buffer embedded as a data: URI.
pub fn embedded(positions: [[f32; 3]; 3], indices: [u16; 3]) -> String {
    let bin = triangle_bin(positions, indices);
    let data = base64::engine::general_purpose::STANDARD.encode(&bin);
    triangle_json(
        Some(&format!("data:application/octet-stream;base64,{data}")),
        bin.len(),
    )
}

/// A GLB container holding `json` and `bin`.
pub fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
    let mut json = json.as_bytes().to_vec();
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(bin);
    out
}

pub fn triangle_glb() -> Vec<u8> {
    let bin = triangle_bin(TRIANGLE, [0, 1, 2]);
    glb(&triangle_json(None, bin.len()), &bin)
}

/// Adds a white KHR_lights_punctual point light of `candela` at `at` to a one-node glTF file's
/// JSON, on a node of its own in scene 0.
pub fn add_point_light(json: &mut serde_json::Value, at: [f32; 3], candela: f32) {
    json["extensions"] = serde_json::json!({"KHR_lights_punctual": {"lights": [
        {"type": "point", "intensity": candela, "color": [1.0, 1.0, 1.0]}]}});
    json["nodes"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({"translation": at,
            "extensions": {"KHR_lights_punctual": {"light": 0}}}));
    json["scenes"][0]["nodes"] = serde_json::json!([0, 1]);
}

/// A one-triangle glTF (buffer embedded) whose one primitive has the material `material` (the
/// JSON of a glTF material object).
pub fn with_material(material: &str) -> String {
    let mut json: serde_json::Value = serde_json::from_str(&embedded(TRIANGLE, [0, 1, 2])).unwrap();
    json["materials"] = serde_json::json!([
        serde_json::from_str::<serde_json::Value>(material).expect("a material's JSON")
    ]);
    json["meshes"][0]["primitives"][0]["material"] = 0.into();
    json.to_string()
}

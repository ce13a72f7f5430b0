//! KHR_draco_mesh_compression: each compressed primitive decoded with `draco-core` (pure Rust) into plain accessors on a buffer of its own, before the primitives are read.

use gltf::json::{
    self,
    accessor::{ComponentType, GenericComponentType, Type},
    mesh::Semantic,
    validation::{Checked, USize64},
};
use serde_json::Value;

use super::buffers::Buffers;

/// The extension's name.
const EXTENSION: &str = "KHR_draco_mesh_compression";

/// Largest decode, in bytes of attribute values (the decoder's own ceiling; it also caps points
/// and faces).
const MAX_DECODED_BYTES: u64 = 1 << 30;

/// Decodes every Draco-compressed primitive of the document whose accessors have no data of
/// their own: its attributes and indices are written, in each accessor's own component type, to
/// one new buffer, and those accessors are pointed at it, so that the rest of the loader reads
/// them like any other. A primitive that also carries an uncompressed copy (the extension only
/// *used*, with bufferViews on every accessor) is left to that copy.
pub fn decode_primitives(root: &mut json::Root, buffers: &mut Buffers) -> Result<(), String> {
    // The decoded data goes into a new buffer at the end of the list.
    let buffer = root.buffers.len();
    let mut out = Vec::new();
    let mut patched = vec![false; root.accessors.len()];
    for m in 0..root.meshes.len() {
        for p in 0..root.meshes[m].primitives.len() {
            let primitive = &root.meshes[m].primitives[p];
            let Some(extension) = primitive
                .extensions
                .as_ref()
                .and_then(|e| e.others.get(EXTENSION))
            else {
                continue;
            };
            if has_uncompressed_copy(root, primitive) {
                continue;
            }
            let label = format!("mesh {m} primitive {p}: {EXTENSION}");
            let extension = extension.clone();
            let target = Target {
                buffer,
                out: &mut out,
                patched: &mut patched,
            };
            decode_primitive(root, buffers, (m, p), &extension, target)
                .map_err(|e| format!("{label}: {e}"))?;
        }
    }
    if out.is_empty() {
        return Ok(());
    }
    root.buffers.push(json::Buffer {
        byte_length: USize64::from(out.len()),
        name: Some("decoded Draco data".to_string()),
        uri: None,
        extensions: None,
        extras: Default::default(),
    });
    buffers.push(out);
    Ok(())
}

/// Where decoded accessors go: the new buffer's index, its bytes so far, and which accessors
/// a stream has already filled.
struct Target<'a> {
    buffer: usize,
    out: &'a mut Vec<u8>,
    patched: &'a mut Vec<bool>,
}

/// Whether every accessor of the primitive has data of its own.
fn has_uncompressed_copy(root: &json::Root, primitive: &json::mesh::Primitive) -> bool {
    primitive
        .attributes
        .values()
        .chain(primitive.indices.as_ref())
        .all(|a| {
            root.accessors
                .get(a.value())
                .is_some_and(|a| a.buffer_view.is_some() || a.sparse.is_some())
        })
}

/// Decodes one primitive's stream and writes its accessors' data to `out`.
fn decode_primitive(
    root: &mut json::Root,
    buffers: &Buffers,
    (m, p): (usize, usize),
    extension: &Value,
    target: Target,
) -> Result<(), String> {
    let Target {
        buffer,
        out,
        patched,
    } = target;
    let view = extension
        .get("bufferView")
        .and_then(Value::as_u64)
        .and_then(|v| usize::try_from(v).ok())
        .ok_or("the extension has no valid bufferView")?;
    let ids = extension
        .get("attributes")
        .and_then(Value::as_object)
        .ok_or("the extension has no attributes object")?;
    let stream = buffers.view(root, view)?;
    let limits = draco_core::DecodeLimits::default().with_max_decoded_bytes(MAX_DECODED_BYTES);
    let mut input = draco_core::DecoderBuffer::new(stream).with_limits(limits);
    let mut mesh = draco_core::Mesh::new();
    draco_core::MeshDecoder::new()
        .decode(&mut input, &mut mesh)
        .map_err(|e| format!("the Draco stream in buffer view {view} does not decode: {e}"))?;
    let points = mesh.num_points();

    let attributes: Vec<(Checked<Semantic>, usize)> = root.meshes[m].primitives[p]
        .attributes
        .iter()
        .map(|(s, a)| (s.clone(), a.value()))
        .collect();
    for (semantic, accessor) in attributes {
        let name = match &semantic {
            Checked::Valid(s) => s.to_string(),
            Checked::Invalid => continue,
        };
        let Some(id) = ids.get(&name) else {
            continue;
        };
        let id = id
            .as_u64()
            .and_then(|id| u32::try_from(id).ok())
            .ok_or_else(|| format!("attribute {name}: the Draco id {id} is not valid"))?;
        let attribute = mesh
            .attribute_by_unique_id(id)
            .ok_or_else(|| format!("attribute {name}: the stream has no attribute with id {id}"))?;
        let (component, kind) = layout(root, accessor)?;
        check_count(root, accessor, points, &name)?;
        let float_source = attribute.data_type() == draco_core::DataType::Float32;
        if float_source != (component == ComponentType::F32) {
            return Err(format!(
                "attribute {name}: accessor {accessor} is not of the type the stream decodes to \
                 ({:?})",
                attribute.data_type()
            ));
        }
        let values = attribute.read_f32s(points, kind.multiplicity());
        let start = out.len();
        for v in values {
            write_component(out, component, v).map_err(|e| format!("attribute {name}: {e}"))?;
        }
        let accessor = claim(root, patched, (m, p), Some(semantic), accessor);
        point_at(root, accessor, buffer, start..out.len());
        align(out);
    }

    let indices = root.meshes[m].primitives[p]
        .indices
        .as_ref()
        .map(|a| a.value())
        .ok_or("the primitive has no indices accessor")?;
    let (component, _) = layout(root, indices)?;
    check_count(root, indices, 3 * mesh.num_faces(), "indices")?;
    let start = out.len();
    for face in mesh.faces() {
        for point in face {
            if point.0 as usize >= points {
                return Err(format!(
                    "a face uses point {}, but the stream has {points}",
                    point.0
                ));
            }
            write_component(out, component, point.0 as f32).map_err(|e| format!("indices: {e}"))?;
        }
    }
    let indices = claim(root, patched, (m, p), None, indices);
    point_at(root, indices, buffer, start..out.len());
    align(out);
    Ok(())
}

/// The component type and element type of an accessor.
fn layout(root: &json::Root, accessor: usize) -> Result<(ComponentType, Type), String> {
    let a = root
        .accessors
        .get(accessor)
        .ok_or_else(|| format!("accessor {accessor} does not exist"))?;
    match (a.component_type, a.type_) {
        (Checked::Valid(GenericComponentType(c)), Checked::Valid(t)) => Ok((c, t)),
        _ => Err(format!("accessor {accessor} has an invalid type")),
    }
}

fn check_count(
    root: &json::Root,
    accessor: usize,
    decoded: usize,
    what: &str,
) -> Result<(), String> {
    let count = root.accessors[accessor].count.0;
    if count != decoded as u64 {
        return Err(format!(
            "{what}: accessor {accessor} has count {count}, but the stream decodes {decoded}"
        ));
    }
    Ok(())
}

/// Appends one component, little-endian, in the accessor's type; integers must be exact and in
/// range.
fn write_component(out: &mut Vec<u8>, component: ComponentType, v: f32) -> Result<(), String> {
    let integer = |max: f32, min: f32| {
        if v.fract() == 0.0 && (min..=max).contains(&v) {
            Ok(v as i64)
        } else {
            Err(format!(
                "the value {v} does not fit the accessor's {component:?} components"
            ))
        }
    };
    match component {
        ComponentType::F32 => out.extend_from_slice(&v.to_le_bytes()),
        ComponentType::U32 => {
            out.extend_from_slice(&(integer(u32::MAX as f32, 0.0)? as u32).to_le_bytes())
        }
        ComponentType::U16 => out.extend_from_slice(&(integer(65535.0, 0.0)? as u16).to_le_bytes()),
        ComponentType::I16 => {
            out.extend_from_slice(&(integer(32767.0, -32768.0)? as i16).to_le_bytes())
        }
        ComponentType::U8 => out.push(integer(255.0, 0.0)? as u8),
        ComponentType::I8 => out.push(integer(127.0, -128.0)? as i8 as u8),
    }
    Ok(())
}

/// The accessor this primitive may overwrite: `accessor` itself the first time, else a copy of
/// it (another primitive's stream already filled it), which the primitive is pointed at.
fn claim(
    root: &mut json::Root,
    patched: &mut Vec<bool>,
    (m, p): (usize, usize),
    semantic: Option<Checked<Semantic>>,
    accessor: usize,
) -> usize {
    if !patched[accessor] {
        patched[accessor] = true;
        return accessor;
    }
    let copy = root.accessors.len();
    root.accessors.push(root.accessors[accessor].clone());
    patched.push(true);
    let primitive = &mut root.meshes[m].primitives[p];
    let index = json::Index::new(copy as u32);
    match semantic {
        Some(s) => {
            primitive.attributes.insert(s, index);
        }
        None => primitive.indices = Some(index),
    }
    copy
}

/// Points an accessor at a new view of `bytes` of buffer `buffer`.
fn point_at(root: &mut json::Root, accessor: usize, buffer: usize, bytes: std::ops::Range<usize>) {
    let view = root.buffer_views.len();
    root.buffer_views.push(json::buffer::View {
        buffer: json::Index::new(buffer as u32),
        byte_length: USize64::from(bytes.len()),
        byte_offset: Some(USize64::from(bytes.start)),
        byte_stride: None,
        name: None,
        target: None,
        extensions: None,
        extras: Default::default(),
    });
    let a = &mut root.accessors[accessor];
    a.buffer_view = Some(json::Index::new(view as u32));
    a.byte_offset = None;
    a.sparse = None;
}

/// Pads to a multiple of 4 bytes, so that every accessor starts aligned.
fn align(out: &mut Vec<u8>) {
    out.resize(out.len().next_multiple_of(4), 0);
}

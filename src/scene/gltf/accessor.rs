//! Bounds-checked reading of glTF accessors: float vectors, normalized integers and indices.
//!
//! Before any element is read, the accessor's whole span — byteOffset + stride·(count − 1) +
//! element size — is checked to lie inside its buffer view, and the view inside its buffer; the
//! element loop then only slices with `get`, so no input can make it index out of range. An
//! accessor without a bufferView is zeros; a sparse accessor's values then replace the elements
//! its (strictly increasing) indices name.

use std::borrow::Cow;

use glam::{Vec2, Vec3, Vec4};
use gltf::json::{
    self,
    accessor::{ComponentType, GenericComponentType, IndexComponentType, Type, sparse::Sparse},
    validation::Checked,
};

use super::buffers::Buffers;

/// Largest accessor raio builds itself (zeros, or a sparse accessor's copy), in bytes.
const MAX_BUILT_BYTES: u64 = 1 << 30;

/// The checked layout of one accessor's elements.
struct Elements<'a> {
    /// The bytes from the first element's start to the last element's end.
    bytes: Cow<'a, [u8]>,
    /// Number of elements.
    count: usize,
    /// Bytes from one element's start to the next's.
    stride: usize,
    /// Bytes of one element.
    size: usize,
    component: ComponentType,
    normalized: bool,
}

fn type_name(t: Type) -> &'static str {
    match t {
        Type::Scalar => "SCALAR",
        Type::Vec2 => "VEC2",
        Type::Vec3 => "VEC3",
        Type::Vec4 => "VEC4",
        Type::Mat2 => "MAT2",
        Type::Mat3 => "MAT3",
        Type::Mat4 => "MAT4",
    }
}

fn component_name(c: ComponentType, normalized: bool) -> &'static str {
    match (c, normalized) {
        (ComponentType::F32, _) => "float",
        (ComponentType::U32, _) => "unsigned int",
        (ComponentType::U8, false) => "unsigned byte",
        (ComponentType::U8, true) => "normalized unsigned byte",
        (ComponentType::U16, false) => "unsigned short",
        (ComponentType::U16, true) => "normalized unsigned short",
        (ComponentType::I8, false) => "byte",
        (ComponentType::I8, true) => "normalized byte",
        (ComponentType::I16, false) => "short",
        (ComponentType::I16, true) => "normalized short",
    }
}

/// Looks accessor `index` up and checks that all its elements lie inside its buffer view.
fn elements<'a>(
    root: &json::Root,
    buffers: &'a Buffers,
    index: usize,
) -> Result<(Elements<'a>, Type), String> {
    let accessor = root
        .accessors
        .get(index)
        .ok_or_else(|| format!("accessor {index} does not exist"))?;
    let (Checked::Valid(GenericComponentType(component)), Checked::Valid(kind)) =
        (accessor.component_type, accessor.type_)
    else {
        return Err(format!(
            "accessor {index} has an invalid component type or type"
        ));
    };
    let size = component.size() * kind.multiplicity();
    let count = usize::try_from(accessor.count.0)
        .map_err(|_| format!("accessor {index}: count {} is too large", accessor.count.0))?;
    let bytes = match accessor.buffer_view.map(|v| v.value()) {
        Some(view_index) => {
            let offset = accessor.byte_offset.map_or(0, |o| o.0);
            let (bytes, stride) = strided(root, buffers, view_index, offset, (count, size), false)
                .map_err(|e| format!("accessor {index}: {e}"))?;
            if stride < size {
                return Err(format!(
                    "accessor {index}: buffer view {view_index}'s byteStride {stride} is smaller                      than one {} {} element ({size} bytes)",
                    component_name(component, accessor.normalized),
                    type_name(kind)
                ));
            }
            (Cow::Borrowed(bytes), stride)
        }
        None => (
            Cow::Owned(zeros(count, size).map_err(|e| format!("accessor {index}: {e}"))?),
            size,
        ),
    };
    let mut elements = Elements {
        bytes: bytes.0,
        count,
        stride: bytes.1,
        size,
        component,
        normalized: accessor.normalized,
    };
    if let Some(sparse) = &accessor.sparse {
        elements
            .apply_sparse(root, buffers, sparse)
            .map_err(|e| format!("accessor {index}: sparse: {e}"))?;
    }
    Ok((elements, kind))
}

/// `count` zeroed elements of `size` bytes, within [`MAX_BUILT_BYTES`].
fn zeros(count: usize, size: usize) -> Result<Vec<u8>, String> {
    let total = (count as u64).saturating_mul(size as u64);
    if total > MAX_BUILT_BYTES {
        return Err(format!(
            "{count} elements of {size} bytes take {total} bytes, more than raio builds for an \
             accessor ({MAX_BUILT_BYTES})"
        ));
    }
    // At most MAX_BUILT_BYTES, so it fits in usize.
    Ok(vec![0; total as usize])
}

/// The bytes of `count` elements of `size` bytes from byte `offset` of buffer view `view_index`,
/// with the view's stride (`size` when it has none, or when `packed`, as sparse data is).
fn strided<'a>(
    root: &json::Root,
    buffers: &'a Buffers,
    view_index: usize,
    offset: u64,
    (count, size): (usize, usize),
    packed: bool,
) -> Result<(&'a [u8], usize), String> {
    let view_bytes = buffers.view(root, view_index)?;
    let stride = root
        .buffer_views
        .get(view_index)
        .and_then(|v| v.byte_stride)
        .filter(|_| !packed)
        .map_or(size, |s| s.0);
    let span = if count == 0 {
        Some(0)
    } else {
        (stride.max(size) as u64)
            .checked_mul(count as u64 - 1)
            .and_then(|s| s.checked_add(size as u64))
    };
    let bytes = span.and_then(|span| {
        let start = usize::try_from(offset).ok()?;
        let end = usize::try_from(offset.checked_add(span)?).ok()?;
        view_bytes.get(start..end)
    });
    match bytes {
        Some(bytes) => Ok((bytes, stride)),
        None => Err(format!(
            "{count} elements of {size} bytes (stride {stride}) from byte {offset} need more \
             than the {} bytes of buffer view {view_index}",
            view_bytes.len()
        )),
    }
}

impl Elements<'_> {
    /// Replaces the elements a sparse accessor names by its values, in a packed copy.
    fn apply_sparse(
        &mut self,
        root: &json::Root,
        buffers: &Buffers,
        sparse: &Sparse,
    ) -> Result<(), String> {
        let n = usize::try_from(sparse.count.0)
            .ok()
            .filter(|&n| n <= self.count)
            .ok_or_else(|| {
                format!(
                    "count {} is more than the accessor's {} elements",
                    sparse.count.0, self.count
                )
            })?;
        let Checked::Valid(IndexComponentType(index_type)) = sparse.indices.component_type else {
            return Err("the indices have an invalid component type".to_string());
        };
        let index_size = index_type.size();
        let (indices, _) = strided(
            root,
            buffers,
            sparse.indices.buffer_view.value(),
            sparse.indices.byte_offset.0,
            (n, index_size),
            true,
        )
        .map_err(|e| format!("indices: {e}"))?;
        let (values, _) = strided(
            root,
            buffers,
            sparse.values.buffer_view.value(),
            sparse.values.byte_offset.0,
            (n, self.size),
            true,
        )
        .map_err(|e| format!("values: {e}"))?;
        let mut packed = Vec::with_capacity(self.count.saturating_mul(self.size));
        self.for_each(|element| packed.extend_from_slice(element));
        let mut previous = None;
        for (k, (index, value)) in indices
            .chunks_exact(index_size)
            .zip(values.chunks_exact(self.size))
            .enumerate()
        {
            let i = match *index {
                [a] => usize::from(a),
                [a, b] => usize::from(u16::from_le_bytes([a, b])),
                [a, b, c, d] => u32::from_le_bytes([a, b, c, d]) as usize,
                _ => usize::MAX,
            };
            if previous.is_some_and(|p| i <= p) {
                return Err(format!("index {k} ({i}) does not increase"));
            }
            previous = Some(i);
            let target = i
                .checked_mul(self.size)
                .and_then(|start| packed.get_mut(start..start.checked_add(self.size)?))
                .ok_or_else(|| {
                    format!(
                        "index {k} ({i}) is past the accessor's {} elements",
                        self.count
                    )
                })?;
            target.copy_from_slice(value);
        }
        self.bytes = Cow::Owned(packed);
        self.stride = self.size;
        Ok(())
    }

    /// Calls `f` with each element's bytes, in order.
    fn for_each(&self, mut f: impl FnMut(&[u8])) {
        if self.count == 0 {
            return;
        }
        for chunk in self.bytes.chunks(self.stride).take(self.count) {
            if let Some(element) = chunk.get(..self.size) {
                f(element);
            }
        }
    }

    /// Reads `N` components of every element as floats (normalized integers mapped to [0, 1]
    /// or [−1, 1]); components beyond the element's are ignored.
    fn floats<const N: usize>(&self) -> Vec<[f32; N]> {
        let mut out = Vec::with_capacity(self.count);
        let size = self.component.size();
        let (component, normalized) = (self.component, self.normalized);
        self.for_each(|element| {
            let mut value = [0.0f32; N];
            for (v, c) in value.iter_mut().zip(element.chunks_exact(size)) {
                *v = decode(c, component, normalized);
            }
            out.push(value);
        });
        out
    }
}

/// One component as a float.
fn decode(c: &[u8], component: ComponentType, normalized: bool) -> f32 {
    let scale = |v: f32, max: f32| if normalized { (v / max).max(-1.0) } else { v };
    match (component, c) {
        (ComponentType::F32, &[a, b, c, d]) => f32::from_le_bytes([a, b, c, d]),
        (ComponentType::U32, &[a, b, c, d]) => u32::from_le_bytes([a, b, c, d]) as f32,
        (ComponentType::U16, &[a, b]) => scale(f32::from(u16::from_le_bytes([a, b])), 65535.0),
        (ComponentType::I16, &[a, b]) => scale(f32::from(i16::from_le_bytes([a, b])), 32767.0),
        (ComponentType::U8, &[a]) => scale(f32::from(a), 255.0),
        (ComponentType::I8, &[a]) => scale(f32::from(a as i8), 127.0),
        _ => 0.0,
    }
}

/// The elements of an accessor as values of type `T`, or what is wrong with it.
type Values<T> = Result<Vec<T>, String>;

/// Looks accessor `index` up as [`elements`] does, and checks its type and components with
/// `accepts`; the error names what it found and what was `expected`.
fn checked<'a>(
    root: &json::Root,
    buffers: &'a Buffers,
    index: usize,
    accepts: impl FnOnce(&Elements, Type) -> bool,
    expected: impl std::fmt::Display,
) -> Result<(Elements<'a>, Type), String> {
    let (e, kind) = elements(root, buffers, index)?;
    if !accepts(&e, kind) {
        return Err(format!(
            "accessor {index} is {} {}, expected {expected}",
            component_name(e.component, e.normalized),
            type_name(kind)
        ));
    }
    Ok((e, kind))
}

/// A vertex attribute read as float vectors: which components its accessor may hold, and how
/// an error names them.
#[derive(Clone, Copy)]
enum Attribute {
    /// POSITION: any component type but unsigned int.
    Position,
    /// NORMAL and TANGENT: float, or normalized signed byte or short.
    Direction,
    /// TEXCOORD: any component type but unsigned int (as POSITION, but named without the
    /// extension).
    Texcoord,
}

impl Attribute {
    /// Whether the accessor's components are ones this attribute may hold.
    fn accepts(self, e: &Elements) -> bool {
        match self {
            Attribute::Position | Attribute::Texcoord => e.component != ComponentType::U32,
            Attribute::Direction => match e.component {
                ComponentType::F32 => true,
                ComponentType::I8 | ComponentType::I16 => e.normalized,
                _ => false,
            },
        }
    }

    /// The components it may hold, in words.
    fn expected(self) -> &'static str {
        match self {
            Attribute::Position => "float, or byte or short (KHR_mesh_quantization)",
            Attribute::Direction => "float, or normalized byte or short (KHR_mesh_quantization)",
            Attribute::Texcoord => "float, or byte or short",
        }
    }
}

/// Reads an accessor of `N`-component vectors (VEC2, VEC3 or VEC4) of `attribute`, as floats in
/// the vector type `V`.
fn read_vectors<const N: usize, V: From<[f32; N]>>(
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    attribute: Attribute,
) -> Values<V> {
    let wanted = match N {
        2 => Type::Vec2,
        3 => Type::Vec3,
        _ => Type::Vec4,
    };
    let (e, _) = checked(
        root,
        buffers,
        index,
        |e, kind| kind == wanted && attribute.accepts(e),
        format_args!("{} of {}", type_name(wanted), attribute.expected()),
    )?;
    Ok(e.floats::<N>().into_iter().map(V::from).collect())
}

/// Reads a POSITION accessor: VEC3 of float, or (KHR_mesh_quantization) of byte or short,
/// signed or not, normalized or not — the node's transform dequantizes.
pub fn read_positions(root: &json::Root, buffers: &Buffers, index: usize) -> Values<Vec3> {
    read_vectors::<3, _>(root, buffers, index, Attribute::Position)
}

/// Reads a NORMAL accessor: VEC3 of float, or (KHR_mesh_quantization) of normalized byte or
/// short.
pub fn read_normals(root: &json::Root, buffers: &Buffers, index: usize) -> Values<Vec3> {
    read_vectors::<3, _>(root, buffers, index, Attribute::Direction)
}

/// Reads a TANGENT accessor: VEC4 (xyz and the handedness w) of float, or
/// (KHR_mesh_quantization) of normalized byte or short.
pub fn read_tangents(root: &json::Root, buffers: &Buffers, index: usize) -> Values<Vec4> {
    read_vectors::<4, _>(root, buffers, index, Attribute::Direction)
}

/// Reads a TEXCOORD accessor: VEC2 of float, or normalized unsigned byte or short, or
/// (KHR_mesh_quantization) byte or short, signed or not, normalized or not.
pub fn read_texcoords(root: &json::Root, buffers: &Buffers, index: usize) -> Values<Vec2> {
    read_vectors::<2, _>(root, buffers, index, Attribute::Texcoord)
}

/// Reads a COLOR accessor as linear RGB and, for VEC4, its alpha: VEC3 or VEC4 of float, or
/// normalized unsigned byte or short.
pub fn read_colors(
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
) -> Result<(Vec<Vec3>, Option<Vec<f32>>), String> {
    let float_or_unorm = |e: &Elements| match e.component {
        ComponentType::F32 => true,
        ComponentType::U8 | ComponentType::U16 => e.normalized,
        _ => false,
    };
    let (e, kind) = checked(
        root,
        buffers,
        index,
        |e, kind| matches!(kind, Type::Vec3 | Type::Vec4) && float_or_unorm(e),
        "VEC3 or VEC4 of float or normalized unsigned byte/short",
    )?;
    if kind == Type::Vec3 {
        return Ok((
            e.floats::<3>().into_iter().map(Vec3::from_array).collect(),
            None,
        ));
    }
    let rgba = e.floats::<4>();
    let rgb = rgba.iter().map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    Ok((rgb, Some(rgba.iter().map(|c| c[3]).collect())))
}

/// Reads an index accessor: SCALAR of unsigned byte, short or int.
pub fn read_indices(root: &json::Root, buffers: &Buffers, index: usize) -> Values<u32> {
    let (e, _) = checked(
        root,
        buffers,
        index,
        |e, kind| {
            kind == Type::Scalar
                && matches!(
                    e.component,
                    ComponentType::U8 | ComponentType::U16 | ComponentType::U32
                )
        },
        "SCALAR of unsigned byte, short or int",
    )?;
    let mut out = Vec::with_capacity(e.count);
    e.for_each(|element| {
        let value = match *element {
            [a] => u32::from(a),
            [a, b] => u32::from(u16::from_le_bytes([a, b])),
            [a, b, c, d] => u32::from_le_bytes([a, b, c, d]),
            _ => 0,
        };
        out.push(value);
    });
    Ok(out)
}

/// Reads an animation sampler's input: SCALAR float key times.
pub fn read_scalars(root: &json::Root, buffers: &Buffers, index: usize) -> Values<f32> {
    let accepts = |e: &Elements, kind| kind == Type::Scalar && e.component == ComponentType::F32;
    let values = read_floats::<1>(root, buffers, index, accepts, "float SCALAR")?;
    Ok(values.into_iter().map(|[v]| v).collect())
}

/// Reads `N` components of every element of accessor `index` as floats, once `accepts` (see
/// [`checked`]) takes its type and components.
fn read_floats<const N: usize>(
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    accepts: impl FnOnce(&Elements, Type) -> bool,
    expected: impl std::fmt::Display,
) -> Values<[f32; N]> {
    let (e, _) = checked(root, buffers, index, accepts, expected)?;
    Ok(e.floats::<N>())
}

/// Reads an animation sampler's output of `kind` (VEC3 for translation and scale, VEC4 for
/// rotation): float, or for rotations normalized byte or short, as glTF allows.
pub fn read_keyframes(
    root: &json::Root,
    buffers: &Buffers,
    index: usize,
    expected: Type,
) -> Values<[f32; 4]> {
    let component_ok = |e: &Elements| {
        e.component == ComponentType::F32 || (expected == Type::Vec4 && is_unorm_or_snorm(e))
    };
    read_floats::<4>(
        root,
        buffers,
        index,
        |e, kind| kind == expected && component_ok(e),
        format_args!(
            "{} of float{}",
            type_name(expected),
            if expected == Type::Vec4 {
                " or normalized byte/short"
            } else {
                ""
            }
        ),
    )
}

/// Reads a morph-target weights sampler's output: SCALAR of float, or of normalized byte or
/// short, signed or not.
pub fn read_weight_keys(root: &json::Root, buffers: &Buffers, index: usize) -> Values<f32> {
    let accepts = |e: &Elements, kind| {
        kind == Type::Scalar && (e.component == ComponentType::F32 || is_unorm_or_snorm(e))
    };
    let expected = "SCALAR of float or normalized byte/short";
    let values = read_floats::<1>(root, buffers, index, accepts, expected)?;
    Ok(values.into_iter().map(|[v]| v).collect())
}

/// True for normalized byte or short components, signed or not.
fn is_unorm_or_snorm(e: &Elements) -> bool {
    e.normalized
        && matches!(
            e.component,
            ComponentType::I8 | ComponentType::U8 | ComponentType::I16 | ComponentType::U16
        )
}

/// Reads a skin's inverseBindMatrices: MAT4 of float, column-major.
pub fn read_matrices(root: &json::Root, buffers: &Buffers, index: usize) -> Values<[f32; 16]> {
    let accepts = |e: &Elements, kind| kind == Type::Mat4 && e.component == ComponentType::F32;
    read_floats::<16>(root, buffers, index, accepts, "float MAT4")
}

/// Reads a JOINTS_n accessor: VEC4 of unsigned byte or short (not normalized).
pub fn read_joints(root: &json::Root, buffers: &Buffers, index: usize) -> Values<[u16; 4]> {
    let accepts = |e: &Elements, kind| {
        kind == Type::Vec4
            && !e.normalized
            && matches!(e.component, ComponentType::U8 | ComponentType::U16)
    };
    let expected = "VEC4 of unsigned byte or short";
    let joints = read_floats::<4>(root, buffers, index, accepts, expected)?;
    // Unsigned bytes and shorts are exact as floats.
    Ok(joints.into_iter().map(|j| j.map(|v| v as u16)).collect())
}

/// Reads a WEIGHTS_n accessor: VEC4 of float, or of normalized unsigned byte or short.
pub fn read_weights(root: &json::Root, buffers: &Buffers, index: usize) -> Values<[f32; 4]> {
    let accepts = |e: &Elements, kind| {
        let unorm = e.normalized && matches!(e.component, ComponentType::U8 | ComponentType::U16);
        kind == Type::Vec4 && (e.component == ComponentType::F32 || unorm)
    };
    let expected = "VEC4 of float or normalized unsigned byte/short";
    read_floats::<4>(root, buffers, index, accepts, expected)
}

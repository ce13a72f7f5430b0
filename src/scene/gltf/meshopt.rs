//! EXT_meshopt_compression: buffer views decoded with meshoptimizer's decoder (the `meshopt` crate), checked first so that no input reaches its assertions.

use gltf::json;
use serde_json::Value;

/// Largest decoded buffer view, in bytes.
const MAX_DECODED_BYTES: u64 = 1 << 30;

/// What a compressed buffer view's extension says.
struct Compressed<'a> {
    /// The compressed bytes.
    bytes: &'a [u8],
    count: usize,
    stride: usize,
    mode: &'a str,
    filter: &'a str,
}

/// One vertex of `N` bytes, so that the decoder sees the stride as the element size.
#[derive(Clone, Copy)]
struct Vertex<const N: usize>([u8; N]);

impl<const N: usize> Default for Vertex<N> {
    fn default() -> Self {
        Vertex([0; N])
    }
}

/// The decoded bytes of every buffer view that carries EXT_meshopt_compression (`None` for the
/// others), its source read from `buffers`.
pub fn decode_views(
    root: &json::Root,
    buffers: &[Vec<u8>],
) -> Result<Vec<Option<Vec<u8>>>, String> {
    root.buffer_views
        .iter()
        .enumerate()
        .map(|(i, view)| {
            let extension = view
                .extensions
                .as_ref()
                .and_then(|e| e.others.get("EXT_meshopt_compression"));
            extension
                .map(|e| {
                    compressed(e, buffers)
                        .and_then(|c| decode(&c))
                        .map_err(|e| format!("buffer view {i}: EXT_meshopt_compression: {e}"))
                })
                .transpose()
        })
        .collect()
}

/// Reads and checks the extension's properties.
fn compressed<'a>(extension: &'a Value, buffers: &'a [Vec<u8>]) -> Result<Compressed<'a>, String> {
    let number = |name: &str, default: Option<u64>| {
        extension
            .get(name)
            .map_or(default, Value::as_u64)
            .and_then(|n| usize::try_from(n).ok())
            .ok_or_else(|| format!("'{name}' is missing or not a whole number"))
    };
    let text = |name: &str, default: Option<&'static str>| {
        extension
            .get(name)
            .map_or(default, Value::as_str)
            .ok_or_else(|| format!("'{name}' is missing or not a string"))
    };
    let buffer = number("buffer", None)?;
    let offset = number("byteOffset", Some(0))?;
    let length = number("byteLength", None)?;
    let bytes = buffers
        .get(buffer)
        .ok_or_else(|| format!("buffer {buffer} does not exist"))?;
    let bytes = offset
        .checked_add(length)
        .and_then(|end| bytes.get(offset..end))
        .ok_or_else(|| {
            format!(
                "bytes {offset}..{} run past the end of buffer {buffer} ({} bytes)",
                offset.saturating_add(length),
                bytes.len()
            )
        })?;
    let compressed = Compressed {
        bytes,
        count: number("count", None)?,
        stride: number("byteStride", None)?,
        mode: text("mode", None)?,
        filter: text("filter", Some("NONE"))?,
    };
    let total = (compressed.count as u64).saturating_mul(compressed.stride as u64);
    if total > MAX_DECODED_BYTES {
        return Err(format!(
            "{} elements of {} bytes are more than raio decodes ({MAX_DECODED_BYTES} bytes)",
            compressed.count, compressed.stride
        ));
    }
    Ok(compressed)
}

/// Decodes one buffer view and applies its filter.
fn decode(c: &Compressed) -> Result<Vec<u8>, String> {
    let failed = |e: meshopt::Error| format!("cannot decode the {} data: {e}", c.mode);
    let mut bytes = match (c.mode, c.stride) {
        ("ATTRIBUTES", _) => vertices(c.bytes, c.count, c.stride).map_err(failed)?,
        ("TRIANGLES", _) if !c.count.is_multiple_of(3) => {
            return Err(format!("{} indices do not make whole triangles", c.count));
        }
        ("TRIANGLES", 2) => flatten(
            meshopt::decode_index_buffer::<u16>(c.bytes, c.count),
            u16::to_le_bytes,
        )
        .map_err(failed)?,
        ("TRIANGLES", 4) => flatten(
            meshopt::decode_index_buffer::<u32>(c.bytes, c.count),
            u32::to_le_bytes,
        )
        .map_err(failed)?,
        ("INDICES", 2) => flatten(
            meshopt::decode_index_sequence::<u16>(c.bytes, c.count),
            u16::to_le_bytes,
        )
        .map_err(failed)?,
        ("INDICES", 4) => flatten(
            meshopt::decode_index_sequence::<u32>(c.bytes, c.count),
            u32::to_le_bytes,
        )
        .map_err(failed)?,
        ("TRIANGLES" | "INDICES", stride) => {
            return Err(format!("byteStride {stride} for indices (2 or 4 expected)"));
        }
        (mode, _) => return Err(format!("unknown mode '{mode}'")),
    };
    filter(&mut bytes, c.filter, c.stride)?;
    Ok(bytes)
}

/// Decoded indices as little-endian bytes.
fn flatten<T: Copy, const N: usize>(
    decoded: meshopt::Result<Vec<T>>,
    to_bytes: fn(T) -> [u8; N],
) -> meshopt::Result<Vec<u8>> {
    decoded.map(|v| v.into_iter().flat_map(to_bytes).collect())
}

/// Decodes `count` vertices of `stride` bytes (a multiple of 4, at most 256).
fn vertices(encoded: &[u8], count: usize, stride: usize) -> meshopt::Result<Vec<u8>> {
    fn decode<const N: usize>(encoded: &[u8], count: usize) -> meshopt::Result<Vec<u8>> {
        let decoded = meshopt::decode_vertex_buffer::<Vertex<N>>(encoded, count)?;
        Ok(decoded.into_iter().flat_map(|v| v.0).collect())
    }
    macro_rules! by_stride {
        ($($n:literal)*) => {
            match stride {
                $($n => decode::<$n>(encoded, count),)*
                _ => Err(meshopt::Error::Config(format!(
                    "byteStride {stride} is not a multiple of 4 from 4 to 256"
                ))),
            }
        };
    }
    by_stride!(4 8 12 16 20 24 28 32 36 40 44 48 52 56 60 64 68 72 76 80 84 88 92 96 100 104 108
        112 116 120 124 128 132 136 140 144 148 152 156 160 164 168 172 176 180 184 188 192 196
        200 204 208 212 216 220 224 228 232 236 240 244 248 252 256)
}

/// Applies the decoding filter `name` to vertices of `stride` bytes, in place.
fn filter(bytes: &mut [u8], name: &str, stride: usize) -> Result<(), String> {
    match (name, stride) {
        ("NONE", _) => {}
        ("OCTAHEDRAL", 4) => in_place(
            bytes,
            |c: &mut [[i8; 4]]| meshopt::decode_filter_oct(c),
            i8::from_le_bytes,
            i8::to_le_bytes,
        ),
        ("OCTAHEDRAL", 8) => in_place(
            bytes,
            |c: &mut [[i16; 4]]| meshopt::decode_filter_oct(c),
            i16::from_le_bytes,
            i16::to_le_bytes,
        ),
        ("QUATERNION", 8) => in_place(
            bytes,
            meshopt::decode_filter_quat,
            i16::from_le_bytes,
            i16::to_le_bytes,
        ),
        ("COLOR", 4) => in_place(
            bytes,
            |c: &mut [[u8; 4]]| meshopt::decode_filter_color(c),
            u8::from_le_bytes,
            u8::to_le_bytes,
        ),
        ("COLOR", 8) => in_place(
            bytes,
            |c: &mut [[u16; 4]]| meshopt::decode_filter_color(c),
            u16::from_le_bytes,
            u16::to_le_bytes,
        ),
        ("EXPONENTIAL", s) if s.is_multiple_of(4) => {
            // Each 32-bit component is decoded on its own.
            let mut words: Vec<[u32; 1]> = bytes
                .chunks_exact(4)
                .map(|w| match *w {
                    [a, b, c, d] => [u32::from_le_bytes([a, b, c, d])],
                    _ => [0],
                })
                .collect();
            meshopt::decode_filter_exp(&mut words);
            for (out, [w]) in bytes.chunks_exact_mut(4).zip(words) {
                out.copy_from_slice(&w.to_le_bytes());
            }
        }
        (name, stride) => {
            return Err(format!(
                "filter '{name}' cannot apply to a byteStride of {stride}"
            ));
        }
    }
    Ok(())
}

/// Runs `f` on the bytes as groups of four `T`, then writes them back.
fn in_place<T: Copy + Default, const B: usize>(
    bytes: &mut [u8],
    f: impl FnOnce(&mut [[T; 4]]),
    from: fn([u8; B]) -> T,
    to: fn(T) -> [u8; B],
) {
    let mut groups: Vec<[T; 4]> = bytes
        .chunks_exact(4 * B)
        .map(|g| {
            std::array::from_fn(|k| {
                from(std::array::from_fn(|b| {
                    g.get(k * B + b).copied().unwrap_or(0)
                }))
            })
        })
        .collect();
    f(&mut groups);
    for (out, group) in bytes.chunks_exact_mut(4 * B).zip(groups) {
        for (o, v) in out.chunks_exact_mut(B).zip(group) {
            o.copy_from_slice(&to(v));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn attempt(
        bytes: &[u8],
        count: usize,
        stride: usize,
        mode: &str,
        filter: &str,
    ) -> Result<Vec<u8>, String> {
        decode(&Compressed {
            bytes,
            count,
            stride,
            mode,
            filter,
        })
    }

    #[test]
    fn hostile_views_are_errors_not_aborts() {
        let garbage = [0xA0, 1, 2, 3, 4, 5, 6, 7];
        assert!(attempt(&garbage, 10, 3, "ATTRIBUTES", "NONE").is_err());
        assert!(attempt(&garbage, 10, 12, "ATTRIBUTES", "NONE").is_err());
        assert!(attempt(&garbage, 4, 2, "TRIANGLES", "NONE").is_err());
        assert!(attempt(&garbage, 3, 3, "INDICES", "NONE").is_err());
        assert!(attempt(&garbage, 3, 4, "SPHERES", "NONE").is_err());
        assert!(attempt(&[], 0, 12, "ATTRIBUTES", "OCTAHEDRAL").is_err());
    }

    #[test]
    fn encoded_vertices_decode_to_the_same_bytes() {
        let vertices: Vec<Vertex<12>> = (0..50u8)
            .map(|i| {
                Vertex(std::array::from_fn(|k| {
                    i.wrapping_mul(7).wrapping_add(k as u8)
                }))
            })
            .collect();
        let encoded = meshopt::encode_vertex_buffer(&vertices).unwrap();
        let decoded = attempt(&encoded, 50, 12, "ATTRIBUTES", "NONE").unwrap();
        let expected: Vec<u8> = vertices.iter().flat_map(|v| v.0).collect();
        assert_eq!(decoded, expected);
    }
}

//! Buffer bytes: the GLB BIN chunk, data: URIs and external .bin files, checked against byteLength; meshopt-compressed views decoded.

use std::path::Path;

use gltf::json;

/// The document's binary data: every buffer's bytes, and the decoded compressed views.
pub struct Buffers {
    /// Buffer bytes by buffer index, each exactly `byteLength` long (empty for a fallback buffer
    /// of EXT_meshopt_compression, which holds no data).
    data: Vec<Vec<u8>>,
    /// The decoded bytes of each buffer view compressed with EXT_meshopt_compression.
    decoded: Vec<Option<Vec<u8>>>,
}

/// Whether a buffer is EXT_meshopt_compression's fallback: its bytes come from decoding.
fn is_fallback(buffer: &json::Buffer) -> bool {
    buffer
        .extensions
        .as_ref()
        .and_then(|e| e.others.get("EXT_meshopt_compression"))
        .and_then(|e| e.get("fallback"))
        .and_then(serde_json::Value::as_bool)
        .unwrap_or(false)
}

/// Loads every buffer of the document, each cut to exactly its `byteLength`.
///
/// A buffer without a uri is the GLB BIN chunk (only buffer 0 may be); a buffer shorter than its
/// `byteLength` is an error.
pub fn load(root: &json::Root, dir: &Path, bin: Option<&[u8]>) -> Result<Buffers, String> {
    let mut buffers = Vec::with_capacity(root.buffers.len());
    for (i, buffer) in root.buffers.iter().enumerate() {
        let declared = buffer.byte_length.0;
        if buffer.uri.is_none() && is_fallback(buffer) {
            buffers.push(Vec::new());
            continue;
        }
        let mut data = match (&buffer.uri, bin) {
            (Some(uri), _) => super::uri::load(dir, uri).map_err(|e| format!("buffer {i}: {e}"))?,
            (None, Some(bin)) if i == 0 => bin.to_vec(),
            (None, Some(_)) => {
                return Err(format!(
                    "buffer {i} has no uri; only buffer 0 can be the GLB BIN chunk"
                ));
            }
            (None, None) => {
                return Err(format!(
                    "buffer {i} has no uri and the file has no GLB BIN chunk"
                ));
            }
        };
        if (data.len() as u64) < declared {
            return Err(format!(
                "buffer {i} has {} bytes but its byteLength is {declared} (truncated?)",
                data.len()
            ));
        }
        // Shorter than the data, so it fits in usize.
        data.truncate(declared as usize);
        buffers.push(data);
    }
    let decoded = super::meshopt::decode_views(root, &buffers)?;
    Ok(Buffers {
        data: buffers,
        decoded,
    })
}

impl Buffers {
    /// Appends a buffer the loader made itself (decoded data), as the next buffer index.
    pub fn push(&mut self, bytes: Vec<u8>) {
        self.data.push(bytes);
    }

    /// The bytes of buffer view `index`: decoded when it is compressed, else bounds-checked
    /// against its buffer.
    pub fn view<'a>(&'a self, root: &json::Root, index: usize) -> Result<&'a [u8], String> {
        match self.decoded.get(index) {
            Some(Some(decoded)) => Ok(decoded),
            _ => view_bytes(root, &self.data, index),
        }
    }
}

/// The bytes of buffer view `index`, bounds-checked against its buffer.
fn view_bytes<'a>(
    root: &json::Root,
    buffers: &'a [Vec<u8>],
    index: usize,
) -> Result<&'a [u8], String> {
    let view = root
        .buffer_views
        .get(index)
        .ok_or_else(|| format!("buffer view {index} does not exist"))?;
    let buffer_index = view.buffer.value();
    let buffer = buffers.get(buffer_index).ok_or_else(|| {
        format!("buffer view {index} uses buffer {buffer_index}, which does not exist")
    })?;
    let offset = view.byte_offset.map_or(0, |o| o.0);
    let length = view.byte_length.0;
    let end = offset.checked_add(length);
    let bytes = end.and_then(|end| {
        let start = usize::try_from(offset).ok()?;
        let end = usize::try_from(end).ok()?;
        buffer.get(start..end)
    });
    bytes.ok_or_else(|| {
        format!(
            "buffer view {index} (bytes {offset}..{} of buffer {buffer_index}) runs past the end \
             of the buffer ({} bytes)",
            offset.saturating_add(length),
            buffer.len()
        )
    })
}

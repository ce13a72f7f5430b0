//! Buffer bytes: the GLB BIN chunk, data: URIs and external .bin files, checked against byteLength.

use std::path::Path;

use gltf::json;

/// The document's binary data: every buffer's bytes.
pub struct Buffers {
    /// Buffer bytes by buffer index, each exactly `byteLength` long.
    data: Vec<Vec<u8>>,
}

/// Loads every buffer of the document, each cut to exactly its `byteLength`.
///
/// A buffer without a uri is the GLB BIN chunk (only buffer 0 may be); a buffer shorter than its
/// `byteLength` is an error.
pub fn load(root: &json::Root, dir: &Path, bin: Option<&[u8]>) -> Result<Buffers, String> {
    let mut buffers = Vec::with_capacity(root.buffers.len());
    for (i, buffer) in root.buffers.iter().enumerate() {
        let declared = buffer.byte_length.0;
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
    Ok(Buffers { data: buffers })
}

impl Buffers {
    /// The bytes of buffer view `index`, bounds-checked against its buffer.
    pub fn view<'a>(&'a self, root: &json::Root, index: usize) -> Result<&'a [u8], String> {
        view_bytes(root, &self.data, index)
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

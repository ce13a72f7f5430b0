//! The binary glTF container (GLB): a 12-byte header, a JSON chunk and an optional BIN chunk.
//!
//! Parsed here rather than with `gltf::Glb::from_slice`, which panics in debug builds on a header
//! length below 12; every length is checked against the file before it is used.

const MAGIC: &[u8; 4] = b"glTF";
const HEADER_LEN: usize = 12;
const CHUNK_HEADER_LEN: usize = 8;
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The chunks of a GLB file, borrowed from its bytes.
#[derive(Debug)]
pub struct Glb<'a> {
    /// The JSON chunk's data.
    pub json: &'a [u8],
    /// The BIN chunk's data, when there is one.
    pub bin: Option<&'a [u8]>,
}

/// The little-endian u32 at `at`, if the bytes are there.
fn u32_at(data: &[u8], at: usize) -> Option<u32> {
    match *data.get(at..at.checked_add(4)?)? {
        [a, b, c, d] => Some(u32::from_le_bytes([a, b, c, d])),
        _ => None,
    }
}

/// Splits a GLB file into its chunks, checking the magic, the version and every length.
pub fn parse(data: &[u8]) -> Result<Glb<'_>, String> {
    if data.is_empty() {
        return Err("the file is empty (expected a GLB header)".to_string());
    }
    if data.len() < HEADER_LEN {
        return Err(format!(
            "the file is {} bytes long, too short for the 12-byte GLB header (truncated?)",
            data.len()
        ));
    }
    if data.get(..4) != Some(MAGIC.as_slice()) {
        return Err("not a GLB file: it does not start with the magic 'glTF'".to_string());
    }
    let version = u32_at(data, 4).unwrap_or(0);
    if version != 2 {
        return Err(format!(
            "GLB container version {version} is not supported (only version 2)"
        ));
    }
    let length = u32_at(data, 8).unwrap_or(0) as usize;
    if length < HEADER_LEN {
        return Err(format!(
            "the GLB header's length field is {length}, smaller than the 12-byte header itself"
        ));
    }
    let Some(data) = data.get(..length) else {
        return Err(format!(
            "the GLB header says the file is {length} bytes long but it has only {} (truncated?)",
            data.len()
        ));
    };

    let mut json = None;
    let mut bin = None;
    let mut at = HEADER_LEN;
    let mut index = 0usize;
    while at < length {
        let (Some(chunk_len), Some(kind)) = (u32_at(data, at), u32_at(data, at + 4)) else {
            return Err(format!(
                "GLB chunk {index} at byte {at}: its 8-byte header runs past the end of the file \
                 (truncated?)"
            ));
        };
        let start = at + CHUNK_HEADER_LEN;
        let chunk = start
            .checked_add(chunk_len as usize)
            .and_then(|end| data.get(start..end));
        let Some(chunk) = chunk else {
            return Err(format!(
                "GLB chunk {index} says it is {chunk_len} bytes long, but only {} bytes remain \
                 (truncated?)",
                length - start.min(length)
            ));
        };
        match (index, kind) {
            (0, CHUNK_JSON) => json = Some(chunk),
            (0, _) => {
                return Err(format!(
                    "the first GLB chunk must be JSON, but its type is 0x{kind:08X}"
                ));
            }
            (_, CHUNK_JSON) => return Err("the GLB file has a second JSON chunk".to_string()),
            (_, CHUNK_BIN) if bin.is_none() => bin = Some(chunk),
            (_, CHUNK_BIN) => return Err("the GLB file has more than one BIN chunk".to_string()),
            // Unknown chunk types are skipped, as the specification asks.
            _ => {}
        }
        at = start + chunk.len();
        index += 1;
    }
    match json {
        Some(json) => Ok(Glb { json, bin }),
        None => Err("the GLB file has no JSON chunk".to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn glb(json: &[u8], bin: Option<&[u8]>) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&0u32.to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
        out.extend_from_slice(json);
        if let Some(bin) = bin {
            out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
            out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
            out.extend_from_slice(bin);
        }
        let len = out.len() as u32;
        out[8..12].copy_from_slice(&len.to_le_bytes());
        out
    }

    #[test]
    fn splits_chunks() {
        let data = glb(b"{}  ", Some(&[1, 2, 3, 4]));
        let g = parse(&data).unwrap();
        assert_eq!(g.json, b"{}  ");
        assert_eq!(g.bin, Some([1u8, 2, 3, 4].as_slice()));
    }

    #[test]
    fn rejects_bad_headers_without_panicking() {
        let good = glb(b"{}  ", Some(&[0; 8]));
        for cut in 0..good.len() {
            assert!(parse(&good[..cut]).is_err(), "cut at {cut}");
        }
        for bad_len in [0u32, 8, 11, u32::MAX] {
            let mut data = good.clone();
            data[8..12].copy_from_slice(&bad_len.to_le_bytes());
            assert!(parse(&data).is_err());
        }
        let mut data = good.clone();
        data[12..16].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!(parse(&data).unwrap_err().contains("truncated"));
        let mut data = good;
        data[4] = 1;
        assert!(parse(&data).unwrap_err().contains("version"));
    }
}

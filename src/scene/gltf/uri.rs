//! glTF URIs: data: URIs decoded in memory, relative file references resolved inside the scene's folder.
//!
//! A file reference must be a relative path (percent-decoded) without `..` components; absolute
//! paths and every scheme other than `data:` are refused, so a scene cannot read files outside its
//! folder (symbolic links inside the folder are followed, as the user put them there).

use std::path::{Component, Path, PathBuf};

use base64::Engine as _;
use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};
use gltf::json;

/// Longest URI quoted in full in a message.
const SHOWN_LEN: usize = 80;

/// Where a URI's bytes are.
#[derive(Debug, PartialEq)]
pub enum Source {
    /// A data: URI: the bytes are in the URI itself.
    Data,
    /// A file, relative to the scene's folder.
    File(PathBuf),
}

/// The URI as quoted in messages: data: URIs and very long URIs are cut short.
pub fn shown(uri: &str) -> String {
    if is_data(uri) {
        let header = uri.split(',').next().unwrap_or(uri);
        let header: String = header.chars().take(SHOWN_LEN).collect();
        format!("{header},…")
    } else if uri.chars().count() > SHOWN_LEN {
        format!("{}…", uri.chars().take(SHOWN_LEN).collect::<String>())
    } else {
        uri.to_string()
    }
}

fn is_data(uri: &str) -> bool {
    uri.get(..5)
        .is_some_and(|s| s.eq_ignore_ascii_case("data:"))
}

/// The URI's scheme (RFC 3986: a letter, then letters, digits, `+`, `-` or `.`, then `:`).
fn scheme(uri: &str) -> Option<&str> {
    let colon = uri.find(':')?;
    let candidate = &uri[..colon];
    let mut chars = candidate.chars();
    let first = chars.next()?;
    (first.is_ascii_alphabetic() && chars.all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c)))
        .then_some(candidate)
}

/// Decodes `%XX` escapes; a `%` not followed by two hex digits is kept as it is.
fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while let Some(&b) = bytes.get(i) {
        let hex = |at: usize| bytes.get(at).and_then(|&c| (c as char).to_digit(16));
        match (b, hex(i + 1), hex(i + 2)) {
            (b'%', Some(hi), Some(lo)) => {
                out.push((hi * 16 + lo) as u8);
                i += 3;
            }
            _ => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).map_err(|_| "its percent-escapes do not decode to UTF-8".to_string())
}

/// Classifies a URI, refusing anything that could reach outside the scene's folder.
pub fn classify(uri: &str) -> Result<Source, String> {
    if is_data(uri) {
        return Ok(Source::Data);
    }
    let quoted = shown(uri);
    if let Some(scheme) = scheme(uri) {
        if scheme.len() == 1 {
            return Err(format!(
                "the uri '{quoted}' is an absolute path; only paths relative to the scene's \
                 folder are allowed"
            ));
        }
        return Err(format!(
            "the uri '{quoted}' uses the scheme '{scheme}:'; only data: URIs and paths relative \
             to the scene's folder are allowed"
        ));
    }
    let decoded = percent_decode(uri).map_err(|e| format!("the uri '{quoted}': {e}"))?;
    if decoded.trim().is_empty() {
        return Err("a uri is empty".to_string());
    }
    if decoded.contains('\0') {
        return Err(format!("the uri '{quoted}' contains a NUL character"));
    }
    if decoded.starts_with('/') || decoded.starts_with('\\') || Path::new(&decoded).is_absolute() {
        return Err(format!(
            "the uri '{quoted}' is an absolute path; only paths relative to the scene's folder \
             are allowed"
        ));
    }
    let mut relative = PathBuf::new();
    for part in decoded.split(['/', '\\']) {
        match part {
            "" | "." => {}
            ".." => {
                return Err(format!(
                    "the uri '{quoted}' leaves the scene's folder ('..' is not allowed)"
                ));
            }
            _ => {
                // A Windows drive or root inside a component would make the join absolute.
                if Path::new(part)
                    .components()
                    .any(|c| !matches!(c, Component::Normal(_)))
                {
                    return Err(format!("the uri '{quoted}' is not a plain relative path"));
                }
                relative.push(part);
            }
        }
    }
    if relative.as_os_str().is_empty() {
        return Err(format!("the uri '{quoted}' names no file"));
    }
    Ok(Source::File(relative))
}

/// Decodes a data: URI (`data:[<media type>][;base64],<data>`).
fn decode_data(uri: &str) -> Result<Vec<u8>, String> {
    let Some((header, payload)) = uri.split_once(',') else {
        return Err(format!(
            "the data: URI '{}' has no ',' before its data",
            shown(uri)
        ));
    };
    let is_base64 = header
        .rsplit(';')
        .next()
        .is_some_and(|p| p.eq_ignore_ascii_case("base64"));
    if is_base64 {
        let engine = GeneralPurpose::new(
            &base64::alphabet::STANDARD,
            GeneralPurposeConfig::new().with_decode_padding_mode(DecodePaddingMode::Indifferent),
        );
        engine
            .decode(payload.trim_end())
            .map_err(|e| format!("the data: URI '{}' is not valid base64: {e}", shown(uri)))
    } else {
        percent_decode(payload)
            .map(String::into_bytes)
            .map_err(|e| format!("the data: URI '{}': {e}", shown(uri)))
    }
}

/// The bytes a URI refers to: decoded from a data: URI, or read from a file in `dir`.
pub fn load(dir: &Path, uri: &str) -> Result<Vec<u8>, String> {
    match classify(uri)? {
        Source::Data => decode_data(uri),
        Source::File(relative) => {
            let full = dir.join(&relative);
            std::fs::read(&full)
                .map_err(|e| format!("cannot read '{}' ({}): {e}", shown(uri), full.display()))
        }
    }
}

/// Checks every buffer and image URI before anything is read, so that a file that points outside
/// its folder is refused even where the reference is unused.
pub fn check_all(root: &json::Root) -> Result<(), String> {
    for (i, buffer) in root.buffers.iter().enumerate() {
        if let Some(uri) = &buffer.uri {
            classify(uri).map_err(|e| format!("buffer {i}: {e}"))?;
        }
    }
    for (i, image) in root.images.iter().enumerate() {
        if let Some(uri) = &image.uri {
            classify(uri).map_err(|e| format!("image {i}: {e}"))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths_are_decoded() {
        assert_eq!(
            classify("textures/My%20Image.png"),
            Ok(Source::File(PathBuf::from("textures/My Image.png")))
        );
        assert_eq!(
            classify("./a.bin"),
            Ok(Source::File(PathBuf::from("a.bin")))
        );
        assert_eq!(
            classify("data:application/octet-stream;base64,AAAA"),
            Ok(Source::Data)
        );
    }

    #[test]
    fn escapes_are_refused() {
        for bad in [
            "../x.bin",
            "a/../../x.bin",
            "%2e%2e/x.bin",
            "..%2Fx.bin",
            "/etc/passwd",
            "%2Fetc/passwd",
            "\\\\server\\share\\x.bin",
            "C:/x.bin",
            "file:///etc/passwd",
            "http://example.com/x.bin",
            "",
        ] {
            assert!(classify(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn data_uris_decode() {
        assert_eq!(decode_data("data:;base64,AQID").unwrap(), vec![1, 2, 3]);
        assert_eq!(
            decode_data("data:application/gltf-buffer;base64,AQI").unwrap(),
            vec![1, 2]
        );
        assert_eq!(decode_data("data:,a%20b").unwrap(), b"a b".to_vec());
        assert!(decode_data("data:;base64,!!!!").is_err());
        assert!(decode_data("data:nocomma").is_err());
    }
}

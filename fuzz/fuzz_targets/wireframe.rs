//! Fuzzes the lecture's wireframe parser: any text must parse or be refused, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = raio::camera::wireframe::parse(text, std::path::Path::new("fuzz/in.txt"));
    }
});

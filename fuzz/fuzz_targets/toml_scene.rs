//! Fuzzes the TOML scene loader: any text must load or be refused with an error, never panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = raio::scene::toml::parse(text, std::path::Path::new("fuzz/in.toml"));
    }
});

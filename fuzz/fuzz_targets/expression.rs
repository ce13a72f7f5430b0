//! Fuzzes the isosurface's expression parser and its evaluators: any text must compile or be
//! refused with a column inside the text (or just past it), never panic; a compiled program
//! must evaluate at a point and over an interval without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use raio::geometry::implicit::{Interval, compile};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match compile(text) {
        Ok(program) => {
            let _ = program.at([0.5, -1.25, 2.0]);
            let i = Interval::new(-1.0, 2.0);
            let _ = program.run(i, i, Interval::new(0.0, 0.0));
        }
        Err(e) => assert!(e.column >= 1 && e.column <= text.chars().count() + 1, "{e}"),
    }
});

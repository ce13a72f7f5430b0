//! raio from Python: the native module `raio._raio` behind the `raio` package. [`mesh`] casts
//! numpy arrays of rays against a triangle mesh's BVH; [`render`] renders scene files to numpy
//! images through the library's own job set-up (the options and errors of the command line);
//! [`scene`] keeps a scene file loaded for many renders; [`arrays`] reads and checks what numpy
//! hands in. No `unsafe` here: PyO3 and rust-numpy
//! hold it.

mod arrays;
mod mesh;
mod render;
mod scene;

use pyo3::prelude::*;

#[pymodule]
fn _raio(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<mesh::Mesh>()?;
    m.add_class::<scene::Scene>()?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(render::raster, m)?)?;
    m.add_function(wrap_pyfunction!(render::compare, m)?)?;
    Ok(())
}

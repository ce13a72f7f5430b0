//! numpy arrays in, checked: any array-like of numbers becomes rows of three f32 or a face
//! list, in C or Fortran order, float32 or float64 (integers are taken as float64). Whatever is
//! wrong is a `ValueError` that names the argument and says what it got.

use glam::Vec3;
use numpy::ndarray::ArrayView2;
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// An (n, 3) float array, borrowed from numpy in the precision it came in.
pub enum Rows<'py> {
    Single(PyReadonlyArray2<'py, f32>),
    Double(PyReadonlyArray2<'py, f64>),
}

/// A view of [`Rows`] that may cross into a thread without the GIL: the flat row-major data
/// where numpy holds it so (C order), else the strided array.
#[derive(Clone, Copy)]
pub enum RowsView<'a> {
    SingleFlat(&'a [f32]),
    DoubleFlat(&'a [f64]),
    Single(ArrayView2<'a, f32>),
    Double(ArrayView2<'a, f64>),
}

impl Rows<'_> {
    pub fn view(&self) -> RowsView<'_> {
        // `to_slice` is only there for standard (C) order: Fortran order stays strided.
        match self {
            Rows::Single(a) => {
                let view = a.as_array();
                view.to_slice()
                    .map_or(RowsView::Single(view), RowsView::SingleFlat)
            }
            Rows::Double(a) => {
                let view = a.as_array();
                view.to_slice()
                    .map_or(RowsView::Double(view), RowsView::DoubleFlat)
            }
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Rows::Single(a) => a.shape()[0],
            Rows::Double(a) => a.shape()[0],
        }
    }
}

impl RowsView<'_> {
    /// Row `i` rounded to f32 (a float64 beyond f32's range becomes ±inf).
    #[inline]
    pub fn row(&self, i: usize) -> Vec3 {
        match self {
            RowsView::SingleFlat(flat) => Vec3::from_slice(&flat[3 * i..3 * i + 3]),
            RowsView::DoubleFlat(flat) => Vec3::new(
                flat[3 * i] as f32,
                flat[3 * i + 1] as f32,
                flat[3 * i + 2] as f32,
            ),
            RowsView::Single(a) => Vec3::new(a[[i, 0]], a[[i, 1]], a[[i, 2]]),
            RowsView::Double(a) => Vec3::new(a[[i, 0]] as f32, a[[i, 1]] as f32, a[[i, 2]] as f32),
        }
    }
}

/// `value` as numpy sees it (`numpy.asarray`), with its dtype's kind letter and shape.
fn as_array<'py>(
    value: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<(Bound<'py, PyAny>, String, Vec<usize>)> {
    let numpy = value.py().import("numpy")?;
    let array = numpy.call_method1("asarray", (value,)).map_err(|e| {
        PyValueError::new_err(format!("{name}: cannot be read as a numpy array ({e})"))
    })?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    let shape: Vec<usize> = array.getattr("shape")?.extract()?;
    Ok((array, kind, shape))
}

/// A shape as Python writes it: (3, 2), (9,), ().
fn python_shape(shape: &[usize]) -> String {
    let sizes: Vec<String> = shape.iter().map(usize::to_string).collect();
    match sizes.as_slice() {
        [one] => format!("({one},)"),
        _ => format!("({})", sizes.join(", ")),
    }
}

/// Checks that `shape` is (n, 3).
fn check_rows_shape(shape: &[usize], name: &str, what: &str) -> PyResult<()> {
    if shape.len() != 2 || shape[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {what} as an array of shape (n, 3), got shape {}",
            python_shape(shape)
        )));
    }
    Ok(())
}

/// `value` as (n, 3) rows of floats: float32 and float64 arrays are read as they are, integer
/// and boolean arrays as float64, anything else (strings, objects, complex) is refused.
pub fn float_rows<'py>(value: &Bound<'py, PyAny>, name: &str, what: &str) -> PyResult<Rows<'py>> {
    let (array, kind, shape) = as_array(value, name)?;
    check_rows_shape(&shape, name, what)?;
    let itemsize: usize = array.getattr("dtype")?.getattr("itemsize")?.extract()?;
    let array = match (kind.as_str(), itemsize) {
        ("f", 4) => return Ok(Rows::Single(array.extract()?)),
        ("f", 8) => return Ok(Rows::Double(array.extract()?)),
        ("f" | "i" | "u" | "b", _) => array.call_method1("astype", ("float64",))?,
        _ => {
            let dtype = array.getattr("dtype")?.str()?;
            return Err(PyValueError::new_err(format!(
                "{name}: expected numbers (float32 or float64), got dtype {dtype}"
            )));
        }
    };
    Ok(Rows::Double(array.extract()?))
}

/// The mesh's vertices: (n, 3) finite numbers (in float32, as the BVH keeps them), n ≥ 1.
pub fn vertices(value: &Bound<'_, PyAny>) -> PyResult<Vec<Vec3>> {
    let rows = float_rows(value, "vertices", "one vertex per row")?;
    let view = rows.view();
    let positions: Vec<Vec3> = (0..rows.len()).map(|i| view.row(i)).collect();
    if positions.is_empty() {
        return Err(PyValueError::new_err(
            "vertices: the mesh has no vertices (got shape (0, 3))",
        ));
    }
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "vertices: row {i} is not finite in float32 ({}, {}, {}): NaN, inf or beyond ±3.4e38",
            positions[i].x, positions[i].y, positions[i].z
        )));
    }
    Ok(positions)
}

/// The mesh's faces: (m, 3) integer indices into `vertex_count` vertices, m ≥ 1.
pub fn faces(value: &Bound<'_, PyAny>, vertex_count: usize) -> PyResult<Vec<[u32; 3]>> {
    let (array, kind, shape) = as_array(value, "faces")?;
    check_rows_shape(&shape, "faces", "three vertex indices per row")?;
    if !matches!(kind.as_str(), "i" | "u") {
        let dtype = array.getattr("dtype")?.str()?;
        return Err(PyValueError::new_err(format!(
            "faces: expected integer vertex indices, got dtype {dtype}"
        )));
    }
    if shape[0] == 0 {
        return Err(PyValueError::new_err(
            "faces: the mesh has no faces (got shape (0, 3))",
        ));
    }
    // Unsigned indices beyond i64 wrap to negative numbers here, and are refused as such.
    let array: PyReadonlyArray2<i64> = array.call_method1("astype", ("int64",))?.extract()?;
    let view = array.as_array();
    let mut faces = Vec::with_capacity(shape[0]);
    for (f, row) in view.rows().into_iter().enumerate() {
        let mut face = [0u32; 3];
        for (corner, &index) in face.iter_mut().zip(row.iter()) {
            if index < 0 || index as u64 >= vertex_count as u64 {
                return Err(PyValueError::new_err(format!(
                    "faces: row {f} uses vertex {index}, but the vertices are numbered 0 to {}",
                    vertex_count - 1
                )));
            }
            *corner = index as u32;
        }
        faces.push(face);
    }
    Ok(faces)
}

/// The rays' parameter interval: 0 ≤ t_min (a number), t_max > t_min (inf allowed).
pub fn interval(t_min: f64, t_max: f64) -> PyResult<(f32, f32)> {
    if !(t_min >= 0.0 && t_min.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "t_min: expected a finite number ≥ 0, got {t_min}"
        )));
    }
    if t_max.is_nan() || t_max <= t_min {
        return Err(PyValueError::new_err(format!(
            "t_max: expected a number above t_min = {t_min} (inf for no limit), got {t_max}"
        )));
    }
    Ok((t_min as f32, t_max as f32))
}

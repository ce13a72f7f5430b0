//! `raio.Mesh`: a triangle mesh and its BVH, and the ray queries on numpy arrays of rays —
//! closest hit, any hit, every hit, and the f64 brute-force reference — traced on the mesh's
//! thread pool with the GIL released.

use glam::Vec3;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use rayon::prelude::*;

use raio::accel::{Accel, BuildPreset};
use raio::geometry::ray::Ray;
use raio::integrator::visibility::Visibility;
use raio::measure::benchmark::CHUNK;
use raio::measure::reference::Reference;
use raio::scene::{Hit, Mesh as SceneMesh, Scene};

use crate::arrays::{self, Rows, RowsView};

/// The most worker threads a mesh's pool may have.
const MAX_THREADS: usize = 1024;

/// (t, face, barycentrics) as numpy arrays.
type HitArrays<'py> = (
    Bound<'py, PyArray1<f32>>,
    Bound<'py, PyArray1<i64>>,
    Bound<'py, PyAny>,
);

/// A triangle mesh with its BVH, ready for ray queries.
///
/// Mesh(vertices, faces, threads=0, bvh="fastest"): vertices (n, 3) numbers, faces (m, 3)
/// integer vertex indices. The BVH is built in float32 on `threads` threads (0: all cores),
/// with the GIL released; queries run on the same threads.
#[pyclass(module = "raio", frozen)]
pub struct Mesh {
    scene: Scene,
    accel: Accel,
    pool: rayon::ThreadPool,
}

/// The rays of a query as numpy handed them in, read a chunk at a time by the worker that
/// traces it (no array of every ray is ever made).
#[derive(Clone, Copy)]
struct RaySource<'a> {
    origins: RowsView<'a>,
    directions: RowsView<'a>,
    len: usize,
    interval: (f32, f32),
}

impl RaySource<'_> {
    /// Rays `first..first + count` into `out`.
    fn read(&self, first: usize, count: usize, out: &mut Vec<Ray>) {
        let (t_min, t_max) = self.interval;
        out.clear();
        out.extend((first..first + count).map(|i| Ray {
            t_min,
            t_max,
            ..Ray::new(self.origins.row(i), self.directions.row(i))
        }));
    }
}

/// Hits as flat arrays: t (inf on a miss), face (-1), barycentrics (zeros), 3 per hit.
struct FlatHits {
    t: Vec<f32>,
    face: Vec<i64>,
    bary: Vec<f32>,
}

/// Where closest hits are written: t, face and 3 barycentrics per ray.
struct HitSlices<'a> {
    t: &'a mut [f32],
    face: &'a mut [i64],
    bary: &'a mut [f32],
}

/// Writes `found` into the slices of its rays (every slot: a miss is inf, -1 and zeros).
fn write_hits(found: &[Option<Hit>], t: &mut [f32], face: &mut [i64], bary: &mut [f32]) {
    for (k, hit) in found.iter().enumerate() {
        let (tk, fk, bk) = match hit {
            Some(hit) => (hit.t, i64::from(hit.prim), hit.bary),
            None => (f32::INFINITY, -1, [0.0; 3]),
        };
        t[k] = tk;
        face[k] = fk;
        bary[3 * k..3 * k + 3].copy_from_slice(&bk);
    }
}

/// Reads and checks origins and directions (same length) and the interval.
fn read_rays<'py>(
    origins: &Bound<'py, PyAny>,
    directions: &Bound<'py, PyAny>,
    interval: (f64, f64),
) -> PyResult<(Rows<'py>, Rows<'py>, (f32, f32))> {
    let interval = arrays::interval(interval.0, interval.1)?;
    let o = arrays::float_rows(origins, "origins", "one ray origin per row")?;
    let d = arrays::float_rows(directions, "directions", "one ray direction per row")?;
    if o.len() != d.len() {
        return Err(PyValueError::new_err(format!(
            "directions: {} rows for {} origins (one direction per origin)",
            d.len(),
            o.len()
        )));
    }
    Ok((o, d, interval))
}

impl Mesh {
    /// The mesh as a scene: one mesh of the default material, no lights.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Reads origins and directions ([`read_rays`]) and hands them to `trace` with the GIL
    /// released.
    fn with_rays<T: Send>(
        &self,
        py: Python<'_>,
        origins: &Bound<'_, PyAny>,
        directions: &Bound<'_, PyAny>,
        interval: (f64, f64),
        trace: impl FnOnce(&Mesh, RaySource) -> T + Send,
    ) -> PyResult<T> {
        let (o, d, interval) = read_rays(origins, directions, interval)?;
        Ok(self.trace_rays(py, (&o, &d, interval), trace))
    }

    /// Hands the rays read by [`read_rays`] to `trace` with the GIL released.
    fn trace_rays<T: Send>(
        &self,
        py: Python<'_>,
        (o, d, interval): (&Rows, &Rows, (f32, f32)),
        trace: impl FnOnce(&Mesh, RaySource) -> T + Send,
    ) -> T {
        let source = RaySource {
            origins: o.view(),
            directions: d.view(),
            len: o.len(),
            interval,
        };
        py.detach(|| trace(self, source))
    }

    /// `answer` for every ray into `out`, in parallel chunks of consecutive rays on the
    /// mesh's pool (as `raio bench rays` hands them out, so camera rows stay together as
    /// packets).
    fn per_ray<T: Send>(
        &self,
        rays: RaySource,
        out: &mut [T],
        answer: impl Fn(&[Ray], &mut [T]) + Sync,
    ) {
        self.pool.install(|| {
            out.par_chunks_mut(CHUNK)
                .enumerate()
                .for_each_init(Vec::new, |chunk, (c, out)| {
                    rays.read(c * CHUNK, out.len(), chunk);
                    answer(chunk, out);
                });
        });
    }

    /// The closest hit of every ray by `answer` (the BVH's or the reference's), written
    /// chunk by chunk into `out` by the pool's workers (which also fault its fresh pages in).
    fn closest(
        &self,
        rays: RaySource,
        out: HitSlices,
        answer: impl Fn(&[Ray], &mut [Option<Hit>]) + Sync,
    ) {
        let chunks = out
            .t
            .par_chunks_mut(CHUNK)
            .zip(out.face.par_chunks_mut(CHUNK))
            .zip(out.bary.par_chunks_mut(3 * CHUNK));
        self.pool.install(|| {
            chunks.enumerate().for_each_init(
                || (Vec::new(), Vec::new()),
                |(chunk, found), (c, ((t, face), bary))| {
                    rays.read(c * CHUNK, t.len(), chunk);
                    found.clear();
                    found.resize(t.len(), None);
                    answer(chunk, found);
                    write_hits(found, t, face, bary);
                },
            );
        });
    }

    /// The closest hit of every ray by `answer`, into new numpy arrays (numpy's zeroed
    /// memory, so that the pages are first touched by the workers that write them, in
    /// parallel).
    fn closest_arrays<'py>(
        &self,
        py: Python<'py>,
        (origins, directions): (&Bound<'py, PyAny>, &Bound<'py, PyAny>),
        interval: (f64, f64),
        answer: impl Fn(&Mesh, &[Ray], &mut [Option<Hit>]) + Sync + Send,
    ) -> PyResult<HitArrays<'py>> {
        let (o, d, interval) = read_rays(origins, directions, interval)?;
        let n = o.len();
        let t = PyArray1::<f32>::zeros(py, n, false);
        let face = PyArray1::<i64>::zeros(py, n, false);
        let bary = PyArray2::<f32>::zeros(py, [n, 3], false);
        {
            let (mut t_rw, mut face_rw, mut bary_rw) =
                (t.readwrite(), face.readwrite(), bary.readwrite());
            let out = HitSlices {
                t: t_rw.as_slice_mut()?,
                face: face_rw.as_slice_mut()?,
                bary: bary_rw.as_slice_mut()?,
            };
            self.trace_rays(py, (&o, &d, interval), |mesh, rays| {
                mesh.closest(rays, out, |r, h| answer(mesh, r, h));
            });
        }
        Ok((t, face, bary.into_any()))
    }
}

/// (t, face, barycentrics) as numpy arrays, barycentrics (n, 3).
fn hit_arrays<'py>(py: Python<'py>, hits: FlatHits) -> PyResult<HitArrays<'py>> {
    let n = hits.t.len();
    let bary = PyArray1::from_vec(py, hits.bary).reshape([n, 3])?;
    Ok((
        PyArray1::from_vec(py, hits.t),
        PyArray1::from_vec(py, hits.face),
        bary.into_any(),
    ))
}

#[pymethods]
impl Mesh {
    #[new]
    #[pyo3(signature = (vertices, faces, threads = 0, bvh = "fastest"))]
    fn new(
        py: Python<'_>,
        vertices: &Bound<'_, PyAny>,
        faces: &Bound<'_, PyAny>,
        threads: usize,
        bvh: &str,
    ) -> PyResult<Mesh> {
        let preset = BuildPreset::from_name(bvh).ok_or_else(|| {
            PyValueError::new_err(format!(
                "bvh: '{bvh}' is not a preset (fastest, very-fast, fast, medium, slow, very-slow)"
            ))
        })?;
        if threads > MAX_THREADS {
            return Err(PyValueError::new_err(format!(
                "threads: expected 0 (one per core) to {MAX_THREADS}, got {threads}"
            )));
        }
        let positions = arrays::vertices(vertices)?;
        let triangles = arrays::faces(faces, positions.len())?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start {threads} threads: {e}")))?;
        let scene = Scene {
            meshes: vec![SceneMesh {
                name: "mesh".into(),
                positions,
                triangles,
                ..SceneMesh::default()
            }],
            materials: vec![Default::default()],
            ..Scene::default()
        };
        let accel = py.detach(|| pool.install(|| Accel::build(&scene, preset)));
        Ok(Mesh { scene, accel, pool })
    }

    /// Number of vertices.
    #[getter]
    fn vertex_count(&self) -> usize {
        self.scene.meshes[0].positions.len()
    }

    /// Number of faces.
    #[getter]
    fn face_count(&self) -> usize {
        self.scene.meshes[0].triangles.len()
    }

    /// Worker threads of the queries.
    #[getter]
    fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    /// Seconds the BVH build took.
    #[getter]
    fn build_seconds(&self) -> f64 {
        self.accel.build_time().as_secs_f64()
    }

    /// intersect(origins, directions, t_min=0, t_max=inf) -> (t, face, barycentrics)
    ///
    /// The closest hit of each ray R(t) = origin + t·direction with t in (t_min, t_max), t in
    /// units of the direction's length: t (k,) float32, inf on a miss; face (k,) int64, -1 on a
    /// miss; barycentrics (k, 3) float32, the weights of the face's three vertices. Equal-t hits
    /// go to the lower face id. A ray with a NaN or infinite component or a zero direction
    /// misses.
    #[pyo3(signature = (origins, directions, t_min = 0.0, t_max = f64::INFINITY))]
    fn intersect<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        t_min: f64,
        t_max: f64,
    ) -> PyResult<HitArrays<'py>> {
        self.closest_arrays(py, (origins, directions), (t_min, t_max), |mesh, r, h| {
            mesh.accel.intersect_stream(r, h)
        })
    }

    /// occluded(origins, directions, t_min=0, t_max=inf) -> (k,) bool
    ///
    /// True where anything lies on the ray in (t_min, t_max) (shadow rays); invalid rays give
    /// False.
    #[pyo3(signature = (origins, directions, t_min = 0.0, t_max = f64::INFINITY))]
    fn occluded<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        t_min: f64,
        t_max: f64,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let blocked = self.with_rays(py, origins, directions, (t_min, t_max), |mesh, rays| {
            let mut blocked = vec![false; rays.len];
            mesh.per_ray(rays, &mut blocked, |r, b| mesh.accel.occluded_batch(r, b));
            blocked
        })?;
        Ok(PyArray1::from_vec(py, blocked))
    }

    /// intersect_all(origins, directions, t_min=0, t_max=inf) -> (ray, face, t, barycentrics)
    ///
    /// Every hit of every ray, as flat arrays ordered by ray, then by t (then face): ray and
    /// face int64, t float32, barycentrics (n, 3) float32. A ray through an edge that two faces
    /// share meets both, at the same t.
    #[pyo3(signature = (origins, directions, t_min = 0.0, t_max = f64::INFINITY))]
    fn intersect_all<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        t_min: f64,
        t_max: f64,
    ) -> PyResult<(Bound<'py, PyArray1<i64>>, HitArrays<'py>)> {
        let lists = self.with_rays(py, origins, directions, (t_min, t_max), |mesh, rays| {
            let mut lists = vec![Vec::new(); rays.len];
            mesh.per_ray(rays, &mut lists, |r, lists| {
                for (ray, list) in r.iter().zip(lists.iter_mut()) {
                    mesh.accel.intersect_all(ray, list);
                }
            });
            lists
        })?;
        let ray: Vec<i64> = lists
            .iter()
            .enumerate()
            .flat_map(|(i, list)| std::iter::repeat_n(i as i64, list.len()))
            .collect();
        let every = lists.into_iter().flatten();
        let hits = FlatHits {
            t: every.clone().map(|h| h.t).collect(),
            face: every.clone().map(|h| i64::from(h.prim)).collect(),
            bary: every.flat_map(|h| h.bary).collect(),
        };
        let (t, face, bary) = hit_arrays(py, hits)?;
        Ok((PyArray1::from_vec(py, ray), (t, face, bary)))
    }

    /// intersect_reference(origins, directions, t_min=0, t_max=inf) -> (t, face, barycentrics)
    ///
    /// `intersect` answered by raio's f64 reference instead of the BVH: every face tested in
    /// double precision on the rays as float32 holds them, t and barycentrics rounded to float32
    /// at the end (slow: for checking).
    #[pyo3(signature = (origins, directions, t_min = 0.0, t_max = f64::INFINITY))]
    fn intersect_reference<'py>(
        &self,
        py: Python<'py>,
        origins: &Bound<'py, PyAny>,
        directions: &Bound<'py, PyAny>,
        t_min: f64,
        t_max: f64,
    ) -> PyResult<HitArrays<'py>> {
        let reference = Reference::new(&self.scene);
        self.closest_arrays(py, (origins, directions), (t_min, t_max), |_, r, h| {
            for (ray, hit) in r.iter().zip(h.iter_mut()) {
                *hit = reference.intersect(ray);
            }
        })
    }

    fn __repr__(&self) -> String {
        let b = self.scene.bounds();
        let (lo, hi): (Vec3, Vec3) = (b.min, b.max);
        format!(
            "raio.Mesh({} vertices, {} faces, bounds {:?} to {:?}, {} threads)",
            self.vertex_count(),
            self.face_count(),
            lo.to_array(),
            hi.to_array(),
            self.threads()
        )
    }
}

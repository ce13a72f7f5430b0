//! `raio.Scene`: a scene file read and decoded once, to be rendered, rasterized and compared
//! again and again without reading it again (a glTF file is re-posed, not re-read, when another
//! `time` is asked for), and the scene argument of `render`, `raster` and `compare`, which takes
//! a path, a `raio.Scene` or a `raio.Mesh`.

use std::path::PathBuf;
use std::sync::{Mutex, PoisonError};

use pyo3::exceptions::{PyFileNotFoundError, PyTypeError, PyValueError};
use pyo3::prelude::*;

use raio::scene::gltf::add_default_light;
use raio::scene::{Posed, Scene as LoadedScene};

use crate::mesh::Mesh;

/// What a glTF scene is posed and dressed with: a time (`None`: the rest pose), the animation
/// that plays (`None`: all of them) and the material variant shown (`None`: the file's default
/// materials).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Pose {
    /// Seconds into the animations.
    pub time: Option<f32>,
    /// The animation that plays, by name or index.
    pub animation: Option<String>,
    /// The KHR_materials_variants variant, by name or index.
    pub variant: Option<String>,
}

/// What `Posed` holds and the scene it gave last, with its pose.
struct Posing {
    file: Posed,
    scene: LoadedScene,
    /// What the scene was posed with.
    pose: Pose,
    /// The warnings given so far: a pose repeats the file's, which are not given again.
    warned: Vec<String>,
}

/// A scene file loaded once.
///
/// Scene(path, time=None, animation=None, variant=None): a .gltf, .glb or .toml file, read,
/// decoded and checked now (errors name the file; its warnings become `UserWarning`s), posed at
/// `time` seconds (None: the rest pose) with only `animation` playing (a name or index; None:
/// all) and the KHR_materials_variants `variant` shown (a name or index; None: the file's
/// default materials). Pass it to `render`, `raster` or `compare` in place of the path: each
/// call renders the scene in memory; a call with another `time`, `animation` or `variant`
/// re-poses it (a glTF file keeps its decoded buffers, materials and textures).
#[pyclass(module = "raio", frozen)]
pub struct Scene {
    path: PathBuf,
    posing: Mutex<Posing>,
}

impl Scene {
    /// The scene posed at `time`, for one render; the scene's own warnings were given when it
    /// was loaded or re-posed (`warn`), so the copy carries none.
    fn at(&self, py: Python<'_>, pose: Pose) -> PyResult<LoadedScene> {
        let posed = py.detach(|| -> raio::Result<(LoadedScene, Vec<String>)> {
            let mut posing = self.posing.lock().unwrap_or_else(PoisonError::into_inner);
            // A call that names no animation or variant keeps the one the scene was loaded with.
            let pose = Pose {
                time: pose.time,
                animation: pose.animation.or_else(|| posing.pose.animation.clone()),
                variant: pose.variant.or_else(|| posing.pose.variant.clone()),
            };
            if posing.pose == pose {
                return Ok((posing.scene.clone(), Vec::new()));
            }
            posing
                .file
                .choose(pose.animation.as_deref(), pose.variant.as_deref())?;
            let previous = posing.scene.clone();
            let mut scene = posing.file.scene_at(pose.time, Some(previous))?;
            let mut warnings = std::mem::take(&mut scene.warnings);
            warnings.retain(|w| !posing.warned.contains(w));
            posing.warned.extend(warnings.iter().cloned());
            posing.scene = scene;
            posing.pose = pose;
            Ok((posing.scene.clone(), warnings))
        });
        let (scene, warnings) = scene_or_error(posed, &self.path)?;
        crate::render::warn(py, &warnings)?;
        Ok(scene)
    }
}

/// A library error while loading `path`: a missing file is a `FileNotFoundError`, the rest
/// `ValueError`s (both naming the file).
fn scene_or_error<T>(result: raio::Result<T>, path: &std::path::Path) -> PyResult<T> {
    result.map_err(|e| {
        if !path.exists() {
            PyFileNotFoundError::new_err(format!("scene: {} does not exist", path.display()))
        } else {
            PyValueError::new_err(e.to_string())
        }
    })
}

#[pymethods]
impl Scene {
    #[new]
    #[pyo3(signature = (path, time = None, animation = None, variant = None))]
    fn new(
        py: Python<'_>,
        path: PathBuf,
        time: Option<f32>,
        animation: Option<&Bound<'_, PyAny>>,
        variant: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Scene> {
        let time = crate::render::finite_time(time)?;
        let pose = Pose {
            time,
            animation: name_or_index(animation)?,
            variant: name_or_index(variant)?,
        };
        let loaded = py.detach(|| {
            let mut file = Posed::open(&path)?;
            file.choose(pose.animation.as_deref(), pose.variant.as_deref())?;
            let scene = file.scene_at(time, None)?;
            Ok::<_, raio::Error>((file, scene))
        });
        let (file, mut scene) = scene_or_error(loaded, &path)?;
        let warned = std::mem::take(&mut scene.warnings);
        crate::render::warn(py, &warned)?;
        Ok(Scene {
            path,
            posing: Mutex::new(Posing {
                file,
                scene,
                pose,
                warned,
            }),
        })
    }

    /// The file the scene came from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// The names of the scene's cameras, in file order (the first is the default).
    #[getter]
    fn cameras(&self) -> Vec<String> {
        self.with(|s| s.cameras.iter().map(|c| c.name.clone()).collect())
    }

    /// Number of triangles (instances counted as drawn).
    #[getter]
    fn triangle_count(&self) -> usize {
        self.with(LoadedScene::triangle_count)
    }

    /// Number of light sources (punctual and area lights; emissive surfaces not counted).
    #[getter]
    fn light_count(&self) -> usize {
        self.with(|s| s.lights.len())
    }

    /// The scene's bounding box as ((x, y, z) minimum, (x, y, z) maximum).
    #[getter]
    fn bounds(&self) -> ([f32; 3], [f32; 3]) {
        self.with(|s| {
            let b = s.bounds();
            (b.min.to_array(), b.max.to_array())
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "raio.Scene({}, {} triangles, {} lights, cameras {:?})",
            self.path.display(),
            self.triangle_count(),
            self.light_count(),
            self.cameras()
        )
    }
}

/// A name or an index given as a Python object (None: not given), as its text.
pub fn name_or_index(value: Option<&Bound<'_, PyAny>>) -> PyResult<Option<String>> {
    match value.filter(|v| !v.is_none()) {
        Some(v) => Ok(Some(v.str()?.to_string())),
        None => Ok(None),
    }
}

impl Scene {
    /// `read` of the scene as last posed.
    fn with<T>(&self, read: impl FnOnce(&LoadedScene) -> T) -> T {
        read(
            &self
                .posing
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .scene,
        )
    }
}

/// The scene a render is asked for.
pub enum SceneArg {
    /// None: the built-in default scene.
    Builtin,
    /// A file, loaded by the job.
    File(PathBuf),
    /// A scene in memory (a `raio.Scene` posed at the job's time, or a `raio.Mesh`), and where
    /// it came from, for messages.
    Loaded(Box<LoadedScene>, PathBuf),
}

impl SceneArg {
    /// Reads `render`'s first argument: None, a path (str or os.PathLike), a `raio.Scene` or a
    /// `raio.Mesh`; a `raio.Scene` is posed as `pose` says.
    pub fn read(
        py: Python<'_>,
        scene: Option<&Bound<'_, PyAny>>,
        pose: Pose,
    ) -> PyResult<SceneArg> {
        let Some(scene) = scene.filter(|s| !s.is_none()) else {
            return Ok(SceneArg::Builtin);
        };
        if let Ok(loaded) = scene.cast::<Scene>() {
            let loaded = loaded.get();
            return Ok(SceneArg::Loaded(
                Box::new(loaded.at(py, pose)?),
                loaded.path.clone(),
            ));
        }
        if let Ok(mesh) = scene.cast::<Mesh>() {
            let mut scene = mesh.get().scene().clone();
            add_default_light(&mut scene);
            return Ok(SceneArg::Loaded(
                Box::new(scene),
                PathBuf::from("raio.Mesh"),
            ));
        }
        let path = scene.extract::<PathBuf>().map_err(|_| {
            PyTypeError::new_err(format!(
                "scene: expected a file path, a raio.Scene or a raio.Mesh, got {}",
                scene
                    .get_type()
                    .name()
                    .map_or_else(|_| "an object".to_string(), |n| n.to_string())
            ))
        })?;
        if !path.exists() {
            return Err(PyFileNotFoundError::new_err(format!(
                "scene: {} does not exist",
                path.display()
            )));
        }
        Ok(SceneArg::File(path))
    }
}

//! `[[gltf]]`: a glTF file loaded by [`crate::scene::gltf::load`] and merged into the scene
//! under a transform. The TOML scene's `[render]` settings (the lecture's attenuation included)
//! apply to the merged content; the glTF file's own settings are dropped.

use toml::Spanned;

use glam::{Mat4, Vec3};

use super::mesh::transform;
use super::schema::{ArrayTable, GltfTable, vec3};
use super::transform::Transform;
use super::{Builder, paths};
use crate::scene::gltf::NO_LIGHTS_WARNING;
use crate::scene::{Instance, Prototype, Scene};

impl Builder<'_> {
    pub(super) fn place_gltf(&mut self, index: usize, t: Spanned<GltfTable>) -> Result<(), String> {
        let what = self.label("gltf", index, None, t.span());
        let t = t.into_inner();
        let Some(file) = t.file.as_deref() else {
            return Err(format!("{what}: `file` is missing"));
        };
        let path = paths::resolve(self.source, &format!("{what}: `file`"), file)?;
        let transform = transform(&what, t.translate, t.rotate, t.scale)?;
        let copies = match t.array {
            Some(array) => Some(array_offsets(&what, array)?),
            None => None,
        };
        let material = match t.material.as_deref() {
            Some(name) => Some(self.material_index(&what, Some(name))?),
            None => None,
        };
        let placed = crate::scene::gltf::load(&path, None).map_err(|e| format!("{what}: {e}"))?;
        placed
            .validate()
            .map_err(|m| format!("{what}: {}: {m}", path.display()))?;
        let keep = Keep {
            lights: t.lights.unwrap_or(true),
            cameras: t.cameras.unwrap_or(true),
            material,
        };
        merge(
            &mut self.scene,
            placed,
            &transform,
            keep,
            file,
            copies.as_deref(),
        );
        Ok(())
    }
}

/// The most copies one `array` may make.
const MAX_ARRAY_COPIES: u64 = 1_000_000;

/// The offsets of an `array`'s copies, x fastest: (i·dx, j·dy, k·dz) for i < nx, j < ny, k < nz.
pub(super) fn array_offsets(what: &str, array: ArrayTable) -> Result<Vec<Vec3>, String> {
    let [nx, ny, nz] = array.count;
    let copies = u64::from(nx) * u64::from(ny) * u64::from(nz);
    if copies == 0 || copies > MAX_ARRAY_COPIES {
        return Err(format!(
            "{what}: `array.count` must make 1 to {MAX_ARRAY_COPIES} copies, found {nx} × {ny} × {nz}"
        ));
    }
    let spacing = array.spacing.map_or(Vec3::ZERO, vec3);
    let mut offsets = Vec::with_capacity(copies as usize);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                offsets.push(Vec3::new(i as f32, j as f32, k as f32) * spacing);
            }
        }
    }
    Ok(offsets)
}

/// What of a placed file is kept besides its geometry, and which materials it is drawn with.
#[derive(Clone, Copy, Debug)]
struct Keep {
    lights: bool,
    cameras: bool,
    /// A host-scene material that replaces all of the file's (`material = "name"`).
    material: Option<usize>,
}

/// Appends `placed` to `scene` under `transform`: material and texture indices are offset,
/// lights and cameras appended after the scene's own when kept, warnings prefixed with `file`.
/// With `copies` (an `array`'s offsets), the file's meshes are stored once as a prototype and
/// drawn by one instance per copy, at `transform` · translate(offset); its own instances are
/// drawn once per copy too. Without, its meshes are moved into world space.
fn merge(
    scene: &mut Scene,
    placed: Scene,
    transform: &Transform,
    keep: Keep,
    file: &str,
    copies: Option<&[Vec3]>,
) {
    let Scene {
        meshes,
        prototypes,
        instances,
        spheres,
        curved,
        csg: _,
        planes,
        mut materials,
        mut textures,
        lights,
        cameras,
        settings: _,
        warnings,
    } = placed;
    if keep.material.is_some() {
        materials.clear();
        textures.clear();
    }
    let material_base = scene.materials.len();
    let texture_base = scene.textures.len();
    let material_of = |own: usize| keep.material.unwrap_or(own + material_base);
    for m in &mut materials {
        m.offset_textures(texture_base);
    }
    let own_material = |mut mesh: crate::scene::Mesh| {
        mesh.material = material_of(mesh.material);
        if keep.material.is_some() {
            mesh.texcoords = None;
            mesh.emissive_texcoords = None;
            mesh.map_texcoords.clear();
            mesh.tangents = None;
        }
        mesh
    };
    let prototype_base = scene.prototypes.len();
    for mut prototype in prototypes {
        prototype.meshes = prototype.meshes.into_iter().map(own_material).collect();
        scene.prototypes.push(prototype);
    }
    let placements: Vec<Mat4> = match copies {
        Some(offsets) => offsets
            .iter()
            .map(|&o| transform.matrix * Mat4::from_translation(o))
            .collect(),
        None => vec![transform.matrix],
    };
    for &placement in &placements {
        scene.instances.extend(instances.iter().map(|i| Instance {
            prototype: prototype_base + i.prototype,
            world_from_object: placement * i.world_from_object,
        }));
    }
    let meshes: Vec<_> = meshes.into_iter().map(own_material).collect();
    if copies.is_some() && !meshes.is_empty() {
        scene.instances.extend(placements.iter().map(|&p| Instance {
            prototype: scene.prototypes.len(),
            world_from_object: p,
        }));
        scene.prototypes.push(Prototype {
            name: file.to_string(),
            meshes,
            ..Prototype::default()
        });
    } else {
        for mut mesh in meshes {
            transform.apply_mesh(&mut mesh);
            scene.meshes.push(mesh);
        }
    }
    for mut sphere in spheres {
        sphere.material = material_of(sphere.material);
        transform.apply_sphere(&mut sphere);
        scene.spheres.push(sphere);
    }
    for mut c in curved {
        c.material = material_of(c.material);
        transform.apply_curved(&mut c.shape);
        scene.curved.push(c);
    }
    for mut plane in planes {
        plane.material = material_of(plane.material);
        transform.apply_plane(&mut plane);
        scene.planes.push(plane);
    }
    scene.materials.append(&mut materials);
    scene.textures.append(&mut textures);
    if keep.lights {
        for mut light in lights {
            transform.apply_light(&mut light);
            scene.lights.push(light);
        }
    }
    if keep.cameras {
        for mut camera in cameras {
            transform.apply_camera(&mut camera);
            scene.cameras.push(camera);
        }
    }
    // The loader's own warnings already name the file; a dropped default light is no news.
    let moot = |w: &String| !keep.lights && w.ends_with(NO_LIGHTS_WARNING);
    scene
        .warnings
        .extend(warnings.into_iter().filter(|w| !moot(w)).map(|w| {
            match w.strip_prefix(&format!("{file}: ")) {
                Some(_) => w,
                None => format!("{file}: {w}"),
            }
        }));
}

#[cfg(test)]
mod tests {
    use glam::{Mat4, Vec3, Vec4};

    use super::*;
    use crate::camera::projection::Projection;
    use crate::camera::{CameraSpec, look_at};
    use crate::light::{Light, LightKind};
    use crate::material::Material;
    use crate::scene::Mesh;
    use crate::texture::Texture;

    fn placed() -> Scene {
        Scene {
            meshes: vec![Mesh {
                name: "tri".into(),
                positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
                triangles: vec![[0, 1, 2]],
                normals: Some(vec![Vec3::Z; 3]),
                material: 1,
                ..Mesh::default()
            }],
            materials: vec![
                Material::default(),
                Material {
                    base_color_texture: Some(0),
                    ..Material::default()
                },
            ],
            textures: vec![Texture::new("t".into(), 1, 1, vec![Vec4::ONE])],
            lights: vec![Light {
                name: "l".into(),
                kind: LightKind::Spot {
                    cos_inner: 1.0,
                    cos_outer: 0.5,
                },
                position: Vec3::new(0.0, 2.0, 0.0),
                direction: Vec3::NEG_Y,
                intensity: Vec3::ONE,
                casts_shadows: true,
            }],
            cameras: vec![CameraSpec {
                name: "c".into(),
                world_from_camera: look_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, Vec3::Y),
                projection: Projection::Orthographic { height: 2.0 },
                aspect: None,
                znear: 0.1,
                zfar: Some(10.0),
                lens: None,
            }],
            warnings: vec!["skipped a line".into()],
            ..Scene::default()
        }
    }

    fn host() -> Scene {
        let mut scene = Scene::default();
        scene.materials.push(Material::default());
        scene.textures.push(placed().textures[0].clone());
        scene
    }

    #[test]
    fn a_named_material_replaces_the_files_own() {
        let mut scene = host();
        let (before, textures_before) = (scene.materials.len(), scene.textures.len());
        let keep = Keep {
            lights: true,
            cameras: true,
            material: Some(0),
        };
        let identity = Transform::new(Vec3::ZERO, Vec3::ZERO, Vec3::ONE);
        merge(&mut scene, placed(), &identity, keep, "p.gltf", None);
        assert_eq!(
            scene.materials.len(),
            before,
            "the file's materials are dropped"
        );
        assert_eq!(scene.textures.len(), textures_before);
        assert!(
            scene
                .meshes
                .iter()
                .all(|m| m.material == 0 && m.texcoords.is_none())
        );
        assert!(scene.validate().is_ok());
    }

    #[test]
    fn offsets_indices_and_keeps_everything_under_the_identity() {
        let mut scene = host();
        let keep = Keep {
            lights: true,
            cameras: true,
            material: None,
        };
        let identity = Transform::new(Vec3::ZERO, Vec3::ZERO, Vec3::ONE);
        merge(&mut scene, placed(), &identity, keep, "p.gltf", None);
        assert_eq!(scene.meshes[0].material, 2);
        assert_eq!(scene.materials[2].base_color_texture, Some(1));
        assert_eq!(
            scene.meshes[0],
            Mesh {
                material: 2,
                ..placed().meshes[0].clone()
            }
        );
        assert_eq!(scene.lights, placed().lights);
        assert_eq!(scene.cameras, placed().cameras);
        assert_eq!(scene.warnings, vec!["p.gltf: skipped a line".to_string()]);
        assert!(scene.validate().is_ok());
    }

    #[test]
    fn transforms_geometry_lights_and_cameras() {
        let mut scene = host();
        let keep = Keep {
            lights: true,
            cameras: true,
            material: None,
        };
        // Mirror in x, double everything, turn 90° about y, move up 1.
        let t = Transform::new(
            Vec3::Y,
            Vec3::new(0.0, 90.0, 0.0),
            Vec3::new(-2.0, 2.0, 2.0),
        );
        merge(&mut scene, placed(), &t, keep, "p.gltf", None);
        let mesh = &scene.meshes[0];
        // x → −2x, then rotate about y: (x, y, z) → (z, y, −x).
        assert!(mesh.positions[1].abs_diff_eq(Vec3::new(0.0, 1.0, 2.0), 1e-5));
        assert_eq!(
            mesh.triangles[0],
            [0, 2, 1],
            "a mirroring reverses the winding"
        );
        // The geometric normal of the new winding and the transformed normals agree.
        let [a, b, c] = mesh.triangles[0].map(|i| mesh.positions[i as usize]);
        let geometric = (b - a).cross(c - a).normalize();
        let n = mesh.normals.as_ref().unwrap()[0];
        assert!(geometric.abs_diff_eq(n, 1e-5), "{geometric} vs {n}");
        assert!((n.length() - 1.0).abs() < 1e-6);
        let light = &scene.lights[0];
        assert!(light.position.abs_diff_eq(Vec3::new(0.0, 5.0, 0.0), 1e-5));
        assert!(light.direction.abs_diff_eq(Vec3::NEG_Y, 1e-5));
        let cam = &scene.cameras[0];
        let m = cam.world_from_camera;
        assert!(
            m.w_axis
                .truncate()
                .abs_diff_eq(Vec3::new(8.0, 1.0, 0.0), 1e-4)
        );
        // Still orthonormal and right-handed, looking back at the (moved) origin.
        let (x, y, z) = (
            m.x_axis.truncate(),
            m.y_axis.truncate(),
            m.z_axis.truncate(),
        );
        assert!(x.cross(y).abs_diff_eq(z, 1e-5));
        assert!((m.determinant() - 1.0).abs() < 1e-5);
        assert!(z.abs_diff_eq(Vec3::X, 1e-5));
        assert_eq!(cam.projection, Projection::Orthographic { height: 4.0 });
        assert!((cam.znear - 0.2).abs() < 1e-6 && (cam.zfar.unwrap() - 20.0).abs() < 1e-4);
        assert_ne!(m, Mat4::IDENTITY);
    }

    #[test]
    fn can_drop_lights_and_cameras() {
        let mut scene = host();
        let keep = Keep {
            lights: false,
            cameras: false,
            material: None,
        };
        merge(
            &mut scene,
            placed(),
            &Transform::new(Vec3::ZERO, Vec3::ZERO, Vec3::ONE),
            keep,
            "p",
            None,
        );
        assert!(scene.lights.is_empty() && scene.cameras.is_empty());
        assert_eq!(scene.meshes.len(), 1);
    }
}

//! `[[material]]` (with its texture), `[[sphere]]`, `[[plane]]` and `[[light]]`.

use glam::{Vec3, Vec4};
use toml::Spanned;

use super::schema::{LightTable, LightType, MaterialTable, PlaneTable, SphereTable, vec3};
use super::{Builder, area_light, non_negative, paths, positive, reject, unit};
use crate::light::{Light, LightKind};
use crate::material::{Dielectric, Material, Model};
use crate::scene::{Plane, Sphere};
use crate::texture::{Texture, srgb_to_linear};

/// Default inner cone angle of a spot light, degrees.
pub const DEFAULT_INNER_ANGLE: f32 = 0.0;
/// Index of refraction of a transparent material that gives none (crown glass is about 1.5).
pub const DEFAULT_IOR: f32 = 1.5;
/// Default outer cone angle of a spot light, degrees.
pub const DEFAULT_OUTER_ANGLE: f32 = 45.0;
/// Default direction of spot and directional lights (straight down).
pub const DEFAULT_LIGHT_DIRECTION: Vec3 = Vec3::NEG_Y;

/// A point, spot or directional light's `intensity` (default 1).
fn point_intensity(what: &str, t: &LightTable) -> Result<f32, String> {
    let intensity = t.intensity.map_or(1.0, |i| i.0);
    if intensity < 0.0 {
        return Err(format!(
            "{what}: `intensity` must be ≥ 0, found {intensity}"
        ));
    }
    Ok(intensity)
}

/// The transparent part of a material table: `transmission` (the colour light keeps crossing the
/// surface) makes it a dielectric of index `ior` (default 1.5), with Beer–Lambert absorption that
/// leaves the colour `absorption` after `absorption_distance` units inside (default 1), and
/// `dispersion` (20/V_d, as KHR_materials_dispersion; default 0) spreading its index over the
/// colours in path mode.
fn dielectric(what: &str, t: &MaterialTable) -> Result<Option<Dielectric>, String> {
    let Some(transmission) = t.transmission.map(|c| c.0) else {
        for (field, given) in [
            ("ior", t.ior.is_some()),
            ("absorption", t.absorption.is_some()),
            ("absorption_distance", t.absorption_distance.is_some()),
            ("thin_walled", t.thin_walled.is_some()),
            ("dispersion", t.dispersion.is_some()),
        ] {
            reject(
                what,
                field,
                given,
                "it only applies to a transparent material (give `transmission`)",
            )?;
        }
        return Ok(None);
    };
    if !(transmission.is_finite()
        && transmission.cmpge(Vec3::ZERO).all()
        && transmission.cmple(Vec3::ONE).all())
    {
        return Err(format!(
            "{what}: `transmission` must lie in [0, 1] per channel, found {transmission:?}"
        ));
    }
    let ior = t.ior.map_or(DEFAULT_IOR, |n| n.0);
    if !(ior.is_finite() && ior > 0.0) {
        return Err(format!("{what}: `ior` must be > 0, found {ior}"));
    }
    let distance = t.absorption_distance.map_or(1.0, |n| n.0);
    if !(distance.is_finite() && distance > 0.0) {
        return Err(format!(
            "{what}: `absorption_distance` must be > 0, found {distance}"
        ));
    }
    let remaining = t.absorption.map_or(Vec3::ONE, |c| c.0);
    if !(remaining.cmpgt(Vec3::ZERO).all() && remaining.cmple(Vec3::ONE).all()) {
        return Err(format!(
            "{what}: `absorption` (the colour left after `absorption_distance`) must lie in (0, 1] per channel, found {remaining:?}"
        ));
    }
    let thin_walled = t.thin_walled.unwrap_or(false);
    let dispersion = t.dispersion.map_or(0.0, |n| n.0);
    if !(dispersion.is_finite() && dispersion >= 0.0) {
        return Err(format!(
            "{what}: `dispersion` must be ≥ 0, found {dispersion}"
        ));
    }
    reject(
        what,
        "dispersion",
        thin_walled && dispersion > 0.0,
        "a thin wall bends no light to spread (drop `thin_walled`)",
    )?;
    Ok(Some(Dielectric {
        ior,
        transmission,
        absorption: -remaining.map(f32::ln) / distance,
        thin_walled,
        dispersion,
    }))
}

impl Builder<'_> {
    pub(super) fn material_table(
        &mut self,
        index: usize,
        t: Spanned<MaterialTable>,
    ) -> Result<(), String> {
        let span = t.span();
        let t = t.into_inner();
        let what = self.label("material", index, t.name.as_deref(), span);
        let d = Material::default();
        let color = |field: &str, v: Option<super::schema::Triple>, default: Vec3| {
            non_negative(&what, field, v.map_or(default, |c| c.0))
        };
        let mut m = Material {
            name: t
                .name
                .clone()
                .unwrap_or_else(|| format!("material {index}")),
            ambient: color("ambient", t.ambient, d.ambient)?,
            diffuse: color("diffuse", t.diffuse, d.diffuse)?,
            specular: color("specular", t.specular, d.specular)?,
            shininess: t.shininess.map_or(d.shininess, |n| n.0),
            reflectivity: color("reflectivity", t.reflectivity, d.reflectivity)?,
            roughness: t.roughness.map_or(0.0, |r| r.0),
            base_color_texture: None,
            shading: t.shading,
            dielectric: dielectric(&what, &t)?,
            model: Model::Lecture,
            emission: color("emission", t.emission, Vec3::ZERO)?,
        };
        if !(0.0..=1.0).contains(&m.roughness) {
            return Err(format!(
                "{what}: `roughness` must lie in [0, 1], found {}",
                m.roughness
            ));
        }
        if m.shininess < 0.0 {
            return Err(format!(
                "{what}: `shininess` must be ≥ 0, found {}",
                m.shininess
            ));
        }
        if let Some(file) = &t.texture {
            m.base_color_texture = Some(self.texture(&what, file)?);
        }
        if let Some(name) = t.name {
            if self.materials.contains_key(&name) {
                return Err(format!(
                    "{what}: another material is already named '{name}'"
                ));
            }
            self.materials.insert(name, self.scene.materials.len());
        }
        self.scene.materials.push(m);
        Ok(())
    }

    /// Decodes a PNG or JPEG texture (sRGB colour, linear alpha), once per file.
    fn texture(&mut self, what: &str, file: &str) -> Result<usize, String> {
        let path = paths::resolve(self.source, &format!("{what}: `texture`"), file)?;
        if let Some(&i) = self.textures.get(&path) {
            return Ok(i);
        }
        let image = image::open(&path)
            .map_err(|e| format!("{what}: cannot decode the texture '{file}': {e}"))?
            .into_rgba32f();
        let (width, height) = image.dimensions();
        if width == 0 || height == 0 {
            return Err(format!("{what}: the texture '{file}' is empty"));
        }
        let texels = image
            .pixels()
            .map(|p| {
                Vec4::new(
                    srgb_to_linear(p[0]),
                    srgb_to_linear(p[1]),
                    srgb_to_linear(p[2]),
                    p[3],
                )
            })
            .collect();
        self.scene
            .textures
            .push(Texture::new(file.to_string(), width, height, texels));
        let i = self.scene.textures.len() - 1;
        self.textures.insert(path, i);
        Ok(i)
    }

    pub(super) fn sphere(&mut self, index: usize, t: Spanned<SphereTable>) -> Result<(), String> {
        let what = self.label("sphere", index, None, t.span());
        let t = t.into_inner();
        let sphere = Sphere {
            center: t.center.map_or(Vec3::ZERO, vec3),
            radius: positive(&what, "radius", t.radius.map_or(1.0, |r| r.0))?,
            material: self.material_index(&what, t.material.as_deref())?,
        };
        self.scene.spheres.push(sphere);
        Ok(())
    }

    pub(super) fn plane(&mut self, index: usize, t: Spanned<PlaneTable>) -> Result<(), String> {
        let what = self.label("plane", index, None, t.span());
        let t = t.into_inner();
        let plane = Plane {
            point: t.point.map_or(Vec3::ZERO, vec3),
            normal: unit(&what, "normal", t.normal.map_or(Vec3::Y, vec3))?,
            material: self.material_index(&what, t.material.as_deref())?,
        };
        self.scene.planes.push(plane);
        Ok(())
    }

    pub(super) fn light(&mut self, index: usize, t: Spanned<LightTable>) -> Result<(), String> {
        let span = t.span();
        let t = t.into_inner();
        let what = self.label("light", index, t.name.as_deref(), span);
        let kind = t.kind.unwrap_or_default();
        let spot = "it only applies to type = \"spot\"";
        if kind != LightType::Spot {
            reject(&what, "inner_angle", t.inner_angle.is_some(), spot)?;
            reject(&what, "outer_angle", t.outer_angle.is_some(), spot)?;
        }
        match kind {
            LightType::Point | LightType::Rect | LightType::Sphere => reject(
                &what,
                "direction",
                t.direction.is_some(),
                match kind {
                    LightType::Point => "a point light shines in every direction",
                    LightType::Sphere => "a sphere light shines in every direction",
                    _ => "a rect light faces the side axis1 × axis2 points to",
                },
            )?,
            LightType::Directional => reject(
                &what,
                "position",
                t.position.is_some(),
                "a directional light is infinitely far away",
            )?,
            LightType::Spot | LightType::Disk => {}
        }
        if !kind.is_area() {
            area_light::reject_area_fields(&what, &t)?;
        }
        let color = non_negative(&what, "color", t.color.map_or(Vec3::ONE, |c| c.0))?;
        let direction = unit(
            &what,
            "direction",
            t.direction.map_or(DEFAULT_LIGHT_DIRECTION, vec3),
        )?;
        let (kind, intensity) = match kind {
            LightType::Point => (LightKind::Point, point_intensity(&what, &t)?),
            LightType::Directional => (LightKind::Directional, point_intensity(&what, &t)?),
            LightType::Spot => {
                let inner = t.inner_angle.map_or(DEFAULT_INNER_ANGLE, |a| a.0);
                let outer = t.outer_angle.map_or(DEFAULT_OUTER_ANGLE, |a| a.0);
                if !(0.0 <= inner && inner <= outer && outer <= 90.0) {
                    return Err(format!(
                        "{what}: the cone angles must satisfy 0 ≤ inner_angle ≤ outer_angle ≤ 90 \
                         degrees, found {inner} and {outer}"
                    ));
                }
                let kind = LightKind::Spot {
                    cos_inner: inner.to_radians().cos(),
                    cos_outer: outer.to_radians().cos(),
                };
                (kind, point_intensity(&what, &t)?)
            }
            LightType::Rect | LightType::Disk | LightType::Sphere => {
                let (area, intensity) = area_light::area_light(&what, kind, direction, &t)?;
                (LightKind::Area(area), intensity)
            }
        };
        let light = Light {
            name: t.name.unwrap_or_else(|| format!("light {index}")),
            kind,
            position: t.position.map_or(Vec3::ZERO, vec3),
            direction,
            intensity: color * intensity,
            casts_shadows: t.shadows.unwrap_or(true),
        };
        self.scene.lights.push(light);
        Ok(())
    }
}

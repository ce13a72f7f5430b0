//! Surface materials: the lecture's k_a, k_d, k_s, n, k_r per colour channel and shading method, or glTF's metallic-roughness parameters.
//!
//! The folder: the [`Material`] here; glTF's Appendix B BRDF (`brdf`), the GGX lobe (`glossy`),
//! Snell and Fresnel at dielectric interfaces (`dielectric`) and the per-hit texture lookups of
//! each channel (`textures`).

pub mod brdf;
pub mod bsdf;
pub mod dielectric;
pub mod glossy;
pub mod textures;

use glam::{Vec2, Vec3};

/// How a surface's intensity is computed across a face (the lecture's three methods).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shading {
    /// Constant shading: the face normal, lighting evaluated once per face (at its centroid).
    Flat,
    /// Gouraud: lighting evaluated at the vertices with vertex normals, intensities interpolated.
    Gouraud,
    /// Phong: normals interpolated, lighting evaluated at every hit.
    #[default]
    Phong,
}

impl Shading {
    /// The name used in scene files and messages.
    pub fn name(self) -> &'static str {
        match self {
            Shading::Flat => "flat",
            Shading::Gouraud => "gouraud",
            Shading::Phong => "phong",
        }
    }
}

/// A material of the lecture's illumination model, per colour channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name, for messages.
    pub name: String,
    /// k_a: fraction of the ambient light reflected.
    pub ambient: Vec3,
    /// k_d: Lambert diffuse reflectance (multiplied by the base-colour texture and vertex colours).
    pub diffuse: Vec3,
    /// k_s: Phong specular coefficient.
    pub specular: Vec3,
    /// n: the Phong exponent of (R·V)^n.
    pub shininess: f32,
    /// k_r: mirror reflectivity; zero means no reflection rays are traced.
    pub reflectivity: Vec3,
    /// How rough the reflection is (perceptual roughness r, GGX α = r²): at or below
    /// [`crate::material::glossy::MIRROR_ROUGHNESS`] a mirror, above it glossy (sampled rays).
    pub roughness: f32,
    /// Index into `Scene::textures` of a base-colour texture that multiplies k_d and k_a.
    pub base_color_texture: Option<usize>,
    /// Shading method; `None` takes the scene's default.
    pub shading: Option<Shading>,
    /// A transparent material (glass, water): light refracts into it by Snell's law and splits
    /// by Fresnel at its surface; `None` is opaque.
    pub dielectric: Option<Dielectric>,
    /// Which illumination model shades it: the lecture's (the fields above) or glTF's.
    pub model: Model,
    /// Radiance the surface emits from both sides (TOML `emission`; glTF materials keep theirs
    /// in [`MetallicRoughness::emission`]): what cameras see of it in both integrators, and in
    /// path mode light that lights the scene.
    pub emission: Vec3,
}

/// The illumination model of a material.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
// One per material, and read at every hit: a box would only add an indirection there.
#[allow(clippy::large_enum_variant)]
pub enum Model {
    /// The lecture's ambient + Lambert + Phong terms and k_r mirror (TOML materials).
    #[default]
    Lecture,
    /// glTF 2.0's metallic-roughness BRDF (Appendix B, [`crate::material::brdf`]); of the lecture's
    /// fields only `base_color_texture` and `dielectric` apply.
    MetallicRoughness(MetallicRoughness),
}

/// glTF's metallic-roughness material with the KHR_materials_specular, _ior, _emissive_strength
/// and _unlit parameters, and the layers of KHR_materials_clearcoat and _sheen over it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MetallicRoughness {
    /// baseColorFactor (linear RGB), multiplied at a point by the texture and vertex colour.
    pub base_color: Vec3,
    /// Metallic, 0 to 1.
    pub metallic: f32,
    /// Perceptual roughness r, 0 to 1 (GGX α = r²).
    pub roughness: f32,
    /// Index of refraction of the dielectric: f0 = ((ior − 1)/(ior + 1))².
    pub ior: f32,
    /// KHR_materials_specular's specularFactor (times its texture's alpha at a point): the
    /// strength of the dielectric's specular layer.
    pub specular: f32,
    /// KHR_materials_specular's specularColorFactor (times its texture's colour at a point):
    /// tints the dielectric's f0.
    pub specular_color: Vec3,
    /// KHR_materials_transmission's factor (0 for an opaque material): the share of the diffuse
    /// base turned into transmission (traced through `dielectric`) is factor × its texture's
    /// red channel × (1 − metallic) at a point ([`crate::material::textures::parameters_at`]).
    pub transmission: f32,
    /// emissiveFactor × emissive strength: radiance emitted (times `emissive_texture`).
    pub emission: Vec3,
    /// Index into `Scene::textures` of an emissive texture (sRGB) that multiplies `emission`.
    pub emissive_texture: Option<usize>,
    /// KHR_materials_unlit: the point shows its base colour, unlit.
    pub unlit: bool,
    /// baseColorFactor's alpha, multiplied at a point by the texture's alpha and COLOR_0's.
    pub base_alpha: f32,
    /// What the alpha means (glTF's alphaMode).
    pub alpha_mode: AlphaMode,
    /// glTF's doubleSided: false hides the back faces from viewing rays.
    pub double_sided: bool,
    /// The textures read at every hit besides the base-colour and emissive ones.
    pub maps: Maps,
    /// The clearcoat and sheen layered over the base (both off without their extensions).
    pub layers: Layers,
    /// KHR_materials_anisotropy (`None` without the extension): the specular lobe stretched
    /// along a direction of the tangent plane.
    pub anisotropy: Option<Anisotropy>,
    /// KHR_materials_iridescence (`None` without the extension): a thin film over the base
    /// whose interference colours its specular reflection.
    pub iridescence: Option<Iridescence>,
    /// KHR_materials_diffuse_transmission (`None` without the extension): a share of the
    /// diffuse base passed through the (thin) surface as a Lambertian transmitter.
    pub diffuse_transmission: Option<DiffuseTransmission>,
}

/// KHR_materials_diffuse_transmission's parameters: the diffuse base becomes
/// mix(diffuse_brdf(base colour), diffuse_btdf(colour), factor), the specular layer and its
/// Fresnel weight unchanged ([`crate::material::brdf::evaluate_transmission`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseTransmission {
    /// diffuseTransmissionFactor (times its texture's alpha at a point), 0 to 1.
    pub factor: f32,
    /// diffuseTransmissionColorFactor (times its sRGB texture's colour at a point).
    pub color: Vec3,
}

/// KHR_materials_iridescence on a material, and at a point once its textures are read there.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Iridescence {
    /// iridescenceFactor (times its texture's red channel at a point), 0 to 1: how much of the
    /// film's Fresnel replaces the base's ([`crate::material::brdf::iridescence`]).
    pub factor: f32,
    /// iridescenceIor: the film's index of refraction.
    pub ior: f32,
    /// iridescenceThicknessMinimum and Maximum, nm.
    pub thickness_range: (f32, f32),
    /// The film's thickness, nm: the maximum, or at a point with a thickness texture
    /// mix(minimum, maximum, its green channel).
    pub thickness: f32,
}

/// KHR_materials_anisotropy on a material, and at a point once its texture is read there.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Anisotropy {
    /// anisotropyStrength (times the texture's blue channel at a point), 0 to 1: the lobe's
    /// α along the direction is mix(α, 1, strength²) ([`crate::material::brdf::anisotropy`]).
    pub strength: f32,
    /// (cos, sin) of anisotropyRotation, the direction's angle from the tangent towards the
    /// bitangent; at a point, the unit direction in tangent space (the texture's direction
    /// turned by that angle).
    pub rotation: Vec2,
    /// At a point: the unit direction of increased roughness, perpendicular to the shading
    /// normal, in the frame the BRDF is evaluated in (zero on the material itself).
    pub direction: Vec3,
}

/// The layers glTF's extensions put over the metallic-roughness base
/// ([`crate::material::brdf::layered`]): a layer whose factor (times its texture at a point)
/// is zero is off.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Layers {
    /// KHR_materials_clearcoat's clearcoatFactor (times its texture's red channel at a point).
    pub clearcoat: f32,
    /// clearcoatRoughnessFactor (times its texture's green channel): the coat's perceptual
    /// roughness, GGX α = r².
    pub clearcoat_roughness: f32,
    /// KHR_materials_sheen's sheenColorFactor (times its sRGB texture's colour).
    pub sheen_color: Vec3,
    /// sheenRoughnessFactor (times its texture's alpha): the Charlie lobe's r, α_g = r².
    pub sheen_roughness: f32,
}

impl Layers {
    /// Whether no layer is on: the material is Appendix B's alone.
    pub fn is_empty(&self) -> bool {
        self.clearcoat <= 0.0 && self.sheen_color.max_element() <= 0.0
    }
}

/// glTF's alphaMode: how a surface's alpha (factor × texture × vertex alpha) is read.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum AlphaMode {
    /// Alpha is ignored; the surface is fully opaque.
    #[default]
    Opaque,
    /// The surface is there where alpha ≥ the cutoff and not at all elsewhere.
    Mask {
        /// alphaCutoff (0.5 by default).
        cutoff: f32,
    },
    /// The surface covers the fraction alpha of what lies behind it.
    Blend,
}

/// A texture a glTF material reads at every hit: the scene texture and which of the mesh's
/// `map_texcoords` arrays addresses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Map {
    /// Index into `Scene::textures` (linear texels).
    pub texture: usize,
    /// Index into the hit mesh's `Mesh::map_texcoords`.
    pub texcoords: usize,
}

/// How many kinds of per-hit map a material has (the fields of [`Maps`]): the most texture
/// coordinate arrays they can need.
pub const MAP_KINDS: usize = 16;

/// A material's per-hit textures (normal, occlusion, metallic-roughness, specular,
/// transmission, clearcoat, sheen, anisotropy, iridescence and diffuse transmission); `None`
/// where it has none.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Maps {
    /// normalTexture with its scale: the tangent-space normal (2·rgb − 1)·(scale, scale, 1).
    pub normal: Option<(Map, f32)>,
    /// occlusionTexture with its strength: light from all around times 1 + strength·(R − 1).
    pub occlusion: Option<(Map, f32)>,
    /// metallicRoughnessTexture: roughness (G) and metallic (B) scale their factors.
    pub metallic_roughness: Option<Map>,
    /// KHR_materials_specular's specularTexture: its alpha scales specularFactor.
    pub specular: Option<Map>,
    /// KHR_materials_specular's specularColorTexture (sRGB): its colour scales the factor.
    pub specular_color: Option<Map>,
    /// KHR_materials_transmission's transmissionTexture: its red channel scales the share.
    pub transmission: Option<Map>,
    /// KHR_materials_clearcoat's clearcoatTexture: its red channel scales the factor.
    pub clearcoat: Option<Map>,
    /// clearcoatRoughnessTexture: its green channel scales the coat's roughness.
    pub clearcoat_roughness: Option<Map>,
    /// clearcoatNormalTexture with its scale: the coat's own tangent-space normal.
    pub clearcoat_normal: Option<(Map, f32)>,
    /// KHR_materials_sheen's sheenColorTexture (sRGB): its colour scales the sheen colour.
    pub sheen_color: Option<Map>,
    /// sheenRoughnessTexture: its alpha scales the sheen roughness.
    pub sheen_roughness: Option<Map>,
    /// KHR_materials_anisotropy's anisotropyTexture: red and green the direction in tangent
    /// space (2·rg − 1), blue a scale of the strength.
    pub anisotropy: Option<Map>,
    /// KHR_materials_iridescence's iridescenceTexture: its red channel scales the factor.
    pub iridescence: Option<Map>,
    /// iridescenceThicknessTexture: its green channel mixes the film's thickness range.
    pub iridescence_thickness: Option<Map>,
    /// KHR_materials_diffuse_transmission's diffuseTransmissionTexture: its alpha scales the
    /// factor.
    pub diffuse_transmission: Option<Map>,
    /// diffuseTransmissionColorTexture (sRGB): its colour scales the colour factor.
    pub diffuse_transmission_color: Option<Map>,
}

impl Maps {
    /// Every map that is set, for validation.
    pub fn all(&self) -> impl Iterator<Item = Map> {
        [
            self.normal.map(|(m, _)| m),
            self.occlusion.map(|(m, _)| m),
            self.metallic_roughness,
            self.specular,
            self.specular_color,
            self.transmission,
            self.clearcoat,
            self.clearcoat_roughness,
            self.clearcoat_normal.map(|(m, _)| m),
            self.sheen_color,
            self.sheen_roughness,
            self.anisotropy,
            self.iridescence,
            self.iridescence_thickness,
            self.diffuse_transmission,
            self.diffuse_transmission_color,
        ]
        .into_iter()
        .flatten()
    }
}

impl MetallicRoughness {
    /// Whether the material emits light that lights the scene (unlit materials only show their
    /// colour).
    pub fn emits(&self) -> bool {
        !self.unlit && self.emission.max_element() > 0.0
    }
}

impl Default for MetallicRoughness {
    /// glTF's default material: white, metallic 1, roughness 1, ior 1.5, no emission.
    fn default() -> Self {
        MetallicRoughness {
            base_color: Vec3::ONE,
            metallic: 1.0,
            roughness: 1.0,
            ior: 1.5,
            specular: 1.0,
            specular_color: Vec3::ONE,
            transmission: 0.0,
            emission: Vec3::ZERO,
            emissive_texture: None,
            unlit: false,
            base_alpha: 1.0,
            alpha_mode: AlphaMode::Opaque,
            double_sided: false,
            maps: Maps::default(),
            layers: Layers::default(),
            anisotropy: None,
            iridescence: None,
            diffuse_transmission: None,
        }
    }
}

/// What makes a material transparent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dielectric {
    /// Index of refraction of the medium inside.
    pub ior: f32,
    /// k_t: the colour the transmitted light is multiplied by at the surface.
    pub transmission: Vec3,
    /// Beer–Lambert absorption coefficient σ inside (per unit length; zero is clear).
    pub absorption: Vec3,
    /// A thin wall (a soap film, a window pane seen as one surface; glTF's transmission without
    /// a volume): light splits by Fresnel at the surface but crosses it unbent, into no medium.
    pub thin_walled: bool,
    /// KHR_materials_dispersion's 20/V_d (0: none): the index varies with the wavelength
    /// ([`crate::material::dielectric::dispersed_ior`]; the path integrator's glass).
    pub dispersion: f32,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: "default".to_string(),
            ambient: Vec3::splat(0.1),
            diffuse: Vec3::splat(0.7),
            specular: Vec3::ZERO,
            shininess: 32.0,
            reflectivity: Vec3::ZERO,
            roughness: 0.0,
            base_color_texture: None,
            shading: None,
            dielectric: None,
            model: Model::Lecture,
            emission: Vec3::ZERO,
        }
    }
}

impl Material {
    /// True when a hit on this material spawns a reflection ray.
    pub fn is_reflective(&self) -> bool {
        self.reflectivity.max_element() > 0.0
    }

    /// True when the material has a specular lobe worth evaluating.
    pub fn has_specular(&self) -> bool {
        self.specular.max_element() > 0.0
    }

    /// A glTF material shaded by the metallic-roughness BRDF.
    pub fn metallic_roughness(name: String, parameters: MetallicRoughness) -> Material {
        Material {
            name,
            ambient: Vec3::ZERO,
            diffuse: Vec3::ZERO,
            roughness: parameters.roughness,
            model: Model::MetallicRoughness(parameters),
            ..Material::default()
        }
    }

    /// Adds `offset` to every texture index the material holds (its scene's textures appended
    /// after `offset` others).
    pub fn offset_textures(&mut self, offset: usize) {
        if let Some(t) = &mut self.base_color_texture {
            *t += offset;
        }
        if let Model::MetallicRoughness(m) = &mut self.model {
            if let Some(t) = &mut m.emissive_texture {
                *t += offset;
            }
            let maps = &mut m.maps;
            let scaled = [
                &mut maps.normal,
                &mut maps.occlusion,
                &mut maps.clearcoat_normal,
            ];
            for (map, _) in scaled.into_iter().flatten() {
                map.texture += offset;
            }
            let plain = [
                &mut maps.metallic_roughness,
                &mut maps.specular,
                &mut maps.specular_color,
                &mut maps.transmission,
                &mut maps.clearcoat,
                &mut maps.clearcoat_roughness,
                &mut maps.sheen_color,
                &mut maps.sheen_roughness,
                &mut maps.anisotropy,
                &mut maps.iridescence,
                &mut maps.iridescence_thickness,
                &mut maps.diffuse_transmission,
                &mut maps.diffuse_transmission_color,
            ];
            for map in plain.into_iter().flatten() {
                map.texture += offset;
            }
        }
    }

    /// Whether the material emits light that lights the scene in path mode (a glTF material:
    /// emission above zero and not unlit; a lecture material: `emission` above zero).
    pub fn emits(&self) -> bool {
        match &self.model {
            Model::MetallicRoughness(m) => m.emits(),
            Model::Lecture => self.emission.max_element() > 0.0,
        }
    }

    /// Whether the material emits from both sides of its surfaces (lecture materials always;
    /// glTF materials when double-sided).
    pub fn emits_both_ways(&self) -> bool {
        self.gltf().is_none_or(|m| m.double_sided)
    }

    /// Whether the material is a glTF material of alpha mode BLEND.
    pub fn blends(&self) -> bool {
        self.gltf()
            .is_some_and(|g| g.alpha_mode == AlphaMode::Blend)
    }

    /// The metallic-roughness parameters, for glTF materials.
    pub fn gltf(&self) -> Option<&MetallicRoughness> {
        match &self.model {
            Model::MetallicRoughness(m) => Some(m),
            Model::Lecture => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsetting_moves_every_texture_index() {
        let map = |texture| Map {
            texture,
            texcoords: 0,
        };
        let mut material = Material::metallic_roughness(
            "m".into(),
            MetallicRoughness {
                emissive_texture: Some(1),
                maps: Maps {
                    normal: Some((map(2), 1.0)),
                    occlusion: Some((map(3), 1.0)),
                    metallic_roughness: Some(map(4)),
                    specular: Some(map(5)),
                    specular_color: Some(map(6)),
                    transmission: Some(map(7)),
                    clearcoat: Some(map(8)),
                    clearcoat_roughness: Some(map(9)),
                    clearcoat_normal: Some((map(10), 1.0)),
                    sheen_color: Some(map(11)),
                    sheen_roughness: Some(map(12)),
                    anisotropy: Some(map(13)),
                    iridescence: Some(map(14)),
                    iridescence_thickness: Some(map(15)),
                    diffuse_transmission: Some(map(16)),
                    diffuse_transmission_color: Some(map(17)),
                },
                ..MetallicRoughness::default()
            },
        );
        material.base_color_texture = Some(0);
        material.offset_textures(10);
        let m = material.gltf().unwrap();
        assert_eq!(material.base_color_texture, Some(10));
        assert_eq!(m.emissive_texture, Some(11));
        let mut moved: Vec<usize> = m.maps.all().map(|map| map.texture).collect();
        moved.sort();
        assert_eq!(moved, (12..28).collect::<Vec<_>>());
    }
}

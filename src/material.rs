//! Surface materials in the lecture's terms: k_a, k_d, k_s, n, k_r per colour channel, and the shading method.

use glam::Vec3;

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
    /// How rough the reflection is (glTF's perceptual roughness r, GGX α = r²): at or below
    /// [`crate::glossy::MIRROR_ROUGHNESS`] a mirror, above it glossy (sampled rays).
    pub roughness: f32,
    /// How much of the base colour (texture × vertex colour) tints k_s and k_r: 0 leaves them as
    /// given, 1 multiplies them by it (glTF's metallic, where the mirror colour is the albedo).
    pub specular_tint: f32,
    /// Index into `Scene::textures` of a base-colour texture that multiplies k_d and k_a.
    pub base_color_texture: Option<usize>,
    /// Shading method; `None` takes the scene's default.
    pub shading: Option<Shading>,
    /// A transparent material (glass, water): light refracts into it by Snell's law and splits
    /// by Fresnel at its surface; `None` is opaque.
    pub dielectric: Option<Dielectric>,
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
            specular_tint: 0.0,
            base_color_texture: None,
            shading: None,
            dielectric: None,
        }
    }
}

impl Material {
    /// k_s and k_r at a point whose base colour (texture × vertex colour) is `base`.
    pub fn tinted_specular_and_reflectivity(&self, base: Vec3) -> (Vec3, Vec3) {
        if self.specular_tint == 0.0 {
            return (self.specular, self.reflectivity);
        }
        let tint = Vec3::ONE.lerp(base, self.specular_tint);
        (self.specular * tint, self.reflectivity * tint)
    }

    /// True when a hit on this material spawns a reflection ray.
    pub fn is_reflective(&self) -> bool {
        self.reflectivity.max_element() > 0.0
    }

    /// True when the material has a specular lobe worth evaluating.
    pub fn has_specular(&self) -> bool {
        self.specular.max_element() > 0.0
    }

    /// Maps a glTF metallic-roughness material onto the lecture's model (documented in README.md).
    ///
    /// In the lecture's units k_d is the fraction of light reflected and a glTF light of I
    /// candela is I_p = I/π (see [`crate::light::Light::from_photometric`]), so metallic 0 and
    /// roughness 1 is pure Lambert, k_d = albedo, no specular, no mirror, and a point light of I
    /// candela gives L = albedo · (I/π) · max(0, n·l) / r², glTF's albedo/π BRDF.
    pub fn from_metallic_roughness(
        name: String,
        base_color: Vec3,
        metallic: f32,
        roughness: f32,
    ) -> Material {
        let metallic = metallic.clamp(0.0, 1.0);
        let roughness = roughness.clamp(0.0, 1.0);
        let diffuse = base_color * (1.0 - metallic);
        let f0 = Vec3::splat(0.04).lerp(base_color, metallic);
        let (specular, shininess) = if metallic == 0.0 && roughness == 1.0 {
            (Vec3::ZERO, 1.0)
        } else {
            // Beckmann roughness alpha = roughness², the Blinn/Phong exponent that matches it is
            // 2/alpha² - 2; the (n + 2)/2π factor normalises the Phong lobe, and I_p carries
            // the 1/π.
            let alpha = (roughness * roughness).max(1e-3);
            let n = (2.0 / (alpha * alpha) - 2.0).clamp(1.0, 1.0e4);
            (f0 * (n + 2.0) / 2.0, n)
        };
        Material {
            name,
            ambient: Vec3::ZERO,
            diffuse,
            specular,
            shininess,
            // A metal reflects its base colour; its roughness spreads the reflection into the
            // GGX lobe (sampled rays) instead of dimming a mirror.
            reflectivity: base_color * metallic,
            roughness,
            specular_tint: metallic,
            base_color_texture: None,
            shading: None,
            dielectric: None,
        }
    }
}

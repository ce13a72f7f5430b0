//! Light sources (point, spot, directional, area) and the distance attenuation the lecture's model applies.
//!
//! The folder: the punctual lights and attenuation here ([`Light`]), area lights (`area`) and the
//! environment at infinity (`environment`); for the path integrator's choice of one light
//! among many, a power table (`power`) and a light tree (`tree`) over emission bounds (`cone`);
//! a box tree to find the area lights a ray meets (`area_tree`).

pub mod area;
pub mod area_tree;
pub mod cone;
pub mod environment;
pub mod power;
pub mod tree;

use glam::Vec3;

use crate::light::area::AreaLight;

/// The shape of a light's emission.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// Emits equally in every direction from `position`.
    Point,
    /// A point light restricted to a cone around `direction`, with glTF's smooth falloff
    /// between the cosines of the inner and outer cone angles.
    Spot { cos_inner: f32, cos_outer: f32 },
    /// Parallel light travelling along `direction`, from infinitely far away.
    Directional,
    /// A rectangle, disk or sphere centred on `position` (soft shadows).
    Area(AreaLight),
}

/// One light source, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// Name, for messages.
    pub name: String,
    /// Point, spot or directional.
    pub kind: LightKind,
    /// World position (unused by directional lights).
    pub position: Vec3,
    /// Unit direction the light travels in (spot and directional).
    pub direction: Vec3,
    /// I_p per colour channel (glTF: colour × intensity in candela or lux, over π; see
    /// [`Light::from_photometric`]).
    pub intensity: Vec3,
    /// Whether shadow rays are traced towards this light.
    pub casts_shadows: bool,
}

impl Light {
    /// The lecture's I_p of a physical intensity (candela for point and spot lights, lux for
    /// directional ones, per channel): I/π, because the model multiplies I_p by k_d, the fraction
    /// of light reflected, where physics multiplies I by the Lambert BRDF albedo/π.
    pub fn from_photometric(intensity: Vec3) -> Vec3 {
        intensity * std::f32::consts::FRAC_1_PI
    }

    /// The cone factor of a spot light towards a point lit along `to_point` (unit, light → point).
    pub fn cone_factor(&self, to_point: Vec3) -> f32 {
        match self.kind {
            LightKind::Spot {
                cos_inner,
                cos_outer,
            } => {
                let cos_angle = self.direction.dot(to_point);
                let scale = 1.0 / (cos_inner - cos_outer).max(1e-3);
                let t = ((cos_angle - cos_outer) * scale).clamp(0.0, 1.0);
                t * t
            }
            _ => 1.0,
        }
    }
}

/// How light intensity falls off with distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Attenuation {
    /// The lecture's 1/(r + K), r the distance from the viewer to the surface.
    Lecture { k: f32 },
    /// Physical point light: 1/d², d the distance from the light to the surface.
    InverseSquare,
    /// No falloff.
    None,
}

impl Default for Attenuation {
    fn default() -> Self {
        Attenuation::Lecture { k: 1.0 }
    }
}

impl Attenuation {
    /// The factor multiplying I_p for a surface `viewer_distance` from the viewer and
    /// `light_distance` from a positional light (`None` for a directional light, which
    /// is never attenuated by its own distance).
    pub fn factor(self, viewer_distance: f32, light_distance: Option<f32>) -> f32 {
        match self {
            Attenuation::Lecture { k } => 1.0 / (viewer_distance + k).max(f32::MIN_POSITIVE),
            Attenuation::InverseSquare => match light_distance {
                Some(d) => 1.0 / (d * d).max(f32::MIN_POSITIVE),
                None => 1.0,
            },
            Attenuation::None => 1.0,
        }
    }
}

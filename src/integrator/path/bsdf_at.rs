//! The BSDF of a surface point, its textures looked up: glass (with the indices on either side
//! from the media the path is in), glTF's metallic-roughness BRDF, or the lecture's material as
//! modified Phong (each of the last two as Lambert where it has no specular or mirror part); a
//! glTF material with a clear coat or sheen as the layered BSDF.

use glam::Vec3;

use crate::integrator::shade::{base_color, film_at, glass_at, parameters_at};
use crate::integrator::surface::SurfacePoint;
use crate::material::Dielectric;
use crate::material::bsdf::dielectric::SmoothDielectric;
use crate::material::bsdf::gltf::GltfBsdf;
use crate::material::bsdf::lambert::Lambert;
use crate::material::bsdf::layered::LayeredBsdf;
use crate::material::bsdf::phong::ModifiedPhong;
use crate::material::bsdf::rough_dielectric::RoughDielectric;
use crate::material::bsdf::{Bsdf, Frame};
use crate::material::dielectric::Media;
use crate::material::glossy::MIRROR_ROUGHNESS;
use crate::material::{MetallicRoughness, Model};
use crate::scene::Scene;

/// The scattering at `sp` for a path travelling in `media` (traced by one colour channel
/// `channel` where it met dispersive glass), with the glass whose media a path that crosses
/// the surface enters or leaves ([`Media::beyond`]; `None` for every other surface, which no
/// path crosses by scattering). `None`: an unlit glTF surface, which only shows its colour.
pub fn bsdf_at(
    scene: &Scene,
    sp: &SurfacePoint,
    media: &Media,
    channel: Option<usize>,
) -> Option<(Bsdf, Option<Dielectric>)> {
    if let Some(glass) = glass_at(scene, sp) {
        return Some((glass_bsdf(scene, sp, (media, channel), &glass), Some(glass)));
    }
    let material = &scene.materials[sp.material];
    let bsdf = match &material.model {
        Model::MetallicRoughness(m) if m.unlit => return None,
        Model::MetallicRoughness(m) if is_lambert(m) => Bsdf::Lambert(Lambert {
            albedo: m.base_color * base_color(scene, sp),
        }),
        Model::MetallicRoughness(m) => {
            let mut material = parameters_at(scene, sp, m);
            let base = m.base_color * base_color(scene, sp);
            // The shading frame the path integrator uses for a surface that does not transmit.
            let frame = Frame::around(sp.shading_normal);
            if let Some(a) = &mut material.anisotropy {
                a.direction = frame.to_local(a.direction);
            }
            if !material.layers.is_empty() {
                Bsdf::Layered(LayeredBsdf {
                    base: GltfBsdf { material, base },
                    coat_normal: frame.to_local(sp.coat_normal),
                })
            } else if material.metallic == 0.0
                && material.specular == 0.0
                && material
                    .diffuse_transmission
                    .is_none_or(|d| d.factor <= 0.0)
            {
                // Appendix B without its specular layer is (1 − transmission)·base/π.
                Bsdf::Lambert(Lambert {
                    albedo: base * (1.0 - material.transmission),
                })
            } else {
                Bsdf::Gltf(GltfBsdf { material, base })
            }
        }
        Model::Lecture => {
            let diffuse = material.diffuse * base_color(scene, sp);
            if material.specular == Vec3::ZERO && material.reflectivity == Vec3::ZERO {
                Bsdf::Lambert(Lambert { albedo: diffuse })
            } else {
                Bsdf::Phong(ModifiedPhong {
                    diffuse,
                    specular: material.specular,
                    shininess: material.shininess,
                    reflectivity: material.reflectivity,
                    roughness: material.roughness,
                })
            }
        }
    };
    Some((bsdf, None))
}

/// Whether `m` is Lambert's BRDF wherever it is read: with no metallic, specular or
/// transmission factor (which its textures only scale), no layer and no diffuse transmission,
/// Appendix B leaves
/// base/π, the branch below reached without reading the material's textures.
fn is_lambert(m: &MetallicRoughness) -> bool {
    m.metallic == 0.0
        && m.specular == 0.0
        && m.transmission == 0.0
        && m.layers.is_empty()
        && m.diffuse_transmission.is_none()
}

/// The interface of `glass` at `sp` for a path in `media` (at `channel`'s indices through
/// dispersive glass): smooth, or rough where a glTF material's roughness (factor × texture)
/// passes [`MIRROR_ROUGHNESS`] (KHR_materials_transmission's BTDF shares the BRDF's roughness;
/// the lecture's glass is smooth).
fn glass_bsdf(
    scene: &Scene,
    sp: &SurfacePoint,
    (media, channel): (&Media, Option<usize>),
    glass: &Dielectric,
) -> Bsdf {
    let n2 = if glass.thin_walled {
        glass.ior
    } else {
        media
            .beyond(glass, sp.material, sp.front_face)
            .ior_at(channel)
    };
    let n1 = media.ior_at(channel);
    let (transmission, thin_walled) = (glass.transmission, glass.thin_walled);
    let roughness = scene.materials[sp.material]
        .gltf()
        .map_or(0.0, |m| parameters_at(scene, sp, m).roughness);
    if roughness > MIRROR_ROUGHNESS {
        return Bsdf::RoughDielectric(RoughDielectric {
            n1,
            n2,
            alpha: roughness * roughness,
            transmission,
            thin_walled,
            film: film_at(scene, sp, glass),
        });
    }
    Bsdf::Dielectric(SmoothDielectric {
        n1,
        n2,
        transmission,
        thin_walled,
        film: film_at(scene, sp, glass),
    })
}

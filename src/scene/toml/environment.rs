//! `[environment]`: a uniform `color` or an equirectangular `file` (.hdr, .exr) of radiance
//! around the scene, scaled by `intensity`, the map turned `rotate` degrees about +Y, lighting
//! diffuse surfaces with `samples` rays per shading point.

use glam::Vec3;

use super::Builder;
use super::paths;
use super::schema::EnvironmentTable;
use crate::light::environment::Environment;
use crate::scene::environment_map::{EnvironmentRadianceSource, environment};

impl Builder<'_> {
    pub(super) fn environment(&mut self, t: EnvironmentTable) -> Result<Environment, String> {
        let what = "[environment]";
        let path;
        let source = match (&t.color, &t.file) {
            (Some(_), Some(_)) => {
                return Err(format!("{what}: give `color` or `file`, not both"));
            }
            (None, Some(file)) => {
                path = paths::resolve(self.source, &format!("{what}: `file`"), file)?;
                EnvironmentRadianceSource::File(&path)
            }
            (color, None) => {
                if t.rotate.is_some() {
                    return Err(format!(
                        "{what}: `rotate` has no effect here: it only applies to a `file`"
                    ));
                }
                EnvironmentRadianceSource::Color(color.as_ref().map_or(Vec3::ONE, |c| c.0))
            }
        };
        environment(
            source,
            t.intensity.map_or(1.0, |i| i.0),
            t.rotate.map_or(0.0, |r| r.0),
            t.samples,
        )
        .map_err(|e| format!("{what}: {e}"))
    }
}

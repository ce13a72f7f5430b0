//! The integrators a user can choose between, by name: the lecture's Whitted tree, or the path
//! integrator's light that bounces.

/// Which integrator renders: the lecture's Whitted tree, or light that bounces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Direct light, mirror, glass and glossy rays (the default).
    #[default]
    Whitted,
    /// Unidirectional path tracing with next-event estimation and MIS.
    Path,
}

impl IntegratorKind {
    /// The name users write (`--integrator`, `[render] integrator`).
    pub fn name(self) -> &'static str {
        match self {
            IntegratorKind::Whitted => "whitted",
            IntegratorKind::Path => "path",
        }
    }

    /// The kind a user named, if any.
    pub fn from_name(name: &str) -> Option<IntegratorKind> {
        match name {
            "whitted" => Some(IntegratorKind::Whitted),
            "path" => Some(IntegratorKind::Path),
            _ => None,
        }
    }
}

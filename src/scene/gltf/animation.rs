//! glTF animations sampled at a time: every channel that moves a node's translation, rotation or
//! scale, interpolated as the specification says — STEP holds the previous key, LINEAR lerps
//! vectors and slerps quaternions along the shorter arc, CUBICSPLINE evaluates the Hermite spline
//! with the keys' in- and out-tangents scaled by the key interval (quaternions normalized after)
//! — and clamped to the first and last keys outside their range. All animations of the file play
//! together. Morph-target weights are not animated (a warning says so).

use glam::{Quat, Vec3, Vec4};
use gltf::json::{
    self,
    accessor::Type,
    animation::{Interpolation, Property},
    validation::Checked,
};

use super::Res;
use super::accessor::{read_keyframes, read_scalars};
use super::buffers::Buffers;

/// What a channel moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    /// The node's translation.
    Translation,
    /// The node's rotation (a unit quaternion x, y, z, w).
    Rotation,
    /// The node's scale.
    Scale,
}

/// How values between keys are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// The previous key's value.
    Step,
    /// Linear (slerp for rotations).
    Linear,
    /// Cubic Hermite spline through the keys with their tangents.
    CubicSpline,
}

/// One animated property of one node.
#[derive(Clone, Debug, PartialEq)]
pub struct Channel {
    /// The node moved.
    pub node: usize,
    /// Which of its properties.
    pub path: Path,
    /// Interpolation.
    pub mode: Mode,
    /// Key times, increasing.
    pub times: Vec<f32>,
    /// Key values; for CUBICSPLINE three per key: in-tangent, value, out-tangent.
    pub values: Vec<Vec4>,
}

/// A node's animated properties at one time (`None`: the node's own).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Translation.
    pub translation: Option<Vec3>,
    /// Rotation.
    pub rotation: Option<Quat>,
    /// Scale.
    pub scale: Option<Vec3>,
}

/// Every node-moving channel of the file, checked; warnings for what is not animated.
pub fn channels(
    root: &json::Root,
    buffers: &Buffers,
    warnings: &mut Vec<String>,
) -> Res<Vec<Channel>> {
    let mut out = Vec::new();
    let mut weights = 0;
    for (a, animation) in root.animations.iter().enumerate() {
        for (c, channel) in animation.channels.iter().enumerate() {
            let what = format!("animation {a} channel {c}");
            let path = match channel.target.path {
                Checked::Valid(Property::Translation) => Path::Translation,
                Checked::Valid(Property::Rotation) => Path::Rotation,
                Checked::Valid(Property::Scale) => Path::Scale,
                Checked::Valid(Property::MorphTargetWeights) => {
                    weights += 1;
                    continue;
                }
                Checked::Invalid => return Err(format!("{what}: invalid target path")),
            };
            let node = channel.target.node.value();
            if node >= root.nodes.len() {
                return Err(format!("{what}: node {node} does not exist"));
            }
            let sampler = animation
                .samplers
                .get(channel.sampler.value())
                .ok_or_else(|| {
                    format!("{what}: sampler {} does not exist", channel.sampler.value())
                })?;
            let mode = match sampler.interpolation {
                Checked::Valid(Interpolation::Step) => Mode::Step,
                Checked::Valid(Interpolation::Linear) => Mode::Linear,
                Checked::Valid(Interpolation::CubicSpline) => Mode::CubicSpline,
                Checked::Invalid => return Err(format!("{what}: invalid interpolation")),
            };
            let times = read_scalars(root, buffers, sampler.input.value())
                .map_err(|e| format!("{what}: input: {e}"))?;
            let kind = if path == Path::Rotation {
                Type::Vec4
            } else {
                Type::Vec3
            };
            let values: Vec<Vec4> = read_keyframes(root, buffers, sampler.output.value(), kind)
                .map_err(|e| format!("{what}: output: {e}"))?
                .into_iter()
                .map(Vec4::from_array)
                .collect();
            let per_key = if mode == Mode::CubicSpline { 3 } else { 1 };
            if times.is_empty()
                || values.len() != per_key * times.len()
                || (mode == Mode::CubicSpline && times.len() < 2)
            {
                return Err(format!(
                    "{what}: {} key times need {} output values, found {}",
                    times.len(),
                    per_key * times.len(),
                    values.len()
                ));
            }
            let finite =
                times.iter().all(|t| t.is_finite()) && values.iter().all(|v| v.is_finite());
            let increasing = times.windows(2).all(|w| w[0] < w[1]);
            if !finite || !increasing {
                return Err(format!(
                    "{what}: key times must be finite and strictly increasing, and values finite"
                ));
            }
            out.push(Channel {
                node,
                path,
                mode,
                times,
                values,
            });
        }
    }
    if weights > 0 {
        warnings.push(format!(
            "{weights} morph-target weight channel(s) are not animated (morph targets are ignored)"
        ));
    }
    Ok(out)
}

/// Spherical linear interpolation along the shorter arc (glTF 2.0, Appendix C): with
/// d = a·b, θ = arccos|d|, the result is sin((1−t)θ)/sin θ · a + sign(d)·sin(tθ)/sin θ · b.
pub fn slerp(a: Vec4, b: Vec4, t: f32) -> Vec4 {
    let d = a.dot(b);
    let (b, d) = if d < 0.0 { (-b, -d) } else { (b, d) };
    if d > 1.0 - 1e-6 {
        // Nearly the same rotation: the formula's 0/0 tends to the linear blend.
        return (a + (b - a) * t).normalize_or_zero();
    }
    let theta = d.min(1.0).acos();
    let s = theta.sin();
    a * (((1.0 - t) * theta).sin() / s) + b * ((t * theta).sin() / s)
}

impl Channel {
    /// The channel's value at time `t`.
    pub fn sample(&self, t: f32) -> Vec4 {
        let n = self.times.len();
        let value = |k: usize| match self.mode {
            Mode::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        };
        if n == 1 || t <= self.times[0] {
            return value(0);
        }
        if t >= self.times[n - 1] {
            return value(n - 1);
        }
        let k = self.times.partition_point(|&key| key <= t) - 1;
        let (t0, t1) = (self.times[k], self.times[k + 1]);
        let dt = t1 - t0;
        let u = (t - t0) / dt;
        let rotation = self.path == Path::Rotation;
        match self.mode {
            Mode::Step => value(k),
            Mode::Linear if rotation => slerp(value(k), value(k + 1), u),
            Mode::Linear => value(k) + (value(k + 1) - value(k)) * u,
            Mode::CubicSpline => {
                let (u2, u3) = (u * u, u * u * u);
                let out_tangent = self.values[3 * k + 2] * dt;
                let in_tangent = self.values[3 * (k + 1)] * dt;
                let v = value(k) * (2.0 * u3 - 3.0 * u2 + 1.0)
                    + out_tangent * (u3 - 2.0 * u2 + u)
                    + value(k + 1) * (-2.0 * u3 + 3.0 * u2)
                    + in_tangent * (u3 - u2);
                if rotation { v.normalize_or_zero() } else { v }
            }
        }
    }
}

/// Every node's animated properties at time `t` (index = node).
pub fn pose(channels: &[Channel], node_count: usize, t: f32) -> Vec<Pose> {
    let mut poses = vec![Pose::default(); node_count];
    for channel in channels {
        let v = channel.sample(t);
        let pose = &mut poses[channel.node];
        match channel.path {
            Path::Translation => pose.translation = Some(v.truncate()),
            Path::Rotation => pose.rotation = Some(Quat::from_vec4(v)),
            Path::Scale => pose.scale = Some(v.truncate()),
        }
    }
    poses
}

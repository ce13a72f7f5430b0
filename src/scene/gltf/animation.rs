//! glTF animations sampled at a time: every channel that moves a node's translation, rotation or
//! scale, interpolated as the specification says — STEP holds the previous key, LINEAR lerps
//! vectors and slerps quaternions along the shorter arc, CUBICSPLINE evaluates the Hermite spline
//! with the keys' in- and out-tangents scaled by the key interval (quaternions normalized after)
//! — and clamped to the first and last keys outside their range. All animations of the file play
//! together, or the one chosen (`--animation`). Morph-target weight channels are sampled the same way, each weight on its own
//! (glTF 2.0 §3.11: one scalar per target a key, CUBICSPLINE's tangents per target too).

use std::ops::{Add, Mul, Sub};

use glam::{Quat, Vec3, Vec4};
use gltf::json::{
    self,
    accessor::Type,
    animation::{Interpolation, Property},
    validation::Checked,
};

use super::Res;
use super::accessor::{read_keyframes, read_scalars, read_weight_keys};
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

/// A channel of morph-target weights: `width` weights a key (one per target of the node's mesh).
#[derive(Clone, Debug, PartialEq)]
pub struct WeightsChannel {
    /// The node whose mesh's weights move.
    pub node: usize,
    /// Interpolation.
    pub mode: Mode,
    /// Key times, increasing.
    pub times: Vec<f32>,
    /// Weights a key: the number of morph targets.
    pub width: usize,
    /// `width` weights a key, key after key; for CUBICSPLINE three blocks of `width` per key:
    /// in-tangents, values, out-tangents.
    pub values: Vec<f32>,
}

/// Every animation channel of a file, read and checked once.
pub struct Channels {
    /// Those that move nodes.
    pub moves: Vec<Channel>,
    /// Those that move morph-target weights.
    pub weights: Vec<WeightsChannel>,
    /// What cannot be animated.
    pub warnings: Vec<String>,
}

impl Channels {
    /// The channels of the file `root` with buffers `buffers` (of animation `only` alone, or of
    /// all); `targets(node)`: how many morph targets the node's mesh has, if it has a mesh.
    pub fn read(
        root: &json::Root,
        buffers: &Buffers,
        only: Option<usize>,
        targets: impl Fn(usize) -> Option<usize>,
    ) -> Res<Channels> {
        let mut warnings = Vec::new();
        let (moves, weights) = channels(root, buffers, only, targets, &mut warnings)?;
        Ok(Channels {
            moves,
            weights,
            warnings,
        })
    }
}

/// The file's animation channels, checked: those that move nodes and those that move
/// morph-target weights (`targets(node)`: how many morph targets the node's mesh has, if it
/// has a mesh); warnings for what cannot be animated.
fn channels(
    root: &json::Root,
    buffers: &Buffers,
    only: Option<usize>,
    targets: impl Fn(usize) -> Option<usize>,
    warnings: &mut Vec<String>,
) -> Res<(Vec<Channel>, Vec<WeightsChannel>)> {
    let mut moves = Vec::new();
    let mut weights = Vec::new();
    let chosen = root
        .animations
        .iter()
        .enumerate()
        .filter(|(a, _)| only.is_none_or(|o| o == *a));
    for (a, animation) in chosen {
        for (c, channel) in animation.channels.iter().enumerate() {
            let what = format!("animation {a} channel {c}");
            let path = match channel.target.path {
                Checked::Valid(Property::Translation) => Some(Path::Translation),
                Checked::Valid(Property::Rotation) => Some(Path::Rotation),
                Checked::Valid(Property::Scale) => Some(Path::Scale),
                Checked::Valid(Property::MorphTargetWeights) => None,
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
            let sampled = Sampled {
                root,
                buffers,
                sampler,
                keys: Keys::read(root, buffers, sampler, &what)?,
                what: &what,
            };
            match path {
                Some(path) => moves.push(sampled.node_channel(node, path)?),
                None => match targets(node).filter(|&n| n > 0) {
                    Some(width) => weights.push(sampled.weights_channel(node, width)?),
                    None => warnings.push(format!(
                        "{what} animates the morph-target weights of node {node}, whose mesh \
                         has no morph targets: skipped"
                    )),
                },
            }
        }
    }
    Ok((moves, weights))
}

/// A sampler's interpolation and key times, checked.
struct Keys {
    mode: Mode,
    times: Vec<f32>,
}

impl Keys {
    fn read(
        root: &json::Root,
        buffers: &Buffers,
        sampler: &json::animation::Sampler,
        what: &str,
    ) -> Res<Keys> {
        let mode = match sampler.interpolation {
            Checked::Valid(Interpolation::Step) => Mode::Step,
            Checked::Valid(Interpolation::Linear) => Mode::Linear,
            Checked::Valid(Interpolation::CubicSpline) => Mode::CubicSpline,
            Checked::Invalid => return Err(format!("{what}: invalid interpolation")),
        };
        let times = read_scalars(root, buffers, sampler.input.value())
            .map_err(|e| format!("{what}: input: {e}"))?;
        Ok(Keys { mode, times })
    }

    /// An error unless there are `values` outputs of `width` numbers for the keys (three a key
    /// for CUBICSPLINE, which needs two keys), the times finite and increasing and the values
    /// finite (`finite`).
    fn check(&self, values: usize, width: usize, finite: bool, what: &str) -> Res<()> {
        let per_key = if self.mode == Mode::CubicSpline { 3 } else { 1 };
        let needed = (per_key * self.times.len()).checked_mul(width);
        if self.times.is_empty()
            || needed != Some(values)
            || (self.mode == Mode::CubicSpline && self.times.len() < 2)
        {
            return Err(format!(
                "{what}: {} key times need {} output values, found {values}",
                self.times.len(),
                needed.map_or_else(|| "too many".to_string(), |n| n.to_string()),
            ));
        }
        let finite = finite && self.times.iter().all(|t| t.is_finite());
        let increasing = self.times.windows(2).all(|w| w[0] < w[1]);
        if !finite || !increasing {
            return Err(format!(
                "{what}: key times must be finite and strictly increasing, and values finite"
            ));
        }
        Ok(())
    }
}

/// A sampler being read for one channel: where its accessors are, its keys, and the channel's
/// name in messages.
struct Sampled<'a> {
    root: &'a json::Root,
    buffers: &'a Buffers,
    sampler: &'a json::animation::Sampler,
    keys: Keys,
    what: &'a str,
}

impl Sampled<'_> {
    /// A channel that moves `node`'s translation, rotation or scale (`path`).
    fn node_channel(self, node: usize, path: Path) -> Res<Channel> {
        let kind = if path == Path::Rotation {
            Type::Vec4
        } else {
            Type::Vec3
        };
        let output = self.sampler.output.value();
        let values: Vec<Vec4> = read_keyframes(self.root, self.buffers, output, kind)
            .map_err(|e| format!("{}: output: {e}", self.what))?
            .into_iter()
            .map(Vec4::from_array)
            .collect();
        let finite = values.iter().all(|v| v.is_finite());
        self.keys.check(values.len(), 1, finite, self.what)?;
        Ok(Channel {
            node,
            path,
            mode: self.keys.mode,
            times: self.keys.times,
            values,
        })
    }

    /// A channel that moves the `width` morph-target weights of `node`'s mesh.
    fn weights_channel(self, node: usize, width: usize) -> Res<WeightsChannel> {
        let output = self.sampler.output.value();
        let values = read_weight_keys(self.root, self.buffers, output)
            .map_err(|e| format!("{}: output: {e}", self.what))?;
        let finite = values.iter().all(|v| v.is_finite());
        self.keys.check(values.len(), width, finite, self.what)?;
        Ok(WeightsChannel {
            node,
            mode: self.keys.mode,
            times: self.keys.times,
            width,
            values,
        })
    }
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

/// Where a time falls among a channel's keys.
enum Segment {
    /// On (or outside the range, clamped to) key `k`.
    Key(usize),
    /// Between keys `k` and `k + 1`, a fraction `u` of the interval `dt` past key `k`.
    Between { k: usize, u: f32, dt: f32 },
}

/// Finds `t` among `times` (increasing, not empty).
fn segment(times: &[f32], t: f32) -> Segment {
    let n = times.len();
    if n == 1 || t <= times[0] {
        return Segment::Key(0);
    }
    if t >= times[n - 1] {
        return Segment::Key(n - 1);
    }
    let k = times.partition_point(|&key| key <= t) - 1;
    let (t0, t1) = (times[k], times[k + 1]);
    let dt = t1 - t0;
    Segment::Between {
        k,
        u: (t - t0) / dt,
        dt,
    }
}

/// The linear blend a + (b − a)·u.
fn lerp<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f32, Output = T>>(
    a: T,
    b: T,
    u: f32,
) -> T {
    a + (b - a) * u
}

/// The cubic Hermite spline from `v0` (out-tangent `m0`) to `v1` (in-tangent `m1`), tangents
/// already scaled by the key interval, at the fraction `u`.
fn hermite<T: Copy + Add<Output = T> + Mul<f32, Output = T>>(
    v0: T,
    m0: T,
    v1: T,
    m1: T,
    u: f32,
) -> T {
    let (u2, u3) = (u * u, u * u * u);
    v0 * (2.0 * u3 - 3.0 * u2 + 1.0)
        + m0 * (u3 - 2.0 * u2 + u)
        + v1 * (-2.0 * u3 + 3.0 * u2)
        + m1 * (u3 - u2)
}

impl Channel {
    /// The channel's value at time `t`.
    pub fn sample(&self, t: f32) -> Vec4 {
        let value = |k: usize| match self.mode {
            Mode::CubicSpline => self.values[3 * k + 1],
            _ => self.values[k],
        };
        let (k, u, dt) = match segment(&self.times, t) {
            Segment::Key(k) => return value(k),
            Segment::Between { k, u, dt } => (k, u, dt),
        };
        let rotation = self.path == Path::Rotation;
        match self.mode {
            Mode::Step => value(k),
            Mode::Linear if rotation => slerp(value(k), value(k + 1), u),
            Mode::Linear => lerp(value(k), value(k + 1), u),
            Mode::CubicSpline => {
                let out_tangent = self.values[3 * k + 2] * dt;
                let in_tangent = self.values[3 * (k + 1)] * dt;
                let v = hermite(value(k), out_tangent, value(k + 1), in_tangent, u);
                if rotation { v.normalize_or_zero() } else { v }
            }
        }
    }
}

impl WeightsChannel {
    /// The channel's `width` weights at time `t`.
    pub fn sample(&self, t: f32) -> Vec<f32> {
        let w = self.width;
        // Block `b` (a key's values, or for CUBICSPLINE one of its three blocks), weight `i`.
        let at = |block: usize, i: usize| self.values[block * w + i];
        let value_block = |k: usize| match self.mode {
            Mode::CubicSpline => 3 * k + 1,
            _ => k,
        };
        match segment(&self.times, t) {
            Segment::Key(k) => (0..w).map(|i| at(value_block(k), i)).collect(),
            Segment::Between { k, u, dt } => (0..w)
                .map(|i| match self.mode {
                    Mode::Step => at(k, i),
                    Mode::Linear => lerp(at(k, i), at(k + 1, i), u),
                    Mode::CubicSpline => hermite(
                        at(3 * k + 1, i),
                        at(3 * k + 2, i) * dt,
                        at(3 * k + 4, i),
                        at(3 * k + 3, i) * dt,
                        u,
                    ),
                })
                .collect(),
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

/// The animated morph-target weights of every node at time `t` (index = node; `None`: not
/// animated). Where several channels move one node's weights, the last wins.
pub fn weights(channels: &[WeightsChannel], node_count: usize, t: f32) -> Vec<Option<Vec<f32>>> {
    let mut out = vec![None; node_count];
    for channel in channels {
        if let Some(slot) = out.get_mut(channel.node) {
            *slot = Some(channel.sample(t));
        }
    }
    out
}

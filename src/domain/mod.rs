//! What every environment provides and every learner reads, with no domain named: the predicates a
//! domain knows (learned or given, arity, the parts of an object each reads), the `DomainSpec` a KB
//! is checked against, the `Trajectory` abduction reads, the neutral `Scene`, and RGBA images.
//! Architecture invariant: nothing here names a concrete domain; `envs/<name>` implements these.

pub mod codec;
mod interface;
pub mod manifest;
mod scene;

pub use interface::{Domain, Episode, GenError, Generated, LegTruth, Overlay};
pub use scene::{PartEncoding, Scene, SceneError, SceneObject, SceneSpec};

use serde::{Deserialize, Serialize};

/// One step of a running 64-bit hash: `v` mixed into `h` by splitmix64's finaliser. Seeded
/// draws that must not depend on an RNG's position (the forced reading noise) are built from it.
pub fn mix(h: u64, v: u64) -> u64 {
    let mut z = (h ^ v).wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Every number of a scene folded into `h`: the agent vector, then each object's id, parts and
/// pose (crops aside).
pub fn hash_scene(mut h: u64, s: &Scene) -> u64 {
    for &v in &s.agent {
        h = mix(h, v.to_bits() as u64);
    }
    for o in &s.objects {
        h = mix(h, o.id as u64);
        for &p in &o.parts {
            h = mix(h, p as u64);
        }
        for &v in &o.pose {
            h = mix(h, v.to_bits() as u64);
        }
    }
    h
}

/// Whether a predicate is perceived (learned from object features) or exact from the env.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PredicateKind {
    /// Perceived from object features by a classifier (`is-red/1`, `is-open/1`, `nextto/2`).
    Learned,
    /// Exact geometry or robot state the env exposes (`facing/1`, `holding/1`, `hands-free/0`).
    Given,
}

/// A predicate a domain knows: its name, arity and kind, and for a learned unary predicate which of
/// an object's discrete parts its classifier may read (PDSketch's `is-red = ??f(item-color)`).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct PredicateSpec {
    pub name: String,
    pub arity: usize,
    pub kind: PredicateKind,
    /// One flag per discrete part of a `SceneObject`; empty means every part.
    pub reads: Vec<bool>,
}

impl PredicateSpec {
    pub fn learned(name: impl Into<String>, arity: usize, reads: Vec<bool>) -> PredicateSpec {
        PredicateSpec {
            name: name.into(),
            arity,
            kind: PredicateKind::Learned,
            reads,
        }
    }
    pub fn given(name: impl Into<String>, arity: usize) -> PredicateSpec {
        PredicateSpec {
            name: name.into(),
            arity,
            kind: PredicateKind::Given,
            reads: Vec::new(),
        }
    }
    /// Whether the classifier may read part `k` of an object.
    pub fn reads_part(&self, k: usize) -> bool {
        self.reads.get(k).copied().unwrap_or(self.reads.is_empty())
    }
}

/// What a KB may refer to in a domain: its predicates, the sorts of mission parameters, and its
/// action names.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DomainSpec {
    pub name: &'static str,
    pub predicates: Vec<PredicateSpec>,
    /// Mission parameter sorts and their values (`colour` → red, green, …).
    pub sorts: Vec<(&'static str, Vec<&'static str>)>,
    pub actions: Vec<&'static str>,
    /// The shape of the domain's scenes: what network input sizes follow from.
    pub scene: SceneSpec,
    /// How many continuous numbers an action carries for learners (`Domain::action_values`):
    /// behaviour networks regress them beside the action's logits; 0 where actions are names.
    pub action_values: usize,
}

impl DomainSpec {
    pub fn predicate(&self, name: &str) -> Option<(usize, &PredicateSpec)> {
        self.predicates
            .iter()
            .enumerate()
            .find(|(_, p)| p.name == name)
    }
    /// Per domain predicate (by index): is it learned (perceived) rather than given?
    pub fn learned_mask(&self) -> Vec<bool> {
        self.predicates
            .iter()
            .map(|p| p.kind == PredicateKind::Learned)
            .collect()
    }
    pub fn sort(&self, name: &str) -> Option<&[&'static str]> {
        self.sorts
            .iter()
            .find(|(s, _)| *s == name)
            .map(|(_, v)| v.as_slice())
    }
}

/// One demonstration seen through a domain's predicates: what abduction and grading read.
/// Objects are indexed `0..n_objects()` and keep their index along the demo.
pub trait Trajectory {
    /// States `s_0 … s_T` (one more than actions).
    fn n_states(&self) -> usize;
    fn n_objects(&self) -> usize;
    fn object_name(&self, o: usize) -> String;
    /// Exact truth of domain predicate `pred` (an index into `DomainSpec::predicates`) at step `t`.
    fn truth(&self, t: usize, pred: u16, args: &[usize]) -> bool;
    /// The action taken between `s_t` and `s_{t+1}`.
    fn action(&self, t: usize) -> &'static str;
    /// Mission parameters by name (`C` → `red`).
    fn params(&self) -> Vec<(String, String)>;
    /// Whether the mission held at the end.
    fn success(&self) -> bool;
}

/// An 8-bit RGBA image, row-major, 4 bytes a pixel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RgbaImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<u8>,
}

impl RgbaImage {
    pub fn new(width: u32, height: u32, fill: [u8; 4]) -> RgbaImage {
        let mut pixels = Vec::with_capacity((width * height * 4) as usize);
        for _ in 0..width * height {
            pixels.extend_from_slice(&fill);
        }
        RgbaImage {
            width,
            height,
            pixels,
        }
    }
    pub fn get(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.pixels[i],
            self.pixels[i + 1],
            self.pixels[i + 2],
            self.pixels[i + 3],
        ]
    }
    pub fn set(&mut self, x: u32, y: u32, rgba: [u8; 4]) {
        if x < self.width && y < self.height {
            let i = ((y * self.width + x) * 4) as usize;
            self.pixels[i..i + 4].copy_from_slice(&rgba);
        }
    }
    /// Encodes as PNG.
    pub fn to_png(&self) -> Result<Vec<u8>, image::ImageError> {
        let mut out = Vec::new();
        image::write_buffer_with_format(
            &mut std::io::Cursor::new(&mut out),
            &self.pixels,
            self.width,
            self.height,
            image::ExtendedColorType::Rgba8,
            image::ImageFormat::Png,
        )?;
        Ok(out)
    }
}

//! The neutral scene learners and policies read: an agent vector and objects, each with a stable
//! id, discrete parts (any number), a pose of any dimension and optionally an image crop. A domain
//! says the sizes once (`SceneSpec`), so network input sizes follow from data, not constants.

use super::RgbaImage;
use serde::{Deserialize, Serialize};

/// The shape of a domain's scenes.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct SceneSpec {
    /// Length of `Scene::agent`.
    pub agent_dim: usize,
    /// For each discrete part of an object, how many values it takes (`0..n`).
    pub part_values: Vec<usize>,
    /// Length of `SceneObject::pose`.
    pub pose_dim: usize,
    /// Width and height of each object's crop, when the domain perceives objects as images.
    pub crop: Option<(u32, u32)>,
    /// How the behaviour networks read each discrete part (empty: every part as its raw value, as
    /// the BabyAI authors feed theirs).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub part_encoding: Vec<PartEncoding>,
}

/// How a discrete part enters a behaviour network's object row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PartEncoding {
    /// The value as one number.
    Raw,
    /// One indicator per value (a category: an object type, a colour).
    OneHot,
    /// The value's bits, lowest first (a set of flags: an object's states).
    Bits,
}

impl PartEncoding {
    /// How many numbers a part of `values` values takes.
    pub fn width(self, values: usize) -> usize {
        match self {
            PartEncoding::Raw => 1,
            PartEncoding::OneHot => values,
            PartEncoding::Bits => (usize::BITS - values.saturating_sub(1).leading_zeros()) as usize,
        }
    }
    /// Appends `value`'s encoding (a part of `values` values) to `out`.
    pub fn push(self, value: u16, values: usize, out: &mut Vec<f32>) {
        match self {
            PartEncoding::Raw => out.push(value as f32),
            PartEncoding::OneHot => {
                out.extend((0..values).map(|v| if v == value as usize { 1.0 } else { 0.0 }))
            }
            PartEncoding::Bits => {
                out.extend((0..self.width(values)).map(|b| ((value >> b) & 1) as f32))
            }
        }
    }
}

/// One object of a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneObject {
    /// Stable along an episode (survives pickup and drop).
    pub id: u32,
    /// Discrete parts (`(type, colour, state)` in a gridworld), each below its `part_values`.
    pub parts: Vec<u16>,
    pub pose: Vec<f32>,
    #[serde(skip)]
    pub crop: Option<RgbaImage>,
    /// Constant scenery the behaviour networks leave out (BabyAI's walls: absolute positions
    /// already encode them).
    #[serde(default)]
    pub scenery: bool,
}

/// What the learners see at one step.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    pub agent: Vec<f32>,
    pub objects: Vec<SceneObject>,
}

/// Why a scene does not fit its spec.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SceneError {
    #[error("agent vector has {got} entries, the domain's scenes have {want}")]
    AgentDim { got: usize, want: usize },
    #[error("object {id}: {got} parts, the domain's objects have {want}")]
    Parts { id: u32, got: usize, want: usize },
    #[error("object {id}: part {part} is {value}, the domain allows 0..{max}")]
    PartValue {
        id: u32,
        part: usize,
        value: u16,
        max: usize,
    },
    #[error("object {id}: pose has {got} entries, the domain's poses have {want}")]
    Pose { id: u32, got: usize, want: usize },
}

impl SceneSpec {
    /// Width of one object's feature row for the behaviour networks: its discrete parts, each as
    /// its encoding says, then its pose.
    pub fn item_dim(&self) -> usize {
        (0..self.part_values.len())
            .map(|i| self.encoding(i).width(self.part_values[i]))
            .sum::<usize>()
            + self.pose_dim
    }
    /// Which columns of an object row are one value's indicator (a one-hot part's), the rest
    /// numbers (raw codes, bits, the pose).
    pub fn indicator_columns(&self) -> Vec<bool> {
        let mut out = Vec::with_capacity(self.item_dim());
        for (i, &values) in self.part_values.iter().enumerate() {
            let e = self.encoding(i);
            out.extend(std::iter::repeat_n(
                e == PartEncoding::OneHot,
                e.width(values),
            ));
        }
        out.extend(std::iter::repeat_n(false, self.pose_dim));
        out
    }
    /// The encoding of part `i`.
    pub fn encoding(&self, i: usize) -> PartEncoding {
        self.part_encoding
            .get(i)
            .copied()
            .unwrap_or(PartEncoding::Raw)
    }
    /// Appends `o`'s feature row (its parts encoded, then its pose) to `out`.
    pub fn push_row(&self, o: &SceneObject, out: &mut Vec<f32>) {
        for (i, &p) in o.parts.iter().enumerate() {
            let values = self.part_values.get(i).copied().unwrap_or(0);
            self.encoding(i).push(p, values, out);
        }
        out.extend_from_slice(&o.pose);
    }
    /// Checks that `scene` has this spec's shape.
    pub fn validate(&self, scene: &Scene) -> Result<(), SceneError> {
        if scene.agent.len() != self.agent_dim {
            return Err(SceneError::AgentDim {
                got: scene.agent.len(),
                want: self.agent_dim,
            });
        }
        for o in &scene.objects {
            if o.parts.len() != self.part_values.len() {
                return Err(SceneError::Parts {
                    id: o.id,
                    got: o.parts.len(),
                    want: self.part_values.len(),
                });
            }
            for (part, (&value, &max)) in o.parts.iter().zip(&self.part_values).enumerate() {
                if value as usize >= max {
                    return Err(SceneError::PartValue {
                        id: o.id,
                        part,
                        value,
                        max,
                    });
                }
            }
            if o.pose.len() != self.pose_dim {
                return Err(SceneError::Pose {
                    id: o.id,
                    got: o.pose.len(),
                    want: self.pose_dim,
                });
            }
        }
        Ok(())
    }
}

impl Scene {
    /// The object with this id.
    pub fn object(&self, id: u32) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.id == id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> SceneSpec {
        SceneSpec {
            agent_dim: 2,
            part_values: vec![3, 2],
            pose_dim: 1,
            crop: None,
            part_encoding: Vec::new(),
        }
    }

    #[test]
    fn parts_are_encoded_as_the_spec_says() {
        let mut sp = SceneSpec {
            part_values: vec![3, 6],
            part_encoding: vec![PartEncoding::OneHot, PartEncoding::Bits],
            ..spec()
        };
        assert_eq!(sp.item_dim(), 3 + 3 + 1);
        let mut row = Vec::new();
        sp.push_row(&obj(1, vec![2, 5], vec![7.0]), &mut row);
        assert_eq!(row, vec![0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 7.0]);
        sp.part_encoding.clear();
        row.clear();
        sp.push_row(&obj(1, vec![2, 5], vec![7.0]), &mut row);
        assert_eq!((row, sp.item_dim()), (vec![2.0, 5.0, 7.0], 3));
        assert_eq!(PartEncoding::Bits.width(256), 8);
        assert_eq!(PartEncoding::Bits.width(257), 9);
    }

    fn obj(id: u32, parts: Vec<u16>, pose: Vec<f32>) -> SceneObject {
        SceneObject {
            id,
            parts,
            pose,
            crop: None,
            scenery: false,
        }
    }

    #[test]
    fn a_scene_of_the_wrong_shape_is_named() {
        let ok = Scene {
            agent: vec![0.0, 1.0],
            objects: vec![obj(4, vec![2, 1], vec![3.0])],
        };
        assert_eq!(spec().validate(&ok), Ok(()));
        assert_eq!(ok.object(4).map(|o| o.parts[0]), Some(2));
        let mut bad = ok.clone();
        bad.objects[0].parts[1] = 2;
        assert_eq!(
            spec().validate(&bad),
            Err(SceneError::PartValue {
                id: 4,
                part: 1,
                value: 2,
                max: 2
            })
        );
        let mut bad = ok.clone();
        bad.agent.pop();
        assert!(matches!(
            spec().validate(&bad),
            Err(SceneError::AgentDim { got: 1, want: 2 })
        ));
        let mut bad = ok;
        bad.objects[0].pose.clear();
        assert!(
            spec()
                .validate(&bad)
                .unwrap_err()
                .to_string()
                .contains("object 4")
        );
    }
}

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
    /// Width of one object's feature row: its discrete parts, then its pose.
    pub fn item_dim(&self) -> usize {
        self.part_values.len() + self.pose_dim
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
        }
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

//! Network inputs from BabyAI object-centric states: the robot vector and one row per object, raw
//! integer codes as floats (the authors do not normalise).

use crate::envs::babyai::state::ObjectState;
/// Robot features: x, y, dir and the carried object's code (the BabyAI scene's `agent_dim`).
pub const ROBOT_DIM: usize = 6;
/// Object features: type, colour, state, x, y (its `item_dim`).
pub const ITEM_DIM: usize = 5;

pub fn robot(s: &ObjectState) -> [f32; ROBOT_DIM] {
    [
        s.robot[0] as f32,
        s.robot[1] as f32,
        s.robot[2] as f32,
        s.holding[0] as f32,
        s.holding[1] as f32,
        s.holding[2] as f32,
    ]
}

pub fn item(s: &ObjectState, i: usize) -> [f32; ITEM_DIM] {
    let o = &s.objects[i];
    [
        o.code[0] as f32,
        o.code[1] as f32,
        o.code[2] as f32,
        o.pos[0] as f32,
        o.pos[1] as f32,
    ]
}

/// Appends the objects of `s` (indices `objs`, padded to `n` by repeating the first) to `out`.
pub fn push_items(s: &ObjectState, objs: &[usize], n: usize, out: &mut Vec<f32>) {
    for k in 0..n {
        let i = objs.get(k).or(objs.first()).copied().unwrap_or(0);
        if i < s.objects.len() {
            out.extend_from_slice(&item(s, i));
        } else {
            out.extend_from_slice(&[0.0; ITEM_DIM]);
        }
    }
}

/// The slot of object id `id` in `s.objects`.
pub fn slot_of(s: &ObjectState, id: usize) -> Option<usize> {
    s.objects.iter().position(|o| o.id as usize == id)
}

/// The objects the behaviour networks see: every object but the walls. In these single-room
/// layouts walls are constant scenery (24 of 28 objects) that absolute positions already encode;
/// leaving them out cuts the NLM's work about six-fold. Doors, which replace wall cells, stay.
pub fn scene_objects(s: &ObjectState) -> Vec<usize> {
    let v: Vec<usize> = (0..s.objects.len())
        .filter(|&i| s.objects[i].code[0] != 2)
        .collect();
    if v.is_empty() {
        (0..s.objects.len()).collect()
    } else {
        v
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_rows_have_the_widths_the_domain_s_scene_spec_gives_the_networks() {
        let scene = crate::envs::babyai::state::domain_spec().scene;
        assert_eq!(super::ROBOT_DIM, scene.agent_dim);
        assert_eq!(super::ITEM_DIM, scene.item_dim());
    }

    #[test]
    fn the_rows_are_the_babyai_scene_s_numbers() {
        use crate::domain::Domain;
        use crate::envs::babyai::{BabyAi, Task, Variant};
        let cfg = crate::demos::GenConfig::new(Task::Put, Variant::Gen, 5, 3);
        let ds = crate::demos::generate(&cfg, &indicatif::ProgressBar::hidden()).unwrap();
        let spec = BabyAi::spec().scene;
        for d in &ds.demos {
            for s in d.states() {
                let scene = BabyAi::scene(&s);
                spec.validate(&scene).unwrap();
                assert_eq!(super::robot(&s).to_vec(), scene.agent);
                for (i, o) in scene.objects.iter().enumerate() {
                    let row: Vec<f32> = o
                        .parts
                        .iter()
                        .map(|&p| p as f32)
                        .chain(o.pose.clone())
                        .collect();
                    assert_eq!(super::item(&s, i).to_vec(), row);
                }
            }
        }
    }
}

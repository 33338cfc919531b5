//! Network inputs: from a domain's `Scene` (the agent vector, one row per object: its discrete
//! parts as floats, then its pose; the authors do not normalise), and the same rows read straight
//! off BabyAI's object-centric states for the perception and the ABIL policy.

use crate::domain::Scene;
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

/// Appends the rows of `s`'s objects `objs` (discrete parts, then pose; padded to `n` by
/// repeating the first; zeros of width `item_dim` where there is none) to `out`.
pub fn push_scene_items(s: &Scene, objs: &[usize], n: usize, item_dim: usize, out: &mut Vec<f32>) {
    for k in 0..n {
        let i = objs.get(k).or(objs.first()).copied().unwrap_or(0);
        match s.objects.get(i) {
            Some(o) => {
                out.extend(o.parts.iter().map(|&p| p as f32));
                out.extend_from_slice(&o.pose);
            }
            None => out.extend(std::iter::repeat_n(0.0, item_dim)),
        }
    }
}

/// Width of an object row in `scenes` (0 when no scene has an object).
pub fn item_dim(scenes: &[&Scene]) -> usize {
    scenes
        .iter()
        .find_map(|s| s.objects.first())
        .map_or(0, |o| o.parts.len() + o.pose.len())
}

/// The slot of object id `id` in a scene.
pub fn scene_slot_of(s: &Scene, id: usize) -> Option<usize> {
    s.objects.iter().position(|o| o.id as usize == id)
}

/// The objects the behaviour networks see: every object but the scenery (all of them when
/// everything is scenery).
pub fn behaviour_objects(s: &Scene) -> Vec<usize> {
    let v: Vec<usize> = (0..s.objects.len())
        .filter(|&i| !s.objects[i].scenery)
        .collect();
    if v.is_empty() {
        (0..s.objects.len()).collect()
    } else {
        v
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
                let all: Vec<usize> = (0..s.objects.len()).collect();
                assert_eq!(super::scene_objects(&s), super::behaviour_objects(&scene));
                let (mut a, mut b) = (Vec::new(), Vec::new());
                super::push_items(&s, &all, all.len() + 2, &mut a);
                super::push_scene_items(&scene, &all, all.len() + 2, 5, &mut b);
                assert_eq!(a, b);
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

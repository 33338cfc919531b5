//! Network inputs: from a domain's `Scene` (the agent vector, one row per object: its discrete
//! parts as floats, then its pose; the authors do not normalise), and the same rows read straight
//! off BabyAI's object-centric states for the perception and the ABIL policy.

use crate::domain::Scene;
use crate::envs::babyai::state::ObjectState;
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
        // The authors' layout: robot (x, y, dir, carried code), objects (type, colour, state, x, y).
        let scene = crate::envs::babyai::state::domain_spec().scene;
        assert_eq!(6, scene.agent_dim);
        assert_eq!(5, scene.item_dim());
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
                let robot = [s.robot[0], s.robot[1], s.robot[2]]
                    .into_iter()
                    .chain(s.holding.map(i32::from))
                    .map(|v| v as f32)
                    .collect::<Vec<_>>();
                assert_eq!(robot, scene.agent);
                let all: Vec<usize> = (0..s.objects.len()).collect();
                assert_eq!(super::scene_objects(&s), super::behaviour_objects(&scene));
                // Each object's row, padded by repeating the first.
                let row = |i: usize| {
                    let o = &s.objects[i];
                    o.code
                        .map(f32::from)
                        .into_iter()
                        .chain(o.pos.map(|p| p as f32))
                        .collect::<Vec<_>>()
                };
                let expected: Vec<f32> = (0..all.len() + 2)
                    .flat_map(|k| row(if k < all.len() { k } else { 0 }))
                    .collect();
                let mut b = Vec::new();
                super::push_scene_items(&scene, &all, all.len() + 2, 5, &mut b);
                assert_eq!(expected, b);
            }
        }
    }
}

//! Network inputs from BabyAI object-centric states: the robot vector and one row per object, raw
//! integer codes as floats (the authors do not normalise).

use crate::envs::babyai::state::ObjectState;
use crate::nn::policy::{ITEM_DIM, ROBOT_DIM};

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

//! Network inputs from a domain's `Scene`: the agent vector, one row per object (its discrete
//! parts as floats, then its pose; the authors do not normalise).

use crate::domain::{Scene, SceneSpec};

/// Appends the rows of `s`'s objects `objs` (discrete parts encoded as `spec` says, then pose;
/// padded to `n` by repeating the first; zeros of `spec`'s row width where there is none) to `out`.
pub fn push_scene_items(s: &Scene, objs: &[usize], n: usize, spec: &SceneSpec, out: &mut Vec<f32>) {
    for k in 0..n {
        let i = objs.get(k).or(objs.first()).copied().unwrap_or(0);
        match s.objects.get(i) {
            Some(o) => spec.push_row(o, out),
            None => out.extend(std::iter::repeat_n(0.0, spec.item_dim())),
        }
    }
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

#[cfg(test)]
mod tests {
    use crate::domain::{Scene, SceneObject, SceneSpec};

    #[test]
    fn rows_are_parts_then_pose_padded_by_repeating_the_first_object() {
        let o = |id: u32, parts: Vec<u16>, pose: Vec<f32>, scenery: bool| SceneObject {
            id,
            parts,
            pose,
            crop: None,
            scenery,
        };
        let scene = Scene {
            agent: vec![1.0],
            objects: vec![
                o(7, vec![2, 0], vec![0.5], true),
                o(3, vec![1, 4], vec![2.0], false),
                o(9, vec![0, 1], vec![-1.0], false),
            ],
        };
        assert_eq!(super::behaviour_objects(&scene), vec![1, 2]);
        assert_eq!(super::scene_slot_of(&scene, 9), Some(2));
        let spec = SceneSpec {
            agent_dim: 1,
            part_values: vec![3, 5],
            pose_dim: 1,
            crop: None,
            part_encoding: Vec::new(),
        };
        assert_eq!(spec.item_dim(), 3);
        let mut rows = Vec::new();
        super::push_scene_items(&scene, &[1, 2], 3, &spec, &mut rows);
        assert_eq!(rows, vec![1.0, 4.0, 2.0, 0.0, 1.0, -1.0, 1.0, 4.0, 2.0]);
    }
}

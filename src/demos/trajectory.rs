//! A demo seen through its domain's predicates: the replayed states, their scenes and an id → slot
//! index per step, as the `Trajectory` abduction and grading read and the perception learns from.

use super::Demo;
use crate::domain::{Domain, Scene, Trajectory};

/// A demo with its states rebuilt.
pub struct DemoTrajectory<'a, D: Domain> {
    pub demo: &'a Demo<D>,
    pub states: Vec<D::State>,
    /// `states` as the domain's scenes (object slots as in the states).
    pub scenes: Vec<Scene>,
    names: Vec<String>,
    /// `slot[t][id]`: the object's index in `states[t]`.
    slot: Vec<Vec<Option<u16>>>,
}

impl<'a, D: Domain> DemoTrajectory<'a, D> {
    pub fn new(demo: &'a Demo<D>) -> DemoTrajectory<'a, D> {
        let states = demo.states();
        let scenes = states.iter().map(D::scene).collect();
        let names = demo.object_names();
        let slot = states
            .iter()
            .map(|s| {
                let mut v = vec![None; names.len()];
                for (i, id) in D::object_ids(s).into_iter().enumerate() {
                    if let Some(x) = v.get_mut(id) {
                        *x = Some(i as u16);
                    }
                }
                v
            })
            .collect();
        DemoTrajectory {
            demo,
            states,
            scenes,
            names,
            slot,
        }
    }
}

impl<D: Domain> DemoTrajectory<'_, D> {
    /// The slot of object `id` at step `t`.
    pub fn slot_of(&self, t: usize, id: usize) -> Option<usize> {
        self.slot[t].get(id).copied().flatten().map(usize::from)
    }
}

impl<D: Domain> Trajectory for DemoTrajectory<'_, D> {
    fn n_states(&self) -> usize {
        self.states.len()
    }
    fn n_objects(&self) -> usize {
        self.names.len()
    }
    fn object_name(&self, o: usize) -> String {
        self.names.get(o).cloned().unwrap_or_default()
    }
    fn truth(&self, t: usize, pred: u16, args: &[usize]) -> bool {
        let mut idx = [0usize; 4];
        for (k, &a) in args.iter().enumerate().take(4) {
            match self.slot[t].get(a).copied().flatten() {
                Some(i) => idx[k] = i as usize,
                None => return false,
            }
        }
        D::truth(&self.states[t], pred, &idx[..args.len().min(4)])
    }
    fn action(&self, t: usize) -> &'static str {
        D::action_name(self.demo.actions[t])
    }
    fn params(&self) -> Vec<(String, String)> {
        self.demo.params()
    }
    fn success(&self) -> bool {
        self.demo.success
    }
}

//! A demo seen through its domain's predicates: the replayed states and an id → slot index per
//! step, as the `Trajectory` abduction and grading read.

use super::Demo;
use crate::domain::{Domain, Trajectory};

/// A BabyAI demo with its states rebuilt.
pub type BabyAiTrajectory<'a> = DemoTrajectory<'a, crate::envs::babyai::BabyAi>;

/// A demo with its states rebuilt.
pub struct DemoTrajectory<'a, D: Domain> {
    pub demo: &'a Demo<D>,
    pub states: Vec<D::State>,
    names: Vec<String>,
    /// `slot[t][id]`: the object's index in `states[t]`.
    slot: Vec<Vec<Option<u16>>>,
}

impl<'a, D: Domain> DemoTrajectory<'a, D> {
    pub fn new(demo: &'a Demo<D>) -> DemoTrajectory<'a, D> {
        let states = demo.states();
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
            names,
            slot,
        }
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

//! A BabyAI demo as a `Trajectory`: its replayed object-centric states and exact predicates.

use super::state::{ObjectState, Predicate, predicates};
use crate::demos::Demo;
use crate::domain::Trajectory;

/// A demo with its states rebuilt and an id → slot index per step.
pub struct BabyAiTrajectory<'a> {
    pub demo: &'a Demo,
    pub states: Vec<ObjectState>,
    names: Vec<String>,
    /// `slot[t][id]`: the object's index in `states[t].objects`.
    slot: Vec<Vec<Option<u16>>>,
    preds: Vec<Predicate>,
}

impl<'a> BabyAiTrajectory<'a> {
    pub fn new(demo: &'a Demo) -> BabyAiTrajectory<'a> {
        let states = demo.states();
        let names = demo.object_names();
        let slot = states
            .iter()
            .map(|s| {
                let mut v = vec![None; names.len()];
                for (i, o) in s.objects.iter().enumerate() {
                    if let Some(x) = v.get_mut(o.id as usize) {
                        *x = Some(i as u16);
                    }
                }
                v
            })
            .collect();
        BabyAiTrajectory {
            demo,
            states,
            names,
            slot,
            preds: predicates().into_iter().map(|(p, _)| p).collect(),
        }
    }
}

impl Trajectory for BabyAiTrajectory<'_> {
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
        self.preds[pred as usize].holds(&self.states[t], &idx[..args.len().min(4)])
    }
    fn action(&self, t: usize) -> &'static str {
        self.demo.actions[t].name()
    }
    fn params(&self) -> Vec<(String, String)> {
        self.demo.mission.owned_params()
    }
    fn success(&self) -> bool {
        self.demo.success
    }
}

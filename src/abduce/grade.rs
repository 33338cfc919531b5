//! Grading an abduction against the env's ground truth: how many pseudo-labels are right, how right
//! the perception was on the same atoms, and whether each step got the operator the expert used.

use super::{Abduction, Perception};
use crate::demos::LegTruth;
use crate::domain::Trajectory;
use crate::kb::{Behaviour, KnowledgeBase};

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Counts {
    pub right: usize,
    pub total: usize,
}

impl Counts {
    pub fn add(&mut self, ok: bool) {
        self.right += ok as usize;
        self.total += 1;
    }
    pub fn merge(&mut self, o: Counts) {
        self.right += o.right;
        self.total += o.total;
    }
    /// Fraction right; 1 when there is nothing to grade.
    pub fn rate(&self) -> f64 {
        if self.total == 0 {
            1.0
        } else {
            self.right as f64 / self.total as f64
        }
    }
}

/// Pseudo-labels (weight > 0) against the truth, and the perception (thresholded at 0.5) on the
/// same atoms.
pub fn labels<T: Trajectory, P: Perception>(
    a: &Abduction,
    traj: &T,
    perception: &P,
) -> (Counts, Counts) {
    let mut labels = Counts::default();
    let mut perceived = Counts::default();
    for l in a.labels.iter().filter(|l| l.weight > 0.0) {
        let args: Vec<usize> = l.args.iter().map(|&x| x as usize).collect();
        let truth = traj.truth(l.t as usize, l.pred, &args);
        labels.add(l.value == truth);
        perceived.add((perception.prob(l.t as usize, l.pred, &args) >= 0.5) == truth);
    }
    (labels, perceived)
}

/// Per step: the abduced operator against the expert's leg. A step matches when both say
/// "navigate" (a learned operator) or both name the same primitive action, and the object the
/// expert aimed at is one of the operator's bound arguments.
pub fn segmentation<T: Trajectory>(
    a: &Abduction,
    kb: &KnowledgeBase,
    legs: &[LegTruth],
    traj: &T,
) -> Counts {
    let mut c = Counts::default();
    let mut start = 0usize;
    for leg in legs {
        for t in start..leg.end as usize {
            let Some(&e) = a.ops.get(t) else { break };
            let edge = &kb.edges[e];
            let terminal = leg.terminal && t + 1 == leg.end as usize;
            let binding = a.binding_at(t);
            let objects: Vec<usize> = edge
                .args
                .iter()
                .filter_map(|(v, _)| kb.vars.iter().position(|(w, _)| w == v))
                .map(|i| binding[i])
                .collect();
            let ok = match &edge.behaviour {
                Behaviour::Learned { .. } => !terminal && objects.contains(&(leg.target as usize)),
                Behaviour::Primitive { action, .. } => {
                    terminal
                        && action == traj.action(t)
                        && objects.contains(&(leg.acted_on as usize))
                }
            };
            c.add(ok);
        }
        start = leg.end as usize;
    }
    c
}

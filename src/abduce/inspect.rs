//! One demo laid out for inspection: every learned ground atom abduction labelled, as rows over
//! time, with the perceived probability, the abduced label and the env's truth side by side, the
//! segmentation and the fit cost. What the workbench's inspector and the Rerun recordings show;
//! disagreements between the three are the grounding errors a user hunts for.

use super::{Abduction, Abductor, Perception};
use crate::domain::Trajectory;
use serde::Serialize;

/// One learned ground atom, `is-red(key:0)`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AtomRow {
    pub name: String,
    pub pred: u16,
    pub args: Vec<usize>,
}

/// A label cell: no label at this step, or the abduced truth value.
pub const NO_LABEL: i8 = -1;

/// The atoms × states table of one demo (row-major: `cell(a, t) = a * n_states + t`).
#[derive(Clone, Debug, Serialize)]
pub struct Inspection {
    pub n_states: usize,
    pub atoms: Vec<AtomRow>,
    /// Perceived P(atom) per cell.
    pub prob: Vec<f32>,
    /// Abduced label per cell: [`NO_LABEL`], 0 or 1.
    pub label: Vec<i8>,
    /// The env's ground truth per cell.
    pub truth: Vec<bool>,
    /// KB node per state (empty when abduction found no path).
    pub nodes: Vec<usize>,
    /// KB edge executed per step `0 … T−1` (the segmentation; empty when unsegmented).
    pub ops: Vec<usize>,
    /// Object bound to each KB variable (`abduce::UNBOUND` when unused).
    pub binding: Vec<usize>,
    pub cost: f32,
    /// Why abduction found no path, when it did not.
    pub misfit: Option<String>,
    /// Cells where the thresholded perception disagrees with the truth.
    pub perception_errors: usize,
    /// Labelled cells where the label disagrees with the truth.
    pub label_errors: usize,
}

impl Inspection {
    pub fn cell(&self, atom: usize, t: usize) -> usize {
        atom * self.n_states + t
    }
    /// Whether anything disagrees at this cell (perception vs truth, or label vs truth).
    pub fn disagrees(&self, atom: usize, t: usize) -> bool {
        let c = self.cell(atom, t);
        let truth = self.truth[c];
        (self.prob[c] >= 0.5) != truth
            || (self.label[c] != NO_LABEL && (self.label[c] == 1) != truth)
    }
}

/// Abduces `traj` and lays it out. Atoms are the learned ground atoms the abduction labelled, in
/// (predicate, arguments) order.
pub fn inspect<T: Trajectory, P: Perception>(
    ab: &mut Abductor,
    traj: &T,
    perception: &P,
) -> Inspection {
    let outcome = ab.abduce(traj, perception);
    let n = traj.n_states();
    let (a, misfit) = match outcome {
        Ok(a) => (a, None),
        Err(m) => (
            Abduction {
                binding: vec![],
                nodes: vec![],
                ops: vec![],
                labels: vec![],
                goal: vec![],
                cost: f32::NAN,
                segmented: false,
                rebinds: vec![],
            },
            Some(m.to_string()),
        ),
    };
    let mut keys: Vec<(u16, Vec<usize>)> = a
        .labels
        .iter()
        .map(|l| (l.pred, l.args.iter().map(|&x| x as usize).collect()))
        .collect();
    keys.sort();
    keys.dedup();
    let preds = &ab.domain().predicates;
    let atoms: Vec<AtomRow> = keys
        .into_iter()
        .map(|(pred, args)| {
            let names: Vec<String> = args.iter().map(|&o| traj.object_name(o)).collect();
            AtomRow {
                name: format!("{}({})", preds[pred as usize].name, names.join(", ")),
                pred,
                args,
            }
        })
        .collect();
    let cells = atoms.len() * n;
    let mut prob = Vec::with_capacity(cells);
    let mut truth = Vec::with_capacity(cells);
    for row in &atoms {
        for t in 0..n {
            prob.push(perception.prob(t, row.pred, &row.args));
            truth.push(traj.truth(t, row.pred, &row.args));
        }
    }
    let mut label = vec![NO_LABEL; cells];
    for l in a.labels.iter().filter(|l| l.weight > 0.0) {
        let args: Vec<usize> = l.args.iter().map(|&x| x as usize).collect();
        if let Ok(k) = atoms.binary_search_by(|r| (r.pred, &r.args).cmp(&(l.pred, &args))) {
            label[k * n + l.t as usize] = l.value as i8;
        }
    }
    let perception_errors = prob
        .iter()
        .zip(&truth)
        .filter(|(p, t)| (**p >= 0.5) != **t)
        .count();
    let label_errors = label
        .iter()
        .zip(&truth)
        .filter(|(l, t)| **l != NO_LABEL && (**l == 1) != **t)
        .count();
    Inspection {
        n_states: n,
        atoms,
        prob,
        label,
        truth,
        nodes: a.nodes,
        ops: a.ops,
        binding: a.binding,
        cost: a.cost,
        misfit,
        perception_errors,
        label_errors,
    }
}

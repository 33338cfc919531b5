//! Abduction over a whole dataset with a synthetic perception, graded against the env's truth
//! (what `abil abduce` prints).

use super::grade::{self, Counts};
use super::{Abduction, Abductor, Misfit, Synthetic, SyntheticPerception};
use crate::demos::{Dataset, DemoTrajectory};
use crate::domain::Domain;
use crate::kb::KnowledgeBase;
use rayon::prelude::*;
use serde::Serialize;

/// One demo's outcome.
pub struct DemoResult {
    pub index: usize,
    pub outcome: Result<Abduction, Misfit>,
    pub segmentation: Counts,
    pub labels: Counts,
    pub perception: Counts,
}

/// Totals over a dataset.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub demos: usize,
    pub misfits: usize,
    pub segmentation_accuracy: f64,
    pub label_accuracy: f64,
    pub perception_accuracy: f64,
    pub labels: usize,
    /// Steps whose segmentation was graded (0 when no demo fits the KB: then nothing was graded,
    /// and the accuracies mean nothing).
    pub graded_steps: usize,
    /// Fit cost quantiles over fitted demos: p50, p90, max.
    pub cost_p50: f32,
    pub cost_p90: f32,
    pub cost_max: f32,
}

/// Abduces one demo of `ds` and grades it.
pub fn one<D: Domain>(
    ab: &mut Abductor,
    ds: &Dataset<D>,
    index: usize,
    perception: Synthetic,
) -> DemoResult {
    let demo = &ds.demos[index];
    let traj = DemoTrajectory::new(demo);
    let perc = SyntheticPerception {
        kind: perception,
        traj: &traj,
        seed: demo.seed,
    };
    let outcome = ab.abduce(&traj, &perc);
    let (segmentation, labels, perception) = match &outcome {
        Ok(a) => {
            let (l, p) = grade::labels(a, &traj, &perc);
            (grade::segmentation(a, ab.kb, &demo.legs, &traj), l, p)
        }
        Err(_) => (Counts::default(), Counts::default(), Counts::default()),
    };
    DemoResult {
        index,
        outcome,
        segmentation,
        labels,
        perception,
    }
}

/// Every demo, in parallel (one abductor per thread); `progress` advances per demo.
pub fn all<D: Domain>(
    kb: &KnowledgeBase,
    ds: &Dataset<D>,
    perception: Synthetic,
    progress: &indicatif::ProgressBar,
) -> Result<Vec<DemoResult>, super::AbduceError> {
    Abductor::new(kb)?;
    Ok((0..ds.demos.len())
        .into_par_iter()
        .map_init(
            || Abductor::new(kb).expect("checked above"),
            |ab, i| {
                let r = one(ab, ds, i, perception);
                progress.inc(1);
                r
            },
        )
        .collect())
}

impl Summary {
    /// Whether anything was graded (a demo fitted the KB and had steps or labels to check).
    pub fn graded(&self) -> bool {
        self.graded_steps > 0 || self.labels > 0
    }
}

pub fn summarise(results: &[DemoResult]) -> Summary {
    let mut seg = Counts::default();
    let mut lab = Counts::default();
    let mut per = Counts::default();
    let mut costs: Vec<f32> = Vec::new();
    for r in results {
        seg.merge(r.segmentation);
        lab.merge(r.labels);
        per.merge(r.perception);
        if let Ok(a) = &r.outcome {
            costs.push(a.cost);
        }
    }
    costs.sort_by(f32::total_cmp);
    let q = |f: f64| {
        costs
            .get(((costs.len() as f64 - 1.0) * f).round().max(0.0) as usize)
            .copied()
            .unwrap_or(0.0)
    };
    Summary {
        demos: results.len(),
        misfits: results.iter().filter(|r| r.outcome.is_err()).count(),
        segmentation_accuracy: seg.rate(),
        label_accuracy: lab.rate(),
        perception_accuracy: per.rate(),
        labels: lab.total,
        graded_steps: seg.total,
        cost_p50: q(0.5),
        cost_p90: q(0.9),
        cost_max: costs.last().copied().unwrap_or(0.0),
    }
}

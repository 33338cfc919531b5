//! Demonstrations and datasets: what an expert did (the initial level, the actions, the mission and
//! whether it succeeded), generation in parallel, and a versioned binary file format.
//!
//! A demo stores its initial level and its actions, never the states: states are rebuilt by
//! deterministic replay, which keeps files small (a 1000-demo BabyAI dataset is ~200 KB) and is how
//! the household domain's long, object-rich demos will stay small too.
//! Architecture invariant: a dataset file is a pure function of its generation config.

mod format;
mod generate;
mod trajectory;

pub use crate::domain::{GenError, LegTruth};
pub use format::{DatasetError, FORMAT_VERSION, MAGIC};
pub use generate::{GenConfig, demo_seed, generate, generate_one};
pub use trajectory::DemoTrajectory;

use crate::domain::Domain;
use serde::{Deserialize, Serialize};

/// One demonstration of domain `D` (BabyAI unless said otherwise).
#[derive(Clone, Debug, PartialEq)]
pub struct Demo<D: Domain> {
    pub task: D::Task,
    pub variant: D::Variant,
    /// The seed this demo was generated from (regenerates it alone with [`generate_one`]).
    pub seed: u64,
    pub mission: D::Mission,
    /// The world at t = 0.
    pub initial: D::World,
    pub actions: Vec<D::Action>,
    /// Whether the mission held after the last action.
    pub success: bool,
    /// The expert's own account of what it did: its legs in order (ground truth for grading a
    /// segmentation; never shown to learners).
    pub legs: Vec<LegTruth>,
}

impl<D: Domain> Demo<D> {
    /// Number of actions.
    pub fn len(&self) -> usize {
        self.actions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
    /// The worlds at t = 0..=T, by replaying the actions.
    pub fn replay(&self) -> Vec<D::World> {
        let mut w = self.initial.clone();
        let mut out = Vec::with_capacity(self.actions.len() + 1);
        out.push(w.clone());
        for &a in &self.actions {
            D::step(&mut w, a);
            out.push(w.clone());
        }
        out
    }
    /// Whether the mission holds at the end of a replay.
    pub fn replayed_success(&self) -> bool {
        let mut w = self.initial.clone();
        for &a in &self.actions {
            D::step(&mut w, a);
        }
        D::success(&self.mission, &w)
    }
    /// Stable object names, indexed by object id.
    pub fn object_names(&self) -> Vec<String> {
        D::object_names(&self.initial)
    }
    /// Mission parameters by name (`C` → `red`).
    pub fn params(&self) -> Vec<(String, String)> {
        D::mission_params(&self.mission)
    }
    /// The states the learners see at t = 0..=T.
    pub fn states(&self) -> Vec<D::State> {
        let mut w = self.initial.clone();
        let mut out = Vec::with_capacity(self.actions.len() + 1);
        out.push(D::observe(&w));
        for &a in &self.actions {
            D::step(&mut w, a);
            out.push(D::observe(&w));
        }
        out
    }
}

/// What a dataset is: written once at the head of the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct DatasetHeader<D: Domain> {
    pub domain: String,
    pub task: D::Task,
    pub variant: D::Variant,
    pub rules: D::Rules,
    /// The base seed; demo i has seed `demo_seed(seed, i)`.
    pub seed: u64,
    /// Probability that a demo deliberately heads for a wrong object.
    pub fail_prob: f64,
    pub count: usize,
}

/// A set of demos of one task and variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset<D: Domain> {
    pub header: DatasetHeader<D>,
    pub demos: Vec<Demo<D>>,
}

/// Summary statistics, as `abil demos info` prints them.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(bound = "")]
pub struct DatasetSummary<D: Domain> {
    pub task: D::Task,
    pub variant: D::Variant,
    pub rules: D::Rules,
    pub seed: u64,
    pub fail_prob: f64,
    pub count: usize,
    pub successes: usize,
    pub mean_len: f64,
    pub min_len: usize,
    pub max_len: usize,
    /// The paper's average length for this task, where it gives one.
    pub paper_mean_len: Option<f64>,
}

impl<D: Domain> Dataset<D> {
    pub fn summary(&self) -> DatasetSummary<D> {
        let lens: Vec<usize> = self.demos.iter().map(Demo::len).collect();
        let n = lens.len();
        DatasetSummary {
            task: self.header.task,
            variant: self.header.variant,
            rules: self.header.rules,
            seed: self.header.seed,
            fail_prob: self.header.fail_prob,
            count: n,
            successes: self.demos.iter().filter(|d| d.success).count(),
            mean_len: if n == 0 {
                0.0
            } else {
                lens.iter().sum::<usize>() as f64 / n as f64
            },
            min_len: lens.iter().copied().min().unwrap_or(0),
            max_len: lens.iter().copied().max().unwrap_or(0),
            paper_mean_len: D::paper_mean_length(self.header.task),
        }
    }
}

impl<D: Domain> DatasetSummary<D> {
    pub fn success_rate(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.successes as f64 / self.count as f64
        }
    }
}

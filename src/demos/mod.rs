//! Demonstrations and datasets: what an expert did (the initial level, the actions, the mission and
//! whether it succeeded), generation in parallel, and a versioned binary file format.
//!
//! A demo stores its initial level and its actions, never the states: states are rebuilt by
//! deterministic replay, which keeps files small (a 1000-demo BabyAI dataset is ~200 KB) and is how
//! the household domain's long, object-rich demos will stay small too.
//! Architecture invariant: a dataset file is a pure function of its generation config.

mod format;
mod generate;

pub use format::{DatasetError, FORMAT_VERSION, MAGIC};
pub use generate::{GenConfig, GenError, demo_seed, expert_legs, generate, generate_one};

use crate::envs::babyai::state::{ObjectState, object_names};
use crate::envs::babyai::{Action, Mission, RuleSet, Task, Variant, World};
use serde::{Deserialize, Serialize};

/// One demonstration.
#[derive(Clone, Debug, PartialEq)]
pub struct Demo {
    pub task: Task,
    pub variant: Variant,
    /// The seed this demo was generated from (regenerates it alone with [`generate_one`]).
    pub seed: u64,
    pub mission: Mission,
    /// The world at t = 0.
    pub initial: World,
    pub actions: Vec<Action>,
    /// Whether the mission held after the last action.
    pub success: bool,
    /// The expert's own account of what it did: its legs in order (ground truth for grading a
    /// segmentation; never shown to learners).
    pub legs: Vec<LegTruth>,
}

/// One leg of the expert's plan: steps `start..end` (the previous leg's end to this one's), aimed at
/// `target`; when `terminal`, the leg's last step is its primitive action (pickup, toggle, drop).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct LegTruth {
    pub end: u16,
    /// Object id the navigation aims at (what is faced, or next to which the drop happens).
    pub target: u16,
    /// Object id the terminal action is applied to (the picked, toggled or dropped object).
    pub acted_on: u16,
    pub terminal: bool,
}

impl Demo {
    /// Number of actions.
    pub fn len(&self) -> usize {
        self.actions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
    /// The worlds at t = 0..=T, by replaying the actions.
    pub fn replay(&self) -> Vec<World> {
        let mut w = self.initial.clone();
        let mut out = Vec::with_capacity(self.actions.len() + 1);
        out.push(w.clone());
        for &a in &self.actions {
            w.step(a);
            out.push(w.clone());
        }
        out
    }
    /// The object-centric states at t = 0..=T.
    pub fn states(&self) -> Vec<ObjectState> {
        let mut w = self.initial.clone();
        let mut out = Vec::with_capacity(self.actions.len() + 1);
        out.push(ObjectState::of(&w));
        for &a in &self.actions {
            w.step(a);
            out.push(ObjectState::of(&w));
        }
        out
    }
    /// Whether the mission holds at the end of a replay.
    pub fn replayed_success(&self) -> bool {
        let mut w = self.initial.clone();
        for &a in &self.actions {
            w.step(a);
        }
        self.mission.holds(&w)
    }
    /// Stable object names (`wall:0`, `key:1` …), indexed by object id.
    pub fn object_names(&self) -> Vec<String> {
        object_names(&self.initial)
    }
}

/// What a dataset is: written once at the head of the file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DatasetHeader {
    pub domain: String,
    pub task: Task,
    pub variant: Variant,
    pub rules: RuleSet,
    /// The base seed; demo i has seed `demo_seed(seed, i)`.
    pub seed: u64,
    /// Probability that a demo deliberately heads for a wrong object.
    pub fail_prob: f64,
    pub count: usize,
}

/// A set of demos of one task and variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    pub header: DatasetHeader,
    pub demos: Vec<Demo>,
}

/// Summary statistics, as `abil demos info` prints them.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DatasetSummary {
    pub task: Task,
    pub variant: Variant,
    pub rules: RuleSet,
    pub seed: u64,
    pub fail_prob: f64,
    pub count: usize,
    pub successes: usize,
    pub mean_len: f64,
    pub min_len: usize,
    pub max_len: usize,
    /// The paper's Table 1 average length for this task, where it gives one.
    pub paper_mean_len: Option<f64>,
}

impl Dataset {
    pub fn summary(&self) -> DatasetSummary {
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
            paper_mean_len: self.header.task.paper_mean_length(),
        }
    }
}

impl DatasetSummary {
    pub fn success_rate(&self) -> f64 {
        if self.count == 0 {
            0.0
        } else {
            self.successes as f64 / self.count as f64
        }
    }
}

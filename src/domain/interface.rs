//! The `Domain` interface each environment implements: its tasks and variants, level generation
//! with its expert from a seed, `step`, success, object names, rendering, and the encoding of
//! missions, levels and actions for datasets. `demos` (generation in parallel, the file format)
//! is written once against it.

use super::codec::{CodecError, Reader};
use super::{DomainSpec, RgbaImage};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::fmt::Debug;

/// One leg of the expert's plan: steps up to `end` (from the previous leg's end), aimed at
/// `target`; when `terminal`, the leg's last step is its primitive action (pickup, toggle, drop).
/// The expert's own account of what it did: ground truth for grading a segmentation, never shown
/// to learners.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct LegTruth {
    pub end: u16,
    /// Object id the navigation aims at (what is faced, or next to which the drop happens).
    pub target: u16,
    /// Object id the terminal action is applied to (the picked, toggled or dropped object).
    pub acted_on: u16,
    pub terminal: bool,
}

/// A freshly generated episode: the initial world and its mission.
#[derive(Clone, Debug)]
pub struct Episode<D: Domain> {
    pub world: D::World,
    pub mission: D::Mission,
}

/// Where things are in a domain's rendering, in its pixels: for drawing boxes and labels over it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overlay {
    /// `(object id, [x, y, width, height])` of each object worth a label.
    pub objects: Vec<(usize, [f32; 4])>,
    /// The agent's centre and radius, when it has one on the picture.
    pub agent: Option<([f32; 2], f32)>,
}

/// What a domain's generator and expert made from one seed.
#[derive(Clone, Debug, PartialEq)]
pub struct Generated<D: Domain> {
    pub mission: D::Mission,
    /// The world at t = 0.
    pub initial: D::World,
    pub actions: Vec<D::Action>,
    /// Whether the mission held after the last action (the demo stops at the first step where it
    /// holds).
    pub success: bool,
    pub legs: Vec<LegTruth>,
}

/// Why a demo could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenError {
    #[error("{task} has no {variant} variant (the paper evaluates it in: {available})")]
    NoSuchVariant {
        task: &'static str,
        variant: &'static str,
        available: String,
    },
    #[error("fail probability {0} is not within [0, 1]")]
    FailProb(f64),
    #[error("demo seed {seed}: no solvable {task} layout in {tries} tries")]
    Unsolvable {
        task: &'static str,
        seed: u64,
        tries: usize,
    },
    #[error("demo seed {seed}: the expert's plan for {task} did not reach the goal (a bug)")]
    ExpertFailed { task: &'static str, seed: u64 },
}

/// A benchmark environment, as the generic pipeline sees it. Implemented by a unit type per
/// domain (`envs::babyai::BabyAi`); every BabyAI type stays behind its associated types. (The unit
/// type derives `Clone, Debug, PartialEq`, so demos and datasets of it do too.)
pub trait Domain: Sized + Clone + Debug + PartialEq + Send + Sync + 'static {
    /// The name a KB's `domain` line and a dataset header use.
    const NAME: &'static str;
    type Task: Copy + Eq + Debug + Send + Sync + Serialize + DeserializeOwned;
    type Variant: Copy + Eq + Debug + Send + Sync + Serialize + DeserializeOwned;
    /// Options of level generation and of the rules (BabyAI's rule set).
    type Rules: Copy + Eq + Debug + Default + Send + Sync + Serialize + DeserializeOwned;
    type Mission: Clone + Debug + PartialEq + Send + Sync;
    type World: Clone + Debug + PartialEq + Send + Sync;
    type Action: Copy + Eq + Debug + Send + Sync;
    /// What the learners see at one step (BabyAI's object-centric state).
    type State: Clone + Debug + Send + Sync;
    /// Scratch space the expert reuses from one demo to the next (a planner's tables).
    type Expert: Send;

    /// What a KB may refer to: predicates, parameter sorts, actions.
    fn spec() -> DomainSpec;
    /// Every task the domain's generator has (a manifest's task names resolve against these).
    fn tasks() -> &'static [Self::Task];
    fn task_name(task: Self::Task) -> &'static str;
    /// The task of that name ([`Domain::task_name`]'s inverse).
    fn task_from_name(name: &str) -> Option<Self::Task> {
        Self::tasks()
            .iter()
            .copied()
            .find(|&t| Self::task_name(t) == name)
    }
    fn variant_name(variant: Self::Variant) -> &'static str;
    /// The variants a task is trained and evaluated in.
    fn variants(task: Self::Task) -> &'static [Self::Variant];
    /// The average expert demo length the paper reports, where it gives one.
    fn paper_mean_length(_task: Self::Task) -> Option<f64> {
        None
    }

    fn step(world: &mut Self::World, action: Self::Action);
    /// The episode's own action limit where its mission sets one (CLIPort's bowl tasks: the
    /// blocks plus one); evaluation stops at the smaller of it and the manifest's cap.
    fn mission_cap(_mission: &Self::Mission) -> Option<usize> {
        None
    }
    /// Whether the mission holds in the world.
    fn success(mission: &Self::Mission, world: &Self::World) -> bool;
    /// What an evaluation episode scores in `world`, its last: 1 for success, 0 otherwise by
    /// default; a domain with partial reward (the tabletop's CLIPort measure) gives that.
    fn score(mission: &Self::Mission, world: &Self::World) -> f64 {
        f64::from(u8::from(Self::success(mission, world)))
    }
    fn action_name(action: Self::Action) -> &'static str;
    /// Mission parameters by name (`C` → `red`): what a KB's `?C` is filled with.
    fn mission_params(mission: &Self::Mission) -> Vec<(String, String)>;
    /// Stable object names for one episode, indexed by object id.
    fn object_names(world: &Self::World) -> Vec<String>;
    fn render(world: &Self::World) -> RgbaImage;
    /// Object boxes and the agent over [`Domain::render`]'s picture (none by default).
    fn overlay(_world: &Self::World) -> Overlay {
        Overlay::default()
    }
    /// Where an action reaches over [`Domain::render`]'s picture, as an arrow from one pixel point
    /// to another (the tabletop's pick → place, or a push); none by default.
    fn action_arrow(_action: Self::Action) -> Option<([f32; 2], [f32; 2])> {
        None
    }
    /// The mission in words.
    fn mission_text(mission: &Self::Mission) -> String {
        format!("{mission:?}")
    }

    /// The state the learners see in `world`.
    fn observe(world: &Self::World) -> Self::State;
    /// The state as the neutral scene (its shape is `spec().scene`).
    fn scene(state: &Self::State) -> super::Scene;
    /// The ids of the objects in `state`, in its order (slot `k` holds object `object_ids[k]`).
    fn object_ids(state: &Self::State) -> Vec<usize>;
    /// The exact truth of domain predicate `pred` (an index into `spec().predicates`) with the
    /// objects in `slots` as its arguments: given predicates are inputs to every learner, learned
    /// ones are for grading only.
    fn truth(state: &Self::State, pred: u16, slots: &[usize]) -> bool;
    /// `state` folded into the running hash `h` with [`super::mix`]: what the forced reading noise
    /// of the imperfect-grounding study draws from, so the same state always reads the same. By
    /// default every number of the state's scene; a domain may keep an older layout's draws.
    fn noise_hash(h: u64, state: &Self::State) -> u64 {
        super::hash_scene(h, &Self::scene(state))
    }

    /// A level of `task`'s `variant` drawn from `rng` (its mission may already hold; evaluation
    /// draws again then).
    fn level(
        task: Self::Task,
        variant: Self::Variant,
        rules: Self::Rules,
        rng: &mut rand_chacha::ChaCha8Rng,
    ) -> Episode<Self>;

    fn expert() -> Self::Expert;
    /// One demonstration from `seed`: a level of `task`'s `variant`, and the expert's actions on
    /// it; with probability `fail_prob` a decoy that heads for a wrong object.
    fn generate(
        task: Self::Task,
        variant: Self::Variant,
        rules: Self::Rules,
        fail_prob: f64,
        seed: u64,
        expert: &mut Self::Expert,
    ) -> Result<Generated<Self>, GenError>;

    /// The expert's whole plan for `task` from `episode`'s first state (the reference rollout the
    /// workbench and `abil record rollout` play), or `None` when it finds none.
    fn expert_plan(
        task: Self::Task,
        episode: &Episode<Self>,
        expert: &mut Self::Expert,
    ) -> Option<Vec<Self::Action>>;

    /// Dataset encoding: missions, initial worlds and actions, each read back exactly (`label`
    /// names what is being read, for a truncated file's message).
    fn encode_mission(mission: &Self::Mission, out: &mut Vec<u8>);
    fn decode_mission(
        r: &mut Reader,
        label: &dyn Fn(&str) -> String,
    ) -> Result<Self::Mission, CodecError>;
    fn encode_world(world: &Self::World, out: &mut Vec<u8>);
    fn decode_world(
        r: &mut Reader,
        rules: Self::Rules,
        label: &dyn Fn(&str) -> String,
    ) -> Result<Self::World, CodecError>;
    /// The action's kind as one byte (its name is [`Domain::action_name`]).
    fn action_code(action: Self::Action) -> u8;
    /// The action of that kind; for a kind with arguments (a pick pose) its default arguments.
    fn action_from_code(code: u8) -> Option<Self::Action>;
    /// One action in a dataset: its code alone unless the domain's actions carry arguments.
    fn encode_action(action: Self::Action, out: &mut Vec<u8>) {
        out.push(Self::action_code(action));
    }
    fn decode_action(
        r: &mut Reader,
        label: &dyn Fn(&str) -> String,
    ) -> Result<Self::Action, CodecError> {
        let c = r.u8(&|| label("actions"))?;
        Self::action_from_code(c)
            .ok_or_else(|| CodecError::Corrupt(format!("invalid action code {c}")))
    }
    /// The numbers a learner regresses for an action whose arguments are continuous (a pick and a
    /// place pose), at most [`DomainSpec::action_values`] of them; none where actions are names
    /// alone (the default).
    fn action_values(_action: Self::Action) -> Vec<f32> {
        Vec::new()
    }
    /// The action of `action`'s kind with the arguments `values` (as [`Domain::action_values`]
    /// lays them out; missing ones zero).
    fn with_values(action: Self::Action, _values: &[f32]) -> Self::Action {
        action
    }
    /// A regressed action made executable in `state`, as the authors snap a predicted pick or
    /// place point to the nearest object's pose; unchanged by default.
    fn snap(_state: &Self::State, action: Self::Action) -> Self::Action {
        action
    }
    /// The action of that name (`Domain::action_name`'s inverse).
    fn action_from_name(name: &str) -> Option<Self::Action> {
        (0..=u8::MAX)
            .filter_map(Self::action_from_code)
            .find(|&a| Self::action_name(a) == name)
    }
}

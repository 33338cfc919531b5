//! Policies: the BC and DT baselines and ABIL-BC / ABIL-DT, whose operator selection (paper Eq. get_op) and argument
//! binding come from the KB file: evaluate every node's condition on the perception, take the most
//! advanced node that holds, run the first operator of its plan to the goal with its bound objects.
//! Architecture invariant: no task name; a policy reads a KB, perception tables and modules.

use crate::agent::features;
use crate::agent::modules::{BaselineHead, HeadKind, Module, ModuleHead, goal_tokens};
use crate::agent::tables::Tables;
use crate::domain::{Domain, Scene, SceneSpec};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::logic::{AtomValues, Expr, compile, eval};
use crate::nn::fused::{Batch, Frozen, NetKind};
use crate::nn::policy::SceneBatch;
use burn::prelude::*;
use serde::Serialize;
use std::collections::HashMap;

pub mod belief;
pub use belief::{Acting, Belief};

/// The learned policies of Table 1 (PDSketch aside).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub enum Method {
    #[serde(rename = "BC")]
    Bc,
    #[serde(rename = "DT")]
    Dt,
    #[serde(rename = "ABIL-BC")]
    AbilBc,
    #[serde(rename = "ABIL-DT")]
    AbilDt,
}

impl Method {
    pub const ALL: [Method; 4] = [Method::Bc, Method::Dt, Method::AbilBc, Method::AbilDt];
    pub fn name(self) -> &'static str {
        match self {
            Method::Bc => "BC",
            Method::Dt => "DT",
            Method::AbilBc => "ABIL-BC",
            Method::AbilDt => "ABIL-DT",
        }
    }
    pub fn from_name(s: &str) -> Option<Method> {
        Method::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(s))
    }
    pub fn head(self) -> HeadKind {
        match self {
            Method::Bc | Method::AbilBc => HeadKind::Bc,
            Method::Dt | Method::AbilDt => HeadKind::Dt,
        }
    }
    pub fn is_abil(self) -> bool {
        matches!(self, Method::AbilBc | Method::AbilDt)
    }
}

/// The policy of `method` from a checkpoint, for `kb`; an error if the checkpoint lacks its
/// networks.
pub fn from_checkpoint<'k, D: Domain>(
    trained: &crate::agent::checkpoint::Trained,
    method: Method,
    kb: &'k KnowledgeBase,
) -> Result<Box<dyn Policy<D> + 'k>, MissingNetworks> {
    let missing = || MissingNetworks(method);
    // An ABIL agent with its modules, acting as the run that wrote the checkpoint had it act
    // (on a belief with the errors it estimated, or greedily); the baseline of the same head,
    // where the checkpoint has it, acts where a belief is flat or doubts its binding (acting on a
    // belief only).
    let abil = |modules: &Option<Vec<Module>>, baseline: &Option<BaselineHead>| {
        let fallback = baseline
            .clone()
            .map(|n| BcPolicy::new(kb, n, trained.bc_actions.clone()));
        modules.clone().map(|m| {
            let mut p: Box<dyn Policy<D> + 'k> =
                Box::new(AbilPolicy::new(kb, trained.tables.clone(), m).with_fallback(fallback));
            ActAs::Trained.apply(p.as_mut(), trained.belief);
            p
        })
    };
    Ok(match method {
        Method::Bc => Box::new(BcPolicy::new(
            kb,
            trained.bc.clone().ok_or_else(missing)?,
            trained.bc_actions.clone(),
        )),
        Method::Dt => Box::new(BcPolicy::new(
            kb,
            trained.dt.clone().ok_or_else(missing)?,
            trained.bc_actions.clone(),
        )),
        Method::AbilBc => abil(&trained.modules, &trained.bc).ok_or_else(missing)?,
        Method::AbilDt => abil(&trained.dt_modules, &trained.dt).ok_or_else(missing)?,
    })
}

/// How an agent from a checkpoint acts, where a command lets the user choose (`--greedy`,
/// `--filter`): as the run that wrote the checkpoint had it act, or as told.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ActAs {
    /// As the run had its ABIL agents act ([`Trained::belief`]).
    ///
    /// [`Trained::belief`]: crate::agent::checkpoint::Trained::belief
    #[default]
    Trained,
    /// Greedily, per step (the paper's get_op).
    Greedy,
    /// On a belief, assuming each reading wrong with `reading_error` and wrong in every state
    /// with `persistent_error`; either, where not given, the run's (else one in a thousand, 0).
    Filter {
        reading_error: Option<f32>,
        persistent_error: Option<f32>,
    },
}

impl ActAs {
    /// From a command's flags.
    pub fn of_flags(
        greedy: bool,
        filter: bool,
        reading_error: Option<f32>,
        persistent_error: Option<f32>,
    ) -> ActAs {
        match (greedy, filter) {
            (true, _) => ActAs::Greedy,
            (false, true) => ActAs::Filter {
                reading_error,
                persistent_error,
            },
            (false, false) => ActAs::Trained,
        }
    }

    /// The belief's errors for a checkpoint whose run acted as `trained` says; `None`: greedily.
    pub fn errors(
        self,
        trained: Option<crate::agent::checkpoint::BeliefErrors>,
    ) -> Option<crate::agent::checkpoint::BeliefErrors> {
        use crate::agent::checkpoint::BeliefErrors;
        match self {
            ActAs::Trained => trained,
            ActAs::Greedy => None,
            ActAs::Filter {
                reading_error,
                persistent_error,
            } => Some(BeliefErrors {
                reading_error: reading_error
                    .or(trained.map(|b| b.reading_error))
                    .unwrap_or(1e-3),
                persistent_error: persistent_error
                    .or(trained.map(|b| b.persistent_error))
                    .unwrap_or(0.0),
            }),
        }
    }

    /// Sets `policy` acting so (the baselines ignore it); the belief's errors where on a belief.
    pub fn apply<D: Domain>(
        self,
        policy: &mut dyn Policy<D>,
        trained: Option<crate::agent::checkpoint::BeliefErrors>,
    ) -> Option<crate::agent::checkpoint::BeliefErrors> {
        let errors = self.errors(trained);
        match errors {
            Some(b) => {
                policy.set_acting(Acting::Filter, b.reading_error);
                policy.set_persistent_error(b.persistent_error);
            }
            None => {
                policy.set_acting(Acting::Greedy, 0.0);
                policy.set_persistent_error(0.0);
            }
        }
        errors
    }
}

/// A checkpoint without the networks a method needs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the checkpoint has no {} networks", .0.name())]
pub struct MissingNetworks(pub Method);

/// What a policy decided at one step (the GUI and Rerun show it).
#[derive(Clone, Debug)]
pub struct Decision<D: Domain> {
    pub node: Option<String>,
    pub operator: Option<String>,
    pub objects: Vec<usize>,
    pub action: Option<D::Action>,
    /// The acting module's action distribution (empty for a primitive or the expert).
    pub probs: Vec<(String, f32)>,
    /// With [`Acting::Filter`]: the posterior over the KB's nodes, in file order (else empty).
    pub belief: Vec<f32>,
    /// With [`Acting::Filter`]: what the belief holds of the bound objects, each static learned
    /// atom more likely true than not, as (predicate, object id, posterior).
    pub posterior: Vec<(String, usize, f32)>,
}

impl<D: Domain> Default for Decision<D> {
    fn default() -> Self {
        Decision {
            node: None,
            operator: None,
            objects: Vec::new(),
            action: None,
            probs: Vec::new(),
            belief: Vec::new(),
            posterior: Vec::new(),
        }
    }
}

impl<D: Domain> Decision<D> {
    /// The belief about the bound objects (`is-ball(ball:1) 0.99, …`), from an episode's object
    /// names.
    pub fn posterior_text(&self, names: &[String]) -> String {
        self.posterior
            .iter()
            .map(|(p, o, q)| {
                let name = names.get(*o).map_or("?", String::as_str);
                format!("{p}({name}) {q:.2}")
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The bound objects by name (`ball:0, box:1`), from an episode's object names.
    pub fn objects_text(&self, names: &[String]) -> String {
        self.objects
            .iter()
            .map(|&o| names.get(o).map_or("?", String::as_str))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A policy of domain `D`: an action for each state of an episode.
pub trait Policy<D: Domain> {
    fn act(&mut self, state: &D::State, mission: &D::Mission) -> Decision<D>;
    /// Forget the episode so far (DT heads keep the previous step); called before each episode.
    fn reset(&mut self) {}
    /// Whether a learned network's choice avoids an action already taken from the same state in
    /// the episode ([`Tried`]); off by default (the authors' argmax). Policies without a network
    /// ignore it.
    fn avoid_repeats(&mut self, _on: bool) {}
    /// How a KB-driven policy picks its node and binding ([`Acting`]), on readings each wrong
    /// with probability `error`; the others ignore it.
    fn set_acting(&mut self, _acting: Acting, _error: f32) {}
    /// How often a KB-driven policy's belief takes a reading to be wrong in every state (errors
    /// that stay put, [`Belief::persistent`]); the others ignore it.
    fn set_persistent_error(&mut self, _error: f32) {}
    /// Whether the networks run on the fused layers (`nn::fused`, the default where a network has
    /// them) or on burn's; the same numbers either way, up to float rounding.
    fn set_fused(&mut self, _on: bool) {}
}

/// The actions a policy has taken from each state of the episode, by the state's hash, for
/// acting that does not go round in circles. The worlds are deterministic: an action taken again
/// from a state it was taken from leads round the same loop (or, where it changed nothing, stays
/// put) for the rest of the episode. So, when on, the best action not yet taken from this state
/// is chosen; once every one has been, the record of that state starts over.
#[derive(Clone, Debug, Default)]
pub struct Tried {
    pub on: bool,
    taken: std::collections::HashMap<u64, Vec<usize>>,
}

impl Tried {
    pub fn reset(&mut self) {
        self.taken.clear();
    }

    /// The index of `logits` to act on in the state hashed `key`: the argmax when off, else the
    /// best one not yet taken there (recorded as taken).
    pub fn choose(&mut self, key: u64, logits: &[f32]) -> usize {
        if !self.on || logits.is_empty() {
            return argmax(logits);
        }
        let taken = self.taken.entry(key).or_default();
        if taken.len() >= logits.len() {
            taken.clear();
        }
        let i = (0..logits.len())
            .filter(|i| !taken.contains(i))
            .fold(None, |b: Option<usize>, i| match b {
                Some(j) if logits[j] >= logits[i] => Some(j),
                _ => Some(i),
            })
            .unwrap_or_else(|| argmax(logits));
        taken.push(i);
        i
    }
}

/// A window of states (oldest first) as one batch of rows for the networks: each state's objects
/// for the scene encoder, its `bound` objects (slots; all of them where none) for a module's
/// object encoder, the mission's `goal` tokens on every row, and the decoder's action tokens
/// (START, then the previous step's action) for a DT head.
fn window_batch(
    states: &[&Scene],
    bound: &[Vec<usize>],
    spec: &SceneSpec,
    goal: &[i64],
    prev_action: Option<usize>,
) -> Batch {
    let scenes: Vec<Vec<usize>> = states
        .iter()
        .map(|s| features::behaviour_objects(s))
        .collect();
    let n = scenes.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let k = bound.iter().map(Vec::len).max().unwrap_or(1).max(1);
    let (mut robot, mut items, mut objs) = (Vec::new(), Vec::new(), Vec::new());
    for ((s, all), b) in states.iter().zip(&scenes).zip(bound) {
        robot.extend_from_slice(&s.agent);
        features::push_scene_items(s, all, n, spec, &mut items);
        let these = if b.is_empty() { all } else { b };
        features::push_scene_items(s, these, k, spec, &mut objs);
    }
    let t = states.len();
    Batch {
        windows: 1,
        t,
        robot,
        items,
        n,
        bound: objs,
        k,
        goal: (0..t)
            .flat_map(|_| goal.iter().map(|&g| g.max(0) as usize))
            .collect(),
        goal_width: goal.len(),
        prev: std::iter::once(0)
            .chain(prev_action.map(|a| a + 1))
            .take(t)
            .collect(),
        target: vec![0],
    }
}

/// A network's outputs on a window: on its fused layers where `frozen` is given, else on burn's
/// (`burn` runs the network on the window's tensors: scenes, bound objects, goal and decoder
/// tokens).
fn run_net(
    frozen: Option<&mut Frozen>,
    b: &Batch,
    device: &Device,
    burn: impl FnOnce(SceneBatch, Tensor<3>, Tensor<2, Int>, Tensor<2, Int>) -> Tensor<2>,
) -> Vec<f32> {
    match frozen {
        Some(f) => f.logits(b).to_vec(),
        None => {
            let (scene, bound, goal, prev) = b.tensors(device);
            crate::nn::to_vec(burn(scene, bound, goal, prev))
        }
    }
}

/// The action named `name` with the numbers the network regressed for it (none where the domain's
/// actions carry none), made executable in `s` by the domain's snap.
fn regressed_action<D: Domain>(
    s: &D::State,
    name: Option<&String>,
    values: &[f32],
) -> Option<D::Action> {
    let a = D::action_from_name(name?)?;
    if values.is_empty() {
        return Some(a);
    }
    Some(D::snap(s, D::with_values(a, values)))
}

/// Softmax of `logits`, named.
fn named_probs(names: &[String], logits: &[f32]) -> Vec<(String, f32)> {
    let m = logits.iter().copied().fold(f32::MIN, f32::max);
    let e: Vec<f32> = logits.iter().map(|x| (x - m).exp()).collect();
    let z: f32 = e.iter().sum();
    names.iter().cloned().zip(e.iter().map(|x| x / z)).collect()
}

fn argmax(v: &[f32]) -> usize {
    v.iter()
        .enumerate()
        .fold((0, f32::MIN), |a, (i, &x)| if x > a.1 { (i, x) } else { a })
        .0
}

/// The BC or DT baseline (after its network's head).
#[derive(Clone)]
pub struct BcPolicy<'k> {
    pub kb: &'k KnowledgeBase,
    pub net: BaselineHead,
    pub actions: Vec<String>,
    pub device: Device,
    /// The previous step of the episode (its scene) and its action (DT).
    history: Option<(Scene, usize)>,
    tried: Tried,
    /// Actions (indices into `actions`) not to be taken this step, the best of the others
    /// instead: an ABIL agent's irreversible primitives its KB says cannot lead on from here
    /// ([`AbilPolicy::vetoed`]). Empty but for a fallback.
    forbidden: Vec<usize>,
    /// The network on the fused layers, where it has them; used when `fused`.
    frozen: Option<Frozen>,
    fused: bool,
}

impl<'k> BcPolicy<'k> {
    pub fn new(kb: &'k KnowledgeBase, net: BaselineHead, actions: Vec<String>) -> BcPolicy<'k> {
        let config = crate::agent::modules::baseline_config(kb, actions.len());
        let frozen = match &net {
            BaselineHead::Bc(n) => Frozen::of(n, NetKind::Bc, &config),
            BaselineHead::Dt(n) => Frozen::of(n, NetKind::Dt, &config),
        };
        BcPolicy {
            kb,
            net,
            actions,
            device: crate::nn::inference_device(),
            history: None,
            tried: Tried::default(),
            forbidden: Vec::new(),
            frozen,
            fused: true,
        }
    }

    /// The network's outputs on a window.
    fn outputs(&mut self, b: &Batch) -> Vec<f32> {
        let frozen = self.frozen.as_mut().filter(|_| self.fused);
        run_net(
            frozen,
            b,
            &self.device,
            |scene, _, goal, prev| match &self.net {
                BaselineHead::Bc(net) => net.forward(scene, goal),
                BaselineHead::Dt(net) => net.forward(scene, goal, prev),
            },
        )
    }

    /// This policy, avoiding repeated actions or not ([`Tried`]).
    pub fn avoiding_repeats(mut self, on: bool) -> BcPolicy<'k> {
        self.tried.on = on;
        self
    }
}

/// The baselines read only the domain's scene and the mission's parameters: they act in any
/// domain.
impl<D: Domain> Policy<D> for BcPolicy<'_> {
    fn reset(&mut self) {
        self.history = None;
        self.tried.reset();
    }
    fn avoid_repeats(&mut self, on: bool) {
        self.tried.on = on;
    }
    fn set_fused(&mut self, on: bool) {
        self.fused = on;
    }
    fn act(&mut self, s: &D::State, mission: &D::Mission) -> Decision<D> {
        let now = D::scene(s);
        // The window: this step, after the previous one for a DT head.
        let (states, prev) = match &self.history {
            Some((p, a)) => (vec![p, &now], Some(*a)),
            None => (vec![&now], None),
        };
        let t = states.len();
        let goal = goal_tokens(self.kb, &D::mission_params(mission));
        let batch = window_batch(&states, &vec![vec![]; t], &self.kb.spec.scene, &goal, prev);
        let out = self.outputs(&batch);
        let (logits, values) = out.split_at(self.actions.len().min(out.len()));
        let masked: Vec<f32>;
        let choosable = if self.forbidden.is_empty() || self.forbidden.len() >= logits.len() {
            logits
        } else {
            masked = (0..logits.len())
                .map(|i| {
                    if self.forbidden.contains(&i) {
                        f32::MIN
                    } else {
                        logits[i]
                    }
                })
                .collect();
            &masked
        };
        let i = self.tried.choose(D::noise_hash(0, s), choosable);
        if self.net.kind() == HeadKind::Dt {
            self.history = Some((now, i));
        }
        Decision {
            action: regressed_action::<D>(s, self.actions.get(i), values),
            probs: named_probs(&self.actions, logits),
            ..Decision::default()
        }
    }
}

/// Atom values on one state (`scene` its scene; arguments are slots): learned atoms from the
/// perception tables, given ones exact.
struct OneState<'a, D: Domain> {
    state: &'a D::State,
    scene: &'a Scene,
    tables: &'a Tables,
    learned: &'a [bool],
}

impl<D: Domain> AtomValues<f32> for OneState<'_, D> {
    fn n_objects(&self) -> usize {
        self.scene.objects.len()
    }
    fn atom(&self, pred: u16, args: &[usize]) -> f32 {
        if self.learned[pred as usize] {
            self.tables.prob::<D>(self.state, self.scene, pred, args)
        } else {
            D::truth(self.state, pred, args) as u8 as f32
        }
    }
    fn constant(&self, value: f32) -> f32 {
        value
    }
}

/// Atom values on one state as the belief holds them: static learned atoms from every reading of
/// the episode so far, changing learned ones from this step's reading no surer than `1 − ε`, given
/// ones exact.
struct BeliefView<'a, D: Domain> {
    now: OneState<'a, D>,
    belief: &'a Belief,
    is_static: &'a [bool],
}

impl<D: Domain> AtomValues<f32> for BeliefView<'_, D> {
    fn n_objects(&self) -> usize {
        self.now.n_objects()
    }
    fn atom(&self, pred: u16, args: &[usize]) -> f32 {
        if !self.now.learned[pred as usize] {
            return self.now.atom(pred, args);
        }
        let id = |o: usize| self.now.scene.objects.get(o).map(|x| x.id);
        if self.is_static[pred as usize]
            && let [o] = args
            && let Some(q) = id(*o).and_then(|id| self.belief.static_prob(pred, id))
        {
            return q;
        }
        self.belief.dynamic(self.now.atom(pred, args))
    }
    fn constant(&self, value: f32) -> f32 {
        value
    }
}

/// The step before, where a DT module acted: its edge, scene and action.
struct History {
    edge: usize,
    scene: Scene,
    action: usize,
}

/// A KB's node conditions compiled for one mission.
struct NodeConditions {
    now: Vec<Expr>,
    /// Each as an operator that brings it about will leave it ([`relax_positive_given`]).
    after: Vec<Expr>,
    /// `now` and `after` with only their static learned atoms: what a binding claims of the
    /// objects' colours and types ([`only_static`]).
    now_static: Vec<Expr>,
    after_static: Vec<Expr>,
    /// Per node, the static unary atoms `now_static` and `after_static` assert of a variable at
    /// their top ([`claimed_atoms`]): what a doubted binding's readings are weighed on.
    now_claimed: Vec<Vec<(u16, usize)>>,
    after_claimed: Vec<Vec<(u16, usize)>>,
}

/// ABIL-BC and ABIL-DT: KB-driven operator selection with learned modules for learned operators.
pub struct AbilPolicy<'k> {
    pub kb: &'k KnowledgeBase,
    pub tables: Tables,
    pub modules: Vec<Module>,
    pub device: Device,
    history: Option<History>,
    learned: Vec<bool>,
    tried: Tried,
    /// Compiled node conditions per mission parameters.
    compiled: std::collections::HashMap<Vec<(String, String)>, std::rc::Rc<NodeConditions>>,
    /// Remaining plan length from each node and its out-edges that lead on to a goal, shortest
    /// plan first, the planner's own first among the shortest (the KB's alternatives: pick from
    /// the floor or the table; go to the cabinet to open it, or straight in when it is open).
    plans: Vec<Option<(usize, Vec<usize>)>>,
    /// Per node, one more than the edges from the start node to it, 0 where none leads
    /// ([`depths`]): of two nodes that hold with plans equally long, the agent is further along in
    /// the deeper (holding the plate and facing the closed cabinet is past "holding the plate",
    /// though either leaves two steps: open and put, or go and put).
    depth: Vec<usize>,
    /// Greedy (this step's readings) or on the belief kept over the episode.
    pub acting: Acting,
    belief: Belief,
    /// Per predicate: static in the KB (`learned static`).
    is_static: Vec<bool>,
    /// The baseline that acts where the belief is flat, or an irreversible primitive is not sure
    /// enough (filter only), and whether it acted last step.
    fallback: Option<(BcPolicy<'k>, bool)>,
    /// Each module's network on the fused layers, where it has them; used when `fused`.
    frozen: Vec<Option<Frozen>>,
    fused: bool,
    /// The action executed last step (a primitive edge may have fired).
    last_action: Option<String>,
    /// From each node, where learned operators can take the agent in one step ([`learned_reach`]).
    learned_reach: Vec<Vec<(usize, f32)>>,
    /// Per KB variable, whether a primitive edge (irreversible) takes it as an argument: a
    /// doubted binding of it at even odds is the fallback's.
    primitive_vars: Vec<bool>,
    /// Whether this step's state is new to the episode (filter: its readings are evidence).
    new_state: bool,
    /// Filter, repeats not avoided: per state acted from (its hash), the edge and bound objects
    /// chosen there last. The same choice again goes round the same loop (the worlds are
    /// deterministic, and a state seen before reads the same), so the fallback acts instead.
    acted: HashMap<u64, (usize, Vec<u32>)>,
    /// Per node, the targets of its edges (other than itself).
    successors: Vec<Vec<usize>>,
}

/// A node whose posterior is at least this share of the largest is plausible; the most advanced
/// plausible node is acted from (a node's condition is usually stronger than its predecessor's,
/// so the two are even where the stronger one's learned atoms are even odds).
pub const PLAUSIBLE: f32 = 0.45;

/// Below this value of its binding (on the belief), an irreversible primitive waits: the
/// fallback acts, or the operator that leads to the node, for one more look.
pub const PRIMITIVE_CONFIDENCE: f32 = 0.9;

/// A perception whose readings are wrong this often or more (the belief's reading error, or its
/// errors that stay put) tells nothing: the belief stays flat, and the fallback acts.
pub const FLAT_ERROR: f32 = 0.4;

/// With errors that stay put this often or more ([`Belief::persistent`]), a binding whose static
/// atoms the belief holds at no more than the KB's threshold is the fallback's to act on: looking
/// again will not settle it.
pub const PERSISTENT_FLOOR: f32 = 0.01;

/// How much less a primitive's source node may hold of the objects than its static atoms hold of
/// the likeliest before the fallback may not take the primitive ([`AbilPolicy::vetoed`]).
pub const VETO_MARGIN: f32 = 1e-3;

impl<'k> AbilPolicy<'k> {
    pub fn new(kb: &'k KnowledgeBase, tables: Tables, modules: Vec<Module>) -> AbilPolicy<'k> {
        // A goal node the agent is in while the episode goes on is not the mission's goal (the
        // zero-shot mix's KB ends at `has-obj` or at `opened`): from there, go on to the next.
        let firsts: Vec<Option<(usize, usize)>> = (0..kb.nodes.len())
            .map(|n| {
                // Repetition as often as it takes: the nodes perceived say what is left.
                kb.plan(n, 0)
                    .filter(|p| !p.steps.is_empty())
                    .or_else(|| kb.plan_onward(n, 0))
                    .and_then(|p| p.steps.first().map(|s| (p.steps.len(), s.edge)))
            })
            .collect();
        let plans = firsts
            .iter()
            .enumerate()
            .map(|(n, first)| {
                let &(len, edge) = first.as_ref()?;
                // Every out-edge that leads on to a goal, shortest plan first (the planner's own
                // first among the shortest).
                let mut alts: Vec<(usize, usize)> = vec![(len, edge)];
                for e in kb.out_edges(n) {
                    let t = kb.edge_target(e);
                    let rest = if kb.is_goal(t) {
                        Some(0)
                    } else {
                        firsts[t].map(|(l, _)| l)
                    };
                    if let Some(rest) = rest
                        && e != edge
                        && rest + 1 >= len
                    {
                        alts.push((rest + 1, e));
                    }
                }
                alts.sort_by_key(|&(l, _)| l);
                Some((len, alts.into_iter().map(|(_, e)| e).collect()))
            })
            .collect();
        let frozen = modules
            .iter()
            .map(|m| {
                let config = crate::agent::modules::net_config(kb, m.actions.len());
                match &m.net {
                    ModuleHead::Bc(n) => Frozen::of(n, NetKind::Module, &config),
                    ModuleHead::Dt(n) => Frozen::of(n, NetKind::ModuleDt, &config),
                }
            })
            .collect();
        AbilPolicy {
            kb,
            tables,
            modules,
            frozen,
            fused: true,
            device: crate::nn::inference_device(),
            history: None,
            tried: Tried::default(),
            learned: kb.spec.learned_mask(),
            compiled: Default::default(),
            plans,
            depth: depths(kb),
            acting: Acting::Greedy,
            belief: Belief::new(belief::MIN_ERROR)
                .with_groups(belief::MIN_ERROR, belief::groups(kb)),
            is_static: kb
                .spec
                .predicates
                .iter()
                .map(|p| kb.predicate(&p.name).is_some_and(|d| d.is_static))
                .collect(),
            fallback: None,
            last_action: None,
            learned_reach: (0..kb.nodes.len()).map(|m| learned_reach(kb, m)).collect(),
            primitive_vars: kb
                .vars
                .iter()
                .map(|(v, _)| {
                    kb.edges.iter().any(|e| {
                        matches!(e.behaviour, Behaviour::Primitive { .. })
                            && e.args.iter().any(|(a, _)| a == v)
                    })
                })
                .collect(),
            new_state: false,
            acted: HashMap::new(),
            successors: (0..kb.nodes.len())
                .map(|n| {
                    let mut t: Vec<usize> = kb
                        .out_edges(n)
                        .into_iter()
                        .map(|e| kb.edge_target(e))
                        .filter(|&m| m != n)
                        .collect();
                    t.dedup();
                    t
                })
                .collect(),
        }
    }

    /// This policy acting greedily or on a belief that takes each reading to be wrong with
    /// probability `error` ([`belief::reading_error`] estimates it).
    pub fn acting(mut self, acting: Acting, error: f32) -> AbilPolicy<'k> {
        self.set_acting(acting, error);
        self
    }

    /// [`Self::acting`] in place.
    pub fn set_acting(&mut self, acting: Acting, error: f32) {
        self.acting = acting;
        self.belief =
            Belief::new(error).with_groups(self.belief.persistent, self.belief.groups().to_vec());
    }

    /// This policy's belief assuming each atom's reading wrong in every state with probability
    /// `error` ([`belief::estimate_persistent_error`] estimates it): with errors that stay put
    /// this often or more ([`PERSISTENT_FLOOR`]), a binding the belief is not sure of is the
    /// fallback's to act on.
    pub fn persistent_error(mut self, error: f32) -> AbilPolicy<'k> {
        self.set_persistent_error(error);
        self
    }

    /// [`Self::persistent_error`] in place.
    pub fn set_persistent_error(&mut self, error: f32) {
        let groups = self.belief.groups().to_vec();
        self.belief = Belief::new(self.belief.error).with_groups(error, groups);
    }

    /// The baseline that acts where the belief is flat (with [`Acting::Filter`]).
    pub fn with_fallback(mut self, fallback: Option<BcPolicy<'k>>) -> AbilPolicy<'k> {
        self.fallback = fallback.map(|f| (f, false));
        self
    }

    /// This policy, avoiding repeated actions or not ([`Tried`]).
    pub fn avoiding_repeats(mut self, on: bool) -> AbilPolicy<'k> {
        self.tried.on = on;
        self
    }

    fn exprs(&mut self, params: &[(String, String)]) -> std::rc::Rc<NodeConditions> {
        if !self.compiled.contains_key(params) {
            let spec = &self.kb.spec;
            let resolve = |name: &str, arity: usize| match spec.predicate(name) {
                Some((i, p)) if p.arity == arity => Ok(i as u16),
                _ => Err(format!("unknown predicate {name}")),
            };
            let vars = self.kb.var_names();
            let now: Vec<Expr> = self
                .kb
                .nodes
                .iter()
                .map(|n| {
                    compile(&n.condition, &vars, params, &resolve).unwrap_or(Expr::Const(false))
                })
                .collect();
            let after: Vec<Expr> = now
                .iter()
                .map(|e| relax_positive_given(e, &self.learned))
                .collect();
            let keep: Vec<bool> = (0..self.learned.len())
                .map(|p| self.learned[p] && self.is_static[p])
                .collect();
            let now_static: Vec<Expr> = now.iter().map(|e| only_static(e, &keep)).collect();
            let after_static: Vec<Expr> = after.iter().map(|e| only_static(e, &keep)).collect();
            let n_vars = self.kb.vars.len();
            let claimed = |es: &[Expr]| -> Vec<Vec<(u16, usize)>> {
                es.iter()
                    .map(|e| {
                        let mut atoms = Vec::new();
                        claimed_atoms(e, n_vars, &mut atoms);
                        atoms
                    })
                    .collect()
            };
            self.compiled.insert(
                params.to_vec(),
                std::rc::Rc::new(NodeConditions {
                    now_claimed: claimed(&now_static),
                    after_claimed: claimed(&after_static),
                    now,
                    after,
                    now_static,
                    after_static,
                }),
            );
        }
        self.compiled[params].clone()
    }

    /// The best binding of `vars` (others fixed in `slots`) over the candidate objects `cands`, for
    /// the conjunction (fuzzy min) of `terms`; returns its value.
    /// Ties on `view` (a belief's values saturate near 0 and 1) are broken by `tie`'s values
    /// (this step's readings), when given, and then by the product of the conjuncts on `view`
    /// ([`sureness`]): of bindings equally sure of their weakest conjunct, the one surest of the
    /// others. Without it the first of them in the scene's order would be kept, and that order is
    /// the world generator's (a tabletop's target bowls and blocks come first): under noisy
    /// readings it would pick the target for reasons no perception gave.
    ///
    /// The bindings are read in order (`vars[0]` fastest), the first best kept, as a full
    /// enumeration would; but the search assigns one variable at a time and reads each conjunct as
    /// soon as its variables are bound, so a branch whose conjuncts already fall below the best
    /// (not facing this object) is left unread: the value can only fall further.
    fn bind<V: AtomValues<f32>, W: AtomValues<f32>>(
        terms: &[&Expr],
        (view, tie): (&V, Option<&W>),
        slots: &mut Vec<usize>,
        vars: &[usize],
        cands: &[usize],
    ) -> f32 {
        if vars.is_empty() || cands.is_empty() {
            return conjunction(terms, slots, view);
        }
        // The conjuncts, each at the level of the search where its last variable is bound
        // (level 0: none of `vars`; the search binds `vars[n - 1]` first, `vars[0]` last).
        let n = vars.len();
        let mut parts = Vec::new();
        for t in terms {
            conjuncts(t, &mut parts);
        }
        let mut ready: Vec<Vec<&Expr>> = vec![Vec::new(); n + 1];
        for e in parts {
            let mut used = Vec::new();
            vars_in(e, usize::MAX, &mut used);
            let level = used
                .iter()
                .filter_map(|u| vars.iter().position(|v| v == u))
                .map(|k| n - k)
                .max()
                .unwrap_or(0);
            ready[level].push(e);
        }
        let mut search = Search {
            ready,
            view,
            tie,
            terms,
            vars,
            cands,
            best: Best {
                value: f32::MIN,
                now: None,
                sure: i64::MIN,
                slots: slots.clone(),
            },
            values: Vec::new(),
        };
        let (mut root, mut log) = (f32::MAX, 0.0f64);
        for e in &search.ready[0] {
            let x = eval(e, slots, view);
            root = root.min(x);
            log += log_truth(x);
            search.values.push(x);
        }
        search.go(0, (root, log), slots);
        *slots = search.best.slots;
        search.best.value
    }
}

/// How sure a binding is of all its conjuncts, not only its weakest: the sum of their logarithms
/// (their product), in millionths, floored. Ties on the weakest conjunct go to the larger; read
/// from the values sorted, so the same values in any order give the same key.
fn sureness(values: &[f32]) -> i64 {
    let mut v = values.to_vec();
    v.sort_by(f32::total_cmp);
    millionths(v.iter().map(|&x| log_truth(x)).sum())
}

/// The logarithm of a truth value (0 read as 1e-30).
fn log_truth(x: f32) -> f64 {
    f64::from(x).max(1e-30).ln()
}

/// A sum of logarithms as [`sureness`] keys it.
fn millionths(log: f64) -> i64 {
    (log * 1e6).floor() as i64
}

/// The fuzzy conjunction (min) of `terms` under `slots`.
fn conjunction(terms: &[&Expr], slots: &mut Vec<usize>, values: &impl AtomValues<f32>) -> f32 {
    terms
        .iter()
        .map(|e| eval(e, slots, values))
        .fold(f32::MAX, f32::min)
}

/// `e`'s top-level conjuncts (an empty conjunction is one, true).
fn conjuncts<'e>(e: &'e Expr, out: &mut Vec<&'e Expr>) {
    match e {
        Expr::And(xs) if !xs.is_empty() => xs.iter().for_each(|x| conjuncts(x, out)),
        _ => out.push(e),
    }
}

/// [`AbilPolicy::bind`]'s depth-first search over bindings.
struct Search<'a, V, W> {
    ready: Vec<Vec<&'a Expr>>,
    view: &'a V,
    tie: Option<&'a W>,
    terms: &'a [&'a Expr],
    vars: &'a [usize],
    cands: &'a [usize],
    best: Best,
    /// The values of the conjuncts read on the way to the current branch.
    values: Vec<f32>,
}

/// The best binding so far.
struct Best {
    /// Its value, the min of its conjuncts on the view.
    value: f32,
    /// Its conjunction on the tie-break values, once needed.
    now: Option<f32>,
    /// [`sureness`] of its conjuncts on the view.
    sure: i64,
    slots: Vec<usize>,
}

impl<V: AtomValues<f32>, W: AtomValues<f32>> Search<'_, V, W> {
    /// Binds the variable of `level` to each candidate in turn; `partial` is the min of the
    /// conjuncts read so far and the sum of their logarithms.
    fn go(&mut self, level: usize, partial: (f32, f64), slots: &mut Vec<usize>) {
        let n = self.vars.len();
        let v = self.vars[n - 1 - level];
        for i in 0..self.cands.len() {
            slots[v] = self.cands[i];
            let mark = self.values.len();
            let (mut p, mut log) = partial;
            let mut dead = false;
            for e in &self.ready[level + 1] {
                if self.hopeless(p, log) {
                    dead = true;
                    break;
                }
                let x = eval(e, slots, self.view);
                p = p.min(x);
                log += log_truth(x);
                self.values.push(x);
            }
            if !dead && !self.hopeless(p, log) {
                if level + 1 < n {
                    self.go(level + 1, (p, log), slots);
                } else {
                    self.leaf(p, slots);
                }
            }
            self.values.truncate(mark);
        }
    }

    /// A full binding of value `p`: the best if higher, or if equal and it wins the tie-break
    /// (this step's readings, where given, then [`sureness`]).
    fn leaf(&mut self, p: f32, slots: &mut Vec<usize>) {
        if p < self.best.value {
            return;
        }
        let sure = sureness(&self.values);
        if p > self.best.value {
            self.best = Best {
                value: p,
                now: None,
                sure,
                slots: slots.clone(),
            };
            return;
        }
        let (terms, tie) = (self.terms, self.tie);
        let mine = tie.map_or(0.0, |t| conjunction(terms, slots, t));
        let best = &mut self.best;
        let theirs = tie.map_or(0.0, |t| {
            *best
                .now
                .get_or_insert_with(|| conjunction(terms, &mut best.slots.clone(), t))
        });
        if (mine, sure) > (theirs, best.sure) {
            self.best = Best {
                value: p,
                now: tie.map(|_| mine),
                sure,
                slots: slots.clone(),
            };
        }
    }

    /// No binding under a branch whose conjuncts are down to `p` (the sum of their logarithms
    /// `log`) can replace the best: a higher value is needed, or an equal one that wins the
    /// tie-break. Each conjunct more can only lower both; this step's readings, where they break
    /// ties, are read only at the leaves, so an equal value is then never given up.
    fn hopeless(&self, p: f32, log: f64) -> bool {
        p < self.best.value
            || (p == self.best.value
                && self.tie.is_none()
                && millionths(log + 1e-9) <= self.best.sure)
    }
}

/// Per node of the KB, one more than the edges from its start node to it (the start 1), and 0
/// where none leads: a node the start cannot reach is never the deeper.
fn depths(kb: &KnowledgeBase) -> Vec<usize> {
    let mut d: Vec<Option<usize>> = vec![None; kb.nodes.len()];
    let start = kb.start_index();
    d[start] = Some(0);
    let mut q = std::collections::VecDeque::from([start]);
    while let Some(n) = q.pop_front() {
        let here = d[n].unwrap_or(0);
        for e in kb.out_edges(n) {
            let t = kb.edge_target(e);
            if d[t].is_none() {
                d[t] = Some(here + 1);
                q.push_back(t);
            }
        }
    }
    d.into_iter().map(|x| x.map_or(0, |x| x + 1)).collect()
}

/// Where the agent can be now if it was in node `m` a step ago, for every `m`, with weights:
/// `learned` ([`learned_reach`] of every node), and where a primitive edge from any of those
/// fired (its action, `last`, was just executed), its target and the target's own learned reach.
fn reach<'a>(
    kb: &KnowledgeBase,
    learned: &'a [Vec<(usize, f32)>],
    last: Option<&String>,
) -> std::borrow::Cow<'a, [Vec<(usize, f32)>]> {
    let fired: Vec<usize> = (0..kb.edges.len())
        .filter(|&e| {
            matches!(&kb.edges[e].behaviour, Behaviour::Primitive { action, .. }
                if last == Some(action))
        })
        .collect();
    if fired.is_empty() {
        return std::borrow::Cow::Borrowed(learned);
    }
    let mut all = learned.to_vec();
    for out in &mut all {
        let from: Vec<usize> = out.iter().map(|o| o.0).collect();
        for &e in &fired {
            let source = kb.node_index(&kb.edges[e].from.0);
            if !source.is_some_and(|n| from.contains(&n)) {
                continue;
            }
            // The primitive's target, and what learned operators lead on to from there: a node
            // can hold the moment the primitive is done (an item dropped on the table leaves the
            // agent facing the next one), with no step of its operator taken.
            for &(t, w) in &learned[kb.edge_target(e)] {
                match out.iter_mut().find(|o| o.0 == t) {
                    Some(o) => o.1 = o.1.max(w),
                    None => out.push((t, w)),
                }
            }
        }
    }
    std::borrow::Cow::Owned(all)
}

/// Where the agent can be a step after being in node `m`, by learned operators alone, with
/// weights: staying put (1), and any node down a chain of learned edges (halving per edge; a
/// module may bring several about in one step).
fn learned_reach(kb: &KnowledgeBase, m: usize) -> Vec<(usize, f32)> {
    let mut out = vec![(m, 1.0f32)];
    let mut frontier = vec![m];
    let mut w = 1.0;
    while !frontier.is_empty() {
        w *= 0.5;
        let mut next = Vec::new();
        for &n in &frontier {
            for e in kb.out_edges(n) {
                let t = kb.edge_target(e);
                if matches!(kb.edges[e].behaviour, Behaviour::Learned { .. })
                    && !out.iter().any(|o| o.0 == t)
                {
                    out.push((t, w));
                    next.push(t);
                }
            }
        }
        frontier = next;
    }
    out
}

/// `e` with its positive given literals made true: the condition as an operator that brings them
/// about will leave it (negative ones keep their current truth).
fn relax_positive_given(e: &Expr, learned: &[bool]) -> Expr {
    match e {
        Expr::Lit {
            pred, neg: false, ..
        } if !learned.get(*pred as usize).copied().unwrap_or(false) => Expr::Const(true),
        Expr::Const(_) | Expr::Lit { .. } => e.clone(),
        Expr::And(xs) => Expr::And(
            xs.iter()
                .map(|x| relax_positive_given(x, learned))
                .collect(),
        ),
        Expr::Or(xs) => Expr::Or(
            xs.iter()
                .map(|x| relax_positive_given(x, learned))
                .collect(),
        ),
        Expr::Exists { slot, body } => Expr::Exists {
            slot: *slot,
            body: Box::new(relax_positive_given(body, learned)),
        },
        Expr::Forall { slot, body } => Expr::Forall {
            slot: *slot,
            body: Box::new(relax_positive_given(body, learned)),
        },
    }
}

/// `e` with every literal but those of `keep`'s predicates made true.
fn only_static(e: &Expr, keep: &[bool]) -> Expr {
    match e {
        Expr::Lit { pred, .. } if !keep.get(*pred as usize).copied().unwrap_or(false) => {
            Expr::Const(true)
        }
        Expr::Const(_) | Expr::Lit { .. } => e.clone(),
        Expr::And(xs) => Expr::And(xs.iter().map(|x| only_static(x, keep)).collect()),
        Expr::Or(xs) => Expr::Or(xs.iter().map(|x| only_static(x, keep)).collect()),
        Expr::Exists { slot, body } => Expr::Exists {
            slot: *slot,
            body: Box::new(only_static(body, keep)),
        },
        Expr::Forall { slot, body } => Expr::Forall {
            slot: *slot,
            body: Box::new(only_static(body, keep)),
        },
    }
}

/// The unary atoms of KB variables a conjunction asserts at its top (not under a quantifier, a
/// disjunction or a negation): (predicate, variable).
fn claimed_atoms(e: &Expr, n_vars: usize, out: &mut Vec<(u16, usize)>) {
    match e {
        Expr::Lit { pred, args, neg } if !neg && args.len() == 1 && (args[0] as usize) < n_vars => {
            if !out.contains(&(*pred, args[0] as usize)) {
                out.push((*pred, args[0] as usize));
            }
        }
        Expr::And(xs) => xs.iter().for_each(|x| claimed_atoms(x, n_vars, out)),
        _ => {}
    }
}

/// KB variables a compiled expression mentions.
fn vars_in(e: &Expr, n_vars: usize, out: &mut Vec<usize>) {
    match e {
        Expr::Const(_) => {}
        Expr::Lit { args, .. } => {
            for &a in args {
                if (a as usize) < n_vars && !out.contains(&(a as usize)) {
                    out.push(a as usize);
                }
            }
        }
        Expr::And(xs) | Expr::Or(xs) => xs.iter().for_each(|x| vars_in(x, n_vars, out)),
        Expr::Exists { body, .. } | Expr::Forall { body, .. } => vars_in(body, n_vars, out),
    }
}

/// The KB's operator selection and argument binding read only the domain's scene, given atoms and
/// the mission's parameters: ABIL acts in any domain.
impl AbilPolicy<'_> {
    /// Whether this step's node and binding come from the belief: acting on it, with readings
    /// better than chance (else the fallback acts, or without one the greedy rule).
    fn on_belief(&self) -> bool {
        self.acting == Acting::Filter && !self.flat()
    }

    /// Whether the perception's readings, independent or staying put, are no better than chance.
    fn flat(&self) -> bool {
        self.belief.error >= FLAT_ERROR || self.belief.persistent >= FLAT_ERROR
    }

    /// Atom values of state `s` as the belief holds them.
    fn belief_view<'a, D: Domain>(
        &'a self,
        s: &'a D::State,
        scene: &'a Scene,
    ) -> BeliefView<'a, D> {
        BeliefView {
            now: OneState {
                state: s,
                scene,
                tables: &self.tables,
                learned: &self.learned,
            },
            belief: &self.belief,
            is_static: &self.is_static,
        }
    }

    /// [`Self::bind`] on this step's readings (greedy) or on the belief (filter).
    fn value<D: Domain>(
        &self,
        terms: &[&Expr],
        (s, scene): (&D::State, &Scene),
        slots: &mut Vec<usize>,
        (vars, cands): (&[usize], &[usize]),
    ) -> f32 {
        let now: OneState<D> = OneState {
            state: s,
            scene,
            tables: &self.tables,
            learned: &self.learned,
        };
        if self.on_belief() {
            let view = self.belief_view::<D>(s, scene);
            Self::bind(terms, (&view, Some(&now)), slots, vars, cands)
        } else {
            Self::bind(terms, (&now, None::<&OneState<D>>), slots, vars, cands)
        }
    }

    /// The fallback's decision this step (`why` names it as the operator), when there is one.
    /// The fallback takes, in a state it has acted from since it took over, its best action not
    /// yet taken there ([`Tried`]): its own argmax can be as stuck as the choice it replaces
    /// (forward into a wall, a pickup with nothing in front: the state stays put, the same choice
    /// comes back, the loop never ends). It takes none of the `vetoed` actions
    /// ([`Self::vetoed`]).
    fn fallback_acts<D: Domain>(
        &mut self,
        s: &D::State,
        mission: &D::Mission,
        (node, belief): (usize, &[f32]),
        why: &str,
        vetoed: &[String],
    ) -> Option<Decision<D>> {
        let (f, active) = self.fallback.as_mut()?;
        if !*active {
            Policy::<D>::reset(f);
        }
        *active = true;
        let avoiding = f.tried.on;
        f.tried.on = true;
        f.forbidden = (0..f.actions.len())
            .filter(|&i| vetoed.contains(&f.actions[i]))
            .collect();
        let d: Decision<D> = f.act(s, mission);
        f.forbidden.clear();
        f.tried.on = avoiding;
        self.history = None;
        self.last_action = d.action.map(|a| D::action_name(a).to_string());
        Some(Decision {
            node: Some(self.kb.nodes[node].name.clone()),
            operator: Some(why.into()),
            belief: belief.to_vec(),
            ..d
        })
    }

    /// The KB's primitive actions the fallback may not take this step, on the belief: those of
    /// primitive edges none of whose source nodes holds, nor holds of an object as much as the
    /// node's static atoms (colours, types) hold of the object most like what it asks for. A
    /// baseline trying actions at a loop, or acting for a doubtful binding, would otherwise pick
    /// up the object in front when the belief says another is the one (irreversible); where the
    /// object in front is as like it as any (its static atoms misread for good, say), the
    /// baseline may. Flat beliefs veto nothing: they tell nothing.
    fn vetoed<D: Domain>(
        &self,
        conditions: &NodeConditions,
        (s, now): (&D::State, &Scene),
        cands: &[usize],
    ) -> Vec<String> {
        if !self.on_belief() || cands.is_empty() {
            return Vec::new();
        }
        let n_vars = self.kb.vars.len();
        let best = |e: &Expr| {
            let mut vars = Vec::new();
            vars_in(e, n_vars, &mut vars);
            let mut slots = vec![cands[0]; n_vars];
            self.value::<D>(&[e], (s, now), &mut slots, (&vars, cands))
        };
        let (mut allowed, mut vetoed) = (Vec::new(), Vec::new());
        for edge in &self.kb.edges {
            let Behaviour::Primitive { action, .. } = &edge.behaviour else {
                continue;
            };
            let Some(from) = self.kb.node_index(&edge.from.0) else {
                continue;
            };
            let held = best(&conditions.now[from]);
            let could = best(&conditions.now_static[from]);
            // With errors that stay put, no object clearly what the node asks for: the one in
            // front may be it, misread for good.
            let unclear = self.belief.persistent >= PERSISTENT_FLOOR && could <= self.kb.threshold;
            let out = if held > self.kb.threshold || unclear || held + VETO_MARGIN >= could {
                &mut allowed
            } else {
                &mut vetoed
            };
            if !out.contains(action) {
                out.push(action.clone());
            }
        }
        vetoed.retain(|a| !allowed.contains(a));
        vetoed
    }

    /// The node to act from, and its binding: greedily, the most advanced node whose condition
    /// holds on this step's readings; on the belief, after this step's readings are added, the
    /// most advanced of the nodes whose posterior is at least half the largest.
    fn choose_node<D: Domain>(
        &mut self,
        exprs: &[Expr],
        (s, now): (&D::State, &Scene),
        cands: &[usize],
    ) -> (usize, Vec<usize>) {
        let n_vars = self.kb.vars.len();
        let filter = self.on_belief();
        self.new_state = filter && self.belief.first_visit(D::noise_hash(0, s));
        if self.new_state {
            // Every static learned atom of every object the variables range over, in a state not
            // seen before this episode.
            for (pred, &st) in self.is_static.iter().enumerate() {
                if !(st && self.learned[pred] && self.kb.spec.predicates[pred].arity == 1) {
                    continue;
                }
                for &o in cands {
                    let p = self.tables.prob::<D>(s, now, pred as u16, &[o]);
                    self.belief.observe(pred as u16, now.objects[o].id, p);
                }
            }
            for &o in cands {
                self.belief.looked_at(now.objects[o].id);
            }
        }
        let mut like = vec![0.0f32; exprs.len()];
        let mut bound = vec![Vec::new(); exprs.len()];
        for (n, e) in exprs.iter().enumerate() {
            // Greedily, a node without a plan is never acted from: no look.
            if !filter && self.plans[n].is_none() {
                continue;
            }
            let mut vars = Vec::new();
            vars_in(e, n_vars, &mut vars);
            let mut slots = vec![cands[0]; n_vars];
            like[n] = self.value::<D>(&[e], (s, now), &mut slots, (&vars, cands));
            bound[n] = slots;
        }
        // The nodes the agent may be in: greedily those whose condition holds; on the belief,
        // after this step's readings are added, those whose posterior is at least `PLAUSIBLE` of
        // the largest.
        let candidate: Vec<bool> = if filter {
            let reach = reach(self.kb, &self.learned_reach, self.last_action.as_ref());
            self.belief.step(&reach, &like);
            let b = &self.belief.nodes;
            let top = b.iter().copied().fold(0.0f32, f32::max);
            (0..exprs.len())
                .map(|n| self.plans[n].is_some() && b[n] > 0.0 && b[n] >= PLAUSIBLE * top)
                .collect()
        } else {
            (0..exprs.len())
                .map(|n| self.plans[n].is_some() && like[n] > self.kb.threshold)
                .collect()
        };
        // Of a node and the target of one of its edges, both possible, the agent is at the target:
        // that edge's operator has done its work (facing a tool at the loop's head: the loop's
        // head leaves a shorter plan, through a shoe, but the agent stands before the tool).
        let frontier: Vec<bool> = (0..exprs.len())
            .map(|n| candidate[n] && !self.successors[n].iter().any(|&m| candidate[m]))
            .collect();
        let pool = if frontier.iter().any(|&f| f) {
            &frontier
        } else {
            &candidate
        };
        // Then the one with the shortest plan; of those, the deepest (on the belief, then the
        // most probable).
        let mut best: Option<(usize, usize)> = None; // (remaining, node)
        for n in (0..exprs.len()).filter(|&n| pool[n]) {
            let Some(r) = self.plans[n].as_ref().map(|(l, _)| *l) else {
                continue;
            };
            let deeper = |c: usize| {
                let (d, dc) = (self.depth[n], self.depth[c]);
                d > dc || (d == dc && filter && self.belief.nodes[n] > self.belief.nodes[c])
            };
            if best.is_none_or(|(cr, c)| r < cr || (r == cr && deeper(c))) {
                best = Some((r, n));
            }
        }
        match best {
            Some((_, n)) => (n, std::mem::take(&mut bound[n])),
            None => (self.kb.start_index(), vec![cands[0]; n_vars]),
        }
    }
}

/// The KB's operator selection and argument binding read only the domain's scene, given atoms and
/// the mission's parameters: ABIL acts in any domain.
impl<D: Domain> Policy<D> for AbilPolicy<'_> {
    fn reset(&mut self) {
        self.history = None;
        self.tried.reset();
        self.belief.reset();
        self.acted.clear();
        self.last_action = None;
        if let Some((f, active)) = &mut self.fallback {
            Policy::<D>::reset(f);
            *active = false;
        }
    }
    fn avoid_repeats(&mut self, on: bool) {
        self.tried.on = on;
        if let Some((f, _)) = &mut self.fallback {
            Policy::<D>::avoid_repeats(f, on);
        }
    }
    fn set_acting(&mut self, acting: Acting, error: f32) {
        AbilPolicy::set_acting(self, acting, error);
    }
    fn set_persistent_error(&mut self, error: f32) {
        AbilPolicy::set_persistent_error(self, error);
    }
    fn set_fused(&mut self, on: bool) {
        self.fused = on;
        if let Some((f, _)) = &mut self.fallback {
            Policy::<D>::set_fused(f, on);
        }
    }
    fn act(&mut self, s: &D::State, mission: &D::Mission) -> Decision<D> {
        let params = D::mission_params(mission);
        let conditions = self.exprs(&params);
        let exprs = &conditions.now;
        let n_vars = self.kb.vars.len();
        let now = D::scene(s);
        // Variables range over the scene's objects but the scenery, as for the networks.
        let cands = features::behaviour_objects(&now);
        let (node, mut slots) = self.choose_node::<D>(exprs, (s, &now), &cands);
        let Some(alts) = self.plans[node].as_ref().map(|(_, a)| a.clone()) else {
            return Decision::default();
        };
        let arg_vars_of = |edge: usize| -> Vec<usize> {
            self.kb.edges[edge]
                .args
                .iter()
                .filter_map(|(v, _)| self.kb.vars.iter().position(|(w, _)| w == v))
                .collect()
        };
        // The operator's arguments are bound jointly with the node's variables: the binding that
        // best satisfies both the node's condition now and the target's as it will hold once the
        // operator has run (given atoms relaxed). A node alone under-constrains its variables
        // (Put's start says only that a and b are apart). Where the KB offers alternatives (a
        // book picked from the floor or from the table; the cabinet gone to to put the plate in,
        // or to open it first), the shortest whose target can hold is taken, else the one that
        // comes closest.
        let mut best: Option<(f32, usize, Vec<usize>)> = None;
        for &edge in &alts {
            let arg_vars = arg_vars_of(edge);
            let mut sl = slots.clone();
            if arg_vars.is_empty() && alts.len() == 1 {
                best = Some((1.0, edge, sl));
                break;
            }
            let target = self.kb.edge_target(edge);
            let mut vars = Vec::new();
            vars_in(&exprs[node], n_vars, &mut vars);
            vars_in(&exprs[target], n_vars, &mut vars);
            for &v in &arg_vars {
                if !vars.contains(&v) {
                    vars.push(v);
                }
            }
            // The target as the operator will leave it: what it must make true of the given atoms
            // (facing the object) relaxed, what must stay false (the book not yet on the shelf)
            // read as it is now.
            let v = self.value::<D>(
                &[&exprs[node], &conditions.after[target]],
                (s, &now),
                &mut sl,
                (&vars, &cands),
            );
            if best.as_ref().is_none_or(|b| v > b.0) {
                best = Some((v, edge, sl));
            }
            if v > self.kb.threshold {
                break;
            }
        }
        let Some((value, mut edge, bound)) = best else {
            return Decision::default();
        };
        slots = bound;
        let belief = if self.on_belief() {
            self.belief.nodes.clone()
        } else {
            Vec::new()
        };
        // On the belief: where it is flat, the fallback acts; an irreversible primitive not sure
        // enough gives way to the learned operator that leads to its node (one more step, one
        // more reading).
        if self.acting == Acting::Filter {
            let primitive = matches!(self.kb.edges[edge].behaviour, Behaviour::Primitive { .. });
            let flat = self.flat();
            // Only while looking again can tell more: in a state seen before the readings are the
            // same, and waiting would go round in circles; an object looked at enough times reads
            // the way it will keep reading.
            let looked = |o: usize| now.objects.get(o).map_or(0, |x| self.belief.looks(x.id));
            let settled = arg_vars_of(edge)
                .iter()
                .all(|&v| looked(slots[v]) >= belief::ENOUGH_LOOKS);
            let unsure = primitive && value < PRIMITIVE_CONFIDENCE && self.new_state && !settled;
            // What the binding claims of its objects' static atoms (colours, types), on the
            // belief: with errors that stay put, looking again will not make it surer, and a
            // claim at even odds or less, where the readings favour another value of an atom
            // it claims (the object read as another colour), leaves the KB's nodes unable to
            // follow the agent (the node the operator leads to never holds). An object read as
            // two colours, one of them the claimed, is as likely the one as not: the KB acts on
            // it, unless a primitive of the KB (irreversible) takes that object, where even odds
            // are the baseline's, which reads the object itself.
            let doubtful = || {
                let target = self.kb.edge_target(edge);
                let view = self.belief_view::<D>(s, &now);
                let mut sl = slots.clone();
                let claims = [
                    &conditions.now_static[node],
                    &conditions.after_static[target],
                ];
                let claim = claims
                    .iter()
                    .map(|e| eval(e, &mut sl, &view))
                    .fold(f32::MAX, f32::min);
                let atoms = conditions.now_claimed[node]
                    .iter()
                    .chain(&conditions.after_claimed[target]);
                claim <= self.kb.threshold
                    && atoms.into_iter().any(|&(pred, v)| {
                        let id = now.objects.get(slots[v]).map(|o| o.id);
                        self.primitive_vars[v]
                            || id.is_some_and(|id| self.belief.rivalled(pred, id, VETO_MARGIN))
                    })
            };
            let doubtful = !flat && self.belief.persistent >= PERSISTENT_FLOOR && doubtful();
            if flat || doubtful {
                let why = if flat {
                    "fallback (flat belief)"
                } else {
                    "fallback (doubtful binding)"
                };
                let vetoed = self.vetoed::<D>(&conditions, (s, &now), &cands);
                let d = self.fallback_acts(s, mission, (node, &belief), why, &vetoed);
                if let Some(d) = d {
                    return d;
                }
            }
            if unsure
                && let Some(e) = (0..self.kb.edges.len()).find(|&e| {
                    self.kb.edge_target(e) == node
                        && matches!(self.kb.edges[e].behaviour, Behaviour::Learned { .. })
                })
            {
                edge = e;
            }
        }
        let arg_vars = arg_vars_of(edge);
        let objects: Vec<usize> = arg_vars.iter().map(|&v| slots[v]).collect();
        let ids: Vec<u32> = objects
            .iter()
            .filter_map(|&o| now.objects.get(o).map(|x| x.id))
            .collect();
        if self.acting == Acting::Filter {
            // On the belief, repeats not avoided: the choice made from this state before, made
            // again, goes round the same loop; the fallback takes this step.
            if self.on_belief() && !self.tried.on && self.fallback.is_some() {
                let choice = (edge, ids.clone());
                let key = D::noise_hash(0, s);
                if self.acted.get(&key) == Some(&choice) {
                    let vetoed = self.vetoed::<D>(&conditions, (s, &now), &cands);
                    let why = "fallback (loop)";
                    let d = self.fallback_acts(s, mission, (node, &belief), why, &vetoed);
                    if let Some(d) = d {
                        return d;
                    }
                }
                self.acted.insert(key, choice);
            }
            if let Some((_, active)) = &mut self.fallback {
                *active = false;
            }
        }
        let e = &self.kb.edges[edge];
        let mut probs = Vec::new();
        let mut history = None;
        let action = match &e.behaviour {
            Behaviour::Primitive { action, .. } => D::action_from_name(action),
            Behaviour::Learned { .. } => {
                self.modules
                    .iter()
                    .position(|m| m.op == e.op)
                    .and_then(|mi| {
                        let m = &self.modules[mi];
                        let goal = goal_tokens(self.kb, &params);
                        let batch = match &m.net {
                            ModuleHead::Bc(_) => window_batch(
                                &[&now],
                                std::slice::from_ref(&objects),
                                &self.kb.spec.scene,
                                &goal,
                                None,
                            ),
                            ModuleHead::Dt(_) => {
                                // The window restarts with each operator, as in training.
                                let prev = self.history.as_ref().filter(|h| h.edge == edge);
                                let slots = |st: &Scene| -> Vec<usize> {
                                    ids.iter()
                                        .filter_map(|&id| features::scene_slot_of(st, id as usize))
                                        .collect()
                                };
                                let (scenes, pa) = match prev {
                                    Some(h) => (vec![&h.scene, &now], Some(h.action)),
                                    None => (vec![&now], None),
                                };
                                let bound: Vec<Vec<usize>> =
                                    scenes.iter().map(|st| slots(st)).collect();
                                window_batch(&scenes, &bound, &self.kb.spec.scene, &goal, pa)
                            }
                        };
                        let frozen = self.frozen[mi].as_mut().filter(|_| self.fused);
                        let out =
                            run_net(frozen, &batch, &self.device, |scene, bound, goal, prev| {
                                match &m.net {
                                    ModuleHead::Bc(net) => net.forward(scene, bound, goal),
                                    ModuleHead::Dt(net) => net.forward(scene, bound, goal, prev),
                                }
                            });
                        let (logits, values) = out.split_at(m.actions.len().min(out.len()));
                        probs = named_probs(&m.actions, logits);
                        // The state as this operator sees it: the same scene under another operator or
                        // binding is another choice.
                        let key = ids.iter().fold(
                            crate::domain::mix(D::noise_hash(0, s), edge as u64),
                            |h, &id| crate::domain::mix(h, id as u64),
                        );
                        let i = self.tried.choose(key, logits);
                        if m.net.kind() == HeadKind::Dt {
                            history = Some(History {
                                edge,
                                scene: now.clone(),
                                action: i,
                            });
                        }
                        regressed_action::<D>(s, m.actions.get(i), values)
                    })
            }
        };
        self.history = history;
        self.last_action = action.map(|a| D::action_name(a).to_string());
        let mut posterior = Vec::new();
        if self.on_belief() {
            for &id in &ids {
                for (pred, p) in self.kb.spec.predicates.iter().enumerate() {
                    if !(self.is_static[pred] && self.learned[pred] && p.arity == 1) {
                        continue;
                    }
                    if let Some(q) = self.belief.static_prob(pred as u16, id)
                        && q > 0.5
                    {
                        posterior.push((p.name.clone(), id as usize, q));
                    }
                }
            }
        }
        Decision {
            node: Some(self.kb.nodes[node].name.clone()),
            operator: Some(e.label()),
            objects: objects
                .iter()
                .map(|&o| now.objects.get(o).map_or(o, |x| x.id as usize))
                .collect(),
            action,
            probs,
            belief,
            posterior,
        }
    }
}

/// The expert's plan for an episode, replayed action by action: the reference a rollout viewer
/// compares policies with (the domain plans it: `envs::<domain>` has the planner).
pub struct ExpertPolicy<D: Domain> {
    plan: std::collections::VecDeque<D::Action>,
}

impl<D: Domain> ExpertPolicy<D> {
    pub fn new(plan: Vec<D::Action>) -> ExpertPolicy<D> {
        ExpertPolicy { plan: plan.into() }
    }
}

impl<D: Domain> Policy<D> for ExpertPolicy<D> {
    fn act(&mut self, _: &D::State, _: &D::Mission) -> Decision<D> {
        Decision {
            operator: Some("expert".into()),
            action: self.plan.pop_front(),
            ..Decision::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{AbilPolicy, Tried, conjuncts, sureness};
    use crate::logic::{AtomValues, Expr, eval};
    use rand::{RngExt, SeedableRng};

    /// Values of two predicates (unary and binary) over five objects, some exact, some not.
    struct Values(Vec<f32>);
    impl AtomValues<f32> for Values {
        fn n_objects(&self) -> usize {
            5
        }
        fn atom(&self, pred: u16, args: &[usize]) -> f32 {
            let b = args.get(1).copied().unwrap_or(0);
            self.0[(pred as usize * 25 + args[0] * 5 + b) % self.0.len()]
        }
        fn constant(&self, v: f32) -> f32 {
            v
        }
    }

    /// The binding every assignment read in order gives (vars[0] fastest, the first best kept,
    /// ties on equal values broken by `tie`, then by the product of the conjuncts).
    fn exhaustive(
        terms: &[&Expr],
        view: &Values,
        tie: Option<&Values>,
        slots: &mut Vec<usize>,
        vars: &[usize],
        cands: &[usize],
    ) -> f32 {
        let value = |sl: &mut Vec<usize>, v: &Values| {
            terms
                .iter()
                .map(|e| eval(e, sl, v))
                .fold(f32::MAX, f32::min)
        };
        let mut best: (f32, Option<(f32, i64)>, Vec<usize>) = (f32::MIN, None, slots.clone());
        let mut idx = vec![0usize; vars.len()];
        loop {
            for (k, &v) in vars.iter().enumerate() {
                slots[v] = cands[idx[k]];
            }
            let val = value(slots, view);
            // Ties: this step's readings' conjunction, then how sure of every conjunct.
            let key = |sl: &mut Vec<usize>| {
                let mut parts = Vec::new();
                terms.iter().for_each(|t| conjuncts(t, &mut parts));
                let vals: Vec<f32> = parts.iter().map(|e| eval(e, sl, view)).collect();
                (tie.map_or(0.0, |t| value(sl, t)), sureness(&vals))
            };
            if val > best.0 {
                best = (val, None, slots.clone());
            } else if val == best.0 {
                let mine = key(slots);
                let theirs = *best.1.get_or_insert_with(|| key(&mut best.2.clone()));
                if mine > theirs {
                    best = (val, Some(mine), slots.clone());
                }
            }
            let mut k = 0;
            loop {
                if k == vars.len() {
                    *slots = best.2;
                    return best.0;
                }
                idx[k] += 1;
                if idx[k] < cands.len() {
                    break;
                }
                idx[k] = 0;
                k += 1;
            }
        }
    }

    /// Of bindings equally sure of their weakest conjunct, the one surest of the others is kept,
    /// not the first in the scene's order (which is the world generator's).
    #[test]
    fn a_tie_on_the_weakest_conjunct_goes_to_the_binding_surest_of_the_rest() {
        // p0(x) & p1(x): object 0 reads (0.6, 0.7), object 1 (0.6, 0.95), object 2 (0.5, 1).
        let mut v = vec![0.0f32; 50];
        (v[0], v[25]) = (0.6, 0.7);
        (v[5], v[30]) = (0.6, 0.95);
        (v[10], v[35]) = (0.5, 1.0);
        let view = Values(v);
        let lit = |pred| Expr::Lit {
            pred,
            args: vec![0],
            neg: false,
        };
        let term = Expr::And(vec![lit(0), lit(1)]);
        for cands in [vec![0, 1, 2], vec![2, 1, 0], vec![1, 0, 2]] {
            let mut slots = vec![0usize; 1];
            let value =
                AbilPolicy::bind(&[&term], (&view, None::<&Values>), &mut slots, &[0], &cands);
            assert_eq!(
                (value, slots[0]),
                (0.6, 1),
                "candidates in the order {cands:?}"
            );
        }
        // An exact tie keeps the first.
        let view = Values(
            (0..50)
                .map(|i| if i % 5 == 0 { 0.8 } else { 0.0 })
                .collect(),
        );
        let mut slots = vec![0usize; 1];
        AbilPolicy::bind(
            &[&term],
            (&view, None::<&Values>),
            &mut slots,
            &[0],
            &[2, 0, 1],
        );
        assert_eq!(slots[0], 2);
    }

    /// The search that leaves hopeless branches unread binds what reading every binding binds,
    /// with and without a tie-break, on random conjunctions over three variables.
    #[test]
    fn binding_by_search_is_binding_by_enumeration() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let levels = [0.0, 0.2, 0.5, 0.8, 1.0];
        let mut below_one = false;
        for round in 0..3000 {
            let view = Values((0..50).map(|_| levels[rng.random_range(0..5)]).collect());
            let tie = Values((0..50).map(|_| levels[rng.random_range(0..5)]).collect());
            let lit = |rng: &mut rand_chacha::ChaCha8Rng| Expr::Lit {
                pred: rng.random_range(0..2),
                args: (0..rng.random_range(1..3))
                    .map(|_| rng.random_range(0..4))
                    .collect(),
                neg: rng.random_bool(0.4),
            };
            let term = |rng: &mut rand_chacha::ChaCha8Rng| match rng.random_range(0..4) {
                0 => Expr::Or(vec![lit(rng), lit(rng)]),
                1 => Expr::Exists {
                    slot: 3,
                    body: Box::new(Expr::And(vec![lit(rng), lit(rng)])),
                },
                _ => Expr::And((0..rng.random_range(0..4)).map(|_| lit(rng)).collect()),
            };
            let terms: Vec<Expr> = (0..rng.random_range(1..3))
                .map(|_| term(&mut rng))
                .collect();
            let refs: Vec<&Expr> = terms.iter().collect();
            let vars: Vec<usize> = [vec![0], vec![0, 1], vec![2, 0, 1]][round % 3].clone();
            let cands: Vec<usize> = (0..rng.random_range(1..6)).collect();
            for tie in [None, Some(&tie)] {
                let (mut a, mut b) = (vec![4usize; 4], vec![4usize; 4]);
                let fast = AbilPolicy::bind(&refs, (&view, tie), &mut a, &vars, &cands);
                let full = exhaustive(&refs, &view, tie, &mut b, &vars, &cands);
                assert_eq!(fast, full, "{terms:?}");
                assert_eq!(a[..3], b[..3], "{terms:?} {vars:?}");
                below_one |= fast < 1.0;
            }
        }
        assert!(
            below_one,
            "every binding satisfied every conjunction: nothing to choose"
        );
    }

    /// After a primitive, the agent can already be where learned operators lead from its target:
    /// an item dropped on the table leaves it facing the next item (collect's `at-o`, one
    /// `goto` past `next`), and the filter must give that node the weight of a step, else it lags
    /// a step behind greedy on exact readings.
    #[test]
    fn a_primitive_reaches_on_to_what_learned_operators_lead_to_from_its_target() {
        let kb = crate::catalogue::load_kb(std::path::Path::new(
            "kbs/minibehavior/collect-misplaced-items.kb",
        ))
        .unwrap();
        let node = |n: &str| kb.node_index(n).unwrap();
        let learned: Vec<Vec<(usize, f32)>> = (0..kb.nodes.len())
            .map(|m| super::learned_reach(&kb, m))
            .collect();
        let weight = |r: &[Vec<(usize, f32)>], from: &str, to: &str| {
            r[node(from)]
                .iter()
                .find(|x| x.0 == node(to))
                .map_or(0.0, |x| x.1)
        };
        // Without the drop, `at-o` is two operators past `at-table`, one of them a primitive.
        let none = super::reach(&kb, &learned, None);
        assert_eq!(weight(&none, "at-table", "at-o"), 0.0);
        let drop = Some("drop_2".to_string());
        let after = super::reach(&kb, &learned, drop.as_ref());
        assert_eq!(weight(&after, "at-table", "next"), 1.0);
        assert_eq!(weight(&after, "at-table", "goal"), 1.0);
        // `next`'s `goto(o)` counts as one learned step, as from `next` itself.
        assert_eq!(
            weight(&after, "at-table", "at-o"),
            weight(&learned, "next", "at-o")
        );
        assert!(weight(&after, "at-table", "at-o") > 0.0);
        // From `has-o` too: `goto(t)` then the drop.
        assert!(weight(&after, "has-o", "at-o") > 0.0);
        // A primitive not executed reaches nothing new.
        let pick = Some("pickup_0".to_string());
        let other = super::reach(&kb, &learned, pick.as_ref());
        assert_eq!(weight(&other, "at-table", "at-o"), 0.0);
    }

    #[test]
    fn tried_takes_the_next_best_action_in_a_state_it_has_acted_from() {
        let logits = [0.1, 2.0, 1.0];
        let mut off = Tried::default();
        assert_eq!([off.choose(7, &logits), off.choose(7, &logits)], [1, 1]);
        let mut on = Tried {
            on: true,
            ..Tried::default()
        };
        // The argmax first, then the next best from the same state, the worst last.
        assert_eq!(on.choose(7, &logits), 1);
        assert_eq!(on.choose(7, &logits), 2);
        // Another state is untouched.
        assert_eq!(on.choose(8, &logits), 1);
        assert_eq!(on.choose(7, &logits), 0);
        // Every action taken there: the record starts over.
        assert_eq!(on.choose(7, &logits), 1);
        on.reset();
        assert_eq!(on.choose(8, &logits), 1);
    }
}

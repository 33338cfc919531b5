//! Generic sequential abduction (paper Eq. 1). For one demonstration and a perception, find the
//! bindings of the KB's variables and a monotone path through its state machine (start at t = 0,
//! move only along edges, a goal node at T for a successful demo) minimising Σ_t ‖z_t − f(s_t)‖²,
//! by dynamic programming over (t, node, edge being executed) for each candidate binding.
//! Given atoms are exact, so they pin segment boundaries (a primitive edge's action must be the
//! demo's action at that step) and prune bindings (a variable under `facing` or `holding` can only
//! be an object that is faced or held at some step).
//! Architecture invariant: nothing here knows a task or a domain; it reads a `KnowledgeBase`, a
//! `Trajectory` and a `Perception`.

mod compiled;
mod cost;
pub mod grade;
pub mod inspect;
mod labels;
pub mod perception;
pub mod run;

pub use compiled::goal_formula;
pub(crate) use compiled::resolver;
pub use perception::{Perception, Synthetic, SyntheticPerception};

use crate::domain::{DomainSpec, Trajectory};
use crate::kb::KnowledgeBase;
use compiled::CompiledKb;
use cost::Scene;
use serde::Serialize;
use std::collections::HashMap;

/// A fast, non-cryptographic hasher for the abductor's own maps (keys are small integers; the
/// output never depends on iteration order, see `labels`): the Fx multiply-rotate of rustc.
#[derive(Default, Clone, Copy)]
pub(crate) struct FxHasher(u64);

impl std::hash::Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut w = [0u8; 8];
            w[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(w));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.add(i as u64);
    }
    fn write_u16(&mut self, i: u16) {
        self.add(i as u64);
    }
    fn write_u32(&mut self, i: u32) {
        self.add(i as u64);
    }
    fn write_u64(&mut self, i: u64) {
        self.add(i);
    }
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

impl FxHasher {
    fn add(&mut self, w: u64) {
        self.0 = (self.0.rotate_left(5) ^ w).wrapping_mul(0x517c_c1b7_2722_0a95);
    }
}

/// A `HashMap` with [`FxHasher`].
pub(crate) type FxMap<K, V> = HashMap<K, V, std::hash::BuildHasherDefault<FxHasher>>;

/// `(t, predicate, objects)`: one ground atom at one step.
type AtomAt = (u16, u16, Args);

/// Up to [`MAX_ARITY`] object indices and how many there are (a fixed-size key: no allocation
/// per label).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
struct Args([u16; MAX_ARITY], u8);

/// The largest predicate arity abduction labels (every domain's predicates are at most binary).
const MAX_ARITY: usize = 4;

impl Args {
    fn of(args: &[usize]) -> Args {
        let mut a = [0u16; MAX_ARITY];
        for (i, &o) in args.iter().take(MAX_ARITY).enumerate() {
            a[i] = o as u16;
        }
        Args(a, args.len().min(MAX_ARITY) as u8)
    }
    fn as_slice(&self) -> &[u16] {
        &self.0[..self.1 as usize]
    }
}
/// A ground atom without its step.
type Atom = (u16, Vec<usize>);

/// A label abduction gives one learned ground atom at one step.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PseudoLabel {
    pub t: u16,
    /// Domain predicate index.
    pub pred: u16,
    pub args: Vec<u16>,
    pub value: bool,
    /// 1 normally; 0 where two sources of the KB disagreed (the label is then not to be trained on).
    pub weight: f32,
}

/// What abduction found for one demo.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Abduction {
    /// The object bound to each KB variable; [`UNBOUND`] for one no visited node mentions.
    pub binding: Vec<usize>,
    /// The KB node at each state `s_0 … s_T`.
    pub nodes: Vec<usize>,
    /// The KB edge (operator) executed at each step `0 … T−1`: the segmentation.
    pub ops: Vec<usize>,
    pub labels: Vec<PseudoLabel>,
    /// Goal-consistency targets per state: false before T, true at T for a successful demo; all
    /// false for a failed one.
    pub goal: Vec<bool>,
    /// Σ_t ‖z_t − f(s_t)‖² of the chosen path (0 for a perfect fit).
    pub cost: f32,
    /// False for a failed demo no path short of the goal explains: it then carries its goal labels
    /// only (its node labels would assert what the failure shows to be false).
    pub segmented: bool,
    /// Where a rebound variable (repetition) takes a new object: from state `t` on, `var` is
    /// `object`. `binding` holds the objects at t = 0.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub rebinds: Vec<Rebind>,
}

/// A rebound variable's new object, from state `t` on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Rebind {
    pub t: usize,
    pub var: usize,
    pub object: usize,
}

impl Abduction {
    /// The binding in force at state `t` (the t = 0 binding with the rebinds up to `t`).
    pub fn binding_at(&self, t: usize) -> Vec<usize> {
        let mut b = self.binding.clone();
        for r in self.rebinds.iter().take_while(|r| r.t <= t) {
            b[r.var] = r.object;
        }
        b
    }
}

/// A demo no path through the KB explains, and why.
#[derive(Clone, Debug, PartialEq, Serialize, thiserror::Error)]
pub enum Misfit {
    #[error("no path through the KB explains the demo: {detail}")]
    NoPath { detail: String },
    #[error("the KB cannot be compiled for this mission: {0}")]
    Compile(AbduceError),
}

/// Why a KB cannot be abduced with.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, thiserror::Error)]
pub enum AbduceError {
    #[error(
        "KB `{kb}` was not resolved against its domain `{domain}` (load it with \
         `KnowledgeBase::from_source`)"
    )]
    Unresolved { kb: String, domain: String },
    /// A node's condition does not compile for the mission (`at` is its place in the KB file).
    #[error("node `{node}` at {at}: {message}")]
    Node {
        node: String,
        at: String,
        message: String,
    },
    /// An edge's effect names an unknown parameter, predicate or variable.
    #[error("edge {edge}: {message}")]
    Effect { edge: String, message: String },
    #[error("constraint: {0}")]
    Constraint(String),
}

/// Abduction for one KB, compiled once per distinct mission.
pub struct Abductor<'k> {
    pub kb: &'k KnowledgeBase,
    domain: DomainSpec,
    compiled: HashMap<Vec<(String, String)>, CompiledKb>,
}

const NONE: u32 = u32::MAX;
/// The binding of a variable the path never needs (no visited node mentions it).
pub const UNBOUND: usize = usize::MAX;

/// A DP back-pointer: the previous state, its lane, and the node arrived at before the zero-step
/// closure.
type Back = (u32, u32, u32);
/// A node's cost under a lane at a step: `(node, lane, t, slots)`.
type CostFn<'a> = dyn FnMut(usize, usize, usize, &mut Vec<usize>) -> f32 + 'a;

/// A node's cost at every step, by (node, the objects of the variables it mentions).
type CostMemo = FxMap<(usize, Vec<usize>), std::rc::Rc<Vec<f32>>>;

/// A DP state: a node and what happens next (an outgoing edge, or the end of the demo).
#[derive(Clone, Copy, PartialEq, Eq)]
struct St {
    node: usize,
    edge: Option<usize>,
}

impl<'k> Abductor<'k> {
    pub fn new(kb: &'k KnowledgeBase) -> Result<Abductor<'k>, AbduceError> {
        if kb.spec.name != kb.domain {
            return Err(AbduceError::Unresolved {
                kb: kb.name.clone(),
                domain: kb.domain.clone(),
            });
        }
        let domain = kb.spec.clone();
        if let Some(p) = domain.predicates.iter().find(|p| p.arity > MAX_ARITY) {
            return Err(AbduceError::Constraint(format!(
                "predicate `{}` has {} arguments; abduction labels atoms of at most {MAX_ARITY}",
                p.name, p.arity
            )));
        }
        Ok(Abductor {
            kb,
            domain,
            compiled: HashMap::new(),
        })
    }

    pub fn domain(&self) -> &DomainSpec {
        &self.domain
    }

    /// Abduces one demo. `Err` names why no path fits.
    pub fn abduce<T: Trajectory, P: Perception>(
        &mut self,
        traj: &T,
        perception: &P,
    ) -> Result<Abduction, Misfit> {
        let params = traj.params();
        if !self.compiled.contains_key(&params) {
            let c = CompiledKb::new(self.kb, &self.domain, &params).map_err(Misfit::Compile)?;
            self.compiled.insert(params.clone(), c);
        }
        let ckb = &self.compiled[&params];
        let scene = Scene {
            traj,
            perception,
            learned: &ckb.learned,
            quantifiers: &ckb.quantifiers,
            memo: Default::default(),
        };
        let mut candidates = self.candidates(ckb, traj)?;
        // Rebound variables are followed along the demo by the DP, not enumerated: its lanes are
        // their tuples of distinct candidate objects.
        let mut lanes: Vec<Vec<usize>> = Vec::new();
        if !ckb.rebound.is_empty() {
            lanes.push(Vec::new());
            for &r in &ckb.rebound {
                let objs: Vec<usize> = candidates[r]
                    .iter()
                    .copied()
                    .filter(|&o| o != UNBOUND)
                    .collect();
                candidates[r] = vec![UNBOUND];
                let mut longer = Vec::new();
                for tuple in &lanes {
                    for &o in objs.iter().filter(|o| !tuple.contains(o)) {
                        let mut t = tuple.clone();
                        t.push(o);
                        longer.push(t);
                    }
                }
                lanes = longer;
            }
        }
        let mut best: Option<(f32, Vec<usize>, Path)> = None;
        // Node costs by the objects of the variables each node mentions, shared by every
        // binding tried (most bindings differ in variables a given node does not mention).
        let mut memo: CostMemo = FxMap::default();
        let mut furthest = (0usize, String::new());
        let mut binding = vec![0usize; ckb.n_vars];
        let mut stack = vec![0usize; ckb.n_vars];
        // Odometer over the candidate product, distinct objects only.
        'bindings: loop {
            let distinct = (0..ckb.n_vars).all(|i| {
                (0..i).all(|j| {
                    candidates[i][stack[i]] == UNBOUND
                        || candidates[i][stack[i]] != candidates[j][stack[j]]
                })
            });
            if distinct {
                for i in 0..ckb.n_vars {
                    binding[i] = candidates[i][stack[i]];
                }
                match dp(ckb, &scene, &binding, &lanes, &mut memo) {
                    Ok(path) => {
                        if best.as_ref().is_none_or(|b| path.cost < b.0) {
                            best = Some((path.cost, binding.clone(), path));
                        }
                    }
                    Err((t, why)) => {
                        if t >= furthest.0 {
                            furthest = (t, why);
                        }
                    }
                }
            }
            let mut i = 0;
            loop {
                if i == ckb.n_vars {
                    break 'bindings;
                }
                stack[i] += 1;
                if stack[i] < candidates[i].len() {
                    break;
                }
                stack[i] = 0;
                i += 1;
            }
        }
        let n = traj.n_states();
        let goal = (0..n).map(|t| traj.success() && t + 1 == n).collect();
        let Some((cost, binding, path)) = best else {
            if !traj.success() {
                return Ok(Abduction {
                    binding: vec![UNBOUND; ckb.n_vars],
                    nodes: vec![],
                    ops: vec![],
                    labels: vec![],
                    goal,
                    cost: 0.0,
                    segmented: false,
                    rebinds: vec![],
                });
            }
            return Err(Misfit::NoPath { detail: furthest.1 });
        };
        let mut binding = binding;
        let mut rebinds = Vec::new();
        if let Some(first) = path.lanes.first().and_then(|&k| lanes.get(k)) {
            for (i, &r) in ckb.rebound.iter().enumerate() {
                binding[r] = first[i];
            }
            for t in 1..path.lanes.len() {
                let (before, now) = (&lanes[path.lanes[t - 1]], &lanes[path.lanes[t]]);
                for (i, &r) in ckb.rebound.iter().enumerate() {
                    if before[i] != now[i] {
                        rebinds.push(Rebind {
                            t,
                            var: r,
                            object: now[i],
                        });
                    }
                }
            }
        }
        let mut a = Abduction {
            binding,
            nodes: path.nodes.clone(),
            ops: path.ops.clone(),
            labels: Vec::new(),
            goal,
            cost,
            segmented: true,
            rebinds,
        };
        a.labels = self.labels(ckb, &scene, &a, &path);
        Ok(a)
    }

    /// Candidate objects per variable: those satisfying one of its given anchors at a step where
    /// the anchor's node can be occupied (one of its out-edges allows that step's action, or it is
    /// the last step); every object when the KB gives the variable no anchor; and [`UNBOUND`] for
    /// paths that never mention it.
    fn candidates<T: Trajectory>(
        &self,
        ckb: &CompiledKb,
        traj: &T,
    ) -> Result<Vec<Vec<usize>>, Misfit> {
        let n = traj.n_states();
        let occupiable = |node: usize, t: usize| {
            t + 1 == n
                || ckb.out[node]
                    .iter()
                    .any(|&e| allows(ckb, e, traj.action(t)))
        };
        (0..ckb.n_vars)
            .map(|v| {
                let all: Vec<usize> = (0..traj.n_objects()).collect();
                let mut c: Vec<usize> = if ckb.anchors[v].is_empty() {
                    all
                } else {
                    // The steps each anchoring node can be occupied at, once per variable.
                    let steps: Vec<Vec<usize>> = ckb.anchors[v]
                        .iter()
                        .map(|&(_, node)| (0..n).filter(|&t| occupiable(node, t)).collect())
                        .collect();
                    all.into_iter()
                        .filter(|&o| {
                            ckb.anchors[v]
                                .iter()
                                .zip(&steps)
                                .any(|(&(p, _), ts)| ts.iter().any(|&t| traj.truth(t, p, &[o])))
                        })
                        .collect()
                };
                c.push(UNBOUND);
                Ok(c)
            })
            .collect()
    }
}

/// The chosen path of one binding.
struct Path {
    nodes: Vec<usize>,
    ops: Vec<usize>,
    /// `(t, edge, at)`: edges whose effects take hold at state t, with the step whose binding
    /// their arguments read.
    effects: Vec<(usize, usize, usize)>,
    /// The rebound variables' lane at each state (empty when nothing is rebound).
    lanes: Vec<usize>,
    cost: f32,
}

fn allows(ckb: &CompiledKb, e: usize, action: &str) -> bool {
    ckb.edges[e].actions.iter().any(|a| a == action)
}

/// Viterbi over (t, node, next edge, lane) for one binding. A lane is a tuple of candidate objects
/// of the KB's rebound variables (one lane when nothing is rebound): it stays along edges, and a
/// variable's object changes only where an edge that rebinds it is entered (or was taken for zero
/// steps), so the operator that rebinds already runs with its new object. `Err((t, why))` says how
/// far it got.
fn dp<T: Trajectory, P: Perception>(
    ckb: &CompiledKb,
    scene: &Scene<T, P>,
    binding: &[usize],
    lane_objects: &[Vec<usize>],
    memo: &mut CostMemo,
) -> Result<Path, (usize, String)> {
    let traj = scene.traj;
    let n = traj.n_states();
    let last = n - 1;
    let k_lanes = lane_objects.len().max(1);
    let lane_binding: Vec<Vec<usize>> = (0..k_lanes)
        .map(|k| {
            let mut b = binding.to_vec();
            if let Some(tuple) = lane_objects.get(k) {
                for (&r, &o) in ckb.rebound.iter().zip(tuple) {
                    b[r] = o;
                }
            }
            b
        })
        .collect();
    // State space: each node with each of its outgoing edges, and with END.
    let mut states = Vec::new();
    let mut index: Vec<Vec<usize>> = Vec::new();
    for node in 0..ckb.nodes.len() {
        let mut row = Vec::new();
        for &e in &ckb.out[node] {
            row.push(states.len());
            states.push(St {
                node,
                edge: Some(e),
            });
        }
        row.push(states.len());
        states.push(St { node, edge: None });
        index.push(row);
    }
    let ns = states.len();
    let at = |t: usize, s: usize, k: usize| (t * ns + s) * k_lanes + k;
    // Node costs per lane, per step, computed on first use (or found in the memo).
    let mut node_cost: Vec<Option<std::rc::Rc<Vec<f32>>>> = vec![None; ckb.nodes.len() * k_lanes];
    let mut slots = Vec::new();
    let mut cost_of = |node: usize, k: usize, t: usize, slots: &mut Vec<usize>| -> f32 {
        let row = node_cost[node * k_lanes + k].get_or_insert_with(|| {
            let b = &lane_binding[k];
            let key = (node, ckb.node_vars[node].iter().map(|&v| b[v]).collect());
            memo.entry(key)
                .or_insert_with(|| {
                    std::rc::Rc::new(
                        (0..n)
                            .map(|t| {
                                slots.clear();
                                slots.extend_from_slice(b);
                                scene.cost(&ckb.nodes[node], slots, t)
                            })
                            .collect(),
                    )
                })
                .clone()
        });
        row[t]
    };
    let mut v = vec![f32::INFINITY; n * ns * k_lanes];
    // back[at(t, s, k)] = (previous state at t−1 or NONE, its lane, node arrived at before the
    // zero-step closure)
    let mut back: Vec<Back> = vec![(NONE, NONE, NONE); n * ns * k_lanes];
    #[allow(clippy::too_many_arguments)]
    let arrive = |t: usize,
                  m: usize,
                  base: f32,
                  prev: (u32, u32),
                  lane: usize,
                  rebinding: u32,
                  v: &mut Vec<f32>,
                  back: &mut Vec<Back>,
                  cost_of: &mut CostFn,
                  slots: &mut Vec<usize>| {
        // The node an operator arrives at holds under that operator's binding even where the
        // next operator rebinds (so a loop's node may say what the last pass achieved). Only a
        // node that mentions a rebound variable can tell the two bindings apart.
        let arrived_mentions =
            prev.0 != NONE && ckb.rebound.iter().any(|r| ckb.node_vars[m].contains(r));
        for (m2, chain) in &ckb.closure[m] {
            let rebinds_here = chain.iter().fold(0, |a, &e| a | ckb.edges[e].rebinds);
            let fresh = rebinding | rebinds_here;
            for &s in &index[*m2] {
                let ok = match states[s].edge {
                    None => t == last,
                    Some(e) => t < last && allows(ckb, e, traj.action(t)),
                };
                if !ok {
                    continue;
                }
                // A rebound variable may take any object where an edge that rebinds it is
                // entered (or was taken for zero steps); elsewhere its object stays.
                let free = fresh | states[s].edge.map_or(0, |e| ckb.edges[e].rebinds);
                for k in 0..k_lanes {
                    if k != lane && !compatible(lane_objects, lane, k, free) {
                        continue;
                    }
                    let mut c = cost_of(*m2, k, t, slots);
                    if arrived_mentions && (rebinds_here != 0 || k != lane) {
                        c += cost_of(m, lane, t, slots);
                    }
                    if c < f32::INFINITY && base + c < v[at(t, s, k)] {
                        v[at(t, s, k)] = base + c;
                        back[at(t, s, k)] = (prev.0, prev.1, m as u32);
                    }
                }
            }
        }
    };
    for &s0 in &ckb.starts {
        for k in 0..k_lanes {
            arrive(
                0,
                s0,
                0.0,
                (NONE, NONE),
                k,
                0,
                &mut v,
                &mut back,
                &mut cost_of,
                &mut slots,
            );
        }
    }
    for t in 0..last {
        let mut any = false;
        for s in 0..ns {
            for k in 0..k_lanes {
                let here = v[at(t, s, k)];
                if here == f32::INFINITY {
                    continue;
                }
                any = true;
                let Some(e) = states[s].edge else { continue };
                let edge = &ckb.edges[e];
                if edge.learned && !edge.once && t + 1 < last && allows(ckb, e, traj.action(t + 1))
                {
                    let c = cost_of(states[s].node, k, t + 1, &mut slots);
                    let i = at(t + 1, s, k);
                    if here + c < v[i] {
                        v[i] = here + c;
                        back[i] = (s as u32, k as u32, NONE);
                    }
                }
                arrive(
                    t + 1,
                    edge.target,
                    here,
                    (s as u32, k as u32),
                    k,
                    // The lane an edge runs in was chosen where it was entered.
                    0,
                    &mut v,
                    &mut back,
                    &mut cost_of,
                    &mut slots,
                );
            }
        }
        if !any {
            return Err((t, stuck(ckb, traj, t, &states, &v[..], ns, k_lanes)));
        }
    }
    let success = traj.success();
    let end = (0..ns * k_lanes)
        .filter(|&sk| {
            let s = sk / k_lanes;
            states[s].edge.is_none() && ckb.goal[states[s].node] == success
        })
        .filter(|&sk| v[last * ns * k_lanes + sk] < f32::INFINITY)
        .min_by(|&a, &b| v[last * ns * k_lanes + a].total_cmp(&v[last * ns * k_lanes + b]));
    let Some(sk) = end else {
        let why = if (0..ns * k_lanes).any(|sk| v[last * ns * k_lanes + sk] < f32::INFINITY) {
            if success {
                "the demo succeeded but no path ends in a goal node whose condition holds at the last step".to_string()
            } else {
                "the demo failed but every path that explains it ends in a goal node".to_string()
            }
        } else {
            stuck(ckb, traj, last, &states, &v[..], ns, k_lanes)
        };
        return Err((last, why));
    };
    let (mut s, mut k) = (sk / k_lanes, sk % k_lanes);
    let cost = v[at(last, s, k)];
    let mut nodes = vec![0; n];
    let mut lanes = vec![0; n];
    let mut ops = vec![0; last];
    let mut effects = Vec::new();
    for t in (0..n).rev() {
        let st = states[s];
        nodes[t] = st.node;
        lanes[t] = k;
        if let Some(e) = st.edge {
            ops[t] = e;
        }
        let (prev, prev_k, via) = back[at(t, s, k)];
        if via != NONE {
            // Arrived at `via` (an edge's target, or a start) then took zero-step learned edges.
            if prev != NONE
                && let Some(pe) = states[prev as usize].edge
            {
                effects.push((t, pe, t - 1));
            }
            if let Some((_, chain)) = ckb.closure[via as usize]
                .iter()
                .find(|(m2, _)| *m2 == st.node)
            {
                effects.extend(chain.iter().map(|&e| (t, e, t)));
            }
        }
        if prev == NONE {
            break;
        }
        s = prev as usize;
        k = prev_k as usize;
    }
    effects.reverse();
    Ok(Path {
        nodes,
        ops,
        effects,
        lanes: if !ckb.rebound.is_empty() {
            lanes
        } else {
            Vec::new()
        },
        cost,
    })
}

/// Whether lane `b` keeps lane `a`'s object for every rebound variable outside `free` (a mask over
/// [`CompiledKb::rebound`]).
fn compatible(lanes: &[Vec<usize>], a: usize, b: usize, free: u32) -> bool {
    match (lanes.get(a), lanes.get(b)) {
        (Some(x), Some(y)) => x
            .iter()
            .zip(y)
            .enumerate()
            .all(|(i, (p, q))| free & (1 << i) != 0 || p == q),
        _ => a == b,
    }
}

/// Why no state survives at step `dead`: where the demo could still be at `dead − 1`, and the action
/// at `dead` that nothing there explains.
fn stuck<T: Trajectory>(
    ckb: &CompiledKb,
    traj: &T,
    dead: usize,
    states: &[St],
    v: &[f32],
    ns: usize,
    k_lanes: usize,
) -> String {
    let t = dead.saturating_sub(1);
    let mut alive: Vec<usize> = (0..ns)
        .filter(|&s| (0..k_lanes).any(|k| v[(t * ns + s) * k_lanes + k] < f32::INFINITY))
        .map(|s| states[s].node)
        .collect();
    alive.dedup();
    let action = if dead + 1 < traj.n_states() {
        traj.action(dead)
    } else {
        "(the end)"
    };
    if alive.is_empty() {
        return format!("no start node's condition holds at step 0 (action `{action}`)");
    }
    let names: Vec<&str> = alive.iter().map(|&n| ckb.node_names[n].as_str()).collect();
    format!(
        "after step {t} the demo can only be in {}, and no operator from there explains step {dead} (`{action}`) with a node whose condition holds",
        names.join(" or ")
    )
}

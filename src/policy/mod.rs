//! Policies: the BC baseline and ABIL-BC, whose operator selection (paper Eq. get_op) and argument
//! binding come from the KB file: evaluate every node's condition on the perception, take the most
//! advanced node that holds, run the first operator of its plan to the goal with its bound objects.
//! Architecture invariant: no task name; a policy reads a KB, perception tables and modules.

use crate::envs::babyai::state::ObjectState;
use crate::envs::babyai::{Action, Mission};
use crate::kb::{Behaviour, KnowledgeBase};
use crate::learn::behaviour::{Module, goal_tokens};
use crate::learn::features;
use crate::learn::perception::Tables;
use crate::logic::{AtomValues, Expr, Series, compile, eval};
use crate::nn::policy::{BcNet, GOAL_TOKENS, ITEM_DIM, scene_batch};
use burn::prelude::*;
use serde::Serialize;

/// What a policy decided at one step (the GUI and Rerun show it).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Decision {
    pub node: Option<String>,
    pub operator: Option<String>,
    pub objects: Vec<usize>,
    pub action: Option<Action>,
    /// The acting module's action distribution (empty for a primitive or the expert).
    pub probs: Vec<(String, f32)>,
}

impl Decision {
    /// The bound objects by name (`ball:0, box:1`), from an episode's object names.
    pub fn objects_text(&self, names: &[String]) -> String {
        self.objects
            .iter()
            .map(|&o| names.get(o).map_or("?", String::as_str))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

pub trait Policy {
    fn act(&mut self, state: &ObjectState, mission: &Mission) -> Decision;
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

/// The BC baseline.
pub struct BcPolicy<'k> {
    pub kb: &'k KnowledgeBase,
    pub net: BcNet,
    pub actions: Vec<String>,
    pub device: Device,
}

impl Policy for BcPolicy<'_> {
    fn act(&mut self, s: &ObjectState, mission: &Mission) -> Decision {
        let objs = features::scene_objects(s);
        let n = objs.len().max(1);
        let mut items = Vec::with_capacity(n * ITEM_DIM);
        features::push_items(s, &objs, n, &mut items);
        let scene = scene_batch(features::robot(s).to_vec(), items, 1, n, &self.device);
        let goal = goal_tokens(self.kb, &mission.owned_params());
        let goal = Tensor::from_data(
            TensorData::new(goal.to_vec(), [1, GOAL_TOKENS]),
            &self.device,
        );
        let logits = crate::nn::to_vec(self.net.forward(scene, goal));
        let a = self
            .actions
            .get(argmax(&logits))
            .and_then(|a| Action::from_name(a));
        Decision {
            action: a,
            probs: named_probs(&self.actions, &logits),
            ..Decision::default()
        }
    }
}

/// Atom values on one state: learned atoms from the perception tables, given ones exact (or, when
/// `relax_given`, true: "as it will be once the operator has run").
struct OneState<'a> {
    state: &'a ObjectState,
    tables: &'a Tables,
    given: &'a [crate::envs::babyai::Predicate],
    learned: &'a [bool],
    relax_given: bool,
}

impl AtomValues<Series> for OneState<'_> {
    fn n_objects(&self) -> usize {
        self.state.objects.len()
    }
    fn atom(&self, pred: u16, args: &[usize]) -> Series {
        let v = if self.learned[pred as usize] {
            self.tables.prob(self.state, pred, args)
        } else if self.relax_given {
            1.0
        } else {
            self.given[pred as usize].holds(self.state, args) as u8 as f32
        };
        Series(vec![v])
    }
    fn constant(&self, value: f32) -> Series {
        Series(vec![value])
    }
}

/// ABIL-BC: KB-driven operator selection with learned modules for learned operators.
pub struct AbilPolicy<'k> {
    pub kb: &'k KnowledgeBase,
    pub tables: Tables,
    pub modules: Vec<Module>,
    pub device: Device,
    preds: Vec<crate::envs::babyai::Predicate>,
    learned: Vec<bool>,
    /// Compiled node conditions per mission parameters.
    compiled: std::collections::HashMap<Vec<(String, String)>, Vec<Expr>>,
    /// Remaining plan length and first edge from each node.
    plans: Vec<Option<(usize, usize)>>,
}

impl<'k> AbilPolicy<'k> {
    pub fn new(kb: &'k KnowledgeBase, tables: Tables, modules: Vec<Module>) -> AbilPolicy<'k> {
        let spec = crate::envs::babyai::state::domain_spec();
        let plans = (0..kb.nodes.len())
            .map(|n| {
                kb.plan(n, 1)
                    .and_then(|p| p.steps.first().map(|s| (p.steps.len(), s.edge)))
            })
            .collect();
        AbilPolicy {
            kb,
            tables,
            modules,
            device: Device::flex(),
            preds: crate::envs::babyai::state::predicates()
                .into_iter()
                .map(|(p, _)| p)
                .collect(),
            learned: spec
                .predicates
                .iter()
                .map(|p| p.kind == crate::envs::PredicateKind::Learned)
                .collect(),
            compiled: Default::default(),
            plans,
        }
    }

    fn exprs(&mut self, params: &[(String, String)]) -> &Vec<Expr> {
        if !self.compiled.contains_key(params) {
            let spec = crate::envs::babyai::state::domain_spec();
            let resolve = |name: &str, arity: usize| match spec.predicate(name) {
                Some((i, p)) if p.arity == arity => Ok(i as u16),
                _ => Err(format!("unknown predicate {name}")),
            };
            let vars = self.kb.var_names();
            let exprs = self
                .kb
                .nodes
                .iter()
                .map(|n| {
                    compile(&n.condition, &vars, params, &resolve).unwrap_or(Expr::Const(false))
                })
                .collect();
            self.compiled.insert(params.to_vec(), exprs);
        }
        &self.compiled[params]
    }

    /// The best binding of `vars` (others fixed in `slots`) over the candidate objects `cands`, for
    /// the conjunction (fuzzy min) of `terms`, each `(condition, relax_given)`; returns its value.
    fn bind(
        &self,
        terms: &[(&Expr, bool)],
        s: &ObjectState,
        slots: &mut Vec<usize>,
        vars: &[usize],
        cands: &[usize],
    ) -> f32 {
        let views: Vec<OneState> = terms
            .iter()
            .map(|&(_, relax)| OneState {
                state: s,
                tables: &self.tables,
                given: &self.preds,
                learned: &self.learned,
                relax_given: relax,
            })
            .collect();
        let value = |sl: &mut Vec<usize>| {
            terms
                .iter()
                .zip(&views)
                .map(|((e, _), v)| eval(e, &mut sl.clone(), v).0[0])
                .fold(f32::MAX, f32::min)
        };
        if vars.is_empty() || cands.is_empty() {
            return value(slots);
        }
        let mut best = (f32::MIN, slots.clone());
        let mut idx = vec![0usize; vars.len()];
        loop {
            for (k, &v) in vars.iter().enumerate() {
                slots[v] = cands[idx[k]];
            }
            let val = value(slots);
            if val > best.0 {
                best = (val, slots.clone());
            }
            let mut k = 0;
            loop {
                if k == vars.len() {
                    *slots = best.1;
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

impl Policy for AbilPolicy<'_> {
    fn act(&mut self, s: &ObjectState, mission: &Mission) -> Decision {
        let params = mission.owned_params();
        let exprs = self.exprs(&params).clone();
        let n_vars = self.kb.vars.len();
        // Variables range over the scene's objects (walls are scenery, as for the networks).
        let cands = features::scene_objects(s);
        // Evaluate every node with its best binding; the most advanced one that holds wins.
        let mut choice: Option<(usize, usize, Vec<usize>)> = None; // (remaining, node, slots)
        for (n, e) in exprs.iter().enumerate() {
            let Some((remaining, _)) = self.plans[n] else {
                continue;
            };
            if choice.as_ref().is_some_and(|c| remaining >= c.0) {
                continue;
            }
            let mut vars = Vec::new();
            vars_in(e, n_vars, &mut vars);
            let mut slots = vec![cands[0]; n_vars];
            let v = self.bind(&[(e, false)], s, &mut slots, &vars, &cands);
            if v > self.kb.threshold {
                choice = Some((remaining, n, slots));
            }
        }
        let (node, mut slots) = match choice {
            Some((_, n, sl)) => (n, sl),
            None => (self.kb.start_index(), vec![cands[0]; n_vars]),
        };
        let Some((_, edge)) = self.plans[node] else {
            return Decision::default();
        };
        let e = &self.kb.edges[edge];
        let arg_vars: Vec<usize> = e
            .args
            .iter()
            .filter_map(|(v, _)| self.kb.vars.iter().position(|(w, _)| w == v))
            .collect();
        // The operator's arguments are bound jointly with the node's variables: the binding that
        // best satisfies both the node's condition now and the target's as it will hold once the
        // operator has run (given atoms relaxed). A node alone under-constrains its variables
        // (Put's start says only that a and b are apart).
        if !arg_vars.is_empty() {
            let target = self.kb.edge_target(edge);
            let mut vars = Vec::new();
            vars_in(&exprs[node], n_vars, &mut vars);
            vars_in(&exprs[target], n_vars, &mut vars);
            for &v in &arg_vars {
                if !vars.contains(&v) {
                    vars.push(v);
                }
            }
            self.bind(
                &[(&exprs[node], false), (&exprs[target], true)],
                s,
                &mut slots,
                &vars,
                &cands,
            );
        }
        let objects: Vec<usize> = arg_vars.iter().map(|&v| slots[v]).collect();
        let mut probs = Vec::new();
        let action = match &e.behaviour {
            Behaviour::Primitive { action, .. } => Action::from_name(action),
            Behaviour::Learned { .. } => self.modules.iter().find(|m| m.op == e.op).and_then(|m| {
                let objs = features::scene_objects(s);
                let n = objs.len().max(1);
                let mut items = Vec::with_capacity(n * ITEM_DIM);
                features::push_items(s, &objs, n, &mut items);
                let mut bound = Vec::new();
                features::push_items(s, &objects, objects.len().max(1), &mut bound);
                let scene = scene_batch(features::robot(s).to_vec(), items, 1, n, &self.device);
                let bound = crate::nn::cube(bound, 1, objects.len().max(1), ITEM_DIM, &self.device);
                let logits = crate::nn::to_vec(m.net.forward(scene, bound));
                probs = named_probs(&m.actions, &logits);
                m.actions
                    .get(argmax(&logits))
                    .and_then(|a| Action::from_name(a))
            }),
        };
        Decision {
            node: Some(self.kb.nodes[node].name.clone()),
            operator: Some(e.label()),
            objects: objects
                .iter()
                .map(|&o| s.objects.get(o).map_or(o, |x| x.id as usize))
                .collect(),
            action,
            probs,
        }
    }
}

/// The optimal expert (BFS over the whole world), planned once from the episode's first state:
/// the reference a rollout viewer compares policies with.
pub struct ExpertPolicy {
    plan: std::collections::VecDeque<Action>,
}

impl ExpertPolicy {
    pub fn new(task: crate::envs::babyai::Task, ep: &crate::envs::babyai::Episode) -> ExpertPolicy {
        use rand::SeedableRng;
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
        let legs = crate::demos::expert_legs(task, ep, &mut rng);
        let plan = crate::envs::babyai::expert::Planner::new()
            .plan(&ep.world, &legs)
            .unwrap_or_default();
        ExpertPolicy { plan: plan.into() }
    }
}

impl Policy for ExpertPolicy {
    fn act(&mut self, _: &ObjectState, _: &Mission) -> Decision {
        Decision {
            operator: Some("expert".into()),
            action: self.plan.pop_front(),
            ..Decision::default()
        }
    }
}

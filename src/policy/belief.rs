//! Acting on a belief over the KB's state: the online form of abduction. Where the greedy policy
//! re-derives its node and binding from each step's readings alone (the authors' `get_op`), the
//! filter keeps, across the steps of an episode,
//! - per object, the log-odds of each static learned atom (colours, types): every step's reading
//!   adds its evidence, at most `ln((1 − ε) / ε)` for a reading wrong with probability `ε`, so one
//!   wrong reading does not outvote the ones before it; an error that stays put (a perception
//!   table entry wrong in every reading, [`persistent_error`]) bounds what any number of readings
//!   can say, and the KB's one-of groups (one colour, one type) weigh an atom against the others
//!   of its group;
//! - a posterior over the KB's nodes: a forward filter whose transitions are staying put or the
//!   KB's edges (a learned edge any step, a primitive edge only when its action was just
//!   executed), whose evidence is each node's condition on the belief's atom values, given atoms
//!   exact (a node whose given atoms are false has no weight).
//!
//! No task name: the belief reads the KB and the perception only.

use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// How an ABIL policy picks its node and binding each step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Acting {
    /// From this step's readings alone (the paper's get_op).
    #[default]
    Greedy,
    /// From the belief kept over the episode ([`Belief`]).
    Filter,
}

impl Acting {
    pub fn name(self) -> &'static str {
        match self {
            Acting::Greedy => "greedy",
            Acting::Filter => "filter",
        }
    }
}

/// The smallest reading error the belief assumes: even a perfect perception's readings are not
/// taken as certain, so that evidence can still turn.
pub const MIN_ERROR: f32 = 1e-6;

/// Mass that leaks to every node each step, so that a belief misled by a run of wrong readings
/// can recover.
pub const LEAK: f32 = 0.01;

/// The belief of one episode.
#[derive(Clone, Debug)]
pub struct Belief {
    /// The assumed probability that one reading is wrong.
    pub error: f32,
    /// The assumed probability that what the perception reads of an atom is wrong in every
    /// reading of it (errors that stay put: looking again does not settle them).
    pub persistent: f32,
    /// The KB's one-of groups of static learned unary predicates (`exactly-one`, `at-most-one`).
    groups: Vec<Group>,
    /// Per predicate, its group.
    group_of: Vec<Option<usize>>,
    /// Accumulated log-odds of static atoms, by (predicate, object id).
    /// (By predicate, then object id: a policy looks them up for every binding it weighs.)
    statics: Vec<Vec<Option<f32>>>,
    /// The posterior over the KB's nodes after the last step; empty before the first.
    pub nodes: Vec<f32>,
    /// The states whose readings are in: a state seen again reads the same (its readings are one
    /// draw), so it adds no evidence.
    seen: std::collections::HashSet<u64>,
    /// In how many states each object was read.
    looks: HashMap<u32, u32>,
}

/// After this many looks at an object, looking again is not expected to settle it (its readings
/// disagree with each other the same way each time: errors that stay put).
pub const ENOUGH_LOOKS: u32 = 3;

fn logit(p: f32) -> f32 {
    let p = p.clamp(1e-6, 1.0 - 1e-6);
    (p / (1.0 - p)).ln()
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// A group of predicates of which an object has exactly one (`exact`) or at most one.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub preds: Vec<u16>,
    pub exact: bool,
}

/// The KB's `exactly-one` and `at-most-one` constraints over static learned unary predicates,
/// as predicate indices of its spec. A group none of whose predicates the KB mentions (colours
/// in a task about types) is left out: abduction never labels it, so the perception's readings
/// of it are untrained and say nothing about how often readings are wrong.
pub fn groups(kb: &crate::kb::KnowledgeBase) -> Vec<Group> {
    use crate::kb::ConstraintKind;
    let relevant = kb.relevant_predicates();
    let static_learned = |name: &str| {
        kb.spec.predicate(name).and_then(|(i, p)| {
            (p.arity == 1
                && p.kind == crate::domain::PredicateKind::Learned
                && kb.predicate(name).is_some_and(|d| d.is_static))
            .then_some(i as u16)
        })
    };
    kb.constraints
        .iter()
        .filter(|c| {
            matches!(
                c.kind,
                ConstraintKind::ExactlyOne | ConstraintKind::AtMostOne
            )
        })
        .filter_map(|c| {
            let preds: Option<Vec<u16>> = c.preds.iter().map(|(n, _)| static_learned(n)).collect();
            let preds = preds.filter(|p| p.len() > 1 && p.iter().any(|q| relevant.contains(q)))?;
            Some(Group {
                preds,
                exact: c.kind == ConstraintKind::ExactlyOne,
            })
        })
        .collect()
}

impl Belief {
    /// A belief for readings each wrong with probability `error` (clamped to
    /// `[MIN_ERROR, 0.5]`), no errors that stay put and no groups.
    pub fn new(error: f32) -> Belief {
        Belief {
            error: error.clamp(MIN_ERROR, 0.5),
            persistent: MIN_ERROR,
            groups: Vec::new(),
            group_of: Vec::new(),
            statics: Vec::new(),
            nodes: Vec::new(),
            seen: Default::default(),
            looks: HashMap::new(),
        }
    }

    /// This belief assuming each atom's reading wrong in every state with probability
    /// `persistent` (clamped to `[MIN_ERROR, 0.5]`), and weighing atoms within the KB's `groups`.
    pub fn with_groups(mut self, persistent: f32, groups: Vec<Group>) -> Belief {
        self.persistent = persistent.clamp(MIN_ERROR, 0.5);
        let n = groups
            .iter()
            .flat_map(|g| g.preds.iter())
            .map(|&p| p as usize + 1)
            .max()
            .unwrap_or(0);
        self.group_of = vec![None; n];
        for (i, g) in groups.iter().enumerate() {
            for &p in &g.preds {
                self.group_of[p as usize] = Some(i);
            }
        }
        self.groups = groups;
        self
    }

    /// The KB's groups this belief weighs atoms within.
    pub fn groups(&self) -> &[Group] {
        &self.groups
    }

    pub fn reset(&mut self) {
        self.statics.clear();
        self.nodes.clear();
        self.seen.clear();
        self.looks.clear();
    }

    /// Counts one more look at `object` (a state whose readings of it are in).
    pub fn looked_at(&mut self, object: u32) {
        *self.looks.entry(object).or_default() += 1;
    }

    /// In how many states `object` was read.
    pub fn looks(&self, object: u32) -> u32 {
        self.looks.get(&object).copied().unwrap_or(0)
    }

    /// Whether the state hashed `key` is new this episode (its readings are then evidence);
    /// records it.
    pub fn first_visit(&mut self, key: u64) -> bool {
        self.seen.insert(key)
    }

    /// The most one reading can say, in log-odds: `ln((1 − ε) / ε)`.
    pub fn cap(&self) -> f32 {
        ((1.0 - self.error) / self.error).ln()
    }

    /// One step's reading `p` of static atom `pred(object)`.
    pub fn observe(&mut self, pred: u16, object: u32, p: f32) {
        let cap = self.cap();
        let (p_i, o_i) = (pred as usize, object as usize);
        if self.statics.len() <= p_i {
            self.statics.resize(p_i + 1, Vec::new());
        }
        let row = &mut self.statics[p_i];
        if row.len() <= o_i {
            row.resize(o_i + 1, None);
        }
        *row[o_i].get_or_insert(0.0) += logit(p).clamp(-cap, cap);
    }

    /// P(`pred(object)`) from every reading so far; `None` before the first. What the readings
    /// say of the atom is wrong with probability [`Self::persistent`] however often it was read;
    /// within a one-of group the atom is weighed against the others: with independent evidence
    /// per atom, P(colour = c) = odds_c / Σ_k odds_k (plus 1 for "none" in an at-most-one group).
    pub fn static_prob(&self, pred: u16, object: u32) -> Option<f32> {
        let q = self.atom_prob(pred, object)?;
        let Some(g) = self.group_of.get(pred as usize).copied().flatten() else {
            return Some(q);
        };
        let odds = |q: f32| q / (1.0 - q);
        let g = &self.groups[g];
        let others: f32 = g
            .preds
            .iter()
            .map(|&k| self.atom_prob(k, object).map_or(1.0, odds))
            .sum();
        let none = if g.exact { 0.0 } else { 1.0 };
        Some((odds(q) / (others + none)).clamp(1e-6, 1.0 - 1e-6))
    }

    /// Whether the readings so far favour another value over `pred(object)`: another member of
    /// its one-of group more likely than it by more than `margin` (outside a group, the atom's
    /// negation). An object read as two colours, or as none, ties them: nothing favours another
    /// value, however unsure the atom is. `false` before the first reading.
    pub fn rivalled(&self, pred: u16, object: u32, margin: f32) -> bool {
        let Some(q) = self.static_prob(pred, object) else {
            return false;
        };
        let Some(g) = self.group_of.get(pred as usize).copied().flatten() else {
            return q + margin < 1.0 - q;
        };
        self.groups[g]
            .preds
            .iter()
            .filter(|&&k| k != pred)
            .filter_map(|&k| self.static_prob(k, object))
            .any(|r| q + margin < r)
    }

    /// P(`pred(object)`) from its own readings alone, errors that stay put included.
    fn atom_prob(&self, pred: u16, object: u32) -> Option<f32> {
        let l = (*self.statics.get(pred as usize)?.get(object as usize)?)?;
        let y = sigmoid(l);
        let e = self.persistent;
        Some(((1.0 - e) * y + e * (1.0 - y)).clamp(1e-6, 1.0 - 1e-6))
    }

    /// A reading of a changing atom, as evidence: this step's reading, no surer than `1 − ε`.
    pub fn dynamic(&self, p: f32) -> f32 {
        p.clamp(self.error, 1.0 - self.error)
    }

    /// One step of the forward filter over the nodes. `reach[m]`: the nodes the agent can be in
    /// now if it was in `m` a step ago, with weights (staying put among them); `like[n]`: the
    /// evidence for node `n` now. The first step has no past: the posterior is the evidence.
    pub fn step(&mut self, reach: &[Vec<(usize, f32)>], like: &[f32]) {
        let n = like.len();
        let mut post = vec![0.0f32; n];
        if self.nodes.len() == n {
            let mut prior = vec![0.0f32; n];
            for (m, &b) in self.nodes.iter().enumerate() {
                let total: f32 = reach[m].iter().map(|r| r.1).sum();
                if total <= 0.0 {
                    continue;
                }
                for &(to, w) in &reach[m] {
                    prior[to] += b * w / total;
                }
            }
            for (p, l) in post.iter_mut().zip(prior.iter()).zip(like) {
                let (p, &prior) = p;
                *p = ((1.0 - LEAK) * prior + LEAK / n as f32) * l;
            }
        } else {
            post.copy_from_slice(like);
        }
        let z: f32 = post.iter().sum();
        self.nodes = if z > 0.0 {
            post.iter().map(|p| p / z).collect()
        } else {
            vec![1.0 / n.max(1) as f32; n]
        };
    }
}

/// The reading error of a perception estimated without labels: how often two readings of the same
/// static atom of the same object, at two steps of a demo, disagree. With each reading wrong
/// independently with probability ε, they agree with probability `(1 − ε)² + ε²`, so
/// `ε = (1 − √(2·agree − 1)) / 2`. `readings`: per (demo, predicate, object) the readings along
/// the demo. A perception whose errors stay put (the same object always misread) agrees with
/// itself and reads as exact: the filter cannot see such errors.
pub fn reading_error(readings: impl IntoIterator<Item = Vec<bool>>) -> f32 {
    let (mut agree, mut pairs) = (0.0f64, 0.0f64);
    for r in readings {
        let n = r.len() as f64;
        if n < 2.0 {
            continue;
        }
        let t = r.iter().filter(|&&b| b).count() as f64;
        let f = n - t;
        agree += t * (t - 1.0) / 2.0 + f * (f - 1.0) / 2.0;
        pairs += n * (n - 1.0) / 2.0;
    }
    if pairs == 0.0 {
        return MIN_ERROR;
    }
    let a = (agree / pairs).max(0.5);
    (((1.0 - (2.0 * a - 1.0).sqrt()) / 2.0) as f32).clamp(MIN_ERROR, 0.5)
}

/// `f(state, scene, object)` for every object the policy's variables range over in every distinct
/// state of a demo: a state seen again reads the same (one draw), so it counts once.
fn each_object_once<D: crate::domain::Domain>(
    states: &[D::State],
    mut f: impl FnMut(&D::State, &crate::domain::Scene, usize),
) {
    let mut seen = std::collections::HashSet::new();
    for st in states.iter().filter(|st| seen.insert(D::noise_hash(0, st))) {
        let scene = D::scene(st);
        for o in crate::agent::features::behaviour_objects(&scene) {
            f(st, &scene, o);
        }
    }
}

/// The share of perception readings wrong in a way that stays put, estimated without labels from
/// the KB's `exactly-one` groups: in one state, each atom of a group read wrong independently with
/// probability `e` (whatever the cause), an object of a k-member group reads `m` of them true with
/// probability `(1 − e)·B(m − 1; k − 1, e) + e·B(m; k − 1, e)`. `counts`: (k, m, how many
/// readings). The most likely `e` on a grid of 0.001 is what both kinds of error do together;
/// the reading error `reading` (independent per state) is taken out of it: `e = r + p − 2rp`.
/// A perception whose readings say nothing (`reading` ≥ 0.4) has nothing left to attribute.
pub fn persistent_error(counts: &[(usize, usize, u64)], reading: f32) -> f32 {
    let binom = |n: usize, k: usize, e: f64| -> f64 {
        if k > n {
            return 0.0;
        }
        let c = (0..k).fold(1.0f64, |c, i| c * (n - i) as f64 / (i + 1) as f64);
        c * e.powi(k as i32) * (1.0 - e).powi((n - k) as i32)
    };
    let log_like = |e: f64| -> f64 {
        counts
            .iter()
            .map(|&(k, m, n)| {
                let kept = if m >= 1 { binom(k - 1, m - 1, e) } else { 0.0 };
                let p = (1.0 - e) * kept + e * binom(k - 1, m, e);
                n as f64 * p.max(1e-300).ln()
            })
            .sum()
    };
    if counts.is_empty() || reading >= 0.4 {
        return MIN_ERROR;
    }
    let best = (0..=500)
        .map(|i| (i as f64 / 1000.0).max(1e-6))
        .map(|e| (e, log_like(e)))
        .fold((1e-6, f64::MIN), |b, x| if x.1 > b.1 { x } else { b })
        .0;
    let r = reading as f64;
    (((best - r) / (1.0 - 2.0 * r)) as f32).clamp(MIN_ERROR, 0.5)
}

/// [`persistent_error`] of `tables` on demos (their states, in order): every object the policy's
/// variables range over, in every distinct state, against every `exactly-one` group of the KB.
pub fn estimate_persistent_error<D: crate::domain::Domain>(
    kb: &crate::kb::KnowledgeBase,
    tables: &crate::agent::tables::Tables,
    demos: impl Iterator<Item = Vec<D::State>>,
    reading: f32,
) -> f32 {
    let exact: Vec<Group> = groups(kb).into_iter().filter(|g| g.exact).collect();
    if exact.is_empty() {
        return MIN_ERROR;
    }
    let mut counts: std::collections::BTreeMap<(usize, usize), u64> = Default::default();
    for states in demos {
        each_object_once::<D>(&states, |st, scene, o| {
            for g in &exact {
                let m = g
                    .preds
                    .iter()
                    .filter(|&&p| tables.prob::<D>(st, scene, p, &[o]) > 0.5)
                    .count();
                *counts.entry((g.preds.len(), m)).or_default() += 1;
            }
        });
    }
    let counts: Vec<(usize, usize, u64)> =
        counts.into_iter().map(|((k, m), n)| (k, m, n)).collect();
    persistent_error(&counts, reading)
}

/// [`reading_error`] of `tables` on demos (their states, in order): every static learned unary
/// atom of the KB on every object the policy's variables range over, in every distinct state.
pub fn estimate_reading_error<D: crate::domain::Domain>(
    kb: &crate::kb::KnowledgeBase,
    tables: &crate::agent::tables::Tables,
    demos: impl Iterator<Item = Vec<D::State>>,
) -> f32 {
    // Only what abduction labels: a predicate the KB never mentions is read by an untrained head.
    let preds: Vec<u16> = kb
        .relevant_predicates()
        .into_iter()
        .filter(|&i| {
            let p = &kb.spec.predicates[i as usize];
            p.arity == 1 && kb.predicate(&p.name).is_some_and(|d| d.is_static)
        })
        .collect();
    let mut readings = Vec::new();
    for states in demos {
        let mut per: std::collections::BTreeMap<(u16, u32), Vec<bool>> = Default::default();
        each_object_once::<D>(&states, |st, scene, o| {
            for &p in &preds {
                per.entry((p, scene.objects[o].id))
                    .or_default()
                    .push(tables.prob::<D>(st, scene, p, &[o]) > 0.5);
            }
        });
        readings.extend(per.into_values());
    }
    reading_error(readings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn static_evidence_adds_up_capped_per_reading() {
        // ε = 0.1: each reading says at most ln 9 ≈ 2.197.
        let mut b = Belief::new(0.1);
        assert!((b.cap() - 9f32.ln()).abs() < 1e-6);
        assert_eq!(b.static_prob(3, 7), None);
        b.observe(3, 7, 0.99); // logit 4.6, capped at ln 9
        assert!((b.static_prob(3, 7).unwrap() - 0.9).abs() < 1e-5);
        b.observe(3, 7, 0.99);
        // Two readings: odds 81 : 1.
        assert!((b.static_prob(3, 7).unwrap() - 81.0 / 82.0).abs() < 1e-5);
        // One flipped reading takes back one: odds 9 : 1 again, still true.
        b.observe(3, 7, 0.01);
        assert!((b.static_prob(3, 7).unwrap() - 0.9).abs() < 1e-5);
        // A soft reading adds its own log-odds: logit(0.75) = ln 3.
        b.observe(3, 7, 0.75);
        assert!((b.static_prob(3, 7).unwrap() - 27.0 / 28.0).abs() < 1e-5);
        assert_eq!(b.static_prob(3, 8), None, "other objects are apart");
        assert_eq!(b.dynamic(0.999), 0.9);
    }

    #[test]
    fn errors_that_stay_put_bound_the_evidence_and_a_group_weighs_its_members() {
        // Three colours (predicates 0, 1, 2), exactly one true; a fourth predicate on its own.
        let groups = vec![Group {
            preds: vec![0, 1, 2],
            exact: true,
        }];
        // Readings exact (ε at the floor), but each atom's reading wrong for good one time in five.
        let mut b = Belief::new(0.0).with_groups(0.2, groups.clone());
        // Object 7 read red, not green, not blue, three times.
        for _ in 0..3 {
            b.observe(0, 7, 0.999_999);
            b.observe(1, 7, 0.000_001);
            b.observe(2, 7, 0.000_001);
            b.observe(3, 7, 0.999_999);
        }
        // Each atom alone: 0.8 however often it was read; so odds red 4, the others 1/4 each:
        // P(red) = 4 / (4 + 1/4 + 1/4) = 8/9.
        let red = b.static_prob(0, 7).unwrap();
        assert!((red - 8.0 / 9.0).abs() < 1e-4, "{red}");
        let green = b.static_prob(1, 7).unwrap();
        assert!((green - (0.25 / 4.5)).abs() < 1e-4, "{green}");
        assert!(
            (b.static_prob(3, 7).unwrap() - 0.8).abs() < 1e-4,
            "no group: the atom alone"
        );
        // Object 8 read red and green: even odds between them, blue 1/4 : 8.25.
        b.observe(0, 8, 0.999_999);
        b.observe(1, 8, 0.999_999);
        b.observe(2, 8, 0.000_001);
        let (r, g) = (b.static_prob(0, 8).unwrap(), b.static_prob(1, 8).unwrap());
        assert!(
            (r - 4.0 / 8.25).abs() < 1e-4 && (r - g).abs() < 1e-6,
            "{r} {g}"
        );
        // What the readings favour: object 7 is red, so green is rivalled and red is not; object
        // 8 ties red and green, neither rivalled, blue rivalled by both; object 9 read as no
        // colour ties all three. Outside a group, the atom's negation is the rival.
        assert!(!b.rivalled(0, 7, 1e-3) && b.rivalled(1, 7, 1e-3));
        assert!(!b.rivalled(0, 8, 1e-3) && !b.rivalled(1, 8, 1e-3) && b.rivalled(2, 8, 1e-3));
        for p in 0..3 {
            b.observe(p, 9, 0.000_001);
        }
        assert!((0..3).all(|p| !b.rivalled(p, 9, 1e-3)));
        assert!(!b.rivalled(3, 7, 1e-3));
        b.observe(3, 8, 0.000_001);
        assert!(b.rivalled(3, 8, 1e-3));
        assert!(!b.rivalled(0, 10, 1e-3), "never read: nothing favoured");
        // At most one: "none" counts as one more outcome of odds 1.
        let mut b = Belief::new(0.0).with_groups(
            0.2,
            vec![Group {
                preds: vec![0, 1],
                exact: false,
            }],
        );
        b.observe(0, 1, 0.000_001);
        b.observe(1, 1, 0.000_001);
        let p = b.static_prob(0, 1).unwrap();
        assert!((p - 0.25 / 1.5).abs() < 1e-4, "{p}");
    }

    #[test]
    fn a_group_the_kb_never_mentions_is_left_out() {
        let group_names = |path: &str| -> Vec<Vec<String>> {
            let kb = crate::catalogue::bundled(path).unwrap();
            groups(&kb)
                .iter()
                .map(|g| {
                    let names = g
                        .preds
                        .iter()
                        .map(|&p| kb.spec.predicates[p as usize].name.clone());
                    names.collect()
                })
                .collect()
        };
        // Pickup names a colour and a type; Put only types.
        let pickup = group_names("kbs/babyai/pickup.kb");
        assert_eq!(pickup.len(), 2, "{pickup:?}");
        let put = group_names("kbs/babyai/put.kb");
        assert_eq!(put.len(), 1, "{put:?}");
        assert!(put[0].contains(&"is-ball".to_string()), "{put:?}");
    }

    #[test]
    fn the_persistent_error_comes_back_from_one_of_groups() {
        // A six-member group read with each atom wrong with probability e: the expected counts.
        let expected = |e: f64, n: f64| -> Vec<(usize, usize, u64)> {
            let b = |k: usize, m: usize| {
                let c = (0..m).fold(1.0f64, |c, i| c * (k - i) as f64 / (i + 1) as f64);
                c * e.powi(m as i32) * (1.0 - e).powi((k - m) as i32)
            };
            (0..=6)
                .map(|m| {
                    let kept = if m >= 1 { b(5, m - 1) } else { 0.0 };
                    let p = (1.0 - e) * kept + e * if m <= 5 { b(5, m) } else { 0.0 };
                    (6, m, (p * n).round() as u64)
                })
                .collect()
        };
        for e in [0.1, 0.25, 0.5] {
            let got = persistent_error(&expected(e, 1e6), MIN_ERROR);
            assert!((got as f64 - e).abs() < 0.003, "{e}: {got}");
        }
        // Exact readings: the floor. Half of the 0.25 from readings wrong independently at 0.1:
        // what stays put is (0.25 − 0.1) / 0.8.
        assert_eq!(persistent_error(&[(6, 1, 1000)], MIN_ERROR), MIN_ERROR);
        let got = persistent_error(&expected(0.25, 1e6), 0.1);
        assert!((got - 0.15 / 0.8).abs() < 0.005, "{got}");
        assert_eq!(persistent_error(&expected(0.5, 1e6), 0.45), MIN_ERROR);
    }

    #[test]
    fn the_node_filter_is_prior_times_evidence() {
        // Two nodes: a → b by an edge. From a: stay (weight 1) or go to b (weight 1).
        let reach = vec![vec![(0, 1.0), (1, 1.0)], vec![(1, 1.0)]];
        let mut b = Belief::new(0.1);
        b.step(&reach, &[1.0, 0.5]);
        // The first step is the evidence, normalised: 2/3, 1/3.
        assert!((b.nodes[0] - 2.0 / 3.0).abs() < 1e-6);
        // Second step, evidence 1 for both. Prior: a gets 2/3 · 1/2 = 1/3; b gets 1/3 + 1/3.
        // With the leak: 0.99 · prior + 0.005.
        b.step(&reach, &[1.0, 1.0]);
        let pa = 0.99 * (1.0 / 3.0) + 0.005;
        let pb = 0.99 * (2.0 / 3.0) + 0.005;
        assert!((b.nodes[0] - pa / (pa + pb)).abs() < 1e-6, "{:?}", b.nodes);
        // A node ruled out by exact evidence has no weight, whatever came before.
        b.step(&reach, &[1.0, 0.0]);
        assert_eq!(b.nodes, vec![1.0, 0.0]);
    }

    #[test]
    fn the_reading_error_comes_back_from_agreement() {
        // Per object 10 readings, 8 right and 2 wrong (ε = 0.2 in the sample): 28 + 1 = 29 of
        // the 45 pairs agree, and the estimate is 0.231 (pairs of one object are not independent).
        let r: Vec<Vec<bool>> = (0..50)
            .map(|k| {
                let mut v = vec![k % 2 == 0; 10];
                v[0] = !v[0];
                v[1] = !v[1];
                v
            })
            .collect();
        let e = reading_error(r);
        let by_hand = (1.0 - (2.0 * 29.0 / 45.0 - 1.0f32).sqrt()) / 2.0; // 0.231
        assert!((e - by_hand).abs() < 1e-5, "{e}");
        // Readings that always agree: the floor. Coin flips: 0.5.
        assert_eq!(reading_error(vec![vec![true; 5]; 3]), MIN_ERROR);
        let coin: Vec<Vec<bool>> = vec![vec![true, false, true, false]; 10];
        assert!(reading_error(coin) > 0.45);
    }
}

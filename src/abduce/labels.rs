//! The pseudo-labels of an abduced path: what each step's node asserts, the edges' effects between
//! them, static predicates at every step, and the KB's integrity constraints.

use super::compiled::CompiledKb;
use super::cost::Scene;
use super::{Abduction, Abductor, Args, Atom, AtomAt, FxMap, Path, Perception, PseudoLabel};
use crate::domain::Trajectory;
use crate::kb::ConstraintKind;
use std::collections::BTreeMap;

impl Abductor<'_> {
    pub(super) fn labels<T: Trajectory, P: Perception>(
        &self,
        ckb: &CompiledKb,
        scene: &Scene<T, P>,
        a: &Abduction,
        path: &Path,
    ) -> Vec<PseudoLabel> {
        let n = scene.traj.n_states();
        // (t, pred, args) → (value, weight, forced); hashed for speed, read in key order wherever
        // the order decides anything, so the result is the same as with an ordered map. A label
        // is forced where the KB and the given atoms leave no other way, else a choice (the
        // cheapest witness of an `exists`, branch of an `or`): a forced label overrides a choice,
        // two forced ones that disagree, or two choices, leave the atom unlabelled (weight 0).
        let mut map: FxMap<AtomAt, (bool, f32, bool)> = FxMap::default();
        fn put(
            map: &mut FxMap<AtomAt, (bool, f32, bool)>,
            t: usize,
            pred: u16,
            args: &[usize],
            value: bool,
            forced: bool,
        ) {
            let v = map
                .entry((t as u16, pred, Args::of(args)))
                .or_insert((value, 1.0, forced));
            match (v.2, forced) {
                (false, true) => *v = (value, 1.0, true),
                (true, false) => {}
                _ if v.0 != value => v.1 = 0.0,
                _ => {}
            }
        }
        // 1. What each step's node asserts.
        let mut raw = Vec::new();
        for t in 0..n {
            raw.clear();
            let mut slots = a.binding_at(t);
            scene.labels(&ckb.nodes[path.nodes[t]], &mut slots, t, true, &mut raw);
            for (pred, args, value, forced) in raw.drain(..) {
                put(&mut map, t, pred, &args, value, forced);
            }
        }
        // 2. Effects: an atom changes where an edge adds or deletes it and keeps its value between.
        let mut changes: BTreeMap<Atom, Vec<(usize, bool)>> = BTreeMap::new();
        for &(t, e, at) in &path.effects {
            let binding = a.binding_at(at);
            for (pred, args, value) in &ckb.edges[e].effects {
                let objs: Vec<usize> = args.iter().map(|&s| binding[s as usize]).collect();
                changes.entry((*pred, objs)).or_default().push((t, *value));
            }
        }
        for ((pred, objs), list) in &changes {
            for t in 0..n {
                let value = match list.iter().rev().find(|(at, _)| *at <= t) {
                    Some(&(_, v)) => v,
                    None => !list[0].1,
                };
                put(&mut map, t, *pred, objs, value, true);
            }
        }
        // 3. Static predicates hold at every step once labelled at one.
        let mut statics: Vec<(AtomAt, bool, bool)> = map
            .iter()
            .filter(|(k, v)| ckb.is_static[k.1 as usize] && v.1 > 0.0)
            .map(|(k, v)| (*k, v.0, v.2))
            .collect();
        statics.sort_unstable_by_key(|a| a.0);
        for ((_, pred, args), value, forced) in statics {
            let objs: Vec<usize> = args.as_slice().iter().map(|&a| a as usize).collect();
            for t in 0..n {
                put(&mut map, t, pred, &objs, value, forced);
            }
        }
        // 4. Integrity constraints: one member true makes the others false; exactly-one with all
        //    others false makes the last true.
        for (kind, group) in ckb.groups.iter().filter(|(k, _)| k.per_object()) {
            let mut per: BTreeMap<(u16, u16), Vec<(u16, bool, bool)>> = BTreeMap::new();
            for ((t, pred, args), (value, w, forced)) in &map {
                if *w > 0.0 && args.1 == 1 && group.contains(pred) {
                    per.entry((*t, args.0[0]))
                        .or_default()
                        .push((*pred, *value, *forced));
                }
            }
            for ((t, o), mut known) in per {
                known.sort_unstable();
                // A member forced true before one chosen true.
                let truth = known
                    .iter()
                    .find(|(_, v, f)| *v && *f)
                    .or_else(|| known.iter().find(|(_, v, _)| *v));
                if let Some(&(p, _, forced)) = truth {
                    for &q in group {
                        if q != p {
                            put(&mut map, t as usize, q, &[o as usize], false, forced);
                        }
                    }
                } else if *kind == ConstraintKind::ExactlyOne {
                    let unknown: Vec<u16> = group
                        .iter()
                        .copied()
                        .filter(|q| !known.iter().any(|(p, _, _)| p == q))
                        .collect();
                    let forced = known.iter().all(|(_, _, f)| *f);
                    if unknown.len() == 1 {
                        put(
                            &mut map,
                            t as usize,
                            unknown[0],
                            &[o as usize],
                            true,
                            forced,
                        );
                    }
                }
            }
        }
        // 5. Unique predicates: true of one object at a step makes them false of every other.
        for (_, group) in ckb
            .groups
            .iter()
            .filter(|(k, _)| *k == ConstraintKind::Unique)
        {
            let mut holders: Vec<(u16, u16, u16, bool)> = map
                .iter()
                .filter(|((_, p, args), (v, w, _))| {
                    *v && *w > 0.0 && args.1 == 1 && group.contains(p)
                })
                .map(|((t, p, args), (_, _, f))| (*t, *p, args.0[0], *f))
                .collect();
            holders.sort_unstable();
            for (t, p, o, forced) in holders {
                for other in (0..scene.traj.n_objects()).filter(|&x| x != o as usize) {
                    put(&mut map, t as usize, p, &[other], false, forced);
                }
            }
        }
        // 6. Closed predicates: false of every object no variable is bound to along the demo.
        let closed: Vec<u16> = ckb
            .groups
            .iter()
            .filter(|(k, _)| *k == ConstraintKind::Closed)
            .flat_map(|(_, g)| g.iter().copied())
            .collect();
        if !closed.is_empty() {
            let mut bound = vec![false; scene.traj.n_objects()];
            for t in 0..n {
                for o in a.binding_at(t) {
                    if let Some(b) = bound.get_mut(o) {
                        *b = true;
                    }
                }
            }
            for t in 0..n {
                for (o, _) in bound.iter().enumerate().filter(|(_, b)| !**b) {
                    for &p in &closed {
                        put(&mut map, t, p, &[o], false, true);
                    }
                }
            }
        }
        let mut all: Vec<(AtomAt, (bool, f32, bool))> = map.into_iter().collect();
        all.sort_unstable_by_key(|a| a.0);
        all.into_iter()
            .map(|((t, pred, args), (value, weight, _))| PseudoLabel {
                t,
                pred,
                args: args.as_slice().to_vec(),
                value,
                weight,
            })
            .collect()
    }
}

//! The oracle (Ravens' rule with exact poses): among the goal's items not yet counted, act on the
//! one farthest from its nearest free matching target. A pick and place grasps a random point of
//! its footprint and puts it down so that it lands exactly on the target (turned to the target's
//! yaw when the metric checks rotation, or for the box); a push (the piles) sweeps from behind
//! the farthest block outside the zone towards the zone's centre.

use super::object::{Kind, to_local, to_world};
use super::tasks::{Metric, Mission, assignment, dist, zone_share};
use super::world::{Action, World, wrap};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// One oracle step: the action, the item it moves (the zone for a push) and where it goes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    pub action: Action,
    pub item: u16,
    pub target: u16,
}

/// The oracle's next step, or `None` when every item counts.
pub fn next(mission: &Mission, w: &World, rng: &mut ChaCha8Rng) -> Option<Step> {
    let g = &mission.goal;
    let obj = |i: u16| &w.objects[i as usize];
    match g.metric {
        Metric::Pose { rotation, .. } => {
            let assigned = assignment(g, w);
            let taken: Vec<u16> = assigned.iter().flatten().map(|&j| g.targets[j]).collect();
            let (i, t, _) = (0..g.items.len())
                .filter(|&i| assigned[i].is_none())
                .filter_map(|i| {
                    let o = obj(g.items[i]);
                    g.matches[i]
                        .iter()
                        .filter(|t| !taken.contains(t))
                        .map(|&t| (t, dist(o.pose, obj(t).pose)))
                        .min_by(|a, b| a.1.total_cmp(&b.1))
                        .map(|(t, d)| (i, t, d))
                })
                .max_by(|a, b| a.2.total_cmp(&b.2))?;
            Some(pick_place(w, g.items[i], t, rotation, rng))
        }
        Metric::Zone => {
            let (i, _) = g
                .items
                .iter()
                .zip(&g.matches)
                .filter_map(|(&i, m)| {
                    let t = *m.first()?;
                    (zone_share(obj(i), obj(t)) < 0.999)
                        .then(|| (i, dist(obj(i).pose, obj(t).pose)))
                })
                .max_by(|a, b| a.1.total_cmp(&b.1))?;
            let k = g.items.iter().position(|&x| x == i)?;
            let t = *g.matches[k].first()?;
            if obj(i).kind == Kind::SmallBlock {
                let (a, z) = (obj(i).pose, obj(t).pose);
                Some(Step {
                    action: Action::Push {
                        from: [a[0], a[1]],
                        to: [z[0], z[1]],
                    },
                    item: t,
                    target: t,
                })
            } else {
                Some(pick_place(w, i, t, true, rng))
            }
        }
    }
}

fn pick_place(w: &World, item: u16, target: u16, rotation: bool, rng: &mut ChaCha8Rng) -> Step {
    let o = &w.objects[item as usize];
    let t = &w.objects[target as usize];
    // A random point of the footprint (its centre if 100 draws all miss it).
    let pick = (0..100)
        .map(|_| {
            to_world(
                o.pose,
                [
                    rng.random_range(-o.half[0]..=o.half[0]),
                    rng.random_range(-o.half[1]..=o.half[1]),
                ],
            )
        })
        .find(|&p| o.contains(p))
        .unwrap_or([o.pose[0], o.pose[1]]);
    let yaw = if rotation {
        wrap(t.pose[2] - o.pose[2])
    } else {
        0.0
    };
    let grasp = to_local(o.pose, pick);
    let place = to_world([t.pose[0], t.pose[1], o.pose[2] + yaw], grasp);
    Step {
        action: Action::PickPlace { pick, place, yaw },
        item,
        target,
    }
}

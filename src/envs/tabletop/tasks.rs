//! The six tabletop tasks (CLIPort's, as ABIL configures them: `environments-digest.md` §5.2):
//! their layouts drawn from a seed, their goals (which items go to which containers, by which
//! metric), the partial reward and the `> 0.99` done rule. The only place that knows the tasks.

use super::object::{Colour, Kind, Object, Shape};
use super::world::{BOUNDS, World};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f32::consts::TAU;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Task {
    Packing5Shapes,
    Packing20Shapes,
    PlaceRedInGreen,
    BlocksInBowls,
    SeparatingPiles,
    AssemblingKits,
}

impl Task {
    pub const ALL: [Task; 6] = [
        Task::Packing5Shapes,
        Task::Packing20Shapes,
        Task::PlaceRedInGreen,
        Task::BlocksInBowls,
        Task::SeparatingPiles,
        Task::AssemblingKits,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Task::Packing5Shapes => "packing-5shapes",
            Task::Packing20Shapes => "packing-20shapes",
            Task::PlaceRedInGreen => "place-red-in-green",
            Task::BlocksInBowls => "blocks-in-bowls",
            Task::SeparatingPiles => "separating-20piles",
            Task::AssemblingKits => "assembling-kits",
        }
    }
    pub fn from_name(name: &str) -> Option<Task> {
        Task::ALL.iter().copied().find(|t| t.name() == name)
    }
    /// The authors' task key.
    pub fn code_key(self) -> &'static str {
        match self {
            Task::Packing5Shapes => "packing-5shapes",
            Task::Packing20Shapes => "packing-shapes",
            Task::PlaceRedInGreen => "place-red-in-green",
            Task::BlocksInBowls => "put-block-in-bowl-seen-colors",
            Task::SeparatingPiles => "separating-20piles",
            Task::AssemblingKits => "assembling-kits",
        }
    }
    /// The episode's action limit (CLIPort's `max_steps`, ABIL's for the kits).
    pub fn max_steps(self, mission: &Mission) -> usize {
        match self {
            Task::Packing5Shapes | Task::Packing20Shapes => 1,
            Task::PlaceRedInGreen | Task::BlocksInBowls => mission.goal.items.len() + 1,
            Task::SeparatingPiles => 10,
            Task::AssemblingKits => 7,
        }
    }
    /// The paper's average demo length ("Details of CLIPort").
    pub fn paper_length(self) -> f64 {
        match self {
            Task::Packing5Shapes | Task::Packing20Shapes => 1.0,
            Task::PlaceRedInGreen | Task::BlocksInBowls => 2.0,
            Task::SeparatingPiles => 7.0,
            Task::AssemblingKits => 5.0,
        }
    }
    pub fn variants(self) -> &'static [Variant] {
        match self {
            Task::Packing5Shapes | Task::Packing20Shapes => &[Variant::Basic, Variant::Gen],
            Task::BlocksInBowls => &[Variant::Basic, Variant::Seen, Variant::Novel],
            _ => &[Variant::Basic],
        }
    }
}

/// `basic`: the training colours; `gen`: the packing tasks' test colours (four of seven never
/// seen); `seen` / `novel`: the blocks-in-bowls zero-shot split (CLIPort's composed colours):
/// every pair of training colours but three, and those three.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    Basic,
    Gen,
    Seen,
    Novel,
}

impl Variant {
    pub const ALL: [Variant; 4] = [Variant::Basic, Variant::Gen, Variant::Seen, Variant::Novel];
    pub fn name(self) -> &'static str {
        match self {
            Variant::Basic => "basic",
            Variant::Gen => "gen",
            Variant::Seen => "seen",
            Variant::Novel => "novel",
        }
    }
}

/// The (pick, place) colour pairs CLIPort's composed-colours split holds out.
pub const HELD_OUT: [(Colour, Colour); 3] = [
    (Colour::Red, Colour::Green),
    (Colour::Yellow, Colour::Brown),
    (Colour::Gray, Colour::Cyan),
];

/// How a goal's items are scored: `Pose`, an item counts when its centre is within `eps` of a
/// matching target's (and, with `rotation`, its yaw within 15° modulo its symmetry), each target
/// taking one item; `Zone`, the share of each item's box points inside the target.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Metric {
    Pose { eps: f32, rotation: bool },
    Zone,
}

pub const ROT_EPS: f32 = 15.0 * std::f32::consts::PI / 180.0;

/// Which items must go where: `matches[i]` lists the targets item `items[i]` may go to.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    pub items: Vec<u16>,
    pub targets: Vec<u16>,
    pub matches: Vec<Vec<u16>>,
    pub metric: Metric,
}

/// A task's episode goal and its words' parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct Mission {
    pub task: Task,
    /// `(name, value)`: `S` the shape to pack, `P`/`Q` the pick and place colours, `Z` the
    /// target zone's colour, `B` the piles' colour.
    pub params: Vec<(&'static str, String)>,
    pub goal: Goal,
}

impl Mission {
    pub fn text(&self) -> String {
        let p = |k: &str| {
            self.params
                .iter()
                .find(|(n, _)| *n == k)
                .map_or("?", |(_, v)| v.as_str())
                .to_string()
        };
        match self.task {
            Task::Packing5Shapes | Task::Packing20Shapes => {
                format!("pack the {} in the brown box", p("S"))
            }
            Task::PlaceRedInGreen => "put the red blocks in a green bowl".into(),
            Task::BlocksInBowls => format!("put the {} blocks in a {} bowl", p("P"), p("Q")),
            Task::SeparatingPiles => {
                format!(
                    "push the pile of {} blocks into the {} square",
                    p("B"),
                    p("Z")
                )
            }
            Task::AssemblingKits => "put every shape in its hole of the kit".into(),
        }
    }
}

/// Whether item `o` sits in container `c` by `c`'s own measure: a bowl within 5 cm of its
/// centre; a zone or the box holding every box point of it; a hole within 1 cm and 15° (modulo
/// the item's symmetry).
pub fn placed_in(o: &Object, c: &Object) -> bool {
    if !o.kind.is_item() || !c.kind.is_container() {
        return false;
    }
    let d = dist(o.pose, c.pose);
    match c.kind {
        Kind::Bowl => d < 0.05,
        Kind::Hole(_) => d < 0.01 && o.yaw_error(c.pose[2]) < ROT_EPS,
        _ => zone_share(o, c) >= 0.999,
    }
}

pub fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// The share of `o`'s box points inside `zone`'s footprint.
pub fn zone_share(o: &Object, zone: &Object) -> f32 {
    let pts = o.box_points();
    pts.iter().filter(|&&p| zone.contains(p)).count() as f32 / pts.len().max(1) as f32
}

/// Whether item `o` counts at target `t` under `metric`.
pub fn counts(metric: Metric, o: &Object, t: &Object) -> bool {
    match metric {
        Metric::Pose { eps, rotation } => {
            dist(o.pose, t.pose) < eps && (!rotation || o.yaw_error(t.pose[2]) < ROT_EPS)
        }
        Metric::Zone => zone_share(o, t) >= 0.999,
    }
}

/// The largest one-to-one assignment of goal items to matching targets they count at
/// (augmenting paths; goals are small): `assigned[i]` is item `i`'s target index.
pub fn assignment(goal: &Goal, w: &World) -> Vec<Option<usize>> {
    let n = goal.items.len();
    let ok = |i: usize, j: usize| {
        goal.matches[i].contains(&goal.targets[j])
            && counts(
                goal.metric,
                &w.objects[goal.items[i] as usize],
                &w.objects[goal.targets[j] as usize],
            )
    };
    let mut owner: Vec<Option<usize>> = vec![None; goal.targets.len()];
    fn augment(
        i: usize,
        seen: &mut [bool],
        owner: &mut [Option<usize>],
        ok: &dyn Fn(usize, usize) -> bool,
    ) -> bool {
        for j in 0..owner.len() {
            if ok(i, j) && !seen[j] {
                seen[j] = true;
                if owner[j].is_none_or(|k| augment(k, seen, owner, ok)) {
                    owner[j] = Some(i);
                    return true;
                }
            }
        }
        false
    }
    for i in 0..n {
        let mut seen = vec![false; owner.len()];
        augment(i, &mut seen, &mut owner, &ok);
    }
    let mut out = vec![None; n];
    for (j, o) in owner.iter().enumerate() {
        if let Some(i) = o {
            out[*i] = Some(j);
        }
    }
    out
}

/// The episode's reward in `[0, 1]` as the world stands: under `Pose` the share of items in the
/// largest one-to-one assignment; under `Zone` the mean share of each item's box points inside
/// its (first) target. Credit follows the state: an item knocked out loses it.
pub fn reward(goal: &Goal, w: &World) -> f32 {
    let n = w.objects.len() as u16;
    let known = |ids: &[u16]| ids.iter().all(|&i| i < n);
    if !known(&goal.items)
        || !known(&goal.targets)
        || goal.matches.len() != goal.items.len()
        || !goal.matches.iter().all(|m| known(m))
    {
        // A goal naming objects the world lacks (a corrupt file) is never reached.
        return 0.0;
    }
    if goal.items.is_empty() {
        return 1.0;
    }
    match goal.metric {
        Metric::Pose { .. } => {
            assignment(goal, w).iter().filter(|a| a.is_some()).count() as f32
                / goal.items.len() as f32
        }
        Metric::Zone => {
            goal.items
                .iter()
                .zip(&goal.matches)
                .map(|(&i, m)| {
                    m.iter()
                        .map(|&t| zone_share(&w.objects[i as usize], &w.objects[t as usize]))
                        .fold(0.0, f32::max)
                })
                .sum::<f32>()
                / goal.items.len() as f32
        }
    }
}

/// CLIPort's done rule: the reward above 0.99.
pub fn success(mission: &Mission, w: &World) -> bool {
    reward(&mission.goal, w) > 0.99
}

/// A pose for something of radius `r` on free table (no overlap with any object's disc), drawn
/// uniformly inside `area` (the whole table by default), with a random yaw.
fn free_pose(
    rng: &mut ChaCha8Rng,
    objects: &[Object],
    r: f32,
    area: Option<[[f32; 2]; 2]>,
) -> Option<[f32; 3]> {
    let [[x0, x1], [y0, y1]] = area.unwrap_or(BOUNDS);
    for _ in 0..2000 {
        let x = rng.random_range(x0 + r..x1 - r);
        let y = rng.random_range(y0 + r..y1 - r);
        let yaw = rng.random_range(0.0..TAU) - std::f32::consts::PI;
        if objects
            .iter()
            .all(|o| dist(o.pose, [x, y, 0.0]) >= o.radius() + r + 0.005)
        {
            return Some([x, y, yaw]);
        }
    }
    None
}

fn add(
    rng: &mut ChaCha8Rng,
    objects: &mut Vec<Object>,
    kind: Kind,
    colour: Colour,
    half: [f32; 2],
) -> Option<u16> {
    let mut o = Object {
        kind,
        colour,
        half,
        pose: [0.0; 3],
    };
    o.pose = free_pose(rng, objects, o.radius(), None)?;
    objects.push(o);
    Some(objects.len() as u16 - 1)
}

const BLOCK: [f32; 2] = [0.02, 0.02];
const BOWL: [f32; 2] = [0.06, 0.06];
const PIECE: [f32; 2] = [0.04, 0.04];

fn pick_distinct(rng: &mut ChaCha8Rng, from: &[Colour], n: usize) -> Vec<Colour> {
    let mut pool = from.to_vec();
    (0..n)
        .map(|_| pool.remove(rng.random_range(0..pool.len())))
        .collect()
}

/// Six distractors, each a block or a bowl at random, coloured in turn through the colours a
/// block (`block_colours`) or a bowl (`bowl_colours`) may take (CLIPort's cycling rule).
fn distractors(
    rng: &mut ChaCha8Rng,
    objects: &mut Vec<Object>,
    block_colours: &[Colour],
    bowl_colours: &[Colour],
) -> Option<()> {
    for n in 0..6 {
        if rng.random_bool(0.5) {
            let c = block_colours[n % block_colours.len()];
            add(rng, objects, Kind::Block, c, BLOCK)?;
        } else {
            let c = bowl_colours[n % bowl_colours.len()];
            add(rng, objects, Kind::Bowl, c, BOWL)?;
        }
    }
    Some(())
}

/// A layout of `task`'s `variant` and its mission, or `None` when the table had no room (the
/// caller draws again).
pub fn generate(task: Task, variant: Variant, rng: &mut ChaCha8Rng) -> Option<(World, Mission)> {
    let mut objects = Vec::new();
    let pose_goal = |items: Vec<u16>, targets: Vec<u16>, eps: f32| Goal {
        matches: vec![targets.clone(); items.len()],
        items,
        targets,
        metric: Metric::Pose {
            eps,
            rotation: false,
        },
    };
    let (params, goal) = match task {
        Task::Packing5Shapes | Task::Packing20Shapes => {
            let half = [rng.random_range(0.05..0.075), rng.random_range(0.05..0.075)];
            let bx = add(rng, &mut objects, Kind::Box, Colour::Brown, half)?;
            let colours = if variant == Variant::Gen {
                &Colour::EVAL
            } else {
                &Colour::TRAIN
            };
            let colours = pick_distinct(rng, colours, 5);
            let shapes: Vec<u8> = if task == Task::Packing5Shapes {
                let mut s: Vec<u8> = (0..5).collect();
                for i in (1..5).rev() {
                    s.swap(i, rng.random_range(0..=i));
                }
                s
            } else {
                let mut pool: Vec<u8> = (0..Shape::COUNT as u8).collect();
                (0..5)
                    .map(|_| pool.remove(rng.random_range(0..pool.len())))
                    .collect()
            };
            let mut first = None;
            for (k, &s) in shapes.iter().enumerate() {
                let id = add(rng, &mut objects, Kind::Piece(Shape(s)), colours[k], PIECE)?;
                first.get_or_insert(id);
            }
            let target = first?;
            let goal = Goal {
                items: vec![target],
                targets: vec![bx],
                matches: vec![vec![bx]],
                metric: Metric::Zone,
            };
            (vec![("S", Shape(shapes[0]).name().to_string())], goal)
        }
        Task::PlaceRedInGreen => {
            let n = rng.random_range(1..=3);
            let bowls: Vec<u16> = (0..n)
                .map(|_| add(rng, &mut objects, Kind::Bowl, Colour::Green, BOWL))
                .collect::<Option<_>>()?;
            let blocks: Vec<u16> = (0..n)
                .map(|_| add(rng, &mut objects, Kind::Block, Colour::Red, BLOCK))
                .collect::<Option<_>>()?;
            let not = |c: Colour| -> Vec<Colour> {
                Colour::ALL.iter().copied().filter(|&x| x != c).collect()
            };
            distractors(rng, &mut objects, &not(Colour::Red), &not(Colour::Green))?;
            (Vec::new(), pose_goal(blocks, bowls, 0.05))
        }
        Task::BlocksInBowls => {
            let pairs: Vec<(Colour, Colour)> = Colour::TRAIN
                .iter()
                .flat_map(|&a| Colour::TRAIN.iter().map(move |&b| (a, b)))
                .filter(|(a, b)| a != b)
                .filter(|p| match variant {
                    Variant::Seen => !HELD_OUT.contains(p),
                    Variant::Novel => HELD_OUT.contains(p),
                    _ => true,
                })
                .collect();
            let (pick, place) = pairs[rng.random_range(0..pairs.len())];
            let n_bowls = rng.random_range(1..=3);
            let n_blocks = rng.random_range(1..=n_bowls);
            let bowls: Vec<u16> = (0..n_bowls)
                .map(|_| add(rng, &mut objects, Kind::Bowl, place, BOWL))
                .collect::<Option<_>>()?;
            let blocks: Vec<u16> = (0..n_blocks)
                .map(|_| add(rng, &mut objects, Kind::Block, pick, BLOCK))
                .collect::<Option<_>>()?;
            let others: Vec<Colour> = Colour::ALL
                .iter()
                .copied()
                .filter(|&c| c != pick && c != place)
                .collect();
            distractors(rng, &mut objects, &others, &others)?;
            let params = vec![
                ("P", pick.name().to_string()),
                ("Q", place.name().to_string()),
            ];
            (params, pose_goal(blocks, bowls, 0.05))
        }
        Task::SeparatingPiles => {
            let colours = pick_distinct(rng, &Colour::TRAIN, 3);
            let pile = [[0.40, 0.60], [-0.10, 0.10]];
            // Zones off the pile's square (their disc clear of it) and clear of each other.
            let mut zones = Vec::new();
            for &c in &colours[..2] {
                let mut o = Object {
                    kind: Kind::Zone,
                    colour: c,
                    half: [0.075, 0.075],
                    pose: [0.0; 3],
                };
                let mut guard = objects.clone();
                guard.push(Object {
                    kind: Kind::Zone,
                    colour: c,
                    half: [0.1, 0.1],
                    pose: [0.5, 0.0, 0.0],
                });
                o.pose = free_pose(rng, &guard, o.radius(), None)?;
                objects.push(o);
                zones.push(objects.len() as u16 - 1);
            }
            let target = rng.random_range(0..2);
            let mut blocks = Vec::new();
            for _ in 0..20 {
                let x = rng.random_range(pile[0][0]..pile[0][1]);
                let y = rng.random_range(pile[1][0]..pile[1][1]);
                let yaw = rng.random_range(0.0..TAU) - std::f32::consts::PI;
                objects.push(Object {
                    kind: Kind::SmallBlock,
                    colour: colours[2],
                    half: [0.005, 0.005],
                    pose: [x, y, yaw],
                });
                blocks.push(objects.len() as u16 - 1);
            }
            let z = zones[target];
            let goal = Goal {
                matches: vec![vec![z]; blocks.len()],
                items: blocks,
                targets: vec![z],
                metric: Metric::Zone,
            };
            let params = vec![
                ("Z", colours[target].name().to_string()),
                ("B", colours[2].name().to_string()),
            ];
            (params, goal)
        }
        Task::AssemblingKits => {
            let board = add(rng, &mut objects, Kind::Board, Colour::Gray, [0.14, 0.1])?;
            let bp = objects[board as usize].pose;
            let mut pool: Vec<u8> = (0..10).collect();
            let shapes: Vec<u8> = (0..5)
                .map(|_| pool.remove(rng.random_range(0..pool.len())))
                .collect();
            const OFFSETS: [[f32; 2]; 5] = [
                [-0.09, 0.045],
                [0.0, 0.045],
                [0.09, 0.045],
                [-0.045, -0.045],
                [0.045, -0.045],
            ];
            const KIT: [f32; 2] = [0.03, 0.03];
            let mut holes = Vec::new();
            for (k, &s) in shapes.iter().enumerate() {
                let at = super::object::to_world(bp, OFFSETS[k]);
                let yaw = rng.random_range(0.0..TAU) - std::f32::consts::PI;
                objects.push(Object {
                    kind: Kind::Hole(Shape(s)),
                    colour: Colour::Gray,
                    half: KIT,
                    pose: [at[0], at[1], yaw],
                });
                holes.push(objects.len() as u16 - 1);
            }
            let colours = [
                Colour::Purple,
                Colour::Blue,
                Colour::Green,
                Colour::Yellow,
                Colour::Red,
            ];
            let mut items = Vec::new();
            let mut matches = Vec::new();
            for (k, &s) in shapes.iter().enumerate() {
                items.push(add(
                    rng,
                    &mut objects,
                    Kind::Piece(Shape(s)),
                    colours[k],
                    KIT,
                )?);
                matches.push(vec![holes[k]]);
            }
            let goal = Goal {
                items,
                targets: holes,
                matches,
                metric: Metric::Pose {
                    eps: 0.01,
                    rotation: true,
                },
            };
            (Vec::new(), goal)
        }
    };
    let mut world = World { objects };
    if task == Task::SeparatingPiles {
        world.settle();
    }
    Some((world, Mission { task, params, goal }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(kind: Kind, half: [f32; 2], pose: [f32; 3]) -> Object {
        Object {
            kind,
            colour: Colour::Red,
            half,
            pose,
        }
    }

    #[test]
    fn pose_metric_by_hand() {
        // Two bowls, two blocks: one block 4 cm from bowl 0, one 6 cm from bowl 1.
        let w = World {
            objects: vec![
                at(Kind::Bowl, BOWL, [0.4, 0.0, 0.0]),
                at(Kind::Bowl, BOWL, [0.6, 0.2, 0.0]),
                at(Kind::Block, BLOCK, [0.44, 0.0, 0.3]),
                at(Kind::Block, BLOCK, [0.6, 0.26, 0.0]),
            ],
        };
        let g = Goal {
            items: vec![2, 3],
            targets: vec![0, 1],
            matches: vec![vec![0, 1], vec![0, 1]],
            metric: Metric::Pose {
                eps: 0.05,
                rotation: false,
            },
        };
        assert_eq!(reward(&g, &w), 0.5);
        assert!(!success(
            &Mission {
                task: Task::PlaceRedInGreen,
                params: vec![],
                goal: g.clone()
            },
            &w
        ));
        // Both blocks in bowl 0 count once: one bowl takes one block.
        let mut w2 = w.clone();
        w2.objects[3].pose = [0.38, 0.0, 0.0];
        assert_eq!(reward(&g, &w2), 0.5);
        w2.objects[3].pose = [0.6, 0.249, 0.0];
        assert_eq!(reward(&g, &w2), 1.0);
        // With rotation, 20° off a square hole's yaw fails, 10° passes (a block is 90°-symmetric).
        let rg = Goal {
            items: vec![2],
            targets: vec![0],
            matches: vec![vec![0]],
            metric: Metric::Pose {
                eps: 0.05,
                rotation: true,
            },
        };
        let mut w3 = w.clone();
        w3.objects[2].pose = [0.4, 0.0, 20f32.to_radians()];
        assert_eq!(reward(&rg, &w3), 0.0);
        w3.objects[2].pose = [0.4, 0.0, 100f32.to_radians()];
        assert_eq!(reward(&rg, &w3), 1.0);
    }

    #[test]
    fn zone_metric_by_hand() {
        // A 4 cm block's nine box points (2 cm grid) against a 15 cm zone centred at 0.5 (its
        // edge at 0.575): centred at 0.57, its columns at 0.55 and 0.57 are inside, 0.59 is not
        // (6/9); a 1 cm block is its centre alone.
        let zone = at(Kind::Zone, [0.075, 0.075], [0.5, 0.0, 0.0]);
        let w = World {
            objects: vec![
                zone,
                at(Kind::Block, BLOCK, [0.57, 0.0, 0.0]),
                at(Kind::SmallBlock, [0.005, 0.005], [0.57, 0.07, 0.0]),
                at(Kind::SmallBlock, [0.005, 0.005], [0.58, 0.0, 0.0]),
            ],
        };
        assert!((zone_share(&w.objects[1], &zone) - 6.0 / 9.0).abs() < 1e-6);
        let g = Goal {
            items: vec![1, 2, 3],
            targets: vec![0],
            matches: vec![vec![0]; 3],
            metric: Metric::Zone,
        };
        assert!((reward(&g, &w) - (6.0 / 9.0 + 1.0) / 3.0).abs() < 1e-6);
        assert!(placed_in(&w.objects[2], &zone) && !placed_in(&w.objects[3], &zone));
    }

    #[test]
    fn every_task_draws_a_layout_of_its_kind() {
        for task in Task::ALL {
            for &v in task.variants() {
                let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(3);
                let (w, m) = generate(task, v, &mut rng).expect("room on the table");
                assert!(!m.goal.items.is_empty());
                assert!(
                    m.goal
                        .items
                        .iter()
                        .all(|&i| w.objects[i as usize].kind.is_item())
                );
                assert!(
                    m.goal
                        .targets
                        .iter()
                        .all(|&i| w.objects[i as usize].kind.is_container())
                );
                assert!(!success(&m, &w), "{task:?} starts solved");
            }
        }
    }
}

//! The household experts: each task a short script of sub-goals (fetch an object, put it
//! somewhere, open, toggle) chosen greedily nearest-first, each reached by a shortest path over
//! (x, y, direction) with a fixed successor order, then its primitive. Unlike the authors' A*
//! legs (depth 30, 10 000 expansions), the search is not limited, so every layout whose targets
//! can be reached is solved; a layout where one cannot is reported and the caller draws another.

use super::catalogue::{Kind, ability};
use super::tasks::{self, Task, of};
use super::world::{Action, ObjId, Pos, World};
use crate::domain::LegTruth;
use std::collections::VecDeque;

/// What the expert did: its actions and the legs (navigation then a primitive).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plan {
    pub actions: Vec<Action>,
    pub legs: Vec<LegTruth>,
}

/// Scratch space reused across demos (the search's visited marks and parents).
#[derive(Default)]
pub struct Planner {
    parent: Vec<u32>,
    queue: VecDeque<u32>,
}

const NONE: u32 = u32::MAX;

/// The expert acting on a copy of the world.
struct Run<'p> {
    w: World,
    plan: Plan,
    planner: &'p mut Planner,
    task: Task,
}

impl Run<'_> {
    fn done(&self) -> bool {
        tasks::success(self.task, &self.w)
    }

    /// Walks a shortest path to a pose whose front cell satisfies `goal`; returns that cell.
    fn go(&mut self, goal: impl Fn(&World, Pos) -> bool) -> Option<Pos> {
        let w = &self.w;
        let (width, height) = (w.width as u32, w.height as u32);
        let n = (width * height * 4) as usize;
        let pl = &mut *self.planner;
        pl.parent.clear();
        pl.parent.resize(n, NONE);
        pl.queue.clear();
        let enc = |p: Pos, d: u8| ((p[1] as u32 * width + p[0] as u32) * 4) + d as u32;
        let dec = |s: u32| -> (Pos, u8) {
            let c = s / 4;
            ([(c % width) as i16, (c / width) as i16], (s % 4) as u8)
        };
        let start = enc(w.agent, w.dir);
        pl.parent[start as usize] = start;
        pl.queue.push_back(start);
        let mut found = None;
        while let Some(s) = pl.queue.pop_front() {
            let (p, d) = dec(s);
            let v = super::world::dir_vec(d);
            let front = [p[0] + v[0], p[1] + v[1]];
            if goal(w, front) {
                found = Some((s, front));
                break;
            }
            // Successors in a fixed order: forward, left, right.
            let mut next = [NONE; 3];
            if w.walkable(front) {
                next[0] = enc(front, d);
            }
            next[1] = enc(p, (d + 3) % 4);
            next[2] = enc(p, (d + 1) % 4);
            for t in next {
                if t != NONE && pl.parent[t as usize] == NONE {
                    pl.parent[t as usize] = s;
                    pl.queue.push_back(t);
                }
            }
        }
        let (mut s, front) = found?;
        let mut path = Vec::new();
        while s != start {
            let p = pl.parent[s as usize];
            let ((a, da), (b, db)) = (dec(p), dec(s));
            path.push(if a != b {
                Action::Forward
            } else if db == (da + 3) % 4 {
                Action::Left
            } else {
                Action::Right
            });
            s = p;
        }
        path.reverse();
        for a in path {
            self.w.step(a);
            self.plan.actions.push(a);
        }
        Some(front)
    }

    /// One primitive; a leg ends with it. `None` when it had no effect (a bug in a script).
    fn act(&mut self, a: Action, target: ObjId, acted_on: ObjId) -> Option<()> {
        let out = self.w.step(a);
        self.plan.actions.push(a);
        self.plan.legs.push(LegTruth {
            end: self.plan.actions.len() as u16,
            target,
            acted_on,
            terminal: true,
        });
        out.effective.then_some(())
    }

    /// Where an object is (its top-left cell).
    fn pos(&self, id: ObjId) -> Pos {
        self.w.objects[id as usize].pos
    }

    /// Goes to the nearest of `ids` (by path length; ties by the search order) and picks it up.
    fn fetch_nearest(&mut self, ids: &[ObjId]) -> Option<ObjId> {
        let cells: Vec<(ObjId, Pos)> = ids.iter().map(|&i| (i, self.pos(i))).collect();
        let f = self.go(|_, f| cells.iter().any(|c| c.1 == f))?;
        let id = cells.iter().find(|c| c.1 == f)?.0;
        let level = self.w.level(id)? as u8;
        self.act(Action::Pickup(level), id, id)?;
        Some(id)
    }
    fn fetch(&mut self, id: ObjId) -> Option<ObjId> {
        self.fetch_nearest(&[id])
    }

    /// Faces the nearest cell of `onto` where `drop_k` puts the carried object on layer `k`,
    /// and drops it there.
    fn drop_on(&mut self, onto: ObjId, k: u8) -> Option<()> {
        let held = self.w.carrying?;
        let cells: Vec<Pos> = self.w.objects[onto as usize].cells().collect();
        self.go(|w, f| cells.contains(&f) && w.drop_levels(f).contains(&(k as usize)))?;
        self.act(Action::Drop(k), onto, held)
    }

    /// Faces the nearest cell of `container` where `drop_in` can put the carried object (opening
    /// it first when it is closed), and drops it in.
    fn drop_in(&mut self, container: ObjId) -> Option<()> {
        let held = self.w.carrying?;
        let cells: Vec<Pos> = self.w.objects[container as usize].cells().collect();
        let c = &self.w.objects[container as usize];
        if c.kind.has(ability::OPEN) && !c.get(ability::OPEN) {
            // Face a cell with room, open, then drop in.
            self.go(|w, f| cells.contains(&f) && w.cell(f).iter().any(|l| l.object.is_empty()))?;
            self.act(Action::Open, container, container)?;
        }
        self.go(|w, f| cells.contains(&f) && !w.drop_in_levels(f).is_empty())?;
        self.act(Action::DropIn, container, held)
    }

    fn ids(&self, kind: Kind) -> Vec<ObjId> {
        of(&self.w, kind).collect()
    }
    fn one(&self, kind: Kind) -> Option<ObjId> {
        of(&self.w, kind).next()
    }
}

impl Planner {
    pub fn new() -> Planner {
        Planner::default()
    }

    /// The expert's plan for `task` from `w`, or `None` when a sub-goal cannot be reached.
    pub fn plan(&mut self, task: Task, w: &World) -> Option<Plan> {
        let mut r = Run {
            w: w.clone(),
            plan: Plan::default(),
            planner: self,
            task,
        };
        script(&mut r)?;
        r.done().then_some(r.plan)
    }
}

/// Each task's sub-goals.
fn script(r: &mut Run) -> Option<()> {
    use Kind::*;
    match r.task {
        Task::InstallingAPrinter => {
            let p = r.fetch(r.one(Printer)?)?;
            r.drop_on(r.one(Table)?, 2)?;
            r.act(Action::Toggle, p, p)?;
        }
        Task::OpeningPackages | Task::OpeningPackages1 | Task::OpeningPackages3 => loop {
            let closed: Vec<(ObjId, Pos)> = r
                .ids(Package)
                .into_iter()
                .filter(|&p| !r.w.objects[p as usize].get(ability::OPEN))
                .map(|p| (p, r.pos(p)))
                .collect();
            if closed.is_empty() {
                break;
            }
            let f = r.go(|_, f| closed.iter().any(|c| c.1 == f))?;
            let id = closed.iter().find(|c| c.1 == f)?.0;
            r.act(Action::Open, id, id)?;
        },
        Task::MakingTea => {
            let (teapot, bag, cabinet, stove) = (
                r.one(Teapot)?,
                r.one(TeaBag)?,
                r.one(Cabinet)?,
                r.one(Stove)?,
            );
            let at = r.pos(teapot);
            // Walk to the teapot, open its cabinet there.
            r.go(|_, f| f == at)?;
            r.act(Action::Open, teapot, cabinet)?;
            let level = r.w.level(teapot)? as u8;
            r.act(Action::Pickup(level), teapot, teapot)?;
            let cells: Vec<Pos> = r.w.objects[stove as usize].cells().collect();
            r.go(|w, f| cells.contains(&f) && w.drop_levels(f).contains(&2))?;
            r.act(Action::Open, stove, stove)?;
            r.act(Action::Drop(2), stove, teapot)?;
            r.fetch(bag)?;
            let at = r.pos(teapot);
            r.go(|w, f| f == at && !w.drop_in_levels(f).is_empty())?;
            r.act(Action::DropIn, teapot, bag)?;
            r.act(Action::Toggle, stove, stove)?;
        }
        Task::MovingBoxesToStorage => {
            let cartons = r.ids(Carton);
            let first = r.fetch_nearest(&cartons)?;
            let other = *cartons.iter().find(|&&c| c != first)?;
            r.drop_on(other, 1)?;
        }
        Task::CleaningACar => {
            let (rag, soap, car, bucket) = (r.one(Rag)?, r.one(Soap)?, r.one(Car)?, r.one(Bucket)?);
            r.fetch(rag)?;
            r.drop_on(car, 2)?;
            // The rag is in front, on the car.
            r.act(Action::Pickup(2), rag, rag)?;
            r.drop_in(bucket)?;
            r.fetch(soap)?;
            r.drop_in(bucket)?;
        }
        Task::ThrowingAwayLeftovers
        | Task::ThrowingAwayLeftovers1
        | Task::ThrowingAwayLeftovers2 => {
            let ashcan = r.one(Ashcan)?;
            let mut left = r.ids(Hamburger);
            while !left.is_empty() {
                let h = r.fetch_nearest(&left)?;
                left.retain(|&x| x != h);
                r.drop_in(ashcan)?;
            }
        }
        Task::PuttingAwayDishes => {
            let cabinet = r.one(Cabinet)?;
            let mut left = r.ids(Plate);
            while !left.is_empty() {
                let p = r.fetch_nearest(&left)?;
                left.retain(|&x| x != p);
                r.drop_in(cabinet)?;
            }
        }
        Task::SortingBooks => {
            let shelf = r.one(Shelf)?;
            let mut left = r.ids(Book);
            left.extend(r.ids(Hardback));
            while !left.is_empty() {
                let b = r.fetch_nearest(&left)?;
                left.retain(|&x| x != b);
                r.drop_on(shelf, 2)?;
            }
        }
        Task::LayingWoodFloors => wood_floors(r)?,
        Task::WateringHouseplants => {
            let sink = r.one(Sink)?;
            let mut left = r.ids(PotPlant);
            while !left.is_empty() {
                let p = r.fetch_nearest(&left)?;
                left.retain(|&x| x != p);
                r.drop_in(sink)?;
                if !r.w.objects[sink as usize].get(ability::TOGGLED_ON) {
                    r.act(Action::Toggle, sink, sink)?;
                }
            }
        }
        Task::CleaningShoes => {
            // Both tools into the sink, each shoe onto a tool there, then the water on: the soaked
            // tools clean the stained shoe, any tool the dusty one.
            let sink = r.one(Sink)?;
            let mut tools = vec![r.one(Towel)?, r.one(Rag)?];
            while !tools.is_empty() {
                let t = r.fetch_nearest(&tools)?;
                tools.retain(|&x| x != t);
                r.drop_in(sink)?;
            }
            let mut shoes = r.ids(Shoe);
            while !shoes.is_empty() {
                let s = r.fetch_nearest(&shoes)?;
                shoes.retain(|&x| x != s);
                let cells: Vec<Pos> = r.w.objects[sink as usize].cells().collect();
                r.go(|w, f| {
                    cells.contains(&f)
                        && w.drop_levels(f).contains(&1)
                        && w.cell(f)[0]
                            .object
                            .obj()
                            .is_some_and(|o| w.objects[o as usize].kind.info().cleaning_tool)
                })?;
                r.act(Action::Drop(1), sink, s)?;
            }
            r.go(|w, f| w.objects[sink as usize].cells().any(|c| c == f))?;
            r.act(Action::Toggle, sink, sink)?;
        }
        Task::CollectMisplacedItems => {
            let table = r.one(Table)?;
            let mut left: Vec<ObjId> = [GymShoe, Necklace, Notebook, Sock]
                .into_iter()
                .flat_map(|k| r.ids(k))
                .collect();
            while !left.is_empty() {
                let o = r.fetch_nearest(&left)?;
                left.retain(|&x| x != o);
                r.drop_on(table, 2)?;
            }
        }
        Task::OrganizingFileCabinet => {
            let (cabinet, table) = (r.one(Cabinet)?, r.one(Table)?);
            let mut left: Vec<ObjId> = r.ids(Document);
            left.extend(r.ids(Folder));
            let marker = r.one(Marker)?;
            left.push(marker);
            while !left.is_empty() {
                let o = r.fetch_nearest(&left)?;
                left.retain(|&x| x != o);
                if o == marker {
                    r.drop_on(table, 2)?;
                } else {
                    r.drop_in(cabinet)?;
                }
            }
        }
    }
    Some(())
}

/// Laying wood floors: every plywood must touch another, so two pairs suffice. Of the three
/// ways to pair four planks, the one with the shortest walks between partners is taken; in each
/// pair the plank nearer the agent is carried next to the other (onto a free floor cell beside
/// it), unless the two already touch.
fn wood_floors(r: &mut Run) -> Option<()> {
    let p = r.ids(Kind::Plywood);
    if p.len() != 4 {
        return None;
    }
    let d = |a: ObjId, b: ObjId| {
        let (x, y) = (r.pos(a), r.pos(b));
        (x[0] - y[0]).abs() + (x[1] - y[1]).abs()
    };
    let pairings = [
        [(p[0], p[1]), (p[2], p[3])],
        [(p[0], p[2]), (p[1], p[3])],
        [(p[0], p[3]), (p[1], p[2])],
    ];
    let best = *pairings
        .iter()
        .min_by_key(|pr| d(pr[0].0, pr[0].1) + d(pr[1].0, pr[1].1))?;
    for (a, b) in best {
        if r.w.next_to(a, b) {
            continue;
        }
        let moved = r.fetch_nearest(&[a, b])?;
        let anchor = if moved == a { b } else { a };
        let at = r.pos(anchor);
        r.go(|w, f| {
            (f[0] - at[0]).abs() + (f[1] - at[1]).abs() == 1
                && w.drop_levels(f).contains(&0)
                && w.is_empty(f)
        })?;
        // The walk carries the plank to a spot: its leg is about the plank, whichever neighbour
        // it ends up beside.
        r.act(Action::Drop(0), moved, moved)?;
    }
    Some(())
}

//! The tasks' level generators, following the authors' `_gen_grid` step by step with our own RNG
//! (their layouts come from a hashed gym seed, which a port cannot reproduce): rooms and walls,
//! the task's objects in its `num_objs` order (which fixes the `type_k` names) placed as its
//! `_gen_objs` places them, the agent in a random room facing an empty cell, then the door
//! between two rooms.

use super::catalogue::{Kind, ability};
use super::tasks::{Task, Variant};
use super::world::{Obj, ObjId, Pos, Room, World};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Why a layout could not be drawn (a footprint found no free place).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("no free place for {what} after {tries} tries")]
pub struct PlaceError {
    pub what: &'static str,
    pub tries: usize,
}

/// Tries per placement (the authors retry forever over the whole grid, 1000 times in a room).
const MAX_TRIES: usize = 10_000;

/// Room size (walls included) and rooms side by side.
pub fn layout(task: Task) -> (i16, i16) {
    match task {
        Task::InstallingAPrinter => (8, 1),
        Task::OpeningPackages | Task::OpeningPackages1 | Task::OpeningPackages3 => (16, 1),
        Task::LayingWoodFloors => (16, 1),
        Task::MovingBoxesToStorage => (16, 2),
        Task::MakingTea | Task::CleaningACar | Task::CollectMisplacedItems => (12, 1),
        Task::WateringHouseplants => (10, 2),
        _ => (10, 1),
    }
}

/// The objects of the task's `num_objs`, in its order (Gen appends the distractor).
fn num_objs(task: Task, variant: Variant) -> Vec<(Kind, usize)> {
    use Kind::*;
    let mut v = match task {
        Task::InstallingAPrinter => vec![(Printer, 1), (Table, 1)],
        Task::OpeningPackages => vec![(Package, 2)],
        Task::OpeningPackages1 => vec![(Package, 1)],
        Task::OpeningPackages3 => vec![(Package, 3)],
        Task::MakingTea => vec![
            (Teapot, 1),
            (TeaBag, 1),
            (Lemon, 1),
            (Knife, 1),
            (Cabinet, 1),
            (ElectricRefrigerator, 1),
            (Stove, 1),
        ],
        Task::MovingBoxesToStorage => vec![(Carton, 2), (Shelf, 1)],
        Task::CleaningACar => vec![
            (Car, 1),
            (Rag, 1),
            (Shelf, 1),
            (Soap, 1),
            (Bucket, 1),
            (Sink, 1),
        ],
        Task::ThrowingAwayLeftovers => {
            vec![(Countertop, 1), (Plate, 4), (Hamburger, 3), (Ashcan, 1)]
        }
        Task::ThrowingAwayLeftovers1 => {
            vec![(Countertop, 1), (Plate, 4), (Hamburger, 1), (Ashcan, 1)]
        }
        Task::ThrowingAwayLeftovers2 => {
            vec![(Countertop, 1), (Plate, 4), (Hamburger, 2), (Ashcan, 1)]
        }
        Task::PuttingAwayDishes => vec![(Plate, 4), (Countertop, 1), (Cabinet, 1)],
        Task::SortingBooks => vec![(Book, 2), (Hardback, 2), (Table, 1), (Shelf, 1)],
        Task::LayingWoodFloors => vec![(Plywood, 4), (Hammer, 1), (Saw, 1)],
        Task::WateringHouseplants => vec![(PotPlant, 3), (Sink, 1)],
        Task::CleaningShoes => vec![
            (Soap, 1),
            (Bed, 1),
            (Rag, 1),
            (Towel, 1),
            (Shoe, 2),
            (Sink, 1),
        ],
        Task::CollectMisplacedItems => vec![
            (GymShoe, 1),
            (Necklace, 1),
            (Notebook, 1),
            (Sock, 2),
            (Table, 1),
            (Cabinet, 1),
            (Sofa, 1),
        ],
        Task::OrganizingFileCabinet => vec![
            (Marker, 1),
            (Chair, 1),
            (Document, 4),
            (Table, 1),
            (Cabinet, 1),
            (Folder, 2),
        ],
    };
    if variant == Variant::Gen {
        v.push((task.distractor(), 1));
    }
    v
}

struct Gen<'a> {
    w: World,
    rng: &'a mut ChaCha8Rng,
}

impl Gen<'_> {
    /// The `k`-th object of `kind`.
    fn id(&self, kind: Kind, k: usize) -> ObjId {
        (0..self.w.objects.len() as ObjId)
            .filter(|&i| self.w.objects[i as usize].kind == kind)
            .nth(k)
            .expect("the task has that object")
    }

    /// `place_obj` (in room `room`, or anywhere): a uniform top-left whose whole footprint is
    /// completely empty.
    fn place(&mut self, id: ObjId, room: Option<usize>) -> Result<Pos, PlaceError> {
        let o: Obj = self.w.objects[id as usize].clone();
        let [fw, fh] = o.size();
        let (top, size) = match room {
            Some(r) => (self.w.rooms[r].top, self.w.rooms[r].size),
            None => ([0, 0], [self.w.width, self.w.height]),
        };
        for _ in 0..MAX_TRIES {
            let x = self
                .rng
                .random_range(top[0]..(top[0] + size[0]).min(self.w.width - fw + 1));
            let y = self
                .rng
                .random_range(top[1]..(top[1] + size[1]).min(self.w.height - fh + 1));
            let free = (0..fw).all(|dx| (0..fh).all(|dy| self.w.is_empty([x + dx, y + dy])));
            if free {
                self.w.put(id, [x, y], 0);
                return Ok([x, y]);
            }
        }
        Err(PlaceError {
            what: o.kind.name(),
            tries: MAX_TRIES,
        })
    }

    fn po(&mut self, kind: Kind, k: usize) -> Result<Pos, PlaceError> {
        let id = self.id(kind, k);
        self.place(id, None)
    }
    fn pir(&mut self, room: usize, kind: Kind, k: usize) -> Result<Pos, PlaceError> {
        let id = self.id(kind, k);
        self.place(id, Some(room))
    }
    fn put(&mut self, kind: Kind, k: usize, p: Pos, level: usize) {
        let id = self.id(kind, k);
        self.w.put(id, p, level);
    }
    /// `_rand_subset(furniture.all_pos, n)`: an ordered sample without replacement.
    fn subset(&mut self, kind: Kind, n: usize) -> Vec<Pos> {
        let id = self.id(kind, 0);
        let mut cells: Vec<Pos> = self.w.objects[id as usize].cells().collect();
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            let i = self.rng.random_range(0..cells.len());
            out.push(cells.remove(i));
        }
        out
    }
    fn set(&mut self, kind: Kind, k: usize, a: u8, v: bool) {
        let id = self.id(kind, k);
        self.w.objects[id as usize].set(a, v);
    }
    fn inside(&mut self, kind: Kind, container: Kind) {
        let (id, c) = (self.id(kind, 0), self.id(container, 0));
        self.w.objects[id as usize].inside_of = Some(c);
    }
}

/// A layout of `task`'s `variant` drawn from `rng`, as the authors' `reset()` leaves it.
pub fn generate(task: Task, variant: Variant, rng: &mut ChaCha8Rng) -> Result<World, PlaceError> {
    use Kind::*;
    let (size, cols) = layout(task);
    let rooms = (0..cols)
        .map(|i| Room {
            top: [i * (size - 1), 0],
            size: [size, size],
        })
        .collect();
    let width = (size - 1) * cols + 1;
    let mut w = World::new(width, size, rooms);
    // The door's row is drawn with the rooms.
    let door = (cols > 1).then(|| [size - 1, rng.random_range(1..size - 1)]);
    for (kind, n) in num_objs(task, variant) {
        for _ in 0..n {
            w.add(kind);
        }
    }
    // Every sliceable object starts sliced (the authors' `Sliced.set_value` ignores its value).
    for o in &mut w.objects {
        if o.kind.has(ability::SLICED) {
            o.set(ability::SLICED, true);
        }
    }
    let gen_ = variant == Variant::Gen;
    let d = task.distractor();
    let mut g = Gen { w, rng };
    match task {
        Task::InstallingAPrinter => {
            g.po(Table, 0)?;
            g.po(Printer, 0)?;
            if gen_ {
                g.po(d, 0)?;
            }
        }
        Task::OpeningPackages | Task::OpeningPackages1 | Task::OpeningPackages3 => {
            let n = g.w.objects.iter().filter(|o| o.kind == Package).count();
            for k in 0..n {
                g.po(Package, k)?;
            }
            if gen_ {
                g.po(d, 0)?;
            }
        }
        Task::MakingTea => {
            g.po(Cabinet, 0)?;
            g.po(ElectricRefrigerator, 0)?;
            g.po(Stove, 0)?;
            let c = g.subset(Cabinet, 3);
            g.put(Teapot, 0, c[0], 1);
            g.put(TeaBag, 0, c[1], 0);
            g.put(Knife, 0, c[2], 0);
            for k in [Teapot, TeaBag, Knife] {
                g.inside(k, Cabinet);
            }
            let f = g.subset(ElectricRefrigerator, 1)[0];
            if gen_ {
                g.put(d, 0, f, 2);
            }
            g.put(Lemon, 0, f, 1);
            g.inside(Lemon, ElectricRefrigerator);
        }
        Task::MovingBoxesToStorage => {
            g.pir(0, Carton, 0)?;
            g.pir(1, Carton, 1)?;
            if gen_ {
                g.pir(0, d, 0)?;
            }
            g.pir(1, Shelf, 0)?;
        }
        Task::CleaningACar => {
            if gen_ {
                g.po(d, 0)?;
            }
            g.po(Shelf, 0)?;
            g.po(Car, 0)?;
            g.po(Bucket, 0)?;
            g.po(Sink, 0)?;
            let c = g.subset(Shelf, 2);
            g.put(Rag, 0, c[0], 2);
            g.put(Soap, 0, c[1], 2);
            g.set(Car, 0, ability::DUSTY, true);
        }
        Task::ThrowingAwayLeftovers
        | Task::ThrowingAwayLeftovers1
        | Task::ThrowingAwayLeftovers2 => {
            g.po(Countertop, 0)?;
            if gen_ {
                g.po(d, 0)?;
            }
            let c = g.subset(Countertop, 4);
            for (k, &p) in c.iter().enumerate() {
                g.put(Plate, k, p, 1);
            }
            let n = g.w.objects.iter().filter(|o| o.kind == Hamburger).count();
            // An ordered subset of the plates.
            let mut plates: Vec<Pos> = c.clone();
            for k in 0..n {
                let i = g.rng.random_range(0..plates.len());
                let p = plates.remove(i);
                g.put(Hamburger, k, p, 2);
            }
            g.po(Ashcan, 0)?;
        }
        Task::PuttingAwayDishes => {
            g.po(Countertop, 0)?;
            g.po(Cabinet, 0)?;
            let c = g.subset(Countertop, 5);
            for (k, &p) in c.iter().take(4).enumerate() {
                g.put(Plate, k, p, 1);
            }
            if gen_ {
                g.put(d, 0, c[4], 1);
            }
        }
        Task::SortingBooks => {
            if gen_ {
                g.po(d, 0)?;
            }
            g.po(Table, 0)?;
            g.po(Shelf, 0)?;
            g.po(Book, 0)?;
            g.po(Hardback, 0)?;
            let t = g.subset(Table, 2);
            g.put(Book, 1, t[0], 2);
            g.put(Hardback, 1, t[1], 2);
        }
        Task::LayingWoodFloors => {
            for id in 0..g.w.objects.len() as ObjId {
                g.place(id, None)?;
            }
        }
        Task::WateringHouseplants => {
            g.pir(1, Sink, 0)?;
            g.pir(0, PotPlant, 0)?;
            g.pir(0, PotPlant, 1)?;
            g.pir(1, PotPlant, 2)?;
            if gen_ {
                g.pir(0, d, 0)?;
            }
        }
        Task::CleaningShoes => {
            g.po(Bed, 0)?;
            g.po(Towel, 0)?;
            g.po(Sink, 0)?;
            if gen_ {
                g.po(d, 0)?;
            }
            let b = g.subset(Bed, 6);
            g.put(Rag, 0, b[0], 1);
            g.put(Soap, 0, b[1], 1);
            g.put(Shoe, 0, b[2], 1);
            g.put(Shoe, 1, b[3], 1);
            g.set(Shoe, 0, ability::STAINED, true);
            g.set(Shoe, 1, ability::DUSTY, true);
        }
        Task::CollectMisplacedItems => {
            g.po(Table, 0)?;
            g.po(Necklace, 0)?;
            g.po(Cabinet, 0)?;
            if gen_ {
                let c = g.subset(Cabinet, 1)[0];
                g.put(d, 0, c, 1);
            }
            let c = g.subset(Cabinet, 1)[0];
            g.put(GymShoe, 0, c, 2);
            let t = g.subset(Table, 2)[0];
            g.put(Notebook, 0, t, 0);
            g.po(Sofa, 0)?;
            let s = g.subset(Sofa, 1)[0];
            g.put(Sock, 0, s, 1);
            g.po(Sock, 1)?;
        }
        Task::OrganizingFileCabinet => {
            if gen_ {
                g.po(d, 0)?;
            }
            let chair = g.po(Chair, 0)?;
            g.po(Table, 0)?;
            g.po(Cabinet, 0)?;
            let t = g.subset(Table, 3);
            let c = g.subset(Cabinet, 2);
            g.put(Marker, 0, chair, 1);
            g.put(Document, 0, t[0], 2);
            g.put(Document, 1, c[0], 0);
            g.put(Document, 2, t[1], 2);
            g.put(Document, 3, c[1], 1);
            g.put(Folder, 0, t[2], 2);
            g.po(Folder, 1)?;
        }
    }
    // The agent: a random room, a completely empty cell, a random direction facing an empty cell.
    let room = g.rng.random_range(0..g.w.rooms.len());
    let Room { top, size } = g.w.rooms[room];
    let mut placed = false;
    for _ in 0..MAX_TRIES {
        let x = g
            .rng
            .random_range(top[0]..(top[0] + size[0]).min(g.w.width));
        let y = g
            .rng
            .random_range(top[1]..(top[1] + size[1]).min(g.w.height));
        let dir = g.rng.random_range(0..4u8);
        g.w.agent = [x, y];
        g.w.dir = dir;
        if g.w.is_empty([x, y]) && g.w.is_empty(g.w.front()) {
            placed = true;
            break;
        }
    }
    if !placed {
        return Err(PlaceError {
            what: "agent",
            tries: MAX_TRIES,
        });
    }
    if let Some(p) = door {
        g.w.put_door(p);
    }
    g.w.update_states();
    Ok(g.w)
}

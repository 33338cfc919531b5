//! Levels in and out as JSON, in the layout of the reference traces' `initial` (grid and rooms,
//! walls, doors, the agent, the object instances in order with their states and `inside`
//! pointers, and every non-empty cell layer by layer). Reading a trace's `initial` gives the
//! authors' world exactly; fields a level does not need (relations, `robot_relative`, the
//! catalogue's flags) are ignored on input and written for the reader's benefit.

use super::catalogue::{Colour, Kind, ability};
use super::world::{Layer, ObjId, Pos, Room, Slot, World};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};

/// Why a level could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LevelError {
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    #[error("{0}")]
    Invalid(String),
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GridJson {
    pub width: i16,
    pub height: i16,
    #[serde(default)]
    pub room_size: i16,
    #[serde(default)]
    pub num_rows: i16,
    #[serde(default)]
    pub num_cols: i16,
    pub rooms: Vec<RoomJson>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RoomJson {
    pub top: Pos,
    pub size: [i16; 2],
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DoorJson {
    pub pos: Pos,
    #[serde(default = "yes")]
    pub is_open: bool,
}

fn yes() -> bool {
    true
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct AgentJson {
    pub pos: Pos,
    pub dir: u8,
    #[serde(default)]
    pub carrying: Vec<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ObjJson {
    pub name: String,
    #[serde(rename = "type")]
    pub kind: String,
    pub color: String,
    pub pos: Pos,
    #[serde(default)]
    pub level: Option<usize>,
    pub states: BTreeMap<String, bool>,
    #[serde(default)]
    pub inside_of: Option<String>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CellJson {
    pub x: i16,
    pub y: i16,
    pub levels: Vec<[Option<String>; 2]>,
}

/// A level as JSON (a trace's `initial`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LevelJson {
    pub grid: GridJson,
    pub walls: Vec<Pos>,
    #[serde(default)]
    pub doors: Vec<DoorJson>,
    pub agent: AgentJson,
    pub objects: Vec<ObjJson>,
    pub cells: Vec<CellJson>,
}

/// The states a trace lists for an object: `inhandofrobot`, `onfloor` and its abilities.
pub fn states_map(w: &World, id: ObjId) -> BTreeMap<String, bool> {
    let o = &w.objects[id as usize];
    let mut m = BTreeMap::new();
    m.insert("inhandofrobot".to_string(), o.carried());
    m.insert("onfloor".to_string(), !o.carried());
    for (bit, key) in ability::KEYS.iter().enumerate() {
        if o.kind.has(1 << bit) {
            m.insert(key.to_string(), o.get(1 << bit));
        }
    }
    m
}

impl LevelJson {
    /// The world it describes, checked: known types and colours, names in the env's `type_k`
    /// order, every object where the cells say it is, states its type has.
    pub fn to_world(&self) -> Result<World, LevelError> {
        let bad = |m: String| Err(LevelError::Invalid(m));
        let g = &self.grid;
        if g.width <= 0 || g.height <= 0 || g.width > 64 || g.height > 64 {
            return bad(format!(
                "grid: size {}×{} is not within 1..=64",
                g.width, g.height
            ));
        }
        let rooms = g
            .rooms
            .iter()
            .map(|r| Room {
                top: r.top,
                size: r.size,
            })
            .collect();
        let mut w = World::new(g.width, g.height, rooms);
        // Walls exactly as listed.
        for c in &mut w.cells {
            *c = Default::default();
        }
        let inside = |p: Pos| p[0] >= 0 && p[1] >= 0 && p[0] < g.width && p[1] < g.height;
        for &p in &self.walls {
            if !inside(p) {
                return bad(format!(
                    "walls: {p:?} is outside the {}×{} grid",
                    g.width, g.height
                ));
            }
            for l in w.cell_mut(p) {
                l.furniture = Slot::Wall;
            }
        }
        for d in &self.doors {
            if !inside(d.pos) {
                return bad(format!("doors: {:?} is outside the grid", d.pos));
            }
            if !d.is_open {
                return bad(format!(
                    "doors: the door at {:?} is closed (doors between rooms are always open)",
                    d.pos
                ));
            }
            w.put_door(d.pos);
        }
        let mut by_name = HashMap::new();
        for (i, o) in self.objects.iter().enumerate() {
            let place = format!("objects[{i}] `{}`", o.name);
            let Some(kind) = Kind::from_name(&o.kind) else {
                return bad(format!("{place}: unknown type `{}`", o.kind));
            };
            if kind == Kind::Wall || kind == Kind::Door {
                return bad(format!("{place}: walls and doors are not object instances"));
            }
            let Some(colour) = Colour::from_name(&o.color) else {
                return bad(format!("{place}: unknown colour `{}`", o.color));
            };
            let id = w.add(kind);
            let obj = &mut w.objects[id as usize];
            obj.colour = colour;
            obj.pos = o.pos;
            for (key, &v) in &o.states {
                match ability::KEYS.iter().position(|k| k == key) {
                    Some(bit) if kind.has(1 << bit) => obj.set(1 << bit, v),
                    Some(_) => return bad(format!("{place}: a {} has no state `{key}`", o.kind)),
                    None if key == "inhandofrobot" || key == "onfloor" => {}
                    None => return bad(format!("{place}: unknown state `{key}`")),
                }
            }
            by_name.insert(o.name.clone(), id);
        }
        let names = w.names();
        for (i, o) in self.objects.iter().enumerate() {
            if names[i] != o.name {
                return bad(format!(
                    "objects[{i}]: named `{}`, but the env names the {}th {} `{}`",
                    o.name, i, o.kind, names[i]
                ));
            }
        }
        let lookup = |place: &str, n: &str| -> Result<Slot, LevelError> {
            match n {
                "wall" => Ok(Slot::Wall),
                "door" => Ok(Slot::Door),
                _ => by_name
                    .get(n)
                    .map(|&id| Slot::Obj(id))
                    .ok_or_else(|| LevelError::Invalid(format!("{place}: no object named `{n}`"))),
            }
        };
        for (i, o) in self.objects.iter().enumerate() {
            if let Some(c) = &o.inside_of {
                let Slot::Obj(c) = lookup(&format!("objects[{i}].inside_of"), c)? else {
                    return bad(format!("objects[{i}].inside_of: `{c}` is not an object"));
                };
                w.objects[i].inside_of = Some(c);
            }
        }
        for (ci, c) in self.cells.iter().enumerate() {
            let place = format!("cells[{ci}] ({}, {})", c.x, c.y);
            if !inside([c.x, c.y]) || c.levels.len() != 3 {
                return bad(format!("{place}: outside the grid or not 3 layers"));
            }
            for (k, [f, ob]) in c.levels.iter().enumerate() {
                let layer = Layer {
                    furniture: match f {
                        Some(n) => lookup(&place, n)?,
                        None => Slot::Empty,
                    },
                    object: match ob {
                        Some(n) => lookup(&place, n)?,
                        None => Slot::Empty,
                    },
                };
                w.cell_mut([c.x, c.y])[k] = layer;
            }
        }
        // Every object where the cells say.
        for (i, o) in self.objects.iter().enumerate() {
            let id = i as ObjId;
            let obj = &w.objects[i];
            if obj.carried() {
                continue;
            }
            if obj.is_furniture() {
                let f = obj.kind.info().furniture.expect("furniture");
                for p in obj.cells() {
                    for k in 0..3 {
                        let want = f.layers & (1 << k) != 0;
                        if want && w.cell(p)[k].furniture != Slot::Obj(id) {
                            return bad(format!(
                                "objects[{i}] `{}`: not in cell {p:?} layer {k}",
                                o.name
                            ));
                        }
                    }
                }
            } else if w.level(id) != o.level || o.level.is_none() {
                return bad(format!(
                    "objects[{i}] `{}`: level {:?}, but the cells put it on {:?}",
                    o.name,
                    o.level,
                    w.level(id)
                ));
            }
        }
        w.agent = self.agent.pos;
        w.dir = self.agent.dir & 3;
        w.carrying = match self.agent.carrying.as_slice() {
            [] => None,
            [n] => match lookup("agent.carrying", n)? {
                Slot::Obj(id) if w.objects[id as usize].carried() => Some(id),
                _ => return bad(format!("agent.carrying: `{n}` is not a carried object")),
            },
            _ => return bad("agent.carrying: more than one object".to_string()),
        };
        if !inside(w.agent) {
            return bad(format!("agent: {:?} is outside the grid", w.agent));
        }
        Ok(w)
    }

    /// The level of a world.
    pub fn from_world(w: &World) -> LevelJson {
        let names = w.names();
        let name = |s: Slot| match s {
            Slot::Empty => None,
            Slot::Wall => Some("wall".to_string()),
            Slot::Door => Some("door".to_string()),
            Slot::Obj(id) => Some(names[id as usize].clone()),
        };
        let mut walls = Vec::new();
        let mut cells = Vec::new();
        for y in 0..w.height {
            for x in 0..w.width {
                let c = w.cell([x, y]);
                if c.iter().all(|l| l.furniture == Slot::Wall) {
                    walls.push([x, y]);
                    continue;
                }
                if c.iter()
                    .all(|l| l.furniture.is_empty() && l.object.is_empty())
                {
                    continue;
                }
                cells.push(CellJson {
                    x,
                    y,
                    levels: c
                        .iter()
                        .map(|l| [name(l.furniture), name(l.object)])
                        .collect(),
                });
            }
        }
        // The traces list walls column by column.
        walls.sort_by_key(|p| (p[1], p[0]));
        LevelJson {
            grid: GridJson {
                width: w.width,
                height: w.height,
                room_size: w.rooms.first().map_or(0, |r| r.size[0]),
                num_rows: 1,
                num_cols: w.rooms.len() as i16,
                rooms: w
                    .rooms
                    .iter()
                    .map(|r| RoomJson {
                        top: r.top,
                        size: r.size,
                    })
                    .collect(),
            },
            walls,
            doors: w
                .doors
                .iter()
                .map(|&pos| DoorJson { pos, is_open: true })
                .collect(),
            agent: AgentJson {
                pos: w.agent,
                dir: w.dir,
                carrying: w
                    .carrying
                    .map(|c| names[c as usize].clone())
                    .into_iter()
                    .collect(),
            },
            objects: w
                .objects
                .iter()
                .enumerate()
                .map(|(i, o)| ObjJson {
                    name: names[i].clone(),
                    kind: o.kind.name().to_string(),
                    color: o.colour.name().to_string(),
                    pos: o.pos,
                    level: w.level(i as ObjId),
                    states: states_map(w, i as ObjId),
                    inside_of: o.inside_of.map(|c| names[c as usize].clone()),
                })
                .collect(),
            cells,
        }
    }
}

/// Reads a level from JSON text.
pub fn from_json(text: &str) -> Result<World, LevelError> {
    let l: LevelJson = serde_json::from_str(text)?;
    l.to_world()
}

/// A world as pretty JSON.
pub fn to_json(w: &World) -> String {
    serde_json::to_string_pretty(&LevelJson::from_world(w)).expect("a level serialises")
}

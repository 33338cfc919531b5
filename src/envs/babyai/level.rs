//! Levels in and out in MiniGrid's 3-channel full encoding, as JSON: `grid[x][y] = [type, colour,
//! state]`, agent pose and direction, carried object. Also reads the `initial` block of the MiniGrid
//! trace fixtures directly, so users can bring levels dumped from Python MiniGrid.

use super::object::{Contents, Obj, ObjType, RuleSet};
use super::world::{Dir, Pos, World};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A level as written on disk.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    pub width: i32,
    pub height: i32,
    /// `grid[x][y] = [type, colour, state]` with MiniGrid's codes; `[1, 0, 0]` is an empty cell.
    pub grid: Vec<Vec<[u8; 3]>>,
    pub agent_pos: [i32; 2],
    /// 0 east, 1 south, 2 west, 3 north.
    pub agent_dir: u8,
    #[serde(default)]
    pub carrying: Option<[u8; 3]>,
    /// Truncation limit (MiniGrid's `max_steps`); absent for none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u32>,
    /// The rule set the level was made for; absent means the caller decides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rules: Option<RuleSet>,
    /// What closed boxes hold (not part of MiniGrid's encoding): `[x, y, type, colour, state]`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub box_contents: Vec<[i32; 5]>,
    /// The mission, when the level comes from one of the paper's tasks.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mission: Option<super::tasks::Mission>,
}

/// A level that could not be read: the file and the place in it.
#[derive(Debug, thiserror::Error)]
pub enum LevelError {
    #[error("{file}: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        file: String,
        line: usize,
        column: usize,
        message: String,
    },
    #[error("{file}: at `{place}`: {message}")]
    Invalid {
        file: String,
        place: String,
        message: String,
    },
}

impl Level {
    /// Reads a level file (a level object, or a trace object whose `initial` holds the level).
    pub fn load(path: &Path) -> Result<Level, LevelError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|error| LevelError::Io {
            file: file.clone(),
            error,
        })?;
        Level::from_json(&text, &file)
    }

    /// Parses a level; `file` names the source in errors.
    pub fn from_json(text: &str, file: &str) -> Result<Level, LevelError> {
        let syntax = |e: serde_json::Error| LevelError::Syntax {
            file: file.to_string(),
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        };
        let mut value: serde_json::Value = serde_json::from_str(text).map_err(syntax)?;
        // A MiniGrid trace: lift `initial` and take width/height/max_steps from the top level.
        if let Some(obj) = value.as_object()
            && let Some(initial) = obj.get("initial").and_then(|v| v.as_object())
        {
            let mut flat = initial.clone();
            for key in ["width", "height", "max_steps"] {
                if let Some(v) = obj.get(key) {
                    flat.insert(key.to_string(), v.clone());
                }
            }
            value = serde_json::Value::Object(flat);
        }
        if let Some(obj) = value.as_object_mut()
            && let Some(grid) = obj.get("grid").and_then(|g| g.as_array())
        {
            // width/height may be omitted: they follow from the grid.
            let w = grid.len();
            let h = grid
                .first()
                .and_then(|c| c.as_array())
                .map_or(0, |c| c.len());
            obj.entry("width").or_insert(w.into());
            obj.entry("height").or_insert(h.into());
        }
        let level: Level = serde_json::from_value(value).map_err(|e| LevelError::Invalid {
            file: file.to_string(),
            place: "level".into(),
            message: e.to_string(),
        })?;
        // Validate now so the error names this file.
        level.to_world(RuleSet::Abil, file)?;
        Ok(level)
    }

    pub fn to_json_pretty(&self) -> String {
        // Compact cells, one column per line: readable and diffable.
        let cols: Vec<String> = self
            .grid
            .iter()
            .map(|col| serde_json::to_string(col).unwrap_or_default())
            .collect();
        let mut head = serde_json::Map::new();
        head.insert("width".into(), self.width.into());
        head.insert("height".into(), self.height.into());
        head.insert("agent_pos".into(), serde_json::json!(self.agent_pos));
        head.insert("agent_dir".into(), self.agent_dir.into());
        head.insert("carrying".into(), serde_json::json!(self.carrying));
        if let Some(m) = self.max_steps {
            head.insert("max_steps".into(), m.into());
        }
        if let Some(r) = self.rules {
            head.insert("rules".into(), r.name().into());
        }
        if !self.box_contents.is_empty() {
            head.insert("box_contents".into(), serde_json::json!(self.box_contents));
        }
        if let Some(m) = &self.mission {
            head.insert("mission".into(), serde_json::json!(m));
        }
        let head = serde_json::to_string(&serde_json::Value::Object(head)).unwrap_or_default();
        format!(
            "{},\n  \"grid\": [\n    {}\n  ]\n}}\n",
            &head[..head.len() - 1],
            cols.join(",\n    ")
        )
    }

    /// Builds the world. `rules` applies unless the level names its own.
    pub fn to_world(&self, rules: RuleSet, file: &str) -> Result<World, LevelError> {
        let bad = |place: String, message: String| LevelError::Invalid {
            file: file.to_string(),
            place,
            message,
        };
        if self.width < 1 || self.height < 1 || self.width > 255 || self.height > 255 {
            return Err(bad(
                "width/height".into(),
                format!("size {}×{} must be within 1..=255", self.width, self.height),
            ));
        }
        if self.grid.len() != self.width as usize {
            return Err(bad(
                "grid".into(),
                format!("{} columns, but width is {}", self.grid.len(), self.width),
            ));
        }
        let mut world = World::empty(self.width, self.height, self.rules.unwrap_or(rules));
        for (x, col) in self.grid.iter().enumerate() {
            if col.len() != self.height as usize {
                return Err(bad(
                    format!("grid[{x}]"),
                    format!("{} cells, but height is {}", col.len(), self.height),
                ));
            }
            for (y, &code) in col.iter().enumerate() {
                match code[0] {
                    1 | 10 => {} // empty, or the agent's own marker in FullyObsWrapper dumps
                    0 => {
                        return Err(bad(
                            format!("grid[{x}][{y}]"),
                            "unseen cell: a level must be fully observed".into(),
                        ));
                    }
                    _ => {
                        let obj = Obj::decode(code).ok_or_else(|| {
                            bad(
                                format!("grid[{x}][{y}]"),
                                format!("invalid cell code {code:?}"),
                            )
                        })?;
                        world.put(Pos::new(x as i32, y as i32), obj);
                    }
                }
            }
        }
        for (i, bc) in self.box_contents.iter().enumerate() {
            let place = format!("box_contents[{i}]");
            let p = Pos::new(bc[0], bc[1]);
            let code = [bc[2], bc[3], bc[4]].map(|v| u8::try_from(v).unwrap_or(255));
            let inner = Obj::decode(code)
                .ok_or_else(|| bad(place.clone(), format!("invalid object code {code:?}")))?;
            let target = world.get(p).copied();
            match target {
                Some(mut bx) if bx.kind == ObjType::Box => {
                    bx.contains = Some(Contents {
                        kind: inner.kind,
                        colour: inner.colour,
                        door: inner.door,
                        id: 0,
                    });
                    world.put(p, bx);
                }
                _ => return Err(bad(place, format!("no box at ({}, {})", p.x, p.y))),
            }
        }
        let pos = Pos::new(self.agent_pos[0], self.agent_pos[1]);
        if !world.in_bounds(pos) {
            return Err(bad(
                "agent_pos".into(),
                format!(
                    "({}, {}) is outside the {}×{} grid",
                    pos.x, pos.y, self.width, self.height
                ),
            ));
        }
        if let Some(o) = world.get(pos)
            && !o.can_overlap(world.rules)
            // A key is allowed: the agent may stand on one under the authors' rules.
            && o.kind != ObjType::Key
        {
            return Err(bad(
                "agent_pos".into(),
                format!("the agent stands on a {} it cannot overlap", o.kind.name()),
            ));
        }
        if self.agent_dir > 3 {
            return Err(bad(
                "agent_dir".into(),
                format!("{} is not a direction (0 east … 3 north)", self.agent_dir),
            ));
        }
        world.agent_pos = pos;
        world.agent_dir = Dir(self.agent_dir);
        if let Some(code) = self.carrying {
            let obj = Obj::decode(code).filter(Obj::can_pickup).ok_or_else(|| {
                bad(
                    "carrying".into(),
                    format!("{code:?} is not a pickable object"),
                )
            })?;
            world.carrying = Some(obj);
        }
        world.max_steps = self.max_steps;
        world.assign_ids();
        Ok(world)
    }

    /// The level of a world as it stands (its step count is not kept).
    pub fn from_world(world: &World) -> Level {
        let mut box_contents = Vec::new();
        for (p, o) in world.grid_objects() {
            if let Some(c) = o.contains {
                let code = Obj {
                    kind: c.kind,
                    colour: c.colour,
                    door: c.door,
                    id: 0,
                    contains: None,
                }
                .encode();
                box_contents.push([p.x, p.y, code[0] as i32, code[1] as i32, code[2] as i32]);
            }
        }
        Level {
            width: world.width,
            height: world.height,
            grid: world.encode(),
            agent_pos: [world.agent_pos.x, world.agent_pos.y],
            agent_dir: world.agent_dir.0,
            carrying: world.carrying.map(|c| c.encode()),
            max_steps: world.max_steps,
            rules: Some(world.rules),
            box_contents,
            mission: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::envs::babyai::object::{Colour, DoorState};

    fn sample_world() -> World {
        let mut w = World::walled_room(5, RuleSet::Minigrid);
        w.put(Pos::new(2, 1), Obj::new(ObjType::Ball, Colour::Blue));
        w.put(Pos::new(4, 2), Obj::door(Colour::Red, DoorState::Locked));
        let mut bx = Obj::new(ObjType::Box, Colour::Yellow);
        bx.contains = Some(Contents {
            kind: ObjType::Key,
            colour: Colour::Red,
            door: DoorState::Closed,
            id: 0,
        });
        w.put(Pos::new(1, 3), bx);
        w.agent_pos = Pos::new(2, 2);
        w.agent_dir = Dir(3);
        w.carrying = Some(Obj::new(ObjType::Key, Colour::Green));
        w.max_steps = Some(50);
        w.assign_ids();
        w
    }

    #[test]
    fn a_level_saved_and_loaded_is_the_same_world() {
        let w = sample_world();
        let text = Level::from_world(&w).to_json_pretty();
        let back = Level::from_json(&text, "mem.json")
            .unwrap()
            .to_world(RuleSet::Abil, "mem.json")
            .unwrap();
        assert_eq!(back, w);
    }

    #[test]
    fn a_malformed_level_names_the_file_and_the_place() {
        let err = Level::from_json("{\"grid\": [[[2,5,0]]", "bad.json").unwrap_err();
        assert!(err.to_string().starts_with("bad.json:1:"), "{err}");
        let mut lvl = Level::from_world(&sample_world());
        lvl.grid[3][1] = [42, 0, 0];
        let text = serde_json::to_string(&lvl).unwrap();
        let err = Level::from_json(&text, "bad.json").unwrap_err().to_string();
        assert!(
            err.contains("bad.json") && err.contains("grid[3][1]"),
            "{err}"
        );
        lvl.grid[3][1] = [1, 0, 0];
        lvl.agent_pos = [9, 9];
        let text = serde_json::to_string(&lvl).unwrap();
        let err = Level::from_json(&text, "bad.json").unwrap_err().to_string();
        assert!(err.contains("agent_pos"), "{err}");
    }
}

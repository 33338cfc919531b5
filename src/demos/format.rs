//! The dataset file format, version 1. All integers little-endian.
//!
//! ```text
//! magic "ABILDEMO" · u16 version · u32 header length · header (JSON, `DatasetHeader`) · u32 count
//! count × demo:
//!   u64 seed · [u8; 4] mission · u8 success
//!   u8 width · u8 height · u8 agent x · u8 agent y · u8 agent dir · [u8; 3] carried (0,0,0 = none)
//!   u32 max_steps (0 = none)
//!   u16 n · n × [x, y, type, colour, state]       (non-empty cells, row-major)
//!   u16 m · m × [x, y, type, colour, state]       (box contents)
//!   u16 k · k × action code
//!   u8 l · l × [u16 end, u16 target, u16 acted-on, u8 terminal]   (the expert's legs)
//! u64 FNV-1a checksum of every byte before it
//! ```
//! Loading replays every demo and checks the stored success flag, so a file whose bytes decode but
//! whose demos do not replay is reported too.

use super::{Dataset, DatasetHeader, Demo};
use crate::envs::babyai::level::Level;
use crate::envs::babyai::{Action, Mission};
use std::path::Path;

pub const MAGIC: &[u8; 8] = b"ABILDEMO";
pub const FORMAT_VERSION: u16 = 1;

/// A dataset that could not be read or written, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The message carries the I/O error, so it is not also a `source` (anyhow would print it
    /// twice).
    #[error("{file}: {error}")]
    Io { file: String, error: std::io::Error },
    #[error("{file}: not an ABIL dataset (the file does not start with `ABILDEMO`)")]
    Foreign { file: String },
    #[error(
        "{file}: dataset format version {found}, but this build reads version {FORMAT_VERSION}"
    )]
    Version { file: String, found: u16 },
    #[error("{file}: truncated: ends at byte {at} while reading {what}")]
    Truncated {
        file: String,
        at: usize,
        what: String,
    },
    #[error("{file}: corrupt: {what}")]
    Corrupt { file: String, what: String },
}

fn fnv1a(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// Serialises a dataset.
pub fn encode(ds: &Dataset) -> Vec<u8> {
    let mut out = Vec::with_capacity(64 + ds.demos.len() * 200);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    let header = serde_json::to_vec(&ds.header).unwrap_or_default();
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(ds.demos.len() as u32).to_le_bytes());
    for d in &ds.demos {
        encode_demo(&mut out, d);
    }
    let sum = fnv1a(&out);
    out.extend_from_slice(&sum.to_le_bytes());
    out
}

fn encode_demo(out: &mut Vec<u8>, d: &Demo) {
    let w = &d.initial;
    out.extend_from_slice(&d.seed.to_le_bytes());
    out.extend_from_slice(&d.mission.to_bytes());
    out.push(d.success as u8);
    out.extend_from_slice(&[
        w.width as u8,
        w.height as u8,
        w.agent_pos.x as u8,
        w.agent_pos.y as u8,
        w.agent_dir.0,
    ]);
    out.extend_from_slice(&w.carrying.map_or([0, 0, 0], |c| c.encode()));
    out.extend_from_slice(&w.max_steps.unwrap_or(0).to_le_bytes());
    let cells: Vec<_> = w.grid_objects().collect();
    out.extend_from_slice(&(cells.len() as u16).to_le_bytes());
    for (p, o) in &cells {
        let [t, c, s] = o.encode();
        out.extend_from_slice(&[p.x as u8, p.y as u8, t, c, s]);
    }
    let level = Level::from_world(w);
    out.extend_from_slice(&(level.box_contents.len() as u16).to_le_bytes());
    for bc in &level.box_contents {
        out.extend_from_slice(&bc.map(|v| v as u8));
    }
    out.extend_from_slice(&(d.actions.len() as u16).to_le_bytes());
    out.extend(d.actions.iter().map(|a| a.code()));
    out.push(d.legs.len() as u8);
    for l in &d.legs {
        out.extend_from_slice(&l.end.to_le_bytes());
        out.extend_from_slice(&l.target.to_le_bytes());
        out.extend_from_slice(&l.acted_on.to_le_bytes());
        out.push(l.terminal as u8);
    }
}

/// A bounds-checked reader that names what it was reading when the bytes ran out.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    file: &'a str,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &dyn Fn() -> String) -> Result<&'a [u8], DatasetError> {
        if self.bytes.len() - self.at < n {
            return Err(DatasetError::Truncated {
                file: self.file.into(),
                at: self.bytes.len(),
                what: what(),
            });
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u8(&mut self, what: &dyn Fn() -> String) -> Result<u8, DatasetError> {
        Ok(self.take(1, what)?[0])
    }
    fn u16(&mut self, what: &dyn Fn() -> String) -> Result<u16, DatasetError> {
        Ok(u16::from_le_bytes(
            self.take(2, what)?.try_into().unwrap_or_default(),
        ))
    }
    fn u32(&mut self, what: &dyn Fn() -> String) -> Result<u32, DatasetError> {
        Ok(u32::from_le_bytes(
            self.take(4, what)?.try_into().unwrap_or_default(),
        ))
    }
    fn u64(&mut self, what: &dyn Fn() -> String) -> Result<u64, DatasetError> {
        Ok(u64::from_le_bytes(
            self.take(8, what)?.try_into().unwrap_or_default(),
        ))
    }
}

/// Parses a dataset; `file` names the source in errors.
pub fn decode(bytes: &[u8], file: &str) -> Result<Dataset, DatasetError> {
    let corrupt = |what: String| DatasetError::Corrupt {
        file: file.into(),
        what,
    };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(DatasetError::Foreign { file: file.into() });
    }
    let mut r = Reader {
        bytes,
        at: MAGIC.len(),
        file,
    };
    let version = r.u16(&|| "the format version".into())?;
    if version != FORMAT_VERSION {
        return Err(DatasetError::Version {
            file: file.into(),
            found: version,
        });
    }
    let header_len = r.u32(&|| "the header length".into())? as usize;
    let header_bytes = r.take(header_len, &|| "the header".into())?;
    let header: DatasetHeader =
        serde_json::from_slice(header_bytes).map_err(|e| corrupt(format!("header: {e}")))?;
    let count = r.u32(&|| "the demo count".into())? as usize;
    if count != header.count {
        return Err(corrupt(format!(
            "header says {} demos, body says {count}",
            header.count
        )));
    }
    // The checksum covers everything before its own 8 bytes; check it before trusting the body.
    if bytes.len() < r.at + 8 {
        return Err(DatasetError::Truncated {
            file: file.into(),
            at: bytes.len(),
            what: "demo 0".into(),
        });
    }
    let body_end = bytes.len() - 8;
    let stored = u64::from_le_bytes(bytes[body_end..].try_into().unwrap_or_default());
    let body = Reader {
        bytes: &bytes[..body_end],
        at: r.at,
        file,
    };
    let mut r = body;
    let mut demos = Vec::with_capacity(count.min(1 << 20));
    for i in 0..count {
        demos.push(decode_demo(&mut r, i, &header).map_err(|e| {
            // A short body is a truncated file unless the checksum says the bytes are just wrong.
            match e {
                DatasetError::Truncated { .. } if fnv1a(&bytes[..body_end]) != stored => corrupt(format!(
                    "checksum mismatch (demo {i} does not decode): the file is damaged or truncated"
                )),
                e => e,
            }
        })?);
    }
    if r.at != body_end {
        return Err(corrupt(format!(
            "{} unexpected bytes after demo {}",
            body_end - r.at,
            count
        )));
    }
    if fnv1a(&bytes[..body_end]) != stored {
        return Err(corrupt("checksum mismatch: the file is damaged".into()));
    }
    for (i, d) in demos.iter().enumerate() {
        if d.replayed_success() != d.success {
            return Err(corrupt(format!(
                "demo {i}: replaying its actions does not give its recorded success"
            )));
        }
    }
    Ok(Dataset { header, demos })
}

fn decode_demo(r: &mut Reader, i: usize, header: &DatasetHeader) -> Result<Demo, DatasetError> {
    let file = r.file;
    let corrupt = |what: String| DatasetError::Corrupt {
        file: file.into(),
        what: format!("demo {i}: {what}"),
    };
    let w = |what: &'static str| move || format!("demo {i} ({what})");
    let seed = r.u64(&w("seed"))?;
    let mb: [u8; 4] = r.take(4, &w("mission"))?.try_into().unwrap_or_default();
    let mission =
        Mission::from_bytes(mb).ok_or_else(|| corrupt(format!("invalid mission bytes {mb:?}")))?;
    let success = match r.u8(&w("success flag"))? {
        0 => false,
        1 => true,
        b => return Err(corrupt(format!("success flag {b}"))),
    };
    let dims = r.take(5, &w("level size and agent"))?;
    let (width, height, ax, ay, dir) = (dims[0], dims[1], dims[2], dims[3], dims[4]);
    let carried: [u8; 3] = r
        .take(3, &w("carried object"))?
        .try_into()
        .unwrap_or_default();
    let max_steps = r.u32(&w("max steps"))?;
    let n = r.u16(&w("cell count"))? as usize;
    let mut grid = vec![vec![[1u8, 0, 0]; height as usize]; width as usize];
    for k in 0..n {
        let c = r.take(5, &w("cells"))?;
        let (x, y) = (c[0] as usize, c[1] as usize);
        if x >= width as usize || y >= height as usize {
            return Err(corrupt(format!(
                "cell {k} at ({x}, {y}) outside the {width}×{height} grid"
            )));
        }
        grid[x][y] = [c[2], c[3], c[4]];
    }
    let m = r.u16(&w("box contents count"))? as usize;
    let mut box_contents = Vec::with_capacity(m);
    for _ in 0..m {
        let c = r.take(5, &w("box contents"))?;
        box_contents.push([c[0], c[1], c[2], c[3], c[4]].map(i32::from));
    }
    let k = r.u16(&w("action count"))? as usize;
    let codes = r.take(k, &w("actions"))?;
    let actions = codes
        .iter()
        .map(|&c| Action::from_code(c).ok_or_else(|| corrupt(format!("invalid action code {c}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let n_legs = r.u8(&w("leg count"))? as usize;
    let mut legs = Vec::with_capacity(n_legs);
    for _ in 0..n_legs {
        let end = r.u16(&w("legs"))?;
        let target = r.u16(&w("legs"))?;
        let acted_on = r.u16(&w("legs"))?;
        let terminal = r.u8(&w("legs"))? != 0;
        if end as usize > actions.len() {
            return Err(corrupt(format!(
                "a leg ends at step {end} of {}",
                actions.len()
            )));
        }
        legs.push(super::LegTruth {
            end,
            target,
            acted_on,
            terminal,
        });
    }
    let level = Level {
        width: width as i32,
        height: height as i32,
        grid,
        agent_pos: [ax as i32, ay as i32],
        agent_dir: dir,
        carrying: (carried != [0, 0, 0]).then_some(carried),
        max_steps: (max_steps != 0).then_some(max_steps),
        rules: Some(header.rules),
        box_contents,
        mission: None,
    };
    let initial = level
        .to_world(header.rules, file)
        .map_err(|e| corrupt(format!("invalid level: {e}")))?;
    Ok(Demo {
        task: header.task,
        variant: header.variant,
        seed,
        mission,
        initial,
        actions,
        success,
        legs,
    })
}

impl Dataset {
    /// Writes the dataset atomically (temp file + rename).
    pub fn save(&self, path: &Path) -> Result<(), DatasetError> {
        crate::fsio::write_atomic(path, &encode(self)).map_err(|error| DatasetError::Io {
            file: path.display().to_string(),
            error,
        })
    }
    /// Reads and fully validates a dataset.
    pub fn load(path: &Path) -> Result<Dataset, DatasetError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|error| DatasetError::Io {
            file: file.clone(),
            error,
        })?;
        decode(&bytes, &file)
    }
    pub fn to_bytes(&self) -> Vec<u8> {
        encode(self)
    }
    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Dataset, DatasetError> {
        decode(bytes, file)
    }
}

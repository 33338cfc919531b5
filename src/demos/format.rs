//! The dataset file format, version 1. All integers little-endian.
//!
//! ```text
//! magic "ABILDEMO" · u16 version · u32 header length · header (JSON, `DatasetHeader`) · u32 count
//! count × demo:
//!   u64 seed · mission (the domain's encoding; BabyAI: [u8; 4]) · u8 success
//!   initial world (the domain's encoding: `Domain::encode_world`)
//!   u16 k · k × action (`Domain::encode_action`: its code, then any arguments)
//!   u8 l · l × [u16 end, u16 target, u16 acted-on, u8 terminal]   (the expert's legs)
//! u64 FNV-1a checksum of every byte before it
//! ```
//! Loading replays every demo and checks the stored success flag, so a file whose bytes decode but
//! whose demos do not replay is reported too.

use super::{Dataset, DatasetHeader, Demo, LegTruth};
use crate::domain::Domain;
use crate::domain::codec::{CodecError, Reader};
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
pub fn encode<D: Domain>(ds: &Dataset<D>) -> Vec<u8> {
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

fn encode_demo<D: Domain>(out: &mut Vec<u8>, d: &Demo<D>) {
    out.extend_from_slice(&d.seed.to_le_bytes());
    D::encode_mission(&d.mission, out);
    out.push(d.success as u8);
    D::encode_world(&d.initial, out);
    out.extend_from_slice(&(d.actions.len() as u16).to_le_bytes());
    for &a in &d.actions {
        D::encode_action(a, out);
    }
    out.push(d.legs.len() as u8);
    for l in &d.legs {
        out.extend_from_slice(&l.end.to_le_bytes());
        out.extend_from_slice(&l.target.to_le_bytes());
        out.extend_from_slice(&l.acted_on.to_le_bytes());
        out.push(l.terminal as u8);
    }
}

/// A codec error in `file`, with `prefix` (`demo 3: `) before a corrupt one's message.
fn in_file<'a>(file: &'a str, prefix: &'a str) -> impl Fn(CodecError) -> DatasetError + 'a {
    move |e| match e {
        CodecError::Truncated { at, what } => DatasetError::Truncated {
            file: file.into(),
            at,
            what,
        },
        CodecError::Corrupt(what) => DatasetError::Corrupt {
            file: file.into(),
            what: format!("{prefix}{what}"),
        },
    }
}

/// Parses a dataset; `file` names the source in errors.
pub fn decode<D: Domain>(bytes: &[u8], file: &str) -> Result<Dataset<D>, DatasetError> {
    let corrupt = |what: String| DatasetError::Corrupt {
        file: file.into(),
        what,
    };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(DatasetError::Foreign { file: file.into() });
    }
    let mut r = Reader::new(bytes, MAGIC.len());
    let err = in_file(file, "");
    let version = r.u16(&|| "the format version".into()).map_err(&err)?;
    if version != FORMAT_VERSION {
        return Err(DatasetError::Version {
            file: file.into(),
            found: version,
        });
    }
    let header_len = r.u32(&|| "the header length".into()).map_err(&err)? as usize;
    let header_bytes = r.take(header_len, &|| "the header".into()).map_err(&err)?;
    let header: DatasetHeader<D> =
        serde_json::from_slice(header_bytes).map_err(|e| corrupt(format!("header: {e}")))?;
    if header.domain != D::NAME {
        return Err(corrupt(format!(
            "a dataset of domain `{}`, read as domain `{}`",
            header.domain,
            D::NAME
        )));
    }
    let count = r.u32(&|| "the demo count".into()).map_err(&err)? as usize;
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
    let mut r = Reader::new(&bytes[..body_end], r.at);
    let mut demos = Vec::with_capacity(count.min(1 << 20));
    for i in 0..count {
        demos.push(decode_demo(&mut r, i, &header, file).map_err(|e| {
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

fn decode_demo<D: Domain>(
    r: &mut Reader,
    i: usize,
    header: &DatasetHeader<D>,
    file: &str,
) -> Result<Demo<D>, DatasetError> {
    let prefix = format!("demo {i}: ");
    let err = in_file(file, &prefix);
    let corrupt = |what: String| DatasetError::Corrupt {
        file: file.into(),
        what: format!("demo {i}: {what}"),
    };
    let label = |what: &str| format!("demo {i} ({what})");
    let w = |what: &'static str| move || format!("demo {i} ({what})");
    let seed = r.u64(&w("seed")).map_err(&err)?;
    let mission = D::decode_mission(r, &label).map_err(&err)?;
    let success = match r.u8(&w("success flag")).map_err(&err)? {
        0 => false,
        1 => true,
        b => return Err(corrupt(format!("success flag {b}"))),
    };
    let initial = D::decode_world(r, header.rules, &label).map_err(&err)?;
    let k = r.u16(&w("action count")).map_err(&err)? as usize;
    let mut actions = Vec::with_capacity(k);
    for _ in 0..k {
        actions.push(D::decode_action(r, &label).map_err(&err)?);
    }
    let n_legs = r.u8(&w("leg count")).map_err(&err)? as usize;
    let mut legs = Vec::with_capacity(n_legs);
    for _ in 0..n_legs {
        let end = r.u16(&w("legs")).map_err(&err)?;
        let target = r.u16(&w("legs")).map_err(&err)?;
        let acted_on = r.u16(&w("legs")).map_err(&err)?;
        let terminal = r.u8(&w("legs")).map_err(&err)? != 0;
        if end as usize > actions.len() {
            return Err(corrupt(format!(
                "a leg ends at step {end} of {}",
                actions.len()
            )));
        }
        legs.push(LegTruth {
            end,
            target,
            acted_on,
            terminal,
        });
    }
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

impl<D: Domain> Dataset<D> {
    /// Writes the dataset atomically (temp file + rename).
    pub fn save(&self, path: &Path) -> Result<(), DatasetError> {
        crate::fsio::write_atomic(path, &encode(self)).map_err(|error| DatasetError::Io {
            file: path.display().to_string(),
            error,
        })
    }
    /// Reads and fully validates a dataset.
    pub fn load(path: &Path) -> Result<Dataset<D>, DatasetError> {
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
    pub fn from_bytes(bytes: &[u8], file: &str) -> Result<Dataset<D>, DatasetError> {
        decode(bytes, file)
    }
}

//! The perception read out as tables: which predicates the network outputs (`Heads`), its
//! probabilities per object code and per pair of poses (`Tables`), forced imperfect grounding
//! (`ReadingNoise`), and the tables as a `Perception` of a trajectory. What abduction and the
//! policies consult at run time; training lives in `learn::perception`. Everything reads the
//! domain's neutral `Scene`: an object's code is its discrete parts, the pairwise head reads two
//! poses.

use crate::abduce::Perception;
use crate::demos::DemoTrajectory;
use crate::domain::{Domain, Scene, SceneObject};
use crate::kb::KnowledgeBase;
use crate::nn::perception::{CodeLayout, PerceptionNet};
use crate::nn::{MlpWeights, matrix, to_vec};
use burn::prelude::*;
use burn::tensor::activation::sigmoid;

/// Two-dimensional poses on integer cells −1 (carried) … `MAX_COORD` are read from a table of
/// every pair (a gridworld's); any other pose through the pairwise network itself.
const MAX_COORD: i32 = 15;
const SIDE: usize = (MAX_COORD + 2) as usize;

/// Which domain predicates the network outputs.
#[derive(Clone, Debug)]
pub struct Heads {
    /// Domain index of each unary column.
    pub unary: Vec<u16>,
    /// Which parts of the object's code each unary column reads.
    pub reads: Vec<Vec<bool>>,
    /// How object parts make codes (from the domain's scene spec).
    pub layout: CodeLayout,
    pub nextto: Option<u16>,
    /// Width of an object's pose (the pairwise head reads two).
    pub pose_dim: usize,
}

/// Why a KB's learned predicates do not make a perception network.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum HeadsError {
    #[error("the KB's domain has no predicate `{0}`")]
    UnknownPredicate(String),
    #[error(
        "learned binary predicates `{0}` and `{1}`: one learned binary predicate (the pairwise \
         head) is supported"
    )]
    TwoBinary(String, String),
    #[error("learned predicates of arity {0} are not supported (`{1}`)")]
    Arity(usize, String),
}

impl Heads {
    /// The learned predicates the KB declares.
    pub fn of(kb: &KnowledgeBase) -> Result<Heads, HeadsError> {
        let domain = &kb.spec;
        let mut unary = Vec::new();
        let mut reads = Vec::new();
        let n_parts = domain.scene.part_values.len();
        let mut nextto: Option<(u16, &str)> = None;
        for p in &kb.predicates {
            if p.kind != crate::domain::PredicateKind::Learned {
                continue;
            }
            let (i, spec) = domain
                .predicate(&p.name)
                .ok_or_else(|| HeadsError::UnknownPredicate(p.name.clone()))?;
            match p.arity {
                1 => {
                    unary.push(i as u16);
                    reads.push((0..n_parts).map(|k| spec.reads_part(k)).collect());
                }
                2 => {
                    if let Some((_, first)) = nextto {
                        return Err(HeadsError::TwoBinary(first.to_string(), p.name.clone()));
                    }
                    nextto = Some((i as u16, p.name.as_str()));
                }
                a => return Err(HeadsError::Arity(a, p.name.clone())),
            }
        }
        let nextto = nextto.map(|(i, _)| i);
        Ok(Heads {
            unary,
            reads,
            layout: CodeLayout::of(&domain.scene.part_values),
            nextto,
            pose_dim: domain.scene.pose_dim,
        })
    }
}

/// The network read out as tables: what abduction and policies consult.
#[derive(Clone, Debug)]
pub struct Tables {
    pub heads: Heads,
    /// `[codes × unary]` probabilities (`heads.layout` numbers the codes).
    pub unary: Vec<f32>,
    /// Probabilities over `(x1, y1, x2, y2)`, each in −1..=MAX_COORD (2-D poses; else empty).
    pub nextto: Vec<f32>,
    /// The pairwise network, for poses off that grid.
    pub pair: MlpWeights,
    /// Forced imperfect grounding per reading, if any (the imperfect-grounding study).
    pub noise: Option<ReadingNoise>,
    /// Where the perception reads each object's image crop (`abil table --perception crops`):
    /// its heads' readings replace the code table's for those predicates.
    pub crops: Option<CropReader>,
}

/// A crop perception read out for abduction and acting: the net's plain weights and, per crop
/// already read, its probabilities (an object keeps its crop while it stays put, and the
/// policies ask about the same objects many times a step). Shared by clones, so every thread's
/// policy reads through one cache; the readings are a pure function of the crop.
#[derive(Clone)]
pub struct CropReader {
    pub weights: std::sync::Arc<crate::nn::crops::CropWeights>,
    /// The domain predicate of each logit.
    pub heads: Vec<u16>,
    cache: std::sync::Arc<std::sync::Mutex<CropCache>>,
}

/// Readings by crop: the crops asked about last (found by their buffer's address, then
/// compared byte for byte, so a reused address never reads another crop's values), then every
/// crop read so far by a hash of its bytes.
#[derive(Default)]
struct CropCache {
    recent: std::collections::VecDeque<(usize, Vec<u8>, std::sync::Arc<[f32]>)>,
    by_hash: crate::abduce::FxMap<u64, std::sync::Arc<[f32]>>,
}

/// Crops a reader keeps before it starts its cache again, and those it finds by address.
const CROP_CACHE: usize = 1 << 18;
const RECENT_CROPS: usize = 64;

impl std::fmt::Debug for CropReader {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CropReader")
            .field("heads", &self.heads)
            .finish_non_exhaustive()
    }
}

/// A hash of a crop's bytes, eight at a time in four independent lanes.
fn crop_hash(bytes: &[u8]) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let mut lanes = [0u64, 1, 2, 3];
    let mut words = bytes.chunks_exact(8);
    for (i, w) in words.by_ref().enumerate() {
        let l = &mut lanes[i & 3];
        *l =
            (l.rotate_left(5) ^ u64::from_le_bytes(w.try_into().unwrap_or([0; 8]))).wrapping_mul(K);
    }
    let mut h = bytes.len() as u64;
    for (i, &b) in words.remainder().iter().enumerate() {
        h ^= (b as u64) << (8 * i);
    }
    for l in lanes {
        h = (h.rotate_left(5) ^ l).wrapping_mul(K);
    }
    h
}

impl CropReader {
    /// The reader of a crop net for crops of `side` pixels, whose logits are `heads`.
    pub fn of(net: &crate::nn::crops::CropNet, heads: &[u16], side: usize) -> CropReader {
        CropReader {
            weights: std::sync::Arc::new(net.weights(side)),
            heads: heads.to_vec(),
            cache: Default::default(),
        }
    }

    /// P(the head's predicate) of the object whose crop is `rgba`.
    pub fn prob(&self, rgba: &[u8], head: usize) -> f32 {
        let addr = rgba.as_ptr() as usize;
        let lock = || self.cache.lock().unwrap_or_else(|e| e.into_inner());
        {
            let c = lock();
            if let Some((_, _, v)) = c
                .recent
                .iter()
                .find(|(a, bytes, _)| *a == addr && bytes[..] == *rgba)
            {
                return v[head];
            }
        }
        let key = crop_hash(rgba);
        let known = lock().by_hash.get(&key).cloned();
        let p = known.unwrap_or_else(|| {
            self.weights
                .logits(rgba)
                .iter()
                .map(|&z| 1.0 / (1.0 + (-z).exp()))
                .collect()
        });
        let v = p[head];
        let mut c = lock();
        if c.by_hash.len() >= CROP_CACHE {
            c.by_hash.clear();
        }
        c.by_hash.insert(key, p.clone());
        if c.recent.len() >= RECENT_CROPS {
            c.recent.pop_back();
        }
        c.recent.push_front((addr, rgba.to_vec(), p));
        v
    }
}

/// Forced imperfect grounding per reading (the paper's Table 5): every learned atom read in a
/// state is put on the other side of 0.5 (`p` becomes `1 − p`) with probability `flip`,
/// independently per state and atom. The draw is a hash of the seed, the whole state and the
/// atom, so the same state always reads the same and a run is deterministic.
#[derive(Clone, Copy, Debug)]
pub struct ReadingNoise {
    pub flip: f64,
    pub seed: u64,
}

impl ReadingNoise {
    /// Whether the reading of `pred(objs)` in `state` (`scene` its scene) is flipped.
    fn flips<D: Domain>(&self, state: &D::State, scene: &Scene, pred: u16, objs: &[usize]) -> bool {
        use crate::domain::mix;
        let mut h = D::noise_hash(mix(self.seed, 0x006e_6f69_7365), state);
        h = mix(h, pred as u64);
        for &o in objs {
            h = mix(h, scene.objects.get(o).map_or(u64::MAX, |f| f.id as u64));
        }
        ((h >> 11) as f64 / (1u64 << 53) as f64) < self.flip
    }
}

/// The pairwise head on every pair of grid cells, `[pose_index]`.
fn pose_grid(net: &PerceptionNet, device: &Device) -> Vec<f32> {
    let mut poses = Vec::with_capacity(SIDE.pow(4) * 4);
    for x1 in -1..=MAX_COORD {
        for y1 in -1..=MAX_COORD {
            for x2 in -1..=MAX_COORD {
                for y2 in -1..=MAX_COORD {
                    poses.extend_from_slice(&[x1 as f32, y1 as f32, x2 as f32, y2 as f32]);
                }
            }
        }
    }
    let n = SIDE.pow(4);
    let mut nextto = to_vec(sigmoid(net.nextto_logits(matrix(poses, n, 4, device))));
    // nextto(p, p) is false by definition (the authors AND it with ¬equal).
    for x in -1..=MAX_COORD {
        for y in -1..=MAX_COORD {
            if let Some(i) = pose_index([x, y], [x, y]) {
                nextto[i] = 0.0;
            }
        }
    }
    nextto
}

/// The grid cell of a pose, when it is one.
fn cell(pose: &[f32]) -> Option<[i32; 2]> {
    let c =
        |v: f32| (v.fract() == 0.0 && (-1.0..=MAX_COORD as f32).contains(&v)).then_some(v as i32);
    match pose {
        [x, y] => Some([c(*x)?, c(*y)?]),
        _ => None,
    }
}

fn pose_index(a: [i32; 2], b: [i32; 2]) -> Option<usize> {
    let c = |v: i32| (-1..=MAX_COORD).contains(&v).then_some((v + 1) as usize);
    Some(((c(a[0])? * SIDE + c(a[1])?) * SIDE + c(b[0])?) * SIDE + c(b[1])?)
}

impl Tables {
    pub fn of(net: &PerceptionNet, heads: &Heads, device: &Device) -> Tables {
        let net = &net.clone().to_device(device);
        let codes = Tensor::<1, Int>::from_data(
            TensorData::new(
                (0..heads.layout.n_codes() as i64).collect::<Vec<_>>(),
                [heads.layout.n_codes()],
            ),
            device,
        );
        let unary = to_vec(sigmoid(net.unary_logits(
            codes,
            &heads.reads,
            &heads.layout,
        )));
        // The grid only where there is a pairwise head and 2-D poses to read it with.
        let nextto = if heads.nextto.is_some() && heads.pose_dim == 2 {
            pose_grid(net, device)
        } else {
            Vec::new()
        };
        Tables {
            heads: heads.clone(),
            unary,
            nextto,
            pair: net.nextto_weights(),
            noise: None,
            crops: None,
        }
    }

    fn column(&self, pred: u16) -> Option<usize> {
        self.heads.unary.iter().position(|&p| p == pred)
    }

    /// P(pred(objects)) in `state` (`scene` its scene; `objs` slots in it), after the forced
    /// reading noise if there is one.
    pub fn prob<D: Domain>(
        &self,
        state: &D::State,
        scene: &Scene,
        pred: u16,
        objs: &[usize],
    ) -> f32 {
        let p = self.clean_prob(scene, pred, objs);
        match self.noise {
            Some(n) if self.is_learned(pred) && n.flips::<D>(state, scene, pred, objs) => 1.0 - p,
            _ => p,
        }
    }

    fn is_learned(&self, pred: u16) -> bool {
        self.column(pred).is_some() || Some(pred) == self.heads.nextto
    }

    /// P(pred(objects)) in scene `s` as the network reads it.
    fn clean_prob(&self, s: &Scene, pred: u16, objs: &[usize]) -> f32 {
        if let Some(r) = &self.crops
            && let Some(h) = r.heads.iter().position(|&p| p == pred)
            && let [o] = objs
            && let Some(crop) = s.objects.get(*o).and_then(|o| o.crop.as_ref())
        {
            return r.prob(&crop.pixels, h);
        }
        if let Some(c) = self.column(pred) {
            return objs
                .first()
                .and_then(|&o| s.objects.get(o))
                .map_or(0.0, |o| {
                    self.unary[self.code(o) * self.heads.unary.len() + c]
                });
        }
        if Some(pred) == self.heads.nextto
            && let (Some(a), Some(b)) = (
                objs.first().and_then(|&o| s.objects.get(o)),
                objs.get(1).and_then(|&o| s.objects.get(o)),
            )
        {
            return self.pair_prob(&a.pose, &b.pose);
        }
        0.5
    }

    /// An object's row of the unary table.
    pub fn code(&self, o: &SceneObject) -> usize {
        self.heads.layout.index(o.parts.iter().map(|&p| p as usize))
    }

    /// P(nextto) of two poses: false for one pose with itself (the authors AND it with ¬equal).
    pub fn pair_prob(&self, a: &[f32], b: &[f32]) -> f32 {
        if a == b {
            return 0.0;
        }
        if let (Some(a), Some(b), false) = (cell(a), cell(b), self.nextto.is_empty()) {
            return pose_index(a, b).map_or(0.0, |i| self.nextto[i]);
        }
        let x: Vec<f32> = a.iter().chain(b).copied().collect();
        let z = self.pair.forward(&x)[0];
        1.0 / (1.0 + (-z).exp())
    }
}

/// The tables as a `Perception` of one trajectory (arguments are object ids).
pub struct TablePerception<'a, 'd, D: Domain> {
    pub tables: &'a Tables,
    pub traj: &'a DemoTrajectory<'d, D>,
}

impl<D: Domain> Perception for TablePerception<'_, '_, D> {
    fn prob(&self, t: usize, pred: u16, args: &[usize]) -> f32 {
        let slots: Vec<usize> = args
            .iter()
            .map(|&id| self.traj.slot_of(t, id).unwrap_or(usize::MAX))
            .collect();
        self.tables
            .prob::<D>(&self.traj.states[t], &self.traj.scenes[t], pred, &slots)
    }
}

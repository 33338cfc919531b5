//! The four behaviour networks of `nn::policy`, laid out over their parameters in burn's order,
//! with the cross-entropy loss and its gradients for a batch.

use super::Params;
use super::layers::{Cursor, Embedding, Linear, Nlm, NlmCache};
use super::transformer::{DecCache, DecoderLayer, EncCache, EncoderLayer};
use crate::nn::policy::{BehaviourNetConfig, DT_MODEL};

/// Which network.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NetKind {
    /// `BcNet`: the BC baseline.
    Bc,
    /// `ModuleNet`: an ABIL-BC module.
    Module,
    /// `DtNet`: the DT baseline.
    Dt,
    /// `ModuleDtNet`: an ABIL-DT module.
    ModuleDt,
}

/// One batch, as flat rows: `windows` windows of `t` states each (window-major, oldest first),
/// `rows = windows · t` states.
#[derive(Clone, Debug, Default)]
pub struct Batch {
    pub windows: usize,
    pub t: usize,
    /// `[rows, agent_dim]`.
    pub robot: Vec<f32>,
    /// `[rows, n, item_dim]`: each state's objects (padded by repeating one).
    pub items: Vec<f32>,
    pub n: usize,
    /// `[rows, k, item_dim]`: the bound objects (the modules').
    pub bound: Vec<f32>,
    pub k: usize,
    /// `[rows, goal_width]` goal tokens (the baselines').
    pub goal: Vec<usize>,
    pub goal_width: usize,
    /// `[windows, t]` decoder tokens (0 = START, `a + 1`).
    pub prev: Vec<usize>,
    /// `[windows]` the action to imitate at each window's last step.
    pub target: Vec<usize>,
}

impl Batch {
    pub fn rows(&self) -> usize {
        self.windows * self.t
    }
}

/// The Decision-Transformer head of `nn::policy::DtHead`.
#[derive(Clone, Copy, Debug)]
struct DtHead {
    encoder: EncoderLayer,
    decoder: DecoderLayer,
    tokens: Embedding,
    out: Linear,
}

impl DtHead {
    fn take(c: &mut Cursor, n_actions: usize) -> DtHead {
        DtHead {
            encoder: EncoderLayer::take(c, DT_MODEL, 64),
            decoder: DecoderLayer::take(c, DT_MODEL, 64),
            tokens: Embedding::take(c, n_actions + 1, DT_MODEL),
            out: Linear::take(c, DT_MODEL, n_actions),
        }
    }
}

#[derive(Clone, Copy, Debug)]
#[allow(clippy::large_enum_variant)] // one per network, copied never
enum Layout {
    Bc {
        tokens: Embedding,
        nlm: Nlm,
        head: Linear,
    },
    Module {
        scene: Nlm,
        objects: Nlm,
        head: Linear,
    },
    Dt {
        tokens: Embedding,
        nlm: Nlm,
        dt: DtHead,
    },
    ModuleDt {
        scene: Nlm,
        objects: Nlm,
        dt: DtHead,
    },
}

/// Width of a goal token's embedding (`nn::policy`'s).
const TOKEN_DIM: usize = 32;

/// A behaviour network over flat parameters.
#[derive(Clone, Debug)]
pub struct FusedNet {
    layout: Layout,
    agent_dim: usize,
}

/// Scratch the forward pass fills and the backward pass reads.
#[derive(Default)]
pub struct Caches {
    g: Vec<f32>,
    a: NlmCache,
    b: NlmCache,
    states: Vec<f32>,
    target: Vec<f32>,
    enc: EncCache,
    dec: DecCache,
    last: Vec<f32>,
    logits: Vec<f32>,
}

impl Caches {
    /// What the last forward pass gave.
    pub fn logits(&self) -> &[f32] {
        &self.logits
    }
}

impl FusedNet {
    /// The network `kind` of config `c` over parameters of these shapes (those of the burn module
    /// `c` builds, in its visiting order); `None` if they do not match.
    pub fn new(kind: NetKind, c: &BehaviourNetConfig, shapes: &[Vec<usize>]) -> Option<FusedNet> {
        let mut cur = Cursor::new(shapes);
        let g0 = c.agent_dim + c.goal_tokens * TOKEN_DIM;
        let layout = match kind {
            NetKind::Bc => Layout::Bc {
                tokens: Embedding::take(&mut cur, c.n_tokens + 1, TOKEN_DIM),
                nlm: Nlm::take(&mut cur, (g0, c.item_dim), (128, 64), 256),
                head: Linear::take(&mut cur, 128, c.n_actions),
            },
            NetKind::Module => Layout::Module {
                scene: Nlm::take(&mut cur, (c.agent_dim, c.item_dim), (96, 64), 256),
                objects: Nlm::take(&mut cur, (c.agent_dim, c.item_dim), (32, 32), 128),
                head: Linear::take(&mut cur, 128, c.n_actions),
            },
            NetKind::Dt => Layout::Dt {
                tokens: Embedding::take(&mut cur, c.n_tokens + 1, TOKEN_DIM),
                nlm: Nlm::take(&mut cur, (g0, c.item_dim), (DT_MODEL, 64), 256),
                dt: DtHead::take(&mut cur, c.n_actions),
            },
            NetKind::ModuleDt => Layout::ModuleDt {
                scene: Nlm::take(&mut cur, (c.agent_dim, c.item_dim), (96, 64), 256),
                objects: Nlm::take(&mut cur, (c.agent_dim, c.item_dim), (32, 32), 128),
                dt: DtHead::take(&mut cur, c.n_actions),
            },
        };
        if !cur.matched() {
            return None;
        }
        Some(FusedNet {
            layout,
            agent_dim: c.agent_dim,
        })
    }

    /// The baselines' global vector: the robot, then each goal token's embedding.
    fn goal_rows(&self, p: &Params, tokens: &Embedding, b: &Batch, out: &mut Vec<f32>) {
        out.clear();
        for r in 0..b.rows() {
            out.extend_from_slice(&b.robot[r * self.agent_dim..(r + 1) * self.agent_dim]);
            for j in 0..b.goal_width {
                out.extend_from_slice(tokens.row(p, b.goal[r * b.goal_width + j]));
            }
        }
    }

    /// The state encodings `[rows, width]` into `c.states`.
    fn encode(&self, p: &Params, b: &Batch, c: &mut Caches) {
        let rows = b.rows();
        match &self.layout {
            Layout::Bc { tokens, nlm, .. } | Layout::Dt { tokens, nlm, .. } => {
                let mut g = std::mem::take(&mut c.g);
                self.goal_rows(p, tokens, b, &mut g);
                nlm.forward(p, &g, &b.items, (rows, b.n), &mut c.a);
                c.g = g;
                c.states.clone_from(&c.a.out);
            }
            Layout::Module { scene, objects, .. } | Layout::ModuleDt { scene, objects, .. } => {
                scene.forward(p, &b.robot, &b.items, (rows, b.n), &mut c.a);
                objects.forward(p, &b.robot, &b.bound, (rows, b.k), &mut c.b);
                let (ws, wo) = (scene.o0, objects.o0);
                c.states.clear();
                for r in 0..rows {
                    c.states.extend_from_slice(&c.a.out[r * ws..(r + 1) * ws]);
                    c.states.extend_from_slice(&c.b.out[r * wo..(r + 1) * wo]);
                }
            }
        }
    }

    /// Back through the state encoders from `dstates: [rows, width]`.
    fn encode_back(&self, (p, g): (&Params, &mut Params), b: &Batch, c: &Caches, dstates: &[f32]) {
        let rows = b.rows();
        match &self.layout {
            Layout::Bc { tokens, nlm, .. } | Layout::Dt { tokens, nlm, .. } => {
                let dg = nlm
                    .backward((p, g), &c.a, &c.g, &b.items, dstates, true)
                    .unwrap_or_default();
                let d0 = self.agent_dim + b.goal_width * TOKEN_DIM;
                for r in 0..rows {
                    for j in 0..b.goal_width {
                        let at = r * d0 + self.agent_dim + j * TOKEN_DIM;
                        tokens.add_grad(g, b.goal[r * b.goal_width + j], &dg[at..at + TOKEN_DIM]);
                    }
                }
            }
            Layout::Module { scene, objects, .. } | Layout::ModuleDt { scene, objects, .. } => {
                let (ws, wo) = (scene.o0, objects.o0);
                let mut ds = Vec::with_capacity(rows * ws);
                let mut dob = Vec::with_capacity(rows * wo);
                for r in 0..rows {
                    ds.extend_from_slice(&dstates[r * (ws + wo)..r * (ws + wo) + ws]);
                    dob.extend_from_slice(&dstates[r * (ws + wo) + ws..(r + 1) * (ws + wo)]);
                }
                scene.backward((p, g), &c.a, &b.robot, &b.items, &ds, false);
                objects.backward((p, g), &c.b, &b.robot, &b.bound, &dob, false);
            }
        }
    }

    /// The logits `[windows, n_actions]` into `c.logits`.
    pub fn forward(&self, p: &Params, b: &Batch, c: &mut Caches) {
        self.encode(p, b, c);
        match &self.layout {
            Layout::Bc { head, .. } | Layout::Module { head, .. } => {
                head.forward(p, &c.states, b.rows(), &mut c.logits);
            }
            Layout::Dt { dt, .. } | Layout::ModuleDt { dt, .. } => {
                let (w, t) = (b.windows, b.t);
                dt.encoder.forward(p, &c.states, (w, t), &mut c.enc);
                c.target.clear();
                for &tok in &b.prev {
                    c.target.extend_from_slice(dt.tokens.row(p, tok));
                }
                dt.decoder
                    .forward(p, &c.target, &c.enc.n2.out, (w, t), &mut c.dec);
                c.last.clear();
                for e in 0..w {
                    let at = (e * t + t - 1) * DT_MODEL;
                    c.last.extend_from_slice(&c.dec.n3.out[at..at + DT_MODEL]);
                }
                dt.out.forward(p, &c.last, w, &mut c.logits);
            }
        }
    }

    /// Mean cross-entropy of the batch's targets; adds its gradients to `g` (zero it first).
    pub fn loss_and_grads(&self, p: &Params, g: &mut Params, b: &Batch, c: &mut Caches) -> f32 {
        self.forward(p, b, c);
        let w = b.windows;
        let a = c.logits.len() / w.max(1);
        let mut dlogits = vec![0.0; w * a];
        let mut loss = 0.0;
        for e in 0..w {
            let z = &c.logits[e * a..(e + 1) * a];
            let m = z.iter().copied().fold(f32::MIN, f32::max);
            let s: f32 = z.iter().map(|&v| (v - m).exp()).sum();
            let lse = m + s.ln();
            let y = b.target[e];
            loss += lse - z[y];
            for j in 0..a {
                dlogits[e * a + j] = ((z[j] - lse).exp() - (j == y) as u8 as f32) / w as f32;
            }
        }
        let loss = loss / w.max(1) as f32;
        match &self.layout {
            Layout::Bc { head, .. } | Layout::Module { head, .. } => {
                let mut dstates = Vec::new();
                head.backward((p, g), &c.states, &dlogits, w, Some((&mut dstates, false)));
                self.encode_back((p, g), b, c, &dstates);
            }
            Layout::Dt { dt, .. } | Layout::ModuleDt { dt, .. } => {
                let t = b.t;
                let mut dlast = Vec::new();
                dt.out
                    .backward((p, g), &c.last, &dlogits, w, Some((&mut dlast, false)));
                let mut dy = vec![0.0; w * t * DT_MODEL];
                for e in 0..w {
                    let at = (e * t + t - 1) * DT_MODEL;
                    dy[at..at + DT_MODEL].copy_from_slice(&dlast[e * DT_MODEL..(e + 1) * DT_MODEL]);
                }
                let (dtarget, dmem) =
                    dt.decoder
                        .backward((p, g), &c.dec, &c.target, &c.enc.n2.out, &dy);
                for (i, &tok) in b.prev.iter().enumerate() {
                    dt.tokens
                        .add_grad(g, tok, &dtarget[i * DT_MODEL..(i + 1) * DT_MODEL]);
                }
                let dstates = dt.encoder.backward((p, g), &c.enc, &c.states, &dmem);
                self.encode_back((p, g), b, c, &dstates);
            }
        }
        loss
    }
}

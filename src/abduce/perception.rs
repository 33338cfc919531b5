//! What abduction is told about learned atoms: a probability per ground atom per step. Real
//! perception (trained networks) arrives with the learning code; the synthetic ones here are for
//! testing abduction itself: the env's truth, the truth with atoms pushed to the wrong side at a
//! given rate, or no information at all.

use crate::domain::Trajectory;

/// Probabilities of learned ground atoms.
pub trait Perception {
    /// P(`pred(args)` holds at step `t`), for a learned domain predicate.
    fn prob(&self, t: usize, pred: u16, args: &[usize]) -> f32;
}

/// A synthetic perception, as `abil abduce --perception` names it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Synthetic {
    /// The env's ground truth, as 0 or 1.
    Oracle,
    /// Each atom at each step independently lands on the wrong side of 0.5 with this probability
    /// (confidence uniform in 0.55–0.95 on whichever side).
    Noisy(f32),
    /// 0.5 everywhere.
    Uniform,
}

impl std::str::FromStr for Synthetic {
    type Err = String;
    fn from_str(s: &str) -> Result<Synthetic, String> {
        match s {
            "oracle" => Ok(Synthetic::Oracle),
            "uniform" => Ok(Synthetic::Uniform),
            _ => {
                let p = s
                    .strip_prefix("noisy:")
                    .and_then(|p| p.parse::<f32>().ok())
                    .filter(|p| (0.0..=1.0).contains(p))
                    .ok_or_else(|| format!("unknown perception `{s}` (oracle, uniform, or noisy:P with P in [0, 1])"))?;
                Ok(Synthetic::Noisy(p))
            }
        }
    }
}

impl std::fmt::Display for Synthetic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Synthetic::Oracle => write!(f, "oracle"),
            Synthetic::Uniform => write!(f, "uniform"),
            Synthetic::Noisy(p) => write!(f, "noisy:{p}"),
        }
    }
}

/// A synthetic perception of one trajectory; `seed` makes the noise reproducible per demo.
pub struct SyntheticPerception<'a, T: Trajectory> {
    pub kind: Synthetic,
    pub traj: &'a T,
    pub seed: u64,
}

fn mix(mut h: u64, x: u64) -> u64 {
    h ^= x
        .wrapping_add(0x9e37_79b9_7f4a_7c15)
        .wrapping_add(h << 6)
        .wrapping_add(h >> 2);
    h = (h ^ (h >> 33)).wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^ (h >> 33)
}

impl<T: Trajectory> Perception for SyntheticPerception<'_, T> {
    fn prob(&self, t: usize, pred: u16, args: &[usize]) -> f32 {
        let truth = self.traj.truth(t, pred, args);
        match self.kind {
            Synthetic::Oracle => truth as u8 as f32,
            Synthetic::Uniform => 0.5,
            Synthetic::Noisy(flip) => {
                let mut h = mix(self.seed, t as u64);
                h = mix(h, pred as u64);
                for &a in args {
                    h = mix(h, a as u64);
                }
                let u = (h >> 40) as f32 / (1u64 << 24) as f32;
                let v = ((h & 0xff_ffff) as f32) / (1u64 << 24) as f32;
                let right = 0.55 + 0.4 * v;
                let p_true_side = if u < flip { 1.0 - right } else { right };
                if truth {
                    p_true_side
                } else {
                    1.0 - p_true_side
                }
            }
        }
    }
}

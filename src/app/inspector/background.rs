//! The inspector's background jobs: generating a dataset (saved under the data folder for next
//! time), abducing every demo with the editor's KB and the chosen perception (oracle, noisy,
//! uniform or a checkpoint's tables), and taking their results in when they finish.

use super::{Abduced, Inspector, PerceptionChoice};
use crate::abduce::inspect::inspect;
use crate::abduce::{Abductor, Synthetic, SyntheticPerception};
use crate::agent::tables::TablePerception;
use crate::app::jobs::{Job, Progress};
use crate::demos::{Dataset, DemoTrajectory, GenConfig};
use crate::domain::Domain;
use crate::kb::KnowledgeBase;
use std::path::PathBuf;

impl<D: Domain> Inspector<D> {
    /// Generates `count` demos of `task` (its first variant, seed 0) in the background, saved
    /// under the data folder for next time.
    pub fn generate(&mut self, task: D::Task, count: usize) {
        let Some(&variant) = D::variants(task).first() else {
            self.error = Some(format!("{} has no variants", D::task_name(task)));
            return;
        };
        let cfg = GenConfig::<D>::with_rules(task, variant, D::Rules::default(), count, 0);
        let path = self.generated_path(task, count);
        self.dataset_path = path.display().to_string();
        self.gen_job = Some(Job::spawn(
            format!("generating {count} {} demos", D::task_name(task)),
            count as u64,
            move |p: &Progress| {
                let bar = indicatif::ProgressBar::hidden();
                let ds = crate::demos::generate(&cfg, &bar).map_err(|e| e.to_string())?;
                for _ in 0..count {
                    p.inc();
                }
                if p.cancelled() {
                    return Err("cancelled".into());
                }
                if let Some(dir) = path.parent() {
                    let _ = std::fs::create_dir_all(dir);
                }
                let _ = ds.save(&path);
                Ok(ds)
            },
        ));
        self.started = true;
    }

    /// Abduces every demo with `kb` in the background.
    pub fn abduce(&mut self, kb: KnowledgeBase) {
        let Some(ds) = self.dataset.clone() else {
            self.error = Some("load or generate a dataset first".into());
            return;
        };
        let choice = self.perception;
        let noise = self.noise;
        let ckpt = PathBuf::from(self.checkpoint.trim());
        let n = ds.demos.len() as u64;
        self.error = None;
        self.abduce_job = Some(Job::spawn(
            format!("abducing {n} demos with {}", kb.name),
            n,
            move |p: &Progress| abduce_all(kb, &ds, choice, noise, &ckpt, p),
        ));
    }

    /// Finishes background jobs (call every frame).
    pub fn poll(&mut self) {
        if let Some(r) = self.gen_job.as_mut().and_then(Job::poll) {
            self.gen_job = None;
            self.accept_dataset(r);
        }
        if let Some(r) = self.abduce_job.as_mut().and_then(Job::poll) {
            self.abduce_job = None;
            self.accept_results(r);
        }
    }

    /// Waits for running jobs (tests).
    pub fn wait(&mut self) {
        if let Some(j) = self.gen_job.take() {
            self.accept_dataset(j.wait());
        }
        if let Some(j) = self.abduce_job.take() {
            self.accept_results(j.wait());
        }
    }

    fn accept_dataset(&mut self, r: Result<Dataset<D>, String>) {
        match r {
            Ok(ds) => {
                let label = self.dataset_path.clone();
                self.set_dataset(ds, label);
            }
            Err(e) => self.error = Some(e),
        }
    }

    fn accept_results(&mut self, r: Result<Abduced, String>) {
        match r {
            Ok(res) => {
                let first = self.results.is_none();
                self.results = Some(res);
                self.stale = false;
                self.resort();
                // A first abduction opens on the worst demo.
                if first && let Some(&i) = self.order.first() {
                    self.select(i);
                }
            }
            Err(e) => self.error = Some(e),
        }
    }
}

fn abduce_all<D: Domain>(
    kb: KnowledgeBase,
    ds: &Dataset<D>,
    choice: PerceptionChoice,
    noise: f32,
    ckpt: &std::path::Path,
    p: &Progress,
) -> Result<Abduced, String> {
    let tables = match choice {
        PerceptionChoice::Checkpoint => Some(
            crate::agent::checkpoint::load(ckpt, &kb)
                .map_err(|e| e.to_string())?
                .tables,
        ),
        _ => None,
    };
    let kind = match choice {
        PerceptionChoice::Oracle => Synthetic::Oracle,
        PerceptionChoice::Uniform => Synthetic::Uniform,
        _ => Synthetic::Noisy(noise),
    };
    let mut out = Vec::with_capacity(ds.demos.len());
    {
        let mut ab = Abductor::new(&kb).map_err(|e| e.to_string())?;
        for d in &ds.demos {
            if p.cancelled() {
                return Err("cancelled".into());
            }
            let traj = DemoTrajectory::new(d);
            let ins = match &tables {
                Some(t) => inspect(
                    &mut ab,
                    &traj,
                    &TablePerception {
                        tables: t,
                        traj: &traj,
                    },
                ),
                None => inspect(
                    &mut ab,
                    &traj,
                    &SyntheticPerception {
                        kind,
                        traj: &traj,
                        seed: d.seed,
                    },
                ),
            };
            out.push(ins);
            p.inc();
        }
    }
    Ok((kb, out))
}

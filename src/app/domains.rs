//! The domains the workbench shows: one inspector and one rollout viewer per domain, both generic
//! over [`Domain`], behind [`DomainPanels`]. This file is the only place of the workbench that
//! names a domain; a new domain appears in the Demonstrations and Rollouts tabs by one line in
//! [`all`].

use super::inspector::Inspector;
use super::rollout::RolloutViewer;
use crate::domain::Domain;
use crate::kb::KnowledgeBase;
use std::any::Any;
use std::path::Path;

/// Where `abil table <domain> --checkpoints` leaves `task`'s seed-0 weights (the experiment of a
/// domain's main table is named after the domain).
pub fn default_checkpoint<D: Domain>(task: D::Task) -> String {
    format!(
        "runs/table-{}/checkpoints/{}-seed0",
        D::NAME,
        D::task_name(task)
    )
}

/// One domain's panels, as the workbench drives them without knowing the domain.
pub trait DomainPanels: Any {
    /// The domain's name (what a KB's `domain` line says).
    fn name(&self) -> &'static str;
    /// The demonstration inspector; `editor_kb` is the editor's KB when it is valid.
    fn inspector_ui(
        &mut self,
        ui: &mut egui::Ui,
        editor_kb: Option<&KnowledgeBase>,
        editor_label: &str,
    );
    fn rollouts_ui(&mut self, ui: &mut egui::Ui);
    /// Whether the inspector has an abduced demo selected (what "Open in Rerun" records).
    fn has_inspection(&self) -> bool;
    /// Records the inspected demo with its abduction under `recordings`; says where it went.
    fn record_demo(&mut self, recordings: &Path) -> Result<String, String>;
    /// The editor opened `kb_path`: the task whose manifest names that KB becomes the one the
    /// inspector generates and the rollout viewer runs (until they have data of their own).
    fn follow_kb_file(&mut self, kb_path: &Path);
    /// The domain's pipeline, for training from the window.
    fn train_fn(&self) -> super::train::TrainFn;
    /// A run trained `task`'s checkpoints under `dir`: the rollout viewer switches to them.
    fn offer_checkpoint(&mut self, task: &str, dir: &Path);
    /// How the rollout viewer's ABIL agents act.
    fn set_acting(&mut self, acting: Option<crate::policy::Acting>);
    fn as_any(&self) -> &dyn Any;
    fn as_any_mut(&mut self) -> &mut dyn Any;
}

/// The inspector and the rollout viewer of domain `D`.
pub struct Panels<D: Domain> {
    pub inspector: Inspector<D>,
    pub rollouts: RolloutViewer<D>,
}

impl<D: Domain> Panels<D> {
    pub fn new(options: &super::Options) -> Panels<D> {
        let task = D::tasks()[0];
        Panels {
            inspector: Inspector::new(options.data_dir.clone(), task),
            rollouts: RolloutViewer::new(options.recordings.clone(), task),
        }
    }
}

/// The task of `D`'s manifest whose KB file is `kb_path`: compared by the path's tail (an
/// absolute path to `kbs/<domain>/<file>` matches), else by the file's name (a copy of
/// `pickup.kb` elsewhere is still Pickup's).
fn task_of_kb<D: Domain>(kb_path: &Path) -> Option<D::Task> {
    let manifest = crate::catalogue::manifest(D::NAME).ok()?;
    let by_tail = manifest.tasks.iter().find(|t| kb_path.ends_with(&t.kb));
    let by_name = || {
        manifest.tasks.iter().find(|t| {
            kb_path
                .file_name()
                .is_some_and(|f| Path::new(&t.kb).file_name() == Some(f))
        })
    };
    by_tail
        .or_else(by_name)
        .and_then(|t| D::task_from_name(&t.name))
}

impl<D: Domain> DomainPanels for Panels<D> {
    fn name(&self) -> &'static str {
        D::NAME
    }
    fn inspector_ui(
        &mut self,
        ui: &mut egui::Ui,
        editor_kb: Option<&KnowledgeBase>,
        editor_label: &str,
    ) {
        self.inspector.ui(ui, editor_kb, editor_label);
    }
    fn rollouts_ui(&mut self, ui: &mut egui::Ui) {
        self.rollouts.ui(ui);
    }
    fn has_inspection(&self) -> bool {
        self.inspector.current().is_some()
    }
    fn record_demo(&mut self, recordings: &Path) -> Result<String, String> {
        let ds = self.inspector.dataset.clone().ok_or("no dataset")?;
        let (kb, res) = self.inspector.results.as_ref().ok_or("abduce first")?;
        let i = self.inspector.selected;
        let demo = ds.demos.get(i).ok_or("no demo selected")?;
        let path = recordings.join(format!(
            "demo-{}-{}-{i}.rrd",
            D::task_name(demo.task),
            D::variant_name(demo.variant)
        ));
        let rec = crate::record::to_file("abil-demo", &path).map_err(|e| e.to_string())?;
        crate::record::demo(&rec, demo, Some(kb), res.get(i)).map_err(|e| e.to_string())?;
        rec.flush_blocking().map_err(|e| e.to_string())?;
        drop(rec);
        Ok(super::open_in_rerun(&path))
    }
    fn follow_kb_file(&mut self, kb_path: &Path) {
        let Some(task) = task_of_kb::<D>(kb_path) else {
            return;
        };
        self.inspector.follow_task(task);
        self.rollouts.follow_task(task);
    }
    fn set_acting(&mut self, acting: Option<crate::policy::Acting>) {
        self.rollouts.acting = acting;
    }
    fn train_fn(&self) -> super::train::TrainFn {
        crate::pipeline::run::<D>
    }
    fn offer_checkpoint(&mut self, task: &str, dir: &Path) {
        if let Some(t) = D::task_from_name(task) {
            self.rollouts.set_task(t);
            self.rollouts.checkpoint = dir.display().to_string();
            self.rollouts.agent = super::rollout::Agent::Learned(crate::policy::Method::AbilBc);
        }
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}

/// Every domain's panels, in the order of the domain picker.
pub fn all(options: &super::Options) -> Vec<Box<dyn DomainPanels>> {
    vec![
        Box::new(Panels::<crate::envs::babyai::BabyAi>::new(options)),
        Box::new(Panels::<crate::envs::minibehavior::MiniBehavior>::new(
            options,
        )),
        Box::new(Panels::<crate::envs::tabletop::Tabletop>::new(options)),
    ]
}

//! The workbench (eframe/egui): a KB editor, a demonstration inspector, a rollout viewer and an
//! evaluation dashboard, over the headless core. `Workbench::ui` draws everything into one `Ui`,
//! so the real app and the headless tests (egui_kittest) drive the same state. The inspector and
//! the rollout viewer are generic over the domain; `domains` holds one of each per domain, and the
//! domain shown follows the KB open in the editor (or the picker in the tab bar).
//! Architecture invariant: the core never imports this module; this module decides nothing the
//! CLI could not (it calls the same core functions).

pub mod dashboard;
pub mod domains;
pub mod inspector;
pub mod jobs;
pub mod kb_doc;
pub mod kb_editor;
pub mod kb_view;
pub mod rollout;
pub mod train;
pub mod widgets;

pub use domains::{DomainPanels, Panels, default_checkpoint};
use egui::Color32;
use std::path::{Path, PathBuf};

/// Where the workbench reads and writes.
#[derive(Clone, Debug)]
pub struct Options {
    /// Drafts of unsaved edits (restored on the next start).
    pub state_dir: PathBuf,
    /// Datasets the workbench generates for itself.
    pub data_dir: PathBuf,
    /// Where `abil table` writes reports (the dashboard reads them).
    pub runs_dir: PathBuf,
    /// Rerun recordings.
    pub recordings: PathBuf,
    /// A KB file to open instead of the bundled Pickup KB.
    pub kb: Option<PathBuf>,
}

impl Options {
    /// The defaults: state under `$ABIL_WORKBENCH_STATE`, else `$XDG_STATE_HOME/abil-workbench`,
    /// else `~/.local/state/abil-workbench`; data under `runs/`; recordings under `recordings/`.
    pub fn from_env() -> Options {
        let state_dir = std::env::var_os("ABIL_WORKBENCH_STATE")
            .map(PathBuf::from)
            .or_else(|| {
                std::env::var_os("XDG_STATE_HOME").map(|d| PathBuf::from(d).join("abil-workbench"))
            })
            .or_else(|| {
                std::env::var_os("HOME")
                    .map(|h| PathBuf::from(h).join(".local/state/abil-workbench"))
            })
            .unwrap_or_else(|| PathBuf::from(".abil-workbench"));
        Options {
            state_dir,
            data_dir: PathBuf::from("runs/workbench"),
            runs_dir: PathBuf::from("runs"),
            recordings: PathBuf::from("recordings"),
            kb: None,
        }
    }

    /// Everything under one folder (tests).
    pub fn in_dir(dir: &Path) -> Options {
        Options {
            state_dir: dir.join("state"),
            data_dir: dir.join("data"),
            runs_dir: dir.join("runs"),
            recordings: dir.join("recordings"),
            kb: None,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tab {
    Kb,
    Demos,
    Rollouts,
    Dashboard,
}

pub struct Workbench {
    pub tab: Tab,
    pub editor: kb_editor::KbEditor,
    /// Every domain's inspector and rollout viewer ([`domains::all`]).
    pub domains: Vec<Box<dyn DomainPanels>>,
    /// The domain the Demonstrations and Rollouts tabs show (an index into `domains`).
    pub domain: usize,
    /// The editor's KB domain and file last followed.
    followed: Option<(Option<String>, PathBuf)>,
    pub dashboard: dashboard::Dashboard,
    /// Training from the window (on the dashboard).
    pub train: train::TrainPanel,
    pub options: Options,
    /// The quit question is open (unsaved KB edits).
    pub confirm_quit: bool,
    allow_close: bool,
    pub message: Option<String>,
}

const DEFAULT_KB: &str = "kbs/babyai/pickup.kb";

impl Workbench {
    pub fn new(options: Options) -> Workbench {
        let draft = Some(options.state_dir.join("kb-draft.json"));
        let opened = options.kb.as_ref().and_then(|p| {
            std::fs::read_to_string(p)
                .ok()
                .map(|text| (p.display().to_string(), Some(p.clone()), text))
        });
        let (label, path, text) = opened.unwrap_or_else(|| {
            let text = crate::catalogue::BUNDLED
                .iter()
                .find(|(p, _)| *p == DEFAULT_KB)
                .map(|(_, t)| t.to_string())
                .unwrap_or_default();
            let on_disk = Path::new(DEFAULT_KB)
                .exists()
                .then(|| PathBuf::from(DEFAULT_KB));
            (DEFAULT_KB.to_string(), on_disk, text)
        });
        let mut message = None;
        if let Some(p) = &options.kb
            && !p.exists()
        {
            message = Some(format!(
                "{}: no such file; opened {DEFAULT_KB}",
                p.display()
            ));
        }
        Workbench {
            tab: Tab::Kb,
            editor: kb_editor::KbEditor::new(&label, path, &text, draft),
            domains: domains::all(&options),
            domain: 0,
            followed: None,
            dashboard: dashboard::Dashboard::new(options.runs_dir.clone()),
            train: train::TrainPanel::new(options.runs_dir.clone()),
            options,
            confirm_quit: false,
            allow_close: false,
            message,
        }
    }

    /// The panels of domain `D`. Panics when `D` is not in [`domains::all`] (a build error of
    /// the workbench, not a user's).
    pub fn panels<D: crate::domain::Domain>(&self) -> &Panels<D> {
        self.domains
            .iter()
            .find_map(|p| p.as_any().downcast_ref::<Panels<D>>())
            .unwrap_or_else(|| panic!("the workbench has no {} panels", D::NAME))
    }

    pub fn panels_mut<D: crate::domain::Domain>(&mut self) -> &mut Panels<D> {
        self.domains
            .iter_mut()
            .find_map(|p| p.as_any_mut().downcast_mut::<Panels<D>>())
            .unwrap_or_else(|| panic!("the workbench has no {} panels", D::NAME))
    }

    /// Shows the domain of that name; false when there is none.
    pub fn show_domain(&mut self, name: &str) -> bool {
        match self.domains.iter().position(|p| p.name() == name) {
            Some(i) => {
                self.domain = i;
                true
            }
            None => false,
        }
    }

    /// When the editor's KB names another domain or file than last time, shows that domain and
    /// lets its panels take up the file's task.
    fn follow_editor(&mut self) {
        let path = self
            .editor
            .path
            .clone()
            .unwrap_or_else(|| PathBuf::from(&self.editor.label));
        let key = (self.editor.kb.as_ref().map(|kb| kb.domain.clone()), path);
        if self.followed.as_ref() == Some(&key) {
            return;
        }
        if let Some(d) = &key.0
            && self.show_domain(d)
        {
            self.domains[self.domain].follow_kb_file(&key.1);
        }
        self.followed = Some(key);
    }

    /// The whole workbench in `ui`.
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.follow_editor();
        egui::Panel::top("tabs").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.heading("ABIL Workbench");
                ui.separator();
                ui.selectable_value(&mut self.tab, Tab::Kb, "KB editor");
                ui.selectable_value(&mut self.tab, Tab::Demos, "Demonstrations");
                ui.selectable_value(&mut self.tab, Tab::Rollouts, "Rollouts");
                ui.selectable_value(&mut self.tab, Tab::Dashboard, "Dashboard");
                if matches!(self.tab, Tab::Demos | Tab::Rollouts) {
                    ui.separator();
                    let l = ui.label("domain:");
                    egui::ComboBox::from_id_salt("domain")
                        .selected_text(self.domains[self.domain].name())
                        .show_ui(ui, |ui| {
                            for i in 0..self.domains.len() {
                                let name = self.domains[i].name();
                                ui.selectable_value(&mut self.domain, i, name);
                            }
                        })
                        .response
                        .labelled_by(l.id);
                }
                if self.tab == Tab::Demos
                    && self.domains[self.domain].has_inspection()
                    && ui.button("Open in Rerun").clicked()
                {
                    self.message = Some(match self.record_demo() {
                        Ok(m) => m,
                        Err(e) => e,
                    });
                }
                if let Some(m) = &self.message {
                    ui.weak(m);
                }
            });
        });
        self.poll_training();
        let domains = self.domains_fns();
        let panels = &mut self.domains[self.domain];
        let editor = &mut self.editor;
        let (train, dashboard) = (&mut self.train, &mut self.dashboard);
        egui::CentralPanel::default().show(ui, |ui| match self.tab {
            Tab::Kb => editor.ui(ui),
            Tab::Demos => {
                // The editor's KB abduces this domain's demos only when it is a KB of this domain.
                let kb = editor.kb.as_ref().filter(|kb| kb.domain == panels.name());
                panels.inspector_ui(ui, kb, &editor.label)
            }
            Tab::Rollouts => panels.rollouts_ui(ui),
            Tab::Dashboard => {
                egui::CollapsingHeader::new("Train a run")
                    .default_open(train.busy())
                    .show(ui, |ui| {
                        let run_for =
                            |d: &str| domains.iter().find(|(n, _)| *n == d).map(|(_, f)| *f);
                        let label = format!(
                            "{}{}",
                            editor.label,
                            if editor.is_dirty() {
                                ", unsaved"
                            } else {
                                ", saved"
                            }
                        );
                        train.ui(ui, &run_for, editor.kb.as_ref(), &label);
                    });
                dashboard.ui(ui)
            }
        });
        self.quit_dialog(ui.ctx());
    }

    /// Each domain's name and pipeline.
    fn domains_fns(&self) -> Vec<(&'static str, train::TrainFn)> {
        self.domains
            .iter()
            .map(|p| (p.name(), p.train_fn()))
            .collect()
    }

    /// Offers checkpoint folder `dir` (`<task>-seed<k>`) to the rollout viewer of the domain its
    /// `kb.kb` names (else the shown one), and shows that domain.
    pub fn offer_checkpoint(&mut self, dir: &Path) {
        let kb = std::fs::read_to_string(dir.join(crate::agent::checkpoint::KB_FILE))
            .ok()
            .and_then(|t| crate::catalogue::parse_kb(&t, "kb.kb").ok());
        if let Some(kb) = kb {
            self.show_domain(&kb.domain);
        }
        let name = dir
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_default();
        let task = name.rsplit_once("-seed").map_or(name.as_str(), |(t, _)| t);
        self.domains[self.domain].offer_checkpoint(task, dir);
    }

    /// Starts the Train section's run as it is set (`abil gui --train`): the chosen experiment's
    /// domain's pipeline, with the editor's KB when that is ticked.
    pub fn start_training(&mut self) {
        let domain = crate::catalogue::experiment(&self.train.experiment)
            .map(|(m, _)| m.domain)
            .unwrap_or_default();
        let run = self
            .domains_fns()
            .into_iter()
            .find(|(n, _)| *n == domain)
            .map(|(_, f)| f);
        match run {
            Some(run) => {
                let kb = self.editor.kb.clone();
                self.train.start(run, kb);
            }
            None => {
                self.train.error = Some(format!(
                    "experiment `{}`: no such experiment, or its domain has no panels",
                    self.train.experiment
                ))
            }
        }
    }

    /// Takes a finished training run in: the dashboard opens its report and the rollout viewer
    /// of its domain offers its checkpoints.
    pub fn poll_training(&mut self) {
        if let Some(f) = self.train.poll() {
            self.took_in(&f);
        }
    }

    /// Waits for a running training job and takes its run in (tests).
    pub fn wait_training(&mut self) -> Option<train::Finished> {
        let f = self.train.wait()?;
        self.took_in(&f);
        Some(f)
    }

    fn took_in(&mut self, f: &train::Finished) {
        self.dashboard.scan();
        let csv = f.dir.join("table.csv");
        if let Some(i) = self.dashboard.reports.iter().position(|p| *p == csv) {
            self.dashboard.open(i);
        }
        if let Some(p) = self.domains.iter_mut().find(|p| p.name() == f.domain) {
            p.offer_checkpoint(
                &f.task,
                &f.dir
                    .join("checkpoints")
                    .join(format!("{}-seed{}", f.task, f.seed)),
            );
        }
    }

    /// Records the inspected demo with its abduction to `recordings/` and opens it in Rerun.
    pub fn record_demo(&mut self) -> Result<String, String> {
        let recordings = self.options.recordings.clone();
        self.domains[self.domain].record_demo(&recordings)
    }

    fn quit_dialog(&mut self, ctx: &egui::Context) {
        if !self.confirm_quit {
            return;
        }
        egui::Modal::new(egui::Id::new("quit")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!(
                "{} has unsaved edits. They are kept as a draft and restored on the next start.",
                self.editor.label
            ));
            ui.horizontal(|ui| {
                if ui.button("Save and quit").clicked() {
                    match self.editor.save_to(None) {
                        Ok(_) => self.quit(ctx),
                        Err(e) => self.editor.status = e,
                    }
                    self.confirm_quit = false;
                }
                if ui.button("Quit, keep the draft").clicked() {
                    self.quit(ctx);
                }
                if ui.button("Cancel").clicked() {
                    self.confirm_quit = false;
                }
            });
        });
    }

    fn quit(&mut self, ctx: &egui::Context) {
        self.confirm_quit = false;
        self.allow_close = true;
        ctx.send_viewport_cmd(egui::ViewportCommand::Close);
    }
}

impl eframe::App for Workbench {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        if ctx.input(|i| i.viewport().close_requested())
            && self.editor.is_dirty()
            && !self.allow_close
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.confirm_quit = true;
        }
        self.ui(ui);
    }
}

/// Opens the window (`abil`, `abil gui`).
/// What the window does on opening, besides showing `tab`.
#[derive(Clone, Debug, Default)]
pub struct Launch {
    /// Start the Train section's run (its defaults) at once.
    pub train: bool,
    /// The dashboard compares its report with this `table.csv` (or the folder holding one).
    pub compare: Option<PathBuf>,
    /// How the rollout viewer's ABIL agents act (`None`: as the run that wrote the checkpoint
    /// had them act).
    pub acting: Option<crate::policy::Acting>,
    /// A checkpoint folder (`<task>-seed<k>`, as `abil table --checkpoints` writes) for the
    /// rollout viewer of the domain its KB names.
    pub checkpoint: Option<PathBuf>,
}

pub fn run(options: Options, tab: Tab, launch: Launch) -> Result<(), String> {
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("ABIL Workbench")
            .with_inner_size([1320.0, 860.0]),
        ..Default::default()
    };
    eframe::run_native(
        "ABIL Workbench",
        native,
        Box::new(move |cc| {
            cc.egui_ctx.set_visuals(egui::Visuals::dark());
            let mut wb = Workbench::new(options);
            wb.tab = tab;
            if let Some(c) = &launch.compare {
                wb.dashboard.compare_path(c);
            }
            if launch.train {
                wb.start_training();
            }
            for d in &mut wb.domains {
                d.set_acting(launch.acting);
            }
            if let Some(c) = &launch.checkpoint {
                wb.offer_checkpoint(c);
            }
            Ok(Box::new(wb))
        }),
    )
    .map_err(|e| {
        format!(
            "cannot open the window: {e} (no display? `abil` needs X11; the CLI works headless)"
        )
    })
}

/// Spawns the Rerun viewer on `path` (bound to 127.0.0.1) when `rerun` is on PATH; says where the
/// file is either way.
pub fn open_in_rerun(path: &Path) -> String {
    let spawned = std::process::Command::new("rerun")
        .args(["--bind", "127.0.0.1"])
        .arg(path)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn();
    match spawned {
        Ok(_) => format!("opened {} in Rerun", path.display()),
        Err(_) => format!(
            "saved {} (install the viewer with `pip install rerun-sdk==0.36.3`, then `rerun {}`)",
            path.display(),
            path.display()
        ),
    }
}

/// Colour for errors across panels.
pub const ERROR: Color32 = Color32::from_rgb(220, 80, 80);

/// Frame times (ms) of the inspector scrubbing a demo of `steps` steps, headless: layout and
/// tessellation per frame, the GPU upload excluded. `abil bench --gui` prints them.
pub fn bench_scrub(steps: usize, frames: usize, training: bool) -> Result<ScrubBench, String> {
    let dir = std::env::temp_dir().join(format!(
        "abil-bench-{}-{}",
        std::process::id(),
        training as u8
    ));
    let mut wb = Workbench::new(Options::in_dir(&dir));
    if training {
        // A full-size run in the background, as the Train section starts it (cancelled after).
        wb.train.quick = false;
        wb.train.demos = 1000;
        wb.train.methods = crate::policy::Method::ALL.to_vec();
        let run = wb.domains[0].train_fn();
        wb.train.start(run, None);
    }
    let demo = long_demo(steps)?;
    let header = crate::demos::DatasetHeader {
        domain: "babyai".into(),
        task: demo.task,
        variant: demo.variant,
        rules: demo.initial.rules,
        seed: demo.seed,
        fail_prob: 0.0,
        count: 1,
    };
    let inspector = &mut wb.panels_mut::<crate::babyai::BabyAi>().inspector;
    inspector.set_dataset(
        crate::demos::Dataset {
            header,
            demos: vec![demo],
        },
        "long demo".into(),
    );
    let kb = crate::catalogue::bundled(DEFAULT_KB).ok_or("bundled KB")?;
    inspector.abduce(kb);
    inspector.wait();
    if let Some(e) = &inspector.error {
        return Err(e.clone());
    }
    wb.tab = Tab::Demos;
    let ctx = egui::Context::default();
    let mut times = Vec::with_capacity(frames);
    let n = wb
        .panels::<crate::babyai::BabyAi>()
        .inspector
        .current()
        .map_or(1, |r| r.n_states);
    for f in 0..frames + 5 {
        wb.panels_mut::<crate::babyai::BabyAi>().inspector.t = (f * 37) % n;
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(
                egui::Pos2::ZERO,
                egui::vec2(1320.0, 860.0),
            )),
            time: Some(f as f64 / 60.0),
            ..Default::default()
        };
        let t0 = std::time::Instant::now();
        let mut out = ctx.run_ui(input, |ui| wb.ui(ui));
        let _ = ctx.tessellate(std::mem::take(&mut out.shapes), out.pixels_per_point);
        out.textures_delta.clear(); // no GPU here: the uploads are measured by nothing
        if f >= 5 {
            times.push(t0.elapsed().as_secs_f64() * 1e3);
        }
    }
    // Cancelled, not waited for: it stops at its next phase, and the process ends before that.
    let trained = wb.train.busy();
    wb.train.cancel();
    let _ = std::fs::remove_dir_all(&dir);
    if training && !trained {
        return Err("the background training run ended before the frames did".into());
    }
    let r = wb
        .panels::<crate::babyai::BabyAi>()
        .inspector
        .current()
        .ok_or("no inspection")?;
    Ok(ScrubBench {
        frame_ms: times,
        states: r.n_states,
        atoms: r.atoms.len(),
    })
}

/// What [`bench_scrub`] measured.
pub struct ScrubBench {
    pub frame_ms: Vec<f64>,
    /// States of the demo and atoms in its table.
    pub states: usize,
    pub atoms: usize,
}

/// A successful Pickup demo about `steps` actions long: a seeded random walk, then the expert's
/// plan to the goal from wherever the walk ended.
pub fn long_demo(steps: usize) -> Result<crate::demos::Demo<crate::babyai::BabyAi>, String> {
    use crate::envs::babyai::{Action, RuleSet, Task, Variant};
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    let ep =
        crate::envs::babyai::tasks::generate(Task::Pickup, Variant::Basic, RuleSet::Abil, &mut rng);
    let mut w = ep.world.clone();
    let mut actions = Vec::new();
    while actions.len() < steps {
        let a = [Action::Left, Action::Right, Action::Forward][rng.random_range(0..3)];
        w.step(a);
        actions.push(a);
    }
    let legs = crate::envs::babyai::expert::legs_for(&ep.mission);
    let plan = crate::envs::babyai::expert::Planner::new()
        .plan(&w, &legs)
        .ok_or("no expert plan from the walk's end")?;
    for a in plan {
        w.step(a);
        actions.push(a);
        if ep.mission.holds(&w) {
            break;
        }
    }
    Ok(crate::demos::Demo {
        task: Task::Pickup,
        variant: Variant::Basic,
        seed: 7,
        mission: ep.mission,
        initial: ep.world,
        success: ep.mission.holds(&w),
        actions,
        legs: vec![],
    })
}

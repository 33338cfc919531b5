//! The rollout viewer, one per domain: pick an agent (the expert, or ABIL-BC / ABIL-DT / BC / DT
//! from a checkpoint), a task, variant, seed and episode; play the episode and see, at each step,
//! the KB node the agent perceives, the operator, its bound objects (outlined on the picture) and
//! the action probabilities; success at the end.

use super::jobs::{Job, Progress, progress_ui};
use super::widgets::{GridView, Timeline};
use crate::domain::Domain;
use crate::eval::{Rollout, episode, rollout};
use crate::kb::KnowledgeBase;
use crate::policy::{ExpertPolicy, Method};
use egui::Color32;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Agent {
    Expert,
    /// A trained policy from the checkpoint folder.
    Learned(Method),
}

impl Agent {
    pub const ALL: [Agent; 5] = [
        Agent::Expert,
        Agent::Learned(Method::AbilBc),
        Agent::Learned(Method::AbilDt),
        Agent::Learned(Method::Bc),
        Agent::Learned(Method::Dt),
    ];
    pub fn name(self) -> &'static str {
        match self {
            Agent::Expert => "expert",
            Agent::Learned(m) => m.name(),
        }
    }
}

pub struct RolloutViewer<D: Domain> {
    pub task: D::Task,
    pub variant: D::Variant,
    pub seed: u64,
    pub episode: usize,
    pub agent: Agent,
    /// Checkpoint folder of the learned agents (`abil table <experiment> --checkpoints` writes
    /// them).
    pub checkpoint: String,
    /// How an ABIL agent picks its node and binding (`None`: as the run that wrote its checkpoint
    /// had it act), and, told to act on a belief, the reading error the belief assumes.
    pub acting: Option<crate::policy::Acting>,
    pub reading_error: f32,
    /// Acting on a belief: how often a reading is taken to be wrong in every state.
    pub persistent_error: f32,
    pub rollout: Option<Rollout<D>>,
    /// The KB the rollout's task ran with (drawn beside it).
    pub kb: Option<KnowledgeBase>,
    /// The learned agent's perception (none for the expert).
    pub tables: Option<crate::agent::tables::Tables>,
    /// The object clicked on the picture, whose perceived atoms are listed.
    pub picked: Option<usize>,
    /// The picked object's crop as a texture, for (run, step, object).
    crop: Option<((u64, usize, usize), egui::TextureHandle)>,
    pub t: usize,
    pub timeline: Timeline,
    grid: GridView,
    job: Option<Job<Ran<D>>>,
    pub error: Option<String>,
    pub message: Option<String>,
    pub recordings: PathBuf,
    runs: u64,
    /// The first view runs the expert by itself, so the panel is never empty.
    auto_ran: bool,
}

/// A task's KB (from its manifest, the file or the bundled copy) and its evaluation cap.
fn task_kb<D: Domain>(task: D::Task) -> Result<(KnowledgeBase, usize), String> {
    let entry = crate::catalogue::task(D::NAME, D::task_name(task)).map_err(|e| e.to_string())?;
    let kb = crate::catalogue::kb_file_or_bundled(&entry.kb).map_err(|e| e.to_string())?;
    Ok((kb, entry.eval_cap))
}

/// What a rollout job brings back: the rollout, its KB, and the agent's perception if it has one.
type Ran<D> = (
    Rollout<D>,
    KnowledgeBase,
    Option<crate::agent::tables::Tables>,
);

/// ABIL-BC when `abil table --checkpoints` has left weights in `checkpoint`, else the expert.
fn default_agent(checkpoint: &str) -> Agent {
    if std::path::Path::new(checkpoint).is_dir() {
        Agent::Learned(Method::AbilBc)
    } else {
        Agent::Expert
    }
}

impl<D: Domain> RolloutViewer<D> {
    /// A viewer of `task`'s episodes, writing recordings under `recordings`.
    pub fn new(recordings: PathBuf, task: D::Task) -> RolloutViewer<D> {
        let checkpoint = super::default_checkpoint::<D>(task);
        let agent = default_agent(&checkpoint);
        RolloutViewer {
            task,
            variant: D::variants(task)[0],
            seed: 1,
            episode: 0,
            agent,
            checkpoint,
            acting: None,
            reading_error: 0.1,
            persistent_error: 0.0,
            rollout: None,
            kb: None,
            tables: None,
            picked: None,
            crop: None,
            t: 0,
            timeline: Timeline::default(),
            grid: GridView::default(),
            job: None,
            error: None,
            message: None,
            recordings,
            runs: 0,
            auto_ran: false,
        }
    }

    /// Makes `task` the one run, when no rollout has been asked for yet.
    pub fn follow_task(&mut self, task: D::Task) {
        if self.rollout.is_none() && self.job.is_none() && !self.auto_ran {
            self.set_task(task);
            self.agent = default_agent(&self.checkpoint);
        }
    }

    /// Switches to `task` (its first variant where the current one is not its); a checkpoint
    /// folder left at the old task's default moves to the new task's.
    pub fn set_task(&mut self, task: D::Task) {
        if self.checkpoint == super::default_checkpoint::<D>(self.task) {
            self.checkpoint = super::default_checkpoint::<D>(task);
        }
        self.task = task;
        if !D::variants(task).contains(&self.variant) {
            self.variant = D::variants(task)[0];
        }
    }

    /// Starts the rollout in the background.
    pub fn run(&mut self) {
        let (task, variant, seed, i, agent) =
            (self.task, self.variant, self.seed, self.episode, self.agent);
        let (acting, reading_error, persistent_error) =
            (self.acting, self.reading_error, self.persistent_error);
        let ckpt = PathBuf::from(self.checkpoint.trim());
        self.error = None;
        self.message = None;
        self.job = Some(Job::spawn(
            format!(
                "{} on {} {}",
                agent.name(),
                D::task_name(task),
                D::variant_name(variant)
            ),
            1,
            move |p: &Progress| {
                let ep = episode::<D>(task, variant, seed, i);
                let (mut kb, cap) = task_kb::<D>(task)?;
                let mut tables = None;
                let r = match agent {
                    Agent::Expert => {
                        let plan =
                            D::expert_plan(task, &ep, &mut D::expert()).ok_or_else(|| {
                                format!("the expert finds no plan for episode {i} of seed {seed}")
                            })?;
                        rollout(&mut ExpertPolicy::<D>::new(plan), &ep, cap)
                    }
                    Agent::Learned(method) => {
                        // The KB the checkpoint was trained with, where it carries one.
                        let own = ckpt.join(crate::agent::checkpoint::KB_FILE);
                        if let Ok(text) = std::fs::read_to_string(&own) {
                            kb = crate::catalogue::parse_kb(&text, &own.display().to_string())
                                .map_err(|e| e.to_string())?;
                        }
                        let trained = crate::agent::checkpoint::load(&ckpt, &kb)
                            .map_err(|e| e.to_string())?;
                        let mut policy = crate::policy::from_checkpoint(&trained, method, &kb)
                            .map_err(|e| format!("{}: {e}", ckpt.display()))?;
                        // The domain's protocol of acting (its manifest's `[acting]`).
                        let manifest =
                            crate::catalogue::manifest(D::NAME).map_err(|e| e.to_string())?;
                        policy.avoid_repeats(manifest.acting.avoid_repeats);
                        let act_as = match acting {
                            None => crate::policy::ActAs::Trained,
                            Some(crate::policy::Acting::Greedy) => crate::policy::ActAs::Greedy,
                            Some(crate::policy::Acting::Filter) => crate::policy::ActAs::Filter {
                                reading_error: Some(reading_error),
                                persistent_error: Some(persistent_error),
                            },
                        };
                        act_as.apply(policy.as_mut(), trained.belief);
                        tables = Some(trained.tables.clone());
                        rollout(policy.as_mut(), &ep, cap)
                    }
                };
                p.inc();
                Ok((r, kb, tables))
            },
        ));
    }

    pub fn poll(&mut self) {
        if let Some(r) = self.job.as_mut().and_then(Job::poll) {
            self.job = None;
            self.accept(r);
        }
    }

    /// Waits for a running rollout (tests).
    pub fn wait(&mut self) {
        if let Some(j) = self.job.take() {
            let r = j.wait();
            self.accept(r);
        }
    }

    fn accept(&mut self, r: Result<Ran<D>, String>) {
        match r {
            Ok((r, kb, tables)) => {
                self.rollout = Some(r);
                self.kb = Some(kb);
                self.tables = tables;
                self.picked = None;
                self.t = 0;
                self.runs += 1;
                self.timeline.play();
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// Writes the current rollout to `recordings/` and opens it in the Rerun viewer if installed.
    pub fn record(&mut self) -> Result<PathBuf, String> {
        let r = self.rollout.as_ref().ok_or("run a rollout first")?;
        let path = self.recordings.join(format!(
            "rollout-{}-{}-{}-s{}-e{}.rrd",
            self.agent.name().to_lowercase(),
            D::task_name(self.task),
            D::variant_name(self.variant),
            self.seed,
            self.episode
        ));
        let rec = crate::record::to_file("abil-rollout", &path).map_err(|e| e.to_string())?;
        let nodes: Vec<String> = self
            .kb
            .iter()
            .flat_map(|kb| kb.nodes.iter().map(|n| n.name.clone()))
            .collect();
        crate::record::rollout(&rec, r, &nodes).map_err(|e| e.to_string())?;
        rec.flush_blocking().map_err(|e| e.to_string())?;
        drop(rec);
        self.message = Some(super::open_in_rerun(&path));
        Ok(path)
    }

    pub fn ui(&mut self, ui: &mut egui::Ui) {
        self.poll();
        if !self.auto_ran && self.rollout.is_none() && self.job.is_none() {
            self.auto_ran = true;
            self.run();
        }
        ui.horizontal_wrapped(|ui| {
            ui.label("agent:");
            egui::ComboBox::from_id_salt("agent")
                .selected_text(self.agent.name())
                .show_ui(ui, |ui| {
                    for a in Agent::ALL {
                        ui.selectable_value(&mut self.agent, a, a.name());
                    }
                });
            if self.agent != Agent::Expert {
                let l = ui.label("checkpoint:");
                ui.add(egui::TextEdit::singleline(&mut self.checkpoint).desired_width(260.0))
                    .labelled_by(l.id);
            }
            if matches!(self.agent, Agent::Learned(m) if m.is_abil()) {
                use crate::policy::Acting;
                ui.label("acting:");
                let name = |a: Option<Acting>| a.map_or("as trained", Acting::name);
                egui::ComboBox::from_id_salt("acting")
                    .selected_text(name(self.acting))
                    .show_ui(ui, |ui| {
                        for a in [None, Some(Acting::Greedy), Some(Acting::Filter)] {
                            ui.selectable_value(&mut self.acting, a, name(a));
                        }
                    })
                    .response
                    .on_hover_text(
                        "as trained: as the run that wrote the checkpoint had it act (on a \
                         belief, with the errors it estimated, or greedily)",
                    );
                if self.acting == Some(Acting::Filter) {
                    ui.add(
                        egui::DragValue::new(&mut self.reading_error)
                            .range(0.001..=0.5)
                            .speed(0.005)
                            .prefix("reading error "),
                    )
                    .on_hover_text("how often the belief takes one reading to be wrong");
                    ui.add(
                        egui::DragValue::new(&mut self.persistent_error)
                            .range(0.0..=0.5)
                            .speed(0.005)
                            .prefix("staying put "),
                    )
                    .on_hover_text(
                        "how often the belief takes a reading to be wrong in every state \
                         (a perception table entry wrong for good)",
                    );
                }
            }
            ui.label("task:");
            egui::ComboBox::from_id_salt("task")
                .selected_text(D::task_name(self.task))
                .show_ui(ui, |ui| {
                    let mut task = self.task;
                    for &t in D::tasks() {
                        ui.selectable_value(&mut task, t, D::task_name(t));
                    }
                    if task != self.task {
                        self.set_task(task);
                    }
                });
            ui.label("variant:");
            egui::ComboBox::from_id_salt("variant")
                .selected_text(D::variant_name(self.variant))
                .show_ui(ui, |ui| {
                    for &v in D::variants(self.task) {
                        ui.selectable_value(&mut self.variant, v, D::variant_name(v));
                    }
                });
            ui.add(egui::DragValue::new(&mut self.seed).prefix("seed "));
            ui.add(egui::DragValue::new(&mut self.episode).prefix("episode "));
            if ui
                .add_enabled(self.job.is_none(), egui::Button::new("Run"))
                .clicked()
            {
                self.run();
            }
            if ui
                .add_enabled(self.rollout.is_some(), egui::Button::new("Open in Rerun"))
                .clicked()
                && let Err(e) = self.record()
            {
                self.error = Some(e);
            }
        });
        if let Some(j) = &self.job
            && progress_ui(ui, j)
        {
            self.job = None;
        }
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(220, 80, 80), e);
        }
        if let Some(m) = &self.message {
            ui.label(m);
        }
        let Some(r) = &self.rollout else {
            ui.label("Pick an agent and press Run.");
            return;
        };
        let n = r.worlds.len();
        let mut t = self.t;
        self.timeline.ui(ui, &mut t, n);
        self.t = t;
        let names = D::object_names(&r.worlds[0]);
        let bound: Vec<usize> = r
            .decisions
            .get(self.t)
            .map(|d| d.objects.clone())
            .unwrap_or_default();
        let mut outlined = bound.clone();
        outlined.extend(self.picked);
        ui.horizontal(|ui| {
            let world = &r.worlds[self.t.min(n - 1)];
            self.grid.arrow = r
                .decisions
                .get(self.t)
                .and_then(|d| d.action)
                .and_then(D::action_arrow);
            let resp = self
                .grid
                .show::<D>(ui, (self.runs, self.t), world, 300.0, &outlined)
                .on_hover_text("Click an object to see what the agent perceives of it");
            if resp.clicked()
                && let Some(pos) = resp.interact_pointer_pos()
            {
                self.picked = self.grid.object_at::<D>(world, pos);
            }
            ui.vertical(|ui| {
                ui.strong(D::mission_text(&r.mission));
                ui.label(format!("step {} / {}", self.t, n - 1));
                if let Some(d) = r.decisions.get(self.t) {
                    ui.label(format!("node: {}", d.node.as_deref().unwrap_or("—")));
                    ui.label(format!(
                        "operator: {}",
                        d.operator.as_deref().unwrap_or("—")
                    ));
                    if !d.objects.is_empty() {
                        ui.label(format!("objects: {}", d.objects_text(&names)));
                    }
                    ui.label(format!(
                        "action: {}",
                        d.action.map_or("none (stop)", D::action_name)
                    ));
                    for (a, p) in &d.probs {
                        ui.add(
                            egui::ProgressBar::new(*p)
                                .desired_width(180.0)
                                .text(format!("{a} {p:.2}")),
                        );
                    }
                }
                if let Some(o) = self.picked {
                    let key = (self.runs, self.t, o);
                    perceived::<D>(
                        ui,
                        self.kb.as_ref(),
                        self.tables.as_ref(),
                        world,
                        o,
                        &names,
                        (key, &mut self.crop),
                    );
                }
                if self.t + 1 >= n {
                    if r.success {
                        ui.colored_label(
                            Color32::from_rgb(80, 190, 80),
                            format!("Success after {} actions", n - 1),
                        );
                    } else {
                        ui.colored_label(
                            Color32::from_rgb(220, 80, 80),
                            format!("Failure after {} actions", r.decisions.len()),
                        );
                    }
                }
            });
        });
        if let Some(kb) = &self.kb {
            // The nodes the agent perceived, step by step (none for the expert).
            let nodes: Vec<usize> = r
                .decisions
                .iter()
                .map(|d| {
                    d.node
                        .as_deref()
                        .and_then(|n| kb.node_index(n))
                        .unwrap_or(usize::MAX)
                })
                .collect();
            let node = nodes.get(self.t).copied().filter(|&n| n != usize::MAX);
            let edge = node.and_then(|n| {
                let op = r.decisions[self.t].operator.as_deref()?;
                kb.out_edges(n)
                    .into_iter()
                    .find(|&e| kb.edges[e].label() == op)
            });
            let mut visited = vec![false; kb.nodes.len()];
            for &n in &nodes[..(self.t + 1).min(nodes.len())] {
                if let Some(v) = visited.get_mut(n) {
                    *v = true;
                }
            }
            ui.add_space(6.0);
            ui.label("The KB as the agent perceives it (click a node to seek to its next visit):");
            let belief = r
                .decisions
                .get(self.t)
                .map(|d| d.belief.clone())
                .unwrap_or_default();
            let lit = super::kb_view::Lit {
                node,
                edge,
                visited,
                belief,
            };
            if let Some(n) = super::kb_view::kb_graph(ui, kb, &lit, (110.0, 320.0))
                && let Some(t) = super::kb_view::seek_node(&nodes, n, self.t + 1)
            {
                self.t = t;
                self.timeline.playing = false;
            }
            if r.decisions.iter().any(|d| !d.belief.is_empty())
                && let Some(t) = belief_lane(ui, kb, &r.decisions, self.t)
            {
                self.t = t;
                self.timeline.playing = false;
            }
        }
        ui.add_space(8.0);
        ui.strong("Decisions");
        let mut seek = None;
        egui::ScrollArea::vertical()
            .id_salt("decisions")
            .show(ui, |ui| {
                egui::Grid::new("decisions").striped(true).show(ui, |ui| {
                    for h in ["step", "node", "operator", "objects", "action", "p(action)"] {
                        ui.strong(h);
                    }
                    let believing = r.decisions.iter().any(|d| !d.posterior.is_empty());
                    if believing {
                        ui.strong("belief about the bound objects");
                    }
                    ui.end_row();
                    for (k, d) in r.decisions.iter().enumerate() {
                        let current = k == self.t;
                        if ui.selectable_label(current, k.to_string()).clicked() {
                            seek = Some(k);
                        }
                        ui.label(d.node.as_deref().unwrap_or("—"));
                        ui.label(d.operator.as_deref().unwrap_or("—"));
                        ui.label(d.objects_text(&names));
                        let a = d.action.map_or("stop", D::action_name);
                        ui.label(a);
                        let p = d
                            .probs
                            .iter()
                            .find(|(n, _)| n == a)
                            .map_or("—".to_string(), |(_, p)| format!("{p:.2}"));
                        ui.label(p);
                        if believing {
                            ui.label(d.posterior_text(&names));
                        }
                        ui.end_row();
                    }
                });
            });
        if let Some(k) = seek {
            self.t = k;
            self.timeline.playing = false;
        }
    }
}

/// What the agent's perception reads of object `o` in `world`: each learned one-place predicate
/// of the KB with its probability, most probable first.
fn perceived<D: Domain>(
    ui: &mut egui::Ui,
    kb: Option<&KnowledgeBase>,
    tables: Option<&crate::agent::tables::Tables>,
    world: &D::World,
    o: usize,
    names: &[String],
    (key, crop_tex): (
        (u64, usize, usize),
        &mut Option<((u64, usize, usize), egui::TextureHandle)>,
    ),
) {
    let name = names
        .get(o)
        .cloned()
        .unwrap_or_else(|| format!("object {o}"));
    ui.add_space(4.0);
    ui.strong(format!("{name}, as perceived"));
    let state = D::observe(world);
    let scene = D::scene(&state);
    // The object's crop, where the domain's learners see one (the tabletop's 24 × 24).
    if let Some(img) = scene
        .objects
        .iter()
        .find(|x| x.id as usize == o)
        .and_then(|x| x.crop.as_ref())
    {
        if crop_tex.as_ref().is_none_or(|(k, _)| *k != key) {
            let color = egui::ColorImage::from_rgba_unmultiplied(
                [img.width as usize, img.height as usize],
                &img.pixels,
            );
            let tex = ui
                .ctx()
                .load_texture("crop", color, egui::TextureOptions::NEAREST);
            *crop_tex = Some((key, tex));
        }
        if let Some((_, tex)) = crop_tex.as_ref() {
            ui.horizontal(|ui| {
                ui.add(egui::Image::new((tex.id(), egui::vec2(72.0, 72.0))));
                ui.weak("its crop, as the learners see it");
            });
        }
    }
    let (Some(kb), Some(tables)) = (kb, tables) else {
        ui.weak("the expert perceives nothing: run a learned agent");
        return;
    };
    let Some(slot) = crate::agent::features::scene_slot_of(&scene, o) else {
        ui.weak("not in the agent's scene");
        return;
    };
    let mut rows: Vec<(String, f32)> = kb
        .predicates
        .iter()
        .filter(|p| p.arity == 1 && p.kind == crate::domain::PredicateKind::Learned)
        .filter_map(|p| {
            let (i, _) = kb.spec.predicate(&p.name)?;
            Some((
                p.name.clone(),
                tables.prob::<D>(&state, &scene, i as u16, &[slot]),
            ))
        })
        .collect();
    rows.sort_by(|a, b| b.1.total_cmp(&a.1));
    for (p, v) in rows {
        ui.add(
            egui::ProgressBar::new(v)
                .desired_width(180.0)
                .text(format!("{p} {v:.2}")),
        );
    }
}

/// The belief over the KB's nodes along the episode: a row per node, a column per step, the
/// cell's brightness its posterior, the current step framed; click a column to seek to it.
fn belief_lane<D: Domain>(
    ui: &mut egui::Ui,
    kb: &KnowledgeBase,
    decisions: &[crate::policy::Decision<D>],
    now: usize,
) -> Option<usize> {
    ui.add_space(4.0);
    ui.label("Belief over the KB's nodes, step by step (click a step to seek):");
    let rows = kb.nodes.len();
    let row_h = 12.0;
    let label_w = kb.nodes.iter().map(|n| n.name.len()).max().unwrap_or(4) as f32 * 7.0 + 8.0;
    let width = ui.available_width().clamp(200.0, 1100.0);
    let (area, resp) = ui.allocate_exact_size(
        egui::vec2(width, row_h * rows as f32 + 4.0),
        egui::Sense::click(),
    );
    let painter = ui.painter_at(area);
    painter.rect_filled(area, 2.0, ui.visuals().extreme_bg_color);
    let steps = decisions.len().max(1);
    let col_w = (area.width() - label_w) / steps as f32;
    let font = egui::FontId::monospace(10.0);
    for (i, n) in kb.nodes.iter().enumerate() {
        let y = area.top() + 2.0 + i as f32 * row_h;
        painter.text(
            egui::pos2(area.left() + 4.0, y + row_h / 2.0),
            egui::Align2::LEFT_CENTER,
            &n.name,
            font.clone(),
            ui.visuals().text_color(),
        );
        for (t, d) in decisions.iter().enumerate() {
            let b = d.belief.get(i).copied().unwrap_or(0.0).clamp(0.0, 1.0);
            if b <= 0.0 {
                continue;
            }
            let c = super::kb_view::BELIEF;
            let cell = egui::Rect::from_min_size(
                egui::pos2(area.left() + label_w + t as f32 * col_w, y),
                egui::vec2(col_w.max(1.0), row_h - 1.0),
            );
            painter.rect_filled(
                cell,
                0.0,
                Color32::from_rgba_unmultiplied(c.r(), c.g(), c.b(), (b * 255.0) as u8),
            );
        }
    }
    let x = area.left() + label_w + now as f32 * col_w;
    painter.rect_stroke(
        egui::Rect::from_min_size(
            egui::pos2(x, area.top()),
            egui::vec2(col_w.max(2.0), area.height()),
        ),
        0.0,
        egui::Stroke::new(1.5, Color32::WHITE),
        egui::StrokeKind::Inside,
    );
    let picked = resp.interact_pointer_pos().filter(|_| resp.clicked())?;
    let t = ((picked.x - area.left() - label_w) / col_w).floor();
    (t >= 0.0).then(|| (t as usize).min(steps - 1))
}

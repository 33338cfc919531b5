//! The workbench driven headlessly (egui_kittest: clicks and queries through the accessibility
//! tree, no display, no GPU) on the real app state.

use abil::app::kb_doc::Item;
use abil::app::{Options, Tab, Workbench};
use abil::babyai::BabyAi;
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use std::path::Path;

fn harness(wb: Workbench) -> Harness<'static, Workbench> {
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(|ui, wb: &mut Workbench| wb.ui(ui), wb)
}

/// A workbench whose files all live in `dir`, editing a copy of the bundled Pickup KB.
fn workbench(dir: &Path) -> (Workbench, std::path::PathBuf) {
    workbench_on(dir, "babyai/pickup.kb")
}

/// A workbench whose files all live in `dir`, editing a copy of the bundled KB `kbs/<kb>`.
fn workbench_on(dir: &Path, kb: &str) -> (Workbench, std::path::PathBuf) {
    let kb_path = dir.join(Path::new(kb).file_name().unwrap());
    if !kb_path.exists() {
        let (_, text) = abil::catalogue::BUNDLED
            .iter()
            .find(|(p, _)| p.ends_with(kb))
            .unwrap();
        std::fs::write(&kb_path, text).unwrap();
    }
    let mut opts = Options::in_dir(dir);
    opts.kb = Some(kb_path.clone());
    (Workbench::new(opts), kb_path)
}

/// The BabyAI inspector of the harness's workbench.
fn inspector<'h>(
    h: &'h Harness<'static, Workbench>,
) -> &'h abil::app::inspector::Inspector<BabyAi> {
    &h.state().panels::<BabyAi>().inspector
}

#[test]
fn kb_editor_add_validate_undo_save_reload() {
    let dir = tempfile::tempdir().unwrap();
    let (wb, kb_path) = workbench(dir.path());
    let mut h = harness(wb);
    h.run_steps(3);
    h.get_by_label("✔ valid");
    let nodes0 = h.state().editor.doc.node_count();
    let edges0 = h.state().editor.doc.edge_count();

    // Add a node: it is selected and its condition is editable.
    h.get_by_label("Add node").click();
    h.run_steps(2);
    assert_eq!(h.state().editor.doc.node_count(), nodes0 + 1);
    assert_eq!(h.state().editor.selected, Some(Item::Node(nodes0)));
    // A condition naming an unknown variable: the checker's error appears inline.
    h.get_by_label("Condition").focus();
    h.run_steps(1);
    h.get_by_label("Condition").type_text(" & holding(zz)");
    h.run_steps(2);
    assert!(!h.state().editor.diagnostics.is_empty());
    assert!(h.query_by_label_contains("problem(s)").is_some());
    assert!(
        h.query_all_by_label_contains("zz").next().is_some(),
        "the diagnostic names the variable"
    );
    // Undo the typing (one step for the whole edit): valid again, the node still there.
    h.get_by_label("Undo").click();
    h.run_steps(2);
    assert!(
        h.state().editor.diagnostics.is_empty(),
        "{:?}",
        h.state().editor.diagnostics
    );
    assert!(h.query_by_label_contains("problem(s)").is_none());
    assert_eq!(h.state().editor.doc.node_count(), nodes0 + 1);

    // Connect: select the new node, press Connect, click the goal node.
    let new_name = h.state().editor.doc.nodes().last().unwrap().name.clone();
    h.get_by_label(&format!("node {new_name}")).click();
    h.run_steps(1);
    h.get_by_label("Connect").click();
    h.run_steps(1);
    h.get_by_label("node goal").click();
    h.run_steps(2);
    assert_eq!(h.state().editor.doc.edge_count(), edges0 + 1);
    assert_eq!(h.state().editor.selected, Some(Item::Edge(edges0)));
    let e = h.state().editor.doc.edges().last().unwrap().clone();
    assert_eq!(
        (e.from.as_str(), e.to.as_str()),
        (new_name.as_str(), "goal")
    );
    // The new edge's placeholder operator `op()` takes no argument: valid as it stands.
    assert!(
        h.state().editor.diagnostics.is_empty(),
        "{:?}",
        h.state().editor.diagnostics
    );

    // Undo / redo the edge.
    h.get_by_label("Undo").click();
    h.run_steps(1);
    assert_eq!(h.state().editor.doc.edge_count(), edges0);
    h.get_by_label("Redo").click();
    h.run_steps(1);
    assert_eq!(h.state().editor.doc.edge_count(), edges0 + 1);
    assert!(h.state().editor.is_dirty());
    // The unsaved edit is already in the draft.
    assert!(dir.path().join("state/kb-draft.json").exists());

    // Save, reload from disk, compare.
    h.get_by_label("Save").click();
    h.run_steps(2);
    assert!(!h.state().editor.is_dirty());
    assert!(
        !dir.path().join("state/kb-draft.json").exists(),
        "saving drops the draft"
    );
    let saved = std::fs::read_to_string(&kb_path).unwrap();
    assert_eq!(saved, h.state().editor.doc.source());
    let kb = abil::catalogue::load_kb(&kb_path).unwrap();
    assert_eq!(kb.nodes.len(), nodes0 + 1);
    assert_eq!(kb.edges.len(), edges0 + 1);
    let (wb2, _) = workbench(dir.path());
    assert_eq!(wb2.editor.doc, h.state().editor.doc);
    assert!(!wb2.editor.restored_draft);
}

#[test]
fn unsaved_edits_survive_a_restart_and_need_confirmation_to_discard() {
    let dir = tempfile::tempdir().unwrap();
    let (wb, kb_path) = workbench(dir.path());
    let original = std::fs::read_to_string(&kb_path).unwrap();
    let mut h = harness(wb);
    h.run_steps(2);
    h.get_by_label("Add node").click();
    h.run_steps(2);
    let edited = h.state().editor.doc.clone();
    drop(h); // the app goes away without saving

    // Next start: the draft comes back, the file is untouched.
    let (wb, _) = workbench(dir.path());
    assert!(wb.editor.restored_draft);
    assert_eq!(wb.editor.doc, edited);
    assert!(wb.editor.is_dirty());
    assert_eq!(std::fs::read_to_string(&kb_path).unwrap(), original);

    // Quitting with unsaved edits asks (the window's close request sets this); Cancel stays.
    let mut h = harness(wb);
    h.run_steps(2);
    h.state_mut().confirm_quit = true;
    h.run_steps(2);
    h.get_by_label("Quit, keep the draft");
    h.get_by_label("Save and quit");
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    assert!(!h.state().confirm_quit);
    assert!(h.state().editor.is_dirty());

    // Opening another KB asks first; Cancel keeps the edits.
    let (p, text) = abil::catalogue::BUNDLED[0];
    h.state_mut().editor.request_open(p, None, text.to_string());
    h.run_steps(2);
    assert!(h.state().editor.confirming());
    h.get_by_label("Cancel").click();
    h.run_steps(2);
    assert!(!h.state().editor.confirming());
    assert_eq!(h.state().editor.doc, edited);
    // Discard: the other KB opens.
    h.state_mut().editor.request_open(p, None, text.to_string());
    h.run_steps(2);
    h.get_by_label("Discard and continue").click();
    h.run_steps(2);
    assert_eq!(h.state().editor.label, p);
    assert!(!h.state().editor.is_dirty());
}

#[test]
fn inspector_scrubs_a_demo_and_reabducts_after_an_edit() {
    let dir = tempfile::tempdir().unwrap();
    let (mut wb, _) = workbench(dir.path());
    wb.tab = Tab::Demos;
    wb.panels_mut::<BabyAi>().inspector.gen_count = 30;
    let mut h = harness(wb);
    // First view: the default dataset is generated, then abduced, both off the UI thread.
    h.run_steps(2);
    h.state_mut().panels_mut::<BabyAi>().inspector.wait();
    h.run_steps(2);
    h.state_mut().panels_mut::<BabyAi>().inspector.wait();
    h.run_steps(2);
    assert!(
        dir.path().join("data/babyai/pickup-basic-30.abd").exists(),
        "the generated dataset is kept"
    );
    let n = h
        .state()
        .panels::<BabyAi>()
        .inspector
        .current()
        .expect("abduced")
        .n_states;
    assert!(n > 2);
    assert_eq!(
        h.state()
            .panels::<BabyAi>()
            .inspector
            .results
            .as_ref()
            .unwrap()
            .1
            .len(),
        30
    );

    // Scrub to the last step: the pseudo-label table follows.
    h.get_by_label("⏭").click();
    h.run_steps(2);
    assert_eq!(h.state().panels::<BabyAi>().inspector.t, n - 1);
    h.get_by_label(&format!("Pseudo-labels at step {}", n - 1));
    // The goal holds at the end: the target's type and colour atoms are labelled true there.
    let r = h
        .state()
        .panels::<BabyAi>()
        .inspector
        .current()
        .unwrap()
        .clone();
    assert!(r.misfit.is_none());
    let true_at_end = (0..r.atoms.len())
        .filter(|&a| r.label[r.cell(a, n - 1)] == 1)
        .count();
    assert!(true_at_end >= 2, "{true_at_end}");

    // Sort by perception errors: worst first.
    h.get_by_label("perception errors").click();
    h.run_steps(2);
    let res = &inspector(&h).results.as_ref().unwrap().1;
    let order = inspector(&h).order().to_vec();
    let errs: Vec<usize> = order.iter().map(|&i| res[i].perception_errors).collect();
    assert!(errs.windows(2).all(|w| w[0] >= w[1]), "{errs:?}");

    // Edit the KB (drop the pickup edge): the results are marked stale, re-abduction misfits every demo.
    h.state_mut().editor.edit(|d| d.delete_edge(1));
    h.run_steps(2);
    assert!(
        h.state().editor.kb.is_none(),
        "goal unreachable is a diagnostic"
    );
    h.state_mut().editor.undo();
    h.state_mut()
        .editor
        .edit(|d| d.node_mut(1).unwrap().condition = "hands-free & facing(o) & is-?T(o)".into());
    h.run_steps(2);
    h.get_by_label("KB edited since this abduction");
    h.get_by_label("Re-abduce").click();
    h.run_steps(1);
    h.state_mut().panels_mut::<BabyAi>().inspector.wait();
    h.run_steps(2);
    assert!(h.query_by_label("KB edited since this abduction").is_none());
    let kb = &inspector(&h).results.as_ref().unwrap().0;
    assert_eq!(
        kb.nodes[1].condition.to_string().matches("is-").count(),
        1,
        "the edited KB was used"
    );
}

#[test]
fn rollout_viewer_plays_the_expert_to_success() {
    let dir = tempfile::tempdir().unwrap();
    let (mut wb, _) = workbench(dir.path());
    wb.tab = Tab::Rollouts;
    wb.panels_mut::<BabyAi>().rollouts.agent = abil::app::rollout::Agent::Expert;
    let mut h = harness(wb);
    h.run_steps(2); // the first view runs the expert
    h.state_mut().panels_mut::<BabyAi>().rollouts.wait();
    h.run_steps(2);
    let r = h
        .state()
        .panels::<BabyAi>()
        .rollouts
        .rollout
        .clone()
        .expect("a rollout");
    assert!(r.success);
    h.get_by_label("⏭").click();
    h.run_steps(2);
    h.get_by_label(&format!("Success after {} actions", r.worlds.len() - 1));
    assert_eq!(h.state().panels::<BabyAi>().rollouts.t, r.worlds.len() - 1);
    // Another task, run from the button.
    h.state_mut()
        .panels_mut::<BabyAi>()
        .rollouts
        .set_task(abil::babyai::Task::Unlock);
    h.get_by_label("Run").click();
    h.run_steps(1);
    h.state_mut().panels_mut::<BabyAi>().rollouts.wait();
    h.run_steps(2);
    let r = h
        .state()
        .panels::<BabyAi>()
        .rollouts
        .rollout
        .clone()
        .unwrap();
    assert!(r.success && r.worlds.len() > 5);
    assert!(
        h.state().panels::<BabyAi>().rollouts.t <= 1,
        "a new rollout plays from its start"
    );
}

#[test]
fn dashboard_plots_a_report_and_names_a_broken_one() {
    let dir = tempfile::tempdir().unwrap();
    let runs = dir.path().join("runs");
    std::fs::create_dir_all(runs.join("a")).unwrap();
    std::fs::create_dir_all(runs.join("b")).unwrap();
    let head = "demos,train_task,task,variant,method,mean,std,grounding,seconds_per_episode\n";
    let mut csv = head.to_string();
    for (d, bc, abil) in [(100, 0.1, 0.7), (500, 0.2, 0.8)] {
        csv += &format!(
            "{d},pickup,pickup,basic,BC,{bc},0,1,0.001\n{d},pickup,pickup,basic,ABIL-BC,{abil},0,1,0.001\n"
        );
    }
    std::fs::write(runs.join("a/table.csv"), csv).unwrap();
    std::fs::write(runs.join("b/table.csv"), format!("{head}100,pickup\n")).unwrap();
    // Another run of the same table (before a KB edit, say), to compare with.
    std::fs::create_dir_all(runs.join("c")).unwrap();
    std::fs::write(
        runs.join("c/table.csv"),
        format!("{head}500,pickup,pickup,basic,ABIL-BC,0.45,0,1,0.001\n"),
    )
    .unwrap();
    let (mut wb, _) = workbench(dir.path());
    wb.tab = Tab::Dashboard;
    let mut h = harness(wb);
    h.run_steps(3);
    assert_eq!(h.state().dashboard.reports.len(), 3);
    assert_eq!(h.state().dashboard.rows.len(), 4);
    h.get_by_label("Success rate (500 demos)");
    h.get_by_label("Success and grounding accuracy vs number of demos");
    // Both budgets' rows are in the table.
    h.get_by_label("0.700");
    h.get_by_label("0.800");
    // Side by side with the other run: its success and the difference, row by row.
    h.state_mut().dashboard.compare_path(&runs.join("c"));
    assert_eq!(h.state().dashboard.compare, Some(2));
    h.run_steps(2);
    h.get_by_label("compared: success");
    // The 500-demo row against the compared run's 500 demos; the 100-demo row against its
    // largest budget (it has no 100).
    assert_eq!(h.get_all_by_label("0.450").count(), 2);
    h.get_by_label("+0.350");
    h.get_by_label("+0.250");
    h.get_by_label(
        "Success rate: this report (500 demos, solid) beside the compared one (500 demos, dim)",
    );
    h.state_mut().dashboard.compare_with(None);
    h.state_mut()
        .dashboard
        .compare_path(&dir.path().join("elsewhere"));
    let err = h.state().dashboard.error.clone().unwrap();
    assert!(
        err.contains("elsewhere/table.csv: not a report under"),
        "{err}"
    );
    h.state_mut().dashboard.open(1);
    h.run_steps(2);
    let err = h.state().dashboard.error.clone().unwrap();
    assert!(
        err.contains("b/table.csv:2") && err.contains("9 comma-separated fields"),
        "{err}"
    );
}

#[test]
fn a_household_kb_brings_up_the_household_inspector_and_rollouts() {
    use abil::envs::minibehavior::MiniBehavior;
    let dir = tempfile::tempdir().unwrap();
    let (mut wb, _) = workbench_on(dir.path(), "minibehavior/sorting-books.kb");
    wb.tab = Tab::Demos;
    wb.panels_mut::<MiniBehavior>().inspector.gen_count = 4;
    let mut h = harness(wb);
    h.run_steps(2);
    assert_eq!(
        h.state().domains[h.state().domain].name(),
        "minibehavior",
        "the shown domain follows the editor's KB"
    );
    for _ in 0..2 {
        h.state_mut().panels_mut::<MiniBehavior>().inspector.wait();
        h.run_steps(2);
    }
    assert!(
        dir.path()
            .join("data/minibehavior/sorting-books-basic-4.abd")
            .exists(),
        "the KB's own task is generated"
    );
    let ins = &h.state().panels::<MiniBehavior>().inspector;
    let (kb, res) = ins.results.as_ref().expect("abduced with the editor's KB");
    assert_eq!(kb.name, "sorting-books");
    assert_eq!(res.len(), 4);
    assert!(res.iter().all(|r| r.misfit.is_none()));
    assert!(
        h.state().panels::<BabyAi>().inspector.dataset.is_none(),
        "the BabyAI inspector was never shown"
    );
    h.get_by_label("⏭").click();
    h.run_steps(2);
    let n = h
        .state()
        .panels::<MiniBehavior>()
        .inspector
        .current()
        .unwrap()
        .n_states;
    h.get_by_label(&format!("Pseudo-labels at step {}", n - 1));
    // The KB's graph under the picture: clicking a node seeks to a step spent in it.
    h.get_by_label("node at-shelf").click();
    h.run_steps(2);
    let ins = &h.state().panels::<MiniBehavior>().inspector;
    let (kb, _) = ins.results.as_ref().unwrap();
    let r = ins.current().unwrap();
    assert_eq!(kb.nodes[r.nodes[ins.t]].name, "at-shelf");

    // The rollout viewer runs the same task; the expert reaches the goal.
    h.state_mut().panels_mut::<MiniBehavior>().rollouts.agent = abil::app::rollout::Agent::Expert;
    h.state_mut().tab = Tab::Rollouts;
    h.run_steps(2);
    h.state_mut().panels_mut::<MiniBehavior>().rollouts.wait();
    h.run_steps(2);
    let rv = &h.state().panels::<MiniBehavior>().rollouts;
    assert_eq!(rv.task, abil::envs::minibehavior::Task::SortingBooks);
    let r = rv.rollout.clone().expect("a rollout");
    assert!(r.success && r.worlds.len() > 10);
    // An object picked on the picture: the expert has no perception to show.
    h.state_mut().panels_mut::<MiniBehavior>().rollouts.picked = Some(0);
    h.run_steps(2);
    let name = <MiniBehavior as abil::domain::Domain>::object_names(&r.worlds[0])
        .into_iter()
        .next()
        .unwrap();
    h.get_by_label(&format!("{name}, as perceived"));
    h.get_by_label("the expert perceives nothing: run a learned agent");
}

#[test]
fn a_tabletop_kb_brings_up_the_table_with_its_arrows_and_crops() {
    use abil::envs::tabletop::Tabletop;
    let dir = tempfile::tempdir().unwrap();
    let (mut wb, _) = workbench_on(dir.path(), "tabletop/place-red-in-green.kb");
    wb.tab = Tab::Demos;
    wb.panels_mut::<Tabletop>().inspector.gen_count = 4;
    let mut h = harness(wb);
    h.run_steps(2);
    assert_eq!(h.state().domains[h.state().domain].name(), "tabletop");
    for _ in 0..2 {
        h.state_mut().panels_mut::<Tabletop>().inspector.wait();
        h.run_steps(2);
    }
    let ins = &h.state().panels::<Tabletop>().inspector;
    let (kb, res) = ins.results.as_ref().expect("abduced with the editor's KB");
    assert_eq!(kb.name, "place-red-in-green");
    assert!(res.len() == 4 && res.iter().all(|r| r.misfit.is_none()));
    h.get_by_label_contains("· next action: pick-place");
    // The oracle's rollout; an object picked on the table shows its crop.
    h.state_mut().panels_mut::<Tabletop>().rollouts.agent = abil::app::rollout::Agent::Expert;
    h.state_mut().tab = Tab::Rollouts;
    h.run_steps(2);
    h.state_mut().panels_mut::<Tabletop>().rollouts.wait();
    h.run_steps(2);
    let r = h
        .state()
        .panels::<Tabletop>()
        .rollouts
        .rollout
        .clone()
        .expect("a rollout");
    assert!(r.success);
    h.state_mut().panels_mut::<Tabletop>().rollouts.picked = Some(0);
    h.run_steps(2);
    h.get_by_label("its crop, as the learners see it");
}

#[test]
fn a_run_trained_from_the_window_lands_on_the_dashboard_and_plays_in_the_rollout_viewer() {
    use abil::policy::Method;
    let dir = tempfile::tempdir().unwrap();
    let (mut wb, _) = workbench(dir.path());
    wb.tab = Tab::Dashboard;
    wb.train.experiment = "babyai".into();
    wb.train.task = "pickup".into();
    wb.train.methods = vec![Method::AbilBc];
    wb.train.demos = 300;
    wb.train.quick = true;
    wb.train.use_editor_kb = true;
    let mut h = harness(wb);
    h.run_steps(2);
    // An edit left unsaved: the run trains with it.
    h.state_mut()
        .editor
        .edit(|d| d.node_mut(0).unwrap().pos = [7.0, 9.0]);
    h.run_steps(2);
    assert!(h.state().editor.is_dirty());
    h.get_by_label("Train a run").click();
    h.run_steps(2);
    h.get_by_label("Train").click();
    h.run_steps(2);
    let f = h.state_mut().wait_training().expect("the run finishes");
    h.run_steps(2);
    let csv = f.dir.join("table.csv");
    assert!(f.dir.join("table.json").exists() && csv.exists());
    let dash = &h.state().dashboard;
    assert_eq!(dash.current.map(|i| &dash.reports[i]), Some(&csv));
    // The dashboard has the run's loss curves: the perception's rounds and each module's epochs,
    // which fall.
    let fits = &dash.curves[0].fits;
    let names: Vec<&str> = fits.iter().map(|f| f.fit.as_str()).collect();
    assert!(names.contains(&"perception"), "{names:?}");
    let modules: Vec<_> = fits
        .iter()
        .filter(|f| f.fit.starts_with("ABIL-BC "))
        .collect();
    assert!(!modules.is_empty(), "{names:?}");
    for m in modules {
        let (first, last) = (m.losses[0], *m.losses.last().unwrap());
        assert!(
            m.losses.len() > 1 && last < first,
            "{}: {:?}",
            m.fit,
            m.losses
        );
    }
    h.get_by_label("Loss per epoch");
    let ckpt = f.dir.join("checkpoints/pickup-seed0");
    let kb = std::fs::read_to_string(ckpt.join("kb.kb")).unwrap();
    assert!(
        kb.contains("@ (7, 9)"),
        "the checkpoint carries the edited KB:\n{kb}"
    );
    // The rollout viewer offers the new checkpoint and plays it with that KB.
    let rv = &mut h.state_mut().panels_mut::<BabyAi>().rollouts;
    assert_eq!(rv.checkpoint, ckpt.display().to_string());
    assert_eq!(rv.agent, abil::app::rollout::Agent::Learned(Method::AbilBc));
    rv.run();
    rv.wait();
    assert!(rv.error.is_none(), "{:?}", rv.error);
    let r = rv.rollout.as_ref().unwrap();
    assert!(r.decisions.iter().all(|d| d.node.is_some()));
    assert!(r.success, "the trained agent picks the object up");
    // Acting on a belief: each step carries the posterior over the KB's nodes, drawn as a lane.
    rv.acting = Some(abil::policy::Acting::Filter);
    rv.run();
    rv.wait();
    let r = rv.rollout.as_ref().unwrap();
    assert!(r.success, "the same agent on its belief");
    let nodes = rv.kb.as_ref().unwrap().nodes.len();
    assert!(r.decisions.iter().all(|d| d.belief.len() == nodes));
    // And what it holds of the object it goes to: its mission's type and colour.
    let first = &r.decisions[0];
    assert!(first.posterior.len() >= 2, "{:?}", first.posterior);
    h.state_mut().tab = Tab::Rollouts;
    h.run_steps(3);
    h.get_by_label("Belief over the KB's nodes, step by step (click a step to seek):");
    h.get_by_label("belief about the bound objects");
}

#[test]
fn cancelling_a_run_from_the_window_writes_no_report() {
    let dir = tempfile::tempdir().unwrap();
    let (mut wb, _) = workbench(dir.path());
    wb.train.demos = 400;
    wb.train.start(wb.domains[0].train_fn(), None);
    assert!(wb.train.busy());
    wb.train.cancel();
    assert!(wb.wait_training().is_none());
    assert_eq!(wb.train.error.as_deref(), Some("pickup: cancelled"));
    let written: Vec<_> = std::fs::read_dir(dir.path().join("runs"))
        .map(|rd| rd.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    assert!(
        written.iter().all(|d| !d.join("table.json").exists()),
        "{written:?}"
    );
}

//! Rerun timelines: a demonstration with its abduced pseudo-labels, a whole dataset's abduction, and
//! policy rollouts, written to `.rrd` files with a blueprint that lays out the views.
//!
//! Timelines: `step` (the state index within a demo or episode) and `episode` (the demo or episode
//! index, for multi-demo recordings). Entity paths (documented in the README):
//! - `world/grid` the rendered grid (Image), `world/objects` object boxes with their names,
//!   `world/robot` the robot (Points2D), `world/action` the next action's reach where the domain
//!   draws one (Arrows2D: the tabletop's pick → place or push), `crops/<object>` each object's crop
//!   where the learners see one (Image: the tabletop's 24 × 24);
//! - `kb/node`, `kb/operator` the KB node and the operator executing (StateChange lanes),
//!   `kb/objects` the bound objects (TextLog);
//! - `atoms/<predicate>/<objects>/{perceived,label,truth}` per learned ground atom: perceived
//!   probability, abduced label (0/1, absent where none) and ground truth as scalar series;
//!   `labels/<predicate>/<objects>` the abduced label as a StateChange lane;
//! - `actions` the action taken (TextLog), `policy/p/<action>` the acting module's probabilities,
//!   `summary` fit cost, errors and success (TextLog).
//!
//! Architecture invariant: a thin layer over the core types; nothing here decides anything.

use crate::abduce::inspect::{Inspection, NO_LABEL};
use crate::demos::Demo;
use crate::domain::Domain;
use crate::eval::Rollout;
use crate::kb::KnowledgeBase;
use rerun::blueprint::{
    Blueprint, Horizontal, Spatial2DView, StateTimelineView, TextLogView, TimeSeriesView, Vertical,
};
use rerun::{RecordingStream, RecordingStreamResult};
use std::path::Path;

/// The layout sent with every recording: the grid on the left; label lanes, atom series and the
/// action log on the right.
pub fn blueprint() -> Blueprint {
    Blueprint::new(Horizontal::new([
        Vertical::new([
            Spatial2DView::new("grid").with_origin("/world").into(),
            TextLogView::new("actions")
                .with_contents(["/actions", "/kb/objects", "/summary"])
                .into(),
        ])
        .with_row_shares([3.0, 1.0])
        .into(),
        Vertical::new([
            StateTimelineView::new("KB and labels")
                .with_contents(["/kb/node", "/kb/operator", "/labels/**"])
                .into(),
            TimeSeriesView::new("atoms").with_origin("/atoms").into(),
            TimeSeriesView::new("policy").with_origin("/policy").into(),
        ])
        .into(),
    ]))
}

/// A stream writing to `path` (its folder created), with the blueprint attached.
pub fn to_file(app: &'static str, path: &Path) -> RecordingStreamResult<RecordingStream> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        let _ = std::fs::create_dir_all(dir);
    }
    rerun::RecordingStreamBuilder::new(app)
        .with_blueprint(blueprint())
        .save(path)
}

/// `is-red(key:0)` → `is-red/key_0`: entity-path safe parts.
fn atom_path(name: &str) -> String {
    let clean = |s: &str| -> String {
        s.trim()
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || c == '-' {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    match name.split_once('(') {
        Some((p, rest)) => {
            let args: Vec<String> = rest.trim_end_matches(')').split(',').map(clean).collect();
            format!("{}/{}", clean(p), args.join("/"))
        }
        None => clean(name),
    }
}

fn log_world<D: Domain>(
    rec: &RecordingStream,
    w: &D::World,
    names: &[String],
) -> RecordingStreamResult<()> {
    let img = D::render(w);
    rec.log(
        "world/grid",
        &rerun::Image::from_rgba32(img.pixels, [img.width, img.height]),
    )?;
    let overlay = D::overlay(w);
    let (mut mins, mut sizes, mut labels) = (Vec::new(), Vec::new(), Vec::new());
    for (id, [x, y, width, height]) in overlay.objects {
        mins.push((x, y));
        sizes.push((width, height));
        labels.push(names.get(id).cloned().unwrap_or_default());
    }
    rec.log(
        "world/objects",
        &rerun::Boxes2D::from_mins_and_sizes(mins, sizes).with_labels(labels),
    )?;
    if let Some(([x, y], r)) = overlay.agent {
        rec.log(
            "world/robot",
            &rerun::Points2D::new([(x, y)]).with_radii([r]),
        )?;
    }
    // Each object's crop, where the domain's learners see one (the tabletop's).
    if D::spec().scene.crop.is_none() {
        return Ok(());
    }
    let scene = D::scene(&D::observe(w));
    for o in &scene.objects {
        if let Some(c) = &o.crop {
            let name = names.get(o.id as usize).cloned().unwrap_or_default();
            rec.log(
                format!("crops/{}", atom_path(&name)),
                &rerun::Image::from_rgba32(c.pixels.clone(), [c.width, c.height]),
            )?;
        }
    }
    Ok(())
}

/// The next action's reach (`Domain::action_arrow`) at `world/action`, cleared after the last
/// step that had one.
fn log_arrow<D: Domain>(
    rec: &RecordingStream,
    action: Option<D::Action>,
    had: &mut bool,
) -> RecordingStreamResult<()> {
    match action.and_then(D::action_arrow) {
        Some((a, b)) => {
            *had = true;
            rec.log(
                "world/action",
                &rerun::Arrows2D::from_vectors([(b[0] - a[0], b[1] - a[1])])
                    .with_origins([(a[0], a[1])]),
            )
        }
        None if *had => {
            *had = false;
            rec.log("world/action", &rerun::Clear::flat())
        }
        None => Ok(()),
    }
}

/// Logs one demo on the current `episode` (if any): grid, actions and, with an inspection, the KB
/// path and every atom's perceived / abduced / true values.
pub fn demo<D: Domain>(
    rec: &RecordingStream,
    demo: &Demo<D>,
    kb: Option<&KnowledgeBase>,
    inspection: Option<&Inspection>,
) -> RecordingStreamResult<()> {
    let worlds = demo.replay();
    let names = demo.object_names();
    let mut had = false;
    for (t, w) in worlds.iter().enumerate() {
        rec.set_time_sequence("step", t as i64);
        log_world::<D>(rec, w, &names)?;
        log_arrow::<D>(rec, demo.actions.get(t).copied(), &mut had)?;
        if let Some(&a) = demo.actions.get(t) {
            rec.log("actions", &rerun::TextLog::new(D::action_name(a)))?;
        }
        let (Some(kb), Some(ins)) = (kb, inspection) else {
            continue;
        };
        if let Some(&n) = ins.nodes.get(t) {
            rec.log(
                "kb/node",
                &rerun::StateChange::single(kb.nodes[n].name.as_str()),
            )?;
        }
        if let Some(&e) = ins.ops.get(t) {
            rec.log(
                "kb/operator",
                &rerun::StateChange::single(kb.edges[e].label()),
            )?;
        }
        for (a, row) in ins.atoms.iter().enumerate() {
            let c = ins.cell(a, t);
            let base = format!("atoms/{}", atom_path(&row.name));
            rec.log(
                format!("{base}/perceived"),
                &rerun::Scalars::single(ins.prob[c] as f64),
            )?;
            rec.log(
                format!("{base}/truth"),
                &rerun::Scalars::single(ins.truth[c] as u8 as f64),
            )?;
            if ins.label[c] != NO_LABEL {
                rec.log(
                    format!("{base}/label"),
                    &rerun::Scalars::single(ins.label[c] as f64),
                )?;
                let lane = if ins.label[c] == 1 { "true" } else { "false" };
                rec.log(
                    format!("labels/{}", atom_path(&row.name)),
                    &rerun::StateChange::single(lane),
                )?;
            }
        }
    }
    if let Some(ins) = inspection {
        let text = match &ins.misfit {
            Some(m) => format!("misfit: {m}"),
            None => format!(
                "fit cost {:.3}; perception errors {}; label errors {}",
                ins.cost, ins.perception_errors, ins.label_errors
            ),
        };
        rec.log("summary", &rerun::TextLog::new(text))?;
    }
    Ok(())
}

/// Logs one rollout on the current `episode`: grid, decisions (node, operator, bound objects,
/// action and its probabilities, and the belief over the KB's nodes when the policy keeps one:
/// `kb/belief/<node>`, `nodes` the KB's node names in file order) and the outcome.
pub fn rollout<D: Domain>(
    rec: &RecordingStream,
    r: &Rollout<D>,
    nodes: &[String],
) -> RecordingStreamResult<()> {
    let names = r.worlds.first().map(D::object_names).unwrap_or_default();
    let mut had = false;
    for (t, w) in r.worlds.iter().enumerate() {
        rec.set_time_sequence("step", t as i64);
        log_world::<D>(rec, w, &names)?;
        log_arrow::<D>(rec, r.decisions.get(t).and_then(|d| d.action), &mut had)?;
        let Some(d) = r.decisions.get(t) else {
            continue;
        };
        if let Some(n) = &d.node {
            rec.log("kb/node", &rerun::StateChange::single(n.as_str()))?;
        }
        if let Some(o) = &d.operator {
            rec.log("kb/operator", &rerun::StateChange::single(o.as_str()))?;
        }
        if !d.objects.is_empty() {
            rec.log("kb/objects", &rerun::TextLog::new(d.objects_text(&names)))?;
        }
        if let Some(a) = d.action {
            rec.log("actions", &rerun::TextLog::new(D::action_name(a)))?;
        }
        for (a, p) in &d.probs {
            rec.log(format!("policy/p/{a}"), &rerun::Scalars::single(*p as f64))?;
        }
        for (n, b) in nodes.iter().zip(&d.belief) {
            rec.log(format!("kb/belief/{n}"), &rerun::Scalars::single(*b as f64))?;
        }
        if !d.posterior.is_empty() {
            rec.log(
                "kb/posterior",
                &rerun::TextLog::new(d.posterior_text(&names)),
            )?;
        }
    }
    let text = format!(
        "{}: {} after {} actions",
        D::mission_text(&r.mission),
        if r.success { "success" } else { "failure" },
        r.decisions.len()
    );
    rec.log("summary", &rerun::TextLog::new(text))
}

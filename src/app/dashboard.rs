//! The evaluation dashboard: the reports `abil table` writes (`runs/*/table.csv`) as a table and as
//! plots: success per task and method, and success and grounding accuracy against the number of
//! demos when the report holds a data-budget sweep; and the loss curve of every fit of a run (from
//! the `table.json` beside the CSV), the compared run's dimmed beside them.

use crate::eval::table::FitCurve;
use egui::Color32;
use egui_plot::{Bar, BarChart, Legend, Line, LineStyle, Plot, PlotPoints};
use std::path::{Path, PathBuf};

/// The loss curves of one training task at one data budget.
#[derive(Clone, Debug, PartialEq)]
pub struct CurveGroup {
    pub demos: u64,
    pub task: String,
    pub fits: Vec<FitCurve>,
}

impl CurveGroup {
    fn seeds(&self) -> Vec<u64> {
        let mut s: Vec<u64> = self.fits.iter().map(|f| f.seed).collect();
        s.dedup();
        s
    }
}

/// The curves in the `table.json` beside a `table.csv`: none when there is no such file or it
/// keeps none (a report written before curves were kept); an error naming the file when it is
/// not a report.
pub fn read_curves(csv: &Path) -> Result<Vec<CurveGroup>, String> {
    #[derive(serde::Deserialize)]
    struct Doc {
        runs: Vec<Run>,
    }
    #[derive(serde::Deserialize)]
    struct Run {
        demos: u64,
        reports: Vec<Report>,
    }
    #[derive(serde::Deserialize)]
    struct Report {
        task: String,
        #[serde(default)]
        fits: Vec<FitCurve>,
    }
    let p = csv.with_file_name("table.json");
    let Ok(text) = std::fs::read_to_string(&p) else {
        return Ok(Vec::new());
    };
    let doc: Doc = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", p.display()))?;
    Ok(doc
        .runs
        .into_iter()
        .flat_map(|run| {
            run.reports.into_iter().map(move |r| CurveGroup {
                demos: run.demos,
                task: r.task,
                fits: r.fits,
            })
        })
        .filter(|g| !g.fits.is_empty())
        .collect())
}

/// One row of `table.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    pub demos: u64,
    pub train_task: String,
    pub task: String,
    pub variant: String,
    pub method: String,
    pub mean: f64,
    pub std: f64,
    pub grounding: f64,
    pub seconds_per_episode: f64,
}

/// Parses `table.csv`; a malformed line is an error naming it.
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        let bad = || format!("{file}:{}: expected 9 comma-separated fields", i + 1);
        if f.len() != 9 {
            return Err(bad());
        }
        let num = |s: &str| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("{file}:{}: `{s}` is not a number", i + 1))
        };
        rows.push(Row {
            demos: num(f[0])? as u64,
            train_task: f[1].into(),
            task: f[2].into(),
            variant: f[3].into(),
            method: f[4].into(),
            mean: num(f[5])?,
            std: num(f[6])?,
            grounding: num(f[7])?,
            seconds_per_episode: num(f[8])?,
        });
    }
    Ok(rows)
}

pub struct Dashboard {
    pub runs_dir: PathBuf,
    pub reports: Vec<PathBuf>,
    pub current: Option<usize>,
    pub rows: Vec<Row>,
    pub error: Option<String>,
    /// A second report shown beside the first (before and after a KB edit, say).
    pub compare: Option<usize>,
    compare_rows: Vec<Row>,
    /// The shown report's loss curves, and the compared one's.
    pub curves: Vec<CurveGroup>,
    compare_curves: Vec<CurveGroup>,
    /// Which group and seed the loss plot shows.
    pub curve_pick: (usize, u64),
    scanned: bool,
}

impl Dashboard {
    pub fn new(runs_dir: PathBuf) -> Dashboard {
        Dashboard {
            runs_dir,
            reports: Vec::new(),
            current: None,
            rows: Vec::new(),
            error: None,
            compare: None,
            compare_rows: Vec::new(),
            curves: Vec::new(),
            compare_curves: Vec::new(),
            curve_pick: (0, 0),
            scanned: false,
        }
    }

    /// Finds `table.csv` files under the runs folder (two levels deep).
    pub fn scan(&mut self) {
        self.scanned = true;
        let mut found = Vec::new();
        let mut visit = |d: &Path| {
            if let Ok(rd) = std::fs::read_dir(d) {
                for e in rd.flatten() {
                    let p = e.path().join("table.csv");
                    if p.is_file() {
                        found.push(p);
                    }
                }
            }
        };
        visit(&self.runs_dir);
        found.sort();
        self.reports = found;
        if self.current.is_none() && !self.reports.is_empty() {
            // The main job's report first, when there is one.
            let main = self
                .reports
                .iter()
                .position(|p| p.parent().is_some_and(|d| d.ends_with("table-babyai")))
                .unwrap_or(0);
            self.open(main);
        }
    }

    pub fn open(&mut self, i: usize) {
        let Some(p) = self.reports.get(i) else { return };
        self.current = Some(i);
        match read_report(p) {
            Ok(rows) => {
                self.rows = rows;
                self.error = None;
            }
            Err(e) => {
                self.rows.clear();
                self.error = Some(e);
            }
        }
        self.curves = read_curves(p).unwrap_or_else(|e| {
            self.error = Some(e);
            Vec::new()
        });
        let seed = self.curves.first().and_then(|g| g.seeds().first().copied());
        self.curve_pick = (0, seed.unwrap_or(0));
    }

    /// Shows report `i` beside the current one (`None`: alone).
    pub fn compare_with(&mut self, i: Option<usize>) {
        self.compare = i;
        self.compare_rows.clear();
        self.compare_curves.clear();
        let Some(p) = i.and_then(|i| self.reports.get(i)) else {
            return;
        };
        match read_report(p) {
            Ok(rows) => self.compare_rows = rows,
            Err(e) => {
                self.compare = None;
                self.error = Some(e);
                return;
            }
        }
        match read_curves(p) {
            Ok(c) => self.compare_curves = c,
            Err(e) => self.error = Some(e),
        }
    }

    /// Compares with the report at `p` (a `table.csv` or the folder holding one); an error on the
    /// dashboard when the runs folder has no such report.
    pub fn compare_path(&mut self, p: &Path) {
        if !self.scanned {
            self.scan();
        }
        let csv = if p.extension().is_some_and(|e| e == "csv") {
            p.to_path_buf()
        } else {
            p.join("table.csv")
        };
        let same = |r: &PathBuf| match (r.canonicalize(), csv.canonicalize()) {
            (Ok(a), Ok(b)) => a == b,
            _ => *r == csv,
        };
        match self.reports.iter().position(same) {
            Some(i) => self.compare_with(Some(i)),
            None => {
                self.error = Some(format!(
                    "{}: not a report under {} (compare needs a table.csv there)",
                    csv.display(),
                    self.runs_dir.display()
                ))
            }
        }
    }

    pub fn ui(&mut self, ui: &mut egui::Ui) {
        if !self.scanned {
            self.scan();
        }
        ui.horizontal(|ui| {
            if let Some(Some(i)) = report_picker(ui, "report", &self.reports, self.current, None) {
                self.open(i);
            }
            if let Some(c) = report_picker(
                ui,
                "compare with",
                &self.reports,
                self.compare,
                Some("none"),
            ) {
                self.compare_with(c);
            }
            if ui.button("Rescan").clicked() {
                self.scan();
            }
        });
        if let Some(e) = &self.error {
            ui.colored_label(Color32::from_rgb(220, 80, 80), e);
        }
        if self.rows.is_empty() {
            ui.label(format!(
                "No report under {} yet. `abil table babyai --quick` writes one (runs/table-babyai/table.csv).",
                self.runs_dir.display()
            ));
            return;
        }
        egui::ScrollArea::vertical().show(ui, |ui| {
            self.success_plot(ui);
            self.budget_plot(ui);
            self.loss_plot(ui);
            ui.add_space(8.0);
            egui::Grid::new("report-table")
                .striped(true)
                .show(ui, |ui| {
                    for h in [
                        "demos",
                        "task",
                        "variant",
                        "method",
                        "success",
                        "± std",
                        "grounding",
                        "ms / episode",
                    ] {
                        ui.strong(h);
                    }
                    let comparing = !self.compare_rows.is_empty();
                    if comparing {
                        ui.strong("compared: success");
                        ui.strong("Δ");
                    }
                    ui.end_row();
                    for r in &self.rows {
                        ui.label(r.demos.to_string());
                        ui.label(&r.task);
                        ui.label(&r.variant);
                        ui.label(&r.method);
                        ui.label(format!("{:.3}", r.mean));
                        ui.label(format!("{:.3}", r.std));
                        ui.label(format!("{:.3}", r.grounding));
                        ui.label(format!("{:.2}", r.seconds_per_episode * 1e3));
                        if comparing {
                            let o = self.compared_row(r);
                            match o {
                                Some(o) => {
                                    ui.label(format!("{:.3}", o.mean));
                                    ui.label(format!("{:+.3}", r.mean - o.mean));
                                }
                                None => {
                                    ui.label("—");
                                    ui.label("");
                                }
                            }
                        }
                        ui.end_row();
                    }
                });
        });
    }

    /// The compared report's row for `r`'s task, variant and method: at `r`'s budget when it has
    /// that one, else at its largest (two runs with different numbers of demos compare).
    fn compared_row(&self, r: &Row) -> Option<&Row> {
        at_budget(
            self.compare_rows
                .iter()
                .filter(|o| o.task == r.task && o.variant == r.variant && o.method == r.method),
            r.demos,
            |o| o.demos,
        )
    }

    fn methods(&self) -> Vec<String> {
        let mut m: Vec<String> = Vec::new();
        for r in &self.rows {
            if !m.contains(&r.method) {
                m.push(r.method.clone());
            }
        }
        m
    }

    /// Success per task/variant, one bar group per row of the paper's table, one colour per method
    /// (largest budget only).
    fn success_plot(&self, ui: &mut egui::Ui) {
        let budget = self.rows.iter().map(|r| r.demos).max().unwrap_or(0);
        let rows: Vec<&Row> = self.rows.iter().filter(|r| r.demos == budget).collect();
        // The compared report at its own largest budget, dimmed beside each of this one's bars.
        let other_budget = self.compare_rows.iter().map(|r| r.demos).max().unwrap_or(0);
        let other: Vec<&Row> = self
            .compare_rows
            .iter()
            .filter(|r| r.demos == other_budget)
            .collect();
        let mut groups: Vec<String> = Vec::new();
        for r in rows.iter().chain(&other) {
            let g = format!("{}-{}", r.task, r.variant);
            if !groups.contains(&g) {
                groups.push(g);
            }
        }
        let mut methods = self.methods();
        for r in &other {
            if !methods.contains(&r.method) {
                methods.push(r.method.clone());
            }
        }
        let series: Vec<(&[&Row], &str, u8)> = if other.is_empty() {
            vec![(&rows[..], "", 255)]
        } else {
            vec![
                (&rows[..], " (this)", 255),
                (&other[..], " (compared)", 110),
            ]
        };
        let w = 0.8 / (methods.len() * series.len()).max(1) as f64;
        if other.is_empty() {
            ui.strong(format!("Success rate ({budget} demos)"));
        } else {
            ui.strong(format!(
                "Success rate: this report ({budget} demos, solid) beside the compared one ({other_budget} demos, dim)"
            ));
        }
        let labels = groups.clone();
        Plot::new("success")
            .height(220.0)
            .legend(Legend::default())
            .include_y(0.0)
            .include_y(1.0)
            .allow_scroll(false)
            .x_axis_formatter(move |m, _| {
                let i = m.value.round();
                if (m.value - i).abs() < 1e-6 && i >= 0.0 {
                    labels.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .show(ui, |p| {
                for (k, m) in methods.iter().enumerate() {
                    for (j, (rows, suffix, alpha)) in series.iter().enumerate() {
                        let slot = (k * series.len() + j) as f64;
                        let bars: Vec<Bar> = rows
                            .iter()
                            .filter(|r| r.method == *m)
                            .filter_map(|r| {
                                let g = groups
                                    .iter()
                                    .position(|g| *g == format!("{}-{}", r.task, r.variant))?;
                                let x = g as f64 - 0.4 + w * (slot + 0.5);
                                Some(
                                    Bar::new(x, r.mean)
                                        .width(w * 0.95)
                                        .name(format!("{m}{suffix} {}", groups[g])),
                                )
                            })
                            .collect();
                        let c = super::widgets::palette(k);
                        let c = Color32::from_rgba_unmultiplied(c.r(), c.g(), c.b(), *alpha);
                        p.bar_chart(BarChart::new(format!("{m}{suffix}"), bars).color(c));
                    }
                }
            });
    }

    /// The shown group and seed's loss curves, one line per fit (x: epoch, or round for the
    /// perception), with the compared report's curves of the same task, budget, seed and fit
    /// dashed beside them.
    fn loss_plot(&mut self, ui: &mut egui::Ui) {
        ui.add_space(8.0);
        if self.curves.is_empty() {
            ui.weak("No loss curves in this report (written before curves were kept, or by a merge of such reports).");
            return;
        }
        let (mut gi, mut seed) = self.curve_pick;
        gi = gi.min(self.curves.len() - 1);
        ui.horizontal(|ui| {
            ui.strong("Loss per epoch");
            let name = |g: &CurveGroup| format!("{} · {} demos", g.task, g.demos);
            egui::ComboBox::from_id_salt("curve-group")
                .selected_text(name(&self.curves[gi]))
                .show_ui(ui, |ui| {
                    for (i, g) in self.curves.iter().enumerate() {
                        ui.selectable_value(&mut gi, i, name(g));
                    }
                });
            let seeds = self.curves[gi].seeds();
            if !seeds.contains(&seed) {
                seed = seeds.first().copied().unwrap_or(0);
            }
            egui::ComboBox::from_id_salt("curve-seed")
                .selected_text(format!("seed {seed}"))
                .show_ui(ui, |ui| {
                    for s in seeds {
                        ui.selectable_value(&mut seed, s, format!("seed {s}"));
                    }
                });
        });
        self.curve_pick = (gi, seed);
        let g = &self.curves[gi];
        // The compared run's curves of the same task, at the same budget when it has it.
        let other = at_budget(
            self.compare_curves.iter().filter(|o| o.task == g.task),
            g.demos,
            |o| o.demos,
        );
        if let Some(o) = other {
            ui.weak(format!(
                "solid: this report; dashed: the compared one ({} · {} demos)",
                o.task, o.demos
            ));
        }
        let points = |f: &FitCurve| -> PlotPoints {
            f.losses
                .iter()
                .enumerate()
                .map(|(e, &l)| [(e + 1) as f64, l as f64])
                .collect::<Vec<_>>()
                .into()
        };
        Plot::new("losses")
            .height(220.0)
            .legend(Legend::default())
            .include_y(0.0)
            .allow_scroll(false)
            .x_axis_label("epoch (perception: round)")
            .show(ui, |p| {
                for (k, f) in g.fits.iter().filter(|f| f.seed == seed).enumerate() {
                    let c = super::widgets::palette(k);
                    p.line(Line::new(f.fit.clone(), points(f)).color(c).width(2.0));
                    let twin = other
                        .and_then(|o| o.fits.iter().find(|x| x.seed == seed && x.fit == f.fit));
                    if let Some(t) = twin {
                        let dim = Color32::from_rgba_unmultiplied(c.r(), c.g(), c.b(), 130);
                        p.line(
                            Line::new(format!("{} (compared)", f.fit), points(t))
                                .color(dim)
                                .style(LineStyle::dashed_loose())
                                .width(1.5),
                        );
                    }
                }
            });
    }

    /// Success and grounding against the number of demos, when the report is a budget sweep.
    fn budget_plot(&self, ui: &mut egui::Ui) {
        let mut budgets: Vec<u64> = self.rows.iter().map(|r| r.demos).collect();
        budgets.sort_unstable();
        budgets.dedup();
        if budgets.len() < 2 {
            return;
        }
        ui.strong("Success and grounding accuracy vs number of demos");
        let methods = self.methods();
        let mut series: Vec<(String, Vec<[f64; 2]>)> = Vec::new();
        for m in &methods {
            let mut by_variant: Vec<String> = self
                .rows
                .iter()
                .filter(|r| r.method == *m)
                .map(|r| format!("{}-{}", r.task, r.variant))
                .collect();
            by_variant.sort();
            by_variant.dedup();
            for v in by_variant {
                let pts = budgets
                    .iter()
                    .filter_map(|&b| {
                        self.rows
                            .iter()
                            .find(|r| {
                                r.demos == b
                                    && r.method == *m
                                    && format!("{}-{}", r.task, r.variant) == v
                            })
                            .map(|r| [b as f64, r.mean])
                    })
                    .collect();
                series.push((format!("{m} {v}"), pts));
            }
        }
        let mut grounding: Vec<[f64; 2]> = Vec::new();
        for &b in &budgets {
            if let Some(r) = self.rows.iter().find(|r| r.demos == b) {
                grounding.push([b as f64, r.grounding]);
            }
        }
        Plot::new("budgets")
            .height(220.0)
            .legend(Legend::default())
            .include_y(0.0)
            .include_y(1.0)
            .allow_scroll(false)
            .show(ui, |p| {
                for (k, (name, pts)) in series.into_iter().enumerate() {
                    p.line(
                        Line::new(name, PlotPoints::from(pts))
                            .color(super::widgets::palette(k))
                            .width(2.0),
                    );
                }
                p.line(
                    Line::new("grounding accuracy", PlotPoints::from(grounding))
                        .color(Color32::WHITE)
                        .width(2.0),
                );
            });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_come_from_the_json_beside_the_csv() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("table.csv");
        assert_eq!(read_curves(&csv).unwrap(), Vec::new(), "no JSON: no curves");
        let json = r#"{"config": {}, "runs": [{"demos": 50, "reports": [
            {"task": "pickup", "fits": [{"seed": 0, "fit": "BC", "losses": [1.0, 0.5]}]},
            {"task": "old"}]}]}"#;
        std::fs::write(dir.path().join("table.json"), json).unwrap();
        let c = read_curves(&csv).unwrap();
        assert_eq!(c.len(), 1, "a report without curves adds no group");
        assert_eq!((c[0].demos, c[0].task.as_str()), (50, "pickup"));
        assert_eq!(c[0].fits[0].losses, vec![1.0, 0.5]);
        std::fs::write(dir.path().join("table.json"), "{").unwrap();
        let e = read_curves(&csv).unwrap_err();
        assert!(e.contains("table.json"), "{e}");
    }

    #[test]
    fn csv_rows_and_errors() {
        let text = "demos,train_task,task,variant,method,mean,std,grounding,seconds_per_episode\n\
                    500,pickup,pickup,basic,BC,0.5,0.1,1.0,0.001\n";
        let rows = parse_csv(text, "t.csv").unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].method, "BC");
        let err = parse_csv("h\n1,2,3\n", "t.csv").unwrap_err();
        assert!(err.contains("t.csv:2"), "{err}");
        let err = parse_csv("h\n1,p,p,b,BC,x,0,0,0\n", "t.csv").unwrap_err();
        assert!(err.contains("`x` is not a number"), "{err}");
    }
}

/// Of `items`, the one at budget `demos`, else the one at the largest budget.
fn at_budget<'a, T>(
    items: impl Iterator<Item = &'a T> + Clone,
    demos: u64,
    budget: impl Fn(&T) -> u64,
) -> Option<&'a T> {
    items
        .clone()
        .find(|o| budget(o) == demos)
        .or_else(|| items.max_by_key(|o| budget(o)))
}

/// A report file's rows.
fn read_report(p: &std::path::Path) -> Result<Vec<Row>, String> {
    std::fs::read_to_string(p)
        .map_err(|e| format!("{}: {e}", p.display()))
        .and_then(|t| parse_csv(&t, &p.display().to_string()))
}

/// A combo box over `reports` with `selected` shown (and a `none` entry when given); returns the
/// pick when the user made one.
fn report_picker(
    ui: &mut egui::Ui,
    label: &str,
    reports: &[PathBuf],
    selected: Option<usize>,
    none: Option<&str>,
) -> Option<Option<usize>> {
    let text = selected
        .and_then(|i| reports.get(i))
        .map_or(none.unwrap_or("no report").to_string(), |p| {
            p.display().to_string()
        });
    let mut pick = None;
    egui::ComboBox::from_label(label)
        .selected_text(text)
        .show_ui(ui, |ui| {
            if let Some(n) = none
                && ui.selectable_label(selected.is_none(), n).clicked()
            {
                pick = Some(None);
            }
            for (i, p) in reports.iter().enumerate() {
                if ui
                    .selectable_label(selected == Some(i), p.display().to_string())
                    .clicked()
                {
                    pick = Some(Some(i));
                }
            }
        });
    pick
}

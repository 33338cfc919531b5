//! The evaluation dashboard: the reports `abil table` writes (`runs/*/table.csv`) as a table and as
//! plots: success per task and method, and success and grounding accuracy against the number of
//! demos when the report holds a data-budget sweep.

use egui::Color32;
use egui_plot::{Bar, BarChart, Legend, Line, Plot, PlotPoints};
use std::path::{Path, PathBuf};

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
    }

    /// Shows report `i` beside the current one (`None`: alone).
    pub fn compare_with(&mut self, i: Option<usize>) {
        self.compare = i;
        self.compare_rows.clear();
        let Some(p) = i.and_then(|i| self.reports.get(i)) else {
            return;
        };
        match read_report(p) {
            Ok(rows) => self.compare_rows = rows,
            Err(e) => {
                self.compare = None;
                self.error = Some(e);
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
                            let o = self.compare_rows.iter().find(|o| {
                                o.demos == r.demos
                                    && o.task == r.task
                                    && o.variant == r.variant
                                    && o.method == r.method
                            });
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

//! The inspector's demo list: every demo with its fit cost and perception and label errors once
//! abduced, the totals, and the sort (by index, cost, perception errors or label errors; worst
//! first); click a demo to inspect it.

use super::{Inspector, SortKey};
use crate::demos::Dataset;
use crate::domain::Domain;

impl<D: Domain> Inspector<D> {
    pub(super) fn demo_list(&mut self, ui: &mut egui::Ui, ds: &Dataset<D>) {
        ui.strong(format!(
            "{} demos · {}",
            ds.demos.len(),
            D::task_name(ds.header.task)
        ));
        let Some((_, res)) = &self.results else {
            ui.label("Press Abduce to fit the demos to the KB.");
            for i in 0..ds.demos.len().min(200) {
                if ui
                    .selectable_label(
                        self.selected == i,
                        format!("#{i}  ({} steps)", ds.demos[i].len()),
                    )
                    .clicked()
                {
                    self.select(i);
                }
            }
            return;
        };
        let fitted = res.iter().filter(|r| r.misfit.is_none()).count();
        let perr: usize = res.iter().map(|r| r.perception_errors).sum();
        let lerr: usize = res.iter().map(|r| r.label_errors).sum();
        let total = res.len();
        ui.label(format!(
            "fitted {fitted}/{total}; perception errors {perr}; label errors {lerr}"
        ));
        ui.horizontal(|ui| {
            ui.label("Sort:");
            let before = self.sort;
            ui.selectable_value(&mut self.sort, SortKey::Index, "#");
            ui.selectable_value(&mut self.sort, SortKey::Cost, "fit cost");
            ui.selectable_value(
                &mut self.sort,
                SortKey::PerceptionErrors,
                "perception errors",
            );
            ui.selectable_value(&mut self.sort, SortKey::LabelErrors, "label errors");
            if self.sort != before {
                self.resort();
            }
        });
        if self.order.len() != total {
            self.resort();
        }
        let Some((_, res)) = &self.results else {
            return;
        };
        let row_h = ui.text_style_height(&egui::TextStyle::Body) + 4.0;
        let order = self.order.clone();
        let mut pick = None;
        egui::ScrollArea::vertical().show_rows(ui, row_h, order.len(), |ui, range| {
            for &i in &order[range] {
                let r = &res[i];
                let text = match &r.misfit {
                    Some(_) => format!("#{i:<4} misfit"),
                    None => format!(
                        "#{i:<4} cost {:>6.1} perc {:>4} label {:>3}",
                        r.cost, r.perception_errors, r.label_errors
                    ),
                };
                if ui
                    .selectable_label(self.selected == i, egui::RichText::new(text).monospace())
                    .clicked()
                {
                    pick = Some(i);
                }
            }
        });
        if let Some(i) = pick {
            self.select(i);
        }
    }
}

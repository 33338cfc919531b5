//! Long work off the UI thread: a job runs on its own thread, reports progress through atomics the
//! UI reads each frame, and can be cancelled (it checks between units of work; a cancelled job's
//! result is dropped).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;

/// What a running job sees: where to report progress, whether to stop.
#[derive(Clone)]
pub struct Progress {
    done: Arc<AtomicU64>,
    total: Arc<AtomicU64>,
    cancel: Arc<AtomicBool>,
}

impl Progress {
    pub fn inc(&self) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
    /// The flag Cancel sets, for work that checks it itself (`TableConfig::cancel`).
    pub fn cancel_flag(&self) -> Arc<AtomicBool> {
        self.cancel.clone()
    }
}

pub struct Job<T> {
    pub label: String,
    progress: Progress,
    handle: Option<JoinHandle<Result<T, String>>>,
}

impl<T: Send + 'static> Job<T> {
    /// Starts `work` on a new thread; it returns `Err` to report a failure (or cancellation).
    pub fn spawn(
        label: impl Into<String>,
        total: u64,
        work: impl FnOnce(&Progress) -> Result<T, String> + Send + 'static,
    ) -> Job<T> {
        let progress = Progress {
            done: Arc::new(AtomicU64::new(0)),
            total: Arc::new(AtomicU64::new(total)),
            cancel: Arc::new(AtomicBool::new(false)),
        };
        let p = progress.clone();
        let handle = std::thread::spawn(move || work(&p));
        Job {
            label: label.into(),
            progress,
            handle: Some(handle),
        }
    }

    /// Fraction done, 0..=1.
    pub fn fraction(&self) -> f32 {
        let t = self.progress.total.load(Ordering::Relaxed).max(1);
        (self.progress.done.load(Ordering::Relaxed) as f32 / t as f32).min(1.0)
    }

    pub fn cancel(&self) {
        self.progress.cancel.store(true, Ordering::Relaxed);
    }

    /// The result once the job has finished (`None` while it runs).
    pub fn poll(&mut self) -> Option<Result<T, String>> {
        if self.handle.as_ref().is_some_and(JoinHandle::is_finished) {
            let r = self.handle.take()?.join();
            return Some(r.unwrap_or_else(|_| Err(format!("{} failed (panicked)", self.label))));
        }
        None
    }

    /// Waits for the result (tests, and the headless frame benchmark).
    pub fn wait(mut self) -> Result<T, String> {
        self.handle.take().map_or(Err("already taken".into()), |h| {
            h.join()
                .unwrap_or_else(|_| Err(format!("{} failed (panicked)", self.label)))
        })
    }
}

/// The UI of a running job: its label, a progress bar and a Cancel button. Returns true when the
/// user cancelled.
pub fn progress_ui<T: Send + 'static>(ui: &mut egui::Ui, job: &Job<T>) -> bool {
    let mut cancelled = false;
    ui.horizontal(|ui| {
        ui.spinner();
        ui.label(&job.label);
        ui.add(
            egui::ProgressBar::new(job.fraction())
                .desired_width(160.0)
                .show_percentage(),
        );
        if ui.button("Cancel").clicked() {
            job.cancel();
            cancelled = true;
        }
    });
    ui.ctx()
        .request_repaint_after(std::time::Duration::from_millis(100));
    cancelled
}

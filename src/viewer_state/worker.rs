//! Planning off the UI thread: one worker thread per request, its answer polled without
//! blocking.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::mpsc::{self, Receiver, TryRecvError};
use std::thread;
use std::time::{Duration, Instant};

use model::Scenario;
use planner::PlanOptions;

use super::Case;
use crate::pipeline;

/// Called on the worker thread once its answer is sent (the viewer asks for a repaint).
pub type Notify = Arc<dyn Fn() + Send + Sync>;

/// What a worker answers: the case, or the error as text for the window.
pub type Answer = Result<Box<Case>, String>;

/// A planning request in flight.
#[derive(Debug)]
pub struct PlanJob {
    rx: Receiver<Answer>,
    started: Instant,
    /// What is being planned, for the status line.
    pub label: String,
}

/// What [`PlanJob::poll`] found.
#[derive(Debug)]
pub enum Poll {
    /// Still running.
    Running,
    /// Finished: the answer.
    Done(Answer),
}

impl PlanJob {
    /// Starts planning `opts` on `sc` on a new thread: plan, certify, and track when the plan
    /// converged ([`pipeline::run_case`]).
    ///
    /// # Errors
    /// The text of the error when the thread cannot be started.
    pub fn spawn(
        sc: Scenario,
        opts: PlanOptions,
        label: String,
        notify: Option<Notify>,
    ) -> Result<Self, String> {
        let (tx, rx) = mpsc::channel();
        thread::Builder::new()
            .name("auv-viewer-plan".into())
            .spawn(move || {
                let answer = catch_unwind(AssertUnwindSafe(|| {
                    let po = planner::multistart::PortfolioOptions::for_scenario(&sc);
                    pipeline::run_case(&sc, &opts, &po, &mut |_| {})
                        .map(|case| Box::new(Case::from_result(&sc, &case)))
                        .map_err(|e| format!("{e:#}"))
                }))
                .unwrap_or_else(|panic| {
                    let what = panic
                        .downcast_ref::<&str>()
                        .map(|s| (*s).to_string())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown cause".into());
                    Err(format!("the planner stopped unexpectedly (a bug): {what}"))
                });
                // the viewer may have moved on and dropped the receiver: nothing to do then
                let _ = tx.send(answer);
                if let Some(notify) = notify {
                    notify();
                }
            })
            .map_err(|e| format!("cannot start the planning thread: {e}"))?;
        Ok(Self {
            rx,
            started: Instant::now(),
            label,
        })
    }

    /// The answer if there is one, without blocking.
    pub fn poll(&self) -> Poll {
        match self.rx.try_recv() {
            Ok(answer) => Poll::Done(answer),
            Err(TryRecvError::Empty) => Poll::Running,
            Err(TryRecvError::Disconnected) => Poll::Done(Err(
                "the planning thread ended without an answer (a bug)".into(),
            )),
        }
    }

    /// Time since the request started.
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
}

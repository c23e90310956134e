//! What the user sees while long work runs, and how they stop it: the Ctrl-C flag every long
//! loop polls, and the progress bars (episodes of one training run, or of a whole sweep) on
//! stderr, hidden when stderr is not a terminal.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::rl::EpisodeRecord;

/// Whether a long loop has taken the flag to poll ([`interrupted`]). Until one has, a signal
/// ends the process at once with 130: there is nothing yet to keep.
static POLLED: AtomicBool = AtomicBool::new(false);

/// The flag, and the handler of Ctrl-C (SIGINT), SIGTERM and SIGHUP that sets it.
fn flag() -> &'static Arc<AtomicBool> {
    static FLAG: std::sync::OnceLock<Arc<AtomicBool>> = std::sync::OnceLock::new();
    FLAG.get_or_init(|| {
        let flag = Arc::new(AtomicBool::new(false));
        let setter = flag.clone();
        // If a handler cannot be installed, Ctrl-C keeps its default meaning (exit at once).
        let _ = ctrlc::set_handler(move || {
            setter.store(true, Ordering::SeqCst);
            if !POLLED.load(Ordering::SeqCst) {
                eprintln!("rover-sim: interrupted");
                std::process::exit(130);
            }
        });
        flag
    })
}

/// Installs the signal handler; the command line does it first, so that a signal during any
/// command (a drive, world building, `plan --among-movers`) exits with 130.
pub fn install_signal_handler() {
    flag();
}

/// Set by Ctrl-C (SIGINT), SIGTERM or SIGHUP; long loops poll it and stop cleanly. From the
/// first call on, a signal no longer ends the process at once: the loop that polls stops it.
pub fn interrupted() -> Arc<AtomicBool> {
    POLLED.store(true, Ordering::SeqCst);
    flag().clone()
}

/// A progress bar over episodes on stderr; hidden when stderr is not a terminal.
pub fn episode_progress(total: usize, label: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:30}] {pos}/{len} ep  {msg}  ETA {eta}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

/// A training progress bar showing epsilon and moving averages of steps and return.
pub struct TrainingProgress {
    /// The bar itself.
    pub bar: indicatif::ProgressBar,
    ma_steps: f64,
    ma_return: f64,
}

impl TrainingProgress {
    /// A bar over `total` episodes labelled `label`.
    pub fn new(total: usize, label: &str) -> TrainingProgress {
        TrainingProgress {
            bar: episode_progress(total, label),
            ma_steps: 0.0,
            ma_return: 0.0,
        }
    }

    /// Shows a finished episode (exponential moving averages over about 20 episodes).
    pub fn episode(&mut self, record: &EpisodeRecord) {
        let k = if record.episode == 1 { 1.0 } else { 0.05 };
        self.ma_steps += k * (record.steps as f64 - self.ma_steps);
        self.ma_return += k * (record.return_train - self.ma_return);
        self.bar.set_position(record.episode as u64);
        self.bar.set_message(format!(
            "eps {:.2}  steps~{:.0}  return~{:.2}",
            record.epsilon, self.ma_steps, self.ma_return
        ));
    }
}

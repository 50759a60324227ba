//! FMU log messages reach the master through the `log` crate (the `fmi` crate's logger); they
//! are captured per thread and attached to the error of a failing call.

use std::cell::RefCell;

thread_local! {
    static CAPTURED: RefCell<Vec<String>> = const { RefCell::new(Vec::new()) };
}

struct Capture;

impl log::Log for Capture {
    fn enabled(&self, _m: &log::Metadata) -> bool {
        true
    }
    fn log(&self, record: &log::Record) {
        let line = format!(
            "[{}] {}: {}",
            record.level(),
            record.target(),
            record.args()
        );
        CAPTURED.with(|c| {
            let mut c = c.borrow_mut();
            if c.len() < 10_000 {
                c.push(line);
            }
        });
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

/// Routes FMU log messages (and other `log` records) into the per-thread capture buffer. Does
/// nothing if another logger is already installed.
pub fn install_log_capture() {
    if log::set_logger(&CAPTURE).is_ok() {
        log::set_max_level(log::LevelFilter::Info);
    }
}

/// The messages captured on this thread since the last call (the buffer is emptied).
pub(crate) fn take_log() -> Vec<String> {
    CAPTURED.with(|c| std::mem::take(&mut *c.borrow_mut()))
}

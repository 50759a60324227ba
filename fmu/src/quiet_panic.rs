//! Panics inside an FMU call print nothing.
//!
//! `catch_unwind` stops the unwinding at the C boundary, but Rust's default panic hook has
//! already written "thread panicked at …" (and, with `RUST_BACKTRACE`, a backtrace) to the
//! process's stderr, which an FMU must never touch. [`catching`] runs a call with a hook that,
//! on the calling thread and only while the call runs, records the panic's location instead of
//! printing; the message then goes to the master's logger with the location. Everywhere else
//! (the host's own panics when the layer is linked in-process, e.g. the tests) the previous
//! hook runs unchanged. In a packaged FMU the hook belongs to the FMU's own copy of `std`, so
//! the host's hook is not touched either.

use std::any::Any;
use std::cell::{Cell, RefCell};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::Once;

thread_local! {
    /// How many [`catching`] calls are running on this thread.
    static DEPTH: Cell<u32> = const { Cell::new(0) };
    /// "file:line" of the last panic caught on this thread.
    static LOCATION: RefCell<Option<String>> = const { RefCell::new(None) };
}

static INSTALL: Once = Once::new();

fn install() {
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if DEPTH.with(Cell::get) > 0 {
                let at = info
                    .location()
                    .map(|l| format!("{}:{}", l.file(), l.line()));
                LOCATION.with(|c| *c.borrow_mut() = at);
            } else {
                previous(info);
            }
        }));
    });
}

/// Runs `f`, catching a panic silently; `Err` holds the panic's message and location.
pub fn catching<R>(f: impl FnOnce() -> R) -> Result<R, String> {
    install();
    DEPTH.with(|d| d.set(d.get() + 1));
    let r = catch_unwind(AssertUnwindSafe(f));
    DEPTH.with(|d| d.set(d.get() - 1));
    r.map_err(|p| {
        let at = LOCATION.with(|c| c.borrow_mut().take());
        match at {
            Some(at) => format!("{} (at {at})", message(&*p)),
            None => message(&*p),
        }
    })
}

/// The text of a panic payload.
pub fn message(p: &(dyn Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".into()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_caught_panic_gives_its_message_and_location() {
        let e = catching(|| -> u32 { panic!("bad {}", 42) }).unwrap_err();
        assert!(e.starts_with("bad 42 (at "), "{e}");
        assert!(e.contains("quiet_panic.rs:"), "{e}");
        assert_eq!(catching(|| 7), Ok(7));
    }
}

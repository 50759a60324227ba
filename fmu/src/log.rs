//! Logging through the master's `fmi2CallbackLogger`, filtered by the log
//! categories declared in the model description.

use crate::status::Status;

/// The log categories every AEM FMU declares (in this order) in its
/// `modelDescription.xml`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    Events,
    Warning,
    Discard,
    Error,
    Fatal,
    All,
}

/// `(category, name, description)` as written to `LogCategories`.
pub const LOG_CATEGORIES: &[(Category, &str, &str)] = &[
    (
        Category::Events,
        "logEvents",
        "Log events and informational messages",
    ),
    (
        Category::Warning,
        "logStatusWarning",
        "Log messages with status fmi2Warning",
    ),
    (
        Category::Discard,
        "logStatusDiscard",
        "Log messages with status fmi2Discard",
    ),
    (
        Category::Error,
        "logStatusError",
        "Log messages with status fmi2Error",
    ),
    (
        Category::Fatal,
        "logStatusFatal",
        "Log messages with status fmi2Fatal",
    ),
    (Category::All, "logAll", "Log everything"),
];

impl Category {
    pub fn name(self) -> &'static str {
        LOG_CATEGORIES
            .iter()
            .find(|(c, _, _)| *c == self)
            .map(|(_, n, _)| *n)
            .unwrap_or("logAll")
    }
    fn bit(self) -> u8 {
        1 << (self as u8)
    }
    pub fn from_name(name: &str) -> Option<Category> {
        LOG_CATEGORIES
            .iter()
            .find(|(_, n, _)| *n == name)
            .map(|(c, _, _)| *c)
    }
    /// The category a message of this status goes to.
    pub fn for_status(s: Status) -> Category {
        match s {
            Status::Ok | Status::Pending => Category::Events,
            Status::Warning => Category::Warning,
            Status::Discard => Category::Discard,
            Status::Error => Category::Error,
            Status::Fatal => Category::Fatal,
        }
    }
}

/// Where log messages go (implemented over the C callback in `abi`; tests
/// may use their own).
pub trait LogSink {
    fn emit(&self, status: Status, category: &str, message: &str);
}

/// The per-instance logger handed to the model.
///
/// Messages with status `fmi2Error`/`fmi2Fatal` are always forwarded to the
/// master (so a failure is never silent); other messages only when debug
/// logging is on and their category is enabled (`fmi2SetDebugLogging`).
pub struct Logger {
    sink: Option<Box<dyn LogSink>>,
    logging_on: bool,
    enabled: u8,
    last_error: Option<String>,
}

impl std::fmt::Debug for Logger {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Logger")
            .field("logging_on", &self.logging_on)
            .field("enabled", &self.enabled)
            .field("last_error", &self.last_error)
            .finish()
    }
}

const ALL: u8 = 0x3f;

impl Logger {
    pub fn new(sink: Option<Box<dyn LogSink>>, logging_on: bool) -> Self {
        Logger {
            sink,
            logging_on,
            enabled: ALL,
            last_error: None,
        }
    }

    /// A logger that discards everything except remembering the last error.
    pub fn null() -> Self {
        Logger::new(None, false)
    }

    /// `fmi2SetDebugLogging`: no categories means all categories.
    pub(crate) fn set_debug_logging(
        &mut self,
        on: bool,
        categories: &[&str],
    ) -> Result<(), String> {
        let mut mask = 0u8;
        for name in categories {
            match Category::from_name(name) {
                Some(c) => mask |= c.bit(),
                None => return Err(format!("unknown log category {name:?}")),
            }
        }
        self.logging_on = on;
        self.enabled = if categories.is_empty() { ALL } else { mask };
        Ok(())
    }

    /// Would a message of this category reach the master? Use it to avoid
    /// formatting expensive messages.
    pub fn enabled(&self, c: Category) -> bool {
        match c {
            Category::Error | Category::Fatal => true,
            _ => {
                self.logging_on
                    && (self.enabled & (c.bit() | Category::All.bit())) != 0
                    && self.sink.is_some()
            }
        }
    }

    /// Log `message` with `status` in the category belonging to it.
    pub fn log(&mut self, status: Status, message: &str) {
        let cat = Category::for_status(status);
        if matches!(status, Status::Error | Status::Fatal) {
            self.last_error = Some(message.to_owned());
        }
        if self.enabled(cat) {
            if let Some(s) = &self.sink {
                s.emit(status, cat.name(), message);
            }
        }
    }

    /// Informational message (category `logEvents`).
    pub fn event(&mut self, message: &str) {
        self.log(Status::Ok, message);
    }
    pub fn warning(&mut self, message: &str) {
        self.log(Status::Warning, message);
    }
    pub fn discard(&mut self, message: &str) {
        self.log(Status::Discard, message);
    }
    pub fn error(&mut self, message: &str) {
        self.log(Status::Error, message);
    }
    pub fn fatal(&mut self, message: &str) {
        self.log(Status::Fatal, message);
    }

    /// The last `fmi2Error`/`fmi2Fatal` message of this instance.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;

    type Rec = Rc<RefCell<Vec<(Status, String, String)>>>;
    struct Mem(Rec);
    impl LogSink for Mem {
        fn emit(&self, s: Status, c: &str, m: &str) {
            self.0.borrow_mut().push((s, c.into(), m.into()));
        }
    }

    fn logger(on: bool) -> (Logger, Rec) {
        let rec: Rec = Default::default();
        (Logger::new(Some(Box::new(Mem(rec.clone()))), on), rec)
    }

    #[test]
    fn errors_always_logged_and_remembered() {
        let (mut l, rec) = logger(false);
        l.event("e");
        l.warning("w");
        l.error("boom");
        assert_eq!(
            *rec.borrow(),
            vec![(Status::Error, "logStatusError".into(), "boom".into())]
        );
        assert_eq!(l.last_error(), Some("boom"));
    }

    #[test]
    fn categories_filter() {
        let (mut l, rec) = logger(true);
        l.set_debug_logging(true, &["logStatusWarning"]).unwrap();
        l.event("e");
        l.warning("w");
        l.discard("d");
        assert_eq!(rec.borrow().len(), 1);
        assert_eq!(rec.borrow()[0].1, "logStatusWarning");
        l.set_debug_logging(true, &["logAll"]).unwrap();
        l.event("e");
        assert_eq!(
            rec.borrow()[1],
            (Status::Ok, "logEvents".into(), "e".into())
        );
        l.set_debug_logging(true, &[]).unwrap();
        l.discard("d");
        assert_eq!(rec.borrow().len(), 3);
        l.set_debug_logging(false, &[]).unwrap();
        l.event("x");
        assert_eq!(rec.borrow().len(), 3);
        assert!(l
            .set_debug_logging(true, &["nope"])
            .unwrap_err()
            .contains("nope"));
    }
}

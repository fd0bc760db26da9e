//! Messages to the importer's logger and the log categories of
//! fmi2SetDebugLogging / fmi3SetDebugLogging (FMI 2.0 sections 2.1.5 and
//! 2.2.4; FMI 3.0 section 2.3.5, whose standardized category names are the
//! ones declared here).
//!
//! Policy (documented in the LogCategories descriptions too):
//! * fmi2Error and fmi2Fatal messages are always delivered: FMI 2.0 section
//!   2.1.3 says the logger has been called with the reason whenever a function
//!   returns them, so no category can switch them off.
//! * fmi2Warning and fmi2Discard messages are on by default (a simulation that
//!   stops silently helps nobody) and can be switched off by category.
//! * logEvents (life cycle) and logAll (a trace of every call) follow
//!   `loggingOn`. Their text is formatted only when the category is on, so the
//!   Get/Set/DoStep success paths never allocate.

use std::ffi::{CStr, CString};
use std::os::raw::c_void;

use super::fmi2::types::fmi2CallbackFunctions;
use super::fmi3::types::fmi3LogMessageCallback;
use super::status::Status;

/// One declared log category.
pub struct CategoryInfo {
    pub name: &'static str,
    pub c_name: &'static CStr,
    pub description: &'static str,
}

/// The categories in the order they appear in modelDescription.xml.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Category {
    Events = 0,
    StatusWarning = 1,
    StatusDiscard = 2,
    StatusError = 3,
    StatusFatal = 4,
    All = 5,
    Faults = 6,
}

pub const CATEGORY_COUNT: usize = 7;

pub const CATEGORIES: [CategoryInfo; CATEGORY_COUNT] = [
    CategoryInfo {
        name: "logEvents",
        c_name: c"logEvents",
        description:
            "Life cycle: instantiation, initialization, termination, reset, FMU state operations",
    },
    CategoryInfo {
        name: "logStatusWarning",
        c_name: c"logStatusWarning",
        description: "Messages with status Warning (on by default)",
    },
    CategoryInfo {
        name: "logStatusDiscard",
        c_name: c"logStatusDiscard",
        description: "Messages with status Discard, e.g. why a step was discarded (on by default)",
    },
    CategoryInfo {
        name: "logStatusError",
        c_name: c"logStatusError",
        description: "Messages with status Error (always reported)",
    },
    CategoryInfo {
        name: "logStatusFatal",
        c_name: c"logStatusFatal",
        description: "Messages with status Fatal (always reported)",
    },
    CategoryInfo {
        name: "logAll",
        c_name: c"logAll",
        description: "Trace of every FMI function call (verbose)",
    },
    CategoryInfo {
        name: "logFaults",
        c_name: c"logFaults",
        description: "Changes of the model's fault status (output fault): measurements missing or rejected, coasting, safe state, actuator limits",
    },
];

impl Category {
    pub fn for_status(status: Status) -> Category {
        match status {
            Status::OK | Status::Pending => Category::Events,
            Status::Warning => Category::StatusWarning,
            Status::Discard => Category::StatusDiscard,
            Status::Error => Category::StatusError,
            Status::Fatal => Category::StatusFatal,
        }
    }

    fn info(self) -> &'static CategoryInfo {
        &CATEGORIES[self as usize]
    }

    fn from_name(name: &[u8]) -> Option<Category> {
        const ALL: [Category; CATEGORY_COUNT] = [
            Category::Events,
            Category::StatusWarning,
            Category::StatusDiscard,
            Category::StatusError,
            Category::StatusFatal,
            Category::All,
            Category::Faults,
        ];
        ALL.into_iter().find(|c| c.info().name.as_bytes() == name)
    }
}

/// Make `msg` safe as a printf format string: importers pass the message to
/// vsnprintf, so a bare '%' would read non-existent arguments, and FMI gives
/// '#' a meaning of its own ("#r12#" names a variable, "##" is a literal '#').
/// NUL bytes would truncate the C string and are dropped.
pub fn escape_message(msg: &str) -> CString {
    let mut out = Vec::with_capacity(msg.len() + 8);
    for &b in msg.as_bytes() {
        match b {
            b'%' => out.extend_from_slice(b"%%"),
            b'#' => out.extend_from_slice(b"##"),
            0 => {}
            _ => out.push(b),
        }
    }
    // No NUL is left, so this cannot fail; stay panic-free regardless.
    CString::new(out).unwrap_or_default()
}

/// FMI 3.0's logMessage takes the message as plain text (no format, no
/// variable-name escapes): only NUL bytes, which would truncate it, go.
pub fn plain_message(msg: &str) -> CString {
    CString::new(msg.bytes().filter(|&b| b != 0).collect::<Vec<u8>>()).unwrap_or_default()
}

/// Where the messages of one instance go: the callbacks of the face that
/// created it, copied at instantiation.
#[derive(Clone, Copy, Debug)]
pub enum Sink {
    /// fmi2CallbackFunctions.logger, variadic, with the instance name.
    Fmi2(fmi2CallbackFunctions),
    /// fmi3LogMessageCallback with the instance environment.
    Fmi3 {
        environment: *mut c_void,
        log_message: fmi3LogMessageCallback,
    },
}

// SAFETY: the importer's pointers are only passed back to its callbacks; an
// instance is used by one thread at a time (FMI 2.0 section 2.1.4, 3.0 2.2).
unsafe impl Send for Sink {}

/// Call the importer's logger once. Does nothing without a logger.
///
/// # Safety
/// The sink's callback, if set, must be valid for its face's signature.
pub unsafe fn call_logger(
    sink: &Sink,
    instance_name: &CStr,
    status: Status,
    category: Category,
    msg: &str,
) {
    match sink {
        Sink::Fmi2(callbacks) => {
            if let Some(logger) = callbacks.logger {
                let text = escape_message(msg);
                logger(
                    callbacks.componentEnvironment,
                    instance_name.as_ptr(),
                    status,
                    category.info().c_name.as_ptr(),
                    text.as_ptr(),
                );
            }
        }
        Sink::Fmi3 {
            environment,
            log_message,
        } => {
            if let Some(log_message) = log_message {
                let text = plain_message(msg);
                log_message(
                    *environment,
                    status,
                    category.info().c_name.as_ptr(),
                    text.as_ptr(),
                );
            }
        }
    }
}

/// The logging side of an instance: callbacks, name and enabled categories.
pub struct Logger {
    sink: Sink,
    instance_name: CString,
    enabled: [bool; CATEGORY_COUNT],
}

impl Logger {
    pub fn new(sink: Sink, instance_name: CString, logging_on: bool) -> Logger {
        let mut enabled = [logging_on; CATEGORY_COUNT];
        enabled[Category::StatusWarning as usize] = true;
        enabled[Category::StatusDiscard as usize] = true;
        enabled[Category::StatusError as usize] = true;
        enabled[Category::StatusFatal as usize] = true;
        Logger {
            sink,
            instance_name,
            enabled,
        }
    }

    pub fn instance_name(&self) -> &CStr {
        &self.instance_name
    }

    pub fn sink(&self) -> &Sink {
        &self.sink
    }

    /// Whether a message of this category reaches the logger.
    #[inline]
    pub fn is_enabled(&self, category: Category) -> bool {
        matches!(category, Category::StatusError | Category::StatusFatal)
            || self.enabled[category as usize]
    }

    /// Log `msg` in the category that belongs to `status`.
    pub fn log(&self, status: Status, msg: &str) {
        self.log_in(status, Category::for_status(status), msg);
    }

    pub fn log_in(&self, status: Status, category: Category, msg: &str) {
        if self.is_enabled(category) {
            // SAFETY: the callbacks were checked and copied at instantiation.
            unsafe { call_logger(&self.sink, &self.instance_name, status, category, msg) }
        }
    }

    /// A life-cycle message, formatted only when logEvents is on.
    #[inline]
    pub fn event(&self, make: impl FnOnce() -> String) {
        if self.is_enabled(Category::Events) {
            self.log_in(Status::OK, Category::Events, &make());
        }
    }

    /// Whether per-call traces are on (the per-step fast paths are off then).
    #[inline]
    pub fn tracing(&self) -> bool {
        self.is_enabled(Category::All)
    }

    /// A call trace, formatted only when logAll is on. The formatting is
    /// out of line: every Get, Set and doStep carries one of these.
    #[inline]
    pub fn trace(&self, make: impl FnOnce() -> String) {
        if self.is_enabled(Category::All) {
            self.trace_now(make);
        }
    }

    #[cold]
    #[inline(never)]
    fn trace_now(&self, make: impl FnOnce() -> String) {
        self.log_in(Status::OK, Category::All, &make());
    }

    /// fmi2SetDebugLogging semantics (FMI 2.0 section 2.1.5):
    /// * nCategories == 0: every category on (loggingOn) or off;
    /// * loggingOn with categories: exactly those categories on;
    /// * !loggingOn with categories: those off, the others unchanged.
    ///
    /// All names are checked before anything changes, so a bad name leaves
    /// the settings as they were. (Error and Fatal stay delivered anyway.)
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        names: &[Option<&CStr>],
    ) -> Result<(), String> {
        let mut selected = [false; CATEGORY_COUNT];
        for (i, name) in names.iter().enumerate() {
            let name = name.ok_or_else(|| format!("categories[{i}] is NULL"))?;
            match Category::from_name(name.to_bytes()) {
                Some(c) => selected[c as usize] = true,
                None => {
                    let known: Vec<&str> = CATEGORIES.iter().map(|c| c.name).collect();
                    return Err(format!(
                        "unknown log category \"{}\" (this FMU declares: {})",
                        name.to_string_lossy(),
                        known.join(", ")
                    ));
                }
            }
        }
        if names.is_empty() {
            self.enabled = [logging_on; CATEGORY_COUNT];
        } else if logging_on {
            self.enabled = selected;
        } else {
            for (on, sel) in self.enabled.iter_mut().zip(selected) {
                if sel {
                    *on = false;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmi2::types::*;

    #[test]
    fn percent_and_hash_are_escaped() {
        assert_eq!(
            escape_message("100% #r1# ok").as_bytes(),
            b"100%% ##r1## ok"
        );
        assert_eq!(escape_message("a\0b").as_bytes(), b"ab");
        assert_eq!(escape_message("%s%n").as_bytes(), b"%%s%%n");
    }

    fn quiet_logger() -> Logger {
        let cb = fmi2CallbackFunctions {
            logger: None,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        };
        Logger::new(Sink::Fmi2(cb), CString::new("x").unwrap_or_default(), false)
    }

    #[test]
    fn debug_logging_rules() {
        let mut l = quiet_logger();
        assert!(!l.is_enabled(Category::Events));
        assert!(l.is_enabled(Category::StatusDiscard));
        assert!(l.is_enabled(Category::StatusError));

        l.set_debug_logging(true, &[]).unwrap();
        assert!(l.is_enabled(Category::All) && l.is_enabled(Category::Events));

        l.set_debug_logging(true, &[Some(c"logEvents")]).unwrap();
        assert!(l.is_enabled(Category::Events));
        assert!(!l.is_enabled(Category::All));
        assert!(!l.is_enabled(Category::StatusWarning));
        assert!(
            l.is_enabled(Category::StatusError),
            "errors are always delivered"
        );

        l.set_debug_logging(false, &[Some(c"logEvents")]).unwrap();
        assert!(!l.is_enabled(Category::Events));

        l.set_debug_logging(true, &[]).unwrap();
        let err = l
            .set_debug_logging(false, &[Some(c"logAll"), Some(c"nonsense")])
            .unwrap_err();
        assert!(err.contains("nonsense"), "{err}");
        assert!(
            l.is_enabled(Category::All),
            "a bad name must not change anything"
        );
        assert!(l.set_debug_logging(true, &[None]).is_err());

        l.set_debug_logging(false, &[]).unwrap();
        assert!(!l.is_enabled(Category::StatusWarning));
        assert!(l.is_enabled(Category::StatusFatal));
    }
}

//! The host side of the FMI logger: the C shim (csrc/logger.c) formats the variadic message
//! and calls [`log_sink`] with the finished text.

use super::ffi::{status_name, Fmi2Logger, Fmi2Status, FMI2_WARNING};
use std::collections::VecDeque;
use std::ffi::{c_char, c_int, c_void, CStr};
use std::sync::Mutex;

extern "C" {
    fn pulsr_master_fmi2_logger(
        env: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// The C logger to put into `fmi2CallbackFunctions`.
pub fn c_logger() -> Fmi2Logger {
    pulsr_master_fmi2_logger
}

/// Must match `pulsr_log_env` in csrc/logger.c.
#[repr(C)]
pub struct LogEnv {
    pub sink: unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char),
    pub ctx: *mut c_void,
}

/// Keeps the last messages of one instance for error reports; echoes them when asked.
pub struct LogSink {
    pub echo: bool,
    recent: Mutex<VecDeque<String>>,
}

/// How many recent messages are kept per instance.
const KEEP: usize = 16;

impl LogSink {
    pub fn new(echo: bool) -> Self {
        LogSink {
            echo,
            recent: Mutex::new(VecDeque::with_capacity(KEEP)),
        }
    }

    fn push(&self, line: String) {
        if self.echo {
            eprintln!("{line}");
        }
        let mut q = match self.recent.lock() {
            Ok(q) => q,
            Err(poisoned) => poisoned.into_inner(),
        };
        if q.len() == KEEP {
            q.pop_front();
        }
        q.push_back(line);
    }

    /// Removes and joins the kept messages ("" when none).
    pub fn take(&self) -> String {
        let mut q = match self.recent.lock() {
            Ok(q) => q,
            Err(poisoned) => poisoned.into_inner(),
        };
        let lines: Vec<String> = q.drain(..).collect();
        lines.join(" | ")
    }
}

fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the FMU passes NUL-terminated strings valid for the call.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

/// Receives each formatted message from the C shim. Never unwinds into C.
pub unsafe extern "C" fn log_sink(
    ctx: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    let _ = std::panic::catch_unwind(|| {
        if ctx.is_null() {
            return;
        }
        // SAFETY: ctx is the `LogSink` boxed in the owning `FmuUnit`, alive while it is.
        let sink = unsafe { &*(ctx as *const LogSink) };
        let status: Fmi2Status = status;
        let line = format!(
            "[{}] {} {}: {}",
            if status >= FMI2_WARNING {
                status_name(status)
            } else {
                "info"
            },
            text(instance),
            text(category),
            text(message)
        );
        sink.push(line);
    });
}

//! `KHR_debug` output, collected. The callback runs synchronously (GL_DEBUG_OUTPUT_SYNCHRONOUS)
//! so a message lands in the log before the call that caused it returns.

use std::sync::{Arc, Mutex};

use glow::HasContext;

#[derive(Clone, Debug, serde::Serialize)]
pub struct DebugMessage {
    pub source: u32,
    pub kind: u32,
    pub id: u32,
    pub severity: u32,
    pub message: String,
}

impl DebugMessage {
    pub fn is_error(&self) -> bool {
        self.kind == glow::DEBUG_TYPE_ERROR
    }
}

#[derive(Clone, Default)]
pub struct DebugLog {
    messages: Arc<Mutex<Vec<DebugMessage>>>,
    /// False where the driver has no KHR_debug; glGetError is then the only source.
    pub khr_debug: bool,
}

impl DebugLog {
    pub fn install(gl: &mut glow::Context) -> DebugLog {
        let log = DebugLog { khr_debug: gl.supported_extensions().contains("GL_KHR_debug"), ..DebugLog::default() };
        if log.khr_debug {
            let sink = log.messages.clone();
            unsafe {
                gl.enable(glow::DEBUG_OUTPUT);
                gl.enable(glow::DEBUG_OUTPUT_SYNCHRONOUS);
                gl.debug_message_control(glow::DONT_CARE, glow::DONT_CARE, glow::DONT_CARE, &[], true);
                gl.debug_message_callback(move |source, kind, id, severity, message| {
                    if let Ok(mut v) = sink.lock() {
                        v.push(DebugMessage { source, kind, id, severity, message: message.to_string() });
                    }
                });
            }
        }
        log
    }

    pub fn poll_get_error(&self, gl: &glow::Context) {
        loop {
            let code = unsafe { gl.get_error() };
            if code == glow::NO_ERROR {
                break;
            }
            self.messages.lock().unwrap().push(DebugMessage {
                source: glow::DEBUG_SOURCE_API,
                kind: glow::DEBUG_TYPE_ERROR,
                id: code,
                severity: glow::DEBUG_SEVERITY_HIGH,
                message: format!("glGetError returned 0x{code:04X}"),
            });
        }
    }

    pub fn errors(&self) -> Vec<DebugMessage> {
        self.messages.lock().unwrap().iter().filter(|m| m.is_error()).cloned().collect()
    }
}

/// Puts an application error into the KHR_debug log: for failures found where no `Result` can
/// travel (inside a frame), so the example that reads the log fails with `message` as its
/// sentence and a test's zero-GL-errors check fails on it, instead of a warning on stderr.
pub fn report_error(gl: &glow::Context, message: &str) {
    unsafe {
        gl.debug_message_insert(
            glow::DEBUG_SOURCE_APPLICATION,
            glow::DEBUG_TYPE_ERROR,
            1,
            glow::DEBUG_SEVERITY_HIGH,
            message,
        )
    };
}

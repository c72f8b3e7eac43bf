//! Validation-layer messages: a debug-utils messenger that logs every message and counts the
//! errors and warnings, so a test can assert that a render produced none.

use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;

use ash::vk;

/// Counts of validation messages since the instance was created. Hold the `Arc` past the
/// context's drop to also see what the layer reports while destroying (leaked objects).
#[derive(Debug, Default)]
pub struct ValidationStats {
    errors: AtomicU32,
    warnings: AtomicU32,
    /// Whether the validation layer is actually enabled; a zero count means nothing without it.
    pub(crate) enabled: std::sync::atomic::AtomicBool,
    messages: Mutex<Vec<String>>,
}

impl ValidationStats {
    /// Errors reported so far.
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::SeqCst)
    }
    /// Validation and performance warnings reported so far.
    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
    }
    /// Errors plus warnings: what a test asserts to be zero.
    pub fn problems(&self) -> u32 {
        self.errors() + self.warnings()
    }
    /// Whether the layer is on; without it every count is zero and means nothing.
    pub fn layer_enabled(&self) -> bool {
        self.enabled.load(Ordering::SeqCst)
    }
    /// The error and warning messages so far, for a failing test to print.
    pub fn messages(&self) -> Vec<String> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    fn record(&self, is_error: bool, text: String) {
        if is_error {
            self.errors.fetch_add(1, Ordering::SeqCst);
        } else {
            self.warnings.fetch_add(1, Ordering::SeqCst);
        }
        if let Ok(mut m) = self.messages.lock() {
            // Keep the first messages; a flood of repeats adds nothing.
            if m.len() < 64 {
                m.push(text);
            }
        }
    }
}

/// The messenger setup; `user_data` must point at a `ValidationStats` that outlives the instance.
pub(crate) fn messenger_info(stats: &ValidationStats) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(callback))
        .user_data(stats as *const ValidationStats as *mut c_void)
}

unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    let text = if data.is_null() || (*data).p_message.is_null() {
        "(no message)".to_string()
    } else {
        CStr::from_ptr((*data).p_message).to_string_lossy().into_owned()
    };
    let stats = &*(user as *const ValidationStats);
    let is_error = severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR);
    let is_warning = severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING);
    // The loader's GENERAL warnings (e.g. about other ICDs on the machine) are not validation
    // findings; they are logged but not counted.
    let counted = is_error
        || (is_warning && kind.intersects(vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE));
    if is_error {
        log::error!("vulkan: {text}");
    } else if is_warning {
        log::warn!("vulkan: {text}");
    } else {
        log::debug!("vulkan: {text}");
    }
    if counted {
        stats.record(is_error, text);
    }
    vk::FALSE
}

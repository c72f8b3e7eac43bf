//! The Vulkan loader, opened at run time, and the instance, with the validation layer when asked;
//! or a host's instance, wrapped without taking ownership.

use std::ffi::CStr;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use ash::{ext, vk};

use super::error::{GpuError, VkCheck};
use super::validation::{messenger_info, ValidationStats};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Whether to run under `VK_LAYER_KHRONOS_validation` (with synchronization validation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Validation {
    /// No layer.
    #[default]
    Off,
    /// The layer when it is installed; a warning in the log when it is not.
    IfInstalled,
    /// The layer, or an error when it is not installed.
    Required,
}

/// A Vulkan instance: ashlar's own, or a host's.
pub struct Instance {
    /// Keeps libvulkan loaded for as long as the instance is used.
    _entry: ash::Entry,
    pub(crate) raw: ash::Instance,
    debug: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Whether `VK_EXT_debug_utils` is enabled, so objects can be named.
    pub(crate) debug_utils: bool,
    /// The API version the instance was created with.
    pub(crate) api_version: u32,
    /// Read by the messenger's callback through a raw pointer: kept alive until after the
    /// instance is destroyed, which reports leaks through the same messenger.
    pub(crate) stats: Arc<ValidationStats>,
    /// False for a host's instance: ashlar never destroys it.
    owned: bool,
}

fn has_extension(props: &[vk::ExtensionProperties], name: &CStr) -> bool {
    props.iter().any(|e| e.extension_name_as_c_str() == Ok(name))
}

impl Instance {
    /// Opens the loader and creates a Vulkan 1.3 instance, with the validation layer as
    /// `validation` says and `VK_EXT_debug_utils` (object names) wherever it is available.
    pub fn new(validation: Validation) -> Result<Arc<Self>, GpuError> {
        // SAFETY: loading libvulkan runs its initialisers; this is the documented way to use ash.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::LoaderMissing(e.to_string()))?;
        // SAFETY: a loader entry point with no preconditions.
        let version = unsafe { entry.try_enumerate_instance_version() }
            .check("vkEnumerateInstanceVersion")?
            .unwrap_or(vk::API_VERSION_1_0);
        if version < vk::API_VERSION_1_3 {
            return Err(GpuError::NoUsableDevice(format!(
                "the Vulkan loader supports {}, ashlar needs 1.3",
                version_string(version)
            )));
        }

        let stats = Arc::new(ValidationStats::default());
        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        let mut sync_validation = false;
        // SAFETY: a loader query with no preconditions.
        let base_exts = unsafe { entry.enumerate_instance_extension_properties(None) }
            .check("vkEnumerateInstanceExtensionProperties")?;
        let mut debug_utils = has_extension(&base_exts, ext::debug_utils::NAME);
        if validation != Validation::Off {
            // SAFETY: a loader query with no preconditions.
            let available = unsafe { entry.enumerate_instance_layer_properties() }
                .check("vkEnumerateInstanceLayerProperties")?;
            let has_layer = available.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
            if has_layer {
                layers.push(VALIDATION_LAYER.as_ptr());
                debug_utils = true;
                // SAFETY: the layer name is a valid NUL-terminated string.
                let layer_exts = unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
                    .check("vkEnumerateInstanceExtensionProperties")?;
                if has_extension(&layer_exts, ext::validation_features::NAME) {
                    extensions.push(ext::validation_features::NAME.as_ptr());
                    sync_validation = true;
                } else {
                    log::warn!("the validation layer lacks VK_EXT_validation_features: no synchronization validation");
                }
                stats.enabled.store(true, Ordering::SeqCst);
            } else if validation == Validation::Required {
                return Err(GpuError::ValidationMissing);
            } else {
                log::warn!("validation requested but VK_LAYER_KHRONOS_validation is not installed");
            }
        }
        if debug_utils {
            extensions.push(ext::debug_utils::NAME.as_ptr());
        }

        let app = vk::ApplicationInfo::default()
            .application_name(c"ashlar")
            .engine_name(c"ashlar")
            .api_version(vk::API_VERSION_1_3);
        let enables = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        // Chained into the create info too, so instance creation and destruction are covered.
        let mut messenger = messenger_info(&stats);
        let mut info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if stats.layer_enabled() {
            info = info.push_next(&mut messenger);
            if sync_validation {
                info = info.push_next(&mut features);
            }
        }
        // SAFETY: every pointer in `info` refers to locals that outlive the call.
        let raw = match unsafe { entry.create_instance(&info, None) } {
            Ok(i) => i,
            Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => {
                return Err(GpuError::NoDriver("vkCreateInstance: no compatible driver".into()))
            }
            Err(e) => return Err(GpuError::Vk { call: "vkCreateInstance", result: e }),
        };
        let debug = if stats.layer_enabled() {
            let loader = ext::debug_utils::Instance::new(&entry, &raw);
            // SAFETY: the extension is enabled; `stats` outlives the messenger (see the field).
            match unsafe { loader.create_debug_utils_messenger(&messenger_info(&stats), None) } {
                Ok(m) => Some((loader, m)),
                Err(e) => {
                    // SAFETY: nothing else was created from the instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(GpuError::Vk { call: "vkCreateDebugUtilsMessengerEXT", result: e });
                }
            }
        } else {
            None
        };
        Ok(Arc::new(Self { _entry: entry, raw, debug, debug_utils, api_version: vk::API_VERSION_1_3, stats, owned: true }))
    }

    /// Wraps a host's instance. ashlar never destroys it and adds no messenger to it.
    ///
    /// # Safety
    /// `raw` must be a valid instance created from `entry` with `api_version`, with
    /// `VK_EXT_debug_utils` enabled if `debug_utils` is true, and must outlive every ashlar
    /// object made from the returned value.
    pub unsafe fn from_raw(entry: ash::Entry, raw: ash::Instance, api_version: u32, debug_utils: bool) -> Arc<Self> {
        Arc::new(Self { _entry: entry, raw, debug: None, debug_utils, api_version, stats: Arc::default(), owned: false })
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.owned {
            return;
        }
        // SAFETY: ashlar created the messenger and the instance; every device made from it
        // holds an `Arc<Instance>`, so none is left when this runs.
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

/// A Vulkan version as `major.minor.patch`.
pub fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}

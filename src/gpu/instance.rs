//! The Vulkan loader, opened at run time, and the instance, with the validation layer when asked.

use std::ffi::CStr;
use std::sync::atomic::Ordering;
use std::sync::Arc;

use ash::{ext, vk};

use super::error::{GpuError, VkCheck};
use super::validation::{messenger_info, ValidationStats};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    debug: Option<(ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Read by the messenger's callback through a raw pointer: kept alive until after the
    /// instance is destroyed, which reports leaks through the same messenger.
    pub stats: Arc<ValidationStats>,
}

impl Instance {
    /// `validation`: enable `VK_LAYER_KHRONOS_validation` with synchronization validation when
    /// it is installed. `require_validation`: fail instead of warning when it is not.
    pub fn new(validation: bool, require_validation: bool) -> Result<Arc<Self>, GpuError> {
        // SAFETY: loading libvulkan runs its initialisers; this is the documented way to use ash.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::LoaderMissing(e.to_string()))?;
        let version = unsafe { entry.try_enumerate_instance_version() }
            .check("vkEnumerateInstanceVersion")?
            .unwrap_or(vk::API_VERSION_1_0);
        if version < vk::API_VERSION_1_3 {
            return Err(GpuError::NoUsableDevice(format!(
                "the Vulkan loader supports {}, ashlar needs 1.3",
                super::adapter::version_string(version)
            )));
        }

        let stats = Arc::new(ValidationStats::default());
        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        let mut sync_validation = false;
        if validation {
            let available = unsafe { entry.enumerate_instance_layer_properties() }
                .check("vkEnumerateInstanceLayerProperties")?;
            let has_layer = available.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
            if has_layer {
                layers.push(VALIDATION_LAYER.as_ptr());
                extensions.push(ext::debug_utils::NAME.as_ptr());
                let layer_exts = unsafe { entry.enumerate_instance_extension_properties(Some(VALIDATION_LAYER)) }
                    .check("vkEnumerateInstanceExtensionProperties")?;
                if layer_exts.iter().any(|e| e.extension_name_as_c_str() == Ok(ext::validation_features::NAME)) {
                    extensions.push(ext::validation_features::NAME.as_ptr());
                    sync_validation = true;
                } else {
                    log::warn!("the validation layer lacks VK_EXT_validation_features: no synchronization validation");
                }
                stats.enabled.store(true, Ordering::SeqCst);
            } else if require_validation {
                return Err(GpuError::Config(
                    "validation was required but VK_LAYER_KHRONOS_validation is not installed; on Debian: \
                     `apt-get install vulkan-validationlayers`"
                        .into(),
                ));
            } else {
                log::warn!("validation requested but VK_LAYER_KHRONOS_validation is not installed");
            }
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
        let raw = match unsafe { entry.create_instance(&info, None) } {
            Ok(i) => i,
            Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER) => {
                return Err(GpuError::NoDriver("vkCreateInstance: no compatible driver".into()))
            }
            Err(e) => return Err(GpuError::Vk { call: "vkCreateInstance", result: e }),
        };
        let debug = if stats.layer_enabled() {
            let loader = ext::debug_utils::Instance::new(&entry, &raw);
            match unsafe { loader.create_debug_utils_messenger(&messenger_info(&stats), None) } {
                Ok(m) => Some((loader, m)),
                Err(e) => {
                    unsafe { raw.destroy_instance(None) };
                    return Err(GpuError::Vk { call: "vkCreateDebugUtilsMessengerEXT", result: e });
                }
            }
        } else {
            None
        };
        Ok(Arc::new(Self { entry, raw, debug, stats }))
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        unsafe {
            if let Some((loader, messenger)) = self.debug.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}

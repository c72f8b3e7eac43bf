//! What ashlar needs of a Vulkan device, as a value a host engine can read before it creates
//! its own device, and the check of a device against it.

use std::ffi::CStr;

use ash::vk;

use super::error::GpuError;

/// The device features ashlar uses, each a yes or no.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// `VkPhysicalDeviceVulkan13Features::dynamicRendering`: passes without render-pass objects.
    pub dynamic_rendering: bool,
    /// `VkPhysicalDeviceVulkan13Features::synchronization2`: every barrier ashlar records.
    pub synchronization2: bool,
    /// `VkPhysicalDeviceFeatures::samplerAnisotropy`: anisotropic filtering, when a unit asks.
    pub sampler_anisotropy: bool,
    /// `VkPhysicalDeviceFeatures::tessellationShader`: adaptive displacement; without it a
    /// displaced surface is subdivided on the CPU instead.
    pub tessellation_shader: bool,
}

impl Features {
    /// What `physical_device` supports.
    ///
    /// # Safety
    /// `physical_device` must come from `instance`, whose API version must be 1.1 or later.
    pub unsafe fn supported(instance: &ash::Instance, physical_device: vk::PhysicalDevice) -> Features {
        let mut f13 = vk::PhysicalDeviceVulkan13Features::default();
        let mut f = vk::PhysicalDeviceFeatures2::default().push_next(&mut f13);
        // SAFETY: the caller guarantees the handle and the version that has this entry point.
        unsafe { instance.get_physical_device_features2(physical_device, &mut f) };
        Features {
            sampler_anisotropy: f.features.sampler_anisotropy == vk::TRUE,
            tessellation_shader: f.features.tessellation_shader == vk::TRUE,
            dynamic_rendering: f13.dynamic_rendering == vk::TRUE,
            synchronization2: f13.synchronization2 == vk::TRUE,
        }
    }

    /// The names of the features set in `self` but not in `have`.
    pub fn missing_from(&self, have: &Features) -> Vec<&'static str> {
        let mut out = Vec::new();
        for (name, want, got) in [
            ("dynamicRendering", self.dynamic_rendering, have.dynamic_rendering),
            ("synchronization2", self.synchronization2, have.synchronization2),
            ("samplerAnisotropy", self.sampler_anisotropy, have.sampler_anisotropy),
            ("tessellationShader", self.tessellation_shader, have.tessellation_shader),
        ] {
            if want && !got {
                out.push(name);
            }
        }
        out
    }

    /// Both sets at once: what each has.
    pub fn and(&self, other: &Features) -> Features {
        Features {
            dynamic_rendering: self.dynamic_rendering && other.dynamic_rendering,
            synchronization2: self.synchronization2 && other.synchronization2,
            sampler_anisotropy: self.sampler_anisotropy && other.sampler_anisotropy,
            tessellation_shader: self.tessellation_shader && other.tessellation_shader,
        }
    }
}

/// What ashlar requires of a device, and what it uses when present.
///
/// A host that creates its own device enables [`DeviceRequirements::required`], plus whichever
/// of [`DeviceRequirements::optional`] the device supports, then tells ashlar what it enabled
/// (see [`crate::HostVulkan`]). [`DeviceRequirements::vulkan13_features`] and
/// [`DeviceRequirements::core_features`] build the structures for `vkCreateDevice`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DeviceRequirements {
    /// The lowest Vulkan version of both instance and device: 1.3.
    pub api_version: u32,
    /// Device extensions to enable. Empty: everything ashlar uses is core in 1.3.
    pub extensions: Vec<&'static CStr>,
    /// Features without which ashlar cannot run.
    pub required: Features,
    /// Features ashlar uses when enabled (anisotropy is clamped to 1 without them; adaptive
    /// displacement falls back to CPU subdivision).
    pub optional: Features,
}

impl Default for DeviceRequirements {
    fn default() -> Self {
        Self {
            api_version: vk::API_VERSION_1_3,
            extensions: Vec::new(),
            required: Features { dynamic_rendering: true, synchronization2: true, ..Features::default() },
            optional: Features { sampler_anisotropy: true, tessellation_shader: true, ..Features::default() },
        }
    }
}

impl DeviceRequirements {
    /// The 1.3 features to chain into `VkDeviceCreateInfo`.
    pub fn vulkan13_features(&self) -> vk::PhysicalDeviceVulkan13Features<'static> {
        vk::PhysicalDeviceVulkan13Features::default()
            .dynamic_rendering(self.required.dynamic_rendering)
            .synchronization2(self.required.synchronization2)
    }

    /// The core features to enable, given what the device supports: the required ones and the
    /// optional ones it has.
    pub fn core_features(&self, supported: &Features) -> vk::PhysicalDeviceFeatures {
        let e = self.to_enable(supported);
        vk::PhysicalDeviceFeatures::default().sampler_anisotropy(e.sampler_anisotropy).tessellation_shader(e.tessellation_shader)
    }

    /// The features ashlar will enable on a device that supports `supported`.
    pub fn to_enable(&self, supported: &Features) -> Features {
        Features {
            dynamic_rendering: self.required.dynamic_rendering,
            synchronization2: self.required.synchronization2,
            sampler_anisotropy: self.required.sampler_anisotropy || (self.optional.sampler_anisotropy && supported.sampler_anisotropy),
            tessellation_shader: self.required.tessellation_shader || (self.optional.tessellation_shader && supported.tessellation_shader),
        }
    }

    /// Checks the versions and the features a host enabled; the error names each lack.
    pub fn check(&self, instance_version: u32, device_version: u32, enabled: &Features, supported: &Features) -> Result<(), GpuError> {
        let mut missing = Vec::new();
        let v = |x: u32| format!("{}.{}", vk::api_version_major(x), vk::api_version_minor(x));
        if instance_version < self.api_version {
            missing.push(format!("instance API version {} (needs {})", v(instance_version), v(self.api_version)));
        }
        if device_version < self.api_version {
            missing.push(format!("device API version {} (needs {})", v(device_version), v(self.api_version)));
        }
        for name in self.required.missing_from(enabled) {
            missing.push(format!("feature {name} not enabled"));
        }
        // A host cannot have enabled what the device lacks; say so rather than trust it.
        for name in enabled.missing_from(supported) {
            missing.push(format!("feature {name} claimed enabled but not supported"));
        }
        match missing.is_empty() {
            true => Ok(()),
            false => Err(GpuError::MissingRequirement(missing.join("; "))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_what_is_missing() {
        let r = DeviceRequirements::default();
        let all = Features { dynamic_rendering: true, synchronization2: true, sampler_anisotropy: true, tessellation_shader: true };
        assert!(r.check(vk::API_VERSION_1_3, vk::API_VERSION_1_3, &all, &all).is_ok());
        let no_sync = Features { synchronization2: false, ..all };
        let e = r.check(vk::API_VERSION_1_3, vk::API_VERSION_1_3, &no_sync, &all).unwrap_err().to_string();
        assert!(e.contains("synchronization2") && !e.contains("dynamicRendering"), "{e}");
        let e = r.check(vk::API_VERSION_1_2, vk::API_VERSION_1_3, &all, &all).unwrap_err().to_string();
        assert!(e.contains("instance API version 1.2"), "{e}");
        // Anisotropy is optional: enabled only where supported.
        let none = Features { sampler_anisotropy: false, ..all };
        assert!(!r.to_enable(&none).sampler_anisotropy);
        assert!(r.to_enable(&all).sampler_anisotropy);
        // So is tessellation, and a host that did not enable it still passes the check.
        let no_tess = Features { tessellation_shader: false, ..all };
        assert!(!r.to_enable(&no_tess).tessellation_shader);
        assert_eq!(r.core_features(&all).tessellation_shader, vk::TRUE);
        assert_eq!(r.core_features(&no_tess).tessellation_shader, vk::FALSE);
        assert!(r.check(vk::API_VERSION_1_3, vk::API_VERSION_1_3, &no_tess, &all).is_ok());
        // A host claiming tessellation on a device without it is refused.
        let e = r.check(vk::API_VERSION_1_3, vk::API_VERSION_1_3, &all, &no_tess).unwrap_err().to_string();
        assert!(e.contains("tessellationShader claimed enabled but not supported"), "{e}");
    }
}

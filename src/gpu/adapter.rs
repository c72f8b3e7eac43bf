//! Physical devices: what each one is, whether ashlar can use it, and which one to pick.
//!
//! Preference is discrete, then integrated, then virtual, then CPU (lavapipe); a selector (an
//! index into `ashlar info`'s list, or a case-insensitive name substring) overrides it.

use std::ffi::CStr;

use ash::vk;

use super::error::{GpuError, VkCheck};
use super::instance::{version_string, Instance};
use super::requirements::{DeviceRequirements, Features};

#[derive(Clone, Debug)]
/// A physical device: what it is and whether ashlar can use it.
pub struct Adapter {
    /// Its index in the loader's list (what `--device N` names).
    pub index: usize,
    pub(crate) raw: vk::PhysicalDevice,
    /// `deviceName`.
    pub name: String,
    /// Discrete, integrated, virtual or CPU.
    pub device_type: vk::PhysicalDeviceType,
    /// The device's Vulkan version.
    pub api_version: u32,
    /// `VkPhysicalDeviceDriverProperties::driverName`.
    pub driver_name: String,
    /// `VkPhysicalDeviceDriverProperties::driverInfo`.
    pub driver_info: String,
    /// Every core property, limits included.
    pub properties: vk::PhysicalDeviceProperties,
    /// What the device supports.
    pub features: Features,
    /// Whether anisotropic filtering is enabled on the device ashlar uses.
    pub anisotropy: bool,
    /// The graphics queue family, or why the device cannot be used.
    pub usable: Result<u32, String>,
}

impl Adapter {
    /// The device type as one word: discrete, integrated, virtual, cpu or other.
    pub fn type_name(&self) -> &'static str {
        match self.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => "discrete",
            vk::PhysicalDeviceType::INTEGRATED_GPU => "integrated",
            vk::PhysicalDeviceType::VIRTUAL_GPU => "virtual",
            vk::PhysicalDeviceType::CPU => "cpu",
            _ => "other",
        }
    }

    fn rank(&self) -> u32 {
        match self.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 0,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 3,
            _ => 4,
        }
    }

    /// The `VkPhysicalDevice`.
    pub fn raw(&self) -> vk::PhysicalDevice {
        self.raw
    }

    /// The device's limits.
    pub fn limits(&self) -> &vk::PhysicalDeviceLimits {
        &self.properties.limits
    }
}

fn c_chars(chars: &[std::ffi::c_char]) -> String {
    let bytes: Vec<u8> = chars.iter().take_while(|&&c| c != 0).map(|&c| c as u8).collect();
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Every physical device with its properties and whether ashlar can use it.
pub fn enumerate(instance: &Instance) -> Result<Vec<Adapter>, GpuError> {
    // SAFETY: the instance is alive for the call.
    let devices = unsafe { instance.raw.enumerate_physical_devices() }.check("vkEnumeratePhysicalDevices")?;
    if devices.is_empty() {
        return Err(GpuError::NoDriver("the loader found no physical device".into()));
    }
    // SAFETY: each handle was just enumerated from this instance.
    Ok(devices.into_iter().enumerate().map(|(index, pd)| unsafe { describe(&instance.raw, pd, index) }).collect())
}

/// What one physical device is and whether ashlar can use it.
///
/// # Safety
/// `pd` must be a physical device of `raw`, an instance of API version 1.3 or later.
pub(crate) unsafe fn describe(raw: &ash::Instance, pd: vk::PhysicalDevice, index: usize) -> Adapter {
    // SAFETY: the caller guarantees `pd` belongs to `raw`, as for every query below.
    let properties = unsafe { raw.get_physical_device_properties(pd) };
    let name = properties.device_name_as_c_str().map(CStr::to_string_lossy).unwrap_or_default().into_owned();
    let (mut driver_name, mut driver_info) = (String::new(), String::new());
    if properties.api_version >= vk::API_VERSION_1_2 {
        let mut driver = vk::PhysicalDeviceDriverProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut driver);
        // SAFETY: as above; the driver-properties struct is core in 1.2.
        unsafe { raw.get_physical_device_properties2(pd, &mut props2) };
        driver_name = c_chars(&driver.driver_name);
        driver_info = c_chars(&driver.driver_info);
    }
    // SAFETY: as above.
    let features = unsafe { Features::supported(raw, pd) };
    // SAFETY: as above.
    let families = unsafe { raw.get_physical_device_queue_family_properties(pd) };
    let graphics = families.iter().position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS));
    let needs = DeviceRequirements::default();
    let lacking = needs.required.missing_from(&features);
    let usable = if properties.api_version < needs.api_version {
        Err(format!("Vulkan {} < 1.3", version_string(properties.api_version)))
    } else if !lacking.is_empty() {
        Err(format!("no {}", lacking.join(", no ")))
    } else if let Some(q) = graphics {
        Ok(q as u32)
    } else {
        Err("no graphics queue".into())
    };
    Adapter {
        index,
        raw: pd,
        name,
        device_type: properties.device_type,
        api_version: properties.api_version,
        driver_name,
        driver_info,
        properties,
        features,
        anisotropy: features.sampler_anisotropy,
        usable,
    }
}

/// Picks the device: the one `selector` names, else the best-ranked usable one.
pub fn choose(adapters: &[Adapter], selector: Option<&str>) -> Result<Adapter, GpuError> {
    let list = || {
        adapters
            .iter()
            .map(|a| format!("  {}: {} ({}){}", a.index, a.name, a.type_name(), match &a.usable {
                Ok(_) => String::new(),
                Err(why) => format!(" unusable: {why}"),
            }))
            .collect::<Vec<_>>()
            .join("\n")
    };
    if let Some(sel) = selector.map(str::trim).filter(|s| !s.is_empty()) {
        let found = match sel.parse::<usize>() {
            Ok(i) => adapters.iter().find(|a| a.index == i),
            Err(_) => {
                let needle = sel.to_lowercase();
                adapters.iter().find(|a| a.name.to_lowercase().contains(&needle))
            }
        };
        let a = found.ok_or_else(|| {
            GpuError::NoUsableDevice(format!("no Vulkan device matches `{sel}`; the devices are:\n{}", list()))
        })?;
        return match &a.usable {
            Ok(_) => Ok(a.clone()),
            Err(why) => Err(GpuError::NoUsableDevice(format!("device `{}` cannot be used: {why}", a.name))),
        };
    }
    adapters
        .iter()
        .filter(|a| a.usable.is_ok())
        .min_by_key(|a| (a.rank(), a.index))
        .cloned()
        .ok_or_else(|| {
            GpuError::NoUsableDevice(format!(
                "no device has Vulkan 1.3 with dynamic rendering and synchronization2:\n{}",
                list()
            ))
        })
}

//! Errors of the renderer, as values.

/// What the off-screen renderer tells the user when it finds no GPU adapter.
///
/// Kept in one place so the CLI, the tests and the windowed app say the same thing.
pub const NO_ADAPTER_HELP: &str = "no wgpu adapter found (no GPU and no software rasteriser). \
On Debian/Ubuntu install the CPU drivers: `sudo apt-get install mesa-vulkan-drivers libvulkan1 \
libegl1 libgl1-mesa-dri`, then run with `WGPU_BACKEND=vulkan \
VK_DRIVER_FILES=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json` (lavapipe) or `WGPU_BACKEND=gl` \
(llvmpipe via EGL); set `XDG_RUNTIME_DIR` to a private 0700 folder to silence harmless warnings";

/// Everything that can go wrong while setting up or using the renderer.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter (GPU or software) was found. The message names the Debian
    /// packages and environment variables that provide a CPU adapter.
    #[error("{help} ({detail})")]
    NoAdapter {
        /// Installation help, [`NO_ADAPTER_HELP`].
        help: &'static str,
        /// What wgpu reported.
        detail: String,
    },
    /// An adapter exists but refused to create a device.
    #[error("the wgpu adapter `{adapter}` could not create a device: {source}")]
    RequestDevice {
        /// Adapter name as reported by the driver.
        adapter: String,
        /// The wgpu error.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// A requested image size is zero or larger than the device allows.
    #[error("invalid render size {width}x{height} (each side must be 1..={max})")]
    InvalidSize {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Largest side the device supports.
        max: u32,
    },
    /// The off-screen target format is not one the read-back understands.
    #[error("unsupported off-screen format {0:?} (use Rgba8Unorm or Rgba8UnormSrgb)")]
    UnsupportedFormat(wgpu::TextureFormat),
    /// Mapping the read-back buffer failed.
    #[error("reading the rendered frame back from the GPU failed: {0}")]
    Readback(String),
}

impl RenderError {
    /// A [`RenderError::NoAdapter`] with the given wgpu detail.
    pub fn no_adapter(detail: impl Into<String>) -> Self {
        RenderError::NoAdapter {
            help: NO_ADAPTER_HELP,
            detail: detail.into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_adapter_message_names_packages_and_env_vars() {
        let msg = RenderError::no_adapter("none").to_string();
        for needle in [
            "mesa-vulkan-drivers",
            "libvulkan1",
            "libegl1",
            "libgl1-mesa-dri",
            "WGPU_BACKEND",
            "VK_DRIVER_FILES",
        ] {
            assert!(msg.contains(needle), "{needle} missing from {msg}");
        }
    }
}

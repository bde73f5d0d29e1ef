//! # rollsim-render
//!
//! The wgpu renderer and egui HUD of rollsim. Its input is a [`Snapshot`]
//! plus the static [`SceneInfo`] — never the physics internals.
//!
//! - [`Renderer`] draws into any texture view (a winit surface texture in the
//!   windowed app, or the off-screen target): one render pass for the scene
//!   (ground, shadow, truck, pylons, posts, trees, sky dome, and the HUD's
//!   opaque plates) and one for egui (HUD text and lines, plus the caller's
//!   [`HudOptions::messages`] and [`HudOptions::extra`] content).
//! - [`OffscreenRenderer`] creates its own adapter (no surface) and reads
//!   frames back as [`image::RgbaImage`]s for `rollsim render` and the
//!   screenshot tests. No adapter → [`RenderError::NoAdapter`] naming the
//!   packages to install.
//! - [`Camera`] / [`CameraKind`]: the driver's eye (rolls with the body, so the
//!   horizon tilts by φ + θ) and a chase view. Blending cameras over time is
//!   the caller's job ([`Camera::lerp`] helps).
//!
//! Built to run on Mesa lavapipe (a CPU rasteriser): lighting and fog are
//! per vertex, fragment shaders only pass colours through, the sky is drawn
//! after the scene, the HUD's filled areas are opaque plates rather than
//! blended egui shapes, and MSAA is off by default. Colours leave the shaders
//! gamma-encoded for `*Unorm` targets (what [`OffscreenRenderer`] uses) and
//! linear for `*Srgb` targets (typical window surfaces); both look the same.
//!
//! World axes follow ISO 8855 (x forward along the road, y left, z up).
//! Angles are radians everywhere except on the HUD, which shows degrees.

pub mod camera;
pub mod error;
pub mod fixtures;
pub mod fonts;
pub mod gpu;
pub mod hud;
pub mod mesh;
pub mod offscreen;
pub mod overlay;
pub mod palette;
pub mod pose;
pub mod readback;
pub mod renderer;
pub mod scene;
pub mod shaders;

pub use camera::{Camera, CameraKind, CompareCamera};
pub use error::{RenderError, NO_ADAPTER_HELP};
pub use hud::{CompareHud, HudOptions, Timeline};
pub use offscreen::{OffscreenRenderer, OFFSCREEN_FORMAT};
pub use renderer::{Frame, Renderer, RendererOptions};
pub use rollsim_core::sim::{SceneInfo, Snapshot};

/// Re-exported so callers use the same versions.
pub use egui;
pub use image;
pub use wgpu;

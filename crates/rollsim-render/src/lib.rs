//! # rollsim-render
//!
//! The wgpu renderer and egui HUD of rollsim. Its input is a
//! [`Snapshot`](rollsim_core::sim::Snapshot) plus the static
//! [`SceneInfo`](rollsim_core::sim::SceneInfo) — never the physics internals.
//!
//! - [`Renderer`] draws the scene (sky, ground, road, pylons, truck) in one
//!   render pass and the HUD in a second one into any texture view: a winit
//!   surface texture in the windowed app, or the off-screen target.
//! - [`OffscreenRenderer`] creates its own adapter (no surface) and reads
//!   frames back as [`image::RgbaImage`]s for `rollsim render` and the
//!   screenshot tests.
//! - [`Camera`] / [`CameraKind`]: the driver's eye (rolls with the body, so the
//!   horizon tilts by φ + θ) and a chase view.
//! - [`HudOptions`]: messages and extra egui content on top of the HUD.
//!
//! World axes follow ISO 8855 (x forward along the road, y left, z up).
//! Angles are radians everywhere except on the HUD, which shows degrees.

pub mod camera;
pub mod error;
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

pub use camera::{Camera, CameraKind};
pub use error::{RenderError, NO_ADAPTER_HELP};
pub use hud::HudOptions;
pub use offscreen::{OffscreenRenderer, OFFSCREEN_FORMAT};
pub use renderer::{Frame, Renderer, RendererOptions};
pub use rollsim_core::sim::{SceneInfo, Snapshot};

/// Re-exported so callers use the same versions.
pub use egui;
pub use image;
pub use wgpu;

//! The head-up display, drawn with egui's painter (no windows, so every frame
//! is laid out the same way, with no first-frame sizing pass):
//! DRIVER / RAC OVERRIDE indicator, R bar with the ±(1 − ε) thresholds, speed,
//! a steering wheel with the driver's and the RAC's markings, sim time, pylons
//! hit, caller messages, and the WHEEL LIFT / ROLLOVER banners.

pub mod layout;

use egui::{Align2, Color32, FontFamily, FontId, Painter, Pos2, Rect, Stroke, StrokeKind, Vec2};
use rollsim_core::sim::{ContactPhase, SceneInfo, SteeringMode, Snapshot};

use crate::fonts;
use layout::*;

/// What the HUD shows besides the snapshot, and extra egui content.
#[derive(Clone, Copy)]
pub struct HudOptions<'a> {
    /// Draw the HUD at all.
    pub enabled: bool,
    /// Pixels per point; `None` picks [`layout::auto_pixels_per_point`].
    pub pixels_per_point: Option<f32>,
    /// Lines shown top right (status, hints, recording…).
    pub messages: &'a [String],
    /// Extra egui content drawn after the HUD (debug overlay, menus).
    pub extra: Option<&'a dyn Fn(&egui::Context)>,
}

impl Default for HudOptions<'_> {
    fn default() -> Self {
        HudOptions {
            enabled: true,
            pixels_per_point: None,
            messages: &[],
            extra: None,
        }
    }
}

impl std::fmt::Debug for HudOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HudOptions")
            .field("enabled", &self.enabled)
            .field("pixels_per_point", &self.pixels_per_point)
            .field("messages", &self.messages)
            .field("extra", &self.extra.is_some())
            .finish()
    }
}

/// Characters the HUD may print, laid out once per frame at every HUD size so
/// the glyph atlas is filled in the same order whatever the content.
const CHARSET: &str = " 0123456789+-\u{2212}.,:;/()%°=εφθ±ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz!?'\"_<>[]#&*";

/// Text sizes used by the HUD \[points].
const SIZES: [f32; 5] = [14.0, 18.0, 24.0, 44.0, 60.0];

const PANEL: Color32 = Color32::from_rgba_premultiplied(0, 0, 0, 150);
const TEXT: Color32 = Color32::from_rgb(245, 245, 245);
const DIM: Color32 = Color32::from_rgb(190, 190, 190);
/// Colour of the driver's marking and label.
pub const DRIVER_COLOUR: Color32 = Color32::from_rgb(80, 200, 255);
/// Colour of the RAC's marking, label and override indicator.
pub const RAC_COLOUR: Color32 = Color32::from_rgb(255, 140, 0);

fn rgb(c: [u8; 3]) -> Color32 {
    Color32::from_rgb(c[0], c[1], c[2])
}

fn font(size: f32) -> FontId {
    FontId::new(size, FontFamily::Proportional)
}

fn bold(size: f32) -> FontId {
    FontId::new(size, fonts::bold())
}

/// Lays out [`CHARSET`] at every size in both families (cached by egui after
/// the first frame), so the atlas content does not depend on frame order.
pub fn warm_glyph_atlas(painter: &Painter) {
    for size in SIZES {
        for f in [font(size), bold(size)] {
            let _ = painter.layout_no_wrap(CHARSET.to_owned(), f, TEXT);
        }
    }
}

/// Draws the HUD for `s` into `ctx` (call inside an egui pass).
pub fn draw(ctx: &egui::Context, scene: &SceneInfo, s: &Snapshot, opts: &HudOptions<'_>) {
    let painter = ctx.layer_painter(egui::LayerId::new(
        egui::Order::Background,
        egui::Id::unique("rollsim-hud"),
    ));
    warm_glyph_atlas(&painter);
    let screen = ctx.content_rect();
    mode_indicator(&painter, screen, s);
    let below = time_and_pylons(&painter, screen, scene, s);
    messages(&painter, screen, below, opts.messages);
    speed(&painter, screen, s);
    let bar_bottom = r_bar(&painter, screen, s);
    steering_wheel(&painter, screen, s);
    banners(&painter, screen, bar_bottom, s);
}

const M: f32 = 16.0;

fn mode_indicator(p: &Painter, screen: Rect, s: &Snapshot) {
    let rect = Rect::from_min_size(screen.min + Vec2::splat(M), Vec2::new(270.0, 56.0));
    let (title, fill, text) = match s.mode {
        SteeringMode::Driver => ("DRIVER", Color32::from_rgb(25, 120, 60), TEXT),
        SteeringMode::Override => ("RAC OVERRIDE", RAC_COLOUR, Color32::BLACK),
    };
    p.rect_filled(rect, 8.0, fill);
    p.rect_stroke(rect, 8.0, Stroke::new(2.0, Color32::WHITE), StrokeKind::Inside);
    p.text(rect.center(), Align2::CENTER_CENTER, title, bold(24.0), text);
    let sub = match (s.controller_active, s.epsilon) {
        (true, Some(e)) => format!("RAC armed, \u{3b5} = {e:.2}"),
        (true, None) => "RAC armed".to_owned(),
        (false, _) => "RAC off".to_owned(),
    };
    let sub_pos = rect.left_bottom() + Vec2::new(5.0, 10.0);
    label(p, sub_pos, Align2::LEFT_TOP, sub, font(18.0), TEXT);
}

/// Text with a translucent panel behind it.
fn label(p: &Painter, pos: Pos2, anchor: Align2, text: String, f: FontId, color: Color32) -> Rect {
    let galley = p.layout_no_wrap(text, f, color);
    let rect = anchor.anchor_size(pos, galley.size());
    p.rect_filled(rect.expand(5.0), 5.0, PANEL);
    p.galley(rect.min, galley, color);
    rect
}

/// Width reserved for each top corner group \[points].
const CORNER: f32 = 290.0;

/// Sim time and pylons hit, top right; returns the bottom of the panel.
fn time_and_pylons(p: &Painter, screen: Rect, scene: &SceneInfo, s: &Snapshot) -> f32 {
    let right = screen.right() - M - 5.0;
    let top = screen.top() + M + 5.0;
    let r1 = label(p, Pos2::new(right, top), Align2::RIGHT_TOP, format!("t {}", format_time(s.t)), bold(24.0), TEXT);
    let total = scene.course.pylons.len();
    let colour = if s.pylons_hit > 0 { rgb(AMBER) } else { TEXT };
    let text = format!("pylons hit {} / {}", s.pylons_hit, total);
    let r2 = label(p, Pos2::new(right, r1.bottom() + 12.0), Align2::RIGHT_TOP, text, font(18.0), colour);
    r2.bottom()
}

fn messages(p: &Painter, screen: Rect, top: f32, lines: &[String]) {
    let mut pos = Pos2::new(screen.right() - M - 5.0, top + 16.0);
    for line in lines {
        let r = label(p, pos, Align2::RIGHT_TOP, line.clone(), font(18.0), TEXT);
        pos.y = r.bottom() + 12.0;
    }
}

fn speed(p: &Painter, screen: Rect, s: &Snapshot) {
    let anchor = Pos2::new(screen.left() + M, screen.bottom() - M);
    let panel = Rect::from_min_size(anchor - Vec2::new(0.0, 96.0), Vec2::new(200.0, 96.0));
    p.rect_filled(panel, 8.0, PANEL);
    p.text(
        Pos2::new(panel.right() - 78.0, panel.center().y + 4.0),
        Align2::RIGHT_CENTER,
        format!("{:.0}", speed_kmh(s.v)),
        bold(60.0),
        TEXT,
    );
    p.text(
        Pos2::new(panel.right() - 70.0, panel.center().y + 18.0),
        Align2::LEFT_CENTER,
        "km/h",
        font(18.0),
        DIM,
    );
}

/// The R bar: centred, filled from 0 towards R in the warning colour, with
/// ticks at −1, −0.5, 0, 0.5, 1 and the ±(1 − ε) thresholds. Returns the
/// bottom of its panel.
fn r_bar(p: &Painter, screen: Rect, s: &Snapshot) -> f32 {
    let width = (screen.width() - 2.0 * (M + CORNER + 24.0)).clamp(260.0, 560.0);
    let bar = Rect::from_center_size(
        Pos2::new(screen.center().x, screen.top() + M + 48.0),
        Vec2::new(width, 26.0),
    );
    let panel = Rect::from_min_max(bar.min - Vec2::new(14.0, 40.0), bar.max + Vec2::new(14.0, 30.0));
    p.rect_filled(panel, 8.0, PANEL);
    let r = s.rollover_coefficient;
    let level = warn_level(r, s.epsilon);
    let colour = rgb(ramp_colour(level));
    p.text(
        Pos2::new(bar.left(), bar.top() - 8.0),
        Align2::LEFT_BOTTOM,
        "ROLLOVER COEFFICIENT R",
        font(18.0),
        DIM,
    );
    p.text(
        Pos2::new(bar.right(), bar.top() - 6.0),
        Align2::RIGHT_BOTTOM,
        format!("R {}", format_r(r)),
        bold(24.0),
        colour,
    );
    p.rect_filled(bar, 4.0, Color32::from_rgb(45, 45, 50));
    let (x0, x1) = (bar.left(), bar.right());
    let cx = bar_x(x0, x1, 0.0);
    let fx = bar_x(x0, x1, bar_fill(r));
    let fill = Rect::from_x_y_ranges(cx.min(fx)..=cx.max(fx), bar.y_range());
    if fill.width() > 0.0 {
        p.rect_filled(fill, 0.0, colour);
    }
    p.rect_stroke(bar, 4.0, Stroke::new(2.0, Color32::WHITE), StrokeKind::Outside);
    for (v, text) in [(-1.0, "\u{2212}1"), (-0.5, ""), (0.0, "0"), (0.5, ""), (1.0, "+1")] {
        let x = bar_x(x0, x1, v);
        let h = if text.is_empty() { 6.0 } else { 10.0 };
        p.line_segment([Pos2::new(x, bar.bottom()), Pos2::new(x, bar.bottom() + h)], Stroke::new(2.0, TEXT));
        if !text.is_empty() {
            p.text(Pos2::new(x, bar.bottom() + 10.0), Align2::CENTER_TOP, text, font(14.0), DIM);
        }
    }
    if let Some((lo, hi)) = thresholds(s.epsilon) {
        for t in [lo, hi] {
            let x = bar_x(x0, x1, t);
            p.line_segment(
                [Pos2::new(x, bar.top() - 6.0), Pos2::new(x, bar.bottom() + 6.0)],
                Stroke::new(4.0, Color32::from_rgb(255, 60, 220)),
            );
        }
        p.text(
            Pos2::new(bar_x(x0, x1, hi), bar.bottom() + 10.0),
            Align2::RIGHT_TOP,
            "1\u{2212}\u{3b5} ",
            font(14.0),
            Color32::from_rgb(255, 120, 230),
        );
    }
    panel.bottom()
}

/// A steering wheel turned by the driver's angle; a second marking shows the
/// RAC's command while it overrides.
fn steering_wheel(p: &Painter, screen: Rect, s: &Snapshot) {
    let radius = 58.0;
    let c = Pos2::new(screen.right() - M - 20.0 - radius, screen.bottom() - M - radius - 62.0);
    let panel = Rect::from_min_max(
        Pos2::new(c.x - radius - 20.0, c.y - radius - 18.0),
        Pos2::new(c.x + radius + 20.0, screen.bottom() - M),
    );
    p.rect_filled(panel, 8.0, PANEL);
    let a = s.steering_wheel_driver;
    let dir = |angle: f64| {
        let d = marker_direction(angle);
        Vec2::new(d[0], d[1])
    };
    let rim = Color32::from_rgb(200, 200, 205);
    p.circle_stroke(c, radius, Stroke::new(9.0, rim));
    // Three spokes at 9, 3 and 6 o'clock, turned with the wheel.
    for k in [-1.0f64, 1.0, 2.0] {
        let d = dir(a + k * std::f64::consts::FRAC_PI_2);
        p.line_segment([c, c + d * (radius - 4.0)], Stroke::new(7.0, rim));
    }
    p.circle_filled(c, 14.0, Color32::from_rgb(60, 60, 65));
    let marker = |angle: f64, colour: Color32, width: f32| {
        let d = dir(angle);
        p.line_segment([c + d * (radius - 12.0), c + d * (radius + 12.0)], Stroke::new(width, colour));
    };
    marker(a, DRIVER_COLOUR, 9.0);
    let overriding = s.mode == SteeringMode::Override;
    if overriding {
        marker(s.steering_wheel_command, RAC_COLOUR, 7.0);
    }
    let mut y = c.y + radius + 14.0;
    p.text(Pos2::new(c.x, y), Align2::CENTER_TOP, format!("driver {}", format_degrees(a)), font(18.0), DRIVER_COLOUR);
    y += 22.0;
    if overriding {
        p.text(
            Pos2::new(c.x, y),
            Align2::CENTER_TOP,
            format!("RAC {}", format_degrees(s.steering_wheel_command)),
            font(18.0),
            RAC_COLOUR,
        );
    }
}

/// ROLLOVER (red) or WHEEL LIFT (amber) across the screen, just below the R bar
/// (above the truck in the chase view).
fn banners(p: &Painter, screen: Rect, top: f32, s: &Snapshot) {
    let (text, fill, colour) = if s.phase == ContactPhase::RolledOver || s.rolled_over {
        ("ROLLOVER", Color32::from_rgb(200, 20, 20), Color32::WHITE)
    } else if s.phase == ContactPhase::Tipping {
        ("WHEEL LIFT", rgb(AMBER), Color32::BLACK)
    } else {
        return;
    };
    let band = Rect::from_min_size(Pos2::new(screen.left(), top + 14.0), Vec2::new(screen.width(), 80.0));
    p.rect_filled(band, 0.0, fill.gamma_multiply(0.85));
    p.text(band.center(), Align2::CENTER_CENTER, text, bold(60.0), colour);
}

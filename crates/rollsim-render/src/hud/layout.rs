//! The HUD's arithmetic, without egui or a GPU: R bar geometry, warning colour
//! ramp, steering-wheel marker directions, unit conversion and formatting.
//! Angles arrive in radians and leave as degrees (degrees only at the UI).

/// Reference height of the HUD design \[points]: at 720 px the HUD is drawn 1:1.
pub const DESIGN_HEIGHT: f32 = 720.0;

/// |R| at which the bar turns red when no controller sets ε.
pub const DEFAULT_RED_AT: f64 = 0.9;

/// Green of a safe |R|.
pub const GREEN: [u8; 3] = [40, 190, 70];
/// Amber of a growing |R|.
pub const AMBER: [u8; 3] = [255, 176, 0];
/// Red of |R| at or past the threshold.
pub const RED: [u8; 3] = [235, 35, 30];

/// Pixels per point for a target of `size` pixels: the HUD scales with the
/// height (1.0 at 720 px), but never below 0.6 so small frames stay legible.
pub fn auto_pixels_per_point(size: [u32; 2]) -> f32 {
    (size[1] as f32 / DESIGN_HEIGHT).max(0.6)
}

/// R clamped to −1..1, as the signed fill of the bar from its centre.
pub fn bar_fill(r: f64) -> f32 {
    if r.is_finite() {
        r.clamp(-1.0, 1.0) as f32
    } else {
        0.0
    }
}

/// The x of value `v` (−1..1) on a bar from `x0` (R = −1) to `x1` (R = +1).
pub fn bar_x(x0: f32, x1: f32, v: f32) -> f32 {
    let v = v.clamp(-1.0, 1.0);
    x0 + (x1 - x0) * 0.5 * (v + 1.0)
}

/// The override thresholds ±(1 − ε) when a controller is active.
pub fn thresholds(epsilon: Option<f64>) -> Option<(f32, f32)> {
    epsilon
        .filter(|e| e.is_finite())
        .map(|e| (1.0 - e).clamp(0.0, 1.0) as f32)
        .map(|t| (-t, t))
}

/// Warning level of |R| in 0..1: 0 green, 0.5 amber, 1 red. Red is reached at
/// the override threshold 1 − ε (or [`DEFAULT_RED_AT`]); amber at 70 % of it;
/// below 45 % of it the bar stays green.
pub fn warn_level(r: f64, epsilon: Option<f64>) -> f32 {
    let red_at = thresholds(epsilon)
        .map(|(_, t)| t as f64)
        .unwrap_or(DEFAULT_RED_AT)
        .max(1e-3);
    let a = if r.is_finite() { r.abs() } else { 1.0 };
    let (g, am) = (0.45 * red_at, 0.7 * red_at);
    let level = if a <= g {
        0.0
    } else if a <= am {
        0.5 * (a - g) / (am - g)
    } else if a < red_at {
        0.5 + 0.5 * (a - am) / (red_at - am)
    } else {
        1.0
    };
    level as f32
}

/// Colour (sRGB) of a warning level: green → amber → red.
pub fn ramp_colour(level: f32) -> [u8; 3] {
    let l = level.clamp(0.0, 1.0);
    let (a, b, t) = if l <= 0.5 {
        (GREEN, AMBER, l / 0.5)
    } else {
        (AMBER, RED, (l - 0.5) / 0.5)
    };
    let mix = |i: usize| (a[i] as f32 + (b[i] as f32 - a[i] as f32) * t).round() as u8;
    [mix(0), mix(1), mix(2)]
}

/// Screen direction (x right, y down) of a steering-wheel marker that sits at
/// 12 o'clock when straight and turns counter-clockwise for a positive (left)
/// angle \[rad].
pub fn marker_direction(angle: f64) -> [f32; 2] {
    let (s, c) = (angle as f32).sin_cos();
    [-s, -c]
}

/// Radians → degrees.
pub fn degrees(rad: f64) -> f64 {
    rad.to_degrees()
}

/// m/s → km/h.
pub fn speed_kmh(v: f64) -> f64 {
    v * 3.6
}

/// A signed angle in whole degrees, e.g. `+45°`, `−12°`, `0°` (typographic minus).
pub fn format_degrees(rad: f64) -> String {
    let d = degrees(rad).round();
    if d == 0.0 {
        "0°".to_owned()
    } else if d > 0.0 {
        format!("+{d:.0}°")
    } else {
        format!("\u{2212}{:.0}°", -d)
    }
}

/// R with sign and two decimals, e.g. `+0.83`.
pub fn format_r(r: f64) -> String {
    let v = if r.is_finite() { r } else { 0.0 };
    if v < 0.0 && (v * 100.0).round() != 0.0 {
        format!("\u{2212}{:.2}", -v)
    } else {
        format!("+{:.2}", v.abs())
    }
}

/// Simulation time, e.g. `12.34 s`.
pub fn format_time(t: f64) -> String {
    format!("{t:.2} s")
}

/// Screen margin of the HUD \[points].
pub const MARGIN: f32 = 16.0;
/// Height of the compare view's R panel with its two bars \[points].
pub const COMPARE_PANEL_HEIGHT: f32 = 148.0;
/// Radius of the steering-wheel graphic \[points].
pub const WHEEL_RADIUS: f32 = 54.0;

/// Where every HUD element goes on a screen of `screen` points (origin top
/// left, y down). Shared by the plates (drawn by the scene pass) and the egui
/// text and lines drawn over them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HudLayout {
    /// The whole screen.
    pub screen: egui::Rect,
    /// DRIVER / RAC OVERRIDE badge.
    pub badge: egui::Rect,
    /// Panel under the badge with the controller status.
    pub status: egui::Rect,
    /// Time and pylons panel, top right.
    pub time: egui::Rect,
    /// Panel around the R bar, top centre.
    pub r_panel: egui::Rect,
    /// The R bar itself (R = −1 at the left edge, +1 at the right).
    pub bar: egui::Rect,
    /// Speed panel, bottom left.
    pub speed: egui::Rect,
    /// Steering-wheel panel, bottom right.
    pub wheel_panel: egui::Rect,
    /// Centre of the steering wheel.
    pub wheel_centre: egui::Pos2,
    /// ROLLOVER / WHEEL LIFT banner, below the R bar.
    pub banner: egui::Rect,
    /// Compare view: the second (uncontrolled truck's) R bar under [`Self::bar`].
    pub bar2: Option<egui::Rect>,
    /// Compare view: the timeline panel along the bottom.
    pub timeline: Option<egui::Rect>,
    /// Compare view: the time axis inside [`Self::timeline`] (t = 0 at its left edge).
    pub track: Option<egui::Rect>,
}

impl HudLayout {
    /// Top of a caller message `width` points wide, right-aligned to the
    /// time panel, that would start at `y`: lower where it would reach over
    /// the R panel or the banner under it.
    pub fn message_top(&self, width: f32, y: f32) -> f32 {
        let left = self.time.right() - width;
        let mut y = y;
        if left < self.r_panel.right() + 8.0 {
            y = y.max(self.r_panel.bottom() + 8.0);
        }
        if left < self.banner.right() + 8.0 {
            y = y.max(self.banner.bottom() + 8.0);
        }
        y
    }

    /// The layout for a screen of `size` = \[width, height] points.
    pub fn new(size: [f32; 2]) -> Self {
        use egui::{pos2, vec2, Rect};
        let [w, h] = [size[0].max(1.0), size[1].max(1.0)];
        let m = MARGIN;
        let badge = Rect::from_min_size(pos2(m, m), vec2(230.0, 46.0));
        let status = Rect::from_min_size(badge.left_bottom(), vec2(badge.width(), 28.0));
        let time = Rect::from_min_max(pos2(w - m - 200.0, m), pos2(w - m, m + 62.0));
        let bar_width = (w - 2.0 * (m + 260.0 + 24.0)).clamp(260.0, 560.0);
        let r_panel = Rect::from_center_size(pos2(0.5 * w, m + 48.0), vec2(bar_width + 28.0, 96.0));
        let bar = Rect::from_min_size(
            pos2(r_panel.left() + 14.0, r_panel.top() + 38.0),
            vec2(bar_width, 24.0),
        );
        let speed = Rect::from_min_max(pos2(m, h - m - 86.0), pos2(m + 210.0, h - m));
        let r = WHEEL_RADIUS;
        let wheel_panel = Rect::from_min_max(
            pos2(w - m - 2.0 * r - 40.0, h - m - 2.0 * r - 78.0),
            pos2(w - m, h - m),
        );
        let wheel_centre = pos2(wheel_panel.center().x, wheel_panel.top() + 18.0 + r);
        let banner = Rect::from_min_size(
            pos2(0.5 * w - 0.5 * w.min(560.0), r_panel.bottom() + 14.0),
            vec2(w.min(560.0), 76.0),
        );
        HudLayout {
            screen: Rect::from_min_size(egui::Pos2::ZERO, vec2(w, h)),
            badge,
            status,
            time,
            r_panel,
            bar,
            speed,
            wheel_panel,
            wheel_centre,
            banner,
            bar2: None,
            timeline: None,
            track: None,
        }
    }

    /// The compare view's layout: the R panel holds two labelled bars (the
    /// banner moves below it) and a timeline strip runs along the bottom
    /// between the speed and steering-wheel panels.
    pub fn compare(size: [f32; 2]) -> Self {
        use egui::{pos2, vec2, Rect};
        let mut l = Self::new(size);
        let top = MARGIN;
        l.r_panel = Rect::from_min_size(
            pos2(l.r_panel.left(), top),
            vec2(l.r_panel.width(), COMPARE_PANEL_HEIGHT),
        );
        l.bar = Rect::from_min_size(pos2(l.bar.left(), top + 32.0), l.bar.size());
        l.bar2 = Some(l.bar.translate(vec2(0.0, 64.0)));
        l.banner = l
            .banner
            .translate(vec2(0.0, l.r_panel.bottom() + 14.0 - l.banner.top()));
        let panel = Rect::from_min_max(
            pos2(l.speed.right() + MARGIN, l.screen.bottom() - MARGIN - 66.0),
            pos2(l.wheel_panel.left() - MARGIN, l.screen.bottom() - MARGIN),
        );
        l.timeline = Some(panel);
        l.track = Some(Rect::from_min_max(
            pos2(panel.left() + 12.0, panel.top() + 28.0),
            pos2(panel.right() - 12.0, panel.top() + 46.0),
        ));
        l
    }

    /// The x of time `t` on the timeline's track for a strip ending at `end` \[s].
    pub fn track_x(&self, t: f64, end: f64) -> Option<f32> {
        let track = self.track?;
        let f = if end > 0.0 && t.is_finite() {
            (t / end).clamp(0.0, 1.0) as f32
        } else {
            0.0
        };
        Some(track.left() + f * track.width())
    }

    /// The x of R = `v` on the bar.
    pub fn bar_x(&self, v: f32) -> f32 {
        bar_x(self.bar.left(), self.bar.right(), v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_messages_drop_below_the_r_panel_and_banner() {
        for size in [[1280.0, 720.0], [640.0, 360.0], [1920.0, 1080.0]] {
            let l = HudLayout::new(size);
            let y0 = l.time.bottom() + 10.0;
            // A short line stays under the time panel where that is clear of the R panel.
            if l.time.left() > l.r_panel.right() + 8.0 {
                assert_eq!(l.message_top(60.0, y0), y0, "{size:?}");
            }
            // A line reaching left past the R panel goes below it and the banner.
            let wide = l.time.right() - l.r_panel.left();
            let y = l.message_top(wide, y0);
            let line = egui::Rect::from_min_max(
                egui::pos2(l.time.right() - wide, y),
                egui::pos2(l.time.right(), y + 20.0),
            );
            assert!(!line.intersects(l.r_panel), "{size:?}");
            assert!(!line.intersects(l.banner), "{size:?}");
        }
    }

    #[test]
    fn bar_fill_clamps_and_handles_nan() {
        assert_eq!(bar_fill(0.5), 0.5);
        assert_eq!(bar_fill(-1.7), -1.0);
        assert_eq!(bar_fill(3.0), 1.0);
        assert_eq!(bar_fill(f64::NAN), 0.0);
    }

    #[test]
    fn bar_positions() {
        assert_eq!(bar_x(100.0, 300.0, 0.0), 200.0);
        assert_eq!(bar_x(100.0, 300.0, -1.0), 100.0);
        assert_eq!(bar_x(100.0, 300.0, 1.0), 300.0);
        assert_eq!(bar_x(100.0, 300.0, 0.5), 250.0);
        let (lo, hi) = thresholds(Some(0.1)).unwrap();
        assert!((hi - 0.9).abs() < 1e-6 && (lo + 0.9).abs() < 1e-6);
        assert!((bar_x(0.0, 200.0, hi) - 190.0).abs() < 1e-4);
        assert_eq!(thresholds(None), None);
    }

    #[test]
    fn colour_ramp_goes_green_amber_red() {
        assert_eq!(ramp_colour(0.0), GREEN);
        assert_eq!(ramp_colour(0.5), AMBER);
        assert_eq!(ramp_colour(1.0), RED);
        assert_eq!(warn_level(0.1, Some(0.1)), 0.0);
        assert_eq!(warn_level(0.95, Some(0.1)), 1.0);
        assert_eq!(warn_level(-0.95, Some(0.1)), 1.0);
        assert!((warn_level(0.63, Some(0.1)) - 0.5).abs() < 1e-5);
        // Monotone in |R|.
        let mut last = 0.0;
        for i in 0..=100 {
            let l = warn_level(i as f64 / 100.0, Some(0.15));
            assert!(l >= last);
            last = l;
        }
        // Without a controller red starts at the default.
        assert_eq!(warn_level(0.9, None), 1.0);
        assert!(warn_level(0.85, None) < 1.0);
    }

    #[test]
    fn markers_turn_counter_clockwise_for_left() {
        let up = marker_direction(0.0);
        assert!(up[0].abs() < 1e-6 && (up[1] + 1.0).abs() < 1e-6);
        let left = marker_direction(std::f64::consts::FRAC_PI_2);
        assert!((left[0] + 1.0).abs() < 1e-6 && left[1].abs() < 1e-6);
    }

    #[test]
    fn formatting() {
        assert_eq!(format_degrees(0.0), "0°");
        assert_eq!(format_degrees(std::f64::consts::FRAC_PI_4), "+45°");
        assert_eq!(format_degrees(-std::f64::consts::FRAC_PI_2), "\u{2212}90°");
        assert_eq!(format_r(0.834), "+0.83");
        assert_eq!(format_r(-0.5), "\u{2212}0.50");
        assert_eq!(format_r(-0.001), "+0.00");
        assert_eq!(format_time(12.345_6), "12.35 s");
        assert!((speed_kmh(20.0) - 72.0).abs() < 1e-9);
    }

    #[test]
    fn layout_keeps_elements_apart_and_on_screen() {
        for size in [
            [1280.0, 720.0],
            [1067.0, 600.0],
            [1920.0, 1080.0],
            [960.0, 720.0],
        ] {
            let l = HudLayout::new(size);
            let rects = [
                l.badge,
                l.status,
                l.time,
                l.r_panel,
                l.speed,
                l.wheel_panel,
                l.banner,
            ];
            for (i, a) in rects.iter().enumerate() {
                assert!(l.screen.contains_rect(*a), "{size:?}: {a:?} off screen");
                for b in &rects[i + 1..] {
                    let overlap = a.intersect(*b);
                    let apart = overlap.width() <= 0.0 || overlap.height() <= 0.0;
                    assert!(apart, "{size:?}: {a:?} overlaps {b:?}");
                }
            }
            assert!(l.r_panel.contains_rect(l.bar));
            // Bar ends are R = ±1, the centre R = 0.
            assert_eq!(l.bar_x(-1.0), l.bar.left());
            assert_eq!(l.bar_x(1.0), l.bar.right());
            assert!((l.bar_x(0.0) - l.bar.center().x).abs() < 1e-3);
        }
    }

    #[test]
    fn compare_layout_keeps_elements_apart_and_on_screen() {
        for size in [[1280.0, 720.0], [1067.0, 600.0], [1920.0, 1080.0]] {
            let l = HudLayout::compare(size);
            let (bar2, panel, track) = (l.bar2.unwrap(), l.timeline.unwrap(), l.track.unwrap());
            let rects = [
                l.badge,
                l.status,
                l.time,
                l.r_panel,
                l.speed,
                l.wheel_panel,
                l.banner,
                panel,
            ];
            for (i, a) in rects.iter().enumerate() {
                assert!(l.screen.contains_rect(*a), "{size:?}: {a:?} off screen");
                for b in &rects[i + 1..] {
                    let overlap = a.intersect(*b);
                    let apart = overlap.width() <= 0.0 || overlap.height() <= 0.0;
                    assert!(apart, "{size:?}: {a:?} overlaps {b:?}");
                }
            }
            assert!(l.r_panel.contains_rect(l.bar) && l.r_panel.contains_rect(bar2));
            assert!(
                bar2.top() > l.bar.bottom() + 30.0,
                "room for the second label"
            );
            assert!(panel.contains_rect(track) && track.width() > 300.0);
            assert_eq!(l.track_x(0.0, 30.0), Some(track.left()));
            assert_eq!(l.track_x(30.0, 30.0), Some(track.right()));
            assert_eq!(l.track_x(99.0, 30.0), Some(track.right()));
            assert_eq!(HudLayout::new(size).track_x(1.0, 2.0), None);
        }
    }

    #[test]
    fn pixels_per_point_scales_with_height() {
        assert_eq!(auto_pixels_per_point([1280, 720]), 1.0);
        assert_eq!(auto_pixels_per_point([1920, 1080]), 1.5);
        assert_eq!(auto_pixels_per_point([640, 360]), 0.6);
    }
}

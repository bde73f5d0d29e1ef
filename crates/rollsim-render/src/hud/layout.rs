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

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(format_time(3.14159), "3.14 s");
        assert!((speed_kmh(20.0) - 72.0).abs() < 1e-9);
    }

    #[test]
    fn pixels_per_point_scales_with_height() {
        assert_eq!(auto_pixels_per_point([1280, 720]), 1.0);
        assert_eq!(auto_pixels_per_point([1920, 1080]), 1.5);
        assert_eq!(auto_pixels_per_point([640, 360]), 0.6);
    }
}

//! The HUD's opaque rectangles ("plates": panels, badge, bar, fill, ticks,
//! threshold marks, banner), drawn by the scene pass with a trivial shader.
//! On a CPU rasteriser an opaque plate costs a fraction of an egui fill,
//! which is blended and textured; egui then draws only text and thin lines.

use rollsim_core::sim::{ContactPhase, Snapshot, SteeringMode};

use super::layout::{bar_fill, bar_x, ramp_colour, thresholds, warn_level, HudLayout, AMBER};

/// An opaque, axis-aligned rectangle in points with an sRGB colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plate {
    /// Rectangle in points (y down).
    pub rect: egui::Rect,
    /// sRGB colour.
    pub colour: [u8; 3],
}

/// Panel background.
pub const PANEL: [u8; 3] = [28, 30, 36];
/// Empty part of the R bar.
pub const BAR_BACK: [u8; 3] = [62, 64, 72];
/// Outlines and ticks.
pub const WHITE: [u8; 3] = [245, 245, 245];
/// Badge colour in driver mode.
pub const DRIVER_GREEN: [u8; 3] = [25, 120, 60];
/// Badge colour while the RAC overrides (also its steering marker).
pub const RAC_ORANGE: [u8; 3] = [255, 140, 0];
/// The ±(1 − ε) threshold marks.
pub const THRESHOLD: [u8; 3] = [255, 70, 230];
/// ROLLOVER banner.
pub const ROLLOVER_RED: [u8; 3] = [200, 20, 20];

fn push(out: &mut Vec<Plate>, rect: egui::Rect, colour: [u8; 3]) {
    out.push(Plate { rect, colour });
}

/// A filled rectangle with a `border`-wide outline.
fn framed(out: &mut Vec<Plate>, rect: egui::Rect, border: f32, edge: [u8; 3], fill: [u8; 3]) {
    push(out, rect, edge);
    push(out, rect.shrink(border), fill);
}

/// Whether the snapshot shows the ROLLOVER or WHEEL LIFT banner, and which.
pub fn banner(s: &Snapshot) -> Option<(&'static str, [u8; 3])> {
    if s.phase == ContactPhase::RolledOver || s.rolled_over {
        Some(("ROLLOVER", ROLLOVER_RED))
    } else if s.phase == ContactPhase::Tipping {
        Some(("WHEEL LIFT", AMBER))
    } else {
        None
    }
}

/// The plates of the HUD for snapshot `s`, back to front, into `out`.
pub fn plates(l: &HudLayout, s: &Snapshot, out: &mut Vec<Plate>) {
    out.clear();
    let badge = match s.mode {
        SteeringMode::Driver => DRIVER_GREEN,
        SteeringMode::Override => RAC_ORANGE,
    };
    framed(out, l.badge, 2.0, WHITE, badge);
    push(out, l.status, PANEL);
    push(out, l.time, PANEL);
    push(out, l.speed, PANEL);
    push(out, l.wheel_panel, PANEL);
    push(out, l.r_panel, PANEL);
    r_bar(out, l.bar, s.rollover_coefficient, s.epsilon);
    if let Some((_, colour)) = banner(s) {
        framed(out, l.banner, 3.0, WHITE, colour);
    }
}

/// One R bar in `bar`: frame, fill from the centre to `r` in the warning
/// colour, ticks at −1, −½, 0, ½, 1 and the ±(1 − ε) marks when ε is known.
fn r_bar(out: &mut Vec<Plate>, bar: egui::Rect, r: f64, epsilon: Option<f64>) {
    let x = |v: f32| bar_x(bar.left(), bar.right(), v);
    framed(out, bar.expand(2.0), 2.0, WHITE, BAR_BACK);
    let (x0, x1) = (x(0.0), x(bar_fill(r)));
    if (x1 - x0).abs() > 0.0 {
        let fill = egui::Rect::from_x_y_ranges(x0.min(x1)..=x0.max(x1), bar.y_range());
        push(out, fill, ramp_colour(warn_level(r, epsilon)));
    }
    for (v, long) in [
        (-1.0, true),
        (-0.5, false),
        (0.0, true),
        (0.5, false),
        (1.0, true),
    ] {
        let h = if long { 10.0 } else { 6.0 };
        let tick = egui::Rect::from_min_max(
            egui::pos2(x(v) - 1.0, bar.bottom()),
            egui::pos2(x(v) + 1.0, bar.bottom() + h),
        );
        push(out, tick, WHITE);
    }
    if let Some((lo, hi)) = thresholds(epsilon) {
        for t in [lo, hi] {
            let mark = egui::Rect::from_min_max(
                egui::pos2(x(t) - 2.0, bar.top() - 6.0),
                egui::pos2(x(t) + 2.0, bar.bottom() + 6.0),
            );
            push(out, mark, THRESHOLD);
        }
    }
}

/// Side of a legend swatch of the timeline \[points].
pub const SWATCH: f32 = 12.0;
/// The timeline's track.
pub const TRACK: [u8; 3] = [70, 74, 84];
/// The uncontrolled truck's wheel-lift mark on the timeline (yellow, apart
/// from the override orange).
pub const LIFT_YELLOW: [u8; 3] = [255, 230, 40];
/// The current-time cursor of the timeline.
pub const CURSOR: [u8; 3] = [80, 200, 255];

/// The compare view's extra plates (after [`plates`] with the compare
/// layout): the uncontrolled truck's R bar (with the controlled truck's
/// thresholds, for comparison), and the timeline panel with the override
/// intervals shaded, the ghost's first wheel lift and its rollover marked,
/// and a cursor at the current time.
pub fn compare_plates(l: &HudLayout, c: &super::CompareHud, out: &mut Vec<Plate>) {
    let eps = c.controlled.epsilon;
    if let Some(bar2) = l.bar2 {
        r_bar(out, bar2, c.uncontrolled.rollover_coefficient, eps);
    }
    let (Some(panel), Some(track)) = (l.timeline, l.track) else {
        return;
    };
    push(out, panel, PANEL);
    push(out, track, TRACK);
    let tl = &c.timeline;
    let x = |t: f64| l.track_x(t, tl.end).unwrap_or(track.left());
    for &(a, b) in &tl.overrides {
        let (x0, x1) = (x(a), x(b).max(x(a) + 2.0));
        push(
            out,
            egui::Rect::from_x_y_ranges(x0..=x1, track.y_range()),
            RAC_ORANGE,
        );
    }
    let mark = |out: &mut Vec<Plate>, t: Option<f64>, colour| {
        if let Some(t) = t {
            let r = egui::Rect::from_min_max(
                egui::pos2(x(t) - 2.0, track.top() - 5.0),
                egui::pos2(x(t) + 2.0, track.bottom() + 5.0),
            );
            push(out, r, colour);
        }
    };
    mark(out, tl.ghost_lift, LIFT_YELLOW);
    mark(out, tl.ghost_rollover, ROLLOVER_RED);
    let now = c.controlled.t;
    let cursor = egui::Rect::from_min_max(
        egui::pos2(x(now) - 1.5, track.top() - 8.0),
        egui::pos2(x(now) + 1.5, track.bottom() + 8.0),
    );
    push(out, cursor, CURSOR);
}

/// A plate as an instance for the GPU: NDC rectangle (x0, y0, x1, y1) with
/// pixel-snapped edges, and the gamma-encoded colour.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PlateInstance {
    /// Left, top, right, bottom in NDC.
    pub rect: [f32; 4],
    /// Gamma-encoded RGBA 0..1.
    pub colour: [f32; 4],
}

impl PlateInstance {
    /// Converts `p` for a target of `size` pixels at `ppp` pixels per point.
    pub fn new(p: &Plate, size: [u32; 2], ppp: f32) -> Self {
        let (w, h) = (size[0].max(1) as f32, size[1].max(1) as f32);
        let px = |v: f32| (v * ppp).round();
        let nx = |x: f32| 2.0 * px(x) / w - 1.0;
        let ny = |y: f32| 1.0 - 2.0 * px(y) / h;
        let c = p.colour.map(|v| v as f32 / 255.0);
        PlateInstance {
            rect: [
                nx(p.rect.left()),
                ny(p.rect.top()),
                nx(p.rect.right()),
                ny(p.rect.bottom()),
            ],
            colour: [c[0], c[1], c[2], 1.0],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snap(r: f64, eps: Option<f64>) -> Snapshot {
        Snapshot {
            rollover_coefficient: r,
            epsilon: eps,
            ..Default::default()
        }
    }

    fn fill_of(l: &HudLayout, s: &Snapshot) -> Option<Plate> {
        let mut out = Vec::new();
        plates(l, s, &mut out);
        out.into_iter()
            .find(|p| p.rect.height() == l.bar.height() && p.rect.width() < l.bar.width())
    }

    #[test]
    fn bar_fill_grows_from_the_centre_towards_r() {
        let l = HudLayout::new([1280.0, 720.0]);
        let f = fill_of(&l, &snap(0.5, Some(0.1))).unwrap();
        assert!((f.rect.left() - l.bar.center().x).abs() < 1e-3);
        assert!((f.rect.width() - 0.25 * l.bar.width()).abs() < 1e-3);
        let f = fill_of(&l, &snap(-1.0, Some(0.1))).unwrap();
        assert!((f.rect.left() - l.bar.left()).abs() < 1e-3);
        assert_eq!(f.colour, super::super::layout::RED);
        assert!(fill_of(&l, &snap(0.0, None)).is_none());
    }

    #[test]
    fn thresholds_are_marked_only_with_a_controller() {
        let l = HudLayout::new([1280.0, 720.0]);
        let count = |s: &Snapshot| {
            let mut out = Vec::new();
            plates(&l, s, &mut out);
            out.iter().filter(|p| p.colour == THRESHOLD).count()
        };
        assert_eq!(count(&snap(0.2, Some(0.15))), 2);
        assert_eq!(count(&snap(0.2, None)), 0);
        let mut out = Vec::new();
        plates(&l, &snap(0.2, Some(0.15)), &mut out);
        let mark = out.iter().rev().find(|p| p.colour == THRESHOLD).unwrap();
        assert!((mark.rect.center().x - l.bar_x(0.85)).abs() < 1e-3);
    }

    #[test]
    fn banners_follow_the_phase() {
        let mut s = snap(1.0, None);
        assert!(banner(&s).is_none());
        s.phase = ContactPhase::Tipping;
        assert_eq!(banner(&s).unwrap().0, "WHEEL LIFT");
        s.phase = ContactPhase::RolledOver;
        assert_eq!(banner(&s).unwrap().0, "ROLLOVER");
    }

    #[test]
    fn plate_instances_map_points_to_ndc() {
        let p = Plate {
            rect: egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(640.0, 360.0)),
            colour: [255, 0, 0],
        };
        let i = PlateInstance::new(&p, [1280, 720], 2.0);
        assert_eq!(i.rect, [-1.0, 1.0, 1.0, -1.0]);
        assert_eq!(i.colour, [1.0, 0.0, 0.0, 1.0]);
    }
}

//! The fonts shipped in `assets/fonts/` (DejaVu, licence in `assets/fonts/LICENSE-DejaVu.txt`).
//!
//! egui is built without its default fonts, so the HUD installs these.

use std::sync::Arc;

/// DejaVu Sans, the HUD's proportional and monospace font.
pub const DEJAVU_SANS: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
/// DejaVu Sans Bold, used for banners and large figures.
pub const DEJAVU_SANS_BOLD: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans-Bold.ttf");

/// Name of the bold font family, for `egui::FontFamily::Name`.
pub const BOLD_FAMILY: &str = "bold";

/// Font definitions with DejaVu Sans for every family and a `"bold"` family.
pub fn font_definitions() -> egui::FontDefinitions {
    let mut defs = egui::FontDefinitions::empty();
    defs.font_data.insert(
        "dejavu".to_owned(),
        Arc::new(egui::FontData::from_static(DEJAVU_SANS)),
    );
    defs.font_data.insert(
        "dejavu-bold".to_owned(),
        Arc::new(egui::FontData::from_static(DEJAVU_SANS_BOLD)),
    );
    defs.families
        .insert(egui::FontFamily::Proportional, vec!["dejavu".to_owned()]);
    defs.families
        .insert(egui::FontFamily::Monospace, vec!["dejavu".to_owned()]);
    defs.families.insert(
        egui::FontFamily::Name(BOLD_FAMILY.into()),
        vec!["dejavu-bold".to_owned(), "dejavu".to_owned()],
    );
    defs
}

/// The bold family.
pub fn bold() -> egui::FontFamily {
    egui::FontFamily::Name(BOLD_FAMILY.into())
}

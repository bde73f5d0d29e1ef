//! Scene colours, chosen to read well on a projector: mid-tone asphalt (projectors
//! lose dark greys), saturated cab and cone colours, a bright sky.
//!
//! Values are written in sRGB (what a colour picker shows) and converted to
//! linear for the shaders with [`srgb`].

/// Converts one sRGB-encoded channel (0..1) to linear light.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// An opaque linear colour from sRGB bytes.
pub fn srgb(r: u8, g: u8, b: u8) -> [f32; 4] {
    [
        srgb_to_linear(r as f32 / 255.0),
        srgb_to_linear(g as f32 / 255.0),
        srgb_to_linear(b as f32 / 255.0),
        1.0,
    ]
}

/// An opaque colour as gamma-encoded (sRGB) 0..1 floats, unconverted.
pub fn srgb_unit(r: u8, g: u8, b: u8) -> [f32; 4] {
    [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0]
}

/// A linear colour from sRGB bytes with straight alpha.
pub fn srgba(r: u8, g: u8, b: u8, a: f32) -> [f32; 4] {
    let [r, g, b, _] = srgb(r, g, b);
    [r, g, b, a]
}

/// Named colours of the scene (linear RGBA).
#[allow(missing_docs)]
pub mod scene {
    use super::srgb;

    pub fn grass() -> [f32; 4] {
        srgb(104, 150, 72)
    }
    pub fn shoulder() -> [f32; 4] {
        srgb(150, 140, 118)
    }
    pub fn asphalt() -> [f32; 4] {
        srgb(92, 94, 100)
    }
    pub fn marking() -> [f32; 4] {
        srgb(245, 245, 240)
    }
    pub fn cab() -> [f32; 4] {
        srgb(200, 40, 30)
    }
    pub fn load_box() -> [f32; 4] {
        srgb(232, 232, 226)
    }
    pub fn stripe() -> [f32; 4] {
        srgb(30, 90, 200)
    }
    pub fn glass() -> [f32; 4] {
        srgb(40, 55, 75)
    }
    pub fn frame() -> [f32; 4] {
        srgb(45, 45, 50)
    }
    pub fn tyre() -> [f32; 4] {
        srgb(30, 30, 32)
    }
    pub fn rim() -> [f32; 4] {
        srgb(170, 170, 175)
    }
    pub fn headlight() -> [f32; 4] {
        srgb(255, 240, 190)
    }
    pub fn taillight() -> [f32; 4] {
        srgb(220, 20, 20)
    }
    pub fn cone() -> [f32; 4] {
        srgb(255, 110, 0)
    }
    pub fn cone_band() -> [f32; 4] {
        srgb(250, 250, 250)
    }
    pub fn post() -> [f32; 4] {
        srgb(240, 240, 240)
    }
    pub fn post_band() -> [f32; 4] {
        srgb(25, 25, 25)
    }
    /// Gamma-encoded (the sky and fog are mixed in sRGB space).
    pub fn sky_zenith() -> [f32; 4] {
        super::srgb_unit(70, 130, 215)
    }
    /// Gamma-encoded (the sky and fog are mixed in sRGB space).
    pub fn sky_horizon() -> [f32; 4] {
        super::srgb_unit(200, 220, 238)
    }
    pub fn white() -> [f32; 4] {
        [1.0, 1.0, 1.0, 1.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_endpoints_and_midpoint() {
        assert_eq!(srgb_to_linear(0.0), 0.0);
        assert!((srgb_to_linear(1.0) - 1.0).abs() < 1e-6);
        // sRGB 0.5 is about 21.4 % linear light.
        assert!((srgb_to_linear(0.5) - 0.214).abs() < 1e-3);
    }
}

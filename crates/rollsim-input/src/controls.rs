//! Device-independent names for analog axes and buttons.
//!
//! They mirror gilrs' `Axis` and `Button` (the same spelling in the calibration
//! file) plus a raw-code escape hatch (`code:288`) for controls gilrs has no
//! name for, which is common on wheels.

use std::fmt;
use std::str::FromStr;

/// An analog control of a device.
///
/// Stick and Z axes report −1..1; the analog triggers (`LeftTrigger2`,
/// `RightTrigger2`, read from gilrs' `ButtonChanged`) report 0..1.
/// Serialised as its name, e.g. `"LeftStickX"`, or `"code:N"` for a raw code.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// Left stick, horizontal; wheels report their rotation here (+1 = full right).
    LeftStickX,
    /// Left stick, vertical (a pedal on many wheels).
    LeftStickY,
    /// Left Z axis (a pedal on many wheels).
    LeftZ,
    /// Right stick, horizontal.
    RightStickX,
    /// Right stick, vertical.
    RightStickY,
    /// Right Z axis (a pedal on many wheels).
    RightZ,
    /// D-pad as an axis, horizontal.
    DPadX,
    /// D-pad as an axis, vertical.
    DPadY,
    /// Left analog trigger, 0..1.
    LeftTrigger2,
    /// Right analog trigger, 0..1.
    RightTrigger2,
    /// An axis gilrs has no name for, by its platform event code.
    Code(u32),
}

impl Axis {
    /// All named axes (without [`Axis::Code`]).
    pub const NAMED: [Axis; 10] = [
        Axis::LeftStickX,
        Axis::LeftStickY,
        Axis::LeftZ,
        Axis::RightStickX,
        Axis::RightStickY,
        Axis::RightZ,
        Axis::DPadX,
        Axis::DPadY,
        Axis::LeftTrigger2,
        Axis::RightTrigger2,
    ];

    /// The raw range this axis reports, `(released_or_min, max)`: (0, 1) for the
    /// analog triggers, (−1, 1) for everything else.
    pub fn natural_range(self) -> (f64, f64) {
        if self.is_trigger() {
            (0.0, 1.0)
        } else {
            (-1.0, 1.0)
        }
    }

    /// `true` for the analog triggers (range 0..1).
    pub fn is_trigger(self) -> bool {
        matches!(self, Axis::LeftTrigger2 | Axis::RightTrigger2)
    }

    /// The name, or `Err(code)` for [`Axis::Code`].
    fn name(self) -> Result<&'static str, u32> {
        Ok(match self {
            Axis::LeftStickX => "LeftStickX",
            Axis::LeftStickY => "LeftStickY",
            Axis::LeftZ => "LeftZ",
            Axis::RightStickX => "RightStickX",
            Axis::RightStickY => "RightStickY",
            Axis::RightZ => "RightZ",
            Axis::DPadX => "DPadX",
            Axis::DPadY => "DPadY",
            Axis::LeftTrigger2 => "LeftTrigger2",
            Axis::RightTrigger2 => "RightTrigger2",
            Axis::Code(c) => return Err(c),
        })
    }
}

/// A digital button of a device. Serialised as its name, e.g. `"South"`, or `"code:N"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Button {
    /// Bottom action button (A / cross).
    South,
    /// Right action button (B / circle).
    East,
    /// Top action button (Y / triangle).
    North,
    /// Left action button (X / square).
    West,
    /// Extra action button C.
    C,
    /// Extra action button Z.
    Z,
    /// Left shoulder button (L1), or a paddle on wheels.
    LeftTrigger,
    /// Left trigger (L2) as a button.
    LeftTrigger2,
    /// Right shoulder button (R1), or a paddle on wheels.
    RightTrigger,
    /// Right trigger (R2) as a button.
    RightTrigger2,
    /// Select / back / share.
    Select,
    /// Start / options.
    Start,
    /// Mode / home / guide.
    Mode,
    /// Left stick press.
    LeftThumb,
    /// Right stick press.
    RightThumb,
    /// D-pad up.
    DPadUp,
    /// D-pad down.
    DPadDown,
    /// D-pad left.
    DPadLeft,
    /// D-pad right.
    DPadRight,
    /// A button gilrs has no name for, by its platform event code.
    Code(u32),
}

impl Button {
    /// All named buttons (without [`Button::Code`]).
    pub const NAMED: [Button; 19] = [
        Button::South,
        Button::East,
        Button::North,
        Button::West,
        Button::C,
        Button::Z,
        Button::LeftTrigger,
        Button::LeftTrigger2,
        Button::RightTrigger,
        Button::RightTrigger2,
        Button::Select,
        Button::Start,
        Button::Mode,
        Button::LeftThumb,
        Button::RightThumb,
        Button::DPadUp,
        Button::DPadDown,
        Button::DPadLeft,
        Button::DPadRight,
    ];

    /// The name, or `Err(code)` for [`Button::Code`].
    fn name(self) -> Result<&'static str, u32> {
        Ok(match self {
            Button::South => "South",
            Button::East => "East",
            Button::North => "North",
            Button::West => "West",
            Button::C => "C",
            Button::Z => "Z",
            Button::LeftTrigger => "LeftTrigger",
            Button::LeftTrigger2 => "LeftTrigger2",
            Button::RightTrigger => "RightTrigger",
            Button::RightTrigger2 => "RightTrigger2",
            Button::Select => "Select",
            Button::Start => "Start",
            Button::Mode => "Mode",
            Button::LeftThumb => "LeftThumb",
            Button::RightThumb => "RightThumb",
            Button::DPadUp => "DPadUp",
            Button::DPadDown => "DPadDown",
            Button::DPadLeft => "DPadLeft",
            Button::DPadRight => "DPadRight",
            Button::Code(c) => return Err(c),
        })
    }
}

fn parse_code(s: &str) -> Result<Option<u32>, String> {
    match s.strip_prefix("code:") {
        Some(n) => n
            .trim()
            .parse::<u32>()
            .map(Some)
            .map_err(|_| format!("`{s}`: expected code:N with N a non-negative integer")),
        None => Ok(None),
    }
}

/// Display, FromStr and string serde for a control type with a `name()`, `NAMED` and a
/// `Code(u32)` variant; `$word` is "axis" or "button" in the error text.
macro_rules! named_control {
    ($t:ident, $word:literal, $what:literal) => {
        impl fmt::Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                match self.name() {
                    Ok(n) => f.write_str(n),
                    Err(c) => write!(f, "code:{c}"),
                }
            }
        }

        impl FromStr for $t {
            type Err = String;
            fn from_str(s: &str) -> Result<Self, Self::Err> {
                let s = s.trim();
                if let Some(code) = parse_code(s)? {
                    return Ok($t::Code(code));
                }
                $t::NAMED
                    .iter()
                    .copied()
                    .find(|x| x.name().is_ok_and(|n| n.eq_ignore_ascii_case(s)))
                    .ok_or_else(|| {
                        format!(
                            "unknown {} `{s}`; expected one of {}, or code:N",
                            $word,
                            $t::NAMED.map(|x| x.to_string()).join(", ")
                        )
                    })
            }
        }

        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }
        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct V;
                impl serde::de::Visitor<'_> for V {
                    type Value = $t;
                    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                        f.write_str($what)
                    }
                    fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<$t, E> {
                        v.parse().map_err(E::custom)
                    }
                }
                d.deserialize_str(V)
            }
        }
    };
}
named_control!(
    Axis,
    "axis",
    "an axis name such as \"LeftStickX\" or \"code:N\""
);
named_control!(
    Button,
    "button",
    "a button name such as \"South\" or \"code:N\""
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for a in Axis::NAMED.into_iter().chain([Axis::Code(17)]) {
            assert_eq!(a.to_string().parse::<Axis>(), Ok(a));
        }
        for b in Button::NAMED.into_iter().chain([Button::Code(288)]) {
            assert_eq!(b.to_string().parse::<Button>(), Ok(b));
        }
        assert!("Sideways".parse::<Axis>().is_err());
        assert!("code:x".parse::<Button>().is_err());
    }
}

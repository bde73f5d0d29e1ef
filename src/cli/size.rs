//! `--size WIDTHxHEIGHT` of every subcommand that opens a window or writes
//! an image (`drive`, `render`, `replay --compare`, `plot`).

/// Window and image sides `--size` accepts \[px].
pub const SIZE_RANGE: std::ops::RangeInclusive<u32> = 16..=8192;

/// Parses `WIDTHxHEIGHT` (`x` or `X`, spaces around the numbers allowed,
/// each side a whole number in [`SIZE_RANGE`]) into (width, height) \[px]:
/// the clap value parser of every `--size`.
pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("`{s}`: expected WIDTHxHEIGHT, e.g. 1280x720"))?;
    let side = |text: &str, name: &str| {
        text.trim()
            .parse::<u32>()
            .ok()
            .filter(|v| SIZE_RANGE.contains(v))
            .ok_or_else(|| {
                format!(
                    "`{s}`: the {name} must be a whole number of pixels in {}..={}",
                    SIZE_RANGE.start(),
                    SIZE_RANGE.end()
                )
            })
    };
    Ok((side(w, "width")?, side(h, "height")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_say_why() {
        assert_eq!(parse_size("1280x720"), Ok((1280, 720)));
        assert_eq!(parse_size(" 640 X 360 "), Ok((640, 360)));
        assert_eq!(parse_size("16x8192"), Ok((16, 8192)));
        assert_eq!(
            parse_size("1280").unwrap_err(),
            "`1280`: expected WIDTHxHEIGHT, e.g. 1280x720"
        );
        assert_eq!(
            parse_size("ax720").unwrap_err(),
            "`ax720`: the width must be a whole number of pixels in 16..=8192"
        );
        assert_eq!(
            parse_size("640x-1").unwrap_err(),
            "`640x-1`: the height must be a whole number of pixels in 16..=8192"
        );
        assert_eq!(
            parse_size("8x720").unwrap_err(),
            "`8x720`: the width must be a whole number of pixels in 16..=8192"
        );
        assert!(parse_size("640x8193").is_err());
    }
}

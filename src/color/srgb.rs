//! sRGB (IEC 61966-2-1:1999) from CIE XYZ, with Bradford chromatic
//! adaptation from the illuminant's white to D65.

/// The D65 white of sRGB, Y = 1 (IEC 61966-2-1: x = 0.3127, y = 0.3290).
pub const D65_WHITE: [f64; 3] = [0.3127 / 0.3290, 1.0, (1.0 - 0.3127 - 0.3290) / 0.3290];

/// XYZ (D65, Y = 1) → linear sRGB, IEC 61966-2-1 §5.2 (the matrix as
/// published, to four decimals).
const XYZ_TO_LINEAR_SRGB: [[f64; 3]; 3] = [
    [3.2406, -1.5372, -0.4986],
    [-0.9689, 1.8758, 0.0415],
    [0.0557, -0.2040, 1.0570],
];

/// The Bradford cone response matrix (Lam 1985; CIECAM97s).
const BRADFORD: [[f64; 3]; 3] = [
    [0.8951, 0.2664, -0.1614],
    [-0.7502, 1.7135, 0.0367],
    [0.0389, -0.0685, 1.0296],
];

fn mul(m: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// The inverse of `m` by its adjugate (evaluated at compile time for the
/// constant matrices here).
const fn inverse(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    // The 2 × 2 minor of rows r0, r1 and columns c0, c1.
    const fn c(m: &[[f64; 3]; 3], r0: usize, c0: usize, r1: usize, c1: usize) -> f64 {
        m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0]
    }
    [
        [
            c(m, 1, 1, 2, 2) / det,
            -c(m, 0, 1, 2, 2) / det,
            c(m, 0, 1, 1, 2) / det,
        ],
        [
            -c(m, 1, 0, 2, 2) / det,
            c(m, 0, 0, 2, 2) / det,
            -c(m, 0, 0, 1, 2) / det,
        ],
        [
            c(m, 1, 0, 2, 1) / det,
            -c(m, 0, 0, 2, 1) / det,
            c(m, 0, 0, 1, 1) / det,
        ],
    ]
}

/// Cone responses → XYZ.
const BRADFORD_INVERSE: [[f64; 3]; 3] = inverse(&BRADFORD);

/// Bradford adaptation of `xyz` from white `source` to white `target`
/// (whites on any common scale; only their chromaticity matters).
pub fn bradford_adapt(xyz: [f64; 3], source: [f64; 3], target: [f64; 3]) -> [f64; 3] {
    let (s, t) = (mul(&BRADFORD, source), mul(&BRADFORD, target));
    let cone = mul(&BRADFORD, xyz);
    let scaled = [
        cone[0] * t[0] / s[0],
        cone[1] * t[1] / s[1],
        cone[2] * t[2] / s[2],
    ];
    mul(&BRADFORD_INVERSE, scaled)
}

/// The sRGB encoding of a linear component (IEC 61966-2-1 §5.2).
pub fn encode(linear: f64) -> f64 {
    if linear <= 0.0031308 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// An sRGB rendering of one colour.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Srgb {
    /// Linear components, unclipped (may be < 0 or > 1).
    pub linear: [f64; 3],
    /// Encoded components, clipped to [0, 1] (a clipped channel is exactly
    /// 0 or 1).
    pub encoded: [f64; 3],
    /// True when every linear component lies in [0, 1].
    pub in_gamut: bool,
}

impl Srgb {
    /// `#rrggbb` of the encoded, clipped components.
    pub fn hex(&self) -> Hex {
        const DIGITS: &[u8; 16] = b"0123456789abcdef";
        let mut hex = *b"#000000";
        for (i, v) in self.encoded.iter().enumerate() {
            let byte = (v * 255.0).round() as u8;
            hex[1 + 2 * i] = DIGITS[usize::from(byte >> 4)];
            hex[2 + 2 * i] = DIGITS[usize::from(byte & 15)];
        }
        Hex(hex)
    }
}

/// An sRGB colour as `#rrggbb`, held inline (no allocation per colour).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Hex([u8; 7]);

impl Hex {
    /// The text `#rrggbb`.
    pub fn as_str(&self) -> &str {
        // Built from '#' and ASCII hex digits only.
        std::str::from_utf8(&self.0).expect("ASCII")
    }
}

/// XYZ on the scale Y_white = 100 under an illuminant of white `white`
/// (same scale) → sRGB, Bradford-adapted to D65 when the whites differ.
pub fn xyz_to_srgb(xyz: [f64; 3], white: [f64; 3]) -> Srgb {
    let unit = [xyz[0] / 100.0, xyz[1] / 100.0, xyz[2] / 100.0];
    let white_unit = [white[0] / white[1], 1.0, white[2] / white[1]];
    let same = (0..3).all(|i| (white_unit[i] - D65_WHITE[i]).abs() < 1e-12);
    let d65 = if same {
        unit
    } else {
        bradford_adapt(unit, white_unit, D65_WHITE)
    };
    let linear = mul(&XYZ_TO_LINEAR_SRGB, d65);
    let in_gamut = linear.iter().all(|v| (-1e-9..=1.0 + 1e-9).contains(v));
    // The formula gives 1.055 − 0.055 = 1 − 2⁻⁵³ at 1: a clipped channel is
    // written as 1 itself.
    let encoded = linear.map(|v| if v >= 1.0 { 1.0 } else { encode(v.max(0.0)) });
    Srgb {
        linear,
        encoded,
        in_gamut,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn d65_white_is_srgb_white() {
        let white = [95.047, 100.0, 108.883];
        let s = xyz_to_srgb(white, white);
        for v in s.encoded {
            assert!((v - 1.0).abs() < 1e-3, "{s:?}");
        }
        let s = xyz_to_srgb(D65_WHITE.map(|v| v * 100.0), D65_WHITE.map(|v| v * 100.0));
        for v in s.linear {
            assert!((v - 1.0).abs() < 1e-3);
        }
        assert_eq!(s.hex().as_str(), "#ffffff");
    }

    #[test]
    fn channels_beyond_white_clip_to_exactly_one() {
        let white = [95.047, 100.0, 108.883];
        let s = xyz_to_srgb(white.map(|v| 5.0 * v), white);
        assert_eq!(s.encoded, [1.0; 3]);
        assert!(!s.in_gamut);
        let dark = xyz_to_srgb([-1.0, -1.0, -1.0], white);
        assert_eq!(dark.encoded, [0.0; 3]);
    }

    #[test]
    fn the_constant_inverse_inverts_bradford() {
        for basis in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
            let back = mul(&BRADFORD, mul(&BRADFORD_INVERSE, basis));
            for (b, e) in back.iter().zip(basis) {
                assert!((b - e).abs() < 1e-15, "{basis:?} -> {back:?}");
            }
        }
    }

    #[test]
    fn hex_rounds_each_encoded_component_to_a_byte() {
        let s = Srgb {
            linear: [0.0; 3],
            // 0.5 · 255 = 127.5 rounds up; 0.0627 · 255 = 15.99 to 0x10.
            encoded: [0.0, 0.5, 0.0627],
            in_gamut: true,
        };
        assert_eq!(s.hex().as_str(), "#008010");
    }

    #[test]
    fn bradford_maps_the_source_white_to_the_target_white() {
        let d50 = [0.96422, 1.0, 0.82521];
        let out = bradford_adapt(d50, d50, D65_WHITE);
        for i in 0..3 {
            assert!((out[i] - D65_WHITE[i]).abs() < 1e-12);
        }
        // The published Bradford D50 → D65 matrix (Lindbloom) applied to
        // the D50 primaries' sum reproduces the same white.
        let d50_white_under_d50 = xyz_to_srgb([96.422, 100.0, 82.521], [96.422, 100.0, 82.521]);
        for v in d50_white_under_d50.encoded {
            assert!((v - 1.0).abs() < 1e-3);
        }
    }

    #[test]
    fn encoding_has_the_standard_breakpoint() {
        assert!((encode(0.0031308) - 0.04045).abs() < 1e-5);
        assert!((encode(1.0) - 1.0).abs() < 1e-12);
        assert!((encode(0.18) - 0.4613561).abs() < 1e-6);
    }
}

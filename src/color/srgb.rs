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

/// How far outside [0, 1] a linear channel may be and still count as in
/// gamut: the four-decimal IEC matrix maps the D65 white itself to
/// (0.99984, 1.00010, 1.00007), so the slack must cover its 1.6e-4, or the
/// perfect diffuser would be out of gamut.
pub const GAMUT_TOLERANCE: f64 = 2e-4;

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
/// (same scale) → XYZ with Y_white = 1 under D65, Bradford-adapted when the
/// whites differ.
fn to_d65_unit(xyz: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    let unit = [xyz[0] / 100.0, xyz[1] / 100.0, xyz[2] / 100.0];
    let white_unit = [white[0] / white[1], 1.0, white[2] / white[1]];
    let same = (0..3).all(|i| (white_unit[i] - D65_WHITE[i]).abs() < 1e-12);
    if same {
        unit
    } else {
        bradford_adapt(unit, white_unit, D65_WHITE)
    }
}

/// The chromaticities (x, y) of Display P3's red, green and blue primaries
/// (those of DCI-P3, SMPTE EG 432-1) with the D65 white.
const P3_PRIMARIES: [[f64; 2]; 3] = [[0.680, 0.320], [0.265, 0.690], [0.150, 0.060]];

/// The linear RGB → XYZ matrix of the primaries `p` and the white `white`
/// (Y = 1): the primaries' XYZ (Y = 1) as columns, each scaled so that
/// RGB = (1, 1, 1) is the white.
const fn rgb_to_xyz(p: [[f64; 2]; 3], white: [f64; 3]) -> [[f64; 3]; 3] {
    const fn xyz(c: [f64; 2]) -> [f64; 3] {
        [c[0] / c[1], 1.0, (1.0 - c[0] - c[1]) / c[1]]
    }
    let (r, g, b) = (xyz(p[0]), xyz(p[1]), xyz(p[2]));
    let columns = [[r[0], g[0], b[0]], [r[1], g[1], b[1]], [r[2], g[2], b[2]]];
    let inv = inverse(&columns);
    let s = [
        inv[0][0] * white[0] + inv[0][1] * white[1] + inv[0][2] * white[2],
        inv[1][0] * white[0] + inv[1][1] * white[1] + inv[1][2] * white[2],
        inv[2][0] * white[0] + inv[2][1] * white[1] + inv[2][2] * white[2],
    ];
    [
        [r[0] * s[0], g[0] * s[1], b[0] * s[2]],
        [r[1] * s[0], g[1] * s[1], b[1] * s[2]],
        [r[2] * s[0], g[2] * s[1], b[2] * s[2]],
    ]
}

/// XYZ (D65, Y = 1) → linear Display P3.
const XYZ_TO_LINEAR_DISPLAY_P3: [[f64; 3]; 3] = inverse(&rgb_to_xyz(P3_PRIMARIES, D65_WHITE));

/// XYZ on the scale Y_white = 100 under an illuminant of white `white` →
/// linear Display P3 (white (1, 1, 1)), Bradford-adapted to D65 when the
/// whites differ. Display P3 encodes with the sRGB curve ([`encode`]).
pub fn xyz_to_linear_display_p3(xyz: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    mul(&XYZ_TO_LINEAR_DISPLAY_P3, to_d65_unit(xyz, white))
}

/// XYZ on the scale Y_white = 100 under an illuminant of white `white` →
/// linear sRGB (white (1, 1, 1)), unclipped.
pub fn xyz_to_linear_srgb(xyz: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    mul(&XYZ_TO_LINEAR_SRGB, to_d65_unit(xyz, white))
}

/// XYZ on the scale Y_white = 100 under an illuminant of white `white`
/// (same scale) → sRGB, Bradford-adapted to D65 when the whites differ.
pub fn xyz_to_srgb(xyz: [f64; 3], white: [f64; 3]) -> Srgb {
    let linear = xyz_to_linear_srgb(xyz, white);
    let in_gamut = linear
        .iter()
        .all(|v| (-GAMUT_TOLERANCE..=1.0 + GAMUT_TOLERANCE).contains(v));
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
    fn the_display_p3_matrix_is_the_published_one() {
        // CSS Color Module Level 4, §10.5 (lin_P3_to_XYZ), to its printed
        // digits.
        let css = [
            [
                0.486_570_948_648_216_2,
                0.265_667_693_169_093_06,
                0.198_217_285_234_362_5,
            ],
            [
                0.228_974_564_069_748_8,
                0.691_738_521_836_506_4,
                0.079_286_914_093_745,
            ],
            [0.0, 0.045_113_381_858_902_64, 1.043_944_368_900_976],
        ];
        let derived = rgb_to_xyz(P3_PRIMARIES, D65_WHITE);
        for (row, want) in derived.iter().zip(css) {
            for (got, want) in row.iter().zip(want) {
                assert!((got - want).abs() < 1e-15, "{derived:?}");
            }
        }
        // D65 white is P3 (1, 1, 1); sRGB's red is inside P3.
        let white = [95.047, 100.0, 108.883];
        let one = xyz_to_linear_display_p3(white, white);
        assert!(one.iter().all(|c| (c - 1.0).abs() < 2e-4), "{one:?}");
        let srgb_red = mul(&inverse(&XYZ_TO_LINEAR_SRGB), [1.0, 0.0, 0.0]);
        let p3 = mul(&XYZ_TO_LINEAR_DISPLAY_P3, srgb_red);
        assert!(
            p3.iter().all(|c| (-1e-9..=1.0).contains(c)) && p3[0] > 0.8,
            "{p3:?}"
        );
        // Through the public function, on the scale Y = 100: the published
        // P3 → XYZ matrix maps its answer back to the colour given.
        let red_100 = srgb_red.map(|c| 100.0 * c);
        let back = mul(&css, xyz_to_linear_display_p3(red_100, white));
        for (b, x) in back.iter().zip(srgb_red) {
            assert!((b - x).abs() < 2e-4, "{back:?} vs {srgb_red:?}");
        }
    }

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
    }

    /// The 3 × 3 matrix of a linear map, from its images of the basis
    /// vectors (column j is the image of e_j).
    fn matrix_of(map: impl Fn([f64; 3]) -> [f64; 3]) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        for j in 0..3 {
            let mut e = [0.0; 3];
            e[j] = 1.0;
            let column = map(e);
            for i in 0..3 {
                m[i][j] = column[i];
            }
        }
        m
    }

    fn assert_matrix_within(got: [[f64; 3]; 3], want: [[f64; 3]; 3], tol: f64, what: &str) {
        for i in 0..3 {
            for j in 0..3 {
                assert!(
                    (got[i][j] - want[i][j]).abs() <= tol,
                    "{what} [{i}][{j}]: {} vs {} (got {got:?})",
                    got[i][j],
                    want[i][j]
                );
            }
        }
    }

    #[test]
    fn bradford_matrices_are_lindbloms() {
        // Bruce Lindbloom, "Chromatic Adaptation" (brucelindbloom.com,
        // Eqn_ChromAdapt), Bradford matrices printed to 7 decimals, for his
        // whites D50 = (0.96422, 1, 0.82521), D65 = (0.95047, 1, 1.08883).
        // Within half a unit of the 7th decimal: the matrices are M_A⁻¹
        // diag(ρ_t/ρ_s) M_A with the exact inverse of the Bradford M_A (with
        // his printed 7-decimal M_A⁻¹ the D50 → D65 matrix is off by up to
        // 1.3e-7, so the table is of the exact inverse, as the code uses).
        const D50_TO_D65: [[f64; 3]; 3] = [
            [0.9555766, -0.0230393, 0.0631636],
            [-0.0282895, 1.0099416, 0.0210077],
            [0.0122982, -0.0204830, 1.3299098],
        ];
        const D65_TO_D50: [[f64; 3]; 3] = [
            [1.0478112, 0.0228866, -0.0501270],
            [0.0295424, 0.9904844, -0.0170491],
            [-0.0092345, 0.0150436, 0.7521316],
        ];
        let d50 = [0.96422, 1.0, 0.82521];
        let d65 = [0.95047, 1.0, 1.08883];
        let forward = matrix_of(|e| bradford_adapt(e, d50, d65));
        assert_matrix_within(forward, D50_TO_D65, 5e-8, "D50 → D65");
        let backward = matrix_of(|e| bradford_adapt(e, d65, d50));
        assert_matrix_within(backward, D65_TO_D50, 5e-8, "D65 → D50");
    }

    /// The sRGB white, XYZ with Y = 100 from IEC 61966-2-1's D65
    /// chromaticity x = 0.3127, y = 0.3290: no adaptation is applied.
    fn iec_d65_white() -> [f64; 3] {
        let (x, y) = (0.3127, 0.3290);
        [100.0 * x / y, 100.0, 100.0 * (1.0 - x - y) / y]
    }

    #[test]
    fn srgb_matrix_is_iec_61966_2_1() {
        // IEC 61966-2-1:1999 §5.2 XYZ → linear RGB matrix, printed to 4
        // decimals; compared within half a unit of the 4th decimal.
        const IEC: [[f64; 3]; 3] = [
            [3.2406, -1.5372, -0.4986],
            [-0.9689, 1.8758, 0.0415],
            [0.0557, -0.2040, 1.0570],
        ];
        let white = iec_d65_white();
        let effective = matrix_of(|e| xyz_to_srgb(e.map(|v| 100.0 * v), white).linear);
        assert_matrix_within(effective, IEC, 5e-5, "XYZ → linear sRGB");
    }

    #[test]
    fn srgb_primaries_map_to_unit_channels() {
        // IEC 61966-2-1 primaries: red x = 0.64, y = 0.33; green 0.30, 0.60;
        // blue 0.15, 0.06, with Y = 0.2126, 0.7152, 0.0722 (the Y row of the
        // standard's RGB → XYZ matrix), XYZ = Y (x/y, 1, (1 − x − y)/y).
        // Each must give linear RGB = the unit vector of its channel. The Y
        // values and the matrix are printed to 4 decimals: Y's rounding
        // (≤ 5e-5 / 0.0722 = 6.9e-4 relative, for blue) plus the matrix's
        // (≤ 5e-5 · |XYZ|₁ ≤ 6e-5) bound the error by 1e-3.
        let white = iec_d65_white();
        let primaries = [
            (0.64, 0.33, 0.2126),
            (0.30, 0.60, 0.7152),
            (0.15, 0.06, 0.0722),
        ];
        for (channel, (x, y, big_y)) in primaries.into_iter().enumerate() {
            let xyz = [
                100.0 * big_y * x / y,
                100.0 * big_y,
                100.0 * big_y * (1.0 - x - y) / y,
            ];
            let s = xyz_to_srgb(xyz, white);
            for (k, v) in s.linear.iter().enumerate() {
                let want = if k == channel { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-3, "primary {channel}: {s:?}");
            }
        }
    }

    #[test]
    fn chromatic_colours_encode_as_worked_by_hand() {
        // Linear RGB = IEC matrix × XYZ/100 (exact in decimals), encoded by
        // IEC 61966-2-1 (12.92 v for v ≤ 0.0031308, else 1.055 v^(1/2.4) −
        // 0.055), bytes = round(255 · encoded); worked in 40-digit decimals.
        //
        // Orange-red XYZ (30, 20, 10):
        //   R = 3.2406·0.3 − 1.5372·0.2 − 0.4986·0.1 = 0.61488,
        //   G = −0.9689·0.3 + 1.8758·0.2 + 0.0415·0.1 = 0.08864,
        //   B = 0.0557·0.3 − 0.2040·0.2 + 1.0570·0.1 = 0.08161;
        //   v^(1/2.4) = 0.8165748246, 0.3643446483, 0.3520138416;
        //   encoded = 0.8064864400, 0.3293836040, 0.3163746029;
        //   ·255 = 205.654, 83.993, 80.676 → #ce5451.
        // Purple XYZ (10, 5, 10), green on the linear segment:
        //   R = 0.32406 − 0.07686 − 0.04986 = 0.19734,
        //   G = −0.09689 + 0.09379 + 0.00415 = 0.00105 (≤ 0.0031308),
        //   B = 0.00557 − 0.01020 + 0.10570 = 0.10107;
        //   encoded R = 1.055 · 0.5085569982 − 0.055 = 0.4815276331,
        //   G = 12.92 · 0.00105 = 0.013566, B = 1.055 · 0.3848214551 −
        //   0.055 = 0.3509866351; ·255 = 122.790, 3.459, 89.502 → #7b035a.
        let white = iec_d65_white();
        let cases = [
            (
                [30.0, 20.0, 10.0],
                [0.61488, 0.08864, 0.08161],
                [0.8064864400, 0.3293836040, 0.3163746029],
                "#ce5451",
            ),
            (
                [10.0, 5.0, 10.0],
                [0.19734, 0.00105, 0.10107],
                [0.4815276331, 0.013566, 0.3509866351],
                "#7b035a",
            ),
        ];
        for (xyz, linear, encoded, hex) in cases {
            let s = xyz_to_srgb(xyz, white);
            for k in 0..3 {
                // 1e-12 on linear (exact decimals, f64 rounding only);
                // 1e-10 on encoded (the literals are rounded to 10 decimals).
                assert!((s.linear[k] - linear[k]).abs() < 1e-12, "{xyz:?}: {s:?}");
                assert!((s.encoded[k] - encoded[k]).abs() < 1e-10, "{xyz:?}: {s:?}");
            }
            assert!(s.in_gamut);
            assert_eq!(s.hex().as_str(), hex);
        }
    }

    #[test]
    fn a_d65_viewing_is_not_adapted_and_a_d50_one_is() {
        // D65, the sRGB white: linear RGB is the IEC matrix × XYZ/100 to the
        // bit, with no adaptation's rounding on the way.
        let xyz = [30.0, 20.0, 10.0];
        assert_eq!(
            xyz_to_srgb(xyz, iec_d65_white()).linear,
            mul(&XYZ_TO_LINEAR_SRGB, [0.3, 0.2, 0.1])
        );
        // D50 (Lindbloom's white): first Lindbloom's printed Bradford
        // D50 → D65 matrix, then IEC's; within the two matrices' printed
        // precision and the two D65 whites' difference (≤ 1e-4).
        const D50_TO_D65: [[f64; 3]; 3] = [
            [0.9555766, -0.0230393, 0.0631636],
            [-0.0282895, 1.0099416, 0.0210077],
            [0.0122982, -0.0204830, 1.3299098],
        ];
        const IEC: [[f64; 3]; 3] = [
            [3.2406, -1.5372, -0.4986],
            [-0.9689, 1.8758, 0.0415],
            [0.0557, -0.2040, 1.0570],
        ];
        let times = |m: &[[f64; 3]; 3], v: [f64; 3]| {
            [0, 1, 2].map(|i| (0..3).map(|j| m[i][j] * v[j]).sum::<f64>())
        };
        let want = times(&IEC, times(&D50_TO_D65, [0.3, 0.2, 0.1]));
        let unadapted = times(&IEC, [0.3, 0.2, 0.1]);
        let got = xyz_to_srgb(xyz, [96.422, 100.0, 82.521]).linear;
        for k in 0..3 {
            assert!((got[k] - want[k]).abs() < 1e-4, "{got:?} against {want:?}");
        }
        // And the adaptation matters here: blue moves by 0.04.
        assert!(
            (got[2] - unadapted[2]).abs() > 0.03,
            "{got:?} {unadapted:?}"
        );
    }

    #[test]
    fn black_and_white_are_in_gamut_and_a_little_beyond_is_not() {
        let white = iec_d65_white();
        assert!(xyz_to_srgb([0.0; 3], white).in_gamut);
        assert!(xyz_to_srgb(white, white).in_gamut);
        // The D50 white, adapted to D65, is the sRGB white too.
        let d50 = [96.422, 100.0, 82.521];
        assert!(xyz_to_srgb(d50, d50).in_gamut);
        // Beyond the slack, on either side: 1e-3 above white, and a colour
        // with a slightly negative green (Z alone: G = 0.0415 · Z > 0, so
        // X alone, G = −0.9689 X).
        assert!(!xyz_to_srgb(white.map(|v| v * 1.001), white).in_gamut);
        assert!(!xyz_to_srgb([0.1, 0.0, 0.0], white).in_gamut);
        assert!(xyz_to_srgb([0.0, 0.0, 0.01], white).in_gamut);
    }

    #[test]
    fn encoding_has_the_standard_breakpoint() {
        assert!((encode(0.0031308) - 0.04045).abs() < 1e-5);
        assert!((encode(1.0) - 1.0).abs() < 1e-12);
        assert!((encode(0.18) - 0.4613561).abs() < 1e-6);
    }
}

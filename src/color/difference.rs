//! Colour differences of CIELAB pairs: CIEDE2000 (CIE 142:2001, with
//! k_L = k_C = k_H = 1) from the `palette` crate, and CIE 1976 ΔE*ab.

use palette::color_difference::Ciede2000;
use palette::white_point::D50;
use palette::Lab;

/// CIEDE2000 ΔE₀₀ between two L*a*b* triples. The formula depends only on the
/// Lab values, not on the white they are relative to.
pub fn delta_e_2000(lab1: [f64; 3], lab2: [f64; 3]) -> f64 {
    let a: Lab<D50, f64> = Lab::new(lab1[0], lab1[1], lab1[2]);
    let b: Lab<D50, f64> = Lab::new(lab2[0], lab2[1], lab2[2]);
    a.difference(b)
}

/// CIEDE2000 as three weighted components whose squares sum to ΔE₀₀²: the
/// residuals of a least-squares fit to CIELAB measurements
/// ([`crate::fit`]), smooth where ΔE₀₀ itself (a norm) is not.
///
/// With ΔL′/S_L, ΔC′/S_C and ΔH′/S_H of CIE 142:2001 (G. Sharma, W. Wu, E. N.
/// Dalal, Color Res. Appl. 30, 21–30 (2005), eqs. 1–22), ΔE₀₀² =
/// l² + c² + h² + R_T·c·h; the quadratic form in (c, h) factors as
/// (c + R_T h / 2)² + (1 − R_T²/4) h², and |R_T| ≤ R_C ≤ 2. Signed:
/// lab2 − lab1.
pub fn delta_e_2000_components(lab1: [f64; 3], lab2: [f64; 3]) -> [f64; 3] {
    const POW25_7: f64 = 6_103_515_625.0; // 25⁷
    let chroma = |lab: [f64; 3]| lab[1].hypot(lab[2]);
    let c_mean = (chroma(lab1) + chroma(lab2)) / 2.0;
    let c7 = c_mean.powi(7);
    let g = 0.5 * (1.0 - (c7 / (c7 + POW25_7)).sqrt());
    // a′ = (1 + G) a; C′ and h′ (degrees in [0, 360), 0 for a neutral).
    let prime = |lab: [f64; 3]| {
        let a = (1.0 + g) * lab[1];
        let c = a.hypot(lab[2]);
        let h = if c == 0.0 {
            0.0
        } else {
            lab[2].atan2(a).to_degrees().rem_euclid(360.0)
        };
        (c, h)
    };
    let ((c1, h1), (c2, h2)) = (prime(lab1), prime(lab2));
    let neutral = c1 * c2 == 0.0;
    let dh = if neutral {
        0.0
    } else if h2 - h1 > 180.0 {
        h2 - h1 - 360.0
    } else if h2 - h1 < -180.0 {
        h2 - h1 + 360.0
    } else {
        h2 - h1
    };
    let delta_l = lab2[0] - lab1[0];
    let delta_c = c2 - c1;
    let delta_h = 2.0 * (c1 * c2).sqrt() * (dh.to_radians() / 2.0).sin();
    let l_mean = (lab1[0] + lab2[0]) / 2.0;
    let c_mean = (c1 + c2) / 2.0;
    let h_mean = if neutral {
        h1 + h2
    } else if (h1 - h2).abs() <= 180.0 {
        (h1 + h2) / 2.0
    } else if h1 + h2 < 360.0 {
        (h1 + h2 + 360.0) / 2.0
    } else {
        (h1 + h2 - 360.0) / 2.0
    };
    let cos_deg = |x: f64| x.to_radians().cos();
    let t = 1.0 - 0.17 * cos_deg(h_mean - 30.0)
        + 0.24 * cos_deg(2.0 * h_mean)
        + 0.32 * cos_deg(3.0 * h_mean + 6.0)
        - 0.20 * cos_deg(4.0 * h_mean - 63.0);
    let d_theta = 30.0 * (-((h_mean - 275.0) / 25.0).powi(2)).exp();
    let c7 = c_mean.powi(7);
    let r_c = 2.0 * (c7 / (c7 + POW25_7)).sqrt();
    let s_l = 1.0 + 0.015 * (l_mean - 50.0).powi(2) / (20.0 + (l_mean - 50.0).powi(2)).sqrt();
    let s_c = 1.0 + 0.045 * c_mean;
    let s_h = 1.0 + 0.015 * c_mean * t;
    let r_t = -(2.0 * d_theta).to_radians().sin() * r_c;
    let (c, h) = (delta_c / s_c, delta_h / s_h);
    [
        delta_l / s_l,
        c + 0.5 * r_t * h,
        h * (1.0 - 0.25 * r_t * r_t).max(0.0).sqrt(),
    ]
}

/// CIE 1976 ΔE*ab, the Euclidean distance in L*a*b*.
pub fn delta_e_76(lab1: [f64; 3], lab2: [f64; 3]) -> f64 {
    ((lab1[0] - lab2[0]).powi(2) + (lab1[1] - lab2[1]).powi(2) + (lab1[2] - lab2[2]).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// G. Sharma, W. Wu, E. N. Dalal, "The CIEDE2000 color-difference
    /// formula: implementation notes, supplementary test data, and
    /// mathematical observations", Color Res. Appl. 30, 21–30 (2005), Table 1:
    /// (L1, a1, b1, L2, a2, b2, ΔE00).
    const SHARMA_2005: [[f64; 7]; 34] = [
        [50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425],
        [50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615],
        [50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412],
        [
            50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000,
        ],
        [
            50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000,
        ],
        [
            50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000,
        ],
        [50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669],
        [50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669],
        [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792],
        [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792],
        [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195],
        [50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195],
        [50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045],
        [50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045],
        [50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461],
        [50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065],
        [50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492],
        [50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977],
        [50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030],
        [50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535],
        [50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000],
        [50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000],
        [50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000],
        [50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000],
        [
            60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644,
        ],
        [
            63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630,
        ],
        [61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731],
        [35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645],
        [
            22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373,
        ],
        [36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146],
        [90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441],
        [90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381],
        [6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377],
        [2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082],
    ];

    #[test]
    fn ciede2000_reproduces_all_34_sharma_pairs() {
        for (i, row) in SHARMA_2005.iter().enumerate() {
            let (a, b) = ([row[0], row[1], row[2]], [row[3], row[4], row[5]]);
            let de = delta_e_2000(a, b);
            assert!(
                (de - row[6]).abs() < 1e-4,
                "pair {}: {de} vs {}",
                i + 1,
                row[6]
            );
            assert!(
                (delta_e_2000(b, a) - row[6]).abs() < 1e-4,
                "pair {} swapped",
                i + 1
            );
        }
    }

    /// The components' squares sum to ΔE₀₀² of Sharma's table (printed to
    /// 4 decimals) and of `palette`'s implementation (written apart from
    /// them) on all 34 pairs, both ways round; swapping the pair negates
    /// them.
    #[test]
    fn ciede2000_components_square_to_the_difference() {
        for (i, row) in SHARMA_2005.iter().enumerate() {
            let (a, b) = ([row[0], row[1], row[2]], [row[3], row[4], row[5]]);
            let r = delta_e_2000_components(a, b);
            let de = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            assert!(
                (de - row[6]).abs() < 5e-5,
                "pair {}: {de} vs {}",
                i + 1,
                row[6]
            );
            assert!((de - delta_e_2000(a, b)).abs() < 1e-10, "pair {}", i + 1);
            let back = delta_e_2000_components(b, a);
            for k in 0..3 {
                assert!(
                    (back[k] + r[k]).abs() < 1e-10,
                    "pair {} component {k}",
                    i + 1
                );
            }
        }
        // A lightness step alone: ΔL′/S_L with S_L = 1 at L̄′ = 50.
        assert_eq!(
            delta_e_2000_components([49.0, 0.0, 0.0], [51.0, 0.0, 0.0]),
            [2.0, 0.0, 0.0]
        );
    }

    #[test]
    fn delta_e_76_is_euclidean() {
        assert_eq!(delta_e_76([50.0, 0.0, 0.0], [53.0, 4.0, 0.0]), 5.0);
        // Every component differs, none symmetrically: √(3² + 4² + 12²) = 13.
        assert_eq!(delta_e_76([50.0, 2.0, -3.0], [53.0, 6.0, 9.0]), 13.0);
        assert_eq!(delta_e_2000([40.0, 10.0, -5.0], [40.0, 10.0, -5.0]), 0.0);
    }
}

//! CIELAB and LCh(ab) relative to a reference white (CIE 15:2018 §8.2.1).

/// CIE 1976 L*a*b* of `xyz` relative to `white` (both on the same scale).
///
/// f(t) = t^(1/3) above (6/29)³, else t/(3 (6/29)²) + 4/29; values above the
/// white (Y > Y_n near the mirror direction of glossy metal) are valid and
/// give L* > 100.
pub fn xyz_to_lab(xyz: [f64; 3], white: [f64; 3]) -> [f64; 3] {
    const DELTA: f64 = 6.0 / 29.0;
    let f = |t: f64| {
        if t > DELTA * DELTA * DELTA {
            t.cbrt()
        } else {
            t / (3.0 * DELTA * DELTA) + 4.0 / 29.0
        }
    };
    let (fx, fy, fz) = (
        f(xyz[0] / white[0]),
        f(xyz[1] / white[1]),
        f(xyz[2] / white[2]),
    );
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// L*, C*ab, h_ab (degrees in [0, 360)) of a Lab colour.
pub fn lab_to_lch(lab: [f64; 3]) -> [f64; 3] {
    let c = lab[1].hypot(lab[2]);
    let h = if c == 0.0 {
        0.0
    } else {
        lab[2].atan2(lab[1]).to_degrees().rem_euclid(360.0)
    };
    [lab[0], c, h]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn white_is_l100_and_grey_steps_are_textbook() {
        let w = [96.422, 100.0, 82.521];
        let lab = xyz_to_lab(w, w);
        assert!((lab[0] - 100.0).abs() < 1e-12 && lab[1].abs() < 1e-12 && lab[2].abs() < 1e-12);
        // Y = 18.42 % gives L* = 50.0 (CIE 15 worked value).
        let grey = xyz_to_lab([0.1842 * w[0], 18.42, 0.1842 * w[2]], w);
        assert!((grey[0] - 50.0).abs() < 2e-3, "{grey:?}");
        // A flat 50 % reflector: L* = 116·0.5^(1/3) − 16 = 76.0693.
        let half = xyz_to_lab([w[0] / 2.0, 50.0, w[2] / 2.0], w);
        assert!((half[0] - 76.0693).abs() < 1e-4);
        // The linear branch joins the cube root continuously.
        let t = (6.0f64 / 29.0).powi(3);
        let below = xyz_to_lab([w[0], 100.0 * t * (1.0 - 1e-12), w[2]], w)[0];
        let above = xyz_to_lab([w[0], 100.0 * t * (1.0 + 1e-12), w[2]], w)[0];
        assert!((below - above).abs() < 1e-9);
    }

    #[test]
    fn lch_hue_is_in_degrees() {
        let lch = lab_to_lch([50.0, 0.0, 10.0]);
        assert_eq!(lch, [50.0, 10.0, 90.0]);
        assert!((lab_to_lch([50.0, -1.0, -1.0])[2] - 225.0).abs() < 1e-12);
    }
}

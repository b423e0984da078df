//! Multi-angle colour as metallic-ink users measure it (openapi/glint.yaml §"POST
//! /v1/multiangle"): 45° incidence, aspecular angles γ measured from the
//! mirror direction towards the light, and the flop index.

/// Incidence of the multi-angle geometries, degrees.
pub const INCIDENCE_DEG: f64 = 45.0;

/// The aspecular angles of a multi-angle spectrophotometer, degrees.
pub const ASPECULAR_DEG: [f64; 6] = [-15.0, 15.0, 25.0, 45.0, 75.0, 110.0];

/// Observation (θ, φ) of aspecular angle γ: the signed angle 45° − γ in the
/// plane of incidence, θ = |45° − γ|, φ = 0 when 45° − γ ≥ 0, else 180°.
pub fn observation_of_aspecular(gamma_deg: f64) -> (f64, f64) {
    let signed = INCIDENCE_DEG - gamma_deg;
    if signed >= 0.0 {
        (signed, 0.0)
    } else {
        (-signed, 180.0)
    }
}

/// The flop index FI = 2.69 (L*₁₅ − L*₁₁₀)^1.11 / (L*₄₅)^0.86 (X-Rite).
/// `None` when it is undefined: L*₁₅ ≤ L*₁₁₀ (no flop; the power of a
/// negative number) or L*₄₅ ≤ 0.
pub fn flop_index(l15: f64, l45: f64, l110: f64) -> Option<f64> {
    let d = l15 - l110;
    if d < 0.0 || l45 <= 0.0 {
        return None;
    }
    Some(2.69 * d.powf(1.11) / l45.powf(0.86))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn aspecular_geometry_of_api_md() {
        assert_eq!(observation_of_aspecular(-15.0), (60.0, 0.0));
        assert_eq!(observation_of_aspecular(15.0), (30.0, 0.0));
        assert_eq!(observation_of_aspecular(45.0), (0.0, 0.0));
        assert_eq!(observation_of_aspecular(75.0), (30.0, 180.0));
        assert_eq!(observation_of_aspecular(110.0), (65.0, 180.0));
    }

    /// The API's six aspecular angles (openapi/glint.yaml, /v1/multiangle),
    /// those of ASTM E2539's six-angle instruments, in the order reported.
    #[test]
    fn the_aspecular_angles_are_the_instruments() {
        assert_eq!(ASPECULAR_DEG, [-15.0, 15.0, 25.0, 45.0, 75.0, 110.0]);
    }

    /// The multi-angle geometries are built unchecked (api::color): each is
    /// a valid geometry.
    #[test]
    fn aspecular_geometries_are_valid() {
        for gamma in ASPECULAR_DEG {
            let (theta, phi) = observation_of_aspecular(gamma);
            assert!(crate::model::Geometry::new(INCIDENCE_DEG, theta, phi).is_ok());
        }
    }

    #[test]
    fn flop_index_by_hand() {
        // 2.69 · 60^1.11 / 50^0.86.
        let fi = flop_index(100.0, 50.0, 40.0).unwrap();
        let expected = 2.69 * 60f64.powf(1.11) / 50f64.powf(0.86);
        assert!((fi - expected).abs() < 1e-12);
        assert!((fi - 8.7576).abs() < 1e-4, "{fi}");
        assert_eq!(flop_index(50.0, 50.0, 50.0), Some(0.0));
        assert_eq!(flop_index(40.0, 50.0, 50.0), None);
        assert_eq!(flop_index(60.0, 0.0, 50.0), None);
    }
}

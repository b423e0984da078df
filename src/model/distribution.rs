//! Roughness and the facet distribution D: the paper's Eq. (8) with the
//! anisotropic slope m(β) of Eq. (19), and the normalised anisotropic
//! Beckmann distribution of the `physical` variant (MODEL.md §"Ingredients").
//!
//! Both are written in terms of the unnormalised half vector h so that no
//! trigonometry and no 1 − cos² cancellation is needed: with h rotated into
//! the stroke frame, h_∥ = h_x cos σ + h_y sin σ and h_⊥ = −h_x sin σ + h_y cos σ,
//! tan²α (cos²β/m∥² + sin²β/m⊥²) = ((h_∥/m∥)² + (h_⊥/m⊥)²)/h_z².

use std::f64::consts::PI;

use super::geometry::HalfVector;

/// Exponents beyond this make exp(−x) underflow into the subnormal range:
/// D is then below 1e-300 relative to its peak and is taken as exactly 0,
/// which also spares the Fresnel evaluation (MODEL.md: "nothing is computed
/// for a geometry whose D underflows").
pub const MAX_EXPONENT: f64 = 700.0;

/// Surface slope statistics: r.m.s. slopes along (m∥) and across (m⊥) the
/// strokes, which run along the azimuth σ. Isotropic when m∥ = m⊥.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roughness {
    /// m∥ > 0, the slope r.m.s. along the strokes.
    pub m_par: f64,
    /// m⊥ > 0, the slope r.m.s. across the strokes.
    pub m_perp: f64,
    /// cos σ of the stroke azimuth σ (from +x towards +y).
    cos_sigma: f64,
    /// sin σ.
    sin_sigma: f64,
    /// 1/m∥, 1/m⊥ and 1/(π m∥ m⊥), so that the hot path multiplies.
    inv_m_par: f64,
    inv_m_perp: f64,
    inv_pi_m_par_m_perp: f64,
}

impl Roughness {
    /// Isotropic roughness of slope r.m.s. `m` > 0.
    pub fn isotropic(m: f64) -> Self {
        Self::anisotropic(m, m, 0.0)
    }

    /// Brushed roughness (Eq. 19): `m_par` along strokes at azimuth
    /// `stroke_azimuth_deg`, `m_perp` across them.
    pub fn anisotropic(m_par: f64, m_perp: f64, stroke_azimuth_deg: f64) -> Self {
        let (sin_sigma, cos_sigma) = super::geometry::sin_cos_azimuth_deg(stroke_azimuth_deg);
        Roughness {
            m_par,
            m_perp,
            cos_sigma,
            sin_sigma,
            inv_m_par: 1.0 / m_par,
            inv_m_perp: 1.0 / m_perp,
            inv_pi_m_par_m_perp: 1.0 / (PI * m_par * m_perp),
        }
    }

    /// True when m∥ = m⊥: the stroke azimuth then plays no role and the
    /// anisotropic terms are skipped.
    pub fn is_isotropic(&self) -> bool {
        self.m_par == self.m_perp
    }

    /// The same surface with the frame rotated by −Φ about the normal, i.e.
    /// strokes at σ − Φ (used to evaluate a light arriving from azimuth Φ in
    /// the canonical frame).
    pub fn rotated_by(&self, minus_phi_deg: f64) -> Self {
        if self.is_isotropic() {
            return *self;
        }
        let (s, c) = super::geometry::sin_cos_azimuth_deg(minus_phi_deg);
        Roughness {
            cos_sigma: self.cos_sigma * c - self.sin_sigma * s,
            sin_sigma: self.sin_sigma * c + self.cos_sigma * s,
            ..*self
        }
    }

    /// (cos σ, sin σ) of the stroke direction.
    pub fn stroke_direction(&self) -> (f64, f64) {
        (self.cos_sigma, self.sin_sigma)
    }

    /// The smallest slope r.m.s., which sets the narrowest lobe width.
    pub fn m_min(&self) -> f64 {
        self.m_par.min(self.m_perp)
    }

    /// 1/m(β)² = cos²β/m∥² + sin²β/m⊥² (Eq. 19, Ward's exponent) for the
    /// facet tilt azimuth of `hv`; β = −σ when H = N (atan2(0, 0) = 0).
    pub fn inverse_m2(&self, hv: &HalfVector) -> f64 {
        if self.is_isotropic() {
            return 1.0 / (self.m_par * self.m_par);
        }
        let tangential2 = hv.h_x * hv.h_x + hv.h_y * hv.h_y;
        let (cos2_beta, sin2_beta) = if tangential2 > 0.0 {
            let h_par = hv.h_x * self.cos_sigma + hv.h_y * self.sin_sigma;
            let h_perp = -hv.h_x * self.sin_sigma + hv.h_y * self.cos_sigma;
            (h_par * h_par / tangential2, h_perp * h_perp / tangential2)
        } else {
            (
                self.cos_sigma * self.cos_sigma,
                self.sin_sigma * self.sin_sigma,
            )
        };
        cos2_beta / (self.m_par * self.m_par) + sin2_beta / (self.m_perp * self.m_perp)
    }

    /// The Beckmann exponent tan²α/m(β)².
    pub fn exponent(&self, hv: &HalfVector) -> f64 {
        if self.is_isotropic() {
            return hv.tan2_alpha * (self.inv_m_par * self.inv_m_par);
        }
        let h_par = (hv.h_x * self.cos_sigma + hv.h_y * self.sin_sigma) * self.inv_m_par;
        let h_perp = (-hv.h_x * self.sin_sigma + hv.h_y * self.cos_sigma) * self.inv_m_perp;
        (h_par * h_par + h_perp * h_perp) * hv.inv_h_z2
    }
}

/// 1/cos⁴α = (1 + tan²α)².
fn inverse_cos4_alpha(hv: &HalfVector) -> f64 {
    let sec2 = 1.0 + hv.tan2_alpha;
    sec2 * sec2
}

/// The paper's distribution, Eq. (8) with m → m(β) (Eq. 19):
/// D_p = exp(−tan²α/m(β)²)/(m(β)² cos⁴α). Dimensionless (no 1/π).
pub fn d_paper_eq8(hv: &HalfVector, roughness: &Roughness) -> f64 {
    let exponent = roughness.exponent(hv);
    if exponent > MAX_EXPONENT {
        return 0.0;
    }
    (-exponent).exp() * roughness.inverse_m2(hv) * inverse_cos4_alpha(hv)
}

/// The normalised anisotropic Beckmann distribution of the `physical` model:
/// D_n = exp(−tan²α (cos²β/m∥² + sin²β/m⊥²))/(π m∥ m⊥ cos⁴α), in sr⁻¹,
/// with ∫ D_n cos α dω = 1 over the hemisphere.
pub fn d_beckmann_normalised(hv: &HalfVector, roughness: &Roughness) -> f64 {
    let exponent = roughness.exponent(hv);
    if exponent > MAX_EXPONENT {
        return 0.0;
    }
    (-exponent).exp() * inverse_cos4_alpha(hv) * roughness.inv_pi_m_par_m_perp
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::geometry::Pair;

    fn hv(psi: f64, theta: f64, phi: f64) -> HalfVector {
        Pair::in_plane_deg(psi, theta, phi).half_vector().unwrap()
    }

    #[test]
    fn hand_computed_beckmann_value() {
        // ψ = 30°, θ = 50°, φ = 0: H is tilted by α = 10° from N.
        let h = hv(30.0, 50.0, 0.0);
        let alpha = 10f64.to_radians();
        let m: f64 = 0.3;
        let expected = (-(alpha.tan() / m).powi(2)).exp() / (m * m * alpha.cos().powi(4));
        let got = d_paper_eq8(&h, &Roughness::isotropic(m));
        assert!(
            (got - expected).abs() < 1e-14 * expected,
            "{got} vs {expected}"
        );
    }

    #[test]
    fn isotropic_paper_distribution_is_pi_times_normalised() {
        for &(psi, theta, phi, m) in &[
            (17.0, 20.0, 0.0, 0.03),
            (45.0, 30.0, 60.0, 0.3),
            (70.0, 85.0, 170.0, 2.0),
        ] {
            let h = hv(psi, theta, phi);
            let r = Roughness::isotropic(m);
            let dp = d_paper_eq8(&h, &r);
            let dn = d_beckmann_normalised(&h, &r);
            assert!((dp - PI * dn).abs() <= 1e-14 * dp);
        }
    }

    #[test]
    fn anisotropic_with_equal_slopes_is_isotropic() {
        let h = hv(40.0, 25.0, 35.0);
        let iso = Roughness::isotropic(0.2);
        // Build an "anisotropic" value with equal slopes but a stroke angle,
        // and one with slightly different slopes to force the general path.
        let aniso = Roughness::anisotropic(0.2, 0.2, 37.0);
        assert_eq!(
            d_beckmann_normalised(&h, &iso),
            d_beckmann_normalised(&h, &aniso)
        );
        let near = Roughness::anisotropic(0.2, 0.2 * (1.0 + 1e-12), 37.0);
        let a = d_beckmann_normalised(&h, &near);
        let b = d_beckmann_normalised(&h, &iso);
        assert!((a - b).abs() < 1e-10 * b);
    }

    #[test]
    fn anisotropic_exponent_matches_eq19_ellipse() {
        let h = hv(40.0, 25.0, 35.0);
        let (m_par, m_perp, sigma) = (0.1, 0.4, 20.0f64);
        let r = Roughness::anisotropic(m_par, m_perp, sigma);
        let beta = h.h_y.atan2(h.h_x) - sigma.to_radians();
        let m_beta = m_par * m_perp
            / (m_perp * m_perp * beta.cos().powi(2) + m_par * m_par * beta.sin().powi(2)).sqrt();
        let expected = h.tan2_alpha / (m_beta * m_beta);
        assert!((r.exponent(&h) - expected).abs() < 1e-13 * expected);
        assert!((r.inverse_m2(&h) - 1.0 / (m_beta * m_beta)).abs() < 1e-12 / (m_beta * m_beta));
    }

    #[test]
    fn rotating_the_frame_rotates_the_strokes() {
        let r = Roughness::anisotropic(0.1, 0.4, 20.0);
        let rotated = r.rotated_by(-30.0);
        let expected = Roughness::anisotropic(0.1, 0.4, -10.0);
        assert!((rotated.cos_sigma - expected.cos_sigma).abs() < 1e-15);
        assert!((rotated.sin_sigma - expected.sin_sigma).abs() < 1e-15);
    }

    #[test]
    fn normalised_beckmann_integrates_to_one() {
        // ∫ D_n cos α dω over the hemisphere of H, midpoint rule in (α, azimuth).
        let r = Roughness::anisotropic(0.15, 0.35, 25.0);
        let (n_alpha, n_az) = (2000, 360);
        let mut sum = 0.0;
        for i in 0..n_alpha {
            let alpha = (i as f64 + 0.5) / n_alpha as f64 * PI / 2.0;
            for j in 0..n_az {
                let az = (j as f64 + 0.5) / n_az as f64 * 2.0 * PI;
                let h = HalfVector {
                    h_x: alpha.sin() * az.cos(),
                    h_y: alpha.sin() * az.sin(),
                    h_z: alpha.cos(),
                    norm2: 1.0,
                    inv_norm2: 1.0,
                    tan2_alpha: alpha.tan().powi(2),
                    inv_h_z2: 1.0 / alpha.cos().powi(2),
                    cos_psi_prime: 1.0,
                };
                sum += d_beckmann_normalised(&h, &r) * alpha.cos() * alpha.sin();
            }
        }
        sum *= (PI / 2.0 / n_alpha as f64) * (2.0 * PI / n_az as f64);
        assert!((sum - 1.0).abs() < 1e-4, "{sum}");
    }

    #[test]
    fn far_tail_underflows_to_exact_zero() {
        let h = hv(0.0, 80.0, 0.0);
        assert_eq!(d_beckmann_normalised(&h, &Roughness::isotropic(1e-4)), 0.0);
        assert_eq!(d_paper_eq8(&h, &Roughness::isotropic(1e-4)), 0.0);
    }
}

//! The clear varnish layer of MODEL.md §"Varnished metal" (Eq. 20–26): its
//! index, constant or Cauchy-dispersive, and its own mirror reflectance R_s.

use super::fresnel::dielectric_reflectance;

/// Refractive index of the varnish.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum VarnishIndex {
    /// n_v ≥ 1, the same at every wavelength.
    Constant(f64),
    /// Cauchy dispersion n_v(λ) = a + b/λ², λ in µm and b in µm².
    Cauchy {
        /// a, dimensionless.
        a: f64,
        /// b in µm².
        b_um2: f64,
    },
}

/// A perfectly plane, clear varnish over the metal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Varnish {
    /// Its refractive index.
    pub index: VarnishIndex,
}

impl Varnish {
    /// n_v at the vacuum wavelength `lambda_nm`.
    pub fn index_at(&self, lambda_nm: f64) -> f64 {
        match self.index {
            VarnishIndex::Constant(n_v) => n_v,
            VarnishIndex::Cauchy { a, b_um2 } => {
                let lambda_um = lambda_nm * 1e-3;
                a + b_um2 / (lambda_um * lambda_um)
            }
        }
    }

    /// True when n_v does not depend on wavelength, so that refraction into
    /// the varnish (and D, G inside it) is computed once per geometry.
    pub fn is_dispersive(&self) -> bool {
        self.constant_index().is_none()
    }

    /// n_v when it is the same at every wavelength (a constant, or a Cauchy
    /// law with b = 0).
    pub fn constant_index(&self) -> Option<f64> {
        match self.index {
            VarnishIndex::Constant(n_v) => Some(n_v),
            VarnishIndex::Cauchy { a, b_um2: 0.0 } => Some(a),
            VarnishIndex::Cauchy { .. } => None,
        }
    }

    /// Weight R_s(ψ) of the varnish's own mirror reflection (a Dirac peak at
    /// the mirror direction, reported apart from the BRDF), at incidence
    /// cos ψ and wavelength `lambda_nm`.
    pub fn specular_reflectance(&self, cos_psi: f64, lambda_nm: f64) -> f64 {
        dielectric_reflectance(cos_psi, self.index_at(lambda_nm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cauchy_index_is_a_plus_b_over_lambda_squared() {
        let v = Varnish {
            index: VarnishIndex::Cauchy {
                a: 1.49,
                b_um2: 0.0045,
            },
        };
        assert!((v.index_at(500.0) - (1.49 + 0.0045 / 0.25)).abs() < 1e-15);
        assert!(v.is_dispersive());
        let c = Varnish {
            index: VarnishIndex::Constant(1.5),
        };
        assert!(!c.is_dispersive());
        assert_eq!(c.index_at(380.0), 1.5);
        // A Cauchy law with b = 0 is a constant index (and has no λ = 0 pole).
        let flat = Varnish {
            index: VarnishIndex::Cauchy { a: 1.5, b_um2: 0.0 },
        };
        assert_eq!(flat.constant_index(), Some(1.5));
        assert!(!flat.is_dispersive());
    }

    #[test]
    fn specular_reflectance_at_normal_incidence() {
        let v = Varnish {
            index: VarnishIndex::Constant(1.5),
        };
        assert!((v.specular_reflectance(1.0, 550.0) - 0.04).abs() < 1e-15);
    }
}

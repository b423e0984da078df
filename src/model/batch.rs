//! The BRDF of many geometries at once: the one lobe of [`mod@super::lobe`] in
//! f64, in a loop over the geometries that vectorises (AVX-512 / AVX2
//! chosen at run time), then F one wavelength at a time
//! ([`accumulate_fresnel_batch`]). Used for requests with few wavelengths,
//! where vectorising over wavelengths has nothing to work on. The values are
//! those of the scalar path ([`super::brdf::lobe`]) to the bit: the same
//! operations, without contraction.

use super::brdf::Model;
use super::distribution::Roughness;
use super::fresnel::{accumulate_fresnel_batch, FresnelIndex};
use super::geometry::Pair;
use super::lobe::{lobe, with_lobe_kind, LobeSetup};
use super::real::Real;

/// λ-independent parts of many BRDF values: for each pair,
/// BRDF(λ) = `scale[i]` · F(`cos_chi[i]`, N(λ)), and `scale[i]` = 0 where
/// the scalar [`super::brdf::lobe`] returns `None`.
pub struct Lobes {
    /// Everything but F, sr⁻¹.
    pub scale: Vec<f64>,
    /// cos of the facet incidence.
    pub cos_chi: Vec<f64>,
}

/// The lobes of `pairs` (directions in air) for bare metal or a varnish of
/// constant index `n_v` (`None` or `Some(1.0)`: bare).
pub fn lobes(pairs: &[Pair], roughness: &Roughness, model: Model, n_v: Option<f64>) -> Lobes {
    let mut out = Lobes {
        scale: vec![0.0; pairs.len()],
        cos_chi: vec![0.0; pairs.len()],
    };
    let setup = LobeSetup::new(roughness, model, n_v);
    lobes_dispatch(&setup, pairs, &mut out.scale, &mut out.cos_chi);
    out
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn lobes_dispatch(setup: &LobeSetup, pairs: &[Pair], scale: &mut [f64], cos_chi: &mut [f64]) {
    with_lobe_kind!(setup.kind(), lobes_loop(setup, pairs, scale, cos_chi))
}

/// One block's lobes; the choices that are the same for a whole batch are
/// the compile-time parameters of [`lobe`], so that a batch does no work
/// for the terms it does not need.
#[inline(always)]
fn lobes_loop<const PHYSICAL: bool, const VARNISHED: bool, const ISOTROPIC: bool>(
    setup: &LobeSetup,
    pairs: &[Pair],
    scale: &mut [f64],
    cos_chi: &mut [f64],
) {
    let consts = setup.consts::<f64>();
    for ((pair, s), c) in pairs.iter().zip(scale.iter_mut()).zip(cos_chi.iter_mut()) {
        let input = setup.input_of::<VARNISHED>(pair);
        let v = lobe::<f64, PHYSICAL, VARNISHED, ISOTROPIC>(&consts, input);
        // D past e^−700 of its peak is 0, as in the scalar path.
        *s = Real::select(v.exponent <= f64::MAX_EXPONENT, v.scale, 0.0);
        *c = v.cos_chi;
    }
}

/// `out[i] += BRDF(pairs[i], λ)` for one wavelength whose relative index the
/// metal's F sees is `index`, for bare metal or a constant varnish `n_v`.
pub fn accumulate_one_wavelength(
    pairs: &[Pair],
    roughness: &Roughness,
    model: Model,
    n_v: Option<f64>,
    index: FresnelIndex,
    out: &mut [f64],
) {
    let lobes = lobes(pairs, roughness, model, n_v);
    accumulate_fresnel_batch(&lobes.cos_chi, index, &lobes.scale, out);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::brdf::lobe;
    use crate::model::geometry::Direction;

    fn pairs() -> Vec<Pair> {
        let mut out = Vec::new();
        let angles = [
            0.0,
            1e-6,
            10.0,
            30.0,
            45.0,
            60.0,
            80.0,
            89.9,
            90.0 - 1e-6,
            90.0,
        ];
        for &psi in &angles {
            for &theta in &angles {
                for phi in [0.0, 30.0, 90.0, 180.0, -100.0] {
                    out.push(Pair::in_plane_deg(psi, theta, phi));
                }
            }
        }
        out.push(Pair::from_directions(
            Direction::from_polar_deg(40.0, 170.0),
            Direction::from_polar_deg(20.0, 15.0),
        ));
        out
    }

    /// The vectorised loop is the scalar lobe, bit for bit, whatever the
    /// instruction set chosen.
    #[test]
    fn batch_equals_the_scalar_path_to_the_bit() {
        let ps = pairs();
        for model in [Model::Physical, Model::Paper] {
            for n_v in [None, Some(1.0), Some(1.5), Some(3.0)] {
                for r in [
                    Roughness::isotropic(0.2).unwrap(),
                    Roughness::isotropic(1e-3).unwrap(),
                    Roughness::anisotropic(0.1, 0.4, 30.0).unwrap(),
                ] {
                    let batch = lobes(&ps, &r, model, n_v);
                    for (i, p) in ps.iter().enumerate() {
                        let (scale, cos_chi) = lobe(p, &r, model, n_v)
                            .map_or((0.0, None), |l| (l.scale, Some(l.cos_chi)));
                        assert_eq!(
                            batch.scale[i].to_bits(),
                            scale.to_bits(),
                            "{model:?} {n_v:?} {r:?} pair {i}"
                        );
                        if let Some(c) = cos_chi {
                            assert_eq!(batch.cos_chi[i].to_bits(), c.to_bits());
                        }
                    }
                }
            }
        }
    }

    /// One wavelength adds scale · F(cos χ) of the scalar lobe to each
    /// slot (what `glint bench` times), on bare metal and under a varnish.
    #[test]
    fn one_wavelength_adds_the_scalar_lobe_times_fresnel() {
        use crate::model::fresnel::fresnel;
        let ps = pairs();
        let r = Roughness::anisotropic(0.1, 0.4, 30.0).unwrap();
        let index = FresnelIndex::new(0.47, 2.4);
        for n_v in [None, Some(1.5)] {
            let mut out = vec![1.0; ps.len()];
            accumulate_one_wavelength(&ps, &r, Model::Physical, n_v, index, &mut out);
            let mut lit = 0;
            for (p, got) in ps.iter().zip(&out) {
                let want = lobe(p, &r, Model::Physical, n_v)
                    .map_or(0.0, |l| l.scale * fresnel(l.cos_chi, index));
                lit += usize::from(want > 0.0);
                assert!(
                    (got - (1.0 + want)).abs() <= 1e-15 * (1.0 + want),
                    "{n_v:?} {p:?}"
                );
            }
            assert!(lit > ps.len() / 2, "{lit} of {}", ps.len());
        }
    }
}

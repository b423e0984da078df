//! The BRDF of bare (Eq. 7) and varnished (Eq. 26) metal in both model
//! variants, assembled from the named factors of the other modules.
//!
//! Every BRDF of the model factors as `scale · F(cos χ, N(λ))`: the
//! geometry fixes `scale` (D, G, the cosines, the varnish transmittances) and
//! the facet incidence cos χ; only the Fresnel factor depends on the metal's
//! index and hence on wavelength. [`Lobe`] is that wavelength-independent
//! part, computed once per geometry; [`SpectralTerms`] holds the
//! per-wavelength indices, prepared once per request.

use super::distribution::Roughness;
use super::fresnel::{
    accumulate_fresnel, accumulate_fresnel_inline, fresnel, FresnelIndex, FresnelSpectrum,
};
use super::geometry::Pair;
use super::lobe::LobeSetup;
use super::overlay::Overlay;
use super::varnish::{Interface, Varnish};
use super::ModelError;
use foldhash::HashMap;

/// The two variants of docs/model.md; [`super::lobe::with_lobe_kind!`] is
/// where they become the lobe's compile-time choice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    /// The published equations (Eq. 7, 8, 18, 26) divided by 4π to be in sr⁻¹.
    Paper,
    /// Energy-consistent: normalised Beckmann D, the 1/4 Jacobian,
    /// varnish-internal cosines and the n² radiance law.
    #[default]
    Physical,
}

impl Model {
    /// The name used in the API.
    pub fn as_str(&self) -> &'static str {
        match self {
            Model::Paper => "paper",
            Model::Physical => "physical",
        }
    }
}

/// What the surface is, apart from the metal's index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Slope statistics.
    pub roughness: Roughness,
    /// `None` for bare metal.
    pub varnish: Option<Varnish>,
    /// Model variant.
    pub model: Model,
}

/// The wavelength-independent part of one BRDF value:
/// BRDF(λ) = `scale` · F(`cos_chi`, N(λ)), in sr⁻¹.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lobe {
    /// Everything but the metal's Fresnel factor, > 0 and finite.
    pub scale: f64,
    /// cos ψ′ (or cos ψ′_v under varnish), the facet incidence for F.
    pub cos_chi: f64,
}

/// The exact lobe of `pair` (directions in air) — [`LobeSetup::exact`] —
/// or `None` where the BRDF is identically zero (|L + E| = 0, cos α ≤ 0,
/// or D underflowed), in which case no Fresnel factor needs to be
/// computed. `n_v` is the varnish index at the wavelength of interest,
/// `None` (or 1) for bare metal.
pub fn lobe(pair: &Pair, roughness: &Roughness, model: Model, n_v: Option<f64>) -> Option<Lobe> {
    lobe_once(pair, roughness, model, n_v)
}

/// [`lobe`]: the lobe prepared and evaluated in one function compiled for
/// the run-time instruction set ([`LobeSetup::exact_inline`]), so that a
/// one-off lobe pays for one dispatch and no copy of its preparation; the
/// same values as [`LobeSetup::exact`].
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn lobe_once(pair: &Pair, roughness: &Roughness, model: Model, n_v: Option<f64>) -> Option<Lobe> {
    LobeSetup::new(roughness, model, n_v)
        .exact_inline(pair)
        .map(|v| Lobe {
            scale: v.scale,
            cos_chi: v.cos_chi,
        })
}

#[inline]
fn lobe_of(setup: &LobeSetup, pair: &Pair) -> Option<Lobe> {
    setup.exact(pair).map(|v| Lobe {
        scale: v.scale,
        cos_chi: v.cos_chi,
    })
}

/// How a request's varnish enters its BRDF.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum VarnishKind {
    /// Bare metal, or n_v = 1: no varnish terms.
    #[default]
    None,
    /// One n_v: refraction once per geometry.
    Constant,
    /// n_v(λ): refraction, D and G per wavelength.
    Dispersive,
}

/// Pairs [`SpectralTerms::accumulate_sharing_fresnel`] looks up before it
/// judges whether sharing F pays for the rest of its pairs.
pub const SHARING_PROBE: usize = 256;

/// The metal's index sampled on a request's wavelengths: as many n(λ) ≥ 0
/// and κ(λ) ≥ 0, all finite, as wavelengths (checked by
/// [`IndexSamples::new`]).
#[derive(Debug, Clone, PartialEq)]
pub struct IndexSamples {
    wavelengths_nm: Vec<f64>,
    n: Vec<f64>,
    kappa: Vec<f64>,
}

impl IndexSamples {
    /// n(λ) + iκ(λ) at the vacuum wavelengths `wavelengths_nm` (nm, > 0).
    pub fn new(wavelengths_nm: Vec<f64>, n: Vec<f64>, kappa: Vec<f64>) -> Result<Self, ModelError> {
        if n.len() != wavelengths_nm.len() || kappa.len() != wavelengths_nm.len() {
            return Err(ModelError::IndexLengths {
                wavelengths: wavelengths_nm.len(),
                n: n.len(),
                kappa: kappa.len(),
            });
        }
        let bad = |x: &f64| !(*x >= 0.0 && x.is_finite());
        if let Some(i) = wavelengths_nm.iter().position(|l| bad(l) || *l == 0.0) {
            return Err(ModelError::Index {
                what: "wavelength",
                at: i,
                value: wavelengths_nm[i],
            });
        }
        if let Some(i) = n.iter().position(bad) {
            return Err(ModelError::Index {
                what: "n",
                at: i,
                value: n[i],
            });
        }
        if let Some(i) = kappa.iter().position(bad) {
            return Err(ModelError::Index {
                what: "κ",
                at: i,
                value: kappa[i],
            });
        }
        Ok(IndexSamples {
            wavelengths_nm,
            n,
            kappa,
        })
    }

    /// The vacuum wavelengths in nm.
    pub fn wavelengths_nm(&self) -> &[f64] {
        &self.wavelengths_nm
    }

    /// n(λ).
    pub fn n(&self) -> &[f64] {
        &self.n
    }

    /// κ(λ).
    pub fn kappa(&self) -> &[f64] {
        &self.kappa
    }
}

/// Per-wavelength terms of a request, prepared once: the relative index the
/// metal's Fresnel factor sees (N or N/n_v), with a varnish n_v itself, and
/// the absorbing layers and print over the metal ([`Overlay`]), if any.
#[derive(Debug, Clone)]
pub struct SpectralTerms {
    /// Wavelengths in nm.
    pub wavelengths_nm: Vec<f64>,
    fresnel_index: FresnelSpectrum,
    varnish: VarnishTerms,
    overlay: Option<Overlay>,
}

#[derive(Debug, Clone)]
enum VarnishTerms {
    /// Bare metal (or n_v = 1).
    None,
    /// One n_v for all wavelengths: one lobe per geometry.
    Constant(f64, Interface),
    /// n_v(λ): refraction, D and G per wavelength.
    Dispersive(Vec<f64>, Vec<Interface>),
}

impl SpectralTerms {
    /// Prepares the per-wavelength terms of `index` under `varnish`.
    pub fn new(index: &IndexSamples, varnish: Option<&Varnish>) -> Self {
        let n_v: Vec<f64> = match varnish {
            Some(v) => index
                .wavelengths_nm
                .iter()
                .map(|&l| v.index_at(l))
                .collect(),
            None => vec![1.0; index.wavelengths_nm.len()],
        };
        let fresnel_index = FresnelSpectrum::new(
            (0..n_v.len()).map(|i| FresnelIndex::relative(index.n[i], index.kappa[i], n_v[i])),
        );
        let varnish = match varnish.map(|v| (v, v.constant_index())) {
            None | Some((_, Some(1.0))) => VarnishTerms::None,
            Some((_, Some(n_v))) => VarnishTerms::Constant(n_v, Interface::new(n_v)),
            Some((_, None)) => {
                let interfaces = n_v.iter().map(|&n| Interface::new(n)).collect();
                VarnishTerms::Dispersive(n_v, interfaces)
            }
        };
        SpectralTerms {
            wavelengths_nm: index.wavelengths_nm.clone(),
            fresnel_index,
            varnish,
            overlay: None,
        }
    }

    /// These terms with `overlay` (layers and print) over the metal: every
    /// BRDF they give becomes m · f_metal + w ([`Overlay`]).
    pub fn with_overlay(mut self, overlay: Option<Overlay>) -> Self {
        self.overlay = overlay;
        self
    }

    /// The layers and print over the metal, if any.
    pub fn overlay(&self) -> Option<&Overlay> {
        self.overlay.as_ref()
    }

    /// The varnish index at each wavelength, 1 for bare metal.
    pub fn varnish_indices(&self) -> Vec<f64> {
        match &self.varnish {
            VarnishTerms::None => vec![1.0; self.len()],
            VarnishTerms::Constant(n_v, _) => vec![*n_v; self.len()],
            VarnishTerms::Dispersive(n_v, _) => n_v.clone(),
        }
    }

    /// Number of wavelengths.
    pub fn len(&self) -> usize {
        self.wavelengths_nm.len()
    }

    /// True when there are no wavelengths.
    pub fn is_empty(&self) -> bool {
        self.wavelengths_nm.is_empty()
    }

    /// How the varnish enters.
    pub fn varnish_kind(&self) -> VarnishKind {
        match self.varnish {
            VarnishTerms::None => VarnishKind::None,
            VarnishTerms::Constant(..) => VarnishKind::Constant,
            VarnishTerms::Dispersive(..) => VarnishKind::Dispersive,
        }
    }

    /// Whether the varnish index differs per wavelength (refraction, D and G
    /// then differ per wavelength too).
    pub fn is_dispersive(&self) -> bool {
        matches!(self.varnish, VarnishTerms::Dispersive(..))
    }

    /// The one varnish index of every wavelength (`Some(None)` for bare
    /// metal), or `None` when the varnish disperses.
    fn constant_varnish(&self) -> Option<Option<f64>> {
        match self.varnish {
            VarnishTerms::None => Some(None),
            VarnishTerms::Constant(n_v, _) => Some(Some(n_v)),
            VarnishTerms::Dispersive(..) => None,
        }
    }

    /// The lobe of `roughness` in `model` at wavelength `j`, its interface
    /// prepared once per request.
    #[inline]
    fn setup(&self, roughness: &Roughness, model: Model, j: usize) -> LobeSetup {
        let interface = match &self.varnish {
            VarnishTerms::None => None,
            VarnishTerms::Constant(_, i) => Some(*i),
            VarnishTerms::Dispersive(_, i) => Some(i[j]),
        };
        LobeSetup::with_interface(roughness, model, interface)
    }

    /// For the batch path: the constant varnish index (`None` for bare metal)
    /// and the per-wavelength relative indices; `None` when the varnish
    /// disperses (refraction then differs per wavelength).
    pub fn batch_parts(&self) -> Option<(Option<f64>, Vec<FresnelIndex>)> {
        let n_v = self.constant_varnish()?;
        Some((
            n_v,
            (0..self.len())
                .map(|i| self.fresnel_index.index(i))
                .collect(),
        ))
    }

    /// The varnish index at each wavelength (`None`: bare metal) and the
    /// relative index the metal's F sees there: what the fast path needs,
    /// whatever the varnish.
    pub fn per_wavelength(&self) -> (Vec<Option<f64>>, Vec<FresnelIndex>) {
        let n_v = match &self.varnish {
            VarnishTerms::None => vec![None; self.len()],
            VarnishTerms::Constant(n_v, _) => vec![Some(*n_v); self.len()],
            VarnishTerms::Dispersive(n_v, _) => n_v.iter().map(|&n| Some(n)).collect(),
        };
        let indices = (0..self.len())
            .map(|i| self.fresnel_index.index(i))
            .collect();
        (n_v, indices)
    }

    /// BRDF(λ) of each of `pairs` (directions in air) into its row of `out`
    /// (`pairs.len()` rows of one slot per wavelength, zero on entry): what
    /// [`Self::accumulate`] gives with weight 1, bit for bit, but with F(λ)
    /// computed once per facet incidence and reused by every later pair
    /// whose cos ψ′ is the same to the bit (ISSUE "skip what a scene does
    /// not need": scans repeat ψ′, in the plane of incidence once per
    /// ψ + θ). F is the only factor that depends on λ, and a reused row is
    /// the same numbers F would be recomputed as. When the first
    /// [`SHARING_PROBE`] nonzero lobes reuse less than a quarter of their
    /// rows, the rest are evaluated directly, so pairs that repeat nothing
    /// pay for the lookups of the probe only. The rows of F kept take at
    /// most as much memory as `out`. Returns how many pairs reused a row.
    ///
    /// # Panics
    /// Under a dispersive varnish (whose lobes differ per wavelength).
    pub fn accumulate_sharing_fresnel(
        &self,
        pairs: impl IntoIterator<Item = Pair>,
        roughness: &Roughness,
        model: Model,
        out: &mut [f64],
    ) -> usize {
        assert!(
            !self.is_dispersive(),
            "F is shared only under no or a constant varnish"
        );
        let setup = self.setup(roughness, model, 0);
        let nl = self.len();
        if nl == 0 {
            return 0;
        }
        // cos ψ′ by its bits → the row of `rows` holding F there.
        let mut index: HashMap<u64, usize> = HashMap::default();
        let mut rows: Vec<f64> = Vec::new();
        let (mut reused, mut probed) = (0, 0);
        for (pair, row) in pairs.into_iter().zip(out.chunks_mut(nl)) {
            let Some(lobe) = lobe_of(&setup, &pair) else {
                if let Some(overlay) = &self.overlay {
                    overlay.apply_row(&pair, row);
                }
                continue;
            };
            // Rows are written before they are read: a fresh buffer's pages
            // are then faulted in once, not mapped as zeros by a read and
            // copied on the write.
            if probed == SHARING_PROBE && 4 * reused < SHARING_PROBE {
                row.fill(0.0);
                accumulate_fresnel(lobe.cos_chi, &self.fresnel_index, lobe.scale, row);
                if let Some(overlay) = &self.overlay {
                    overlay.apply_row(&pair, row);
                }
                continue;
            }
            probed += 1;
            let bits = lobe.cos_chi.to_bits();
            let k = match index.get(&bits) {
                Some(&k) => {
                    reused += 1;
                    k
                }
                None => {
                    let k = rows.len() / nl;
                    rows.resize(rows.len() + nl, 0.0);
                    accumulate_fresnel(lobe.cos_chi, &self.fresnel_index, 1.0, &mut rows[k * nl..]);
                    index.insert(bits, k);
                    k
                }
            };
            for (slot, f) in row.iter_mut().zip(&rows[k * nl..(k + 1) * nl]) {
                *slot = lobe.scale * f;
            }
            if let Some(overlay) = &self.overlay {
                overlay.apply_row(&pair, row);
            }
        }
        reused
    }

    /// Adds `weight` · BRDF(λ) of the air pair `pair` to `out` (one slot per
    /// wavelength). Returns false, having touched nothing, when the BRDF is
    /// zero at every wavelength. The lobe is computed once unless the
    /// varnish disperses.
    pub fn accumulate(
        &self,
        pair: &Pair,
        roughness: &Roughness,
        model: Model,
        weight: f64,
        out: &mut [f64],
    ) -> bool {
        debug_assert_eq!(out.len(), self.len());
        if let Some(overlay) = &self.overlay {
            return self.accumulate_overlaid(overlay, pair, roughness, model, weight, out);
        }
        match &self.varnish {
            VarnishTerms::None => accumulate_one_lobe(
                roughness,
                model,
                None,
                pair,
                &self.fresnel_index,
                weight,
                out,
            ),
            VarnishTerms::Constant(_, interface) => accumulate_one_lobe(
                roughness,
                model,
                Some(interface),
                pair,
                &self.fresnel_index,
                weight,
                out,
            ),
            VarnishTerms::Dispersive(..) => {
                self.accumulate_dispersive(pair, roughness, model, weight, out)
            }
        }
    }

    /// [`Self::accumulate`] under a dispersive varnish: a lobe per
    /// wavelength. Apart, so that the common call above keeps no frame for
    /// this loop.
    #[inline(never)]
    fn accumulate_dispersive(
        &self,
        pair: &Pair,
        roughness: &Roughness,
        model: Model,
        weight: f64,
        out: &mut [f64],
    ) -> bool {
        let mut any = false;
        for (i, slot) in out.iter_mut().enumerate() {
            if let Some(lobe) = lobe_of(&self.setup(roughness, model, i), pair) {
                *slot += weight * lobe.scale * fresnel(lobe.cos_chi, self.fresnel_index.index(i));
                any = true;
            }
        }
        any
    }

    /// [`Self::accumulate`] with layers or a print over the metal: at each
    /// wavelength, `weight` · (m · f_metal + w) ([`Overlay::for_each`]), the
    /// lobe computed once unless the varnish disperses.
    #[inline(never)]
    fn accumulate_overlaid(
        &self,
        overlay: &Overlay,
        pair: &Pair,
        roughness: &Roughness,
        model: Model,
        weight: f64,
        out: &mut [f64],
    ) -> bool {
        let shared =
            (!self.is_dispersive()).then(|| lobe_of(&self.setup(roughness, model, 0), pair));
        if shared == Some(None) && !overlay.has_diffuse() {
            return false;
        }
        let mut any = false;
        overlay.for_each(pair, |j, m, w| {
            let lobe = match shared {
                Some(lobe) => lobe,
                None => lobe_of(&self.setup(roughness, model, j), pair),
            };
            // (weight · scale) · F as the metal-only path rounds it, so that
            // m = 1, w = 0 (a clear layer) is that path to the bit.
            let metal = lobe.map_or(0.0, |l| {
                (weight * l.scale) * fresnel(l.cos_chi, self.fresnel_index.index(j))
            });
            let value = metal * m + weight * w;
            if value > 0.0 {
                out[j] += value;
                any = true;
            }
        });
        any
    }
}

/// [`SpectralTerms::accumulate`] under no or a constant varnish: the lobe
/// prepared, evaluated ([`LobeSetup::exact`]) and its row of F
/// ([`accumulate_fresnel`]) in one function compiled for the run-time
/// instruction set, so that one geometry pays for one dispatch and no
/// copy of the prepared lobe (the most common call of the model: every
/// sample of a light integral, every geometry of a spectrum; where D
/// underflows it is all the call does). The same operations as the two
/// dispatched functions, so the same values to the bit.
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn accumulate_one_lobe(
    roughness: &Roughness,
    model: Model,
    interface: Option<&Interface>,
    pair: &Pair,
    spectrum: &FresnelSpectrum,
    weight: f64,
    out: &mut [f64],
) -> bool {
    let setup = LobeSetup::with_interface(roughness, model, interface.copied());
    let Some(lobe) = setup.exact_inline(pair) else {
        return false;
    };
    accumulate_fresnel_inline(lobe.cos_chi, spectrum, weight * lobe.scale, out);
    true
}

#[cfg(test)]
mod tests;

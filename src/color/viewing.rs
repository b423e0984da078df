//! What the colour of a scene is taken under — the viewing: illuminant,
//! observer, weighting method and the wavelength grid (CIE 15:2018 §7,
//! ASTM E308) — the wavelengths of it that matter at a tolerance, and the
//! colours of BRDF values (openapi/glint.yaml §"POST /v1/color").
//!
//! Pure: no HTTP, no JSON. The callers parse requests into these types and
//! write the answers; [`ViewingCache`] keeps what repeated requests share.

use std::f64::consts::PI;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use super::cache::{MetalKey, ViewingCache, WeightsKey};
use super::cie::{Observer, StandardIlluminant};
use super::cielab::{lab_to_lch, xyz_to_lab};
use super::srgb::{xyz_to_srgb, Hex, Srgb};
use super::tristimulus::{
    astm_e308_weights, integrate_weights, Illuminant, Method, TristimulusWeights, WeightsError,
};
use crate::engine::{BrdfJob, Cancelled, FitCache, Plan};
use crate::model::{Geometry, SpectralTerms};
use crate::spectral::arange;

/// The default colour grid of `illuminant` and `method`: 380–780 nm at the
/// step chosen from the sweep in BENCHMARKS.md (`examples/color_grid_sweep.rs`)
/// — the cheapest step whose worst ΔE00 against the 1 nm result, over every
/// database metal, m = 0.02–0.3, bare and varnished, stays below 0.05:
/// 4 nm for D50, D65, A, E, F2 and F7; 2 nm for the narrow-band F11 and for
/// custom SPDs, whose spikes the 4 nm grid under-samples. ASTM E308 is defined
/// for 10 and 20 nm only and defaults to 10 nm.
pub fn default_color_grid(illuminant: &Illuminant, method: Method) -> (f64, f64, f64) {
    let step = match (method, illuminant) {
        (Method::AstmE308, _) => 10.0,
        (_, Illuminant::Standard(StandardIlluminant::F11) | Illuminant::Custom { .. }) => 2.0,
        _ => 4.0,
    };
    (380.0, 780.0, step)
}

/// What the colour of a request is taken under, with its tristimulus
/// weights on its grid.
#[derive(Debug)]
pub struct Viewing {
    /// The illuminant (standard or a custom SPD).
    pub illuminant: Illuminant,
    /// The standard observer.
    pub observer: Observer,
    /// How the weights are made.
    pub method: Method,
    /// The weights on the viewing's grid, white included.
    pub weights: Arc<TristimulusWeights>,
    /// The cache key of a standard illuminant's viewing; custom SPDs are
    /// not cached.
    key: Option<WeightsKey>,
}

impl Viewing {
    /// The viewing of `illuminant`, `observer` and `method` on the listed
    /// wavelengths, or on [`default_color_grid`] when `listed` is `None`.
    /// A standard illuminant's weights come from `cache` (and go into it).
    pub fn new<R: Rendering>(
        illuminant: Illuminant,
        observer: Observer,
        method: Method,
        listed: Option<Vec<f64>>,
        cache: &ViewingCache<R>,
    ) -> Result<Self, WeightsError> {
        let key = match &illuminant {
            Illuminant::Standard(s) => {
                Some(WeightsKey::new(*s, observer, method, listed.as_deref()))
            }
            Illuminant::Custom { .. } => None,
        };
        if let Some(weights) = key.as_ref().and_then(|k| cache.weights(k)) {
            return Ok(Viewing {
                illuminant,
                observer,
                method,
                weights,
                key,
            });
        }
        let wavelengths = &listed.unwrap_or_else(|| {
            let (a, b, s) = default_color_grid(&illuminant, method);
            arange(a, b, s)
        });
        let weights = Arc::new(match method {
            Method::Integrate => integrate_weights(wavelengths, &illuminant, observer),
            Method::AstmE308 => astm_e308_weights(wavelengths, &illuminant, observer),
        }?);
        if let Some(key) = &key {
            cache.insert_weights(key.clone(), weights.clone());
        }
        Ok(Viewing {
            illuminant,
            observer,
            method,
            weights,
            key,
        })
    }

    /// What to evaluate for a scene at `tolerance`: the needed wavelengths
    /// (every one when `include_spectrum`, which reports them all) and, for
    /// a database `metal` of a standard viewing without the spectrum, its
    /// spectral terms on them — both from `cache` when it holds them, made
    /// (`make_terms` from the needed wavelengths) and kept there otherwise.
    /// `None` terms are for the engine's job to make.
    pub fn evaluation<R: Rendering, E>(
        &self,
        cache: &ViewingCache<R>,
        tolerance: f64,
        include_spectrum: bool,
        metal: Option<MetalKey<'_>>,
        make_terms: impl FnOnce(&[f64]) -> Result<SpectralTerms, E>,
    ) -> Result<Evaluation<R>, E> {
        let w = &self.weights;
        let key = match &self.key {
            Some(key) if !include_spectrum => key,
            _ => {
                let keep = if include_spectrum {
                    vec![true; w.wavelengths_nm.len()]
                } else {
                    needed_mask(w, tolerance)
                };
                return Ok(Evaluation {
                    needed: Arc::new(Needed::new(w, &keep)),
                    terms: None,
                });
            }
        };
        let (needed, terms) = cache.needed_and_terms(key, tolerance, metal.as_ref());
        let needed = match needed {
            Some(needed) => needed,
            None => {
                let needed = Arc::new(Needed::new(w, &needed_mask(w, tolerance)));
                cache.insert_needed(key, tolerance, needed.clone());
                needed
            }
        };
        let terms = match (metal, terms) {
            (_, Some(terms)) => Some(terms),
            (None, None) => None,
            (Some(metal), None) => {
                let terms = Arc::new(make_terms(&needed.evaluated)?);
                cache.insert_terms(key, tolerance, &metal, terms.clone());
                Some(terms)
            }
        };
        Ok(Evaluation { needed, terms })
    }
}

/// The wavelengths whose weights change X, Y or Z by at least a tenth of
/// `tolerance`, relative to the white (the plan reports the others as
/// skipped).
fn needed_mask(w: &TristimulusWeights, tolerance: f64) -> Vec<bool> {
    w.needed(0.1 * tolerance)
}

/// What a caller derives once from a viewing's needed wavelengths (e.g. the
/// serialised parts of its answers) and keeps in the cache with them.
pub trait Rendering: Send + Sync + Sized + 'static {
    /// The rendering of the viewing's full `weights` (grid and white) and
    /// the wavelengths it skips.
    fn render(weights: &TristimulusWeights, skipped_nm: &[f64]) -> Self;
}

/// Nothing kept besides the wavelengths.
impl Rendering for () {
    fn render(_: &TristimulusWeights, _: &[f64]) -> Self {}
}

/// The wavelengths a viewing evaluates at a tolerance, its weights
/// restricted to them, and the caller's [`Rendering`] of them.
#[derive(Debug)]
pub struct Needed<R> {
    /// The evaluated wavelengths, nm, ascending.
    pub evaluated: Vec<f64>,
    /// The weights at `evaluated` (the white is still the full grid's).
    pub weights: TristimulusWeights,
    /// What the caller keeps with them.
    pub rendering: R,
}

impl<R: Rendering> Needed<R> {
    /// The wavelengths of `w` where `keep` holds.
    fn new(w: &TristimulusWeights, keep: &[bool]) -> Self {
        let pick = |wanted: bool| -> Vec<f64> {
            w.wavelengths_nm
                .iter()
                .zip(keep)
                .filter(|(_, &k)| k == wanted)
                .map(|(l, _)| *l)
                .collect()
        };
        let evaluated = pick(true);
        Needed {
            rendering: R::render(w, &pick(false)),
            weights: TristimulusWeights {
                wavelengths_nm: evaluated.clone(),
                weights: w
                    .weights
                    .iter()
                    .zip(keep)
                    .filter(|(_, &k)| k)
                    .map(|(w, _)| *w)
                    .collect(),
                white: w.white,
            },
            evaluated,
        }
    }
}

/// What [`Viewing::evaluation`] found or made.
pub struct Evaluation<R> {
    /// The wavelengths to evaluate and their weights.
    pub needed: Arc<Needed<R>>,
    /// The spectral terms on them, when already made.
    pub terms: Option<Arc<SpectralTerms>>,
}

/// The colour of one geometry.
#[derive(Debug, Clone)]
pub struct ColorResult {
    /// Where it is seen from.
    pub geometry: Geometry,
    /// CIE XYZ, Y = 100 for the perfect diffuser.
    pub xyz: [f64; 3],
    /// CIELAB relative to the viewing's white.
    pub lab: [f64; 3],
    /// LCh of `lab`.
    pub lch: [f64; 3],
    /// sRGB (IEC 61966-2-1) after Bradford adaptation to D65.
    pub srgb: Srgb,
    /// `srgb` as `#rrggbb`.
    pub srgb_hex: Hex,
    /// β(λ) = π·BRDF(λ) at every wavelength of the viewing, when asked for.
    pub radiance_factor: Option<Vec<f64>>,
}

/// Runs `job` — the scene at the geometries on `needed`'s wavelengths, the
/// fast path's fits of F from `fits` — and gives the colour of each geometry (the radiance factors too with
/// `include_spectrum`), with the engine's plan. β = π·BRDF, and XYZ is
/// linear in β (CIE 15:2018 §7.1); CIELAB and sRGB are relative to the
/// viewing's white.
pub fn colors<R>(
    job: &BrdfJob,
    fits: &FitCache,
    needed: &Needed<R>,
    include_spectrum: bool,
    cancel: &AtomicBool,
) -> Result<(Vec<ColorResult>, Plan), Cancelled> {
    let output = job.run(fits, cancel)?;
    let (nl, weights) = (needed.evaluated.len(), &needed.weights);
    let results = job
        .geometries
        .iter()
        .enumerate()
        .map(|(i, g)| {
            let values = &output.values[i * nl..(i + 1) * nl];
            let xyz = weights.xyz(values).map(|x| PI * x);
            let lab = xyz_to_lab(xyz, weights.white);
            let srgb = xyz_to_srgb(xyz, weights.white);
            ColorResult {
                geometry: *g,
                xyz,
                lab,
                lch: lab_to_lch(lab),
                srgb_hex: srgb.hex(),
                srgb,
                radiance_factor: include_spectrum.then(|| values.iter().map(|v| PI * v).collect()),
            }
        })
        .collect();
    Ok((results, output.plan))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::cache::VIEWING_CACHE_ENTRIES;
    use crate::model::{Varnish, VarnishIndex};
    use crate::spectral::Database;

    fn d50(cache: &ViewingCache<()>, listed: Option<Vec<f64>>) -> Viewing {
        let d50 = Illuminant::Standard(StandardIlluminant::D50);
        Viewing::new(d50, Observer::Cie1931, Method::Integrate, listed, cache).unwrap()
    }

    /// The default grids as the sweep chose them: 4 nm, 2 nm for F11 and
    /// custom SPDs, and E308's 10 nm whatever the illuminant (E308 has no
    /// 2 nm tables, so F11 under E308 must not get the 2 nm grid).
    #[test]
    fn the_default_grid_follows_the_illuminant_and_the_method() {
        let f11 = Illuminant::Standard(StandardIlluminant::F11);
        let custom = Illuminant::Custom {
            wavelengths_nm: vec![380.0, 780.0],
            values: vec![1.0, 1.0],
        };
        for (illuminant, integrate) in [
            (Illuminant::Standard(StandardIlluminant::D50), 4.0),
            (Illuminant::Standard(StandardIlluminant::A), 4.0),
            (f11, 2.0),
            (custom, 2.0),
        ] {
            let name = illuminant.name();
            assert_eq!(
                default_color_grid(&illuminant, Method::Integrate),
                (380.0, 780.0, integrate),
                "{name}"
            );
            assert_eq!(
                default_color_grid(&illuminant, Method::AstmE308),
                (380.0, 780.0, 10.0),
                "{name}"
            );
        }
    }

    /// β = π·BRDF (MODEL.md §"Units") at every wavelength, and XYZ is the
    /// viewing's weights applied to β: gold at 45°/40° and 60°/30°/90°,
    /// every wavelength.
    #[test]
    fn a_colour_is_the_weights_applied_to_pi_times_the_brdf() {
        use crate::engine::Precision;
        use crate::model::{Light, Model, QuadratureLimits, Roughness, Surface};
        let db = Database::embedded();
        let table = db.get("au").unwrap();
        let cache = ViewingCache::new();
        let viewing = d50(&cache, None);
        let needed = viewing
            .evaluation(&cache, 1e-4, true, None, |_| Err::<SpectralTerms, ()>(()))
            .unwrap()
            .needed;
        let job = BrdfJob {
            surface: Surface {
                roughness: Roughness::isotropic(0.2).unwrap(),
                varnish: None,
                model: Model::Physical,
            },
            light: Light::Collimated,
            tolerance: 1e-4,
            limits: QuadratureLimits::default(),
            terms: Arc::new(SpectralTerms::new(
                &table.sample(&needed.evaluated).unwrap(),
                None,
            )),
            geometries: vec![
                Geometry::new(45.0, 40.0, 0.0).unwrap(),
                Geometry::new(60.0, 30.0, 90.0).unwrap(),
            ],
            precision: Precision::Exact,
        };
        let (fits, cancel) = (FitCache::new(), AtomicBool::new(false));
        let brdf = job.run(&fits, &cancel).unwrap().values;
        let (results, _) = colors(&job, &fits, &needed, true, &cancel).unwrap();
        // Each geometry's own row of the job's values (two different ones).
        let nl = needed.evaluated.len();
        assert_eq!(brdf.len(), 2 * nl);
        assert_ne!(brdf[..nl], brdf[nl..]);
        for (result, brdf) in results.iter().zip(brdf.chunks(nl)) {
            let beta = result.radiance_factor.as_ref().unwrap();
            assert_eq!(beta.len(), nl);
            assert!(brdf.iter().all(|&f| f > 0.0));
            for (&b, &f) in beta.iter().zip(brdf) {
                assert_eq!(b, PI * f);
            }
            let want = needed.weights.xyz(beta);
            for (got, want) in result.xyz.iter().zip(want) {
                assert!((got - want).abs() <= 1e-13 * want, "{got} vs {want}");
            }
        }
    }

    /// The cached terms are the metal's own, each varnish gets its own, and
    /// a second viewing equal by value finds what the first one cached.
    #[test]
    fn cached_terms_are_the_metals_and_keyed_by_value() {
        let db = Database::embedded();
        let table = db.get("al").unwrap();
        let cache = ViewingCache::new();
        let viewing = d50(&cache, None);
        let varnishes = [
            None,
            Some(VarnishIndex::Constant(1.5)),
            Some(VarnishIndex::Cauchy {
                a: 1.5,
                b_um2: 0.004,
            }),
        ];
        for varnish in varnishes {
            let make = |w: &[f64]| -> Result<SpectralTerms, ()> {
                let v = varnish.map(|index| Varnish::new(index).unwrap());
                Ok(SpectralTerms::new(&table.sample(w).unwrap(), v.as_ref()))
            };
            let metal = || Some(MetalKey { table, varnish });
            let first = viewing
                .evaluation(&cache, 1e-4, false, metal(), make)
                .unwrap();
            let twin = d50(&cache, None);
            assert!(Arc::ptr_eq(&twin.weights, &viewing.weights));
            let again = twin.evaluation(&cache, 1e-4, false, metal(), |_| Err(()));
            let again = again.expect("cached: nothing to make");
            assert!(Arc::ptr_eq(&first.needed, &again.needed));
            let (terms, cached) = (first.terms.unwrap(), again.terms.unwrap());
            assert!(Arc::ptr_eq(&terms, &cached), "{varnish:?}");
            let fresh = make(&first.needed.evaluated).unwrap();
            assert_eq!(terms.per_wavelength(), fresh.per_wavelength());
            assert_eq!(terms.varnish_kind(), fresh.varnish_kind());
            // The spectrum evaluates every wavelength; the job makes its terms.
            let all = viewing.evaluation(&cache, 1e-4, true, metal(), |_| Err(()));
            let all = all.unwrap();
            assert!(all.terms.is_none());
            assert_eq!(all.needed.evaluated, viewing.weights.wavelengths_nm);
        }
        // Weights, one needed set, three terms.
        assert_eq!(cache.len(), 5);
        // A tolerance not seen before gets its own needed set.
        let other = viewing.evaluation(&cache, 0.0123, false, None, |_| Err(()));
        assert!(other.unwrap().needed.evaluated.len() < viewing.weights.wavelengths_nm.len());
        assert_eq!(cache.len(), 6);
    }

    /// The wavelengths skipped at a tolerance t change no tristimulus value
    /// by more than t/10 of the white's (their weights' share, summed from
    /// the weights here), some are skipped at t = 1e-2, fewer at 1e-4, and
    /// a spectrum evaluates them all.
    #[test]
    fn the_skipped_wavelengths_weigh_at_most_a_tenth_of_the_tolerance() {
        let cache = ViewingCache::new();
        let viewing = d50(&cache, None);
        let w = &viewing.weights;
        let mut evaluated_at = Vec::new();
        for tolerance in [1e-2, 1e-4] {
            let e = viewing.evaluation(&cache, tolerance, false, None, |_| {
                Err::<SpectralTerms, ()>(())
            });
            let evaluated = e.unwrap().needed.evaluated.clone();
            for k in 0..3 {
                let total: f64 = w.weights.iter().map(|x| x[k].abs()).sum();
                let skipped: f64 = (w.wavelengths_nm.iter().zip(&w.weights))
                    .filter(|(l, _)| !evaluated.contains(l))
                    .map(|(_, x)| x[k].abs())
                    .sum();
                assert!(
                    skipped <= 0.1 * tolerance * total,
                    "{tolerance} {k}: {skipped}"
                );
            }
            evaluated_at.push(evaluated.len());
        }
        let all = w.wavelengths_nm.len();
        assert!(
            evaluated_at[0] < evaluated_at[1] && evaluated_at[1] < all,
            "{evaluated_at:?} of {all}"
        );
        let spectrum =
            viewing.evaluation(&cache, 1e-2, true, None, |_| Err::<SpectralTerms, ()>(()));
        assert_eq!(spectrum.unwrap().needed.evaluated.len(), all);
    }

    /// Two metals' terms on one needed set are kept side by side, and
    /// keeping a metal's terms again replaces them (two requests that missed
    /// the cache at once both make and keep them).
    #[test]
    fn each_metal_keeps_its_own_terms_and_a_second_keep_replaces() {
        let db = Database::embedded();
        let cache = ViewingCache::new();
        let viewing = d50(&cache, None);
        let key = viewing.key.clone().unwrap();
        let bare = |metal: &str| MetalKey {
            table: db.get(metal).unwrap(),
            varnish: None,
        };
        let terms_of = |metal: &str, w: &[f64]| {
            SpectralTerms::new(&db.get(metal).unwrap().sample(w).unwrap(), None)
        };
        let mut evaluated = Vec::new();
        for metal in ["al", "au"] {
            let e = viewing.evaluation(&cache, 1e-4, false, Some(bare(metal)), |w| {
                Ok::<_, ()>(terms_of(metal, w))
            });
            evaluated = e.unwrap().needed.evaluated.clone();
        }
        // Weights, one needed set, two metals' terms.
        assert_eq!(cache.len(), 4);
        for metal in ["al", "au"] {
            let again = viewing.evaluation(&cache, 1e-4, false, Some(bare(metal)), |_| Err(()));
            let terms = again.expect("cached").terms.unwrap();
            assert_eq!(
                terms.per_wavelength(),
                terms_of(metal, &evaluated).per_wavelength()
            );
        }
        let replacement = Arc::new(terms_of("au", &evaluated));
        cache.insert_terms(&key, 1e-4, &bare("au"), replacement.clone());
        assert_eq!(cache.len(), 4);
        let (_, held) = cache.needed_and_terms(&key, 1e-4, Some(&bare("au")));
        assert!(Arc::ptr_eq(&held.unwrap(), &replacement));
    }

    /// Listed wavelengths are keyed by their values, and the cache stays
    /// within its bound however many viewings pass through it.
    #[test]
    fn the_cache_is_keyed_by_wavelengths_and_bounded() {
        let cache = ViewingCache::new();
        assert!(cache.is_empty());
        let listed = vec![450.0, 550.0, 650.0];
        let a = d50(&cache, Some(listed.clone()));
        let b = d50(&cache, Some(listed));
        assert!(Arc::ptr_eq(&a.weights, &b.weights));
        let c = d50(&cache, Some(vec![450.0, 550.0, 660.0]));
        assert!(!Arc::ptr_eq(&a.weights, &c.weights));
        for i in 0..3 * VIEWING_CACHE_ENTRIES {
            let v = d50(&cache, Some(vec![380.0, 400.0 + 0.25 * i as f64]));
            v.evaluation(&cache, 1e-4, false, None, |_| Err(()))
                .unwrap();
            assert!(cache.len() <= VIEWING_CACHE_ENTRIES);
        }
        assert!(!cache.is_empty());
    }
}

//! Evaluation of a whole request: geometries × wavelengths, with the plan
//! that says what was computed and what skipped.
//!
//! Synchronous and pure apart from the rayon pool; the HTTP shell runs it on
//! a blocking thread. Per-wavelength terms are prepared once per request
//! ([`SpectralTerms`]), the geometry terms once per geometry. A request's
//! strategy (private `Strategy`) and its [`Executor`] are chosen once per
//! request ([`BrdfJob::run`]).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::Serialize;

use crate::model::brdf::VarnishKind;
use crate::model::fast::{self, FastScene};
use crate::model::fresnel::accumulate_fresnel_batch;
use crate::model::geometry::{BlockPairs, PairSource};
use crate::model::light::{evaluate_until, lobe_width_deg};
use crate::model::overlay::NamedOverprint;
use crate::model::{batch, Model};
use crate::model::{Geometry, Light, LightReport, QuadratureLimits, SpectralTerms, Surface};
use crate::parallel::Executor;

mod fit_cache;
pub use fit_cache::{FitCache, FIT_CACHE_ENTRIES};

/// Everything needed to evaluate one BRDF request.
#[derive(Debug, Clone)]
pub struct BrdfJob {
    /// Roughness, varnish, model variant.
    pub surface: Surface,
    /// The light source.
    pub light: Light,
    /// Relative tolerance of integrals.
    pub tolerance: f64,
    /// Quadrature budget per geometry.
    pub limits: QuadratureLimits,
    /// Per-wavelength indices (shared: colour requests on a cached viewing
    /// reuse one).
    pub terms: Arc<SpectralTerms>,
    /// The geometries, in response order.
    pub geometries: Vec<Geometry>,
    /// The precision asked for.
    pub precision: Precision,
}

/// `precision` of a request: the f64 reference path, or the f32 lanes of
/// [`crate::model::fast`] within [`fast::REL_ERROR`] of it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// f64 throughout (the default).
    #[default]
    Exact,
    /// Certified f32 lanes, where they apply.
    Fast,
}

/// The light of a plan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightKind {
    /// Parallel rays.
    #[default]
    Collimated,
    /// The paper's extended source.
    Extended,
    /// A point source over a disc.
    Point,
}

/// The roughness of a plan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RoughnessKind {
    /// m∥ = m⊥: the anisotropy terms are skipped.
    #[default]
    Isotropic,
    /// Brushed.
    Anisotropic,
}

/// How the geometries were evaluated, in a plan.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Evaluation {
    /// Blocks of geometries vectorised together (the batch and fast paths).
    Batch,
    /// Each geometry's spectrum vectorised over wavelengths.
    #[default]
    PerGeometry,
}

/// The type the values of a `precision: "fast"` answer are written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ValueType {
    /// f32: the promise survives the rounding.
    Float32,
    /// f64: the largest value is outside the range where f32 keeps the
    /// promise ([`fast::float32_keeps_promise`]).
    Float64,
}

/// How `precision: "fast"` went, in the plan.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct FastPlan {
    /// The promise: relative error against `exact`, or relative to the
    /// request's largest value for values below `negligible` of it.
    pub rel_error_bound: f64,
    /// See `rel_error_bound`.
    pub negligible: f64,
    /// Geometries whose f32 bound was too loose and whose values were
    /// recomputed exactly.
    pub recomputed_geometries: usize,
    /// Wavelengths whose F had no Chebyshev fit within its bound (nearly
    /// lossless interfaces) and was evaluated exactly.
    pub exact_wavelengths: usize,
    /// The highest degree of the per-wavelength Chebyshev series of F.
    pub fresnel_series_degree: usize,
}

impl FastPlan {
    /// The plan of `scene` after it recomputed `recomputed` geometries.
    pub fn of(scene: &FastScene, recomputed: usize) -> Self {
        FastPlan {
            rel_error_bound: fast::REL_ERROR,
            negligible: fast::NEGLIGIBLE,
            recomputed_geometries: recomputed,
            exact_wavelengths: scene.exact_wavelengths(),
            fresnel_series_degree: scene.max_degree(),
        }
    }
}

/// The absorbing layers, in the plan.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LayersPlan {
    /// How many layers.
    pub count: usize,
    /// The smallest and largest summed optical depth over the wavelengths
    /// evaluated.
    pub optical_depth_range: [f64; 2],
}

/// The print, in the plan.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct PrintPlan {
    /// Every overprint of non-zero area with its Demichel area fraction
    /// (they sum to 1); the mixture is evaluated ink by ink, in as many
    /// steps as inks, which gives the same sum.
    pub overprints: Vec<NamedOverprint>,
}

impl LayersPlan {
    /// The layers of `terms`, if any.
    pub fn of(terms: &SpectralTerms) -> Option<Self> {
        let overlay = terms.overlay()?;
        Some(LayersPlan {
            count: overlay.layer_count(),
            optical_depth_range: overlay.optical_depth_range()?,
        })
    }
}

impl PrintPlan {
    /// The print of `terms`, if any.
    pub fn of(terms: &SpectralTerms) -> Option<Self> {
        terms
            .overlay()
            .filter(|o| !o.overprints().is_empty())
            .map(|o| PrintPlan {
                overprints: o.overprints().to_vec(),
            })
    }
}

/// What was done, reported in the response's `plan`.
#[derive(Debug, Clone, Default, Serialize, PartialEq)]
pub struct Plan {
    /// `physical` or `paper`.
    pub model: Model,
    /// `collimated`, `extended` or `point`.
    pub light: LightKind,
    /// Geometries evaluated.
    pub geometries: usize,
    /// Wavelengths per geometry.
    pub wavelengths: usize,
    /// `isotropic` (anisotropy terms skipped) or `anisotropic`.
    pub roughness: RoughnessKind,
    /// `none` (no varnish terms), `constant` (refraction once per geometry)
    /// or `dispersive` (refraction, D, G per wavelength).
    pub varnish: VarnishKind,
    /// Relative tolerance of the integrals.
    pub tolerance: f64,
    /// Geometries evaluated as collimated light.
    pub collimated_geometries: usize,
    /// Geometries whose integral was skipped because the source's spread
    /// was negligible (see `skip_rule`).
    pub skipped_integrals: usize,
    /// Geometries integrated by adaptive Gauss–Kronrod quadrature.
    pub integrated_geometries: usize,
    /// Integrand evaluations (each: one lobe + F per wavelength) in total.
    pub quadrature_points: usize,
    /// Geometries whose Fresnel factors at every wavelength were those of an
    /// earlier geometry with the same facet incidence ψ′ (to the bit), and
    /// reused instead of recomputed (collimated light at more than 4
    /// wavelengths: see [`SpectralTerms::accumulate_sharing_fresnel`]).
    pub fresnel_shared_geometries: usize,
    /// Largest estimated relative error of any integral.
    pub max_estimated_rel_error: f64,
    /// False if any integral hit the quadrature budget before the tolerance.
    pub converged: bool,
    /// Narrowest lobe width 2·m_min in degrees, against which spreads are judged.
    pub lobe_width_deg: f64,
    /// The rule that decides skipping, in words.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub skip_rule: Option<&'static str>,
    /// How the geometries were evaluated.
    pub evaluation: Evaluation,
    /// `exact` or `fast`: what was used (see `precision_note` when they
    /// differ from the request).
    pub precision: Precision,
    /// Why `fast` was asked for and `exact` used.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub precision_note: Option<&'static str>,
    /// For `precision: "fast"`, the type the values are written in.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub value_type: Option<ValueType>,
    /// Details of the fast path, when it ran.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fast: Option<FastPlan>,
    /// The absorbing layers under the varnish, when the scene has some.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layers: Option<LayersPlan>,
    /// The print's overprints of non-zero area, when the scene has a print.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub print: Option<PrintPlan>,
    /// Time spent computing, ms.
    pub compute_ms: f64,
}

/// The values, row-major: geometry i, wavelength j at `i * wavelengths + j`.
#[derive(Debug, Clone)]
pub struct BrdfOutput {
    /// BRDF values, sr⁻¹.
    pub values: Vec<f64>,
    /// What was done.
    pub plan: Plan,
}

/// The computation was cancelled (request timeout).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;

/// Geometries of a running [`BrdfJob`] evaluated so far, for a job's
/// progress: written by the blocks as they end, read by anyone.
#[derive(Debug, Default)]
pub struct Progress {
    done: std::sync::atomic::AtomicUsize,
}

impl Progress {
    /// Geometries evaluated so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }

    fn add(&self, geometries: usize) {
        self.done.fetch_add(geometries, Ordering::Relaxed);
    }
}

/// How a request's geometries are evaluated: chosen once, by
/// [`BrdfJob::strategy`].
#[derive(Debug)]
enum Strategy {
    /// `precision: "fast"`: the certified f32 lanes over blocks of
    /// geometries ([`FastScene::evaluate`]).
    Fast(Box<FastScene>),
    /// Collimated light at up to [`BATCH_MAX_WAVELENGTHS`] wavelengths, or
    /// at any number under a dispersive varnish (whose lobes differ per
    /// wavelength, so that there is nothing to share across wavelengths):
    /// blocks of geometries through the vectorised f64 lobe
    /// ([`batch::lobes`]), one wavelength at a time.
    Batch,
    /// Collimated light at more wavelengths under no or a constant varnish,
    /// from [`SHARING_MIN_GEOMETRIES`] geometries: each geometry's spectrum
    /// vectorised over wavelengths, with F computed once per facet incidence
    /// of a block and reused by the geometries that repeat it
    /// ([`SpectralTerms::accumulate_sharing_fresnel`]; the same values to
    /// the bit).
    SharedFresnel,
    /// Each geometry on its own: the light integrals of extended and point
    /// sources, and the collimated jobs too small to share F.
    PerGeometry,
}

impl Strategy {
    /// Its name, for the logs.
    fn name(&self) -> &'static str {
        match self {
            Strategy::Fast(_) => "fast",
            Strategy::Batch => "batch",
            Strategy::SharedFresnel => "shared_fresnel",
            Strategy::PerGeometry => "per_geometry",
        }
    }
}

/// Up to this many wavelengths, collimated requests go through the batch
/// path (vectorised over geometries) rather than the per-geometry one
/// (vectorised over wavelengths).
const BATCH_MAX_WAVELENGTHS: usize = 4;
/// Geometries per block of the batch path.
const BATCH_GEOMETRIES: usize = 512;
/// Collimated jobs of at most this many samples (geometries × wavelengths,
/// ≈ 50 µs) run on the calling thread.
const SEQUENTIAL_MAX_SAMPLES: usize = 8192;
/// From this many geometries, collimated light at more than
/// [`BATCH_MAX_WAVELENGTHS`] wavelengths shares F between equal facet
/// incidences (fewer rarely repeat one, and a one-geometry colour request
/// would only pay for the lookup).
const SHARING_MIN_GEOMETRIES: usize = 16;
/// Geometries per block that share F: a block of a scan holds a few rows of
/// incidences, whose ψ′ repeat along every ψ + θ.
const SHARING_GEOMETRIES: usize = 4096;
/// Below this many geometries `"fast"` runs the exact path: fitting F costs
/// about as much per wavelength as ~2000 exact evaluations (BENCHMARKS.md),
/// which fewer geometries do not earn back.
pub const FAST_MIN_GEOMETRIES: usize = 4096;
/// The same once every wavelength's fit is cached from an earlier request:
/// the lanes then cost a third of the exact batch path per sample, and one
/// block of them earns back the scene's setup.
pub const FAST_MIN_GEOMETRIES_CACHED: usize = fast::BLOCK;

const SKIP_RULE: &str = "an integral is replaced by the central ray when the source's angular spread is below a quarter of the lobe width 2·m_min and the BRDF at the source's edges agrees with the central ray to half the tolerance at every wavelength";

/// What the light integrals of a set of geometries did, summed for the plan
/// ([`Tally::EMPTY`] for none: converged).
#[derive(Debug, Clone, Copy)]
struct Tally {
    collimated: usize,
    skipped: usize,
    integrated: usize,
    points: usize,
    max_error: f64,
    converged: bool,
}

impl Tally {
    const EMPTY: Tally = Tally {
        collimated: 0,
        skipped: 0,
        integrated: 0,
        points: 0,
        max_error: 0.0,
        converged: true,
    };

    fn of(report: &LightReport) -> Self {
        let mut t = Tally {
            points: report.evaluations(),
            ..Tally::EMPTY
        };
        match report {
            LightReport::Collimated => t.collimated = 1,
            LightReport::Skipped { .. } => t.skipped = 1,
            LightReport::Integrated(r) => {
                t.integrated = 1;
                t.max_error = r.estimated_rel_error;
                t.converged = r.converged;
            }
        }
        t
    }

    fn add(self, o: Tally) -> Tally {
        Tally {
            collimated: self.collimated + o.collimated,
            skipped: self.skipped + o.skipped,
            integrated: self.integrated + o.integrated,
            points: self.points + o.points,
            max_error: self.max_error.max(o.max_error),
            converged: self.converged && o.converged,
        }
    }
}

impl BrdfJob {
    /// The static part of the plan.
    fn plan(&self) -> Plan {
        Plan {
            model: self.surface.model,
            light: match self.light {
                Light::Collimated => LightKind::Collimated,
                Light::Extended(_) => LightKind::Extended,
                Light::Point(_) => LightKind::Point,
            },
            geometries: self.geometries.len(),
            wavelengths: self.terms.len(),
            roughness: if self.surface.roughness.is_isotropic() {
                RoughnessKind::Isotropic
            } else {
                RoughnessKind::Anisotropic
            },
            varnish: self.terms.varnish_kind(),
            tolerance: self.tolerance,
            converged: true,
            lobe_width_deg: lobe_width_deg(&self.surface.roughness),
            skip_rule: (!matches!(self.light, Light::Collimated)).then_some(SKIP_RULE),
            layers: LayersPlan::of(&self.terms),
            print: PrintPlan::of(&self.terms),
            ..Plan::default()
        }
    }

    /// Where the job runs: on the calling thread when it is too small to
    /// share (handing it to the pool costs two thread wake-ups, tens of µs,
    /// most of a one-geometry colour request), across the pool otherwise.
    fn executor(&self) -> Executor {
        let small = match self.light {
            Light::Collimated => self.geometries.len() * self.terms.len() <= SEQUENTIAL_MAX_SAMPLES,
            _ => self.geometries.len() == 1,
        };
        if small {
            Executor::Sequential
        } else {
            Executor::Pool
        }
    }

    /// The request's strategy (the fast path's fits from `fits`); when
    /// `fast` was asked for and does not apply, the reason goes into
    /// `plan.precision_note`.
    fn strategy(&self, fits: &FitCache, plan: &mut Plan) -> Strategy {
        let collimated = matches!(self.light, Light::Collimated);
        if self.precision == Precision::Fast {
            match self.fast_scene(fits) {
                Ok(scene) => return Strategy::Fast(Box::new(scene)),
                Err(note) => plan.precision_note = Some(note),
            }
        }
        let dispersive = self.terms.is_dispersive();
        if collimated && (self.terms.len() <= BATCH_MAX_WAVELENGTHS || dispersive) {
            Strategy::Batch
        } else if collimated && self.geometries.len() >= SHARING_MIN_GEOMETRIES {
            Strategy::SharedFresnel
        } else {
            Strategy::PerGeometry
        }
    }

    /// The fast path's scene — collimated light (any varnish) and enough
    /// geometries: 4096, or 512 when every wavelength's fit of F is in
    /// `fits` — or why it does not apply.
    fn fast_scene(&self, fits: &FitCache) -> Result<FastScene, &'static str> {
        if !matches!(self.light, Light::Collimated) {
            return Err("the fast path covers collimated light; extended and point sources are integrated exactly");
        }
        let (n_v, indices) = self.terms.per_wavelength();
        let cached = fits.cached_fits(&indices);
        match cached {
            None if self.geometries.len() < FAST_MIN_GEOMETRIES => {
                return Err("below 4096 geometries the exact path is as fast (fitting F per wavelength does not pay off; from 512 once these wavelengths' fits are cached by an earlier request)");
            }
            Some(_) if self.geometries.len() < FAST_MIN_GEOMETRIES_CACHED => {
                return Err("below 512 geometries the exact path is as fast (the fast scene's setup does not pay off)");
            }
            _ => {}
        }
        let fits = cached.unwrap_or_else(|| fits.fits_of(&indices));
        Ok(FastScene::with_varnish(
            &self.surface.roughness,
            self.surface.model,
            n_v,
            &indices,
            fits,
        )
        .with_overlay(self.terms.overlay().cloned()))
    }

    /// [`Strategy::Batch`].
    fn run_batch(
        &self,
        executor: Executor,
        cancel: &AtomicBool,
        progress: &Progress,
        values: &mut [f64],
    ) {
        let nl = self.terms.len();
        let dispersive = self.terms.is_dispersive();
        let (n_v, indices) = self.terms.per_wavelength();
        executor.map_blocks(
            &self.geometries,
            BATCH_GEOMETRIES,
            values,
            nl,
            <(BlockPairs, Vec<f64>)>::default,
            |(block_pairs, column), _, geometries, block| {
                if cancel.load(Ordering::Relaxed) {
                    return;
                }
                let pairs = Geometry::pairs(geometries, block_pairs);
                let lobes_at = |j: usize| {
                    batch::lobes(pairs, &self.surface.roughness, self.surface.model, n_v[j])
                };
                let shared = (!dispersive).then(|| lobes_at(0));
                for (j, index) in indices.iter().enumerate() {
                    let own;
                    let lobes = match &shared {
                        Some(lobes) => lobes,
                        None => {
                            own = lobes_at(j);
                            &own
                        }
                    };
                    column.clear();
                    column.resize(pairs.len(), 0.0);
                    accumulate_fresnel_batch(&lobes.cos_chi, *index, &lobes.scale, column);
                    for (i, v) in column.iter().enumerate() {
                        block[i * nl + j] = *v;
                    }
                }
                if let Some(overlay) = self.terms.overlay() {
                    for (pair, row) in pairs.iter().zip(block.chunks_mut(nl)) {
                        overlay.apply_row(pair, row);
                    }
                }
                progress.add(geometries.len());
            },
        );
    }

    /// [`Strategy::SharedFresnel`]; returns how many geometries reused F.
    fn run_shared_fresnel(
        &self,
        executor: Executor,
        cancel: &AtomicBool,
        progress: &Progress,
        values: &mut [f64],
    ) -> usize {
        let counts = executor.map_blocks(
            &self.geometries,
            SHARING_GEOMETRIES,
            values,
            self.terms.len(),
            || (),
            |_, _, geometries, out| {
                if cancel.load(Ordering::Relaxed) {
                    return 0;
                }
                let pairs = geometries.iter().map(Geometry::pair);
                let shared = self.terms.accumulate_sharing_fresnel(
                    pairs,
                    &self.surface.roughness,
                    self.surface.model,
                    out,
                );
                progress.add(geometries.len());
                shared
            },
        );
        counts.iter().sum()
    }

    /// [`Strategy::PerGeometry`]: each geometry's light, integrated or not.
    fn run_per_geometry(
        &self,
        executor: Executor,
        cancel: &AtomicBool,
        progress: &Progress,
        values: &mut [f64],
    ) -> Tally {
        let tallies = executor.map_blocks(
            &self.geometries,
            1,
            values,
            self.terms.len(),
            || (),
            |_, _, geometry, row| {
                if cancel.load(Ordering::Relaxed) {
                    return Tally::EMPTY;
                }
                let report = evaluate_until(
                    &self.light,
                    &geometry[0],
                    &self.surface,
                    &self.terms,
                    self.tolerance,
                    &self.limits,
                    cancel,
                    row,
                );
                progress.add(1);
                Tally::of(&report)
            },
        );
        tallies.into_iter().fold(Tally::EMPTY, Tally::add)
    }

    /// Evaluates every geometry, the strategy and the executor chosen once,
    /// the fast path's fits of F taken from and added to `fits`; returns
    /// `Err(Cancelled)` as soon as `cancel` is set.
    pub fn run(&self, fits: &FitCache, cancel: &AtomicBool) -> Result<BrdfOutput, Cancelled> {
        self.run_tracked(fits, cancel, &Progress::default())
    }

    /// [`BrdfJob::run`], counting the geometries done in `progress` (block
    /// by block; the fast path all at once).
    pub fn run_tracked(
        &self,
        fits: &FitCache,
        cancel: &AtomicBool,
        progress: &Progress,
    ) -> Result<BrdfOutput, Cancelled> {
        let started = std::time::Instant::now();
        let (n, nl) = (self.geometries.len(), self.terms.len());
        let mut values = vec![0.0; n * nl];
        let mut plan = self.plan();
        if nl == 0 || n == 0 {
            // Nothing to evaluate (e.g. a colour request whose wavelengths
            // all carry no weight).
            return Ok(BrdfOutput { values, plan });
        }
        let strategy = self.strategy(fits, &mut plan);
        let executor = self.executor();
        tracing::debug!(
            strategy = strategy.name(),
            ?executor,
            geometries = n,
            wavelengths = nl,
            "brdf job"
        );
        match &strategy {
            Strategy::Fast(scene) => {
                let recomputed = scene
                    .evaluate(executor, &self.geometries, &mut values, cancel)
                    .ok_or(Cancelled)?;
                progress.add(n);
                plan.evaluation = Evaluation::Batch;
                plan.precision = Precision::Fast;
                plan.fast = Some(FastPlan::of(scene, recomputed));
            }
            Strategy::Batch => {
                self.run_batch(executor, cancel, progress, &mut values);
                plan.evaluation = Evaluation::Batch;
            }
            Strategy::SharedFresnel => {
                plan.fresnel_shared_geometries =
                    self.run_shared_fresnel(executor, cancel, progress, &mut values);
            }
            Strategy::PerGeometry => {
                let t = self.run_per_geometry(executor, cancel, progress, &mut values);
                plan.collimated_geometries = t.collimated;
                plan.skipped_integrals = t.skipped;
                plan.integrated_geometries = t.integrated;
                plan.quadrature_points = t.points;
                plan.max_estimated_rel_error = t.max_error;
                plan.converged = t.converged;
            }
        }
        if cancel.load(Ordering::Relaxed) {
            return Err(Cancelled);
        }
        if !matches!(strategy, Strategy::PerGeometry) {
            plan.collimated_geometries = n;
            plan.quadrature_points = n;
        }
        if self.precision == Precision::Fast {
            plan.value_type = Some(if fast::float32_keeps_promise(executor.max(&values)) {
                ValueType::Float32
            } else {
                ValueType::Float64
            });
        }
        plan.compute_ms = started.elapsed().as_secs_f64() * 1e3;
        debug_assert!(values.iter().all(|v| v.is_finite() && *v >= 0.0));
        Ok(BrdfOutput { values, plan })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A job of `count` in-plane geometries on a metal-like index at two
    /// wavelengths.
    fn job(count: usize, precision: Precision) -> BrdfJob {
        use crate::model::{IndexSamples, Model, Roughness};
        let samples = IndexSamples::new(
            vec![450.0, 650.0],
            vec![0.3137, 0.2719],
            vec![2.7137, 3.1337],
        )
        .unwrap();
        BrdfJob {
            surface: Surface {
                roughness: Roughness::anisotropic(0.15, 0.25, 30.0).unwrap(),
                varnish: None,
                model: Model::Physical,
            },
            light: Light::Collimated,
            tolerance: 1e-4,
            limits: QuadratureLimits::default(),
            terms: Arc::new(SpectralTerms::new(&samples, None)),
            geometries: (0..count)
                .map(|i| {
                    let (psi, theta) = ((i % 30) as f64 * 3.0, (i / 30 % 30) as f64 * 3.0);
                    Geometry::new(psi, theta, if i % 2 == 0 { 0.0 } else { 90.0 }).unwrap()
                })
                .collect(),
            precision,
        }
    }

    /// Six wavelengths of a metal-like index: more than the batch path's
    /// four, so collimated jobs go per geometry (or share F).
    fn six_wavelengths() -> crate::model::IndexSamples {
        crate::model::IndexSamples::new(
            vec![400.0, 500.0, 600.0, 700.0, 800.0, 900.0],
            vec![0.4, 0.5, 0.6, 0.7, 0.8, 0.9],
            vec![4.0, 4.5, 5.0, 5.5, 6.0, 6.5],
        )
        .unwrap()
    }

    /// Every strategy counts each geometry once in the progress: batch
    /// (two wavelengths), shared F and per geometry (six), fast.
    #[test]
    fn progress_counts_every_geometry_once() {
        let mut jobs = vec![job(700, Precision::Exact), job(5000, Precision::Fast)];
        for count in [20, 40_000] {
            let mut six = job(count, Precision::Exact);
            six.terms = Arc::new(SpectralTerms::new(&six_wavelengths(), None));
            jobs.push(six);
        }
        for job in jobs {
            let progress = Progress::default();
            let output = job
                .run_tracked(&FitCache::new(), &AtomicBool::new(false), &progress)
                .unwrap();
            assert_eq!(progress.done(), job.geometries.len(), "{:?}", output.plan);
        }
    }

    /// `job`'s values by [`SpectralTerms::accumulate`], one geometry at a
    /// time: the reference the vectorised paths are held to.
    fn per_geometry_values(job: &BrdfJob) -> Vec<f64> {
        let nl = job.terms.len();
        let mut values = vec![0.0; job.geometries.len() * nl];
        for (g, row) in job.geometries.iter().zip(values.chunks_mut(nl)) {
            let pair = g.pair();
            job.terms
                .accumulate(&pair, &job.surface.roughness, job.surface.model, 1.0, row);
        }
        values
    }

    /// Sharing F between equal ψ′ gives the per-geometry path's values to
    /// the bit, below and above the sequential limit, bare and varnished.
    #[test]
    fn shared_fresnel_equals_the_per_geometry_path_to_the_bit() {
        use crate::model::{Varnish, VarnishIndex};
        let samples = six_wavelengths();
        for varnish in [None, Some(1.5)] {
            // Both below and above the sequential limit (8192 samples).
            for count in [SHARING_MIN_GEOMETRIES - 1, 900, 9000] {
                let mut job = job(count, Precision::Exact);
                job.surface.varnish =
                    varnish.map(|n_v| Varnish::new(VarnishIndex::Constant(n_v)).unwrap());
                job.terms = Arc::new(SpectralTerms::new(&samples, job.surface.varnish.as_ref()));
                let out = job.run(&FitCache::new(), &AtomicBool::new(false)).unwrap();
                assert_eq!(out.plan.evaluation, Evaluation::PerGeometry);
                assert_eq!(out.plan.collimated_geometries, count);
                if count < SHARING_MIN_GEOMETRIES {
                    assert_eq!(out.plan.fresnel_shared_geometries, 0);
                } else if varnish.is_none() {
                    // Bare metal repeats ψ′ along every ψ + θ of the scan.
                    // (Refraction breaks that: under the varnish the first
                    // geometries of a block repeat too few for sharing to
                    // pay, and it stops; the values are the same either way.)
                    assert!(
                        out.plan.fresnel_shared_geometries > count / 4,
                        "{varnish:?} {count}: {}",
                        out.plan.fresnel_shared_geometries
                    );
                }
                let want = per_geometry_values(&job);
                for (i, (a, b)) in out.values.iter().zip(&want).enumerate() {
                    assert_eq!(
                        a.to_bits(),
                        b.to_bits(),
                        "{varnish:?} value {i}: {a:e} vs {b:e}"
                    );
                }
            }
        }
    }

    /// Under a dispersive varnish the batch path (lobes vectorised over the
    /// geometries, per wavelength) gives the per-geometry path's values.
    #[test]
    fn dispersive_batch_equals_the_per_geometry_path() {
        use crate::model::{Varnish, VarnishIndex};
        let mut job = job(700, Precision::Exact);
        job.surface.varnish = Some(
            Varnish::new(VarnishIndex::Cauchy {
                a: 1.5,
                b_um2: 0.01,
            })
            .unwrap(),
        );
        job.terms = Arc::new(SpectralTerms::new(
            &six_wavelengths(),
            job.surface.varnish.as_ref(),
        ));
        let out = job.run(&FitCache::new(), &AtomicBool::new(false)).unwrap();
        assert_eq!(out.plan.evaluation, Evaluation::Batch);
        assert_eq!(out.plan.varnish, VarnishKind::Dispersive);
        let want = per_geometry_values(&job);
        for (i, (&a, &b)) in out.values.iter().zip(&want).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs(),
                "value {i}: {a:e} vs {b:e}"
            );
        }
    }

    #[test]
    fn fast_runs_from_512_geometries_once_the_fits_are_cached() {
        let (fits, cancel) = (FitCache::new(), AtomicBool::new(false));
        let exact = job(600, Precision::Exact).run(&fits, &cancel).unwrap();
        let fast_job = job(600, Precision::Fast);
        let (_, indices) = fast_job.terms.per_wavelength();
        assert!(fits.cached_fits(&indices).is_none());
        // Not cached: 600 geometries do not pay for fitting F.
        let first = fast_job.run(&fits, &cancel).unwrap();
        assert_eq!(first.plan.precision, Precision::Exact);
        assert!(first.plan.precision_note.unwrap().contains("4096"));
        fits.fits_of(&indices);
        // Cached: the lanes run, on the calling thread (1200 samples).
        let second = fast_job.run(&fits, &cancel).unwrap();
        assert_eq!(
            second.plan.precision,
            Precision::Fast,
            "{:?}",
            second.plan.precision_note
        );
        let largest = exact.values.iter().copied().fold(0.0, f64::max);
        for (&f, &e) in second.values.iter().zip(&exact.values) {
            let scale = if e >= fast::NEGLIGIBLE * largest {
                e
            } else {
                largest
            };
            assert!(
                (f - e).abs() <= fast::REL_ERROR * scale,
                "fast {f:e}, exact {e:e}"
            );
        }
        // Below one block, even cached fits do not pay.
        let small = job(100, Precision::Fast).run(&fits, &cancel).unwrap();
        assert_eq!(small.plan.precision, Precision::Exact);
        assert!(small.plan.precision_note.unwrap().contains("512"));
        // Another cache holds none of them.
        let other = fast_job.run(&FitCache::new(), &cancel).unwrap();
        assert_eq!(other.plan.precision, Precision::Exact);
    }
}

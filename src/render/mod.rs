//! A physically computed, noise-free picture of the varnished metal on an
//! object (openapi/glint.yaml §"POST /v1/render"). Pure: no I/O, no async.
//!
//! Each pixel's stratified samples are rays of the [`camera`] that meet the
//! [`object`]; at each hit and for each light, the surface's tangent frame is
//! turned into the model's ([`frame`]), so that the pixel is one evaluation
//! of the model at (ψ, θ, φ, σ), its spectrum integrated with the light's
//! illuminant and the observer into XYZ:
//!
//! XYZ = Σ_lights E · cos ψ · Σ_λ w_λ π f(ψ, θ, φ, σ; λ),
//!
//! E the light's irradiance normal to it (a point light's intensity over
//! the squared distance) and w the tristimulus weights of /v1/color, scaled
//! so that a white Lambertian surface facing a light of irradiance 1 has
//! Y = 100. Samples that share a geometry to the bit share one evaluation:
//! an orthographic plate under a directional light is one.

pub mod ambient;
pub mod camera;
pub mod frame;
pub mod object;
pub mod tone;
pub mod vector;

use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use foldhash::HashMap;
use rayon::prelude::*;

use crate::color::tristimulus::TristimulusWeights;
use crate::engine::{
    FastPlan, FitCache, Precision, FAST_MIN_GEOMETRIES, FAST_MIN_GEOMETRIES_CACHED,
};
use crate::model::fast::FastScene;
use crate::model::geometry::Pair;
use crate::model::light::evaluate_until;
use crate::model::{
    ExtendedMethod, ExtendedSource, Geometry, Light, QuadratureLimits, Roughness, SpectralTerms,
    Surface, Weighting,
};
use crate::parallel::Executor;
use ambient::{Ambient, AmbientPlan, AmbientTable};
use camera::Camera;
use frame::{frame_angles, model_angles, ModelAngles};
use object::Object;
use vector::{dot, normalize, scale, sub, V3};

/// A light of the scene.
#[derive(Debug, Clone)]
pub struct RenderLight {
    /// Where it is and how strong.
    pub kind: LightKind,
    /// Its illuminant's tristimulus weights on the render's wavelengths
    /// (white Y = 100).
    pub weights: Arc<TristimulusWeights>,
}

/// Where a light is and how strong it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightKind {
    /// A distant light.
    Directional {
        /// Unit vector towards the light.
        direction: V3,
        /// Irradiance on a surface facing it.
        irradiance: f64,
        /// Angular diameter, degrees (0: collimated). A disc is integrated
        /// as the model's extended source over ψ ± δ/2 and the azimuths
        /// Φ ± asin(sin(δ/2)/sin ψ) it subtends, uniformly weighted, by the
        /// `exact` rule.
        angular_diameter_deg: f64,
    },
    /// A point light, collimated at each point it lights.
    Point {
        /// Its position.
        position: V3,
        /// Its intensity: irradiance I/d² at distance d, facing it.
        intensity: f64,
    },
}

/// An artwork's coverage maps: one greyscale image per ink, mapped onto
/// the object's surface coordinates ([`Object::surface_uv`]: a plate across
/// its width and height, a can around its circumference and along its
/// height). As on a printing plate's separation, black is the ink's full
/// coverage and white none: c = 1 − level/max.
#[derive(Debug, Clone, PartialEq)]
pub struct Artwork {
    /// Each mapped ink's position in the print, with its map.
    pub maps: Vec<(usize, CoverageMap)>,
}

/// One ink's coverage map.
#[derive(Debug, Clone, PartialEq)]
pub struct CoverageMap {
    /// Texels across.
    pub width: usize,
    /// Texels down; row 0 is the top (v = 1).
    pub height: usize,
    /// Grey levels, row-major.
    pub levels: Vec<u16>,
    /// The white level: 255 or 65535.
    pub max: u16,
}

impl CoverageMap {
    /// The level of the texel under (u, v) ∈ [0, 1]² (nearest texel, so
    /// that equal coverages stay equal and their evaluations are shared).
    pub fn level_at(&self, [u, v]: [f64; 2]) -> u16 {
        let x = ((u * self.width as f64) as usize).min(self.width - 1);
        let y = (((1.0 - v) * self.height as f64) as usize).min(self.height - 1);
        self.levels[y * self.width + x]
    }

    /// The coverage of `level`.
    pub fn coverage(&self, level: u16) -> f64 {
        1.0 - level as f64 / self.max as f64
    }
}

/// A render: what to draw and how to evaluate it.
#[derive(Debug, Clone)]
pub struct RenderJob {
    /// The object.
    pub object: Object,
    /// The camera.
    pub camera: Camera,
    /// The surface; its roughness's stroke azimuth is replaced, per pixel,
    /// by the strokes' azimuth in the model's frame.
    pub surface: Surface,
    /// The strokes' azimuth in the surface's tangent frame, degrees from T
    /// towards N × T.
    pub stroke_azimuth_deg: f64,
    /// The spectral terms on the render's wavelengths (layers and print
    /// included).
    pub terms: Arc<SpectralTerms>,
    /// The lights, at least one.
    pub lights: Vec<RenderLight>,
    /// A uniform sky over the scene, if any.
    pub ambient: Option<Ambient>,
    /// Relative tolerance of the extended lights' integrals.
    pub tolerance: f64,
    /// Their quadrature budget.
    pub limits: QuadratureLimits,
    /// Also write the geometry of the first light at each pixel centre.
    pub geometry_aov: bool,
    /// Coverage maps of the print's inks, if any (`terms` then has the
    /// print's overlay, whose coverages the maps replace pixel by pixel).
    pub artwork: Option<Artwork>,
    /// The precision the scene asked for: `fast` evaluates the collimated
    /// lights' geometries through the fast path ([`RenderJob::run`]).
    pub precision: Precision,
}

/// What a render did, for its plan.
#[derive(Debug, Clone, Default, serde::Serialize, PartialEq)]
pub struct RenderPlan {
    /// width × height.
    pub pixels: usize,
    /// Samples per pixel.
    pub samples_per_pixel: usize,
    /// Samples that met the object.
    pub hits: usize,
    /// (sample, light) pairs that were lit and seen: each needs the model
    /// at one geometry.
    pub lit_samples: usize,
    /// Distinct geometries evaluated.
    pub evaluations: usize,
    /// `lit_samples − evaluations`: pairs that reused an evaluation of the
    /// same geometry to the bit.
    pub shared_geometries: usize,
    /// Wavelengths per evaluation.
    pub wavelengths: usize,
    /// With an artwork: the combinations of its inks' coverages the picture
    /// holds, each an overlay of its own (distinct unless more than 4096, when
    /// those of past tiles are forgotten and may be made again).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub coverage_combinations: Option<usize>,
    /// Lights.
    pub lights: usize,
    /// What the model was evaluated with: `fast` when the fast path
    /// evaluated the collimated lights' geometries, else `exact`.
    pub precision: Precision,
    /// Why `fast` was asked for and (some of) the render evaluated exactly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub precision_note: Option<&'static str>,
    /// With a sky: its table ([`ambient`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ambient: Option<AmbientPlan>,
    /// With `fast`: its promise and what it recomputed exactly.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fast: Option<FastPlan>,
    /// The absorbing layers under the varnish, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub layers: Option<crate::engine::LayersPlan>,
    /// The print's overprints of non-zero area at its inks' own coverages
    /// (an artwork's maps replace them pixel by pixel), if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub print: Option<crate::engine::PrintPlan>,
    /// Time spent computing, ms.
    pub compute_ms: f64,
}

/// A render's result, before tone mapping.
#[derive(Debug, Clone)]
pub struct RenderOutput {
    /// Linear XYZ per pixel, row-major (H, W, 3), 0 where nothing is hit.
    pub xyz: Vec<f64>,
    /// Fraction of each pixel's samples that met the object.
    pub coverage: Vec<f64>,
    /// With [`RenderJob::geometry_aov`]: (ψ, θ, φ, σ) in degrees of the
    /// first light at each pixel centre, −1 where nothing is hit.
    pub geometry: Option<Vec<f64>>,
    /// What was done.
    pub plan: RenderPlan,
}

/// The render was cancelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cancelled;

/// A geometry to evaluate: the light, the four angles' bits and, with an
/// artwork, the levels of its coverage maps there (0 without).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Key {
    light: u8,
    bits: [u64; 4],
    levels: Levels,
}

impl std::hash::Hash for Key {
    /// Whole words: the levels' eight u16 as two u64, not eight writes
    /// (keying is a good part of a render that shares nothing).
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        state.write_u8(self.light);
        self.bits.iter().for_each(|&b| state.write_u64(b));
        for four in self.levels.chunks(4) {
            state.write_u64(four.iter().fold(0, |w, &l| (w << 16) | l as u64));
        }
    }
}

/// The coverage maps' levels at a point, one per ink of the print.
type Levels = [u16; crate::model::print::MAX_INKS];

/// A row's (pixel, geometry, weight) records, its samples that hit, per
/// pixel, and the sky's XYZ at each of them that sees it, with its pixel.
type KeyedRow = (Vec<(usize, Key, f64)>, Vec<usize>, Vec<(usize, [f64; 3])>);

/// Called with (pixel, [θ, Δ], the coverage maps' levels) for each sample
/// that sees the sky's reflection: the view's angle from the normal and the
/// strokes' azimuth from the view's, degrees.
type SkyView<'a> = &'a mut dyn FnMut(usize, [f64; 2], &Levels);

/// The sky's tables: one, or with an artwork one per overprint of its
/// mapped inks (each at full coverage or none, the other inks at their own),
/// which a sample mixes by the Demichel areas of its coverages — the BRDF,
/// and so ρ, is linear in them (docs/model.md §4.2), and R_s is in every
/// table with areas summing to 1.
struct Sky<'a> {
    /// Table `mask`: the overprint of the mapped inks whose bits are set.
    tables: Vec<AmbientTable>,
    artwork: Option<&'a Artwork>,
}

impl Sky<'_> {
    /// XYZ of the sky towards (θ, Δ) where the maps read `levels`.
    fn xyz(&self, angles: [f64; 2], levels: &Levels) -> [f64; 3] {
        let Some(artwork) = self.artwork else {
            return self.tables[0].xyz(angles[0], angles[1]);
        };
        // The mapped inks' coverages here, in the maps' order (bit i of a
        // table's mask: map i's ink printed).
        let mut coverages = [0.0; crate::model::print::MAX_INKS];
        for (c, (ink, map)) in coverages.iter_mut().zip(&artwork.maps) {
            *c = map.coverage(levels[*ink]);
        }
        let coverages = &coverages[..artwork.maps.len()];
        let mut out = [0.0; 3];
        for (mask, table) in self.tables.iter().enumerate() {
            let area = crate::model::print::demichel_area(coverages, mask as u32);
            if area > 0.0 {
                let v = table.xyz(angles[0], angles[1]);
                for k in 0..3 {
                    out[k] += area * v[k];
                }
            }
        }
        out
    }

    /// What the tables took, together.
    fn plan(&self) -> AmbientPlan {
        let mut plan = self.tables[0].plan.clone();
        for t in &self.tables[1..] {
            plan.view_nodes = plan.view_nodes.max(t.plan.view_nodes);
            plan.stroke_nodes = plan.stroke_nodes.max(t.plan.stroke_nodes);
            plan.integrals += t.plan.integrals;
            plan.evaluations += t.plan.evaluations;
            plan.converged &= t.plan.converged;
        }
        plan.tables = self.tables.len();
        plan
    }
}

/// Rows per tile: the samples of a tile are keyed, their new geometries
/// evaluated, then accumulated, so that memory follows the tile, not the
/// image.
const TILE_ROWS: usize = 32;
/// Most geometries kept for sharing between tiles; past it the table
/// starts again (sharing within tiles goes on).
const SHARED_TABLE: usize = 1 << 21;
/// Most overlays (combinations of an artwork's coverages, a few kB each)
/// kept between tiles.
const SHARED_OVERLAYS: usize = 4096;

impl RenderJob {
    /// The direction towards light `l` from `point`, and the irradiance it
    /// brings facing it.
    fn incoming(&self, light: &RenderLight, point: V3) -> Option<(V3, f64)> {
        match light.kind {
            LightKind::Directional {
                direction,
                irradiance,
                ..
            } => Some((direction, irradiance)),
            LightKind::Point {
                position,
                intensity,
            } => {
                let to = sub(position, point);
                let irradiance = intensity / dot(to, to);
                // A light at the point itself lights nothing measurable.
                irradiance
                    .is_finite()
                    .then_some(())
                    .and_then(|()| Some((normalize(to)?, irradiance)))
            }
        }
    }

    /// The model's light for `light` at incidence ψ.
    fn model_light(&self, light: &RenderLight, incidence_deg: f64) -> Light {
        match light.kind {
            LightKind::Directional {
                angular_diameter_deg,
                ..
            } if angular_diameter_deg > 0.0 => {
                let r = angular_diameter_deg / 2.0;
                let range = [(incidence_deg - r).max(0.0), (incidence_deg + r).min(90.0)];
                let sin_psi = incidence_deg.to_radians().sin();
                let azimuth = if sin_psi <= r.to_radians().sin() {
                    180.0
                } else {
                    (r.to_radians().sin() / sin_psi).asin().to_degrees()
                };
                ExtendedSource::new(
                    range,
                    [-azimuth, azimuth],
                    Weighting::Uniform,
                    ExtendedMethod::Exact,
                )
                .map(Light::Extended)
                .unwrap_or(Light::Collimated)
            }
            _ => Light::Collimated,
        }
    }

    /// XYZ of the geometry `key`: the model's spectrum there, reduced with
    /// the light's weights (of π · BRDF).
    fn evaluate(
        &self,
        key: &Key,
        terms: &SpectralTerms,
        spectrum: &mut [f64],
        cancel: &AtomicBool,
    ) -> [f64; 3] {
        let light = &self.lights[key.light as usize];
        let [psi, theta, phi, sigma] = key.bits.map(f64::from_bits);
        let Ok(geometry) = Geometry::new(psi, theta, phi) else {
            return [0.0; 3];
        };
        let surface = Surface {
            roughness: self.roughness_at(sigma),
            ..self.surface
        };
        evaluate_until(
            &self.model_light(light, psi),
            &geometry,
            &surface,
            terms,
            self.tolerance,
            &self.limits,
            cancel,
            spectrum,
        );
        spectrum.iter_mut().for_each(|v| *v *= PI);
        light.weights.xyz(spectrum)
    }

    /// The surface's roughness with its strokes at `sigma` in the model's
    /// frame.
    fn roughness_at(&self, sigma: f64) -> Roughness {
        let r = self.surface.roughness;
        Roughness::anisotropic(r.m_par(), r.m_perp(), sigma).unwrap_or(r)
    }

    /// Whether `light` is collimated in the model at every point it lights
    /// (a point light is, at each point; a directional light of no angular
    /// size is): the lights whose geometries the fast path covers.
    fn is_collimated(light: &RenderLight) -> bool {
        match light.kind {
            LightKind::Directional {
                angular_diameter_deg,
                ..
            } => angular_diameter_deg == 0.0,
            LightKind::Point { .. } => true,
        }
    }

    /// The fast path's scene for `precision: "fast"`, with the strokes along
    /// x (each geometry's pair is turned into its stroke frame instead,
    /// [`Self::stroke_frame_pair`]), or why the render is evaluated
    /// exactly. The fast path covers the collimated lights and no artwork,
    /// and pays its setup (F's fit per wavelength, from `fits`) from
    /// [`FAST_MIN_GEOMETRIES`] samples, or [`FAST_MIN_GEOMETRIES_CACHED`] when
    /// the fits are cached, as for `/v1/brdf`.
    fn fast_scene(&self, fits: &FitCache) -> Result<FastScene, &'static str> {
        if self.artwork.is_some() {
            return Err("with an artwork's coverage maps renders are evaluated exactly");
        }
        let collimated = self
            .lights
            .iter()
            .filter(|l| Self::is_collimated(l))
            .count();
        if collimated == 0 {
            return Err("the fast path covers collimated light; lights with an angular size are integrated exactly");
        }
        let samples = self.camera.width * self.camera.height * self.camera.sample_offsets().len();
        let (n_v, indices) = self.terms.per_wavelength();
        let cached = fits.cached_fits(&indices);
        let enough = match cached {
            None => FAST_MIN_GEOMETRIES,
            Some(_) => FAST_MIN_GEOMETRIES_CACHED,
        };
        if samples * collimated < enough {
            return Err("below 4096 samples renders are evaluated exactly, which is as fast (fitting F per wavelength does not pay off; from 512 once these wavelengths' fits are cached by an earlier request)");
        }
        let fits = cached.unwrap_or_else(|| fits.fits_of(&indices));
        let r = self.surface.roughness;
        let along_x = Roughness::anisotropic(r.m_par(), r.m_perp(), 0.0).unwrap_or(r);
        Ok(
            FastScene::with_varnish(&along_x, self.surface.model, n_v, &indices, fits)
                .with_overlay(self.terms.overlay().cloned()),
        )
    }

    /// The pair of `key`'s geometry with h in the stroke frame of its σ:
    /// what the fast scene, whose strokes lie along x, needs. `None` where
    /// the angles are no geometry (such keys are evaluated one by one,
    /// which gives 0).
    fn stroke_frame_pair(&self, key: &Key) -> Option<Pair> {
        let [psi, theta, phi, sigma] = key.bits.map(f64::from_bits);
        let mut pair = Geometry::new(psi, theta, phi).ok()?.pair();
        let (h_par, h_perp) = self
            .roughness_at(sigma)
            .to_stroke_frame(pair.h[0], pair.h[1]);
        pair.h[0] = h_par;
        pair.h[1] = h_perp;
        Some(pair)
    }

    /// XYZ of the geometries of `keys`, whose terms are the render's own,
    /// from their stroke-frame `pairs` through the fast path: their spectra
    /// in blocks (in `spectra`, reused from tile to tile so that its pages
    /// are faulted in once), within its promise of the exact spectra
    /// relative to the largest of them; adds to `recomputed` the geometries
    /// it recomputed exactly.
    fn evaluate_fast(
        &self,
        scene: &FastScene,
        (keys, pairs): (&[Key], &[Pair]),
        spectra: &mut Vec<f64>,
        recomputed: &mut usize,
        cancel: &AtomicBool,
    ) -> Result<Vec<[f64; 3]>, Cancelled> {
        let nl = self.terms.len();
        spectra.resize(pairs.len() * nl, 0.0);
        let spectra = &mut spectra[..pairs.len() * nl];
        *recomputed += scene
            .evaluate(Executor::Pool, pairs, spectra, cancel)
            .ok_or(Cancelled)?;
        Ok(keys
            .par_iter()
            .zip(spectra.par_chunks_mut(nl))
            .map(|(key, spectrum)| {
                spectrum.iter_mut().for_each(|v| *v *= PI);
                self.lights[key.light as usize].weights.xyz(spectrum)
            })
            .collect())
    }

    /// Renders the picture with the fast path's fits from `fits`;
    /// `Err(Cancelled)` as soon as `cancel` is set.
    pub fn run(&self, fits: &FitCache, cancel: &AtomicBool) -> Result<RenderOutput, Cancelled> {
        let started = std::time::Instant::now();
        let (w, h) = (self.camera.width, self.camera.height);
        let offsets = self.camera.sample_offsets();
        let spp = offsets.len();
        let mut xyz = vec![0.0; w * h * 3];
        let mut coverage = vec![0.0; w * h];
        let mut geometry = self.geometry_aov.then(|| vec![-1.0; w * h * 4]);
        // Each geometry's slot in `values`, for sharing.
        let mut slots: HashMap<Key, u32> = HashMap::default();
        let mut values: Vec<[f64; 3]> = Vec::new();
        // With an artwork, the spectral terms of each combination of levels.
        let mut terms: HashMap<Levels, Arc<SpectralTerms>> = HashMap::default();
        let mut combinations = 0;
        let mut plan = RenderPlan {
            pixels: w * h,
            samples_per_pixel: spp,
            wavelengths: self.terms.len(),
            lights: self.lights.len(),
            layers: crate::engine::LayersPlan::of(&self.terms),
            print: crate::engine::PrintPlan::of(&self.terms),
            ..RenderPlan::default()
        };
        let fast = match self.precision {
            Precision::Fast => self
                .fast_scene(fits)
                .map_err(|note| plan.precision_note = Some(note))
                .ok(),
            Precision::Exact => None,
        };
        if fast.is_some() && self.lights.iter().any(|l| !Self::is_collimated(l)) {
            plan.precision_note =
                Some("the lights with an angular size are integrated exactly; the others' geometries go through the fast path");
        }
        let sky = match &self.ambient {
            Some(ambient) => Some(self.sky(ambient, cancel)?),
            None => None,
        };
        let mut recomputed = 0;
        let mut spectra = Vec::new();
        let nl = self.terms.len();
        for tile in (0..h).step_by(TILE_ROWS) {
            if cancel.load(Ordering::Relaxed) {
                return Err(Cancelled);
            }
            let rows = tile..(tile + TILE_ROWS).min(h);
            // Each row's (pixel, geometry, weight) and its samples that hit.
            let keyed: Vec<KeyedRow> = rows
                .clone()
                .into_par_iter()
                .map(|y| {
                    let mut records = Vec::new();
                    let mut seen = Vec::new();
                    let hits = match &sky {
                        Some(table) => self.key_row(
                            y,
                            &offsets,
                            |record| records.push(record),
                            Some(&mut |pixel, angles, levels| {
                                seen.push((pixel, table.xyz(angles, levels)))
                            }),
                        ),
                        None => self.key_row(y, &offsets, |record| records.push(record), None),
                    };
                    (records, hits, seen)
                })
                .collect();
            // Each record's slot; the tile's geometries not evaluated yet
            // get the next ones, in order.
            let mut fresh: Vec<Key> = Vec::new();
            let mut record_slots: Vec<u32> = Vec::new();
            for (records, hits, _) in &keyed {
                plan.hits += hits.iter().sum::<usize>();
                plan.lit_samples += records.len();
                for (_, key, _) in records {
                    let next = (values.len() + fresh.len()) as u32;
                    record_slots.push(*slots.entry(*key).or_insert_with(|| {
                        fresh.push(*key);
                        next
                    }));
                }
            }
            // The terms of each new combination of coverages.
            if let Some(artwork) = &self.artwork {
                for key in &fresh {
                    terms.entry(key.levels).or_insert_with(|| {
                        combinations += 1;
                        self.terms_at(artwork, &key.levels)
                    });
                }
            }
            // The fast path's geometries with their pairs, and the others
            // one by one.
            let (mut quick, mut slow) = (Vec::new(), Vec::new());
            for (i, key) in fresh.iter().enumerate() {
                let pair = fast
                    .as_ref()
                    .filter(|_| Self::is_collimated(&self.lights[key.light as usize]))
                    .and_then(|_| self.stroke_frame_pair(key));
                match pair {
                    Some(pair) => quick.push((i, *key, pair)),
                    None => slow.push(i),
                }
            }
            let mut fresh_values = vec![[0.0; 3]; fresh.len()];
            if let Some(scene) = &fast {
                let keys: Vec<Key> = quick.iter().map(|q| q.1).collect();
                let pairs: Vec<Pair> = quick.iter().map(|q| q.2).collect();
                let quick_values = self.evaluate_fast(
                    scene,
                    (&keys, &pairs),
                    &mut spectra,
                    &mut recomputed,
                    cancel,
                )?;
                for (q, v) in quick.iter().zip(quick_values) {
                    fresh_values[q.0] = v;
                }
            }
            let slow_values: Vec<[f64; 3]> = slow
                .par_iter()
                .map_init(
                    || vec![0.0; nl],
                    |spectrum, &i| {
                        let key = &fresh[i];
                        let t = terms.get(&key.levels).map_or(&*self.terms, |t| &**t);
                        self.evaluate(key, t, spectrum, cancel)
                    },
                )
                .collect();
            if cancel.load(Ordering::Relaxed) {
                return Err(Cancelled);
            }
            for (&i, v) in slow.iter().zip(slow_values) {
                fresh_values[i] = v;
            }
            plan.evaluations += fresh.len();
            values.extend(fresh_values);
            let mut slot = record_slots.iter();
            for (records, _, seen) in &keyed {
                for ((pixel, _, weight), &s) in records.iter().zip(&mut slot) {
                    let v = values[s as usize];
                    for k in 0..3 {
                        xyz[pixel * 3 + k] += weight * v[k];
                    }
                }
                for (pixel, v) in seen {
                    for k in 0..3 {
                        xyz[pixel * 3 + k] += v[k] / spp as f64;
                    }
                }
            }
            if slots.len() > SHARED_TABLE {
                slots.clear();
                values.clear();
            }
            // An artwork of many levels makes many overlays; those of past
            // tiles are only needed again where a combination repeats.
            if terms.len() > SHARED_OVERLAYS {
                terms.clear();
            }
            // Coverage and the geometry AOV, per pixel.
            for (y, (_, hits, _)) in rows.zip(&keyed) {
                for (x, &hit) in hits.iter().enumerate() {
                    let p = y * w + x;
                    coverage[p] = hit as f64 / spp as f64;
                    if let Some(g) = geometry.as_mut() {
                        if let Some(a) = self.centre_geometry(x, y) {
                            g[p * 4..p * 4 + 4].copy_from_slice(&[
                                a.incidence_deg,
                                a.observation_deg,
                                a.azimuth_deg,
                                a.stroke_azimuth_deg,
                            ]);
                        }
                    }
                }
            }
        }
        if let Some(scene) = &fast {
            plan.precision = Precision::Fast;
            plan.fast = Some(FastPlan::of(scene, recomputed));
        }
        plan.shared_geometries = plan.lit_samples - plan.evaluations;
        plan.ambient = sky.map(|sky| sky.plan());
        plan.coverage_combinations = self.artwork.as_ref().map(|_| combinations);
        plan.compute_ms = started.elapsed().as_secs_f64() * 1e3;
        Ok(RenderOutput {
            xyz,
            coverage,
            geometry,
            plan,
        })
    }

    /// Calls `f((pixel, geometry, weight))` for every lit and seen (sample,
    /// light) of row `y`, the weight being irradiance · cos ψ over the
    /// samples per pixel, and `sky` for every sample that sees the surface
    /// from above; returns how many samples of each pixel of the row met
    /// the object.
    fn key_row(
        &self,
        y: usize,
        offsets: &[[f64; 2]],
        mut f: impl FnMut((usize, Key, f64)),
        mut sky: Option<SkyView>,
    ) -> Vec<usize> {
        let w = self.camera.width;
        let spp = offsets.len() as f64;
        let isotropic = self.surface.roughness.is_isotropic();
        let mut hits = vec![0; w];
        for (x, hits) in hits.iter_mut().enumerate() {
            for offset in offsets {
                let (origin, direction) = self.camera.ray(x, y, *offset);
                let Some(hit) = self.object.intersect(origin, direction) else {
                    continue;
                };
                *hits += 1;
                let view = scale(direction, -1.0);
                let mut levels: Levels = [0; crate::model::print::MAX_INKS];
                if let Some(artwork) = &self.artwork {
                    let uv = self.object.surface_uv(&hit);
                    for (ink, map) in &artwork.maps {
                        levels[*ink] = map.level_at(uv);
                    }
                }
                if let Some(sky) = sky.as_mut() {
                    let cos_view = dot(view, hit.normal);
                    if cos_view > 0.0 {
                        // With the view's mirror image as the light, the
                        // model's x̂ is the view's azimuth: σ is Δ.
                        let mirror = sub(scale(hit.normal, 2.0 * cos_view), view);
                        let a = frame_angles(
                            hit.normal,
                            hit.tangent,
                            mirror,
                            view,
                            self.stroke_azimuth_deg,
                        );
                        sky(
                            y * w + x,
                            [a.observation_deg, a.stroke_azimuth_deg],
                            &levels,
                        );
                    }
                }
                for (l, light) in self.lights.iter().enumerate() {
                    let Some((to_light, irradiance)) = self.incoming(light, hit.point) else {
                        continue;
                    };
                    let Some(a) = model_angles(
                        hit.normal,
                        hit.tangent,
                        to_light,
                        view,
                        self.stroke_azimuth_deg,
                    ) else {
                        continue;
                    };
                    // Isotropic roughness has no strokes: σ is the same
                    // everywhere, so that more samples share.
                    let sigma = if isotropic { 0.0 } else { a.stroke_azimuth_deg };
                    let bits = [a.incidence_deg, a.observation_deg, a.azimuth_deg, sigma]
                        .map(f64::to_bits);
                    let weight = irradiance * dot(hit.normal, to_light) / spp;
                    let key = Key {
                        light: l as u8,
                        bits,
                        levels,
                    };
                    f((y * w + x, key, weight));
                }
            }
        }
        hits
    }

    /// The distinct geometries the render will evaluate, per light (the
    /// samples keyed without evaluating anything): what its work is.
    pub fn distinct_geometries(&self, cancel: &AtomicBool) -> Result<Vec<usize>, Cancelled> {
        let offsets = self.camera.sample_offsets();
        let sets = (0..self.camera.height)
            .into_par_iter()
            .fold(foldhash::HashSet::<Key>::default, |mut set, y| {
                if !cancel.load(Ordering::Relaxed) {
                    self.key_row(
                        y,
                        &offsets,
                        |(_, key, _)| {
                            set.insert(key);
                        },
                        None,
                    );
                }
                set
            })
            .reduce(foldhash::HashSet::default, |mut a, b| {
                a.extend(b);
                a
            });
        if cancel.load(Ordering::Relaxed) {
            return Err(Cancelled);
        }
        let mut per_light = vec![0; self.lights.len()];
        for key in &sets {
            per_light[key.light as usize] += 1;
        }
        Ok(per_light)
    }

    /// The sky's tables ([`Sky`]).
    fn sky(&self, ambient: &Ambient, cancel: &AtomicBool) -> Result<Sky<'_>, Cancelled> {
        let table = |terms: &SpectralTerms| {
            AmbientTable::new(
                ambient,
                &self.surface,
                terms,
                self.tolerance,
                &self.limits,
                cancel,
            )
        };
        let (Some(artwork), Some(overlay)) = (&self.artwork, self.terms.overlay()) else {
            return Ok(Sky {
                tables: vec![table(&self.terms)?],
                artwork: None,
            });
        };
        let mut tables = Vec::with_capacity(1 << artwork.maps.len());
        for mask in 0..1usize << artwork.maps.len() {
            let mut coverages = overlay.coverages();
            for (bit, (ink, _)) in artwork.maps.iter().enumerate() {
                coverages[*ink] = if mask & (1 << bit) != 0 { 1.0 } else { 0.0 };
            }
            let terms = (*self.terms)
                .clone()
                .with_overlay(Some(overlay.with_coverages(&coverages)));
            tables.push(table(&terms)?);
        }
        Ok(Sky {
            tables,
            artwork: Some(artwork),
        })
    }

    /// The spectral terms with the print's coverages at `levels` of the
    /// artwork's maps (the other inks at their own coverages).
    fn terms_at(&self, artwork: &Artwork, levels: &Levels) -> Arc<SpectralTerms> {
        let Some(overlay) = self.terms.overlay() else {
            return self.terms.clone();
        };
        let mut coverages = overlay.coverages();
        for (ink, map) in &artwork.maps {
            coverages[*ink] = map.coverage(levels[*ink]);
        }
        Arc::new(
            (*self.terms)
                .clone()
                .with_overlay(Some(overlay.with_coverages(&coverages))),
        )
    }

    /// The first light's geometry at the centre of pixel (x, y), if the
    /// object is there.
    fn centre_geometry(&self, x: usize, y: usize) -> Option<ModelAngles> {
        let (origin, direction) = self.camera.ray(x, y, [0.5, 0.5]);
        let hit = self.object.intersect(origin, direction)?;
        let (to_light, _) = self.incoming(self.lights.first()?, hit.point)?;
        Some(frame_angles(
            hit.normal,
            hit.tangent,
            to_light,
            scale(direction, -1.0),
            self.stroke_azimuth_deg,
        ))
    }
}

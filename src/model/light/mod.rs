//! Light sources, docs/model.md §"Light sources": collimated, the paper's
//! extended source (Eq. 27–32, `shift` and `exact`), and an isotropic point
//! source over a disc sample, with their quadrature and the rule that skips
//! an integral whose source spread is negligible against the lobe.

pub mod ambient;

use super::brdf::{SpectralTerms, Surface};
use super::distribution::Roughness;
pub use super::geometry::Geometry;
use super::geometry::{sin_cos_polar_deg, Direction, Pair, AZIMUTH_RANGE_DEG, POLAR_RANGE_DEG};
use super::ModelError;
use std::cell::Cell;
use std::sync::atomic::AtomicBool;

use super::quadrature::{integrate_until, QuadratureReport, Stop, POINTS_PER_PANEL};

/// Angular weight of the extended source.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weighting {
    /// w(ψ) = 1, the paper's "even simpler approximation".
    Uniform,
    /// w(ψ) = cos²ψ = 1/(1 + tan²ψ), the Cauchy law of Eq. (29).
    Cauchy,
}

impl Weighting {
    fn weight(&self, psi_deg: f64) -> f64 {
        match self {
            Weighting::Uniform => 1.0,
            Weighting::Cauchy => {
                let c = sin_cos_polar_deg(psi_deg).1;
                c * c
            }
        }
    }

    /// ∫ w(ψ) dψ over [ψ1, ψ2] (ψ in degrees), in closed form.
    fn integral(&self, psi1_deg: f64, psi2_deg: f64) -> f64 {
        match self {
            Weighting::Uniform => psi2_deg - psi1_deg,
            Weighting::Cauchy => {
                // ∫ cos²ψ dψ = ψ/2 + sin 2ψ/4, converted to degrees.
                let antiderivative = |p: f64| {
                    p / 2.0 + (2.0 * p.to_radians()).sin() / 4.0 * 180.0 / std::f64::consts::PI
                };
                antiderivative(psi2_deg) - antiderivative(psi1_deg)
            }
        }
    }
}

/// How the extended source's rays are evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExtendedMethod {
    /// Eq. (31): the central lobe shifted, BRDF_c(θ + ψ_c − ψ, φ − Φ).
    Shift,
    /// The full BRDF with the true incident direction of each ray.
    Exact,
}

/// The light of a request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Light {
    /// Parallel rays: the BRDF itself.
    Collimated,
    /// The paper's extended source (Eq. 27–32).
    Extended(ExtendedSource),
    /// An isotropic point source over a disc sample.
    Point(PointSource),
}

/// Rays from the rectangle [ψ1, ψ2] × [Φ1, Φ2] (degrees) around a
/// geometry's own incidence ψ_c, the central ray at Φ = 0 (docs/model.md
/// §"Light sources", Eq. 30). [`ExtendedSource::new`] checks
/// 0° ≤ ψ1 ≤ ψ2 ≤ 90° and −180° ≤ Φ1 ≤ 0° ≤ Φ2 ≤ 180°; that the range
/// contains each geometry's ψ_c depends on the geometry and is the
/// caller's to check ([`ExtendedSource::contains_incidence`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtendedSource {
    incidence_range_deg: [f64; 2],
    azimuth_range_deg: [f64; 2],
    weighting: Weighting,
    method: ExtendedMethod,
}

impl ExtendedSource {
    /// The source over [ψ1, ψ2] = `incidence_range_deg` and [Φ1, Φ2] =
    /// `azimuth_range_deg` ([0, 0]: over ψ only), weighted by w(ψ) and
    /// evaluated by `method`.
    pub fn new(
        incidence_range_deg: [f64; 2],
        azimuth_range_deg: [f64; 2],
        weighting: Weighting,
        method: ExtendedMethod,
    ) -> Result<Self, ModelError> {
        let [psi1, psi2] = incidence_range_deg;
        let [polar_min, polar_max] = POLAR_RANGE_DEG;
        if !(polar_min <= psi1 && psi1 <= psi2 && psi2 <= polar_max) {
            return Err(ModelError::IncidenceRange(incidence_range_deg));
        }
        let [phi1, phi2] = azimuth_range_deg;
        let [azimuth_min, azimuth_max] = AZIMUTH_RANGE_DEG;
        if !(azimuth_min <= phi1 && phi1 <= 0.0 && 0.0 <= phi2 && phi2 <= azimuth_max) {
            return Err(ModelError::AzimuthRange(azimuth_range_deg));
        }
        Ok(ExtendedSource {
            incidence_range_deg,
            azimuth_range_deg,
            weighting,
            method,
        })
    }

    /// [ψ1, ψ2], degrees.
    pub fn incidence_range_deg(&self) -> [f64; 2] {
        self.incidence_range_deg
    }

    /// [Φ1, Φ2], degrees; [0, 0] integrates over ψ only.
    pub fn azimuth_range_deg(&self) -> [f64; 2] {
        self.azimuth_range_deg
    }

    /// Whether ψ_c = `incidence_deg` lies in [ψ1, ψ2], as the central ray of
    /// a geometry must.
    pub fn contains_incidence(&self, incidence_deg: f64) -> bool {
        let [psi1, psi2] = self.incidence_range_deg;
        incidence_deg >= psi1 && incidence_deg <= psi2
    }

    /// w(ψ).
    pub fn weighting(&self) -> Weighting {
        self.weighting
    }

    /// `shift` or `exact`.
    pub fn method(&self) -> ExtendedMethod {
        self.method
    }
}

/// An isotropic point source at distance d from the centre of a disc sample
/// of radius R (the same length unit), at a geometry's incidence ψ_c and
/// azimuth 0 (docs/model.md §"Light sources", the inverse-square law).
/// [`PointSource::new`] checks 0 < d < ∞ and 0 ≤ R < d, so that the source
/// lies outside the sample; that ψ_c < 90° (the source above the sample's
/// plane) is the caller's to check.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSource {
    distance: f64,
    sample_radius: f64,
}

impl PointSource {
    /// The source at `distance` d over a disc of `sample_radius` R.
    pub fn new(distance: f64, sample_radius: f64) -> Result<Self, ModelError> {
        if !(distance > 0.0 && distance.is_finite()) {
            return Err(ModelError::Distance(distance));
        }
        if !(sample_radius >= 0.0 && sample_radius < distance) {
            return Err(ModelError::SampleRadius {
                radius: sample_radius,
                distance,
            });
        }
        Ok(PointSource {
            distance,
            sample_radius,
        })
    }

    /// d.
    pub fn distance(&self) -> f64 {
        self.distance
    }

    /// R.
    pub fn sample_radius(&self) -> f64 {
        self.sample_radius
    }
}

/// Quadrature budget per geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuadratureLimits {
    /// Most K15 panels of a 1-D integral.
    pub max_panels_1d: usize,
    /// Most panels per dimension of a 2-D (nested) integral.
    pub max_panels_2d: usize,
    /// Whether a source whose spread is negligible against the lobe may be
    /// replaced by its central ray (the skip rule of the plan); `false`
    /// integrates every source, for checking the rule against the integral.
    pub skip_negligible_sources: bool,
}

impl Default for QuadratureLimits {
    fn default() -> Self {
        QuadratureLimits {
            max_panels_1d: 2000,
            max_panels_2d: 120,
            skip_negligible_sources: true,
        }
    }
}

/// What was done for one geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LightReport {
    /// Collimated light: one BRDF evaluation.
    Collimated,
    /// The source's spread was negligible: evaluated as collimated.
    Skipped {
        /// The source's angular spread around the central ray, degrees.
        spread_deg: f64,
        /// The narrowest lobe width 2·m_min, degrees.
        lobe_width_deg: f64,
        /// Evaluations spent on the probe that justified the skip.
        evaluations: usize,
    },
    /// Integrated by adaptive quadrature.
    Integrated(QuadratureReport),
}

impl LightReport {
    /// Integrand evaluations spent.
    pub fn evaluations(&self) -> usize {
        match self {
            LightReport::Collimated => 1,
            LightReport::Skipped { evaluations, .. } => *evaluations,
            LightReport::Integrated(r) => r.evaluations,
        }
    }
}

/// Width of the narrowest lobe the roughness can make, in degrees: the
/// facet slope distribution falls by 1/e at tan α = m, and a change δ of
/// the light direction moves α by about δ/2 (less under varnish).
pub fn lobe_width_deg(roughness: &Roughness) -> f64 {
    (2.0 * roughness.m_min()).to_degrees()
}

/// A source is treated as collimated only when its spread is below this
/// fraction of the lobe width *and* probes at its edges agree with the
/// central ray to the tolerance.
const SKIP_SPREAD_FRACTION: f64 = 0.25;

/// Evaluates the light reflected towards `geometry` into `out` (one slot per
/// wavelength, overwritten), to relative tolerance `rel_tol` for integrals.
pub fn evaluate(
    light: &Light,
    geometry: &Geometry,
    surface: &Surface,
    terms: &SpectralTerms,
    rel_tol: f64,
    limits: &QuadratureLimits,
    out: &mut [f64],
) -> LightReport {
    let never = AtomicBool::new(false);
    evaluate_until(
        light, geometry, surface, terms, rel_tol, limits, &never, out,
    )
}

/// [`evaluate`], with integrals that stop (unconverged) as soon as `cancel`
/// is set.
#[allow(clippy::too_many_arguments)]
pub fn evaluate_until(
    light: &Light,
    geometry: &Geometry,
    surface: &Surface,
    terms: &SpectralTerms,
    rel_tol: f64,
    limits: &QuadratureLimits,
    cancel: &AtomicBool,
    out: &mut [f64],
) -> LightReport {
    out.iter_mut().for_each(|v| *v = 0.0);
    let collimated = |out: &mut [f64]| {
        terms.accumulate(
            &geometry.pair(),
            &surface.roughness,
            surface.model,
            1.0,
            out,
        );
    };
    match *light {
        Light::Collimated => {
            collimated(out);
            LightReport::Collimated
        }
        Light::Extended(ExtendedSource {
            incidence_range_deg: [psi1, psi2],
            azimuth_range_deg: [phi1, phi2],
            weighting,
            method,
        }) => {
            let psi_c = geometry.incidence_deg();
            let sin_psi_c = psi_c.to_radians().sin();
            let spread = (psi_c - psi1)
                .max(psi2 - psi_c)
                .max(sin_psi_c * (-phi1).max(phi2));
            let ray = |psi: f64, big_phi: f64, weight: f64, out: &mut [f64]| {
                extended_ray(method, geometry, surface, terms, psi, big_phi, weight, out)
            };
            let mut probes = vec![(psi1, 0.0), (psi2, 0.0)];
            if phi1 != phi2 {
                probes.extend([(psi_c, phi1), (psi_c, phi2), (psi1, phi1), (psi2, phi2)]);
            }
            if let Some(report) = try_skip(
                limits.skip_negligible_sources.then_some(spread),
                &surface.roughness,
                rel_tol,
                terms.len(),
                out,
                |p, o| ray(probes[p].0, probes[p].1, 1.0, o),
                probes.len(),
                |o| collimated(o),
            ) {
                return report;
            }
            let w = lobe_width_deg(&surface.roughness);
            let panels_psi = panels_for(psi2 - psi1, w, limits.max_panels_1d);
            let norm = weighting.integral(psi1, psi2);
            let report = if phi1 == phi2 {
                let stop = Stop {
                    rel_tol,
                    abs_floor: 0.0,
                    max_panels: limits.max_panels_1d,
                    cancel: Some(cancel),
                };
                integrate_until(
                    |psi, o: &mut [f64]| {
                        ray(psi, phi1, weighting.weight(psi), o);
                        single_evaluation()
                    },
                    psi1,
                    psi2,
                    panels_psi,
                    &stop,
                    out,
                )
            } else {
                let panels_phi =
                    panels_for(sin_psi_c.max(1e-3) * (phi2 - phi1), w, limits.max_panels_2d);
                let panels_psi = panels_psi.min(limits.max_panels_2d);
                integrate_2d(
                    |psi, big_phi, o: &mut [f64]| ray(psi, big_phi, weighting.weight(psi), o),
                    (psi1, psi2, panels_psi),
                    (phi1, phi2, panels_phi),
                    rel_tol,
                    limits.max_panels_2d,
                    cancel,
                    out,
                )
            };
            let norm = if phi1 == phi2 {
                norm
            } else {
                norm * (phi2 - phi1)
            };
            out.iter_mut().for_each(|v| *v /= norm);
            LightReport::Integrated(report)
        }
        Light::Point(PointSource {
            distance,
            sample_radius,
        }) => {
            let (sin_psi_c, cos_psi_c) = sin_cos_polar_deg(geometry.incidence_deg());
            let source = [-distance * sin_psi_c, 0.0, distance * cos_psi_c];
            let view =
                Direction::from_polar_deg(geometry.observation_deg(), geometry.azimuth_deg());
            let spread = (sample_radius / distance).min(1.0).asin().to_degrees();
            let r = sample_radius;
            // Adds W(P) f(L(P), E) into out[..n] and W(P) into out[n], with
            // W = cos ψ(P)/|S − P|² = S_z/|S − P|³.
            let at_point = |x: f64, y: f64, weight: f64, out: &mut [f64]| {
                let to_source = [source[0] - x, source[1] - y, source[2]];
                let dist2 = to_source.iter().map(|c| c * c).sum::<f64>();
                let irradiance = source[2] / (dist2 * dist2.sqrt());
                let light = Direction::from_vector(to_source);
                let n = out.len() - 1;
                terms.accumulate(
                    &Pair::from_directions(light, view),
                    &surface.roughness,
                    surface.model,
                    weight * irradiance,
                    &mut out[..n],
                );
                out[n] += weight * irradiance;
            };
            let probe_points = [(r, 0.0), (-r, 0.0), (0.0, r), (0.0, -r)];
            if let Some(report) = try_skip(
                limits.skip_negligible_sources.then_some(spread),
                &surface.roughness,
                rel_tol,
                terms.len(),
                out,
                |p, o| {
                    let mut tmp = vec![0.0; o.len() + 1];
                    at_point(probe_points[p].0, probe_points[p].1, 1.0, &mut tmp);
                    let w = tmp[o.len()];
                    o.iter_mut().zip(&tmp).for_each(|(a, b)| *a += b / w);
                },
                probe_points.len(),
                |o| collimated(o),
            ) {
                return report;
            }
            // x = R sin u, y = R cos u · v: dA = R² cos²u du dv, smooth on the
            // rectangle u ∈ [−π/2, π/2], v ∈ [−1, 1].
            let w_length = lobe_width_deg(&surface.roughness).to_radians() * distance;
            let panels = panels_for(2.0 * r, w_length, limits.max_panels_2d);
            let half_pi = std::f64::consts::FRAC_PI_2;
            let mut acc = vec![0.0; terms.len() + 1];
            let report = integrate_2d(
                |u, v, o: &mut [f64]| {
                    let (sin_u, cos_u) = u.sin_cos();
                    at_point(r * sin_u, r * cos_u * v, cos_u * cos_u, o)
                },
                (-half_pi, half_pi, panels),
                (-1.0, 1.0, panels),
                rel_tol,
                limits.max_panels_2d,
                cancel,
                &mut acc,
            );
            let n = terms.len();
            let norm = acc[n];
            for (o, a) in out.iter_mut().zip(&acc[..n]) {
                *o = if norm > 0.0 { a / norm } else { 0.0 };
            }
            LightReport::Integrated(report)
        }
    }
}

/// ∫∫ f(x, y) over [x0, x1] × [y0, y1] by nested adaptive quadrature,
/// starting from the given panel counts. The inner integrals need only be
/// accurate relative to the whole: a quarter of the tolerance relative to the
/// largest inner value met so far (a floor, so that slices in the tails do not
/// chase their own relative accuracy); the outer integral takes half of it.
#[allow(clippy::too_many_arguments)]
fn integrate_2d(
    f: impl Fn(f64, f64, &mut [f64]),
    (x0, x1, x_panels): (f64, f64, usize),
    (y0, y1, y_panels): (f64, f64, usize),
    rel_tol: f64,
    max_panels: usize,
    cancel: &AtomicBool,
    out: &mut [f64],
) -> QuadratureReport {
    let largest_slice = Cell::new(0.0f64);
    let outer = Stop {
        rel_tol: 0.5 * rel_tol,
        abs_floor: 0.0,
        max_panels,
        cancel: Some(cancel),
    };
    integrate_until(
        |x, o: &mut [f64]| {
            let mut inner = vec![0.0; o.len()];
            let stop = Stop {
                rel_tol: 0.25 * rel_tol,
                abs_floor: 0.25 * rel_tol * largest_slice.get(),
                max_panels,
                cancel: Some(cancel),
            };
            let rep = integrate_until(
                |y, oi: &mut [f64]| {
                    f(x, y, oi);
                    single_evaluation()
                },
                y0,
                y1,
                y_panels,
                &stop,
                &mut inner,
            );
            let slice = inner.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            largest_slice.set(largest_slice.get().max(slice));
            o.iter_mut().zip(&inner).for_each(|(a, b)| *a += b);
            rep
        },
        x0,
        x1,
        x_panels,
        &outer,
        out,
    )
}

fn single_evaluation() -> QuadratureReport {
    QuadratureReport {
        evaluations: 1,
        estimated_rel_error: 0.0,
        converged: true,
    }
}

/// Initial panel count for a range of `extent` when features are `width`
/// wide: panels no wider than half a lobe.
fn panels_for(extent: f64, width: f64, max: usize) -> usize {
    if width <= 0.0 {
        return max;
    }
    ((2.0 * extent / width).ceil() as usize).clamp(1, max)
}

/// B(ψ, Φ) · weight of one ray of the extended source, added into `out`.
#[allow(clippy::too_many_arguments)]
fn extended_ray(
    method: ExtendedMethod,
    geometry: &Geometry,
    surface: &Surface,
    terms: &SpectralTerms,
    psi_deg: f64,
    big_phi_deg: f64,
    weight: f64,
    out: &mut [f64],
) {
    match method {
        ExtendedMethod::Shift => {
            // Eq. (31): the central lobe observed at (θ + ψ_c − ψ, φ − Φ),
            // folded through the normal below 0° and zero beyond 90°.
            let mut theta = geometry.observation_deg() + (geometry.incidence_deg() - psi_deg);
            let mut phi = geometry.azimuth_deg() - big_phi_deg;
            if theta < 0.0 {
                theta = -theta;
                phi += 180.0;
            }
            if theta > 90.0 {
                return;
            }
            let pair = Pair::in_plane_deg(geometry.incidence_deg(), theta, phi);
            terms.accumulate(&pair, &surface.roughness, surface.model, weight, out);
        }
        ExtendedMethod::Exact => {
            // Rotate the frame by −Φ: the ray becomes the canonical light at
            // incidence ψ, the view moves to φ − Φ, the strokes to σ − Φ.
            let pair = Pair::in_plane_deg(
                psi_deg,
                geometry.observation_deg(),
                geometry.azimuth_deg() - big_phi_deg,
            );
            let roughness = surface.roughness.rotated_by(-big_phi_deg);
            terms.accumulate(&pair, &roughness, surface.model, weight, out);
        }
    }
}

/// Decides whether the integral can be replaced by the central ray: the
/// spread must be below a quarter of the lobe width (so no part of the lobe
/// hides between probes) and each probe `probe(i, out)` must agree with the
/// central value to half the tolerance at every wavelength. On success the
/// central value is left in `out`. `spread_deg` is `None` when skipping is
/// not allowed.
#[allow(clippy::too_many_arguments)]
fn try_skip(
    spread_deg: Option<f64>,
    roughness: &Roughness,
    rel_tol: f64,
    dim: usize,
    out: &mut [f64],
    mut probe: impl FnMut(usize, &mut [f64]),
    probe_count: usize,
    central: impl FnOnce(&mut [f64]),
) -> Option<LightReport> {
    let lobe_width = lobe_width_deg(roughness);
    let spread_deg = spread_deg?;
    if spread_deg > SKIP_SPREAD_FRACTION * lobe_width {
        return None;
    }
    central(out);
    if spread_deg == 0.0 {
        return Some(LightReport::Skipped {
            spread_deg,
            lobe_width_deg: lobe_width,
            evaluations: 1,
        });
    }
    let mut values = vec![0.0; dim];
    for p in 0..probe_count {
        values.iter_mut().for_each(|v| *v = 0.0);
        probe(p, &mut values);
        let agrees = values
            .iter()
            .zip(out.iter())
            .all(|(v, c)| (v - c).abs() <= 0.5 * rel_tol * c.abs());
        if !agrees {
            out.iter_mut().for_each(|v| *v = 0.0);
            return None;
        }
    }
    Some(LightReport::Skipped {
        spread_deg,
        lobe_width_deg: lobe_width,
        evaluations: 1 + probe_count,
    })
}

/// Typical evaluations per geometry: the initial panels of the first pass,
/// which is what a request usually costs.
pub fn typical_evaluations(
    light: &Light,
    geometry: &Geometry,
    roughness: &Roughness,
    limits: &QuadratureLimits,
) -> usize {
    let w = || lobe_width_deg(roughness);
    match *light {
        Light::Collimated => 1,
        Light::Extended(ExtendedSource {
            incidence_range_deg: [p1, p2],
            azimuth_range_deg: [a, b],
            ..
        }) => {
            let w = w();
            let psi = panels_for(p2 - p1, w, limits.max_panels_1d) * POINTS_PER_PANEL;
            if a == b {
                psi
            } else {
                let s = geometry.incidence_deg().to_radians().sin().max(1e-3);
                psi.min(limits.max_panels_2d * POINTS_PER_PANEL)
                    * panels_for(s * (b - a), w, limits.max_panels_2d)
                    * POINTS_PER_PANEL
            }
        }
        Light::Point(PointSource {
            distance,
            sample_radius,
        }) => {
            let p = panels_for(
                2.0 * sample_radius,
                w().to_radians() * distance,
                limits.max_panels_2d,
            ) * POINTS_PER_PANEL;
            p * p
        }
    }
}

#[cfg(test)]
mod tests;

//! The pure reflectance model of docs/model.md: no I/O, no async, no
//! allocation beyond what an integral needs. One module per part of the
//! model:
//!
//! * [`geometry`] — frame, directions, half vector, G (Eq. 18);
//! * [`distribution`] — roughness m∥, m⊥, σ, the stroke frame (Eq. 19) and D (Eq. 8 / normalised Beckmann);
//! * [`fresnel`] — F (Eq. 13, 14, 17);
//! * [`varnish`] — the clear layer: n_v constant or Cauchy, refraction and transmittance (Eq. 20–25);
//! * [`layers`] — absorbing layers under the varnish: tinted lacquer, transparent inks, A(λ);
//! * [`mod@print`] — halftone inks: Demichel's overprint areas, opaque white with Saunderson's correction;
//! * [`overlay`] — layers and print over the metal as the two per-wavelength terms they add;
//! * [`real`] and [`mod@lobe`] — the lobe D·G·T over the cosines, written once for f64 and f32;
//! * [`brdf`] — the assembled BRDF, bare (Eq. 7) and varnished (Eq. 26), both variants, per wavelength;
//! * [`batch`] — the same BRDF for many geometries at once, vectorised;
//! * [`fast`] and [`fresnel_fit`] — `precision: "fast"`: f32 lanes, F as a Chebyshev series, a certified bound;
//! * [`light`] — collimated, extended (Eq. 27–32) and point sources;
//! * [`quadrature`] — the adaptive Gauss–Kronrod rule the sources integrate with.

pub mod batch;
pub mod brdf;
pub mod distribution;
pub mod fast;
pub mod fresnel;
pub mod fresnel_fit;
pub mod geometry;
pub mod layers;
pub mod light;
pub mod lobe;
pub mod overlay;
pub mod print;
pub mod quadrature;
pub mod real;
pub mod varnish;

pub use brdf::{lobe, IndexSamples, Lobe, Model, SpectralTerms, Surface};
pub use distribution::Roughness;
pub use geometry::{Direction, Geometry, Pair};
pub use light::{
    ExtendedMethod, ExtendedSource, Light, LightReport, PointSource, QuadratureLimits, Weighting,
};
pub use varnish::{Varnish, VarnishIndex};

/// A model value the physics forbids, refused by the constructors of the
/// model's types.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// A slope r.m.s. that is not positive and finite.
    #[error("{name} = {value} must be a positive, finite slope r.m.s.")]
    Roughness {
        /// `m_parallel` or `m_perpendicular` (`m` when isotropic).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A stroke azimuth that is not finite.
    #[error("the stroke azimuth {0}° must be finite")]
    StrokeAzimuth(f64),
    /// An angle of a geometry outside its range, or not a number.
    #[error("{name} = {value} must lie in [{min}, {max}] degrees")]
    Angle {
        /// `incidence_deg`, `observation_deg` or `azimuth_deg`.
        name: &'static str,
        /// The value given.
        value: f64,
        /// The range's lower end.
        min: f64,
        /// The range's upper end.
        max: f64,
    },
    /// An extended source's incidence range [ψ1, ψ2] that is not ordered
    /// within [0°, 90°].
    #[error("the incidence range {0:?} must satisfy 0 ≤ ψ1 ≤ ψ2 ≤ 90 degrees")]
    IncidenceRange([f64; 2]),
    /// An extended source's azimuth range [Φ1, Φ2] that does not contain the
    /// central ray's Φ = 0 within [−180°, 180°].
    #[error("the azimuth range {0:?} must satisfy -180 ≤ Φ1 ≤ 0 ≤ Φ2 ≤ 180 degrees")]
    AzimuthRange([f64; 2]),
    /// A point source's distance that is not positive and finite.
    #[error("the point source's distance {0} must be positive and finite")]
    Distance(f64),
    /// A disc sample's radius that is negative or reaches the point
    /// source's distance.
    #[error("the sample radius {radius} must be ≥ 0 and smaller than the distance {distance}")]
    SampleRadius {
        /// R.
        radius: f64,
        /// d.
        distance: f64,
    },
    /// Index samples of unequal lengths.
    #[error("{wavelengths} wavelengths need as many n and κ (got {n} and {kappa})")]
    IndexLengths {
        /// Wavelengths given.
        wavelengths: usize,
        /// n values given.
        n: usize,
        /// κ values given.
        kappa: usize,
    },
    /// A wavelength that is not positive and finite, or an n or κ that is
    /// negative or not finite.
    #[error("{what}[{at}] = {value} must be finite and ≥ 0 (a wavelength > 0)")]
    Index {
        /// `wavelength`, `n` or `κ`.
        what: &'static str,
        /// Its position.
        at: usize,
        /// The value given.
        value: f64,
    },
    /// A varnish index below 1 (at some wavelength) or not finite.
    #[error("the varnish index {0:?} must be finite and at least 1 at every wavelength (Cauchy: a ≥ 1, b ≥ 0)")]
    VarnishIndex(VarnishIndex),
    /// More inks than [`print::MAX_INKS`].
    #[error("{0} inks: a print has at most 8 (256 overprints)")]
    Inks(usize),
    /// An ink's coverage outside [0, 1].
    #[error("ink {at}'s coverage {value} must lie in [0, 1]")]
    Coverage {
        /// The ink's position.
        at: usize,
        /// The value given.
        value: f64,
    },
    /// An ink's spectrum of another length than the others'.
    #[error("ink {at} has {got} values where the print's wavelengths are {expected}")]
    InkSamples {
        /// The ink's position.
        at: usize,
        /// Values given.
        got: usize,
        /// Values expected.
        expected: usize,
    },
    /// An optical depth that is negative or not finite, or an albedo
    /// outside [0, 1].
    #[error("ink {at} has the value {value}: an optical depth must be finite and ≥ 0, an albedo in [0, 1]")]
    InkValue {
        /// The ink's position.
        at: usize,
        /// The value given.
        value: f64,
    },
}

//! The pure reflectance model of MODEL.md: no I/O, no async, no allocation
//! beyond what an integral needs. One module per part of the spec:
//!
//! * [`geometry`] — frame, directions, half vector, refraction, G (Eq. 18);
//! * [`distribution`] — roughness m∥, m⊥, σ (Eq. 19) and D (Eq. 8 / normalised Beckmann);
//! * [`fresnel`] — F (Eq. 13, 14, 17) and the varnish transmittances;
//! * [`varnish`] — the clear layer, n_v constant or Cauchy (Eq. 20–25);
//! * [`brdf`] — the assembled BRDF, bare (Eq. 7) and varnished (Eq. 26), both variants;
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
pub mod light;
pub mod quadrature;
pub mod varnish;

pub use brdf::{lobe, IndexSamples, Lobe, Model, SpectralTerms, Surface};
pub use distribution::Roughness;
pub use geometry::{Direction, Pair};
pub use light::{ExtendedMethod, Geometry, Light, LightReport, QuadratureLimits, Weighting};
pub use varnish::{Varnish, VarnishIndex};

//! # Glint
//!
//! Spectral reflectance of varnished, brushed metal under extended light: an
//! extension of Cook–Torrance (Beckmann D, V-cavity G, complex Fresnel F),
//! evaluated per wavelength on measured n(λ) + iκ(λ) tables, served over HTTP.
//! `docs/model.md` states every equation, with the paper's numbers ("A
//! Prediction Model for Reflection on Varnished Metallic Plates", EPFL); doc
//! comments cite its sections and those numbers.
//!
//! # Layout
//!
//! * [`model`] — the pure physics core (no I/O, no async), split as docs/model.md is;
//! * [`spectral`] — the compiled-in metal database and wavelength grids;
//! * [`engine`] — a request's plan, its strategy and its evaluation over geometries × wavelengths;
//! * [`parallel`] — blocks of work on the calling thread or across the pool;
//! * [`color`] — colour from BRDFs: CIE observers and illuminants, the viewing
//!   of a request and its cache, CIELAB, sRGB, colour differences;
//! * [`fit`] — bounded least squares, the solver that fits a scene to measurements;
//! * [`formats`] — formats besides JSON: CGATS.17 and CxF3 (written, and read as measurements), NumPy `.npy`, PNG;
//! * [`api`] — the HTTP shell (axum): request parsing, validation, errors, routes;
//! * [`cli`] — `glint serve`, `glint eval` and `glint bench` ([`mod@bench`]);
//! * [`health`] — `glint health`, the container's health check.

//! # Example
//!
//! The BRDF of the paper's iron (2.29 + 3.37i) under a 1.5 varnish, m = 0.03,
//! at the mirror direction of 17° incidence, at one wavelength:
//!
//! ```
//! use glint::model::{IndexSamples, Model, Pair, Roughness, SpectralTerms, Varnish};
//!
//! let varnish = Varnish::constant(1.5).unwrap();
//! let terms = SpectralTerms::new(
//!     &IndexSamples::new(vec![650.0], vec![2.29], vec![3.37]).unwrap(),
//!     Some(&varnish),
//! );
//! let mut brdf = [0.0];
//! terms.accumulate(
//!     &Pair::in_plane_deg(17.0, 17.0, 0.0),
//!     &Roughness::isotropic(0.03).unwrap(),
//!     Model::Physical,
//!     1.0,
//!     &mut brdf,
//! );
//! // At the mirror direction H = N inside the varnish too: D_n = 1/(π m²),
//! // G = 1, so f = T_s(17°)² F(ψ_v) / (4 π m² cos²ψ_v n_v²) with
//! // ψ_v = asin(sin 17°/1.5) = 11.24°, T_s = 0.9599 and F = 0.4658 for
//! // N/n_v = 1.527 + 2.247i: 17.53 sr⁻¹.
//! assert!((brdf[0] - 17.53).abs() < 0.01, "{}", brdf[0]);
//! ```

#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod api;
pub mod bench;
pub mod cache_stats;
pub mod cli;
pub mod color;
pub mod engine;
pub mod fit;
pub mod formats;
pub mod health;
pub mod model;
pub mod parallel;
pub mod render;
pub mod server;
pub mod spectral;

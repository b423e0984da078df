//! # Glint
//!
//! Spectral reflectance of varnished, brushed metal under extended light: an
//! extension of Cook–Torrance (Beckmann D, V-cavity G, complex Fresnel F),
//! evaluated per wavelength on measured n(λ) + iκ(λ) tables, served over HTTP.
//! `MODEL.md` (in the project's shared specification) is the contract for
//! every equation; doc comments cite its sections and the paper's equation
//! numbers.
//!
//! # Layout
//!
//! * [`model`] — the pure physics core (no I/O, no async), split as MODEL.md is;
//! * [`spectral`] — the compiled-in metal database and wavelength grids;
//! * [`engine`] — a request's plan and its evaluation over geometries × wavelengths;
//! * [`api`] — the HTTP shell (axum): request parsing, validation, errors, routes;
//! * [`cli`] — `glint serve`, `glint eval` and `glint bench` ([`bench`]).

#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod api;
pub mod bench;
pub mod cli;
pub mod color;
pub mod engine;
pub mod model;
pub mod spectral;

//! Output formats other than JSON, written from core types (no HTTP):
//!
//! * [`cgats`] — CGATS.17 text (ANSI CGATS.17-2009) and the colour tables of
//!   `/v1/color` and `/v1/multiangle` in it;
//! * [`cxf`] — CxF3 XML (the X-Rite core schema 3.0.018): the documents of
//!   `/v1/color` and `/v1/multiangle`, and a reader of multi-angle
//!   measurements;
//! * [`npy`] — NumPy `.npy` arrays for `/v1/brdf`.

pub mod cgats;
pub mod cxf;
pub mod npy;
pub mod png;

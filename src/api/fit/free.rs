//! The free parameters of a fit: their bounds and starts, a scene's
//! spectral terms and roughness at a parameter vector, and the fitted
//! scene as JSON (openapi/glint.yaml §"POST /v1/fit").

use serde_json::{json, Value as Json};

use super::super::coating::Coating;
use super::super::error::ApiError;
use super::super::json::{choice, Value};
use super::super::request::{Material, Scene};
use crate::fit::Parameter;
use crate::model::{IndexSamples, Roughness, SpectralTerms, Varnish};
use crate::spectral::{arange, Spectrum};

/// The names `free` accepts.
pub const NAMES: [&str; 8] = [
    "m",
    "m_parallel",
    "m_perpendicular",
    "stroke_azimuth_deg",
    "varnish_index",
    "layer_optical_depth",
    "metal",
    "nk_scale",
];

/// Slopes a fit may reach: Beckmann roughness from a near mirror to a
/// matte surface.
const SLOPE: Parameter = Parameter { lo: 0.002, hi: 1.0 };
/// Strokes are the same turned by 180°: σ in (−90°, 90°].
const STROKE: Parameter = Parameter {
    lo: -90.0,
    hi: 90.0,
};
/// Clear lacquers and varnishes.
const VARNISH: Parameter = Parameter { lo: 1.0, hi: 2.5 };
/// A basis coefficient of the fitted layer's optical depth.
const DEPTH: Parameter = Parameter { lo: 0.0, hi: 5.0 };
/// A scale factor of n or κ.
const SCALE: Parameter = Parameter { lo: 0.5, hi: 2.0 };

/// Centres of the layer's optical-depth basis, nm: raised cosines
/// cos²(π(λ − c)/200) 100 nm either side of each, flat beyond the first
/// and the last, so that they sum to 1 at every wavelength and τ(λ) =
/// Σ c_k B_k(λ) ≥ 0 is smooth (C¹).
pub const LAYER_BASIS_NM: [f64; 4] = [400.0, 500.0, 600.0, 700.0];
/// The fitted layer is the table of τ every 5 nm over the CIE range, the
/// same in the fit and in the scene it returns.
const LAYER_TABLE: (f64, f64, f64) = (360.0, 830.0, 5.0);

/// B_k(λ).
pub fn layer_basis(k: usize, lambda_nm: f64) -> f64 {
    let c = LAYER_BASIS_NM[k];
    let last = LAYER_BASIS_NM.len() - 1;
    if (k == 0 && lambda_nm <= c) || (k == last && lambda_nm >= c) {
        return 1.0;
    }
    let d = (lambda_nm - c) / 100.0;
    if d.abs() >= 1.0 {
        0.0
    } else {
        (std::f64::consts::FRAC_PI_2 * d).cos().powi(2)
    }
}

/// What a parameter of the vector sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Slot {
    /// Isotropic m.
    M,
    /// m∥.
    MParallel,
    /// m⊥.
    MPerpendicular,
    /// σ, degrees.
    Stroke,
    /// Constant n_v.
    VarnishIndex,
    /// Coefficient k of the layer's optical depth.
    Layer(usize),
    /// Scale of n.
    NScale,
    /// Scale of κ.
    KScale,
}

impl Slot {
    /// The parameter's name in the answer.
    pub fn name(&self) -> String {
        match self {
            Slot::M => "m".into(),
            Slot::MParallel => "m_parallel".into(),
            Slot::MPerpendicular => "m_perpendicular".into(),
            Slot::Stroke => "stroke_azimuth_deg".into(),
            Slot::VarnishIndex => "varnish_index".into(),
            Slot::Layer(k) => format!("layer_optical_depth_{}nm", LAYER_BASIS_NM[*k]),
            Slot::NScale => "n_scale".into(),
            Slot::KScale => "k_scale".into(),
        }
    }
}

/// The free parameters of a request, in vector order, with their bounds
/// and three deterministic starts each (the scene's value first).
#[derive(Debug, Clone)]
pub struct Free {
    /// What each component sets.
    pub slots: Vec<Slot>,
    /// Bounds of each.
    pub bounds: Vec<Parameter>,
    /// Starts: `starts[s][k]` is start s of parameter k.
    pub starts: Vec<Vec<f64>>,
    /// The metal is chosen among database ids.
    pub metal: bool,
}

/// σ folded into (−90°, 90°].
fn fold_stroke(sigma: f64) -> f64 {
    let s = (sigma + 90.0).rem_euclid(180.0) - 90.0;
    if s == -90.0 {
        90.0
    } else {
        s
    }
}

impl Free {
    /// Reads `free` against the starting `scene`: every name known and
    /// given once, and only combinations the scene can take.
    pub fn parse(v: &Value, scene: &Scene) -> Result<Free, ApiError> {
        let list = v.as_array().ok_or_else(|| {
            ApiError::invalid(
                "free",
                format!(
                    "free must be a list of parameter names, some of {}",
                    NAMES.join(", ")
                ),
            )
        })?;
        let mut names: Vec<&'static str> = Vec::new();
        for (i, item) in list.iter().enumerate() {
            let name = choice(item, &format!("free[{i}]"), &NAMES)?;
            if names.contains(&name) {
                return Err(ApiError::invalid(
                    format!("free[{i}]"),
                    format!("{name} is listed twice"),
                ));
            }
            names.push(name);
        }
        let has = |n: &str| names.contains(&n);
        if names.is_empty() {
            return Err(ApiError::invalid(
                "free",
                "free lists no parameter: name at least one",
            ));
        }
        let r = scene.surface.roughness;
        let refuse = |message: &str| Err(ApiError::invalid("free", message.to_string()));
        if has("m") && (has("m_parallel") || has("m_perpendicular") || has("stroke_azimuth_deg")) {
            return refuse("m (isotropic) and m_parallel, m_perpendicular or stroke_azimuth_deg (brushed) cannot both be free");
        }
        if has("m") && !r.is_isotropic() {
            return refuse("m is the isotropic slope, but the scene's roughness is brushed: free m_parallel and m_perpendicular instead");
        }
        if has("stroke_azimuth_deg")
            && r.is_isotropic()
            && !(has("m_parallel") || has("m_perpendicular"))
        {
            return refuse("stroke_azimuth_deg needs brushed roughness: give the scene m_parallel ≠ m_perpendicular, or free them too");
        }
        if has("metal") && has("nk_scale") {
            return refuse("metal (a database id, each tried) and nk_scale (one table scaled) cannot both be free");
        }
        if has("varnish_index")
            && scene
                .surface
                .varnish
                .is_some_and(|v| v.constant_index().is_none())
        {
            return refuse("varnish_index fits a constant index, but the scene's varnish is dispersive (cauchy): give it a constant index");
        }
        if has("layer_optical_depth") && scene.surface.varnish.is_none() && !has("varnish_index") {
            return refuse("layer_optical_depth fits a layer in the varnish, but the scene has none: give it a varnish, or free varnish_index too");
        }
        let mut free = Free {
            slots: Vec::new(),
            bounds: Vec::new(),
            starts: vec![Vec::new(); 3],
            metal: has("metal"),
        };
        let mut push = |slot: Slot, bounds: Parameter, starts: [f64; 3]| {
            free.slots.push(slot);
            free.bounds.push(bounds);
            for (s, x) in free.starts.iter_mut().zip(starts) {
                s.push(x.clamp(bounds.lo, bounds.hi));
            }
        };
        if has("m") {
            push(Slot::M, SLOPE, [r.m_par(), 0.05, 0.3]);
        }
        let brushed = has("m_parallel") || has("m_perpendicular") || has("stroke_azimuth_deg");
        if has("m_parallel") {
            push(Slot::MParallel, SLOPE, [r.m_par(), 0.05, 0.25]);
        }
        if has("m_perpendicular") {
            push(Slot::MPerpendicular, SLOPE, [r.m_perp(), 0.25, 0.05]);
        }
        if brushed && has("stroke_azimuth_deg") {
            let s = fold_stroke(r.stroke_azimuth_deg());
            push(
                Slot::Stroke,
                STROKE,
                [s, fold_stroke(s + 45.0), fold_stroke(s - 45.0)],
            );
        }
        if has("varnish_index") {
            let given = scene
                .surface
                .varnish
                .and_then(|v| v.constant_index())
                .unwrap_or(1.5);
            push(Slot::VarnishIndex, VARNISH, [given, 1.4, 1.7]);
        }
        if has("layer_optical_depth") {
            for k in 0..LAYER_BASIS_NM.len() {
                push(Slot::Layer(k), DEPTH, [0.0, 0.1, 0.5]);
            }
        }
        if has("nk_scale") {
            push(Slot::NScale, SCALE, [1.0, 0.8, 1.25]);
            push(Slot::KScale, SCALE, [1.0, 1.2, 0.85]);
        }
        Ok(free)
    }

    /// The first start with its free slopes (m, or m∥ and m⊥ in the
    /// first start's ratio) set to each of 12 values from 0.005 to 1 evenly
    /// in log m; empty when no slope is free.
    pub fn slope_scan(&self) -> Vec<Vec<f64>> {
        let slopes: Vec<usize> = (0..self.slots.len())
            .filter(|&k| {
                matches!(
                    self.slots[k],
                    Slot::M | Slot::MParallel | Slot::MPerpendicular
                )
            })
            .collect();
        if slopes.is_empty() {
            return Vec::new();
        }
        let first = &self.starts[0];
        // Their geometric mean is set; their ratios are kept.
        let mean = slopes.iter().map(|&k| first[k].ln()).sum::<f64>() / slopes.len() as f64;
        const N: usize = 12;
        let (lo, hi) = (0.005f64.ln(), 1.0f64.ln());
        (0..N)
            .map(|i| {
                let target = lo + (hi - lo) * i as f64 / (N - 1) as f64;
                let mut x = first.clone();
                for &k in &slopes {
                    let b = self.bounds[k];
                    x[k] = (first[k].ln() - mean + target).exp().clamp(b.lo, b.hi);
                }
                x
            })
            .collect()
    }

    /// The value of `slot` in `x`, if free.
    fn get(&self, x: &[f64], slot: Slot) -> Option<f64> {
        self.slots.iter().position(|s| *s == slot).map(|k| x[k])
    }

    /// The surface's roughness at `x`.
    pub fn roughness(&self, base: &Roughness, x: &[f64]) -> Result<Roughness, ApiError> {
        if let Some(m) = self.get(x, Slot::M) {
            return Ok(Roughness::isotropic(m)?);
        }
        let m_par = self.get(x, Slot::MParallel).unwrap_or(base.m_par());
        let m_perp = self.get(x, Slot::MPerpendicular).unwrap_or(base.m_perp());
        let sigma = self
            .get(x, Slot::Stroke)
            .unwrap_or(base.stroke_azimuth_deg());
        Ok(Roughness::anisotropic(m_par, m_perp, sigma)?)
    }

    /// The varnish at `x`.
    pub fn varnish(&self, base: Option<Varnish>, x: &[f64]) -> Result<Option<Varnish>, ApiError> {
        match self.get(x, Slot::VarnishIndex) {
            Some(n_v) => Ok(Some(Varnish::constant(n_v)?)),
            None => Ok(base),
        }
    }

    /// The fitted layer's optical depth at `x`, as the table the scene
    /// carries; `None` when it is not free.
    pub fn layer(&self, x: &[f64]) -> Option<Spectrum> {
        let first = self
            .slots
            .iter()
            .position(|s| matches!(s, Slot::Layer(_)))?;
        let coefficients = &x[first..first + LAYER_BASIS_NM.len()];
        let (start, stop, step) = LAYER_TABLE;
        let wavelengths_nm = arange(start, stop, step);
        let values = wavelengths_nm
            .iter()
            .map(|&l| {
                coefficients
                    .iter()
                    .enumerate()
                    .map(|(k, c)| c * layer_basis(k, l))
                    .sum::<f64>()
            })
            .collect();
        Some(Spectrum::Table {
            wavelengths_nm,
            values,
        })
    }

    /// The (n, κ) scales at `x`: (1, 1) when not free.
    pub fn scales(&self, x: &[f64]) -> (f64, f64) {
        (
            self.get(x, Slot::NScale).unwrap_or(1.0),
            self.get(x, Slot::KScale).unwrap_or(1.0),
        )
    }

    /// The scene's spectral terms at `x` on the wavelengths of `index`
    /// (the metal's n + iκ there, unscaled).
    pub fn terms(
        &self,
        index: &IndexSamples,
        scene: &Scene,
        x: &[f64],
    ) -> Result<SpectralTerms, ApiError> {
        let (sn, sk) = self.scales(x);
        let scaled;
        let index = if (sn, sk) == (1.0, 1.0) {
            index
        } else {
            scaled = IndexSamples::new(
                index.wavelengths_nm().to_vec(),
                index.n().iter().map(|n| n * sn).collect(),
                index.kappa().iter().map(|k| k * sk).collect(),
            )?;
            &scaled
        };
        let varnish = self.varnish(scene.surface.varnish, x)?;
        let terms = SpectralTerms::new(index, varnish.as_ref());
        let coating = self.coating(&scene.coating, x);
        let overlay = coating.overlay(index.wavelengths_nm(), &terms.varnish_indices())?;
        Ok(terms.with_overlay(overlay))
    }

    /// The scene's coating with the fitted layer under its other layers'
    /// last (the layers multiply: their order does not matter).
    pub fn coating(&self, base: &Coating, x: &[f64]) -> Coating {
        match self.layer(x) {
            Some(tau) => base.with_layer("varnish.layers (fitted)", tau),
            None => base.clone(),
        }
    }

    /// The request's `scene` with the fitted values written in: ready to be
    /// posted to /v1/color, /v1/multiangle or /v1/render.
    pub fn fitted_scene(
        &self,
        scene: &Json,
        x: &[f64],
        material: &Material,
        metal_id: Option<&str>,
    ) -> Json {
        let mut out = scene.clone();
        // A null member is an absent one (openapi/glint.yaml, "Requests"):
        // dropped, so that a fitted value can take its place.
        strip_nulls(&mut out);
        let Some(obj) = out.as_object_mut() else {
            return out;
        };
        if let Some(m) = self.get(x, Slot::M) {
            obj.insert("roughness".into(), json!({"m": m}));
        } else if self
            .slots
            .iter()
            .any(|s| matches!(s, Slot::MParallel | Slot::MPerpendicular | Slot::Stroke))
        {
            let r = obj.entry("roughness").or_insert_with(|| json!({}));
            if let Some(r) = r.as_object_mut() {
                // An isotropic start becomes brushed.
                let m = r.remove("m");
                for (slot, key) in [
                    (Slot::MParallel, "m_parallel"),
                    (Slot::MPerpendicular, "m_perpendicular"),
                    (Slot::Stroke, "stroke_azimuth_deg"),
                ] {
                    match self.get(x, slot) {
                        Some(v) => {
                            r.insert(key.into(), json!(v));
                        }
                        None => {
                            if let Some(m) = &m {
                                if key != "stroke_azimuth_deg" {
                                    r.insert(key.into(), m.clone());
                                }
                            }
                        }
                    }
                }
            }
        }
        if let Some(n_v) = self.get(x, Slot::VarnishIndex) {
            let v = obj.entry("varnish").or_insert_with(|| json!({}));
            if let Some(v) = v.as_object_mut() {
                v.insert("index".into(), json!(n_v));
            }
        }
        if let Some(Spectrum::Table {
            wavelengths_nm,
            values,
        }) = self.layer(x)
        {
            if let Some(v) = obj.get_mut("varnish").and_then(|v| v.as_object_mut()) {
                let layers = v.entry("layers").or_insert_with(|| json!([]));
                if let Some(list) = layers.as_array_mut() {
                    list.push(json!({"optical_depth": {"wavelengths_nm": wavelengths_nm, "values": values}}));
                }
            }
        }
        let (sn, sk) = self.scales(x);
        if let Some(id) = metal_id {
            obj.insert("material".into(), json!({"metal": id}));
        } else if self.slots.contains(&Slot::NScale) {
            let scaled = match material {
                Material::Constant { n, kappa } => json!({"n": n * sn, "k": kappa * sk}),
                Material::Metal(t) => json!({"nk": {
                    "wavelengths_nm": t.wavelengths_nm,
                    "n": t.n.iter().map(|n| n * sn).collect::<Vec<_>>(),
                    "k": t.kappa.iter().map(|k| k * sk).collect::<Vec<_>>(),
                }}),
                Material::Custom(t) => json!({"nk": {
                    "wavelengths_nm": t.wavelengths_nm,
                    "n": t.n.iter().map(|n| n * sn).collect::<Vec<_>>(),
                    "k": t.kappa.iter().map(|k| k * sk).collect::<Vec<_>>(),
                }}),
            };
            obj.insert("material".into(), scaled);
        }
        out
    }
}

/// `v` without its null members, at every depth.
fn strip_nulls(v: &mut Json) {
    match v {
        Json::Object(m) => {
            m.retain(|_, x| !x.is_null());
            m.values_mut().for_each(strip_nulls);
        }
        Json::Array(a) => a.iter_mut().for_each(strip_nulls),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The basis sums to 1 at every wavelength (a flat layer is one
    /// coefficient repeated), is non-negative, and is C¹ at its knots.
    #[test]
    fn the_layer_basis_is_a_smooth_partition_of_unity() {
        for l in arange(300.0, 900.0, 0.5) {
            let sum: f64 = (0..4).map(|k| layer_basis(k, l)).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{l}: {sum}");
            assert!((0..4).all(|k| layer_basis(k, l) >= 0.0));
        }
        // cos²(π/4) = 1/2 halfway between two centres.
        assert!((layer_basis(1, 550.0) - 0.5).abs() < 1e-15);
        assert!((layer_basis(2, 550.0) - 0.5).abs() < 1e-15);
        // Zero slope on both sides of a centre (C¹): a central difference.
        let h = 1e-4;
        let slope = (layer_basis(1, 500.0 + h) - layer_basis(1, 500.0 - h)) / (2.0 * h);
        assert!(slope.abs() < 1e-9, "{slope}");
        assert_eq!(layer_basis(0, 380.0), 1.0);
        assert_eq!(layer_basis(3, 800.0), 1.0);
        assert_eq!(layer_basis(0, 550.0), 0.0);
    }

    #[test]
    fn nulls_are_dropped_at_every_depth() {
        let mut v = json!({"a": null, "b": {"c": null, "d": 1}, "e": [{"f": null}, null]});
        strip_nulls(&mut v);
        assert_eq!(v, json!({"b": {"d": 1}, "e": [{}, null]}));
    }

    /// Twelve slopes evenly in log m from 0.005 to 1, brushed ones keeping
    /// the first start's ratio m∥/m⊥; only the slopes change.
    #[test]
    fn the_slope_scan_spans_the_slopes_in_log() {
        let free = Free {
            slots: vec![Slot::MParallel, Slot::MPerpendicular, Slot::VarnishIndex],
            bounds: vec![SLOPE, SLOPE, VARNISH],
            starts: vec![
                vec![0.05, 0.2, 1.5],
                vec![0.1, 0.1, 1.4],
                vec![0.2, 0.05, 1.7],
            ],
            metal: false,
        };
        let scan = free.slope_scan();
        assert_eq!(scan.len(), 12);
        for (i, x) in scan.iter().enumerate() {
            let mean = (x[0] * x[1]).sqrt();
            let want = (0.005f64.ln() + (1.0f64.ln() - 0.005f64.ln()) * i as f64 / 11.0).exp();
            if x[0] > SLOPE.lo && x[1] < SLOPE.hi && x[0] < SLOPE.hi {
                assert!((mean / want - 1.0).abs() < 1e-12, "{i}: {x:?}");
                assert!((x[1] / x[0] - 4.0).abs() < 1e-12, "{i}: {x:?}");
            }
            assert!(x.iter().take(2).all(|m| (SLOPE.lo..=SLOPE.hi).contains(m)));
            assert_eq!(x[2], 1.5);
        }
        let none = Free {
            slots: vec![Slot::VarnishIndex],
            bounds: vec![VARNISH],
            starts: vec![vec![1.5]; 3],
            metal: false,
        };
        assert!(none.slope_scan().is_empty());
    }

    #[test]
    fn strokes_fold_into_a_half_turn() {
        assert_eq!(fold_stroke(0.0), 0.0);
        assert_eq!(fold_stroke(135.0), -45.0);
        assert_eq!(fold_stroke(-90.0), 90.0);
        assert_eq!(fold_stroke(270.0), 90.0);
        assert_eq!(fold_stroke(-100.0), 80.0);
    }
}

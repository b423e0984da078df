//! What lies on the metal under the varnish's surface, sampled on a
//! request's wavelengths: absorbing layers ([`super::layers`]) and a print
//! ([`super::print`]). Together they turn the metal's BRDF f_metal(λ) into
//!
//! f(λ) = m(λ) · f_metal(λ) + w(λ),
//!
//! where, at one geometry and wavelength, m ∈ [0, 1] is the metal's share —
//! the Demichel mixture of its overprints' absorptions — and w ≥ 0 the
//! opaque inks' diffuse BRDF. Both depend on the geometry only through the
//! mean surface's refracted cosines and the varnish's transmittances, not
//! on the facets, so they are computed apart from the lobe, once per
//! geometry and wavelength, and every path of the engine (exact, batch,
//! shared F, fast, every ray of a light integral) applies them the same way
//! ([`Overlay::for_each`]).
//!
//! The sum over the 2^k overprints S of Demichel's areas a_S times f_S is
//! evaluated in k steps, ink by ink in printing order, without forming the
//! overprints: a transparent ink i of coverage c multiplies every component
//! of the area so far by (1 − c) + c·A_i (the screens are independent, so
//! each component is covered on the fraction c); an opaque ink multiplies
//! them by 1 − c and adds its own component, c · f_white. Expanding the
//! products gives exactly Σ_S a_S f_S (the tests check it against the sum
//! over overprints written out); the layers, above every ink, multiply the
//! whole by their A.

use super::geometry::Pair;
use super::layers::{absorption, path_factor, Layers};
use super::print::{internal_diffuse_reflectance, saunderson, InkLayer, Print};
use super::varnish::Interface;

/// The layers and print of a request on its wavelengths.
#[derive(Debug, Clone, PartialEq)]
pub struct Overlay {
    /// n_v at each wavelength (1 for bare metal).
    n_v: Vec<f64>,
    /// Its interfaces; one when n_v is the same at every wavelength.
    interfaces: Vec<Interface>,
    /// The layers' summed optical depth per wavelength; `None` without
    /// layers.
    layers: Option<Vec<f64>>,
    /// How many layers there are.
    layer_count: usize,
    /// The print's overprints of non-zero area, by ink name.
    overprints: Vec<NamedOverprint>,
    /// The inks, in printing order (empty without a print).
    inks: Vec<SampledInk>,
    /// r_i per wavelength when an opaque ink is printed, else empty.
    r_i: Vec<f64>,
}

/// An overprint of non-zero area, for the plan.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NamedOverprint {
    /// The inks printed there, in printing order (none: the bare metal).
    pub inks: Vec<String>,
    /// Its Demichel area fraction.
    pub area: f64,
}

#[derive(Debug, Clone, PartialEq)]
struct SampledInk {
    coverage: f64,
    opaque: bool,
    /// τ(λ) or ρ(λ).
    values: Vec<f64>,
}

impl Overlay {
    /// The overlay of `layers` (the summed optical depth per wavelength) and
    /// `print` over metal under a varnish of index `n_v[j]` at wavelength j
    /// (1 without a varnish); `None` when neither is given, since then the
    /// BRDF is the metal's alone.
    ///
    /// # Panics
    /// When a spectrum's length is not the number of wavelengths.
    pub fn new(n_v: &[f64], layers: Option<Layers>, print: Option<&Print>) -> Option<Self> {
        if layers.is_none() && print.is_none_or(|p| p.inks().is_empty()) {
            return None;
        }
        let nl = n_v.len();
        let layer_count = layers.as_ref().map_or(0, |l| l.count);
        let layers = layers.map(|l| l.optical_depth);
        if let Some(tau) = &layers {
            assert_eq!(tau.len(), nl, "one optical depth per wavelength");
        }
        let overprints = print.map_or_else(Vec::new, |p| {
            p.overprints()
                .into_iter()
                .map(|o| NamedOverprint {
                    inks: (0..p.inks().len())
                        .filter(|i| o.inks >> i & 1 == 1)
                        .map(|i| p.inks()[i].name.clone())
                        .collect(),
                    area: o.area,
                })
                .collect()
        });
        let inks: Vec<SampledInk> = print
            .map(|p| p.inks())
            .unwrap_or_default()
            .iter()
            .map(|ink| {
                assert_eq!(ink.layer.values().len(), nl, "one value per wavelength");
                SampledInk {
                    coverage: ink.coverage,
                    opaque: matches!(ink.layer, InkLayer::Opaque(_)),
                    values: ink.layer.values().to_vec(),
                }
            })
            .collect();
        let r_i = if inks.iter().any(|i| i.opaque) {
            n_v.iter()
                .map(|&n| internal_diffuse_reflectance(n))
                .collect()
        } else {
            Vec::new()
        };
        let constant = n_v.windows(2).all(|w| w[0] == w[1]);
        let interface = |n: f64| {
            if n == 1.0 {
                Interface::NONE
            } else {
                Interface::new(n)
            }
        };
        let interfaces = if constant {
            n_v.first().map(|&n| interface(n)).into_iter().collect()
        } else {
            n_v.iter().map(|&n| interface(n)).collect()
        };
        Some(Overlay {
            n_v: n_v.to_vec(),
            interfaces,
            layers,
            layer_count,
            overprints,
            inks,
            r_i,
        })
    }

    /// How many absorbing layers there are.
    pub fn layer_count(&self) -> usize {
        self.layer_count
    }

    /// The print's overprints of non-zero area (empty without a print).
    pub fn overprints(&self) -> &[NamedOverprint] {
        &self.overprints
    }

    /// Whether an opaque ink adds a diffuse term w > 0 (then the BRDF is
    /// not zero where the metal's lobe is).
    pub fn has_diffuse(&self) -> bool {
        self.inks.iter().any(|i| i.opaque && i.coverage > 0.0)
    }

    /// The same layers and inks at other coverages, one per ink in printing
    /// order (a pixel of an artwork's coverage maps).
    ///
    /// # Panics
    /// When `coverages` is not one per ink.
    pub fn with_coverages(&self, coverages: &[f64]) -> Overlay {
        assert_eq!(coverages.len(), self.inks.len(), "one coverage per ink");
        let mut overlay = self.clone();
        for (ink, &c) in overlay.inks.iter_mut().zip(coverages) {
            ink.coverage = c;
        }
        overlay
    }

    /// The inks' coverages, in printing order.
    pub fn coverages(&self) -> Vec<f64> {
        self.inks.iter().map(|i| i.coverage).collect()
    }

    /// The layers' smallest and largest optical depth over the wavelengths.
    pub fn optical_depth_range(&self) -> Option<[f64; 2]> {
        self.layers.as_ref().map(|tau| {
            tau.iter()
                .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], &t| {
                    [lo.min(t), hi.max(t)]
                })
        })
    }

    /// Calls `f(j, m_j, w_j)` for every wavelength j at the air pair `pair`:
    /// the metal's share m and the opaque inks' BRDF w of the module
    /// documentation, so that the BRDF there is m · f_metal + w.
    #[inline]
    pub fn for_each(&self, pair: &Pair, mut f: impl FnMut(usize, f64, f64)) {
        // The refracted cosines and the transmittances: once when n_v is
        // the same at every wavelength.
        let crossing = |i: &Interface| {
            let (cos_light, t_light) = i.enter(pair.cos_light);
            let (cos_view, t_view) = i.enter(pair.cos_view);
            (
                path_factor(cos_light, cos_view),
                t_light * pair.cos_light,
                t_view * pair.cos_view,
            )
        };
        let shared = (self.interfaces.len() == 1).then(|| crossing(&self.interfaces[0]));
        for j in 0..self.n_v.len() {
            let (path, t_light, t_view) = shared.unwrap_or_else(|| crossing(&self.interfaces[j]));
            let (mut metal, mut diffuse) = (1.0, 0.0);
            for ink in &self.inks {
                let c = ink.coverage;
                // An ink printed nowhere changes nothing ((1 − 0) + 0·A = 1).
                if c == 0.0 {
                    continue;
                }
                if ink.opaque {
                    let white =
                        saunderson(t_light, t_view, ink.values[j], self.n_v[j], self.r_i[j]);
                    diffuse = diffuse * (1.0 - c) + c * white;
                    metal *= 1.0 - c;
                } else {
                    let t = (1.0 - c) + c * absorption(ink.values[j], path);
                    metal *= t;
                    diffuse *= t;
                }
            }
            if let Some(tau) = &self.layers {
                let a = absorption(tau[j], path);
                metal *= a;
                diffuse *= a;
            }
            f(j, metal, diffuse);
        }
    }

    /// Turns the metal's BRDF `row` (one slot per wavelength) at `pair`
    /// into the area's, m · f_metal + w; returns the largest m and w, which
    /// bound what the overlay does to a value known only up to a bound.
    pub fn apply_row(&self, pair: &Pair, row: &mut [f64]) -> (f64, f64) {
        debug_assert_eq!(row.len(), self.n_v.len());
        let (mut m_max, mut w_max) = (0.0f64, 0.0f64);
        self.for_each(pair, |j, m, w| {
            row[j] = row[j] * m + w;
            m_max = m_max.max(m);
            w_max = w_max.max(w);
        });
        (m_max, w_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::print::{demichel_area, Ink};
    use crate::model::varnish::dielectric_transmittance;
    use std::f64::consts::PI;

    fn ink(name: &str, coverage: f64, layer: InkLayer) -> Ink {
        Ink {
            name: name.into(),
            coverage,
            layer,
        }
    }

    fn layers(optical_depth: Vec<f64>) -> Layers {
        Layers {
            count: 1,
            optical_depth,
        }
    }

    fn terms(overlay: &Overlay, pair: &Pair) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        overlay.for_each(pair, |_, m, w| out.push((m, w)));
        out
    }

    #[test]
    fn nothing_over_the_metal_is_no_overlay() {
        assert_eq!(Overlay::new(&[1.5], None, None), None);
        assert_eq!(
            Overlay::new(&[1.5], None, Some(&Print::new(vec![]).unwrap())),
            None
        );
    }

    #[test]
    fn a_clear_layer_changes_nothing_and_normal_incidence_gives_e_to_the_minus_two_tau() {
        let normal = Pair::in_plane_deg(0.0, 0.0, 0.0);
        let clear = Overlay::new(&[1.5, 1.5], Some(layers(vec![0.0, 0.0])), None).unwrap();
        assert_eq!(terms(&clear, &normal), [(1.0, 0.0), (1.0, 0.0)]);
        // Under n_v = 1.5 the refracted directions are normal too.
        let tinted = Overlay::new(&[1.5, 1.5], Some(layers(vec![0.2, 1.5])), None).unwrap();
        let t = terms(&tinted, &normal);
        assert!(
            (t[0].0 - (-0.4f64).exp()).abs() < 1e-16 && (t[1].0 - (-3.0f64).exp()).abs() < 1e-16
        );
        assert_eq!(tinted.optical_depth_range(), Some([0.2, 1.5]));
    }

    #[test]
    fn off_normal_the_path_is_that_of_the_refracted_directions() {
        // ψ = 60°, θ = 30° under n_v = 1.5: sin ψ_v = sin ψ/1.5.
        let pair = Pair::in_plane_deg(60.0, 30.0, 180.0);
        let n_v = 1.5f64;
        let cos_v = |deg: f64| (1.0 - (deg.to_radians().sin() / n_v).powi(2)).sqrt();
        let tau = 0.7;
        let o = Overlay::new(&[n_v], Some(layers(vec![tau])), None).unwrap();
        let expected = (-tau * (1.0 / cos_v(60.0) + 1.0 / cos_v(30.0))).exp();
        assert!((terms(&o, &pair)[0].0 - expected).abs() < 1e-15);
        // Bare metal takes the air angles, and A → 0 at grazing.
        let bare = Overlay::new(&[1.0], Some(layers(vec![tau])), None).unwrap();
        let expected = (-tau * (1.0 / 0.5 + 1.0 / 30f64.to_radians().cos())).exp();
        assert!((terms(&bare, &pair)[0].0 - expected).abs() < 1e-15);
        assert_eq!(
            terms(&bare, &Pair::in_plane_deg(90.0, 30.0, 180.0))[0].0,
            0.0
        );
        // Continuously: at 89.9°, 1/cos ψ = 1/sin 0.1° ≈ 573 and A ≈ e^−402.
        let near = terms(&bare, &Pair::in_plane_deg(89.9, 30.0, 180.0))[0].0;
        // (90° − 89.9° is what the frame takes the cosine from.)
        let cos_psi = (90.0f64 - 89.9).to_radians().sin();
        let expected = (-tau * (1.0 / cos_psi + 1.0 / 30f64.to_radians().cos())).exp();
        assert!(
            near > 0.0 && (near - expected).abs() < 1e-12 * expected,
            "{near:e}"
        );
    }

    /// The overlay against Σ_S a_S f_S written out over every overprint:
    /// the metal under S's transparent inks, or the topmost opaque ink of S
    /// under the transparent inks printed after it, all under the layers.
    #[test]
    fn the_mixture_is_the_demichel_sum_over_overprints() {
        let n_v = 1.5;
        let r_i = internal_diffuse_reflectance(n_v);
        let inks = vec![
            ink("cyan", 0.35, InkLayer::Transparent(vec![0.8])),
            ink("white", 0.6, InkLayer::Opaque(vec![0.85])),
            ink("yellow", 0.45, InkLayer::Transparent(vec![0.3])),
            // A second opaque ink hides the first where both are printed.
            ink("grey", 0.3, InkLayer::Opaque(vec![0.4])),
            ink("magenta", 1.0, InkLayer::Transparent(vec![0.5])),
        ];
        let print = Print::new(inks.clone()).unwrap();
        let layer_tau = 0.1;
        let overlay = Overlay::new(&[n_v], Some(layers(vec![layer_tau])), Some(&print)).unwrap();
        for (psi, theta, phi) in [(0.0, 0.0, 0.0), (45.0, 30.0, 180.0), (70.0, 80.0, 40.0)] {
            let pair = Pair::in_plane_deg(psi, theta, phi);
            let cos_v = |deg: f64| {
                let s: f64 = deg.to_radians().sin() / n_v;
                (1.0 - s * s).sqrt()
            };
            let path = 1.0 / cos_v(psi) + 1.0 / cos_v(theta);
            let t_l = dielectric_transmittance(pair.cos_light, n_v);
            let t_v = dielectric_transmittance(pair.cos_view, n_v);
            let white = |rho: f64| t_l * t_v * rho / (PI * n_v * n_v * (1.0 - rho * r_i));
            let coverages: Vec<f64> = inks.iter().map(|i| i.coverage).collect();
            let (mut metal, mut diffuse) = (0.0, 0.0);
            for s in 0..1u32 << inks.len() {
                let a_s = demichel_area(&coverages, s);
                let printed: Vec<usize> = (0..inks.len()).filter(|i| s >> i & 1 == 1).collect();
                let top_opaque = printed
                    .iter()
                    .rev()
                    .find(|&&i| matches!(inks[i].layer, InkLayer::Opaque(_)));
                let above = |from: usize| -> f64 {
                    printed
                        .iter()
                        .filter(|&&i| i > from || from == usize::MAX)
                        .filter_map(|&i| match &inks[i].layer {
                            InkLayer::Transparent(t) => Some(t[0]),
                            InkLayer::Opaque(_) => None,
                        })
                        .sum::<f64>()
                };
                match top_opaque {
                    None => metal += a_s * (-(above(usize::MAX) + layer_tau) * path).exp(),
                    Some(&o) => {
                        let rho = inks[o].layer.values()[0];
                        diffuse += a_s * white(rho) * (-(above(o) + layer_tau) * path).exp()
                    }
                }
            }
            let got = terms(&overlay, &pair)[0];
            assert!(
                (got.0 - metal).abs() < 1e-15,
                "{psi} {theta}: {} vs {metal}",
                got.0
            );
            assert!(
                (got.1 - diffuse).abs() < 1e-15,
                "{psi} {theta}: {} vs {diffuse}",
                got.1
            );
            assert!(diffuse > 0.0 && metal > 0.0);
        }
    }

    #[test]
    fn coverages_of_zero_and_one_are_the_pure_cases() {
        let pair = Pair::in_plane_deg(30.0, 20.0, 180.0);
        let pure = Overlay::new(&[1.5], Some(layers(vec![0.4])), None).unwrap();
        let full = Print::new(vec![
            ink("y", 1.0, InkLayer::Transparent(vec![0.4])),
            ink("none", 0.0, InkLayer::Opaque(vec![0.9])),
        ])
        .unwrap();
        let printed = Overlay::new(&[1.5], None, Some(&full)).unwrap();
        assert_eq!(terms(&printed, &pair), terms(&pure, &pair));
        // The coverages in printing order (what an artwork's maps replace),
        // and changed: the full yellow at none and the white at full.
        assert_eq!(printed.coverages(), [1.0, 0.0]);
        let swapped = printed.with_coverages(&[0.0, 1.0]);
        assert_eq!(swapped.coverages(), [0.0, 1.0]);
        let as_printed = Print::new(vec![
            ink("y", 0.0, InkLayer::Transparent(vec![0.4])),
            ink("none", 1.0, InkLayer::Opaque(vec![0.9])),
        ])
        .unwrap();
        let direct = Overlay::new(&[1.5], None, Some(&as_printed)).unwrap();
        assert_eq!(terms(&swapped, &pair), terms(&direct, &pair));
        assert_eq!(
            terms(&swapped, &pair)[0].0,
            0.0,
            "the white hides the metal"
        );
        // Nothing printed at all (c = 0): the bare metal.
        let none = Print::new(vec![ink("y", 0.0, InkLayer::Transparent(vec![0.4]))]).unwrap();
        let o = Overlay::new(&[1.5], None, Some(&none)).unwrap();
        assert_eq!(terms(&o, &pair), [(1.0, 0.0)]);
        // A full opaque white hides the metal; with ρ = 0 the area is black.
        let black = Print::new(vec![ink("w", 1.0, InkLayer::Opaque(vec![0.0]))]).unwrap();
        let o = Overlay::new(&[1.5], None, Some(&black)).unwrap();
        assert_eq!(terms(&o, &pair), [(0.0, 0.0)]);
        // …and a bare white is ρ/π at every geometry.
        let white = Print::new(vec![ink("w", 1.0, InkLayer::Opaque(vec![0.7]))]).unwrap();
        let o = Overlay::new(&[1.0], None, Some(&white)).unwrap();
        assert_eq!(terms(&o, &pair), [(0.0, 0.7 / PI)]);
    }

    /// What the plan reports of an overlay: its layers, its overprints of
    /// non-zero area by name with Demichel's areas worked by hand, and
    /// whether an opaque ink adds a diffuse term.
    #[test]
    fn the_plan_sees_the_layers_the_overprints_and_the_diffuse_term() {
        let two = Layers {
            count: 2,
            optical_depth: vec![0.3],
        };
        let print = Print::new(vec![
            ink("yellow", 0.4, InkLayer::Transparent(vec![0.5])),
            ink("white", 0.5, InkLayer::Opaque(vec![0.8])),
        ])
        .unwrap();
        let o = Overlay::new(&[1.5], Some(two), Some(&print)).unwrap();
        assert_eq!(o.layer_count(), 2);
        let named = |inks: &[&str], area: f64| NamedOverprint {
            inks: inks.iter().map(|s| s.to_string()).collect(),
            area,
        };
        // a_S = Π c · Π (1 − c): 0.6·0.5, 0.4·0.5, 0.6·0.5, 0.4·0.5.
        let want = [
            named(&[], 0.3),
            named(&["yellow"], 0.2),
            named(&["white"], 0.3),
            named(&["yellow", "white"], 0.2),
        ];
        assert_eq!(o.overprints().len(), want.len());
        for (got, want) in o.overprints().iter().zip(&want) {
            assert_eq!(got.inks, want.inks);
            assert!((got.area - want.area).abs() < 1e-15, "{got:?}");
        }
        assert!(o.has_diffuse());
        // The white not printed, or only a transparent ink: no diffuse term;
        // a print's zero-area overprints are not listed.
        let unprinted = o.with_coverages(&[1.0, 0.0]);
        assert!(!unprinted.has_diffuse());
        let full_yellow =
            Print::new(vec![ink("yellow", 1.0, InkLayer::Transparent(vec![0.5]))]).unwrap();
        let o = Overlay::new(&[1.5], None, Some(&full_yellow)).unwrap();
        assert!(!o.has_diffuse());
        assert_eq!(o.layer_count(), 0);
        assert_eq!(o.overprints().len(), 1);
        assert_eq!(o.overprints()[0].inks, ["yellow"]);
        assert_eq!(o.overprints()[0].area, 1.0);
    }

    #[test]
    fn a_dispersive_varnish_refracts_per_wavelength() {
        let pair = Pair::in_plane_deg(50.0, 10.0, 180.0);
        let n_v = [1.4, 1.6];
        let o = Overlay::new(&n_v, Some(layers(vec![0.5, 0.5])), None).unwrap();
        let t = terms(&o, &pair);
        for (j, &n) in n_v.iter().enumerate() {
            let one = Overlay::new(&[n], Some(layers(vec![0.5])), None).unwrap();
            assert_eq!(t[j], terms(&one, &pair)[0]);
        }
        assert!(
            t[0].0 < t[1].0,
            "a higher index bends the path closer to the normal"
        );
    }

    #[test]
    fn apply_row_mixes_the_metal_and_reports_its_largest_terms() {
        let print = Print::new(vec![ink("w", 0.5, InkLayer::Opaque(vec![0.8, 0.4]))]).unwrap();
        let o = Overlay::new(&[1.0, 1.0], None, Some(&print)).unwrap();
        let mut row = [2.0, 4.0];
        let (m, w) = o.apply_row(&Pair::in_plane_deg(10.0, 10.0, 180.0), &mut row);
        for (got, expected) in row.iter().zip([1.0 + 0.4 / PI, 2.0 + 0.2 / PI]) {
            assert!((got - expected).abs() < 1e-15, "{got} {expected}");
        }
        assert_eq!(m, 0.5);
        assert!((w - 0.4 / PI).abs() < 1e-16);
        assert!(o.has_diffuse());
    }
}

//! Globally adaptive Gauss–Kronrod (G7, K15) quadrature of vector-valued
//! integrands (one component per wavelength), used by the light sources of
//! docs/model.md §"Light that is not collimated".
//!
//! The interval with the largest error estimate is bisected until every
//! component's summed error estimate |K15 − G7| is below `rel_tol` times the
//! magnitude of that component's integral, or the evaluation budget is spent.
//! Nested calls give 2-D integrals.
//!
//! Reference: R. Piessens et al., *QUADPACK* (1983), routine QAG; nodes and
//! weights from there (15-point Kronrod extension of the 7-point Gauss rule).

use std::sync::atomic::{AtomicBool, Ordering};

#[allow(clippy::excessive_precision)] // the published digits, rounded by the compiler
/// Kronrod nodes on [0, 1] (the rule is symmetric); odd indices 1, 3, 5 and
/// the centre (index 7) are the Gauss nodes.
const XGK: [f64; 8] = [
    0.991_455_371_120_812_639_206_854_697_526_329,
    0.949_107_912_342_758_524_526_189_684_047_851,
    0.864_864_423_359_769_072_789_712_788_640_926,
    0.741_531_185_599_394_439_863_864_773_280_788,
    0.586_087_235_467_691_130_294_144_845_693_013,
    0.405_845_151_377_397_166_906_606_412_076_961,
    0.207_784_955_007_898_467_600_689_403_773_245,
    0.000_000_000_000_000_000_000_000_000_000_000,
];
#[allow(clippy::excessive_precision)]
/// Kronrod weights, paired with `XGK`.
const WGK: [f64; 8] = [
    0.022_935_322_010_529_224_963_732_008_058_970,
    0.063_092_092_629_978_553_290_700_663_189_204,
    0.104_790_010_322_250_183_839_876_322_541_518,
    0.140_653_259_715_525_918_745_189_590_510_238,
    0.169_004_726_639_267_902_826_583_426_598_550,
    0.190_350_578_064_785_409_913_256_402_421_014,
    0.204_432_940_075_298_892_414_161_999_234_649,
    0.209_482_141_084_727_828_012_999_174_891_714,
];
#[allow(clippy::excessive_precision)]
/// Gauss weights for the nodes XGK[1], XGK[3], XGK[5], XGK[7].
const WG: [f64; 4] = [
    0.129_484_966_168_869_693_270_611_432_679_082,
    0.279_705_391_489_276_667_901_467_771_423_780,
    0.381_830_050_505_118_944_950_369_775_488_975,
    0.417_959_183_673_469_387_755_102_040_816_327,
];

/// Integrand evaluations per K15 panel.
pub const POINTS_PER_PANEL: usize = 15;

/// Outcome of one adaptive integration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QuadratureReport {
    /// Integrand evaluations used (for nested integrals: innermost ones).
    pub evaluations: usize,
    /// Largest relative error estimate over the components.
    pub estimated_rel_error: f64,
    /// False when the budget ran out before the tolerance was met.
    pub converged: bool,
}

struct Panel {
    a: f64,
    b: f64,
    integral: Vec<f64>,
    error: Vec<f64>,
}

/// Integrates the vector function `f` over [a, b], starting from
/// `initial_panels` equal panels (choose them no wider than the narrowest
/// feature of the integrand, so that the first pass cannot step over it).
///
/// `f(x, out)` must *add* its value at x into `out` (len = `dim`) and report
/// the work it did (1 for a plain evaluation, the inner report for a nested
/// integral). The integral is written into `result`.
pub fn integrate<F>(
    f: F,
    a: f64,
    b: f64,
    initial_panels: usize,
    rel_tol: f64,
    max_panels: usize,
    result: &mut [f64],
) -> QuadratureReport
where
    F: FnMut(f64, &mut [f64]) -> QuadratureReport,
{
    let stop = Stop {
        rel_tol,
        abs_floor: 0.0,
        max_panels,
        cancel: None,
    };
    integrate_until(f, a, b, initial_panels, &stop, result)
}

/// When an adaptive integral stops.
#[derive(Debug, Clone, Copy)]
pub struct Stop<'a> {
    /// Every component's error estimate below `rel_tol` times its value…
    pub rel_tol: f64,
    /// …or below this absolute floor (for the slices of a nested integral,
    /// whose accuracy matters relative to the whole, not to themselves).
    pub abs_floor: f64,
    /// At most this many panels.
    pub max_panels: usize,
    /// Stop at once (unconverged) when this is set: a cancelled request.
    pub cancel: Option<&'a AtomicBool>,
}

/// [`integrate`] with the full stopping rule of `stop`.
pub fn integrate_until<F>(
    mut f: F,
    a: f64,
    b: f64,
    initial_panels: usize,
    stop: &Stop,
    result: &mut [f64],
) -> QuadratureReport
where
    F: FnMut(f64, &mut [f64]) -> QuadratureReport,
{
    let Stop {
        rel_tol,
        abs_floor,
        max_panels,
        cancel,
    } = *stop;
    let dim = result.len();
    let mut report = QuadratureReport {
        converged: true,
        ..Default::default()
    };
    let mut scratch = vec![0.0; dim];
    let mut panels: Vec<Panel> = Vec::new();
    let initial_panels = initial_panels.clamp(1, max_panels.max(1));
    let width = (b - a) / initial_panels as f64;
    for i in 0..initial_panels {
        let pa = a + width * i as f64;
        let pb = if i + 1 == initial_panels {
            b
        } else {
            pa + width
        };
        panels.push(kronrod_panel(&mut f, pa, pb, &mut scratch, &mut report));
    }
    loop {
        // Totals and, per component, whether the tolerance is met.
        let mut total = vec![0.0; dim];
        let mut total_err = vec![0.0; dim];
        for p in &panels {
            for c in 0..dim {
                total[c] += p.integral[c];
                total_err[c] += p.error[c];
            }
        }
        // Relative to the value, or to the floor expressed as a value.
        let floor_value = abs_floor / rel_tol;
        let mut worst_rel = 0.0f64;
        for c in 0..dim {
            let rel = if total_err[c] == 0.0 {
                0.0
            } else {
                total_err[c] / total[c].abs().max(floor_value)
            };
            worst_rel = worst_rel.max(rel);
        }
        let cancelled = cancel.is_some_and(|c| c.load(Ordering::Relaxed));
        if worst_rel <= rel_tol || panels.len() >= max_panels || cancelled {
            result.copy_from_slice(&total);
            // Keep the worst of the nested integrals' estimates too.
            let own = if worst_rel.is_finite() {
                worst_rel
            } else {
                1.0
            };
            report.estimated_rel_error = report.estimated_rel_error.max(own);
            report.converged &= worst_rel <= rel_tol && !cancelled;
            return report;
        }
        // Bisect the panel that contributes most relative error.
        let (worst, _) = panels
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let e = (0..dim)
                    .map(|c| p.error[c] / total[c].abs().max(f64::MIN_POSITIVE))
                    .fold(0.0, f64::max);
                (i, e)
            })
            .fold((0, -1.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        let p = panels.swap_remove(worst);
        let mid = 0.5 * (p.a + p.b);
        if !(mid > p.a && mid < p.b) {
            // Cannot bisect further in floating point: accept the panel.
            panels.push(Panel {
                error: vec![0.0; dim],
                ..p
            });
            continue;
        }
        panels.push(kronrod_panel(&mut f, p.a, mid, &mut scratch, &mut report));
        panels.push(kronrod_panel(&mut f, mid, p.b, &mut scratch, &mut report));
    }
}

fn kronrod_panel<F>(
    f: &mut F,
    a: f64,
    b: f64,
    scratch: &mut [f64],
    report: &mut QuadratureReport,
) -> Panel
where
    F: FnMut(f64, &mut [f64]) -> QuadratureReport,
{
    let dim = scratch.len();
    let centre = 0.5 * (a + b);
    let half = 0.5 * (b - a);
    let mut kronrod = vec![0.0; dim];
    let mut gauss = vec![0.0; dim];
    let mut eval = |x: f64, scratch: &mut [f64], report: &mut QuadratureReport| {
        scratch.iter_mut().for_each(|s| *s = 0.0);
        let inner = f(x, scratch);
        report.evaluations += inner.evaluations;
        report.estimated_rel_error = report.estimated_rel_error.max(inner.estimated_rel_error);
        report.converged &= inner.converged;
    };
    for (j, (&x, &wk)) in XGK.iter().zip(&WGK).enumerate() {
        let gauss_weight = if j % 2 == 1 { Some(WG[j / 2]) } else { None };
        let nodes: &[f64] = if x == 0.0 { &[0.0] } else { &[-1.0, 1.0] };
        for &sign in nodes {
            eval(centre + sign * half * x, scratch, report);
            for c in 0..dim {
                kronrod[c] += wk * scratch[c];
                if let Some(wg) = gauss_weight {
                    gauss[c] += wg * scratch[c];
                }
            }
        }
    }
    let error = (0..dim)
        .map(|c| (half * (kronrod[c] - gauss[c])).abs())
        .collect();
    kronrod.iter_mut().for_each(|k| *k *= half);
    Panel {
        a,
        b,
        integral: kronrod,
        error,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plain(f: impl Fn(f64) -> Vec<f64>) -> impl FnMut(f64, &mut [f64]) -> QuadratureReport {
        move |x, out| {
            for (o, v) in out.iter_mut().zip(f(x)) {
                *o += v;
            }
            QuadratureReport {
                evaluations: 1,
                converged: true,
                ..Default::default()
            }
        }
    }

    #[test]
    fn weights_integrate_constants_exactly() {
        let k: f64 = 2.0 * WGK[..7].iter().sum::<f64>() + WGK[7];
        let g: f64 = 2.0 * WG[..3].iter().sum::<f64>() + WG[3];
        assert!((k - 2.0).abs() < 1e-15 && (g - 2.0).abs() < 1e-15);
    }

    #[test]
    fn integrates_polynomials_and_a_narrow_peak() {
        let mut out = [0.0; 2];
        let rep = integrate(
            plain(|x| vec![x.powi(5), x.cos()]),
            0.0,
            2.0,
            1,
            1e-12,
            100,
            &mut out,
        );
        assert!((out[0] - 64.0 / 6.0).abs() < 1e-12);
        assert!((out[1] - 2f64.sin()).abs() < 1e-12);
        assert_eq!(rep.evaluations, 15);
        assert!(rep.converged);

        // A Gaussian of width 1e-3 at `centre` in [0, 1] from `panels`
        // initial panels: ∫ = w √π.
        let w = 1e-3;
        let gaussian = |centre: f64, panels: usize| {
            let mut out = [0.0];
            let rep = integrate(
                plain(move |x| vec![(-((x - centre) / w).powi(2)).exp()]),
                0.0,
                1.0,
                panels,
                1e-10,
                10_000,
                &mut out,
            );
            (out[0], rep.converged)
        };
        let exact = w * std::f64::consts::PI.sqrt();
        let (got, converged) = gaussian(0.3, 500);
        assert!((got - exact).abs() < 1e-9 * exact, "{got} vs {exact}");
        assert!(converged);
        // The same at 1/3, where the nearest nodes of one panel over [0, 1]
        // (0.2971 and 0.3966) are 36 and 63 widths away: only the initial
        // panels, each two widths wide, can find it.
        let (got, _) = gaussian(1.0 / 3.0, 500);
        assert!((got - exact).abs() < 1e-9 * exact, "{got} vs {exact}");
        let (once, _) = gaussian(1.0 / 3.0, 1);
        assert!(once < 1e-100, "one panel misses it: {once}");
    }

    /// A panel that cannot be bisected in floating point is accepted, its
    /// error taken as 0: [1, 1 + 2⁻⁵²] is one ulp wide, so its midpoint is an
    /// end, and with f = 1 below 1 (the Kronrod nodes left of the centre
    /// round to 1 − 2⁻⁵³ or to 1) the Gauss and Kronrod sums differ, so the
    /// first estimate does not meet the tolerance. The integral must end
    /// after that one panel, converged, with a value of at most one ulp.
    /// A jump at 1/3 converges before its panel gets that narrow.
    #[test]
    fn a_panel_too_narrow_to_bisect_is_accepted() {
        let a = 1.0f64;
        let b = f64::from_bits(a.to_bits() + 1);
        let mut out = [0.0];
        let rep = integrate(
            plain(move |x| vec![if x < a { 1.0 } else { 0.0 }]),
            a,
            b,
            1,
            1e-10,
            100,
            &mut out,
        );
        assert!(rep.converged);
        assert_eq!(rep.evaluations, POINTS_PER_PANEL);
        assert!(out[0] > 0.0 && out[0] <= b - a, "{}", out[0]);
        let mut jump = [0.0];
        let rep = integrate(
            plain(|x| vec![if x < 1.0 / 3.0 { 0.0 } else { 1.0 }]),
            0.0,
            1.0,
            1,
            1e-15,
            10_000,
            &mut jump,
        );
        assert!(rep.converged);
        assert!((jump[0] - 2.0 / 3.0).abs() < 1e-15, "{}", jump[0]);
    }

    #[test]
    fn nested_integral_of_a_product() {
        // ∫₀¹ ∫₀² x y² dy dx = 1/2 · 8/3.
        let mut out = [0.0];
        let rep = integrate(
            |x, outer: &mut [f64]| {
                let mut inner = [0.0];
                let rep = integrate(
                    plain(move |y| vec![x * y * y]),
                    0.0,
                    2.0,
                    1,
                    1e-12,
                    50,
                    &mut inner,
                );
                outer[0] += inner[0];
                rep
            },
            0.0,
            1.0,
            1,
            1e-12,
            50,
            &mut out,
        );
        assert!((out[0] - 4.0 / 3.0).abs() < 1e-13);
        assert_eq!(rep.evaluations, 15 * 15);
    }

    /// The absolute floor stops the refinement once the error estimate is
    /// below it, whatever the value: a narrow peak off centre, whose first
    /// panel errs by e₁, stops there with a floor just above e₁ and is
    /// refined with one just below.
    #[test]
    fn an_absolute_floor_stops_at_its_error_not_relative_to_the_value() {
        let peak = |x: f64| vec![(-((x - 0.3) / 0.01).powi(2)).exp()];
        let once = |abs_floor: f64, max_panels: usize| {
            let stop = Stop {
                rel_tol: 1e-4,
                abs_floor,
                max_panels,
                cancel: None,
            };
            let mut out = [0.0];
            let rep = integrate_until(plain(peak), 0.0, 1.0, 1, &stop, &mut out);
            (rep, out[0])
        };
        let (first, value) = once(0.0, 1);
        let e1 = first.estimated_rel_error * value.abs();
        assert!(e1 > 1e-4 * value.abs(), "the first panel alone must not do");
        let (stopped, _) = once(1.01 * e1, 1000);
        assert!(stopped.converged);
        assert_eq!(stopped.evaluations, POINTS_PER_PANEL);
        let (refined, _) = once(0.99 * e1, 1000);
        assert!(refined.converged && refined.evaluations > POINTS_PER_PANEL);
    }

    /// The panel bisected is the one with the largest error relative to
    /// each component's integral: a faint component (1e-9) with a narrow
    /// peak beside a bright oscillating one. Ranked by absolute error the
    /// bright component would take the bisections long after it has met
    /// the tolerance, and the budget would run out.
    #[test]
    fn the_panel_bisected_has_the_largest_relative_error() {
        let (centre, width) = (0.2, 0.01);
        let f = |x: f64| {
            vec![
                1e-9 * (-((x - centre) / width).powi(2)).exp(),
                1.0 + 0.5 * (40.0 * x).sin(),
            ]
        };
        let mut out = [0.0; 2];
        // 12 panels do with the relative ranking; the absolute one takes 60.
        let rep = integrate(plain(f), 0.0, 1.0, 4, 1e-6, 24, &mut out);
        assert!(rep.converged, "{rep:?}");
        // The peak lies well inside [0, 1]: ∫ = w√π to far below 1e-6.
        let peak = 1e-9 * width * std::f64::consts::PI.sqrt();
        assert!((out[0] - peak).abs() <= 1e-6 * peak, "{} vs {peak}", out[0]);
        // ∫₀¹ 1 + 0.5 sin 40x dx = 1 + (1 − cos 40)/80.
        let smooth = 1.0 + (1.0 - 40f64.cos()) / 80.0;
        assert!((out[1] - smooth).abs() <= 1e-6 * smooth);
    }

    /// ∫₀¹ sin √x / (x + 10⁻⁹) dx at 1e-14 within 3 panels: a budget it
    /// cannot meet. Adds the value it reached to `out[0]`.
    fn out_of_budget(out: &mut [f64]) -> QuadratureReport {
        let mut value = [0.0];
        let rep = integrate(
            plain(|x| vec![x.abs().sqrt().sin() / (x + 1e-9)]),
            0.0,
            1.0,
            1,
            1e-14,
            3,
            &mut value,
        );
        out[0] += value[0];
        rep
    }

    #[test]
    fn reports_non_convergence_when_the_budget_runs_out() {
        let rep = out_of_budget(&mut [0.0]);
        assert!(!rep.converged);
        assert!(rep.estimated_rel_error > 1e-14);
    }

    /// An inner integral that runs out of budget leaves the outer one
    /// unconverged, however easily the outer rule meets its own tolerance.
    #[test]
    fn an_inner_integral_out_of_budget_leaves_the_outer_unconverged() {
        let mut out = [0.0];
        let rep = integrate(
            |_, outer: &mut [f64]| out_of_budget(outer),
            0.0,
            1.0,
            1,
            1e-3,
            50,
            &mut out,
        );
        assert!(!rep.converged);
        assert!(rep.estimated_rel_error > 1e-14);
    }
}

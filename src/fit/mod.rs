//! Bounded non-linear least squares: the solver behind `POST /v1/fit`
//! (docs/fit.md). Pure: no I/O, no knowledge of scenes; the caller gives
//! the residuals r(x) as a function of the free parameters.
//!
//! The minimiser is the `levenberg-marquardt` crate (MINPACK's LMDER). It
//! knows no bounds, so each parameter is solved for on the whole line as u
//! with x = lo + (hi − lo)·σ(u), σ the logistic function: every step stays
//! inside [lo, hi] and x = lo or hi only in the limit. The Jacobian is
//! taken by central differences in u (h = [`STEP_U`], error O(h²)), so the
//! residuals need not be differentiable in closed form.
//!
//! Uncertainties are the usual asymptotic ones (e.g. W. H. Press et al.,
//! *Numerical Recipes*, 3rd ed., §15.5): the covariance s²·(JᵀJ)⁻¹ with J the
//! Jacobian in x at the optimum and s² = Σr²/(m − p) the residual variance,
//! so a fit to data with independent noise of standard deviation σ in each
//! residual recovers each parameter within its uncertainty about 68 % of
//! the time. A parameter at a bound, or one the data do not determine
//! (JᵀJ singular), has none.

use std::cell::{Cell, RefCell};

use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{DMatrix, DVector, Dyn, Owned};

/// Central-difference step in the unbounded coordinate u.
pub const STEP_U: f64 = 1e-4;
/// |u| beyond which a parameter is at its bound: σ(±12) is 6e-6 from 0 or 1.
const AT_BOUND_U: f64 = 12.0;
/// Relative singular value below which JᵀJ is taken as singular.
const SINGULAR: f64 = 1e-10;
/// RMS residual below which a fit is exact: the minimiser is told the
/// residuals are zero, where its relative tests would otherwise chase
/// rounding until the budget runs out.
pub const EXACT_RMS: f64 = 1e-9;

/// One free parameter: where it starts and the interval it must stay in.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Parameter {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound, > lo.
    pub hi: f64,
}

impl Parameter {
    /// x of u.
    fn x(&self, u: f64) -> f64 {
        self.lo + (self.hi - self.lo) / (1.0 + (-u).exp())
    }

    /// dx/du.
    fn dx_du(&self, u: f64) -> f64 {
        let s = 1.0 / (1.0 + (-u).exp());
        (self.hi - self.lo) * s * (1.0 - s)
    }

    /// u of x, with x first moved 1e-6 of the interval inside it (a start
    /// on a bound would have u = ±∞).
    fn u(&self, x: f64) -> f64 {
        let w = self.hi - self.lo;
        let t = ((x - self.lo) / w).clamp(1e-6, 1.0 - 1e-6);
        (t / (1.0 - t)).ln()
    }
}

/// Why a fit stopped.
#[derive(Debug, Clone, PartialEq)]
pub struct Termination {
    /// The minimiser met its convergence test (relative reduction of Σr²
    /// or of the step below 1e-10, or residuals orthogonal to J).
    pub converged: bool,
    /// What happened, in words.
    pub reason: String,
}

/// The result of [`solve`].
#[derive(Debug, Clone)]
pub struct Solution {
    /// The parameters at the optimum.
    pub x: Vec<f64>,
    /// One standard uncertainty each; `None` at a bound or when the data do
    /// not determine it (or when m = p: no residual variance).
    pub uncertainty: Vec<Option<f64>>,
    /// Whether each parameter ended at a bound.
    pub at_bound: Vec<bool>,
    /// r at the optimum.
    pub residuals: Vec<f64>,
    /// Σr² at the optimum.
    pub sum_of_squares: f64,
    /// Evaluations of r, the Jacobian's included.
    pub evaluations: usize,
    /// Iterations (Jacobians) of the minimiser.
    pub iterations: usize,
    /// Why it stopped.
    pub termination: Termination,
}

/// The residual function r(x): m values, or the caller's error.
pub type Residuals<'a, E> = dyn Fn(&[f64]) -> Result<Vec<f64>, E> + 'a;

/// The problem as `levenberg-marquardt` sees it: u, the residual function
/// and the first error it returned (which stops the minimiser).
struct Problem<'a, E> {
    parameters: &'a [Parameter],
    u: DVector<f64>,
    residuals: &'a Residuals<'a, E>,
    error: RefCell<Option<E>>,
    evaluations: Cell<usize>,
    iterations: Cell<usize>,
    m: usize,
}

impl<E> Problem<'_, E> {
    fn x_of(&self, u: &DVector<f64>) -> Vec<f64> {
        self.parameters
            .iter()
            .zip(u.iter())
            .map(|(p, &u)| p.x(u))
            .collect()
    }

    /// r(x(u)), or `None` after storing the caller's error, or when r is
    /// not finite or has the wrong length.
    fn eval(&self, u: &DVector<f64>) -> Option<DVector<f64>> {
        if self.error.borrow().is_some() {
            return None;
        }
        self.evaluations.set(self.evaluations.get() + 1);
        match (self.residuals)(&self.x_of(u)) {
            Ok(r) if r.len() == self.m && r.iter().all(|v| v.is_finite()) => {
                Some(DVector::from_vec(r))
            }
            Ok(_) => None,
            Err(e) => {
                *self.error.borrow_mut() = Some(e);
                None
            }
        }
    }

    /// ∂r/∂u by central differences.
    fn jacobian_u(&self, u: &DVector<f64>) -> Option<DMatrix<f64>> {
        let mut j = DMatrix::zeros(self.m, u.len());
        for k in 0..u.len() {
            let (mut up, mut down) = (u.clone(), u.clone());
            up[k] += STEP_U;
            down[k] -= STEP_U;
            let d = (self.eval(&up)? - self.eval(&down)?) / (2.0 * STEP_U);
            j.set_column(k, &d);
        }
        Some(j)
    }
}

impl<E> LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_, E> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, u: &DVector<f64>) {
        self.u.copy_from(u);
    }

    fn params(&self) -> DVector<f64> {
        self.u.clone()
    }

    fn residuals(&self) -> Option<DVector<f64>> {
        let r = self.eval(&self.u)?;
        if r.norm_squared() <= EXACT_RMS * EXACT_RMS * self.m as f64 {
            return Some(DVector::zeros(self.m));
        }
        Some(r)
    }

    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.iterations.set(self.iterations.get() + 1);
        self.jacobian_u(&self.u)
    }
}

/// Minimises Σ r(x)² over x within `parameters`' bounds from `start`, with
/// at most max(`max_evaluations`, (p + 1)(2p + 1)) + 2p + 1 evaluations of
/// r: the minimiser's own, p + 1 per unit of patience, each followed by at
/// most one Jacobian of 2p, and a last residual and Jacobian at the optimum. `residuals` must give m values for every x in bounds;
/// its error stops the fit and is returned as is. Non-finite residuals are
/// a step the minimiser retreats from.
pub fn solve<E>(
    parameters: &[Parameter],
    start: &[f64],
    m: usize,
    residuals: &Residuals<'_, E>,
    max_evaluations: usize,
) -> Result<Solution, E> {
    assert_eq!(parameters.len(), start.len(), "one start per parameter");
    let p = parameters.len();
    let u0 = DVector::from_iterator(p, parameters.iter().zip(start).map(|(q, &x)| q.u(x)));
    let problem = Problem {
        parameters,
        u: u0,
        residuals,
        error: RefCell::new(None),
        evaluations: Cell::new(0),
        iterations: Cell::new(0),
        m,
    };
    // MINPACK counts patience in evaluations per parameter + 1; the
    // Jacobian's 2p evaluations are counted by the problem itself.
    let patience = (max_evaluations / (2 * p + 1).max(1) / (p + 1).max(1)).max(1);
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-10)
        .with_xtol(1e-10)
        .with_gtol(1e-12)
        .with_patience(patience)
        .minimize(problem);
    if let Some(e) = problem.error.take() {
        return Err(e);
    }
    let u = problem.u.clone();
    let x = problem.x_of(&u);
    let at_bound: Vec<bool> = u.iter().map(|v| v.abs() > AT_BOUND_U).collect();
    // The final residuals and Jacobian at the optimum (the minimiser's last
    // evaluation may have been a rejected step).
    let final_r = problem.eval(&u);
    let final_j = problem.jacobian_u(&u);
    let (r, j_u) = match (final_r, final_j, problem.error.take()) {
        (_, _, Some(e)) => return Err(e),
        (Some(r), Some(j), None) => (r, j),
        _ => {
            return Ok(Solution {
                uncertainty: vec![None; p],
                at_bound,
                residuals: vec![f64::NAN; 0],
                sum_of_squares: f64::INFINITY,
                evaluations: problem.evaluations.get(),
                iterations: problem.iterations.get(),
                termination: Termination {
                    converged: false,
                    reason: "the residuals are not finite at the last parameters".into(),
                },
                x,
            })
        }
    };
    let sum_of_squares = r.norm_squared();
    let uncertainty = uncertainties(parameters, &u, &j_u, sum_of_squares, &at_bound);
    let termination = termination(&report.termination);
    Ok(Solution {
        x,
        uncertainty,
        at_bound,
        residuals: r.iter().copied().collect(),
        sum_of_squares,
        evaluations: problem.evaluations.get(),
        iterations: problem.iterations.get(),
        termination,
    })
}

/// √diag(s²(JᵀJ)⁻¹) over the parameters inside their bounds, J in x
/// (J_u divided column by column by dx/du).
fn uncertainties(
    parameters: &[Parameter],
    u: &DVector<f64>,
    j_u: &DMatrix<f64>,
    sum_of_squares: f64,
    at_bound: &[bool],
) -> Vec<Option<f64>> {
    let (m, p) = j_u.shape();
    let inside: Vec<usize> = (0..p).filter(|&k| !at_bound[k]).collect();
    let mut out = vec![None; p];
    if inside.is_empty() || m <= inside.len() {
        return out;
    }
    let mut j = DMatrix::zeros(m, inside.len());
    for (c, &k) in inside.iter().enumerate() {
        j.set_column(c, &(j_u.column(k) / parameters[k].dx_du(u[k])));
    }
    let jtj = j.transpose() * &j;
    let svd = jtj.clone().svd(false, false);
    let largest = svd.singular_values.max();
    if largest.is_nan() || largest <= 0.0 || svd.singular_values.min() < SINGULAR * largest {
        return out;
    }
    let Some(inverse) = jtj.try_inverse() else {
        return out;
    };
    let s2 = sum_of_squares / (m - inside.len()) as f64;
    for (c, &k) in inside.iter().enumerate() {
        let v = s2 * inverse[(c, c)];
        out[k] = (v >= 0.0 && v.is_finite()).then(|| v.sqrt());
    }
    out
}

fn termination(t: &TerminationReason) -> Termination {
    let (converged, reason) = match t {
        TerminationReason::ResidualsZero => (
            true,
            format!("the fit is exact: the RMS residual is below {EXACT_RMS:e}"),
        ),
        TerminationReason::Orthogonal => (
            true,
            "the residuals are orthogonal to the Jacobian's columns (gradient below 1e-12)".into(),
        ),
        TerminationReason::Converged { ftol, xtol } => (
            true,
            match (ftol, xtol) {
                (true, true) => "Σr² and the step both changed by less than 1e-10 (relative)",
                (true, false) => "Σr² changed by less than 1e-10 (relative)",
                _ => "the step changed the parameters by less than 1e-10 (relative)",
            }
            .into(),
        ),
        TerminationReason::LostPatience => (
            false,
            "the evaluation budget ran out before convergence".into(),
        ),
        TerminationReason::NoImprovementPossible(what) => (
            true,
            format!("no further improvement is possible in floating point ({what})"),
        ),
        other => (false, format!("{other:?}")),
    };
    Termination { converged, reason }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A straight line y = a + b·t through points with known noise: the
    /// least-squares a, b and their standard errors have closed forms
    /// (linear regression: Var b = s²/Σ(t − t̄)², Var a = s²(1/n + t̄²/Σ(t − t̄)²)),
    /// which the bounded, numerically differentiated solver must reproduce.
    #[test]
    fn a_straight_line_and_its_standard_errors() {
        let t = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0];
        let noise = [0.1, -0.2, 0.05, 0.15, -0.1, 0.0];
        let y: Vec<f64> = t
            .iter()
            .zip(noise)
            .map(|(t, e)| 1.0 + 0.5 * t + e)
            .collect();
        let residuals = |x: &[f64]| -> Result<Vec<f64>, ()> {
            Ok(t.iter().zip(&y).map(|(t, y)| x[0] + x[1] * t - y).collect())
        };
        let bounds = [
            Parameter {
                lo: -10.0,
                hi: 10.0,
            },
            Parameter { lo: -5.0, hi: 5.0 },
        ];
        let s = solve(&bounds, &[0.0, 0.0], 6, &residuals, 2000).unwrap();
        let n = t.len() as f64;
        let t_mean = t.iter().sum::<f64>() / n;
        let y_mean = y.iter().sum::<f64>() / n;
        let sxx: f64 = t.iter().map(|t| (t - t_mean).powi(2)).sum();
        let sxy: f64 = t
            .iter()
            .zip(&y)
            .map(|(t, y)| (t - t_mean) * (y - y_mean))
            .sum();
        let b = sxy / sxx;
        let a = y_mean - b * t_mean;
        let sse: f64 = t.iter().zip(&y).map(|(t, y)| (y - a - b * t).powi(2)).sum();
        let s2 = sse / (n - 2.0);
        assert!(
            (s.x[0] - a).abs() < 1e-7 && (s.x[1] - b).abs() < 1e-7,
            "{:?}",
            s.x
        );
        assert!((s.sum_of_squares - sse).abs() < 1e-10);
        let ua = (s2 * (1.0 / n + t_mean * t_mean / sxx)).sqrt();
        let ub = (s2 / sxx).sqrt();
        assert!((s.uncertainty[0].unwrap() - ua).abs() < 1e-6 * ua);
        assert!((s.uncertainty[1].unwrap() - ub).abs() < 1e-6 * ub);
        assert!(s.termination.converged, "{:?}", s.termination);
    }

    /// The optimum of an unconstrained x = 3 held in [0, 1]: the fit ends
    /// on the bound, which it reports, with no uncertainty there.
    #[test]
    fn a_bound_holds_and_is_reported() {
        let residuals = |x: &[f64]| -> Result<Vec<f64>, ()> { Ok(vec![x[0] - 3.0, x[1] - 0.25]) };
        let bounds = [
            Parameter { lo: 0.0, hi: 1.0 },
            Parameter { lo: 0.0, hi: 1.0 },
        ];
        let s = solve(&bounds, &[0.5, 0.5], 2, &residuals, 5000).unwrap();
        assert!(s.x[0] <= 1.0 && s.x[0] > 1.0 - 1e-4, "{}", s.x[0]);
        assert!((s.x[1] - 0.25).abs() < 1e-8);
        assert_eq!(s.at_bound, vec![true, false]);
        assert_eq!(s.uncertainty[0], None);
    }

    /// Rosenbrock's valley, r = (10(y − x²), 1 − x): a curved problem with
    /// its minimum at (1, 1).
    fn rosenbrock(x: &[f64]) -> Result<Vec<f64>, ()> {
        Ok(vec![10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0]])
    }

    const ROSENBROCK_BOUNDS: [Parameter; 2] = [
        Parameter { lo: -3.0, hi: 3.0 },
        Parameter { lo: -3.0, hi: 3.0 },
    ];

    /// The minimiser follows Rosenbrock's valley to (1, 1).
    #[test]
    fn rosenbrock_converges() {
        let s = solve(&ROSENBROCK_BOUNDS, &[-1.2, 1.0], 2, &rosenbrock, 20_000).unwrap();
        assert!(
            (s.x[0] - 1.0).abs() < 1e-6 && (s.x[1] - 1.0).abs() < 1e-6,
            "{:?}",
            s.x
        );
    }

    /// The caller's error stops the fit and comes back unchanged; a budget
    /// too small to converge says so.
    #[test]
    fn errors_and_budgets() {
        let failing = |x: &[f64]| -> Result<Vec<f64>, &'static str> {
            if x[0] > 0.6 {
                Err("cancelled")
            } else {
                Ok(vec![x[0] - 0.9])
            }
        };
        let bounds = [Parameter { lo: 0.0, hi: 1.0 }];
        assert_eq!(
            solve(&bounds, &[0.5], 1, &failing, 1000).unwrap_err(),
            "cancelled"
        );
        let s = solve(&ROSENBROCK_BOUNDS, &[-1.2, 1.0], 2, &rosenbrock, 6).unwrap();
        assert!(!s.termination.converged, "{:?}", s.termination);
        // max(6, 3·5) + 2·2 + 1.
        assert!(s.evaluations <= 20, "{}", s.evaluations);
    }

    /// The data cannot tell two parameters apart when only their sum
    /// matters: no uncertainty is claimed for either.
    #[test]
    fn an_undetermined_pair_has_no_uncertainty() {
        let residuals = |x: &[f64]| -> Result<Vec<f64>, ()> {
            Ok(vec![
                x[0] + x[1] - 1.0,
                x[0] + x[1] - 1.2,
                x[0] + x[1] - 0.9,
            ])
        };
        let bounds = [
            Parameter { lo: -5.0, hi: 5.0 },
            Parameter { lo: -5.0, hi: 5.0 },
        ];
        let s = solve(&bounds, &[0.0, 0.0], 3, &residuals, 2000).unwrap();
        assert!((s.x[0] + s.x[1] - 31.0 / 30.0).abs() < 1e-7);
        assert_eq!(s.uncertainty, vec![None, None]);
    }
}

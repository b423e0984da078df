//! The angular frame of docs/model.md §"Frame and angles", the half vector and the
//! geometric attenuation G of Eq. (18).
//!
//! Everything here is wavelength-independent: it is computed once per geometry
//! and shared by every wavelength of a request.
//!
//! The numerically delicate quantities follow docs/model.md §"Numerics": cosines of
//! angles near 90° come from the complement, the unnormalised half vector
//! h = L + E carries its x component in a cancellation-free form near the
//! mirror direction, cos ψ′ = |h|/2, and tan²α = (h_x² + h_y²)/h_z².

use super::real::Real;
use super::ModelError;

/// A unit direction above (or on) the surface, with its normal component kept
/// separately so that it stays exact at grazing angles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Direction {
    /// Tangential x component.
    pub x: f64,
    /// Tangential y component.
    pub y: f64,
    /// Normal component z = cos of the polar angle, in [0, 1].
    pub cos: f64,
}

impl Direction {
    /// Direction of polar angle `theta_deg` ∈ [0°, 90°] and azimuth `phi_deg`,
    /// E = (sin θ cos φ, sin θ sin φ, cos θ).
    pub fn from_polar_deg(theta_deg: f64, phi_deg: f64) -> Self {
        let (sin_theta, cos_theta) = sin_cos_polar_deg(theta_deg);
        let (sin_phi, cos_phi) = sin_cos_azimuth_deg(phi_deg);
        Direction {
            x: sin_theta * cos_phi,
            y: sin_theta * sin_phi,
            cos: cos_theta,
        }
    }

    /// Builds a direction from a (not necessarily normalised) vector with z ≥ 0.
    pub fn from_vector(v: [f64; 3]) -> Self {
        let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        Direction {
            x: v[0] / norm,
            y: v[1] / norm,
            cos: (v[2] / norm).clamp(0.0, 1.0),
        }
    }
}

/// sin and cos of a polar angle in degrees, the cosine from the complement
/// (90° − θ is exact in floating point), so cos 90° = 0 exactly and cos θ keeps
/// full relative precision near grazing.
pub fn sin_cos_polar_deg(theta_deg: f64) -> (f64, f64) {
    let sin = theta_deg.to_radians().sin();
    let cos = (90.0 - theta_deg).to_radians().sin();
    (sin, cos)
}

/// An azimuth reduced to (−180°, 180°] without rounding: `%` is exact, and
/// so is adding or subtracting 360° to the remainder when it is needed.
pub fn reduce_azimuth_deg(phi_deg: f64) -> f64 {
    let r = phi_deg % 360.0;
    if r > 180.0 {
        r - 360.0
    } else if r <= -180.0 {
        r + 360.0
    } else {
        r
    }
}

/// sin and cos of an azimuth in degrees, exact at multiples of 90° and with
/// full relative precision near every one of them: the angle is reduced in
/// degrees (exactly) to within 45° of a multiple of 90° before converting to
/// radians, so that a small offset from an axis stays small.
pub fn sin_cos_azimuth_deg(phi_deg: f64) -> (f64, f64) {
    let r = reduce_azimuth_deg(phi_deg);
    let a = r.abs();
    let sign = if r < 0.0 { -1.0 } else { 1.0 };
    let (s, c) = if a <= 45.0 {
        a.to_radians().sin_cos()
    } else if a <= 135.0 {
        // sin a = cos(90° − a), cos a = sin(90° − a); 90° − a is exact here.
        let (s, c) = (90.0 - a).to_radians().sin_cos();
        (c, s)
    } else {
        // sin a = sin(180° − a), cos a = −cos(180° − a).
        let (s, c) = (180.0 - a).to_radians().sin_cos();
        (s, -c)
    };
    (sign * s, c)
}

/// A pair of directions, light L and view E, reduced to what the microfacet
/// model needs: the unnormalised half vector h = L + E and the two cosines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    /// h = L + E, not normalised.
    pub h: [f64; 3],
    /// cos ψ = L·N.
    pub cos_light: f64,
    /// cos θ = E·N.
    pub cos_view: f64,
}

impl Pair {
    /// The frame of docs/model.md: light L = (−sin ψ, 0, cos ψ), view
    /// E = (sin θ cos φ, sin θ sin φ, cos θ), all angles in degrees.
    ///
    /// h_x = sin θ cos φ − sin ψ cancels near the mirror direction, so it is
    /// evaluated as −2 sin θ sin²(φ/2) + 2 cos((θ + ψ)/2) sin((θ − ψ)/2).
    pub fn in_plane_deg(psi_deg: f64, theta_deg: f64, phi_deg: f64) -> Self {
        let cos_psi = sin_cos_polar_deg(psi_deg).1;
        let (sin_theta, cos_theta) = sin_cos_polar_deg(theta_deg);
        let (sin_phi, _) = sin_cos_azimuth_deg(phi_deg);
        // sin²(φ/2) with φ in (−180°, 180°]: |φ/2| ≤ 90°, precise near 0.
        let half_phi = (reduce_azimuth_deg(phi_deg) / 2.0).to_radians().sin();
        // cos((θ + ψ)/2) = sin(((90° − θ) + (90° − ψ))/2): both differences are
        // exact near grazing, where θ + ψ → 180° would lose the small remainder.
        let cos_half_sum = (((90.0 - theta_deg) + (90.0 - psi_deg)) / 2.0)
            .to_radians()
            .sin();
        let sin_half_diff = ((theta_deg - psi_deg) / 2.0).to_radians().sin();
        let h_x = -2.0 * sin_theta * half_phi * half_phi + 2.0 * cos_half_sum * sin_half_diff;
        Pair {
            h: [h_x, sin_theta * sin_phi, cos_psi + cos_theta],
            cos_light: cos_psi,
            cos_view: cos_theta,
        }
    }

    /// A pair from arbitrary unit directions (used by the point source and for
    /// reciprocity checks).
    pub fn from_directions(light: Direction, view: Direction) -> Self {
        Pair {
            h: [light.x + view.x, light.y + view.y, light.cos + view.cos],
            cos_light: light.cos,
            cos_view: view.cos,
        }
    }
}

/// `count` pairs of light and view directions uniform in solid angle over
/// the upper hemisphere, from a fixed xorshift sequence seeded by `seed`:
/// reproducible inputs for benchmarks and tests (`glint bench`'s scene).
pub fn uniform_pairs(count: usize, seed: u64) -> Vec<Pair> {
    let mut state = seed | 1;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut direction = || {
        let z: f64 = next();
        let phi = 2.0 * std::f64::consts::PI * next();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Direction::from_vector([r * phi.cos(), r * phi.sin(), z])
    };
    (0..count)
        .map(|_| {
            let l = direction();
            let e = direction();
            Pair::from_directions(l, e)
        })
        .collect()
}

/// sin and cos of an angle in degrees without branches, for the batch
/// loops: x = 90°·q + r with |r| ≤ 45° (r exact: 90q is exact and so is the
/// subtraction of two numbers within a factor of two), r in radians, sin and
/// cos of r by their Taylor series to r¹⁵ and r¹⁶ (remainders below 1e-16
/// relative on |r| ≤ π/4), the quadrant by selects. Like
/// [`sin_cos_polar_deg`] and [`sin_cos_azimuth_deg`], exact at multiples of
/// 90° and with full relative precision near each; zeros come out as +0.
#[inline(always)]
pub fn sin_cos_deg(x: f64) -> (f64, f64) {
    // Round x/90° to the nearest integer with the 1.5·2⁵² trick; the
    // integer's low bits are then those of the sum's mantissa.
    const SHIFTER: f64 = 6_755_399_441_055_744.0;
    let shifted = x * (1.0 / 90.0) + SHIFTER;
    let q = shifted - SHIFTER;
    let quadrant = shifted.to_bits();
    let t = (x - 90.0 * q) * (std::f64::consts::PI / 180.0);
    let t2 = t * t;
    let mut sin: f64 = -1.0 / 1_307_674_368_000.0; // −1/15!
    for c in [
        1.0 / 6_227_020_800.0,
        -1.0 / 39_916_800.0,
        1.0 / 362_880.0,
        -1.0 / 5_040.0,
        1.0 / 120.0,
        -1.0 / 6.0,
    ] {
        sin = sin.mul_add(t2, c);
    }
    let sin = (sin * t2).mul_add(t, t);
    let mut cos: f64 = 1.0 / 20_922_789_888_000.0; // 1/16!
    for c in [
        -1.0 / 87_178_291_200.0,
        1.0 / 479_001_600.0,
        -1.0 / 3_628_800.0,
        1.0 / 40_320.0,
        -1.0 / 720.0,
        1.0 / 24.0,
        -0.5,
        1.0,
    ] {
        cos = cos.mul_add(t2, c);
    }
    // Quadrants 0..3: (s, c), (c, −s), (−s, −c), (−c, s).
    let odd = quadrant & 1 == 1;
    let (s, c) = (if odd { cos } else { sin }, if odd { sin } else { cos });
    let sin_sign = if quadrant & 2 == 2 { -1.0 } else { 1.0 };
    let cos_sign = if quadrant.wrapping_add(1) & 2 == 2 {
        -1.0
    } else {
        1.0
    };
    (s * sin_sign + 0.0, c * cos_sign + 0.0)
}

/// [`Pair::in_plane_deg`] for many geometries at once (ψ, θ, φ in degrees),
/// vectorised with [`sin_cos_deg`]: the batch paths' geometry, a few ns a
/// pair instead of the scalar version's six libm calls. Agrees with
/// [`Pair::in_plane_deg`] to a few units in the last place.
pub fn in_plane_pairs(psi_deg: &[f64], theta_deg: &[f64], phi_deg: &[f64], out: &mut [Pair]) {
    in_plane_pairs_dispatch(psi_deg, theta_deg, phi_deg, out)
}

#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512dq+avx512vl+avx2+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn in_plane_pairs_dispatch(psi_deg: &[f64], theta_deg: &[f64], phi_deg: &[f64], out: &mut [Pair]) {
    let n = out.len();
    let (psi_deg, theta_deg, phi_deg) = (&psi_deg[..n], &theta_deg[..n], &phi_deg[..n]);
    for i in 0..n {
        let (psi, theta, phi) = (psi_deg[i], theta_deg[i], phi_deg[i]);
        let cos_psi = sin_cos_deg(psi).1;
        let (sin_theta, cos_theta) = sin_cos_deg(theta);
        let sin_phi = sin_cos_deg(phi).0;
        // φ reduced to [−180°, 180°] (exactly, as in reduce_azimuth_deg) so
        // that φ/2 lies within ±90°; only sin²(φ/2) is used.
        const SHIFTER: f64 = 6_755_399_441_055_744.0;
        let turns = (phi * (1.0 / 360.0) + SHIFTER) - SHIFTER;
        let half_phi = sin_cos_deg(0.5 * (phi - 360.0 * turns)).0;
        let cos_half_sum = sin_cos_deg(0.5 * ((90.0 - theta) + (90.0 - psi))).0;
        let sin_half_diff = sin_cos_deg(0.5 * (theta - psi)).0;
        let h_x =
            (-2.0 * sin_theta * half_phi).mul_add(half_phi, 2.0 * cos_half_sum * sin_half_diff);
        out[i] = Pair {
            h: [h_x, sin_theta * sin_phi, cos_psi + cos_theta],
            cos_light: cos_psi,
            cos_view: cos_theta,
        };
    }
}

/// The range of the polar angles ψ and θ, degrees (docs/model.md §"Frame and
/// angles"): from the normal to grazing.
pub const POLAR_RANGE_DEG: [f64; 2] = [0.0, 90.0];

/// The range of the observation azimuth φ, degrees: (−180°, 180°] in
/// docs/model.md, with −180° accepted as the same half-plane as 180° (as the
/// API accepts it).
pub const AZIMUTH_RANGE_DEG: [f64; 2] = [-180.0, 180.0];

/// One measurement geometry, angles in degrees (docs/model.md §"Frame and
/// angles"): incidence ψ (of the central ray) and observation θ in
/// [`POLAR_RANGE_DEG`], azimuth φ in [`AZIMUTH_RANGE_DEG`] (0 is the specular
/// half-plane), as [`Geometry::new`] checks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    incidence_deg: f64,
    observation_deg: f64,
    azimuth_deg: f64,
}

impl Geometry {
    /// The geometry of incidence ψ = `incidence_deg`, observation θ =
    /// `observation_deg` and azimuth φ = `azimuth_deg`; refuses an angle
    /// outside its range (NaN included), naming it.
    pub fn new(
        incidence_deg: f64,
        observation_deg: f64,
        azimuth_deg: f64,
    ) -> Result<Self, ModelError> {
        for (name, value, [min, max]) in [
            ("incidence_deg", incidence_deg, POLAR_RANGE_DEG),
            ("observation_deg", observation_deg, POLAR_RANGE_DEG),
            ("azimuth_deg", azimuth_deg, AZIMUTH_RANGE_DEG),
        ] {
            if !(value >= min && value <= max) {
                return Err(ModelError::Angle {
                    name,
                    value,
                    min,
                    max,
                });
            }
        }
        Ok(Geometry {
            incidence_deg,
            observation_deg,
            azimuth_deg,
        })
    }

    /// [`Geometry::new`] without the checks, for angles within their ranges
    /// by construction (a scan's points, which lie between its checked ends;
    /// constant tables), where a check per point would be the only work per
    /// point besides storing it. Checked in debug builds.
    pub(crate) fn new_unchecked(
        incidence_deg: f64,
        observation_deg: f64,
        azimuth_deg: f64,
    ) -> Self {
        debug_assert!(
            Geometry::new(incidence_deg, observation_deg, azimuth_deg).is_ok(),
            "({incidence_deg}, {observation_deg}, {azimuth_deg})"
        );
        Geometry {
            incidence_deg,
            observation_deg,
            azimuth_deg,
        }
    }

    /// Incidence ψ of the light (the central ray of a source), degrees.
    #[inline]
    pub fn incidence_deg(&self) -> f64 {
        self.incidence_deg
    }

    /// Observation θ, degrees.
    #[inline]
    pub fn observation_deg(&self) -> f64 {
        self.observation_deg
    }

    /// Observation azimuth φ, degrees.
    #[inline]
    pub fn azimuth_deg(&self) -> f64 {
        self.azimuth_deg
    }

    /// The pair of light and view directions, [`Pair::in_plane_deg`] (ψ, θ, φ).
    #[inline]
    pub fn pair(&self) -> Pair {
        Pair::in_plane_deg(self.incidence_deg, self.observation_deg, self.azimuth_deg)
    }
}

/// Reusable buffers for the pairs of a block of geometries, so that a block
/// allocates nothing once its thread has seen one.
#[derive(Debug, Default)]
pub struct BlockPairs {
    angles: Vec<f64>,
    pairs: Vec<Pair>,
}

/// What a block of the vectorised paths is made of: pairs themselves, or
/// geometries made into pairs as the block comes ([`in_plane_pairs`]).
pub trait PairSource: Sync + Sized {
    /// The pairs of `block`, in `scratch` if they have to be made.
    fn pairs<'a>(block: &'a [Self], scratch: &'a mut BlockPairs) -> &'a [Pair];
}

impl PairSource for Pair {
    fn pairs<'a>(block: &'a [Self], _: &'a mut BlockPairs) -> &'a [Pair] {
        block
    }
}

impl PairSource for Geometry {
    /// By the vectorised [`in_plane_pairs`].
    fn pairs<'a>(block: &'a [Self], scratch: &'a mut BlockPairs) -> &'a [Pair] {
        let n = block.len();
        scratch.angles.clear();
        scratch.angles.resize(3 * n, 0.0);
        let (psi, rest) = scratch.angles.split_at_mut(n);
        let (theta, phi) = rest.split_at_mut(n);
        for (i, g) in block.iter().enumerate() {
            (psi[i], theta[i], phi[i]) = (g.incidence_deg, g.observation_deg, g.azimuth_deg);
        }
        scratch.pairs.clear();
        scratch.pairs.resize(n, Pair::in_plane_deg(0.0, 0.0, 0.0));
        in_plane_pairs(psi, theta, phi, &mut scratch.pairs);
        &scratch.pairs
    }
}

/// The half vector h = L + E (not normalised) of a pair with its tangential
/// part in the stroke frame of the roughness (h∥ along the strokes, h⊥
/// across), and the quantities docs/model.md defines on it, in the arithmetic
/// `R` of the lobe. Valid (the BRDF is not identically zero) when h_z > 0.
#[derive(Debug, Clone, Copy)]
pub struct HalfVector<R> {
    /// h∥.
    pub h_par: R,
    /// h⊥.
    pub h_perp: R,
    /// h_z = cos ψ + cos θ.
    pub h_z: R,
    /// h∥² + h⊥² = |h|² sin²α.
    pub t2: R,
    /// |h|² = 4 cos²ψ′.
    pub norm2: R,
    /// 1/h_z² (1 where h_z ≤ 0), so that tan²α = t2/h_z² multiplies.
    pub inv_h_z2: R,
    /// h_z > 0: the facet faces up and |L + E| > 0.
    pub valid: bool,
}

impl<R: Real> HalfVector<R> {
    /// From the stroke-frame components of h.
    #[inline(always)]
    pub fn new(h_par: R, h_perp: R, h_z: R) -> Self {
        let t2 = h_par.mul_add(h_par, h_perp * h_perp);
        let valid = h_z > R::ZERO;
        let h_z2 = h_z * h_z;
        HalfVector {
            h_par,
            h_perp,
            h_z,
            t2,
            norm2: t2 + h_z2,
            inv_h_z2: R::ONE / R::select(valid, h_z2, R::ONE),
            valid,
        }
    }

    /// cos ψ′ = |L + E|/2 (docs/model.md §"Numerics": not L·H, which cancels
    /// when L and E are nearly opposite), the facet incidence of F.
    #[inline(always)]
    pub fn cos_psi_prime(&self) -> R {
        (R::from_f64(0.5) * self.norm2.sqrt()).min(R::ONE)
    }

    /// The geometric attenuation in the ratio form G/(cos ψ cos θ) of
    /// docs/model.md §"Ingredients" (Eq. 18):
    /// min(1/(cos ψ cos θ), 2 cos α/(cos ψ′ cos ψ), 2 cos α/(cos ψ′ cos θ)),
    /// with 2 cos α/cos ψ′ = 4h_z/|h|², as min(1/d₁, 4h_z/d₂) =
    /// min(d₂, 4h_z d₁)/(d₁ d₂) with d₁ = cos ψ cos θ and
    /// d₂ = |h|² max(cos ψ, cos θ): one division. d₁ is raised to
    /// [`Real::MIN_COSINE_PRODUCT`], which leaves the value unchanged for
    /// h_z ≥ [`Real::MIN_H_Z_EXACT`] (then 1/d₁ exceeds 4h_z/d₂ ≤ 8/h_z²) and
    /// gives the limit at exactly 90°. Finite; meaningful where `valid`.
    #[inline(always)]
    pub fn g_over_cosines(&self, cos_light: R, cos_view: R) -> R {
        let d1 = (cos_light * cos_view).max(R::MIN_COSINE_PRODUCT);
        let d2 = self.norm2 * cos_light.max(cos_view);
        let four_h_z = R::from_f64(4.0) * self.h_z;
        d2.min(four_h_z * d1) / (d1 * d2)
    }

    /// G itself (Eq. 18), min(1, 2 cos α cos θ/cos ψ′, 2 cos α cos ψ/cos ψ′)
    /// = min(|h|², 4h_z cos θ, 4h_z cos ψ)/|h|².
    #[inline(always)]
    pub fn g(&self, cos_light: R, cos_view: R) -> R {
        let four_h_z = R::from_f64(4.0) * self.h_z;
        self.norm2
            .min(four_h_z * cos_view)
            .min(four_h_z * cos_light)
            / R::select(self.valid, self.norm2, R::ONE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Marsaglia's xorshift64 with shifts (13, 7, 17) (J. Stat. Softw. 8(14),
    /// 2003), written from the paper, as a uniform number in [0, 1) from its
    /// top 53 bits.
    fn xorshift64(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 * 2f64.powi(-53)
    }

    #[test]
    fn uniform_pairs_are_marsaglias_sequence_made_uniform_in_solid_angle() {
        // The first light direction: z = u₁, azimuth 2π u₂ (seed 10 is made
        // odd, 11, so that the state is never 0).
        let pairs = uniform_pairs(20_000, 10);
        assert_eq!(pairs.len(), 20_000);
        assert_eq!(uniform_pairs(3, 11), pairs[..3]);
        let mut state = 11;
        let (z, u) = (xorshift64(&mut state), xorshift64(&mut state));
        let (r, phi) = ((1.0 - z * z).sqrt(), 2.0 * std::f64::consts::PI * u);
        let first =
            Pair::from_directions(Direction::from_vector([r * phi.cos(), r * phi.sin(), z]), {
                let (z, u) = (xorshift64(&mut state), xorshift64(&mut state));
                let (r, phi) = ((1.0 - z * z).sqrt(), 2.0 * std::f64::consts::PI * u);
                Direction::from_vector([r * phi.cos(), r * phi.sin(), z])
            });
        assert_eq!(pairs[0], first);
        assert_ne!(uniform_pairs(1, 12)[0], first);
        // Uniform in solid angle over the hemisphere: cos ψ uniform on [0, 1]
        // (mean 1/2, mean square 1/3), azimuths uniform (mean cos φ and sin φ
        // 0); 20 000 samples put the means within ~0.01 (4 σ).
        let n = pairs.len() as f64;
        let mean = |f: &dyn Fn(&Pair) -> f64| pairs.iter().map(f).sum::<f64>() / n;
        assert!((mean(&|p| p.cos_light) - 0.5).abs() < 0.01);
        assert!((mean(&|p| p.cos_view.powi(2)) - 1.0 / 3.0).abs() < 0.01);
        // h = L + E: its tangential parts average to zero when both azimuths
        // are uniform.
        assert!(mean(&|p| p.h[0]).abs() < 0.02 && mean(&|p| p.h[1]).abs() < 0.02);
        assert!(pairs
            .iter()
            .all(|p| (0.0..=1.0).contains(&p.cos_light) && (0.0..=1.0).contains(&p.cos_view)));
    }

    #[test]
    fn branch_free_sin_cos_in_degrees_matches_the_scalar_helpers() {
        // Exact at multiples of 90°, with +0 for the zeros.
        for k in -8i32..=8 {
            let (s, c) = sin_cos_deg(90.0 * k as f64);
            let want = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][k.rem_euclid(4) as usize];
            assert_eq!((s, c), want, "{k} × 90°");
            assert!(s.is_sign_positive() || s != 0.0);
            assert!(c.is_sign_positive() || c != 0.0);
        }
        let close = |a: f64, b: f64| (a - b).abs() <= 4e-16 * a.abs().max(b.abs()).max(1e-300);
        let mut x = -720.0;
        while x <= 720.0 {
            for offset in [0.0, 1e-9, -1e-9, 1e-6] {
                let a = x + offset;
                let (s, c) = sin_cos_deg(a);
                let (s_ref, c_ref) = sin_cos_azimuth_deg(a);
                assert!(
                    close(s, s_ref) && close(c, c_ref),
                    "{a}°: ({s}, {c}) vs ({s_ref}, {c_ref})"
                );
                if (0.0..=90.0).contains(&a) {
                    let (sp, cp) = sin_cos_polar_deg(a);
                    assert!(close(s, sp) && close(c, cp), "polar {a}°");
                }
            }
            x += 0.37;
        }
    }

    #[test]
    fn batch_pairs_match_the_scalar_construction() {
        let angles = [0.0, 1e-6, 10.0, 44.9, 45.0, 60.0, 89.0, 90.0 - 1e-6, 90.0];
        let azimuths = [
            0.0, 1e-7, -1e-7, 30.0, 90.0, 135.0, 180.0, -180.0, 270.0, 359.9, -540.0,
        ];
        let (mut psi, mut theta, mut phi) = (vec![], vec![], vec![]);
        for &a in &angles {
            for &b in &angles {
                for &f in &azimuths {
                    psi.push(a);
                    theta.push(b);
                    phi.push(f);
                }
            }
        }
        let mut out = vec![Pair::in_plane_deg(0.0, 0.0, 0.0); psi.len()];
        in_plane_pairs(&psi, &theta, &phi, &mut out);
        for i in 0..psi.len() {
            let want = Pair::in_plane_deg(psi[i], theta[i], phi[i]);
            let got = out[i];
            // Relative, plus a rounding of the terms of h_x (of the size of
            // |h|): its form is cancellation-free near the mirror direction,
            // where h_x is small because the geometry is, but away from it a
            // zero h_x (φ = ±90°) is a difference of two terms in both.
            let scale = want.h.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (a, b) in got.h.iter().zip(want.h) {
                let tol = 1e-15 * b.abs() + 4e-16 * scale;
                assert!(
                    (a - b).abs() <= tol.max(1e-300),
                    "{:?}: {got:?} vs {want:?}",
                    (psi[i], theta[i], phi[i])
                );
            }
            assert!((got.cos_light - want.cos_light).abs() <= 4e-16 * want.cos_light);
            assert!((got.cos_view - want.cos_view).abs() <= 4e-16 * want.cos_view);
        }
    }

    /// Each angle at both ends of its range is accepted; just past them,
    /// NaN and infinities are refused, naming the angle.
    #[test]
    fn geometry_new_accepts_its_ranges_and_refuses_the_rest() {
        for (psi, theta, phi) in [
            (0.0, 0.0, 0.0),
            (90.0, 90.0, 180.0),
            (90.0, 0.0, -180.0),
            (17.0, 20.0, -33.0),
        ] {
            let g = Geometry::new(psi, theta, phi).unwrap();
            assert_eq!(
                (g.incidence_deg(), g.observation_deg(), g.azimuth_deg()),
                (psi, theta, phi)
            );
            assert_eq!(g.pair(), Pair::in_plane_deg(psi, theta, phi));
        }
        let refused = |psi, theta, phi| match Geometry::new(psi, theta, phi) {
            Err(ModelError::Angle { name, value, .. }) => (name, value),
            other => panic!("({psi}, {theta}, {phi}): {other:?}"),
        };
        for bad in [90.0001, -1e-12, f64::NAN, f64::INFINITY] {
            let (name, value) = refused(bad, 10.0, 0.0);
            assert_eq!(name, "incidence_deg");
            assert!(value.to_bits() == bad.to_bits());
            assert_eq!(refused(10.0, bad, 0.0).0, "observation_deg");
        }
        for bad in [180.0001, -180.0001, f64::NAN, f64::NEG_INFINITY] {
            assert_eq!(refused(10.0, 10.0, bad).0, "azimuth_deg");
        }
        let message = Geometry::new(95.0, 0.0, 0.0).unwrap_err().to_string();
        assert_eq!(message, "incidence_deg = 95 must lie in [0, 90] degrees");
    }

    fn naive_h(psi: f64, theta: f64, phi: f64) -> [f64; 3] {
        let (psi, theta, phi) = (psi.to_radians(), theta.to_radians(), phi.to_radians());
        [
            theta.sin() * phi.cos() - psi.sin(),
            theta.sin() * phi.sin(),
            psi.cos() + theta.cos(),
        ]
    }

    #[test]
    fn half_vector_matches_naive_form_away_from_cancellation() {
        for &(psi, theta, phi) in &[
            (17.0, 20.0, 0.0),
            (45.0, 10.0, 33.0),
            (60.0, 80.0, 180.0),
            (5.0, 89.0, -120.0),
        ] {
            let pair = Pair::in_plane_deg(psi, theta, phi);
            let naive = naive_h(psi, theta, phi);
            for (i, (h, n)) in pair.h.iter().zip(naive).enumerate() {
                assert!((h - n).abs() < 1e-14, "{psi} {theta} {phi} {i}");
            }
        }
    }

    /// The half vector of a pair in the surface's own frame (isotropic
    /// roughness: no rotation).
    fn half(pair: &Pair) -> HalfVector<f64> {
        HalfVector::new(pair.h[0], pair.h[1], pair.h[2])
    }

    #[test]
    fn mirror_direction_has_half_vector_on_the_normal() {
        for psi in [0.0, 17.0, 44.0, 63.0, 89.999999] {
            let hv = half(&Pair::in_plane_deg(psi, psi, 0.0));
            assert_eq!(hv.h_par, 0.0);
            assert_eq!(hv.t2, 0.0);
            let expected = psi.to_radians().cos();
            assert!((hv.cos_psi_prime() - expected).abs() < 1e-15 * expected.max(1e-300) + 1e-16);
        }
    }

    #[test]
    fn azimuths_keep_relative_precision_near_every_axis() {
        for &(phi, s, c) in &[
            (0.0, 0.0, 1.0),
            (90.0, 1.0, 0.0),
            (180.0, 0.0, -1.0),
            (-90.0, -1.0, 0.0),
            (270.0, -1.0, 0.0),
            (-180.0, 0.0, -1.0),
        ] {
            assert_eq!(sin_cos_azimuth_deg(phi), (s, c), "{phi}");
        }
        // A small negative azimuth is not turned into 360° − δ.
        let delta: f64 = 8e-4;
        let (s, _) = sin_cos_azimuth_deg(-delta);
        assert_eq!(s, -delta.to_radians().sin());
        // 180° − δ: the offset from the axis, 180° − (180° − δ), is exact.
        let phi = 180.0 - delta;
        let (s, c) = sin_cos_azimuth_deg(phi);
        assert_eq!(s, (180.0 - phi).to_radians().sin());
        assert!(c < 0.0);
        assert_eq!(reduce_azimuth_deg(-725.0), -5.0);
        assert_eq!(reduce_azimuth_deg(540.0), 180.0);
    }

    #[test]
    fn cos_of_ninety_degrees_is_exactly_zero() {
        assert_eq!(sin_cos_polar_deg(90.0), (1.0, 0.0));
        // Within 1e-6° of grazing, cos θ = sin(90° − θ) with an exact
        // complement keeps full relative precision; cos(θ·π/180) does not.
        let theta = 90.0 - 1e-6;
        let delta = (90.0 - theta) * std::f64::consts::PI / 180.0;
        let (_, c) = sin_cos_polar_deg(theta);
        assert!((c - delta).abs() <= 2e-16 * delta);
        assert!((theta.to_radians().cos() - delta).abs() > 1e-12 * delta);
    }

    #[test]
    fn grazing_mirror_pair_has_no_half_vector() {
        // L = (−1, 0, 0), E = (1, 0, 0): |L + E| = 0.
        let hv = half(&Pair::in_plane_deg(90.0, 90.0, 0.0));
        assert!(!hv.valid && hv.norm2 == 0.0);
    }

    /// G and its ratio form against Eq. (18) written with the angles
    /// themselves (cos α = H·N, cos ψ′ = L·H), in f64 and f32, and the limit
    /// at exactly 90°.
    #[test]
    fn g_and_its_ratio_form_follow_eq18_and_stay_finite_at_grazing() {
        // Shadowing of the view (θ > ψ), masking of the light (ψ > θ: the
        // third term binds), and neither.
        for &(psi, theta, phi) in &[
            (30.0, 70.0, 40.0),
            (60.0, 80.0, 0.0),
            (80.0, 30.0, 0.0),
            (75.0, 20.0, 120.0),
            (10.0, 15.0, 170.0),
        ] {
            let pair = Pair::in_plane_deg(psi, theta, phi);
            let hv = half(&pair);
            let l = Direction::from_polar_deg(psi, 180.0);
            let e = Direction::from_polar_deg(theta, phi);
            let h = [l.x + e.x, l.y + e.y, l.cos + e.cos];
            let norm = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let cos_alpha = h[2] / norm;
            let cos_psi_p = (l.x * h[0] + l.y * h[1] + l.cos * h[2]) / norm;
            let g_def = 1.0f64
                .min(2.0 * cos_alpha * e.cos / cos_psi_p)
                .min(2.0 * cos_alpha * l.cos / cos_psi_p);
            assert!((hv.g(pair.cos_light, pair.cos_view) - g_def).abs() < 1e-15);
            if psi > 70.0 {
                let light_term = 2.0 * cos_alpha * l.cos / cos_psi_p;
                assert!(
                    light_term < 1.0 && g_def == light_term,
                    "{psi} {theta}: the light's term binds"
                );
            }
            let ratio = g_def / (l.cos * e.cos);
            let got = hv.g_over_cosines(pair.cos_light, pair.cos_view);
            assert!((got - ratio).abs() < 1e-14 * ratio, "{got} vs {ratio}");
            let hv32 = HalfVector::new(h[0] as f32, h[1] as f32, h[2] as f32);
            let got32 = hv32.g_over_cosines(pair.cos_light as f32, pair.cos_view as f32);
            assert!((got32 as f64 - ratio).abs() < 1e-6 * ratio);
            assert!((hv.cos_psi_prime() - cos_psi_p).abs() < 1e-15);
        }
        let grazing = Pair::in_plane_deg(30.0, 90.0, 0.0);
        let hv = half(&grazing);
        let ratio = hv.g_over_cosines(grazing.cos_light, grazing.cos_view);
        // The limit θ → 90°: 2 cos α/(cos ψ′ cos ψ) = 4h_z/(|h|² cos ψ).
        let limit = 4.0 * hv.h_z / (hv.norm2 * grazing.cos_light);
        assert!(ratio.is_finite() && (ratio - limit).abs() < 1e-14 * limit);
    }
}

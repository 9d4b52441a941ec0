//! What depends on the dimension d: the collision-kernel constants and the draw of
//! the impact direction σ̂. The engine is generic over `const D: usize` and asks
//! `Dim<D>` for these, so each dimension is compiled into its own loop.

use crate::rng::{self, Stream};

/// Marker type carrying the dimension as a const parameter.
pub struct Dim<const D: usize>;

/// Dimension-specific constants and sampling. Implemented for d = 1, 2, 3 only.
pub trait Geometry {
    /// β_d = ∫ (ĝ·σ̂)⁺ dσ̂ = π^((d−1)/2)/Γ((d+1)/2): 1, 2, π (PHYSICS.md §3).
    const BETA: f64;
    /// Spin of a rough particle: a scalar in 2D, a vector in 3D (none in 1D).
    type Spin: Copy + Default + std::fmt::Debug + Send + Sync + 'static;
    /// The spin's components, for checkpoints and digests.
    fn spin_components(spin: &Self::Spin) -> &[f64];
    /// The spin from its components (inverse of `spin_components`).
    fn spin_from_components(c: &[f64]) -> Self::Spin;
    /// The spin's components, to be changed in place (lazy rotational noise, rescaling).
    fn spin_components_mut(spin: &mut Self::Spin) -> &mut [f64];
    /// All spins as one flat slice of components, particle-major (for observables).
    fn flatten_spins(spins: &[Self::Spin]) -> &[f64];
}

impl Geometry for Dim<1> {
    const BETA: f64 = 1.0;
    type Spin = ();
    fn spin_components(_: &()) -> &[f64] {
        &[]
    }
    fn spin_from_components(_: &[f64]) {}
    fn spin_components_mut(_: &mut ()) -> &mut [f64] {
        &mut []
    }
    fn flatten_spins(_: &[()]) -> &[f64] {
        &[]
    }
}
impl Geometry for Dim<2> {
    const BETA: f64 = 2.0;
    type Spin = f64;
    fn spin_components(spin: &f64) -> &[f64] {
        std::slice::from_ref(spin)
    }
    fn spin_from_components(c: &[f64]) -> f64 {
        c[0]
    }
    fn spin_components_mut(spin: &mut f64) -> &mut [f64] {
        std::slice::from_mut(spin)
    }
    fn flatten_spins(spins: &[f64]) -> &[f64] {
        spins
    }
}
impl Geometry for Dim<3> {
    const BETA: f64 = std::f64::consts::PI;
    type Spin = [f64; 3];
    fn spin_components(spin: &[f64; 3]) -> &[f64] {
        spin
    }
    fn spin_from_components(c: &[f64]) -> [f64; 3] {
        [c[0], c[1], c[2]]
    }
    fn spin_components_mut(spin: &mut [f64; 3]) -> &mut [f64] {
        spin
    }
    fn flatten_spins(spins: &[[f64; 3]]) -> &[f64] {
        spins.as_flattened()
    }
}

/// The vector algebra of spinning particles (PHYSICS.md §4), with reduced spins
/// w = aω in velocity units: in 2D the spin is the z component of a vector normal
/// to the plane, in 3D a vector. d = 1 has no rotation (validation rejects rough
/// rules there); its implementation only keeps the engine generic.
pub trait Rotation<const D: usize>: Geometry {
    /// Rotational degrees of freedom per particle, d_rot: 1 for discs, 3 for spheres.
    const SPIN_DIMENSION: usize;
    /// Tangential relative velocity at the contact point, g_t = g_c − (g_c·σ̂)σ̂ with
    /// g_c = g + (w_i + w_j) × σ̂, given g·σ̂ = `g_normal`.
    fn contact_tangential(g: &[f64; D], w_sum: &Self::Spin, sigma: &[f64; D], g_normal: f64) -> [f64; D];
    /// σ̂ × t, a spin (its z component in 2D).
    fn cross_to_spin(sigma: &[f64; D], t: &[f64; D]) -> Self::Spin;
    /// w_i + w_j.
    fn spin_sum(a: &Self::Spin, b: &Self::Spin) -> Self::Spin;
    /// w += k·dw.
    fn add_scaled(w: &mut Self::Spin, k: f64, dw: &Self::Spin);
}

impl Rotation<1> for Dim<1> {
    const SPIN_DIMENSION: usize = 0;
    #[inline(always)]
    fn contact_tangential(_: &[f64; 1], _: &(), _: &[f64; 1], _: f64) -> [f64; 1] {
        [0.0]
    }
    #[inline(always)]
    fn cross_to_spin(_: &[f64; 1], _: &[f64; 1]) {}
    #[inline(always)]
    fn spin_sum(_: &(), _: &()) {}
    #[inline(always)]
    fn add_scaled(_: &mut (), _: f64, _: &()) {}
}

impl Rotation<2> for Dim<2> {
    const SPIN_DIMENSION: usize = 1;
    /// W ẑ × σ̂ = W(−σ_y, σ_x) is already tangential.
    #[inline(always)]
    fn contact_tangential(g: &[f64; 2], w_sum: &f64, sigma: &[f64; 2], g_normal: f64) -> [f64; 2] {
        [g[0] - g_normal * sigma[0] - w_sum * sigma[1], g[1] - g_normal * sigma[1] + w_sum * sigma[0]]
    }
    #[inline(always)]
    fn cross_to_spin(sigma: &[f64; 2], t: &[f64; 2]) -> f64 {
        sigma[0] * t[1] - sigma[1] * t[0]
    }
    #[inline(always)]
    fn spin_sum(a: &f64, b: &f64) -> f64 {
        a + b
    }
    #[inline(always)]
    fn add_scaled(w: &mut f64, k: f64, dw: &f64) {
        *w += k * dw;
    }
}

impl Rotation<3> for Dim<3> {
    const SPIN_DIMENSION: usize = 3;
    /// W × σ̂ is perpendicular to σ̂, so only g needs its normal part removed.
    #[inline(always)]
    fn contact_tangential(g: &[f64; 3], w: &[f64; 3], s: &[f64; 3], g_normal: f64) -> [f64; 3] {
        [
            g[0] - g_normal * s[0] + (w[1] * s[2] - w[2] * s[1]),
            g[1] - g_normal * s[1] + (w[2] * s[0] - w[0] * s[2]),
            g[2] - g_normal * s[2] + (w[0] * s[1] - w[1] * s[0]),
        ]
    }
    #[inline(always)]
    fn cross_to_spin(s: &[f64; 3], t: &[f64; 3]) -> [f64; 3] {
        [s[1] * t[2] - s[2] * t[1], s[2] * t[0] - s[0] * t[2], s[0] * t[1] - s[1] * t[0]]
    }
    #[inline(always)]
    fn spin_sum(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
    #[inline(always)]
    fn add_scaled(w: &mut [f64; 3], k: f64, dw: &[f64; 3]) {
        for c in 0..3 {
            w[c] += k * dw[c];
        }
    }
}

/// Draws σ̂ from the density ∝ (ĝ·σ̂)⁺ on the unit sphere (variant (a) of PHYSICS.md §3),
/// given the relative velocity `g` and its norm. Returns σ̂ and g·σ̂ (> 0).
pub trait ImpactSampler<const D: usize> {
    fn impact(rng: &mut Stream, g: &[f64; D], g_norm: f64) -> ([f64; D], f64);
    /// σ̂ uniform on the unit sphere, turned to the side where g·σ̂ ≥ 0 (the impact
    /// direction of the inelastic Maxwell model, `collision::kernel`; the impulse
    /// (g·σ̂)σ̂ is the same for ±σ̂). Returns σ̂ and g·σ̂.
    fn isotropic_impact(rng: &mut Stream, g: &[f64; D]) -> ([f64; D], f64);
}

/// σ̂ or −σ̂, whichever has g·σ̂ ≥ 0, with g·σ̂.
#[inline(always)]
fn facing<const D: usize>(sigma: [f64; D], g: &[f64; D]) -> ([f64; D], f64) {
    let gn = dot(g, &sigma);
    if gn < 0.0 {
        (sigma.map(|x| -x), -gn)
    } else {
        (sigma, gn)
    }
}

/// A uniform point (a, b) of the unit disc by rejection from the square, with
/// a² + b² (> 0: the 32-bit deviates are cell midpoints).
#[inline(always)]
fn disc_point(rng: &mut Stream) -> (f64, f64, f64) {
    loop {
        let (a, b) = rng::symmetric32_pair(rng);
        let r2 = a * a + b * b;
        if r2 < 1.0 {
            return (a, b, r2);
        }
    }
}

impl ImpactSampler<1> for Dim<1> {
    /// In 1D the density ∝ (ĝσ̂)⁺ on {−1, +1} puts all its mass on σ̂ = ĝ.
    #[inline(always)]
    fn impact(_rng: &mut Stream, g: &[f64; 1], g_norm: f64) -> ([f64; 1], f64) {
        ([if g[0] > 0.0 { 1.0 } else { -1.0 }], g_norm)
    }

    /// The two directions ±1 give the same collision: σ̂ = sign g, no draw.
    #[inline(always)]
    fn isotropic_impact(_rng: &mut Stream, g: &[f64; 1]) -> ([f64; 1], f64) {
        ([if g[0] > 0.0 { 1.0 } else { -1.0 }], g[0].abs())
    }
}

impl ImpactSampler<2> for Dim<2> {
    /// With θ the angle from ĝ, the density ∝ cos θ on (−π/2, π/2) makes sin θ
    /// uniform on (−1, 1): no trigonometric function is needed.
    #[inline(always)]
    fn impact(rng: &mut Stream, g: &[f64; 2], g_norm: f64) -> ([f64; 2], f64) {
        let s = rng::symmetric32(rng);
        let c = (1.0 - s * s).sqrt();
        let (x, y) = (g[0] / g_norm, g[1] / g_norm);
        ([c * x - s * y, s * x + c * y], g_norm * c)
    }

    /// A uniform point (a, b) of the disc at angle φ has the angle 2φ uniform:
    /// σ̂ = ((a² − b²), 2ab)/(a² + b²), no trigonometric function.
    #[inline(always)]
    fn isotropic_impact(rng: &mut Stream, g: &[f64; 2]) -> ([f64; 2], f64) {
        let (a, b, r2) = disc_point(rng);
        facing([(a * a - b * b) / r2, 2.0 * a * b / r2], g)
    }
}

impl ImpactSampler<3> for Dim<3> {
    /// Cosine-weighted hemisphere about ĝ by Malley's method: a uniform point (a, b)
    /// of the unit disc, lifted to cos θ = √(1 − a² − b²), in an orthonormal basis
    /// (e₁, e₂) of the plane ⊥ ĝ built without branches or trigonometry
    /// (Duff et al., J. Comput. Graph. Tech. 6(1), 2017).
    #[inline(always)]
    fn impact(rng: &mut Stream, g: &[f64; 3], g_norm: f64) -> ([f64; 3], f64) {
        let (a, b, r2) = disc_point(rng);
        let c = (1.0 - r2).sqrt();
        let n = [g[0] / g_norm, g[1] / g_norm, g[2] / g_norm];
        let sign = 1.0f64.copysign(n[2]);
        let p = -1.0 / (sign + n[2]);
        let q = n[0] * n[1] * p;
        let e1 = [1.0 + sign * n[0] * n[0] * p, sign * q, -sign * n[0]];
        let e2 = [q, sign + n[1] * n[1] * p, -n[1]];
        let sigma = [
            c * n[0] + a * e1[0] + b * e2[0],
            c * n[1] + a * e1[1] + b * e2[1],
            c * n[2] + a * e1[2] + b * e2[2],
        ];
        (sigma, g_norm * c)
    }

    /// Marsaglia's method (Ann. Math. Stat. 43, 645, 1972): a uniform point (a, b) of
    /// the disc gives (2a√(1 − r²), 2b√(1 − r²), 1 − 2r²) uniform on the sphere.
    #[inline(always)]
    fn isotropic_impact(rng: &mut Stream, g: &[f64; 3]) -> ([f64; 3], f64) {
        let (a, b, r2) = disc_point(rng);
        let s = 2.0 * (1.0 - r2).sqrt();
        facing([a * s, b * s, 1.0 - 2.0 * r2], g)
    }
}

/// a − b (the relative velocity g = v_i − v_j of a pair).
#[inline(always)]
pub fn difference<const D: usize>(a: &[f64; D], b: &[f64; D]) -> [f64; D] {
    std::array::from_fn(|k| a[k] - b[k])
}

/// Dot product.
#[inline(always)]
pub fn dot<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        s += a[k] * b[k];
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::replica_stream;

    /// <ĝ·σ̂> under the density ∝ (ĝ·σ̂)⁺ is β-weighted: ∫c² / ∫c = (for d = 2) π/4,
    /// (for d = 3) 2/3. Checked with 5 standard errors; σ̂ must be a unit vector.
    fn check_mean_cosine<const D: usize>(expect: f64)
    where
        Dim<D>: ImpactSampler<D>,
    {
        let mut rng = replica_stream(3, 0);
        let g = {
            let mut g = [0.0; D];
            for (k, x) in g.iter_mut().enumerate() {
                *x = 0.3 + k as f64;
            }
            g
        };
        let norm = dot(&g, &g).sqrt();
        let n = 400_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let (sigma, gn) = Dim::<D>::impact(&mut rng, &g, norm);
            assert!((dot(&sigma, &sigma) - 1.0).abs() < 1e-12);
            assert!((dot(&g, &sigma) - gn).abs() < 1e-12 * norm && gn > 0.0);
            let c = gn / norm;
            s += c;
            s2 += c * c;
        }
        let mean = s / n as f64;
        let se = ((s2 / n as f64 - mean * mean) / n as f64).sqrt();
        println!("d={D}: <cos θ> = {mean:.5} ± {se:.5}, expect {expect:.5}");
        assert!((mean - expect).abs() < 5.0 * se + 1e-12);
    }

    #[test]
    fn impact_cosines() {
        check_mean_cosine::<1>(1.0);
        check_mean_cosine::<2>(std::f64::consts::PI / 4.0);
        check_mean_cosine::<3>(2.0 / 3.0);
    }

    /// The isotropic impact of the Maxwell kernel: unit vectors with g·σ̂ ≥ 0 whose
    /// cosine with ĝ has the moments of a uniform direction, ⟨u²⟩ = 1/d and
    /// ⟨u⁴⟩ = 3/(d(d+2)) (5 standard errors).
    fn check_isotropic<const D: usize>()
    where
        Dim<D>: ImpactSampler<D>,
    {
        let mut rng = replica_stream(5, 0);
        let g: [f64; D] = std::array::from_fn(|k| 0.7 - 0.4 * k as f64);
        let norm = dot(&g, &g).sqrt();
        let n = 400_000;
        let (mut s2, mut s4, mut s8) = (0.0, 0.0, 0.0);
        for _ in 0..n {
            let (sigma, gn) = Dim::<D>::isotropic_impact(&mut rng, &g);
            assert!((dot(&sigma, &sigma) - 1.0).abs() < 1e-12);
            assert!(gn >= 0.0 && (dot(&g, &sigma) - gn).abs() < 1e-12 * norm);
            let u2 = (gn / norm).powi(2);
            s2 += u2;
            s4 += u2 * u2;
            s8 += u2.powi(4);
        }
        let d = D as f64;
        let (m2, m4) = (s2 / n as f64, s4 / n as f64);
        let (se2, se4) = (((s4 / n as f64 - m2 * m2) / n as f64).sqrt(), ((s8 / n as f64 - m4 * m4) / n as f64).sqrt());
        println!("d={D}: <u²> = {m2:.5} ± {se2:.5} (expect {:.5}), <u⁴> = {m4:.5} ± {se4:.5} (expect {:.5})", 1.0 / d, 3.0 / (d * (d + 2.0)));
        assert!((m2 - 1.0 / d).abs() <= 5.0 * se2 + 1e-12);
        assert!((m4 - 3.0 / (d * (d + 2.0))).abs() <= 5.0 * se4 + 1e-12);
    }

    #[test]
    fn isotropic_impact_moments() {
        check_isotropic::<1>();
        check_isotropic::<2>();
        check_isotropic::<3>();
    }

    /// In 3D the azimuth about ĝ must be uniform: the mean of σ̂ ⊥ ĝ vanishes.
    #[test]
    fn impact_3d_is_isotropic_about_g() {
        let mut rng = replica_stream(4, 0);
        let g = [0.2, -1.0, 0.5];
        let norm = dot(&g, &g).sqrt();
        let n = 400_000;
        let mut mean = [0.0; 3];
        for _ in 0..n {
            let (sigma, gn) = Dim::<3>::impact(&mut rng, &g, norm);
            for k in 0..3 {
                mean[k] += (sigma[k] - gn / norm * g[k] / norm) / n as f64;
            }
        }
        // Each perpendicular component has variance ≤ 1/2 per draw.
        let se = (0.5 / n as f64).sqrt();
        println!("3D perpendicular mean {mean:?} (stderr ≤ {se:.5})");
        for m in mean {
            assert!(m.abs() < 5.0 * se);
        }
    }
}

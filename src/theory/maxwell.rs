//! Exact results for the inelastic Maxwell model (IMM) of Ernst & Brito
//! (Europhys. Lett. 58, 182, 2002; J. Stat. Phys. 109, 407, 2002), the model of
//! `collision::kernel::Maxwell`: each particle collides ν0 times per unit time
//! whatever the velocities, σ̂ is uniform on the unit sphere, and the collision rule
//! is the smooth one, v1' = v1 − a(g·σ̂)σ̂ with a = (1+α)/2. For this model the
//! homogeneous Boltzmann equation closes moment by moment, so every result here is
//! exact (no Sonine truncation); the one-dimensional distributions are in [`one_d`].
//!
//! **Moment hierarchy** (derived here; the closed forms of the literature are the
//! tests). With M_n = ⟨|v|^(2n)⟩ and v1, v2 independent draws of the isotropic f,
//! E|v1'|^(2n) = Σ_p C_(n,p) M_p M_(n−p), and
//!
//! dM_n/dt = ν0 [Σ_p C_(n,p) M_p M_(n−p) − M_n] + D·2n(2n + d − 2) M_(n−1)
//!
//! (white noise ⟨ηη⟩ = 2Dδ acts as D∇²_v, and ∇²|v|^(2n) = 2n(2n+d−2)|v|^(2n−2)).
//! The coefficients: fix σ̂ = e₁ (rotation invariance); then with u_i the cosine of
//! v_i with σ̂, |v1'|² = A r1² + B r1r2 + C r2², A = 1 − b u1², B = 2a(1−a)u1u2,
//! C = a²u2², b = 2a − a² = 1 − (1−a)², and u1, u2 are independent with the law of
//! one coordinate of a uniform unit vector, density ∝ (1 − u²)^((d−3)/2). Expanding
//! |v1'|^(2n) multinomially, only even powers of B survive, and the averages factor
//! into one-dimensional polynomial integrals, done exactly by Gauss quadrature for
//! that weight ([`cosine_rule`]: Legendre in d = 3, Chebyshev in d = 2, ±1 in d = 1).
//! λ_n = 1 − C_(n,n) − C_(n,0) is the decay rate of M_n by collisions alone;
//! λ_1 = 2a(1−a)/d = (1−α²)/(2d).
//!
//! - Free cooling: d ln T/dt = −ν0(1−α²)/(2d), an exponential, not Haff's power law.
//!   The scaling state (homogeneous cooling state) has stationary
//!   μ_n = M_n/M_1^n = Σ_(0<p<n) C_(n,p) μ_p μ_(n−p) / (λ_n − nλ_1), finite as long as
//!   λ_k > kλ_1 for every k ≤ n; the first n where it fails is a diverging moment:
//!   f(c) ~ c^(−d−2s*) with s* > 1 the root of λ_s = sλ_1 (real s: Ernst & Brito's
//!   and Ben-Naim & Krapivsky's equation, PRE 66, 011309, 2002).
//! - White noise: M_1 = 2dD/(ν0 λ_1), i.e. T_st = 4dD/(ν0(1 − α²)), and
//!   M_n = [Σ_(0<p<n) C_(n,p) M_p M_(n−p) + 2n(2n+d−2)(D/ν0) M_(n−1)]/λ_n, finite for
//!   every n; the tail is exponential, f ~ exp(−a c) with a = √(8d/(1−α²)) in
//!   c = v/√(2T) (the balance D f'' = ν0 f of a fast particle: its gain terms come
//!   from faster particles, exponentially rarer; exact in d = 1, Santos & Ernst,
//!   PRE 68, 011305, 2003, up to a power-law prefactor in d ≥ 2).
//!
//! **Finite N** (derived here for the N-particle DSMC, where each pair collides at
//! rate ν0/(N−1) and momentum is conserved): Σ_(i<j)|g_ij|² = N Σ|v_i − V|², so the
//! centre-of-mass energy S closes exactly. Per collision E[ΔS | S] = −(1−α²)S/(d(N−1)):
//! in free cooling E[S_K] = S_0 (1 − (1−α²)/(d(N−1)))^K after K collisions and
//! E[S(t)] = S_0 exp(−λt), λ = ν0 N(1−α²)/(2d(N−1)). Under white noise the
//! centre-of-mass frame receives 2dD(N−1) per unit time, so the measured
//! T_st(N) = T_st (1 − 1/N)² exactly. Higher moments have O(1/N) corrections that
//! are not derived here.
//!
//! Conventions: c = v/√(2T) (⟨c_x²⟩ = 1/2, as the histograms), so
//! ⟨c^(2n)⟩ = μ_n (d/2)^n; a2 = (d/(d+2))μ_2 − 1 and a3 = 1 + 3a2 − d²μ_3/((d+2)(d+4))
//! as `observe` measures them.

pub mod one_d;

use super::quadrature::legendre;
use statrs::function::gamma::ln_gamma;
use std::f64::consts::PI;

/// The largest moment order the hierarchy is evaluated to.
pub const MAX_ORDER: usize = 12;

/// Which homogeneous state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Free cooling's scaling state (homogeneous cooling state).
    Cooling,
    /// The white-noise steady state.
    Heated,
}

/// (nodes, weights) of the Gauss rule for the law of u = ŝ·e₁ of a uniform unit
/// vector ŝ in d dimensions, density ∝ (1 − u²)^((d−3)/2) on [−1, 1], normalised:
/// exact for polynomials of degree ≤ 2n − 1 (d = 1: the two points ±1).
pub fn cosine_rule(d: usize, n: usize) -> (Vec<f64>, Vec<f64>) {
    match d {
        1 => (vec![-1.0, 1.0], vec![0.5, 0.5]),
        // Gauss–Chebyshev of the first kind: cos((2k − 1)π/(2n)), equal weights.
        2 => ((1..=n).map(|k| libm::cos((2 * k - 1) as f64 * PI / (2 * n) as f64)).collect(), vec![1.0 / n as f64; n]),
        3 => {
            let (x, w) = legendre(n, -1.0, 1.0);
            (x, w.iter().map(|w| 0.5 * w).collect())
        }
        _ => panic!("dimension {d} is not 1, 2 or 3"),
    }
}

/// ⟨u^(2k)⟩ of the cosine law in d dimensions, Γ(k+½)Γ(d/2)/(√π Γ(k+d/2)), for real
/// k ≥ 0 (the closed form the quadrature is checked against, and the real-order
/// moments of the tail equation).
pub fn cosine_moment(d: usize, k: f64) -> f64 {
    let df = d as f64;
    libm::exp(ln_gamma(k + 0.5) + ln_gamma(df / 2.0) - 0.5 * PI.ln() - ln_gamma(k + df / 2.0))
}

/// The IMM with a constant restitution coefficient α in dimension d.
#[derive(Clone, Debug)]
pub struct Model {
    pub d: usize,
    pub alpha: f64,
    /// C[n][p] for n ≤ MAX_ORDER.
    coefficients: Vec<Vec<f64>>,
}

impl Model {
    pub fn new(d: usize, alpha: f64) -> Self {
        assert!((1..=3).contains(&d));
        Model { d, alpha, coefficients: coefficients(d, alpha, MAX_ORDER) }
    }

    /// a = (1+α)/2, the fraction of the normal relative velocity transferred.
    fn a(&self) -> f64 {
        0.5 * (1.0 + self.alpha)
    }

    /// C_(n,p): E|v1'|^(2n) = Σ_p C_(n,p) M_p M_(n−p).
    pub fn coefficient(&self, n: usize, p: usize) -> f64 {
        self.coefficients[n][p]
    }

    /// λ_n = 1 − C_(n,n) − C_(n,0): the collisional decay rate of M_n, per collision
    /// per particle.
    pub fn decay(&self, n: usize) -> f64 {
        1.0 - self.coefficients[n][n] - self.coefficients[n][0]
    }

    /// λ_s for real s ≥ 0: 1 − ⟨(1 − b u²)^s⟩ − a^(2s)⟨|u|^(2s)⟩ (the fast particle
    /// meeting a slow one, and the slow one it sets moving).
    pub fn decay_real(&self, s: f64) -> f64 {
        let a = self.a();
        let b = 2.0 * a - a * a;
        let near = match self.d {
            1 => libm::pow(1.0 - b, s),
            // u = cos θ, θ uniform: a smooth periodic integrand (Legendre in θ).
            2 => {
                let (t, w) = legendre(200, 0.0, 0.5 * PI);
                t.iter().zip(&w).map(|(t, w)| w * libm::pow(1.0 - b * libm::cos(*t) * libm::cos(*t), s)).sum::<f64>() * 2.0 / PI
            }
            _ => {
                let (u, w) = legendre(200, 0.0, 1.0);
                u.iter().zip(&w).map(|(u, w)| w * libm::pow(1.0 - b * u * u, s)).sum::<f64>()
            }
        };
        1.0 - near - libm::pow(a, 2.0 * s) * cosine_moment(self.d, s)
    }

    /// −d ln T/dτ per collision per particle (τ = 2·collisions/N), N → ∞: λ_1 = (1−α²)/(2d).
    pub fn cooling_per_collision(&self) -> f64 {
        self.decay(1)
    }

    /// The same for N particles (exact for E[T] at fixed collision count, in the
    /// limit of a long run: −(N/2) ln(1 − (1−α²)/(d(N−1)))).
    pub fn cooling_per_collision_finite(&self, particles: usize) -> f64 {
        let n = particles as f64;
        -0.5 * n * libm::log1p(-(1.0 - self.alpha * self.alpha) / (self.d as f64 * (n - 1.0)))
    }

    /// −d ln E[T]/dt of N particles at collision frequency ν0 (exact at any N):
    /// ν0 N(1−α²)/(2d(N−1)).
    pub fn cooling_rate(&self, frequency: f64, particles: usize) -> f64 {
        let n = particles as f64;
        frequency * n * (1.0 - self.alpha * self.alpha) / (2.0 * self.d as f64 * (n - 1.0))
    }

    /// T_st = 4dD/(ν0(1−α²)) of the white-noise steady state (N → ∞).
    pub fn stationary_temperature(&self, strength: f64, frequency: f64) -> f64 {
        4.0 * self.d as f64 * strength / (frequency * (1.0 - self.alpha * self.alpha))
    }

    /// The measured centre-of-mass T_st of N particles: T_st (1 − 1/N)², exact.
    pub fn stationary_temperature_finite(&self, strength: f64, frequency: f64, particles: usize) -> f64 {
        let f = 1.0 - 1.0 / particles as f64;
        self.stationary_temperature(strength, frequency) * f * f
    }

    /// μ_n = ⟨|v|^(2n)⟩/⟨|v|²⟩^n for n = 0 … `order` (≤ MAX_ORDER); `None` from the
    /// first order that diverges on (the cooling state's power-law tail).
    pub fn scaled_moments(&self, state: State, order: usize) -> Vec<Option<f64>> {
        assert!(order <= MAX_ORDER);
        let d = self.d as f64;
        let l1 = self.decay(1);
        let mut mu: Vec<Option<f64>> = vec![Some(1.0), Some(1.0)];
        // White noise in units where M_1 = 1: D/ν0 = λ_1/(2d).
        let noise = l1 / (2.0 * d);
        for n in 2..=order {
            let known: Option<Vec<f64>> = mu.iter().copied().collect();
            let value = known.and_then(|m| {
                let gain: f64 = (1..n).map(|p| self.coefficients[n][p] * m[p] * m[n - p]).sum();
                match state {
                    State::Cooling => {
                        let rate = self.decay(n) - n as f64 * l1;
                        (rate > 0.0).then(|| gain / rate)
                    }
                    State::Heated => {
                        let nf = n as f64;
                        Some((gain + 2.0 * nf * (2.0 * nf + d - 2.0) * noise * m[n - 1]) / self.decay(n))
                    }
                }
            });
            mu.push(value);
        }
        mu
    }

    /// ⟨c^(2n)⟩ with c = v/√(2T): μ_n (d/2)^n.
    pub fn reduced_moment(&self, state: State, n: usize) -> Option<f64> {
        self.scaled_moments(state, n)[n].map(|m| m * libm::pow(self.d as f64 / 2.0, n as f64))
    }

    /// a2 = (d/(d+2))μ_2 − 1, or `None` where ⟨c⁴⟩ diverges.
    pub fn a2(&self, state: State) -> Option<f64> {
        let d = self.d as f64;
        self.scaled_moments(state, 2)[2].map(|m| d / (d + 2.0) * m - 1.0)
    }

    /// a3 = 1 + 3a2 − d²μ_3/((d+2)(d+4)), or `None` where ⟨c⁶⟩ diverges.
    pub fn a3(&self, state: State) -> Option<f64> {
        let d = self.d as f64;
        let mu = self.scaled_moments(state, 3);
        Some(1.0 + 3.0 * (d / (d + 2.0) * mu[2]? - 1.0) - d * d * mu[3]? / ((d + 2.0) * (d + 4.0)))
    }

    /// The root s* > 1 of λ_s = sλ_1: the cooling state's f(c) ~ c^(−d−2s*) (its
    /// scaled moments diverge from order 2s* on); `None` if there is none below 60
    /// (α = 1, where λ_s < sλ_1 never changes sign).
    pub fn cooling_tail_root(&self) -> Option<f64> {
        let l1 = self.decay(1);
        let g = |s: f64| self.decay_real(s) - s * l1;
        // g(1) = 0 and g > 0 just above 1 where a root exists above; scan, then bisect.
        let (mut lo, mut step) = (1.0 + 1e-6, 0.05);
        if g(lo) <= 0.0 {
            return None;
        }
        while lo < 60.0 {
            let hi = lo + step;
            if g(hi) <= 0.0 {
                let (mut x0, mut x1) = (lo, hi);
                for _ in 0..100 {
                    let m = 0.5 * (x0 + x1);
                    if g(m) > 0.0 {
                        x0 = m;
                    } else {
                        x1 = m;
                    }
                }
                return Some(0.5 * (x0 + x1));
            }
            lo = hi;
            step = (step * 1.05).min(1.0);
        }
        None
    }

    /// σ = d + 2s* of Ben-Naim & Krapivsky's P(v) ~ v^(−σ) (the d-dimensional law).
    pub fn cooling_tail_exponent(&self) -> Option<f64> {
        self.cooling_tail_root().map(|s| self.d as f64 + 2.0 * s)
    }

    /// The exponent of one component's tail P(c_x) ~ |c_x|^(−(1+2s*)) (the marginal of
    /// the d-dimensional power law).
    pub fn cooling_marginal_exponent(&self) -> Option<f64> {
        self.cooling_tail_root().map(|s| 1.0 + 2.0 * s)
    }

    /// a of the white-noise tail exp(−a c), c = v/√(2T): √(8d/(1−α²)).
    pub fn heated_tail_rate(&self) -> f64 {
        (8.0 * self.d as f64 / (1.0 - self.alpha * self.alpha)).sqrt()
    }
}

/// C_(n,p) for n ≤ `order` (see the module documentation), with the angular averages
/// by the exact Gauss rule of [`cosine_rule`].
fn coefficients(d: usize, alpha: f64, order: usize) -> Vec<Vec<f64>> {
    let a = 0.5 * (1.0 + alpha);
    let b = 2.0 * a - a * a;
    let cross = 2.0 * a * (1.0 - a);
    let (u, w) = cosine_rule(d, order + 2);
    // ⟨(1 − b u²)^i u^j⟩ and ⟨u^j⟩ by the same rule (degree ≤ 2·order).
    let average = |f: &dyn Fn(f64) -> f64| u.iter().zip(&w).map(|(x, w)| w * f(*x)).sum::<f64>();
    let factorial = |k: usize| (1..=k).map(|x| x as f64).product::<f64>();
    (0..=order)
        .map(|n| {
            (0..=n)
                .map(|p| {
                    let mut total = 0.0;
                    for j in (0..=n).step_by(2) {
                        let (Some(i), Some(k)) = (p.checked_sub(j / 2), (n - p).checked_sub(j / 2)) else { continue };
                        let multinomial = factorial(n) / (factorial(i) * factorial(j) * factorial(k));
                        let first = average(&|x| libm::pow(1.0 - b * x * x, i as f64) * libm::pow(x, j as f64));
                        let second = average(&|x| libm::pow(x, (j + 2 * k) as f64));
                        total += multinomial * first * libm::pow(cross, j as f64) * libm::pow(a, 2.0 * k as f64) * second;
                    }
                    total
                })
                .collect()
        })
        .collect()
}

/// The analytic predictions of the IMM for a scene of the constant rule (d, α, N,
/// ν0; `strength` = D under white noise, `None` in free cooling), in the scene's
/// reduced units, by the observable names of `run::summarise`. The model is named in
/// every note.
pub fn predictions(d: usize, alpha: f64, strength: Option<f64>, frequency: f64, particles: usize) -> Vec<(&'static str, f64, &'static str)> {
    let model = Model::new(d, alpha);
    let mut out = Vec::new();
    let state = if strength.is_some() { State::Heated } else { State::Cooling };
    if let Some(a2) = model.a2(state) {
        out.push(("a2", a2, "exact, inelastic Maxwell model (Ernst & Brito), N → ∞ (theory::maxwell)"));
        out.push(("kurtosis", 3.0 * a2, "3·a2 (isotropic), exact, inelastic Maxwell model (Ernst & Brito), N → ∞"));
    }
    if let Some(a3) = model.a3(state) {
        out.push(("a3", a3, "exact, inelastic Maxwell model (Ernst & Brito), N → ∞ (theory::maxwell)"));
    }
    match strength {
        Some(strength) if alpha < 1.0 => {
            out.push((
                "temperature",
                model.stationary_temperature_finite(strength, frequency, particles),
                "T_st = 4dD(1 − 1/N)²/(ν0(1−α²)), exact at this N, inelastic Maxwell model (Ernst & Brito)",
            ));
        }
        Some(_) => {}
        None => {
            out.push((
                "energy_drift_rate",
                -model.cooling_per_collision_finite(particles),
                "d ln T per collision per particle = (N/2) ln(1 − (1−α²)/(d(N−1))), exact for E[T] at this N, inelastic Maxwell model",
            ));
            if let Some(s) = model.cooling_marginal_exponent() {
                out.push(("power_law_exponent", s, "P(c_x) ~ |c_x|^(−(1+2s*)), s* the root of λ_s = sλ_1, inelastic Maxwell model (Ben-Naim & Krapivsky; Ernst & Brito)"));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Gauss rule of the cosine law reproduces its moments Γ(k+½)Γ(d/2)/(√πΓ(k+d/2))
    /// (1/d for k = 1) up to the rule's degree.
    #[test]
    fn cosine_rule_is_exact() {
        for d in 1..=3 {
            let n = 8;
            let (u, w) = cosine_rule(d, n);
            for k in 0..n {
                let s: f64 = u.iter().zip(&w).map(|(u, w)| w * u.powi(2 * k as i32)).sum();
                let exact = cosine_moment(d, k as f64);
                assert!((s - exact).abs() < 1e-14, "d = {d}, k = {k}: {s} against {exact}");
            }
            assert!((cosine_moment(d, 1.0) - 1.0 / d as f64).abs() < 1e-15);
        }
    }

    /// Energy: λ_1 = (1−α²)/(2d) (Ernst & Brito's γ = 2pq/d with p = (1+α)/2), and
    /// C_(n,·) sums to E|v1'|^(2n) of two particles at rest but one: the real-order
    /// λ_s agrees with the integer one.
    #[test]
    fn decay_rates() {
        for d in 1..=3 {
            for alpha in [0.0, 0.3, 0.8, 1.0] {
                let m = Model::new(d, alpha);
                assert!((m.decay(1) - (1.0 - alpha * alpha) / (2.0 * d as f64)).abs() < 1e-14);
                for n in 1..=6 {
                    assert!((m.decay(n) - m.decay_real(n as f64)).abs() < 1e-12, "d = {d}, α = {alpha}, n = {n}");
                }
            }
        }
    }

    /// The closed forms of the literature: the cooling state's
    /// a2 = 6(1−α)²/(4d − 7 + 3α(2−α)) (Ernst & Brito 2002; Santos, Physica A 321,
    /// 442, 2003), infinite in d = 1 (4d − 7 + 3α(2−α) = −3(1−α)² < 0); the 1D
    /// cooling state's tail c^(−4) (s* = 3/2, Baldassarri, Marconi & Puglisi 2002) at
    /// every α; T_st = 4dD/(ν0(1−α²)).
    #[test]
    fn literature_closed_forms() {
        for d in 2..=3 {
            for alpha in [0.0, 0.2, 0.5, 0.8, 0.95] {
                let m = Model::new(d, alpha);
                let df = d as f64;
                let closed = 6.0 * (1.0 - alpha).powi(2) / (4.0 * df - 7.0 + 3.0 * alpha * (2.0 - alpha));
                let a2 = m.a2(State::Cooling).expect("finite in d ≥ 2");
                assert!((a2 - closed).abs() < 1e-12 * closed.max(1.0), "d = {d}, α = {alpha}: {a2} against {closed}");
            }
        }
        for alpha in [0.0, 0.3, 0.7, 0.9] {
            let m = Model::new(1, alpha);
            assert_eq!(m.a2(State::Cooling), None);
            let s = m.cooling_tail_root().expect("a root");
            assert!((s - 1.5).abs() < 1e-9, "α = {alpha}: s* = {s}");
            assert!((m.stationary_temperature(0.7, 2.0) - 4.0 * 0.7 / (2.0 * (1.0 - alpha * alpha))).abs() < 1e-14);
        }
    }

    /// The white-noise a2 against the closed forms derived independently with a
    /// computer-algebra system from the same hierarchy written with the cosine
    /// moments' Γ formula: d = 1: 2(1−α²)/(7+α²); d = 2:
    /// 6(1−α)²(1+α)/(33 − 25α + 3α² − 3α³); d = 3: 6(1−α)²(1+α)/(45 − 29α + 3α² − 3α³).
    #[test]
    fn heated_a2_closed_forms() {
        for alpha in [0.0, 0.3, 0.6, 0.9] {
            let a: f64 = alpha;
            let closed = [
                2.0 * (1.0 - a * a) / (7.0 + a * a),
                6.0 * (1.0 - a).powi(2) * (1.0 + a) / (33.0 - 25.0 * a + 3.0 * a * a - 3.0 * a * a * a),
                6.0 * (1.0 - a).powi(2) * (1.0 + a) / (45.0 - 29.0 * a + 3.0 * a * a - 3.0 * a * a * a),
            ];
            for d in 1..=3 {
                let got = Model::new(d, alpha).a2(State::Heated).unwrap();
                assert!((got - closed[d - 1]).abs() < 1e-13, "d = {d}, α = {alpha}: {got} against {}", closed[d - 1]);
            }
        }
    }

    /// The coefficients against a seeded Monte Carlo of the collision itself: two
    /// particles of speeds r1, r2 in uniform random directions, σ̂ uniform, |v1'|^(2n)
    /// averaged (n = 2, 3; 10⁶ draws, 5 standard errors).
    #[test]
    fn coefficients_against_monte_carlo() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        let unit = |d: usize, rng: &mut rand_chacha::ChaCha8Rng| -> [f64; 3] {
            loop {
                let mut v = [0.0; 3];
                for x in v.iter_mut().take(d) {
                    *x = rng.random::<f64>() * 2.0 - 1.0;
                }
                let r2: f64 = v.iter().map(|x| x * x).sum();
                if r2 > 1e-6 && r2 < 1.0 {
                    return v.map(|x| x / r2.sqrt());
                }
            }
        };
        for d in 1..=3 {
            let alpha = 0.4;
            let m = Model::new(d, alpha);
            let a = 0.5 * (1.0 + alpha);
            let (r1, r2) = (1.3, 0.6);
            let draws = 1_000_000;
            for n in [2usize, 3] {
                let (mut s, mut s2) = (0.0, 0.0);
                for _ in 0..draws {
                    let (e1, e2, sigma) = (unit(d, &mut rng), unit(d, &mut rng), unit(d, &mut rng));
                    let g: f64 = (0..3).map(|k| (r1 * e1[k] - r2 * e2[k]) * sigma[k]).sum();
                    let v1: f64 = (0..3).map(|k| (r1 * e1[k] - a * g * sigma[k]).powi(2)).sum();
                    let x = v1.powi(n as i32);
                    s += x;
                    s2 += x * x;
                }
                let mean = s / draws as f64;
                let se = ((s2 / draws as f64 - mean * mean) / draws as f64).sqrt();
                let exact: f64 = (0..=n).map(|p| m.coefficient(n, p) * r1.powi(2 * p as i32) * r2.powi(2 * (n - p) as i32)).sum();
                println!("d = {d}, n = {n}: Monte Carlo {mean:.6} ± {se:.6}, quadrature {exact:.6}");
                assert!((mean - exact).abs() < 5.0 * se, "d = {d}, n = {n}");
            }
        }
    }

    /// Free-cooling tail exponents of Ben-Naim & Krapivsky's P(v) ~ v^(−σ), σ = d + 2s*:
    /// every scaled moment below 2s* is finite and the first one above is not.
    #[test]
    fn tail_root_bounds_the_finite_moments() {
        for (d, alpha) in [(2, 0.3), (2, 0.7), (3, 0.3), (3, 0.5)] {
            let m = Model::new(d, alpha);
            let s = m.cooling_tail_root().unwrap();
            let mu = m.scaled_moments(State::Cooling, MAX_ORDER);
            let first_missing = mu.iter().position(Option::is_none).unwrap_or(MAX_ORDER + 1);
            println!("d = {d}, α = {alpha}: s* = {s:.6}, σ = {:.6}, first diverging μ_n: n = {first_missing}", d as f64 + 2.0 * s);
            assert_eq!(first_missing, s.ceil() as usize);
        }
    }
}

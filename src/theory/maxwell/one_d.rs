//! The exact one-dimensional distributions of the inelastic Maxwell model, in the
//! project's variable c = v/√(2T) (⟨c²⟩ = 1/2), with their bin integrals.
//!
//! **Free cooling** (Baldassarri, Marconi & Puglisi, Europhys. Lett. 58, 14, 2002):
//! the scaling state is f(w) = 2/(π(1 + w²)²) in w = v/√T (⟨w²⟩ = 1), for every
//! α < 1; in c = w/√2, P(c) = 2√2/(π(1 + 2c²)²). Its tail is c^(−4): ⟨c⁴⟩ and every
//! higher moment diverge, so a2, the kurtosis and a3 do not exist (a finite-N run
//! measures values that grow with N and whose time averages have no standard
//! error). ∫₀^c P = (w/(1+w²) + arctan w)/π, w = √2 c.
//!
//! **White noise** (Ben-Naim & Krapivsky, PRE 61, R5, 2000; inverted by Santos &
//! Ernst, PRE 68, 011305, 2003). In Fourier space the stationary equation is
//! φ(k)(1 + (D/ν0)k²) = φ(pk)φ(qk) (a collision maps v1 to q v1 + p v2, p = (1+α)/2,
//! q = (1−α)/2; the noise is −Dk²), whose solution by iteration is the product
//! φ(k) = Π_(n≥0) Π_(m=0..n) (1 + λ_(n,m) k²)^(−C(n,m)), λ_(n,m) = λ0 p^(2m) q^(2(n−m)),
//! with λ0 = (D/ν0)/(2T_st) = (1−α²)/8 in c (T_st = 4D/(ν0(1−α²))). Its poles nearest
//! the real axis, ±i a, a = 1/√λ0 = √8/√(1−α²), give the tail A0 e^(−a|c|):
//! Santos & Ernst's a = 2/√(1−α²) is the same in their w = v/√T (w = √2 c).
//!
//! The density is evaluated by moving the Fourier contour past the first pole
//! (for c > 0): f(c) = A0 e^(−a c) + e^(−y c) R(c), with
//! A0 = (a/2) Π_((n,m)≠(0,0)) (1 − λ_(n,m)/λ0)^(−C(n,m)) (the residue) and
//! R(c) = (1/π) Re ∫₀^∞ e^(−ixc) φ(x − iy) dx on a line Im k = −y between the first
//! pole and the next, a/p. R is an integral of a function analytic in a strip about
//! the line, by composite Gauss–Legendre; its absolute error ε multiplies
//! e^(−yc) < e^(−ac), so the relative error of f stays near ε everywhere, deep in the
//! tail too. Bin integrals integrate e^(−(y+ix)c) analytically. ln φ is summed
//! explicitly over the levels n where some λ_(n,m)|k|² ≥ 1/2 and, beyond, by the
//! series ln(1+z) = Σ_j (−1)^(j+1) z^j/j, whose level sums are geometric:
//! Σ_m C(n,m) λ_(n,m)^j = λ0^j (p^(2j) + q^(2j))^n.

use crate::theory::quadrature::legendre;
use std::f64::consts::PI;

/// The 1D cooling state's density P(c) = 2√2/(π(1 + 2c²)²).
pub fn cooling_density(c: f64) -> f64 {
    let w2 = 2.0 * c * c;
    2.0 * std::f64::consts::SQRT_2 / (PI * (1.0 + w2) * (1.0 + w2))
}

/// ∫_a^b of the cooling state's density.
pub fn cooling_integral(a: f64, b: f64) -> f64 {
    let half = |c: f64| {
        let w = std::f64::consts::SQRT_2 * c;
        (w / (1.0 + w * w) + libm::atan(w)) / PI
    };
    half(b) - half(a)
}

/// The exact Hill functional of the cooling state above |c| = t: 1 + 1/E[ln(|c|/t) | |c| > t],
/// what a Hill estimate at threshold t converges to (→ 4 as t → ∞), by Gauss–Legendre
/// in ln(c/t) (the integrand decays as e^(−3x)).
pub fn cooling_hill(t: f64) -> f64 {
    let (x, w) = legendre(400, 0.0, 40.0);
    let (mut mass, mut log) = (0.0, 0.0);
    for (x, w) in x.iter().zip(&w) {
        let c = t * libm::exp(*x);
        let p = cooling_density(c) * c * w;
        mass += p;
        log += p * x;
    }
    1.0 + mass / log
}

/// A complex number (just what the contour integral needs).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    fn new(re: f64, im: f64) -> Self {
        Complex { re, im }
    }
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    fn mul(self, o: Complex) -> Complex {
        Complex::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn scale(self, s: f64) -> Complex {
        Complex::new(self.re * s, self.im * s)
    }
    fn div(self, o: Complex) -> Complex {
        let n = o.re * o.re + o.im * o.im;
        Complex::new((self.re * o.re + self.im * o.im) / n, (self.im * o.re - self.re * o.im) / n)
    }
    fn exp(self) -> Complex {
        let r = libm::exp(self.re);
        Complex::new(r * libm::cos(self.im), r * libm::sin(self.im))
    }
    /// The principal logarithm (exp of a sum of logarithms is the product whatever
    /// their branches).
    fn ln(self) -> Complex {
        Complex::new(0.5 * libm::log(self.re * self.re + self.im * self.im), libm::atan2(self.im, self.re))
    }
    fn norm(self) -> f64 {
        (self.re * self.re + self.im * self.im).sqrt()
    }
}

/// One representation of the density for c ≥ 0: e^(−yc) R(c) on the line Im k = −y,
/// plus A e^(−ac) if the line lies beyond the first pole (A = 0 before it).
#[derive(Clone, Debug)]
struct Contour {
    y: f64,
    residue: f64,
    rate: f64,
    /// Nodes x ≥ 0, weights and φ(x − iy).
    nodes: Vec<(f64, f64, Complex)>,
}

impl Contour {
    /// The line Im k = −y, its integrand analytic within `strip` of it: panels of a
    /// third of that, 20 Gauss–Legendre points each, until |φ| < 1e-19 of its largest.
    fn new(alpha: f64, y: f64, strip: f64, residue: f64, rate: f64) -> Self {
        let panel = strip / 3.0;
        let (gx, gw) = legendre(20, 0.0, 1.0);
        let (mut nodes, mut start, mut largest) = (Vec::new(), 0.0, 0.0f64);
        loop {
            let mut panel_max: f64 = 0.0;
            for (x, w) in gx.iter().zip(&gw) {
                let k = Complex::new(start + panel * x, -y);
                let phi = log_phi(alpha, k, false).exp();
                panel_max = panel_max.max(phi.norm());
                nodes.push((k.re, w * panel, phi));
            }
            largest = largest.max(panel_max);
            start += panel;
            if panel_max < 1e-19 * largest || start > 1e4 * rate {
                break;
            }
        }
        Contour { y, residue, rate, nodes }
    }

    fn density(&self, c: f64) -> f64 {
        let mut s = 0.0;
        for &(x, w, phi) in &self.nodes {
            s += w * Complex::new(0.0, -x * c).exp().mul(phi).re;
        }
        self.residue * libm::exp(-self.rate * c) + libm::exp(-self.y * c) * s / PI
    }

    /// ∫_lo^hi for 0 ≤ lo ≤ hi, each term integrated between the limits (no
    /// difference of two integrals from 0, which would cancel in the tail).
    fn integral(&self, lo: f64, hi: f64) -> f64 {
        let pole = self.residue * (libm::exp(-self.rate * lo) - libm::exp(-self.rate * hi)) / self.rate;
        let mut s = 0.0;
        for &(x, w, phi) in &self.nodes {
            // ∫_lo^hi e^(−(y+ix)u) du = (e^(−(y+ix)lo) − e^(−(y+ix)hi))/(y + ix).
            let z = Complex::new(self.y, x);
            let difference = Complex::new(-self.y * lo, -x * lo).exp().add(Complex::new(-self.y * hi, -x * hi).exp().scale(-1.0));
            s += w * difference.div(z).mul(phi).re;
        }
        pole + s / PI
    }

    /// Σ w|φ|: a bound on the absolute value of the contour's part before e^(−yc).
    fn size(&self) -> f64 {
        self.nodes.iter().map(|(_, w, phi)| w * phi.norm()).sum::<f64>() / PI
    }
}

/// The white-noise steady state of the 1D IMM at restitution α (see the module
/// documentation): its density, bin integrals and characteristic function. Near
/// c = 0 the density is taken from a line before the first pole (y = a/2, no
/// residue): beyond it the residue A0 can be large (10³ at α = 0.8, where the next
/// poles are near) and cancel against the line's part. From the c where the inner
/// line's error bound falls below the outer one's on, the line beyond the first
/// pole is used.
#[derive(Clone, Debug)]
pub struct HeatedDensity {
    pub alpha: f64,
    /// a = √8/√(1−α²): the tail e^(−a|c|).
    pub tail_rate: f64,
    /// A0 of the tail A0 e^(−a|c|).
    pub tail_amplitude: f64,
    inner: Contour,
    outer: Contour,
    /// Where the outer representation takes over.
    switch: f64,
}

impl HeatedDensity {
    /// Builds the density for 0 ≤ α < 1.
    pub fn new(alpha: f64) -> Self {
        assert!((0.0..1.0).contains(&alpha));
        let a = (8.0 / (1.0 - alpha * alpha)).sqrt();
        let next = a / (0.5 * (1.0 + alpha));
        let tail_amplitude = 0.5 * a * log_phi(alpha, Complex::new(0.0, -a), true).exp().re;
        let inner = Contour::new(alpha, 0.5 * a, 0.5 * a, 0.0, a);
        let outer = Contour::new(alpha, 0.5 * (a + next), 0.5 * (next - a), tail_amplitude, a);
        // Errors ε·size·e^(−yc) (inner, y = a/2) against ε·A0·e^(−ac) (outer, its
        // cancellation): the inner line wins below ln(A0/size)/(a/2).
        let switch = (libm::log(tail_amplitude / inner.size()) / (a - inner.y)).max(0.0);
        HeatedDensity { alpha, tail_rate: a, tail_amplitude, inner, outer, switch }
    }

    /// P(c), normalised over the real line, ⟨c²⟩ = 1/2.
    pub fn density(&self, c: f64) -> f64 {
        let c = c.abs();
        if c < self.switch {
            self.inner.density(c)
        } else {
            self.outer.density(c)
        }
    }

    /// ∫_lo^hi P for 0 ≤ lo ≤ hi.
    fn positive_integral(&self, lo: f64, hi: f64) -> f64 {
        let cut = self.switch.clamp(lo, hi);
        self.inner.integral(lo, cut) + self.outer.integral(cut, hi)
    }

    /// ∫_lo^hi P (any lo < hi: the density is even).
    pub fn integral(&self, lo: f64, hi: f64) -> f64 {
        match (lo < 0.0, hi < 0.0) {
            (false, _) => self.positive_integral(lo, hi),
            (true, true) => self.positive_integral(-hi, -lo),
            (true, false) => self.positive_integral(0.0, -lo) + self.positive_integral(0.0, hi),
        }
    }

    /// φ(k) = ⟨e^(ikc)⟩ for real k, from the product.
    pub fn characteristic(&self, k: f64) -> f64 {
        log_phi(self.alpha, Complex::new(k, 0.0), false).exp().re
    }
}

/// ln φ(k) = −Σ_(n,m) C(n,m) ln(1 + λ_(n,m)k²) at complex k (without the (0, 0)
/// factor when `skip_first`, for the residue at the first pole).
fn log_phi(alpha: f64, k: Complex, skip_first: bool) -> Complex {
    let lambda0 = (1.0 - alpha * alpha) / 8.0;
    let (p, q) = (0.5 * (1.0 + alpha), 0.5 * (1.0 - alpha));
    let big = p.max(q);
    let k2 = k.mul(k);
    let size = k2.norm() * lambda0;
    // Levels below `explicit` have some |λk²| ≥ 1/2 (at the residue, |λ/λ0| up to p²).
    let mut explicit = 1usize;
    while size * libm::pow(big, 2.0 * explicit as f64) >= 0.5 {
        explicit += 1;
    }
    let mut total = Complex::new(0.0, 0.0);
    for n in 0..explicit {
        let mut binomial = 1.0f64;
        for m in 0..=n {
            if m > 0 {
                binomial = binomial * (n - m + 1) as f64 / m as f64;
            }
            if skip_first && n == 0 {
                continue;
            }
            let lambda = lambda0 * libm::pow(p, 2.0 * m as f64) * libm::pow(q, 2.0 * (n - m) as f64);
            let term = Complex::new(1.0, 0.0).add(k2.scale(lambda)).ln();
            total = total.add(term.scale(-binomial));
        }
    }
    // Levels n ≥ explicit: −Σ_j (−1)^(j+1)/j (λ0k²)^j Σ_(n≥explicit) r_j^n, r_j = p^(2j) + q^(2j).
    let z = k2.scale(lambda0);
    let mut power = Complex::new(1.0, 0.0);
    for j in 1..400 {
        power = power.mul(z);
        let r = libm::pow(p, 2.0 * j as f64) + libm::pow(q, 2.0 * j as f64);
        let levels = libm::pow(r, explicit as f64) / (1.0 - r);
        let sign = if j % 2 == 1 { -1.0 } else { 1.0 };
        let term = power.scale(sign * levels / j as f64);
        total = total.add(term);
        if term.norm() < 1e-18 * total.norm().max(1e-300) {
            break;
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::maxwell::{Model, State};

    /// The cooling state: normalised, ⟨c²⟩ = 1/2, the bin integrals sum to the
    /// integral, and the Hill functional tends to 4.
    #[test]
    fn cooling_state() {
        assert!((cooling_integral(-1e9, 1e9) - 1.0).abs() < 1e-8);
        let (x, w) = legendre(2000, -60.0, 60.0);
        let m2: f64 = x.iter().zip(&w).map(|(c, w)| w * c * c * cooling_density(*c)).sum();
        // The c^(−4) tail leaves 2∫_60^∞ c²P ≈ √2/(60π) outside (next term O(60⁻³)).
        assert!((m2 - (0.5 - 2f64.sqrt() / (60.0 * PI))).abs() < 1e-5, "{m2}");
        assert!((cooling_hill(1e4) - 4.0).abs() < 1e-3);
        assert!(cooling_hill(2.0) < cooling_hill(4.0));
    }

    /// The white-noise density: normalised, with the moments of the hierarchy
    /// (⟨c²⟩ = 1/2, ⟨c⁴⟩, ⟨c⁶⟩, ⟨c⁸⟩ of `Model`), the bin integrals consistent with the
    /// density, and the density equal to a direct Fourier inversion of the product
    /// on the real axis, (1/π)∫₀^∞ cos(kc)φ(k)dk (a different contour and rule),
    /// to 1e-12 where that inversion is accurate.
    #[test]
    fn heated_state_is_consistent() {
        for alpha in [0.0, 0.3, 0.8] {
            let h = HeatedDensity::new(alpha);
            let model = Model::new(1, alpha);
            let total = h.integral(-60.0, 60.0);
            let (x, w) = legendre(3000, 0.0, 60.0);
            let moment = |n: i32| 2.0 * x.iter().zip(&w).map(|(c, w)| w * c.powi(2 * n) * h.density(*c)).sum::<f64>();
            println!("α = {alpha}: a = {:.6}, A0 = {:.9}, ∫P = {total:.15}, switch at c = {:.3}", h.tail_rate, h.tail_amplitude, h.switch);
            assert!((total - 1.0).abs() < 1e-13);
            for n in 1..=4 {
                let exact = model.reduced_moment(State::Heated, n as usize).unwrap();
                let got = moment(n);
                println!("   ⟨c^{}⟩ = {got:.15} (hierarchy {exact:.15})", 2 * n);
                assert!((got / exact - 1.0).abs() < 1e-11);
            }
            for (lo, hi) in [(-0.3, 0.2), (1.0, 1.1), (4.0, 4.05)] {
                let (gx, gw) = legendre(40, lo, hi);
                let direct: f64 = gx.iter().zip(&gw).map(|(c, w)| w * h.density(*c)).sum();
                println!("   ∫ over [{lo}, {hi}]: {:.15e}, Gauss–Legendre of P {direct:.15e}", h.integral(lo, hi));
                assert!((h.integral(lo, hi) / direct - 1.0).abs() < 1e-12);
            }
            let (kx, kw) = legendre(4000, 0.0, 400.0);
            for c in [0.0, 0.5, 1.0, 2.0] {
                let fourier: f64 = kx.iter().zip(&kw).map(|(k, w)| w * libm::cos(k * c) * h.characteristic(*k)).sum::<f64>() / PI;
                println!("   P({c}) = {:.15}, Fourier {fourier:.15}", h.density(c));
                assert!((h.density(c) - fourier).abs() < 1e-12);
            }
        }
    }
}

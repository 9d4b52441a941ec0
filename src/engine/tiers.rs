//! Two speed tiers: an exact pair majorant tighter than 2·max|v| for a gas whose
//! velocities change only in collisions (free cooling).
//!
//! With one global bound B = 2m (m ≥ max|v|) every pair is proposed at the same rate
//! and accepted with |g|/B, so the fastest particle sets the cost of all of them. The
//! tiers split the particles at a speed u ≤ m into the slow (|v| ≤ u) and the fast
//! (|v| > u, listed in `fast`). Since |g| ≤ |v_i| + |v_j| in any frame, a pair's
//! collision rate c·|g| is covered by two independent proposal streams:
//!
//! - **A**, at rate Λ_A = r·2u: a uniform pair; rejected if either particle is
//!   fast, else accepted with |g|/(2u) (both speeds ≤ u).
//! - **B**, at rate Λ_B = r·2S(u + m)/N: a uniform slot of S ≥ |F| (rejected if
//!   empty), its fast particle f, and a partner j uniform over the other N − 1;
//!   accepted with |g|/(u + m) if j is slow, and with |g|/(2(u + m)) if j is fast
//!   (a fast–fast pair is proposed from either end).
//!
//! Here r is the engine's rate per unit bound, r·B the candidate rate of the
//! single-bound scheme. Each unordered pair then collides at exactly the rate of
//! that scheme, r·|g|/(N(N−1)/2), with no exceedance possible while the tiers
//! hold their invariant: a particle is in `fast` exactly when |v|² > u². The
//! candidates per collision fall from B/⟨|g|⟩ to (2u + 2S(u + m)/N)/⟨|g|⟩; u is
//! chosen at each rebuild to minimise that rate (a few per cent of the particles
//! end up fast).
//!
//! A lazily forced gas has stale velocities whose kicks no tier bound covers, so
//! the tiers are used only where velocities are current (free cooling).

use crate::geometry::dot;
use serde::{Deserialize, Serialize};

/// Tiers are kept only where they cut the candidate rate to this fraction of the
/// single bound's 2m or less: a tiered candidate costs about twice a plain one (a
/// second unpredictable branch, the fast particle's uncached velocity), so that at
/// 0.5 (2D free cooling at α = 0.5) they lost 9 % and at 0.42 (1D) gained a quarter
/// (benches/README.md).
pub const MIN_GAIN: f64 = 0.45;

/// Marks a slow particle in `Tiers::position`.
const SLOW: u32 = u32::MAX;

/// The fast tier and its threshold. Everything but `position` is saved in
/// checkpoints: the order of `fast` depends on the run's history, and the
/// candidates drawn from it depend on that order.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Tiers {
    /// u²: a particle is fast when its stored |v|² exceeds this.
    pub threshold2: f64,
    /// Indices of the fast particles.
    pub fast: Vec<u32>,
    /// S ≥ |fast|: the slots the proposal rate of B covers. Raised (and the
    /// rates recomputed) only when a particle joins a full list.
    pub slots: u32,
    /// Where each fast particle sits in `fast` (`SLOW` for slow ones).
    #[serde(skip)]
    position: Vec<u32>,
}

/// The per-candidate constants that follow from the tiers and the bound m.
#[derive(Clone, Copy, Debug)]
pub struct TierRates {
    /// (Λ_A + Λ_B)/r, the effective bound: the candidate rate is r times this.
    pub effective: f64,
    /// Probability Λ_B/(Λ_A + Λ_B) that a candidate is of kind B.
    pub p_fast: f64,
    /// A uniform w ∈ [p_fast, 1) maps to an acceptance threshold (w − p_fast)·scale_slow
    /// on |g| for kind A: 2u/(1 − p_fast).
    pub scale_slow: f64,
    /// And w ∈ (0, p_fast) to w·scale_fast for kind B with a slow partner:
    /// (u + m)/p_fast (twice that with a fast partner).
    pub scale_fast: f64,
    /// Squared bounds of the two kinds, 4u² and (u + m)², for counting exceedances.
    pub bound2_slow: f64,
    pub bound2_fast: f64,
}

impl Tiers {
    /// Tiers for these velocities with m = `max_speed` ≥ max|v|: u chosen from the
    /// speeds' quarter-octave histogram to minimise the candidate rate, then the
    /// fast list in index order. `None` if they would not cut the rate below
    /// [`MIN_GAIN`] times the single bound's (the engine then uses that bound), or
    /// if a speed is not finite (the engine then reports the overflow). `old`
    /// lends its storage.
    pub fn build<const D: usize>(velocity: &[[f64; D]], max_speed: f64, old: Option<Self>) -> Option<Self> {
        let n = velocity.len();
        let (effective, threshold2) = best_threshold2(velocity, max_speed)?;
        let pays = effective <= MIN_GAIN * 2.0 * max_speed;
        if !pays {
            return None;
        }
        let (mut fast, mut position) = old.map_or((Vec::new(), Vec::new()), |t| (t.fast, t.position));
        fast.clear();
        if position.len() == n {
            position.fill(SLOW);
        } else {
            position = super::huge_page_vec(std::iter::repeat_n(SLOW, n));
        }
        let mut tiers = Tiers { threshold2, fast, slots: 0, position };
        for (k, v) in velocity.iter().enumerate() {
            if dot(v, v) > threshold2 {
                tiers.position[k] = tiers.fast.len() as u32;
                tiers.fast.push(k as u32);
            }
        }
        tiers.slots = slots_for(tiers.fast.len());
        Some(tiers)
    }

    /// The tiers as a checkpoint saves them (without `position`, which `restore`
    /// rebuilds).
    pub fn saved(&self) -> Self {
        Tiers { threshold2: self.threshold2, fast: self.fast.clone(), slots: self.slots, position: Vec::new() }
    }

    /// The tiers of a checkpoint, if they are those of its velocities and of its
    /// majorant m = `max_speed`: every particle with |v|² > u² listed once, no
    /// other, and no speed above m (beyond rounding), which the bounds rest on.
    pub fn restore<const D: usize>(mut self, velocity: &[[f64; D]], max_speed: f64) -> Option<Self> {
        let n = velocity.len();
        let m2 = max_speed * max_speed * (1.0 + 1e-12);
        if velocity.iter().map(|v| dot(v, v)).any(|s| s.is_nan() || s > m2) {
            return None;
        }
        self.position = super::huge_page_vec(std::iter::repeat_n(SLOW, n));
        let threshold_ok = self.threshold2 >= 0.0;
        if self.fast.len() > self.slots as usize || !threshold_ok {
            return None;
        }
        for (p, &k) in self.fast.iter().enumerate() {
            let k = k as usize;
            if k >= n || self.position[k] != SLOW || dot(&velocity[k], &velocity[k]) <= self.threshold2 {
                return None;
            }
            self.position[k] = p as u32;
        }
        let fast_count = velocity.iter().filter(|v| dot(v, v) > self.threshold2).count();
        (fast_count == self.fast.len()).then_some(self)
    }

    /// The constants of the candidate loop for the bound m = `max_speed` and N
    /// particles.
    pub fn rates(&self, max_speed: f64, n: usize) -> TierRates {
        let u = self.threshold2.sqrt();
        let slow = 2.0 * u;
        let fast = 2.0 * self.slots as f64 * (u + max_speed) / n as f64;
        let effective = slow + fast;
        let p_fast = fast / effective;
        TierRates {
            effective,
            p_fast,
            // u = 0 (exact zeros in the lowest bin) makes every candidate of kind B.
            scale_slow: if p_fast < 1.0 { slow / (1.0 - p_fast) } else { 0.0 },
            scale_fast: (u + max_speed) / p_fast,
            bound2_slow: slow * slow,
            bound2_fast: (u + max_speed) * (u + max_speed),
        }
    }

    /// Whether particle `k` is fast.
    #[inline(always)]
    pub fn is_fast(&self, k: usize) -> bool {
        self.position[k] != SLOW
    }

    /// Puts particle `k`, whose stored |v|² is now `speed2`, in its tier. Returns
    /// true if the slots had to grow (the caller recomputes the rates).
    #[inline(always)]
    pub fn update(&mut self, k: usize, speed2: f64) -> bool {
        let fast_now = speed2 > self.threshold2;
        if fast_now == self.is_fast(k) {
            return false;
        }
        if fast_now {
            self.position[k] = self.fast.len() as u32;
            self.fast.push(k as u32);
            if self.fast.len() > self.slots as usize {
                self.slots = slots_for(self.fast.len());
                return true;
            }
        } else {
            let p = self.position[k] as usize;
            let last = self.fast.pop().expect("a fast particle is listed");
            if last as usize != k {
                self.fast[p] = last;
                self.position[last as usize] = p as u32;
            }
            self.position[k] = SLOW;
        }
        false
    }

    /// Bytes per particle of the tiers' storage.
    pub fn bytes_per_particle(&self) -> usize {
        std::mem::size_of::<u32>()
    }
}

/// Equal tiers: the same threshold, slots and list (`position` follows from them).
impl PartialEq for Tiers {
    fn eq(&self, other: &Self) -> bool {
        self.threshold2.to_bits() == other.threshold2.to_bits() && self.slots == other.slots && self.fast == other.fast
    }
}

/// Slots for a fast list of `len`: an eighth more, so that a few particles can
/// join before the rate must change.
fn slots_for(len: usize) -> u32 {
    (len + len / 8 + 8).min(u32::MAX as usize) as u32
}

/// The u² among the quarter-octave edges of |v|² (and m² itself) that minimises
/// the effective bound 2u + 2·S(u)·(u + m)/N, S(u) the slots for the particles
/// above u; returns (that bound, u²), or `None` if a speed is not finite.
fn best_threshold2<const D: usize>(velocity: &[[f64; D]], max_speed: f64) -> Option<(f64, f64)> {
    // The 11 exponent bits and the top 2 mantissa bits of a finite |v|² ≥ 0 (the
    // sign bit is 0; a NaN may have it set, and would index past the end).
    const SHIFT: u32 = 50;
    let mut histogram = vec![0u32; 1 << (64 - SHIFT - 1)];
    for v in velocity {
        let s = dot(v, v);
        if !s.is_finite() {
            return None;
        }
        histogram[(s.to_bits() >> SHIFT) as usize] += 1;
    }
    let n = velocity.len() as f64;
    let m2 = max_speed * max_speed;
    let cost = |u2: f64, above: usize| {
        let u = u2.sqrt();
        2.0 * u + 2.0 * slots_for(above) as f64 * (u + max_speed) / n
    };
    let mut best = (cost(m2, 0), m2);
    let mut above = 0usize;
    for key in (0..histogram.len()).rev() {
        above += histogram[key] as usize;
        // Particles in this bin and above have |v|² ≥ its lower edge; the threshold
        // is just below it, so they are fast.
        let edge = f64::from_bits((key as u64) << SHIFT);
        if edge >= m2 || histogram[key] == 0 {
            continue;
        }
        let u2 = f64::from_bits(((key as u64) << SHIFT).saturating_sub(1));
        let c = cost(u2, above);
        if c < best.0 {
            best = (c, u2);
        }
    }
    Some(best)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{self, replica_stream};

    /// A 2D gas: Maxwellian at unit variance, except a fraction `hot` at 16 times
    /// the temperature (a heavy tail, as a cooling 1D gas or random restitution
    /// makes).
    fn gas(n: usize, hot: f64, seed: u64) -> Vec<[f64; 2]> {
        let mut rng = replica_stream(seed, 0);
        (0..n)
            .map(|_| {
                let s = if rng::uniform(&mut rng) < hot { 4.0 } else { 1.0 };
                [s * rng::normal(&mut rng), s * rng::normal(&mut rng)]
            })
            .collect()
    }

    fn max_speed(v: &[[f64; 2]]) -> f64 {
        v.iter().map(|x| dot(x, x)).fold(0.0, f64::max).sqrt()
    }

    /// The effective bound 2u + 2S(u)(u + m)/N at threshold u, by counting.
    fn effective_at(v: &[[f64; 2]], u: f64, m: f64) -> f64 {
        let above = v.iter().filter(|x| dot(x, x) > u * u).count();
        2.0 * u + 2.0 * slots_for(above) as f64 * (u + m) / v.len() as f64
    }

    /// The invariant: exactly the particles above u are listed, each once, where
    /// `position` says.
    fn check_invariant(t: &Tiers, v: &[[f64; 2]]) {
        for (k, x) in v.iter().enumerate() {
            assert_eq!(t.is_fast(k), dot(x, x) > t.threshold2, "particle {k}");
            if t.is_fast(k) {
                assert_eq!(t.fast[t.position[k] as usize] as usize, k);
            }
        }
        assert_eq!(t.fast.len(), v.iter().filter(|x| dot(x, x) > t.threshold2).count());
        assert!(t.fast.len() <= t.slots as usize);
    }

    /// A Maxwellian's tail is too thin for the tiers to pay (best effective bound
    /// about half of 2m, above `MIN_GAIN`); a 3 % hot fraction makes them pay. The
    /// chosen u is within the histogram's resolution of the best u on a fine grid
    /// (2000 values in (0, m]), and its rate is what counting gives.
    #[test]
    fn threshold_is_chosen_where_it_pays() {
        let cold = gas(100_000, 0.0, 3);
        let m = max_speed(&cold);
        let (best, _) = best_threshold2(&cold, m).unwrap();
        println!("Maxwellian: best effective bound {best:.3} = {:.3} × 2m", best / (2.0 * m));
        assert!(Tiers::build(&cold, m, None).is_none());
        assert!(best > MIN_GAIN * 2.0 * m && best < 0.6 * 2.0 * m);

        let hot = gas(100_000, 0.03, 3);
        let m = max_speed(&hot);
        let t = Tiers::build(&hot, m, None).expect("tiers pay for a heavy tail");
        check_invariant(&t, &hot);
        let r = t.rates(m, hot.len());
        let u = t.threshold2.sqrt();
        let grid = (1..=2000).map(|k| effective_at(&hot, m * k as f64 / 2000.0, m)).fold(f64::INFINITY, f64::min);
        println!("hot tail: m = {m:.3}, u = {u:.3}, fast {}, effective {:.3} (grid minimum {grid:.3}) against 2m = {:.3}", t.fast.len(), r.effective, 2.0 * m);
        assert!((r.effective - effective_at(&hot, u, m)).abs() < 1e-9 * m);
        assert!(r.effective <= 1.05 * grid, "chosen {:.4} against the grid's {grid:.4}", r.effective);
        assert!(r.effective < MIN_GAIN * 2.0 * m);
        assert!((r.p_fast * r.scale_fast - (u + m)).abs() < 1e-12 * m);
        assert!(((1.0 - r.p_fast) * r.scale_slow - 2.0 * u).abs() < 1e-12 * m);
    }

    /// Updates keep the invariant through random moves across the threshold, and a
    /// checkpoint's tiers are restored only if they match its velocities.
    #[test]
    fn updates_keep_the_invariant_and_restore_checks_it() {
        let mut v = gas(2000, 0.03, 4);
        let m = max_speed(&v);
        let mut t = Tiers::build(&v, m, None).expect("tiers pay for a heavy tail");
        let u = t.threshold2.sqrt();
        let mut rng = replica_stream(9, 0);
        let mut grew = 0;
        for _ in 0..20_000 {
            let (k, _) = rng::distinct_pair(&mut rng, v.len() as u32);
            v[k] = [2.0 * u * rng::uniform(&mut rng), 0.0];
            grew += t.update(k, dot(&v[k], &v[k])) as u32;
        }
        check_invariant(&t, &v);
        assert!(grew > 0, "the list never outgrew its slots");
        let m = max_speed(&v);
        let saved = serde_json::to_string(&t.saved()).unwrap();
        let back: Tiers = serde_json::from_str(&saved).unwrap();
        let back = back.restore(&v, m).expect("consistent tiers");
        assert_eq!(back.position, t.position);
        assert_eq!(back, t);
        let mut other = v.clone();
        other[t.fast[0] as usize] = [0.0, 0.0];
        assert!(serde_json::from_str::<Tiers>(&saved).unwrap().restore(&other, m).is_none());
        // A majorant below the fastest particle is refused.
        assert!(serde_json::from_str::<Tiers>(&saved).unwrap().restore(&v, 0.9 * m).is_none());
        // Rebuilt in the same storage, the tiers are those of a fresh build.
        assert_eq!(Tiers::build(&v, m, Some(t)), Tiers::build(&v, m, None));
    }

    /// A velocity that overflowed (inf, or NaN from inf − inf, whose sign bit may be
    /// set) gives no tiers instead of an index past the histogram: the engine then
    /// stops the run as an overflow.
    #[test]
    fn non_finite_speeds_give_no_tiers() {
        let mut v = gas(1000, 0.03, 5);
        let m = max_speed(&v);
        for bad in [f64::INFINITY, f64::NAN, -f64::NAN, f64::INFINITY - f64::INFINITY] {
            v[7] = [bad, 0.0];
            assert!(Tiers::build(&v, m, None).is_none(), "{bad}");
        }
    }
}

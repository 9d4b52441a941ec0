//! What a particle layout would buy the lazy white-noise loop at large N, before
//! anyone rewrites `engine::Particles` for it: the memory pattern of a 2D lazy
//! candidate alone (a pair drawn `LOOKAHEAD` candidates ahead and prefetched, both
//! clocks read, both velocities kicked and stored, both clocks stored, |g|² tested),
//! with no deviates beyond one word for the kick, so that only the layout differs:
//! - `separate`: velocities and clocks in two arrays, as the engine stores them
//!   (four cache lines per candidate);
//! - `slot`: velocity and clock of a particle in one 32-byte aligned slot (two).
//!
//! Each with the prefetch into L1 (`T0`) and into L2 (`T1`, what the engine uses), at
//! N = 10⁴ and 10⁷, in nanoseconds per candidate: three rounds, the two layouts in
//! alternating order (this VM drifts within minutes), median and range. Both
//! layouts must give bit-identical Σ|g|², or the bench stops. Run:
//! `cargo bench --bench layout` (about half a minute). It measures no result of the
//! crate; benches/README.md says what was concluded.

use granular::engine::{huge_page_vec, LOOKAHEAD};
use granular::rng::{self, replica_stream, Stream};
use std::time::Instant;

mod support;
use support::median_and_range;

/// A particle's velocity and clock in one aligned slot: two per cache line.
#[repr(C, align(32))]
#[derive(Clone, Copy)]
struct Slot {
    velocity: [f64; 2],
    clock: f64,
}

const _: () = assert!(std::mem::size_of::<Slot>() == 32 && std::mem::align_of::<Slot>() == 32);

#[derive(Clone, Copy, PartialEq)]
enum Hint {
    L1,
    L2,
}

#[inline(always)]
fn prefetch<T>(x: *const T, hint: Hint) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: prefetching is a hint; it never faults, even for invalid addresses.
    unsafe {
        use core::arch::x86_64::{_mm_prefetch, _MM_HINT_T0, _MM_HINT_T1};
        match hint {
            Hint::L1 => _mm_prefetch(x as *const i8, _MM_HINT_T0),
            Hint::L2 => _mm_prefetch(x as *const i8, _MM_HINT_T1),
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (x, hint);
}

/// The layout under test: where a particle's velocity and clock live.
trait Layout {
    fn prefetch(&self, k: usize, hint: Hint);
    fn clock(&self, k: usize) -> f64;
    fn kick(&mut self, k: usize, by: f64, now: f64);
    fn velocity(&self, k: usize) -> [f64; 2];
}

struct Separate {
    velocity: Vec<[f64; 2]>,
    clock: Vec<f64>,
}

impl Layout for Separate {
    #[inline(always)]
    fn prefetch(&self, k: usize, hint: Hint) {
        prefetch(self.velocity.as_ptr().wrapping_add(k), hint);
        prefetch(self.clock.as_ptr().wrapping_add(k), hint);
    }
    #[inline(always)]
    fn clock(&self, k: usize) -> f64 {
        self.clock[k]
    }
    #[inline(always)]
    fn kick(&mut self, k: usize, by: f64, now: f64) {
        self.velocity[k][0] += by;
        self.velocity[k][1] -= by;
        self.clock[k] = now;
    }
    #[inline(always)]
    fn velocity(&self, k: usize) -> [f64; 2] {
        self.velocity[k]
    }
}

struct Slots(Vec<Slot>);

impl Layout for Slots {
    #[inline(always)]
    fn prefetch(&self, k: usize, hint: Hint) {
        prefetch(self.0.as_ptr().wrapping_add(k), hint);
    }
    #[inline(always)]
    fn clock(&self, k: usize) -> f64 {
        self.0[k].clock
    }
    #[inline(always)]
    fn kick(&mut self, k: usize, by: f64, now: f64) {
        let s = &mut self.0[k];
        s.velocity[0] += by;
        s.velocity[1] -= by;
        s.clock = now;
    }
    #[inline(always)]
    fn velocity(&self, k: usize) -> [f64; 2] {
        self.0[k].velocity
    }
}

/// Nanoseconds per candidate over `candidates` lazy candidates; also returns Σ|g|²,
/// which both layouts must give to the bit (the same draws, the same arithmetic).
fn run<L: Layout>(layout: &mut L, n: usize, candidates: usize, hint: Hint, rng: &mut Stream) -> (f64, f64) {
    let mut ring = [(0usize, 1usize); LOOKAHEAD];
    let (mut t, mut sum) = (0.0, 0.0);
    let start = Instant::now();
    for k in 0..candidates {
        let (i, j) = ring[k % LOOKAHEAD];
        let pair = rng::distinct_pair(rng, n as u32);
        ring[k % LOOKAHEAD] = pair;
        layout.prefetch(pair.0, hint);
        layout.prefetch(pair.1, hint);
        t += 1e-7;
        let (ai, aj) = ((t - layout.clock(i)).sqrt(), (t - layout.clock(j)).sqrt());
        let w = rng::symmetric32(rng) * 1e-3;
        layout.kick(i, ai * w, t);
        layout.kick(j, aj * w, t);
        let (vi, vj) = (layout.velocity(i), layout.velocity(j));
        let g = [vi[0] - vj[0], vi[1] - vj[1]];
        sum += g[0] * g[0] + g[1] * g[1];
    }
    (start.elapsed().as_secs_f64() * 1e9 / candidates as f64, std::hint::black_box(sum))
}

/// Unit-variance velocities, the same for both layouts (their own stream).
fn velocities(n: usize) -> Vec<[f64; 2]> {
    let mut rng = replica_stream(2, 0);
    (0..n).map(|_| [rng::normal(&mut rng), rng::normal(&mut rng)]).collect()
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse.
    const ROUNDS: usize = 3;
    let candidates = 40_000_000;
    for n in [10_000, 10_000_000] {
        let v = velocities(n);
        for hint in [Hint::L1, Hint::L2] {
            let name = if hint == Hint::L1 { "T0" } else { "T1" };
            let (mut separate_ns, mut slot_ns) = (Vec::new(), Vec::new());
            for round in 0..ROUNDS {
                let separate = || {
                    let mut layout = Separate { velocity: huge_page_vec(v.iter().copied()), clock: huge_page_vec(std::iter::repeat_n(0.0, n)) };
                    run(&mut layout, n, candidates, hint, &mut replica_stream(1, 0))
                };
                let slots = || {
                    let mut layout = Slots(huge_page_vec(v.iter().map(|&velocity| Slot { velocity, clock: 0.0 })));
                    run(&mut layout, n, candidates, hint, &mut replica_stream(1, 0))
                };
                // Alternate which layout runs first.
                let ((a, sum_a), (b, sum_b)) = if round % 2 == 0 {
                    let a = separate();
                    (a, slots())
                } else {
                    let b = slots();
                    (separate(), b)
                };
                assert_eq!(sum_a.to_bits(), sum_b.to_bits(), "the two layouts must do the same work");
                separate_ns.push(a);
                slot_ns.push(b);
            }
            let ratios = separate_ns.iter().zip(&slot_ns).map(|(a, b)| a / b).collect();
            let ((a, a_lo, a_hi), (b, b_lo, b_hi), (r, r_lo, r_hi)) = (median_and_range(separate_ns), median_and_range(slot_ns), median_and_range(ratios));
            println!(
                "N = {n:>8}, prefetch {name}: separate arrays {a:5.1} ns/candidate ({a_lo:.1}–{a_hi:.1}), 32-byte slots {b:5.1} ({b_lo:.1}–{b_hi:.1}); slots faster by {r:.2}× ({r_lo:.2}–{r_hi:.2}), median of {ROUNDS} rounds"
            );
        }
    }
}

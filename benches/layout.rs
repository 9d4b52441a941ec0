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
//! N = 10⁴ and 10⁷, in nanoseconds per candidate. Run: `cargo bench --bench layout`.
//! It measures no result of the crate; benches/README.md says what was concluded.

use granular::engine::{huge_page_vec, LOOKAHEAD};
use granular::rng::{self, replica_stream, Stream};
use std::time::Instant;

/// A particle's velocity and clock in one aligned slot: two per cache line.
#[repr(C, align(32))]
#[derive(Clone, Copy)]
struct Slot {
    velocity: [f64; 2],
    clock: f64,
}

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

/// Nanoseconds per candidate over `candidates` lazy candidates; also returns the
/// count of |g|² above a level, so that no work is optimised away.
fn run<L: Layout>(layout: &mut L, n: usize, candidates: usize, hint: Hint, rng: &mut Stream) -> (f64, u64) {
    let mut ring = [(0usize, 1usize); LOOKAHEAD];
    let (mut t, mut above) = (0.0, 0u64);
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
        above += (g[0] * g[0] + g[1] * g[1] > 0.5) as u64;
    }
    (start.elapsed().as_secs_f64() * 1e9 / candidates as f64, above)
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse.
    let candidates = 40_000_000;
    for n in [10_000, 10_000_000] {
        for hint in [Hint::L1, Hint::L2] {
            let name = if hint == Hint::L1 { "T0" } else { "T1" };
            let mut separate = Separate { velocity: huge_page_vec(std::iter::repeat_n([0.1, 0.2], n)), clock: huge_page_vec(std::iter::repeat_n(0.0, n)) };
            let (a, count_a) = run(&mut separate, n, candidates, hint, &mut replica_stream(1, 0));
            drop(separate);
            let mut slots = Slots(huge_page_vec(std::iter::repeat_n(Slot { velocity: [0.1, 0.2], clock: 0.0 }, n)));
            let (b, count_b) = run(&mut slots, n, candidates, hint, &mut replica_stream(1, 0));
            assert_eq!(count_a, count_b, "the two layouts must do the same work");
            println!("N = {n:>8}, prefetch {name}: separate arrays {a:5.1} ns/candidate, 32-byte slots {b:5.1} ns/candidate ({:.2}×)", a / b);
        }
    }
}

//! The particles' storage, shared by the engine (which moves them) and the
//! collision rules (which change the pairs it picks): a module of its own, so that
//! neither depends on the other for it.

use crate::geometry::{Dim, Geometry};

/// Per-particle storage, one array per concept (structure of arrays). Spins and
/// update clocks are allocated only for rules and forcings that use them.
#[derive(Clone, Debug)]
pub struct Particles<const D: usize>
where
    Dim<D>: Geometry,
{
    pub velocity: Vec<[f64; D]>,
    pub spin: Vec<<Dim<D> as Geometry>::Spin>,
    /// Time of each particle's last lazy update (lazy forcings only).
    pub clock: Vec<f64>,
}

impl<const D: usize> Particles<D>
where
    Dim<D>: Geometry,
{
    /// Storage around these velocities (built by the caller with [`huge_page_vec`]
    /// at large N), with zero spins and clocks if the model has them.
    pub fn new(velocity: Vec<[f64; D]>, spins: bool, clocks: bool) -> Self {
        let n = velocity.len();
        Particles {
            velocity,
            spin: if spins { huge_page_vec(std::iter::repeat_n(Default::default(), n)) } else { Vec::new() },
            clock: if clocks { huge_page_vec(std::iter::repeat_n(0.0, n)) } else { Vec::new() },
        }
    }

    pub fn len(&self) -> usize {
        self.velocity.len()
    }

    pub fn is_empty(&self) -> bool {
        self.velocity.is_empty()
    }

    /// Bytes of particle storage per particle.
    pub fn bytes_per_particle(&self) -> usize {
        let per = std::mem::size_of::<[f64; D]>();
        let spin = std::mem::size_of::<<Dim<D> as Geometry>::Spin>();
        per + if self.spin.is_empty() { 0 } else { spin } + if self.clock.is_empty() { 0 } else { 8 }
    }
}

/// The items in a vector whose memory the kernel is asked to back with huge pages
/// (Linux transparent huge pages in `madvise` mode) before it is first written: with
/// 4 KiB pages the TLB covers a few MB, so at N = 10⁷ a candidate's random particles
/// would miss it as well as the cache (benches/README.md has what it gained). A hint:
/// it changes no value, and small vectors or other systems ignore it.
pub fn huge_page_vec<T>(items: impl ExactSizeIterator<Item = T>) -> Vec<T> {
    let mut v = Vec::with_capacity(items.len());
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let bytes = v.capacity() * std::mem::size_of::<T>();
        if bytes >= 4 * HUGE {
            let start = (v.as_ptr() as usize).next_multiple_of(HUGE);
            let end = (v.as_ptr() as usize + bytes) / HUGE * HUGE;
            if end > start {
                // SAFETY: the range lies inside the vector's own allocation; madvise
                // only advises and its failure is harmless.
                unsafe {
                    libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
                }
            }
        }
    }
    v.extend(items);
    v
}


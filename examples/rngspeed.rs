use granular::rng::*;
use rand::RngCore;
use std::time::Instant;
fn main() {
    let mut r = replica_stream(1, 0);
    let n = 100_000_000u64;
    let t = Instant::now(); let mut s = 0u64; for _ in 0..n { s = s.wrapping_add(r.next_u64()); } println!("u64 {:.2} ns {s}", t.elapsed().as_nanos() as f64 / n as f64);
    let t = Instant::now(); let mut s = 0.0; for _ in 0..n { s += normal(&mut r); } println!("normal {:.2} ns {s}", t.elapsed().as_nanos() as f64 / n as f64);
    let t = Instant::now(); let mut s = 0.0; for _ in 0..n { s += exponential(&mut r); } println!("exp {:.2} ns {s}", t.elapsed().as_nanos() as f64 / n as f64);
    let t = Instant::now(); let mut s = 0usize; for _ in 0..n { let (a,b) = distinct_pair(&mut r, 100000); s += a+b; } println!("pair {:.2} ns {s}", t.elapsed().as_nanos() as f64 / n as f64);
    let z: &Ziggurat = &NORMAL_ZIGGURAT;
    let t = Instant::now(); let mut s = 0.0; for _ in 0..n { s += z.sample(&mut r); } println!("normal static {:.2} ns {s}", t.elapsed().as_nanos() as f64 / n as f64);
    let t = Instant::now(); let mut s = 0.0; for _ in 0..n { s += uniform(&mut r); } println!("uniform {:.2} ns {s}", t.elapsed().as_nanos() as f64 / n as f64);
}
#[allow(dead_code)]
fn more() {}

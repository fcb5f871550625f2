//! The soak test: 8 instances in 8 threads, random interleavings of
//! fmi2DoStep, get / set / serialize / deserialize / free of FMU states,
//! fmi2Reset and fmi2FreeInstance, for a while; no crash, memory flat, and
//! every run, restored or not, bit for bit the straight run.
//!
//! `MPSCRACK_SOAK_SECONDS` sets how long (default 4 s: the small version
//! the test command runs); e.g. `MPSCRACK_SOAK_SECONDS=600 cargo test
//! --release --test soak` for ten minutes.
//!
//! A process of its own (the resident set is per process).

mod fmu_common;

use fmu_common::*;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// The communication step [s] and the length of the reference run.
const H: f64 = 1e-7;
const STEPS: usize = 60;

/// The scene: 2 mm (26 x 51 particles), the crack, one thread per
/// instance (8 instances share the machine's cores).
fn setup() -> Setup {
    Setup::small(STEPS as f64 * H * 1.01)
        .real(vr::MESH_SPACING, 2e-3)
        .real(vr::CRACK_LENGTH, 6e-3)
        .integer(vr::SOLVER_THREADS, 1)
}

/// The straight run's outputs after 0, 1, ..., STEPS steps.
fn reference() -> &'static Vec<Outputs> {
    static R: OnceLock<Vec<Outputs>> = OnceLock::new();
    R.get_or_init(|| {
        let inst = instantiate("reference");
        inst.init(&setup());
        let mut out = vec![inst.outputs()];
        out.extend(inst.run(0.0, H, STEPS).into_iter().map(|(_, o)| o));
        out
    })
}

/// xorshift64*: a small deterministic generator (one per thread).
struct Rng(u64);

impl Rng {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 33) as usize % n
    }
}

fn bits(o: &Outputs) -> [u64; 7] {
    o.map(f64::to_bits)
}

/// VmRSS of this process [bytes].
fn rss() -> usize {
    proc_status_bytes("VmRSS")
}

/// One thread's life: returns the number of operations done.
fn soak(seed: u64, until: Instant) -> usize {
    let r = reference();
    let mut rng = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    let fresh = || {
        let inst = instantiate("soak");
        inst.init(&setup());
        inst
    };
    let mut inst = fresh();
    // Step index of the instance, saved states and blobs with theirs.
    let mut k = 0usize;
    let mut states: Vec<(usize, fmi2FMUstate)> = Vec::new();
    let mut blobs: Vec<(usize, Vec<u8>)> = Vec::new();
    let mut ops = 0;
    while Instant::now() < until {
        ops += 1;
        match rng.below(10) {
            0..=3 if k < STEPS => {
                assert_eq!(inst.step(k as f64 * H, H), fmi2OK, "{:?}", inst.records());
                k += 1;
                assert_eq!(bits(&inst.outputs()), bits(&r[k]), "step to {k}");
            }
            4 if states.len() < 8 => {
                let mut st: fmi2FMUstate = std::ptr::null_mut();
                assert_eq!(inst.get_state(&mut st), fmi2OK);
                states.push((k, st));
            }
            5 if !states.is_empty() => {
                let (at, st) = states[rng.below(states.len())];
                assert_eq!(inst.set_state(st), fmi2OK, "{:?}", inst.records());
                k = at;
                assert_eq!(bits(&inst.outputs()), bits(&r[k]), "restored at {k}");
            }
            6 if !states.is_empty() => {
                let (at, st) = states[rng.below(states.len())];
                let (s, blob) = inst.serialize(st);
                assert_eq!(s, fmi2OK);
                if blobs.len() >= 4 {
                    blobs.remove(0);
                }
                blobs.push((at, blob));
            }
            7 if !blobs.is_empty() && states.len() < 8 => {
                let (at, blob) = &blobs[rng.below(blobs.len())];
                let mut st: fmi2FMUstate = std::ptr::null_mut();
                assert_eq!(inst.deserialize(blob, &mut st), fmi2OK);
                states.push((*at, st));
            }
            8 if !states.is_empty() => {
                let (_, mut st) = states.swap_remove(rng.below(states.len()));
                assert_eq!(inst.free_state(&mut st), fmi2OK);
            }
            9 => {
                if rng.below(2) == 0 {
                    // Reset keeps the instance and its states.
                    assert_eq!(inst.reset(), fmi2OK);
                    inst.init(&setup());
                } else {
                    // The states go with the instance; the blobs survive.
                    inst.free();
                    states.clear();
                    inst = fresh();
                }
                k = 0;
                assert_eq!(bits(&inst.outputs()), bits(&r[0]));
            }
            _ => {}
        }
    }
    ops
}

/// Goal: many instances used concurrently in every order an importer may
/// use them lose no run and leak nothing.
/// Setup: the reference run (60 steps of 0.1 us); a warm-up round of 8
/// threads for a quarter of the time; then 8 threads for the time
/// (MPSCRACK_SOAK_SECONDS, default 4 s), each an instance with a random
/// (seeded) interleaving of the operations above.
/// Reference: the straight run, bit for bit, after every step and every
/// restore; VmRSS after the warm-up and at the end.
/// Tolerance: bitwise; RSS growth below 16 MB (a leaked simulation per
/// free/new cycle would be about 0.5 MB each, hundreds per second).
#[test]
fn instances_in_threads_lose_no_run_and_leak_nothing() {
    let seconds: f64 = std::env::var("MPSCRACK_SOAK_SECONDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(4.0);
    reference();
    let round = |secs: f64, salt: u64| {
        let until = Instant::now() + Duration::from_secs_f64(secs);
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..8u64)
                .map(|i| s.spawn(move || soak(i + salt, until)))
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap())
                .sum::<usize>()
        })
    };
    round(seconds / 4.0, 100);
    let before = rss();
    let ops = round(seconds, 0);
    let after = rss();
    println!(
        "{ops} operations in {seconds} s; VmRSS {:.1} -> {:.1} MB",
        before as f64 / 1048576.0,
        after as f64 / 1048576.0
    );
    assert!(ops > 100, "{ops} operations");
    assert!(
        after.saturating_sub(before) < 16 << 20,
        "VmRSS grew by {:.1} MB",
        (after - before) as f64 / 1048576.0
    );
}

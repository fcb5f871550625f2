//! Memory stays flat over many instance and FMU-state life cycles.
//!
//! A test binary of its own (a process of its own): the resident set size
//! is a per-process number, and the simulations of tests/fmu_api/ running
//! in parallel threads would blur it. The tests here run one at a time (a
//! mutex) for the same reason.

mod fmu_common;

use fmu_common::*;
use std::sync::Mutex;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// VmRSS of this process [bytes].
fn rss() -> usize {
    proc_status_bytes("VmRSS")
}

const MB: usize = 1 << 20;

/// Runs `cycle` `warm` times, then `n` times, and asserts the resident set
/// grew by less than `allowed` bytes over the `n` cycles.
fn assert_flat(what: &str, warm: usize, n: usize, allowed: usize, mut cycle: impl FnMut()) {
    let _serial = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for _ in 0..warm {
        cycle();
    }
    let before = rss();
    for _ in 0..n {
        cycle();
    }
    let after = rss();
    let grown = after.saturating_sub(before);
    assert!(
        grown < allowed,
        "{what}: VmRSS grew by {:.1} MB over {n} cycles ({:.1} -> {:.1} MB)",
        grown as f64 / MB as f64,
        before as f64 / MB as f64,
        after as f64 / MB as f64
    );
}

/// Goal: fmi2Instantiate / fmi2FreeInstance release everything.
/// Setup: 1000 cycles of instantiate (with the collecting logger and a
/// resource location) and free, without initialization, after 50 warm-up
/// cycles; every 10th cycle also logs a refused call.
/// Reference: VmRSS before and after.
/// Tolerance: 0.5 MB, half a kB a cycle: below the size of an instance
/// (its struct, scene, logger and names take a few kB), so one leaked
/// instance per cycle fails.
#[test]
fn instantiate_free_cycles() {
    let mut k = 0;
    assert_flat("instantiate/free", 50, 1000, MB / 2, || {
        let mut inst = instantiate("cycle");
        k += 1;
        if k % 10 == 0 {
            assert_eq!(inst.step(0.0, 1e-8), fmi2Error);
        }
        inst.free();
    });
}

/// Goal: a simulation's memory (particle fields, neighbour lists, crack
/// faces) is released by fmi2FreeInstance and by fmi2Reset.
/// Setup: 30 cycles of instantiate, initialize (51 x 101 particles), 5
/// steps, reset, initialize again, free, after 3 warm-up cycles.
/// Reference: VmRSS before and after.
/// Tolerance: 4 MB (a simulation holds about 2 MB).
#[test]
fn initialized_instance_cycles() {
    let setup = Setup::small(1e-6);
    assert_flat("init/free", 3, 30, 4 * MB, || {
        let inst = instantiate("sim");
        inst.init(&setup);
        inst.run(0.0, 1e-7, 5);
        assert_eq!(inst.reset(), fmi2OK);
        inst.init(&setup);
        drop(inst);
    });
}

/// Goal: FMU states are released by fmi2FreeFMUstate, also when
/// fmi2GetFMUstate overwrites an existing state and after (de)serializing.
/// Setup: one initialized instance; 300 cycles of get, serialize,
/// deserialize, set, free (both states), after 10 warm-up cycles; the
/// overwrite path once per cycle.
/// Reference: VmRSS before and after.
/// Tolerance: 4 MB (a state holds 5151 x 32 B = 165 kB: a leak of one per
/// cycle would be 50 MB).
#[test]
fn fmu_state_cycles() {
    let inst = instantiate("states");
    inst.init(&Setup::small(1e-6));
    inst.run(0.0, 1e-7, 3);
    assert_flat("FMU states", 10, 300, 4 * MB, || {
        let mut st: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(inst.get_state(&mut st), fmi2OK);
        assert_eq!(inst.get_state(&mut st), fmi2OK);
        let (s, blob) = inst.serialize(st);
        assert_eq!(s, fmi2OK);
        let mut copy = inst.deserialize_new(&blob);
        assert_eq!(inst.set_state(copy), fmi2OK);
        assert_eq!(inst.free_state(&mut st), fmi2OK);
        assert_eq!(inst.free_state(&mut copy), fmi2OK);
    });
}

/// Goal: FMU states the importer never freed are released with their
/// instance by fmi2FreeInstance (FMI 2.0: it frees everything the
/// instance allocated).
/// Setup: 30 cycles of instantiate, initialize (51 x 101 particles), two
/// states taken (one of them deserialized from the other's blob) and not
/// freed, free the instance; after 3 warm-up cycles.
/// Reference: VmRSS before and after.
/// Tolerance: 4 MB (two states hold 2 x 165 kB: leaked, 30 cycles would
/// keep about 10 MB, and the simulation itself about 2 MB a cycle).
#[test]
fn states_are_freed_with_their_instance() {
    let setup = Setup::small(1e-6);
    assert_flat("states with their instance", 3, 30, 4 * MB, || {
        let inst = instantiate("owner");
        inst.init(&setup);
        inst.run(0.0, 1e-7, 2);
        // Neither state is freed: both go with their instance.
        let (_st, blob) = inst.save_serialized();
        let _copy = inst.deserialize_new(&blob);
        drop(inst);
    });
}

/// Goal: the resident set stays bounded over many full life cycles (what
/// a sweep does), to well below one instance per cycle.
/// Setup: 50 warm-up cycles, then 200 cycles of instantiate, initialize
/// (l0 = 1 mm, 5151 particles, the default two-thread pool), one doStep,
/// terminate, free; then 200 more (a cycle takes about 80 ms, mostly the
/// stability limit's power iteration).
/// Reference: VmRSS after the warm-up, after 200 and after 400 cycles
/// (measured here: 5.86 -> 5.86 -> 5.88 MB over 500 + 500 cycles).
/// Tolerance: growth below 1 MB over each 200 (an instance with its
/// simulation holds about 2 MB: leaking one per cycle would be 400 MB, and
/// 10 kB a cycle 2 MB), and no more growth over the second 200 than over
/// the first plus 0.5 MB (bounded, not a leak that grows with the count).
#[test]
fn full_life_cycles_stay_bounded() {
    let _serial = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    let setup = Setup::small(1e-6);
    let cycle = || {
        let inst = instantiate("life");
        inst.init(&setup);
        assert_eq!(inst.step(0.0, 1e-7), fmi2OK);
        assert_eq!(inst.terminate(), fmi2OK);
        drop(inst);
    };
    for _ in 0..50 {
        cycle();
    }
    let r0 = rss();
    for _ in 0..200 {
        cycle();
    }
    let r1 = rss();
    for _ in 0..200 {
        cycle();
    }
    let r2 = rss();
    let (g1, g2) = (r1.saturating_sub(r0), r2.saturating_sub(r1));
    println!(
        "VmRSS {:.2} -> {:.2} -> {:.2} MB",
        r0 as f64 / MB as f64,
        r1 as f64 / MB as f64,
        r2 as f64 / MB as f64
    );
    assert!(
        g1 < MB,
        "first 200 cycles: +{:.2} MB",
        g1 as f64 / MB as f64
    );
    assert!(
        g2 < MB,
        "second 200 cycles: +{:.2} MB",
        g2 as f64 / MB as f64
    );
    assert!(g2 <= g1 + MB / 2, "growth goes on: +{g1} then +{g2} bytes");
}

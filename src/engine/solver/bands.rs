//! The threads' row bands: the simulation's own worker pool, and running a
//! pass over row-aligned bands of the lattice in parallel (each band its
//! slices of the arrays it writes, and its own scratch).

use super::*;

/// The worker threads of one simulation: a rayon pool whose threads this
/// simulation spawns itself, so that dropping it joins them. A plain rayon
/// pool only signals its threads to stop; inside an FMU an importer may
/// unload the library right after fmi2FreeInstance, and a thread still on
/// its way out would then run unmapped code.
pub(super) struct Workers {
    pool: Option<rayon::ThreadPool>,
    handles: std::sync::Mutex<Vec<std::thread::JoinHandle<()>>>,
}

impl Workers {
    pub(super) fn new(threads: usize) -> Result<Self, EngineError> {
        let handles = std::sync::Mutex::new(Vec::new());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .spawn_handler(|thread| {
                let h = std::thread::Builder::new()
                    .name("mpscrack-worker".into())
                    .spawn(|| thread.run())?;
                handles.lock().expect("not poisoned").push(h);
                Ok(())
            })
            .build()
            .map_err(|e| {
                EngineError::Usage(format!("cannot start {threads} worker threads: {e}"))
            })?;
        Ok(Workers {
            pool: Some(pool),
            handles,
        })
    }

    pub(super) fn install<R: Send>(&self, f: impl FnOnce() -> R + Send) -> R {
        self.pool
            .as_ref()
            .expect("pool alive until drop")
            .install(f)
    }
}

impl Drop for Workers {
    fn drop(&mut self) {
        // Dropping the pool tells its threads to finish; then wait for them.
        drop(self.pool.take());
        let handles = std::mem::take(self.handles.get_mut().unwrap_or_else(|e| e.into_inner()));
        for h in handles {
            let _ = h.join();
        }
    }
}

/// `f` on each band of `bands` over the arrays: in parallel on the worker
/// threads when the simulation has them, else the whole range at once.
pub(super) fn over_bands<const K: usize, F>(
    pool: &Option<Arc<Workers>>,
    bands: &[usize],
    arrays: [&mut [f64]; K],
    f: &F,
) where
    F: Fn(usize, usize, [&mut [f64]; K]) + Sync,
{
    match pool {
        Some(p) => p.install(|| par_bands(bands, 0, arrays, f)),
        None => f(bands[0], bands[bands.len() - 1], arrays),
    }
}

/// Split `K` arrays at the same band boundaries and run `f` on each band in
/// parallel (rayon join, no allocation): `f(start, end, chunks)` gets the
/// band's particle range and the arrays' slices of it.
pub(super) fn par_bands<const K: usize, F>(
    bands: &[usize],
    base: usize,
    arrays: [&mut [f64]; K],
    f: &F,
) where
    F: Fn(usize, usize, [&mut [f64]; K]) + Sync,
{
    // bands = [b0, b1, ..., bT]: band k is [b_k, b_{k+1}).
    if bands.len() <= 2 {
        f(bands[0], bands[bands.len() - 1], arrays);
        return;
    }
    let mid = bands.len() / 2;
    let cut = bands[mid] - base;
    let mut left: [&mut [f64]; K] = [(); K].map(|_| <&mut [f64]>::default());
    let mut right: [&mut [f64]; K] = [(); K].map(|_| <&mut [f64]>::default());
    for (k, a) in arrays.into_iter().enumerate() {
        let (l, r) = a.split_at_mut(cut);
        left[k] = l;
        right[k] = r;
    }
    rayon::join(
        || par_bands(&bands[..=mid], base, left, f),
        || par_bands(&bands[mid..], bands[mid], right, f),
    );
}

/// As [`par_bands`], each band also getting its own element of `scratch`
/// (one per band).
pub(super) fn par_bands_with<const K: usize, E: Send, S: Send, F>(
    bands: &[usize],
    base: usize,
    arrays: [&mut [E]; K],
    scratch: &mut [S],
    f: &F,
) where
    F: Fn(usize, usize, [&mut [E]; K], &mut S) + Sync,
{
    if bands.len() <= 2 {
        f(bands[0], bands[bands.len() - 1], arrays, &mut scratch[0]);
        return;
    }
    let mid = bands.len() / 2;
    let cut = bands[mid] - base;
    let mut left: [&mut [E]; K] = [(); K].map(|_| <&mut [E]>::default());
    let mut right: [&mut [E]; K] = [(); K].map(|_| <&mut [E]>::default());
    for (k, a) in arrays.into_iter().enumerate() {
        let (l, r) = a.split_at_mut(cut);
        left[k] = l;
        right[k] = r;
    }
    let (sl, sr) = scratch.split_at_mut(mid);
    rayon::join(
        || par_bands_with(&bands[..=mid], base, left, sl, f),
        || par_bands_with(&bands[mid..], bands[mid], right, sr, f),
    );
}

/// The runs of `runs` inside the particle range [b0, b1) (runs never
/// straddle a band boundary: both are row-aligned).
pub(super) fn runs_in(runs: &[Run], b0: usize, b1: usize) -> impl Iterator<Item = &Run> {
    let first = runs.partition_point(|r| r.end <= b0);
    runs[first..].iter().take_while(move |r| r.start < b1)
}

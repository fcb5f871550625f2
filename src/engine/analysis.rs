//! Harmonic analysis of probe records: the one place where spectra and
//! harmonic levels are computed, so the tool, the tests and the reports
//! process every record the same way.
//!
//! Levels are read from the unwindowed Fourier transform of the record
//! (the discrete-time Fourier transform evaluated at exactly the wanted
//! frequency, not at the nearest FFT bin), in dB relative to the level at
//! the drive frequency f0.

use std::f64::consts::PI;

/// |X(f)| = |sum_n x_n exp(-2 pi i f t_n)| dt for samples x_n at
/// t_n = n dt [signal unit x s].
pub fn amplitude_at(x: &[f64], dt: f64, f: f64) -> f64 {
    let mut d = Dft::new(f, dt);
    for &v in x {
        d.push(v);
    }
    d.amplitude(dt)
}

/// The running sum X(f) = sum_n x_n exp(-2 pi i f n dt) of the samples
/// pushed so far: what [`amplitude_at`] computes over a record, kept
/// sample by sample, so that a simulation can carry it while it steps
/// (the FMU's `probe.h2` ..) and get the record's value bit for bit.
///
/// A phasor is rotated instead of calling sin/cos per sample (six
/// multiplications and four additions a sample with the sum) and
/// renormalised every 1024 samples against drift.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dft {
    /// The phase step w = 2 pi f dt [rad] and its sine and cosine.
    w: f64,
    sw: f64,
    cw: f64,
    /// The sum's real and imaginary parts.
    re: f64,
    im: f64,
    /// The phasor exp(i w n) of the next sample n.
    c: f64,
    s: f64,
    /// Samples pushed.
    n: u64,
}

impl Dft {
    /// An empty sum at frequency `f` [Hz] for samples `dt` [s] apart.
    pub fn new(f: f64, dt: f64) -> Dft {
        let w = 2.0 * PI * f * dt;
        let (sw, cw) = w.sin_cos();
        Dft {
            w,
            sw,
            cw,
            re: 0.0,
            im: 0.0,
            c: 1.0,
            s: 0.0,
            n: 0,
        }
    }

    /// Add the next sample.
    #[inline]
    pub fn push(&mut self, v: f64) {
        self.re += v * self.c;
        self.im -= v * self.s;
        let c2 = self.c * self.cw - self.s * self.sw;
        self.s = self.s * self.cw + self.c * self.sw;
        self.c = c2;
        if self.n % 1024 == 1023 {
            let (s0, c0) = (self.w * (self.n + 1) as f64).sin_cos();
            self.c = c0;
            self.s = s0;
        }
        self.n += 1;
    }

    /// |X(f)| dt [signal unit x s].
    pub fn amplitude(&self, dt: f64) -> f64 {
        (self.re * self.re + self.im * self.im).sqrt() * dt
    }

    /// The number of samples pushed.
    pub fn samples(&self) -> u64 {
        self.n
    }

    /// The phase step 2 pi f dt [rad] (what the sum was made for).
    pub fn phase_step(&self) -> f64 {
        self.w
    }

    /// Whether every number of the sum is finite.
    pub fn is_finite(&self) -> bool {
        [self.w, self.sw, self.cw, self.re, self.im, self.c, self.s]
            .iter()
            .all(|x| x.is_finite())
    }
}

/// 20 log10(a / b).
pub fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
}

/// The floor of [`bounded_db`] [dB]: a level of an empty record, of a
/// record without content at the reference frequency, or below this.
pub const LEVEL_FLOOR_DB: f64 = -300.0;

/// [`db`] as a finite number: 20 log10(a / b) clamped to
/// [[`LEVEL_FLOOR_DB`], -[`LEVEL_FLOOR_DB`]], and the floor when b is 0
/// (no samples yet, or none with content at the reference) or either is
/// not a number. Equal to [`db`] wherever that lies within the bounds.
pub fn bounded_db(a: f64, b: f64) -> f64 {
    let x = db(a, b);
    if b > 0.0 && !x.is_nan() {
        x.clamp(LEVEL_FLOOR_DB, -LEVEL_FLOOR_DB)
    } else {
        LEVEL_FLOOR_DB
    }
}

/// Harmonic levels of a record: for n = 2..=n_max, the level at n f0 in dB
/// relative to the level at f0.
pub fn harmonic_levels(x: &[f64], dt: f64, f0: f64, n_max: usize) -> Vec<f64> {
    let base = amplitude_at(x, dt, f0);
    (2..=n_max)
        .map(|n| db(amplitude_at(x, dt, n as f64 * f0), base))
        .collect()
}

/// The spectrum |X(f)| / |X(f0)| at the given frequencies.
pub fn normalised_spectrum(x: &[f64], dt: f64, f0: f64, freqs: &[f64]) -> Vec<f64> {
    let base = amplitude_at(x, dt, f0);
    freqs
        .iter()
        .map(|&f| amplitude_at(x, dt, f) / base)
        .collect()
}

/// Half width of the band around n f0 searched for the band maximum, in
/// units of f0: the main lobe of an N-cycle burst is f0 / N wide on each
/// side, so +-f0/4 takes in the neighbouring side lobes of a 5-cycle burst.
pub const BAND_HALF_WIDTH: f64 = 0.25;

/// A time window [start, end) of a record [s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gate {
    pub start: f64,
    pub end: f64,
}

impl Gate {
    /// The whole record.
    pub const ALL: Gate = Gate {
        start: f64::NEG_INFINITY,
        end: f64::INFINITY,
    };

    /// The gate that ends one drive period before the first echo from the
    /// bottom face x3 = 0 reaches a probe at height `x3` [m]: the drive on
    /// the top face (at `height`) reaches it after (height - x3) / c and its
    /// bottom echo after (height + x3) / c, c the exact longitudinal speed
    /// along x3 (numerical dispersion only delays waves). A probe on the
    /// bottom face sees the echo together with the direct wave, so it is not
    /// gated (`None`).
    pub fn before_bottom_echo(height: f64, x3: f64, c: f64, f0: f64) -> Option<Gate> {
        (x3 > 0.25 * c / f0).then(|| Gate {
            start: f64::NEG_INFINITY,
            end: (height + x3) / c - 1.0 / f0,
        })
    }

    /// The samples n of a record sampled at t_n = t0 + n dt that lie
    /// inside the gate, start <= t_n < end: n from `first` to before
    /// `last` (whole numbers >= 0 as f64; infinite for an open end).
    pub fn sample_range(&self, t0: f64, dt: f64) -> (f64, f64) {
        let first = ((self.start - t0) / dt).ceil().max(0.0);
        let last = ((self.end - t0) / dt).ceil().max(0.0);
        (first, last)
    }

    /// The samples of a record sampled at t_n = t0 + n dt inside the gate.
    pub fn apply<'a>(&self, x: &'a [f64], t0: f64, dt: f64) -> &'a [f64] {
        let (first, last) = self.sample_range(t0, dt);
        let first = (first.min(x.len() as f64)) as usize;
        let last = (last.min(x.len() as f64)) as usize;
        &x[first..last.max(first)]
    }
}

/// Harmonic content of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Harmonics {
    /// Level at exactly 2 f0 relative to f0 [dB].
    pub h2_db: f64,
    /// Level at exactly 3 f0 relative to f0 [dB].
    pub h3_db: f64,
    /// Largest level within +-[`BAND_HALF_WIDTH`] f0 of 2 f0 [dB].
    pub band2_max_db: f64,
    /// Largest level within +-[`BAND_HALF_WIDTH`] f0 of 3 f0 [dB].
    pub band3_max_db: f64,
}

/// The harmonic levels of the samples of `x` inside `gate` (record sampled
/// at t0 + n dt), relative to the level at f0.
pub fn harmonics(x: &[f64], t0: f64, dt: f64, f0: f64, gate: Gate) -> Harmonics {
    let y = gate.apply(x, t0, dt);
    let base = amplitude_at(y, dt, f0);
    let level = |f: f64| db(amplitude_at(y, dt, f), base);
    let band = |n: f64| {
        (0..=50)
            .map(|k| level(n * f0 + (k as f64 / 25.0 - 1.0) * BAND_HALF_WIDTH * f0))
            .fold(f64::NEG_INFINITY, f64::max)
    };
    Harmonics {
        h2_db: level(2.0 * f0),
        h3_db: level(3.0 * f0),
        band2_max_db: band(2.0),
        band3_max_db: band(3.0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pure_tones_are_read_exactly() {
        // 10 whole periods of f0 plus a 2 f0 tone of 1e-2 amplitude, sampled
        // at 50 points per period: the DTFT at f0 and 2 f0 of a record of
        // whole periods gives N dt A / 2 for each tone.
        let (f0, dt) = (1e6, 2e-8);
        let n = 500;
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 * dt;
                (2.0 * PI * f0 * t).sin() + 1e-2 * (2.0 * PI * 2.0 * f0 * t).cos()
            })
            .collect();
        let a1 = amplitude_at(&x, dt, f0);
        assert!(
            (a1 - n as f64 * dt / 2.0).abs() < 1e-12 * a1.max(1e-30) + 1e-15,
            "{a1}"
        );
        let h = harmonic_levels(&x, dt, f0, 3);
        assert!((h[0] - (-40.0)).abs() < 1e-9, "{h:?}");
        assert!(h[1] < -200.0, "{h:?}");
    }

    #[test]
    fn bounded_levels_are_finite() {
        assert_eq!(bounded_db(1.0, 10.0), db(1.0, 10.0));
        assert_eq!(bounded_db(1.0, 0.0), LEVEL_FLOOR_DB);
        assert_eq!(bounded_db(0.0, 0.0), LEVEL_FLOOR_DB);
        assert_eq!(bounded_db(0.0, 1.0), LEVEL_FLOOR_DB);
        assert_eq!(bounded_db(1e300, 1e-300), -LEVEL_FLOOR_DB);
        assert_eq!(bounded_db(f64::NAN, 1.0), LEVEL_FLOOR_DB);
    }

    #[test]
    fn gates_select_their_samples() {
        let x: Vec<f64> = (0..10).map(|k| k as f64).collect();
        let g = Gate {
            start: 2.0,
            end: 5.0,
        };
        assert_eq!(g.apply(&x, 0.0, 1.0), &[2.0, 3.0, 4.0]);
        assert_eq!(Gate::ALL.apply(&x, 0.0, 1.0).len(), 10);
        assert!(Gate::before_bottom_echo(0.1, 0.0, 3072.0, 1e6).is_none());
        let g = Gate::before_bottom_echo(0.1, 0.0275, 3072.0, 1e6).unwrap();
        assert!((g.end - (0.1275 / 3072.0 - 1e-6)).abs() < 1e-12);
    }
}

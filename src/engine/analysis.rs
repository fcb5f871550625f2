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
    // Rotate a phasor instead of calling sin/cos per sample; renormalise
    // every 1024 samples against drift.
    let w = 2.0 * PI * f * dt;
    let (sw, cw) = w.sin_cos();
    let (mut re, mut im) = (0.0, 0.0);
    let (mut c, mut s) = (1.0f64, 0.0f64);
    for (n, &v) in x.iter().enumerate() {
        re += v * c;
        im -= v * s;
        let c2 = c * cw - s * sw;
        s = s * cw + c * sw;
        c = c2;
        if n % 1024 == 1023 {
            let (s0, c0) = (w * (n + 1) as f64).sin_cos();
            c = c0;
            s = s0;
        }
    }
    (re * re + im * im).sqrt() * dt
}

/// 20 log10(a / b).
pub fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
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

    /// The samples of a record sampled at t_n = t0 + n dt inside the gate.
    pub fn apply<'a>(&self, x: &'a [f64], t0: f64, dt: f64) -> &'a [f64] {
        let first = ((self.start - t0) / dt).ceil().max(0.0);
        let last = ((self.end - t0) / dt).ceil().max(0.0);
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

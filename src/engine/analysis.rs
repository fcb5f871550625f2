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
    freqs.iter().map(|&f| amplitude_at(x, dt, f) / base).collect()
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
        assert!((a1 - n as f64 * dt / 2.0).abs() < 1e-12 * a1.max(1e-30) + 1e-15, "{a1}");
        let h = harmonic_levels(&x, dt, f0, 3);
        assert!((h[0] - (-40.0)).abs() < 1e-9, "{h:?}");
        assert!(h[1] < -200.0, "{h:?}");
    }
}

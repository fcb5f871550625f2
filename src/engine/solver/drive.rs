//! The drive of eq. (10): the top face inside the transducer aperture has
//! its u3 prescribed at every step, the burst while it lasts (then 0: the
//! transducer holds the face still), or in direct mode the line an
//! importer sets at each communication point.

use super::*;

/// How the drive is given, and its state (saved with the fields).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub enum DriveState {
    /// Eq. (10) with the current amplitude.
    Burst { amplitude: f64 },
    /// u3 = value + slope (t - t0) for t >= t0 (value before t0).
    Direct { value: f64, slope: f64, t0: f64 },
}

impl Simulation {
    /// The drive input `drive.amplitude` as an importer sets it, with its
    /// first derivative `slope`, at time `t` [s], read in the scene's
    /// drive mode: the burst's amplitude A of eq. (10) from now on [m]
    /// (the slope unused), or in direct mode the face displacement
    /// u3 = value + slope (t' - t) from t on [m, m/s].
    ///
    /// In direct mode the grid point that lands just past the end of a
    /// communication step continues the same line, so the output
    /// interpolated at the communication point lies on it.
    pub fn set_input(&mut self, value: f64, slope: f64, t: f64) {
        match &mut self.drive {
            DriveState::Burst { amplitude } => *amplitude = value,
            DriveState::Direct { .. } => {
                self.drive = DriveState::Direct {
                    value,
                    slope,
                    t0: t,
                }
            }
        }
    }

    /// The drive displacement at step n (time t_start + n dt), eq. (10).
    pub fn drive_at(&self, n: u64) -> f64 {
        match self.drive {
            DriveState::Burst { amplitude } => {
                let d = &self.scene.drive;
                // alpha = n dt / T
                let alpha = n as f64 * self.dt * d.frequency;
                if (0.0..=d.cycles).contains(&alpha) {
                    -amplitude * (2.0 * std::f64::consts::PI * alpha).sin()
                } else {
                    0.0
                }
            }
            DriveState::Direct { value, slope, t0 } => {
                let t = (self.t_start + n as f64 * self.dt).max(t0);
                value + slope * (t - t0)
            }
        }
    }
}

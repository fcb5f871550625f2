//! The state that evolves in time, as fmi2GetFMUstate saves it and
//! fmi2SetFMUstate restores it: fields, step count, outputs at the last two
//! steps, the drive's state, the friction anchors and the sums of the
//! harmonic analysis.

use super::*;
use crate::engine::analysis::Dft;

impl Simulation {
    /// Save the evolving state.
    pub fn state(&self) -> State {
        let ((u1, u3), (v1, v3)) = (self.displacements(), self.velocities());
        State {
            step: self.step,
            t_start: self.t_start,
            u1: u1.into_owned(),
            u3: u3.into_owned(),
            v1: v1.into_owned(),
            v3: v3.into_owned(),
            prev: self.prev,
            cur: self.cur,
            drive: self.drive,
            slip: self.slip.clone(),
            dissipated: self.dissipated,
            harmonics: self.listener.sums,
        }
    }

    /// Restore a state saved from a simulation of the same scene.
    pub fn restore(&mut self, s: &State) -> Result<(), EngineError> {
        let n = self.u1.len();
        if s.u1.len() != n || s.u3.len() != n || s.v1.len() != n || s.v3.len() != n {
            return Err(EngineError::Usage(format!(
                "the saved state has {} particles, this scene {n}",
                s.u1.len()
            )));
        }
        if std::mem::discriminant(&s.drive) != std::mem::discriminant(&self.drive) {
            return Err(EngineError::Usage(format!(
                "the saved state's drive is {:?}, this scene's {:?} (drive.mode)",
                s.drive, self.drive
            )));
        }
        if s.slip.len() != self.slip.len() {
            return Err(EngineError::Usage(format!(
                "the saved state has {} contact pairs, this scene {}",
                s.slip.len(),
                self.slip.len()
            )));
        }
        // The sums must be of this scene's frequencies and time step.
        let ours = self.listener.sums.as_flattened().iter();
        if ours
            .zip(s.harmonics.as_flattened())
            .any(|(a, b)| a.phase_step().to_bits() != b.phase_step().to_bits())
        {
            return Err(EngineError::Usage(
                "the saved state's harmonic analysis is of another drive.frequency or time step"
                    .to_string(),
            ));
        }
        self.listener.sums = s.harmonics;
        self.slip.copy_from_slice(&s.slip);
        self.dissipated = s.dissipated;
        self.step = s.step;
        self.t_start = s.t_start;
        self.u1.copy_from_slice(&s.u1);
        self.u3.copy_from_slice(&s.u3);
        self.v1.copy_from_slice(&s.v1);
        self.v3.copy_from_slice(&s.v3);
        self.narrow();
        self.live.unknown();
        self.prev = s.prev;
        self.cur = s.cur;
        self.drive = s.drive;
        Ok(())
    }
}

/// The state that evolves in time (what get/set state saves).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    pub step: u64,
    pub t_start: f64,
    pub u1: Vec<f64>,
    pub u3: Vec<f64>,
    pub v1: Vec<f64>,
    pub v3: Vec<f64>,
    pub prev: Outputs,
    pub cur: Outputs,
    /// The drive's state: the burst amplitude, or the direct drive's
    /// segment.
    pub drive: DriveState,
    /// Friction anchors of the contact pairs [m] and the energy dissipated
    /// [J/m].
    pub slip: Vec<f64>,
    pub dissipated: f64,
    /// The running Fourier sums of the probes' gated u3 (A, the second;
    /// at f0, 2 f0, 3 f0).
    pub harmonics: [[Dft; 3]; 2],
}

impl State {
    /// The layout of a saved state: its fields in order, with their types.
    /// Saved states carry a fingerprint of it, so a state of an engine
    /// whose layout differs is refused; `layout_lists_every_field` fails to
    /// compile when a field is added or removed without updating it.
    pub const LAYOUT: &'static str = "step:u64 t_start:f64 u1:[f64;n] u3:[f64;n] v1:[f64;n] \
         v3:[f64;n] prev:Outputs cur:Outputs drive:DriveState slip:[f64;pairs] \
         dissipated:f64 harmonics:[[Dft;3];2] Outputs=probe:[f64;2],probe2:[f64;2],opening,\
         contact_ratio,drive_u3,friction_energy,drive_force,drive_v3,probe_v:[f64;2],probe2_v:[f64;2],\
         spectrum:[[f64;3];2] DriveState=Burst{amplitude}|Direct{value,slope,t0} \
         Dft=w,sw,cw,re,im,c,s,n:u64";
}

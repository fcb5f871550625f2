//! The saved state's format: a JSON header (the engine's version, the
//! payload schema and the state layout's fingerprint, the scene, the FMU's
//! own values, the simulation's small parts as the engine's types: plain
//! serde, unknown fields refused) and the particle fields u1, u3, v1, v3 as
//! f64 little endian. A blob is checked whole at deserialization: its
//! versions, its lattice and particle count against its own scene, its
//! contact pairs against that scene's cracks, finite numbers throughout.

use super::model::ERR;
use crate::engine::analysis::Dft;
use crate::engine::scene::Formulation;
use crate::engine::solver::{DriveState, Outputs, State as SimState};
use crate::engine::Scene;
use fmi_export::ModelError;
use serde::{Deserialize, Serialize};

/// A refused blob's error (the layer prefixes the function name).
fn bad(why: &str) -> ModelError {
    ModelError::error(ERR, why.to_string())
}

/// A saved state of an MpsCrack instance (fmi2GetFMUstate).
#[derive(Clone)]
pub struct MpsCrackState {
    pub(super) header: Header,
    pub(super) sim: Option<SimState>,
}

/// The version of the saved-state payload: 1 was the header before it
/// carried its versions, 2 adds them and the resolved spacing, 3 saves the
/// outputs and the drive as the engine's own types (plain serde, no NaN
/// sentinel for "no amplitude in direct drive"), 4 adds the probe
/// velocities and the harmonic analysis (its sums, and the magnitudes in
/// the outputs), 5 adds the driven face's reaction and velocity to the
/// outputs.
pub(super) const STATE_SCHEMA: u32 = 5;

/// This engine's version, written into every saved state.
pub(super) const ENGINE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// The fingerprint of the engine's state layout ([`SimState::LAYOUT`]).
pub(super) fn layout_fingerprint() -> u64 {
    fmi_export::serial::fnv1a64(SimState::LAYOUT.as_bytes())
}

/// Everything of a saved state but the particle fields (serialized as JSON).
/// Unknown fields are refused: a blob of another layout never restores
/// silently.
#[derive(Clone, Serialize, Deserialize, PartialEq, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct Header {
    /// The engine that saved it (crate version), the payload schema and
    /// the state layout's fingerprint: a mismatch is refused, naming both.
    pub(super) engine: String,
    pub(super) schema: u32,
    pub(super) layout: u64,
    pub(super) scene: Scene,
    pub(super) explicit: Vec<String>,
    pub(super) scene_file: String,
    pub(super) start_time: f64,
    pub(super) stop_time: Option<f64>,
    pub(super) time: f64,
    pub(super) input: f64,
    pub(super) input_derivative: f64,
    pub(super) outputs: Outputs,
    pub(super) sim: Option<SimHeader>,
}

#[derive(Clone, Serialize, Deserialize, PartialEq, Debug)]
#[serde(deny_unknown_fields)]
pub(super) struct SimHeader {
    /// The spacing the simulation was built with [m] (the resolved one
    /// when mesh.spacing = 0): the lattice size is checked against it.
    pub(super) spacing: f64,
    pub(super) step: u64,
    pub(super) t_start: f64,
    pub(super) prev: Outputs,
    pub(super) cur: Outputs,
    pub(super) drive: DriveState,
    pub(super) particles: usize,
    /// Friction anchors of the contact pairs [m] (few: in the header).
    pub(super) slip: Vec<f64>,
    pub(super) dissipated: f64,
    /// The running Fourier sums of the probes' gated u3.
    pub(super) harmonics: [[Dft; 3]; 2],
}

/// The serialized size without writing it: the header's JSON and 32
/// bytes a particle.
pub(super) fn len(st: &MpsCrackState) -> usize {
    // The header is a few kB of JSON; the particle fields (32 bytes a
    // particle, 41 MB at 1.28 M particles) are counted, not written.
    let json = serde_json::to_vec(&st.header).map_or(0, |j| j.len());
    8 + json + st.sim.as_ref().map_or(0, |s| 32 * s.u1.len())
}

/// A state holding non-finite numbers (saved after a blow-up) is refused
/// before it is written.
pub(super) fn check_finite(st: &MpsCrackState) -> Result<(), ModelError> {
    let Some(s) = &st.sim else { return Ok(()) };
    let bad = [&s.u1, &s.u3, &s.v1, &s.v3]
        .iter()
        .flat_map(|f| f.iter())
        .chain(&s.slip)
        .any(|x| !x.is_finite());
    let sums = s.harmonics.as_flattened().iter().all(Dft::is_finite);
    if bad || !sums || !s.dissipated.is_finite() {
        return Err(ModelError::refused(
            ERR,
            "the FMU state holds non-finite numbers (saved after the simulation blew up); it would not restore",
        ));
    }
    Ok(())
}

/// The bytes: the header's length (u64, little endian), its JSON, then
/// u1, u3, v1, v3 as f64 little endian.
pub(super) fn to_bytes(st: &MpsCrackState) -> Vec<u8> {
    let json = serde_json::to_vec(&st.header).expect("the header holds finite numbers only");
    let mut out =
        Vec::with_capacity(8 + json.len() + st.sim.as_ref().map_or(0, |s| 32 * s.u1.len()));
    out.extend_from_slice(&(json.len() as u64).to_le_bytes());
    out.extend_from_slice(&json);
    if let Some(s) = &st.sim {
        for f in [&s.u1, &s.u3, &s.v1, &s.v3] {
            for x in f.iter() {
                out.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    out
}

/// A state from its bytes, refused (never a panic) unless it is this
/// engine's, whole and consistent with its own scene.
pub(super) fn from_bytes(bytes: &[u8]) -> Result<MpsCrackState, ModelError> {
    // The layer prefixes the function name.
    if bytes.len() < 8 {
        return Err(bad("the model payload is shorter than its length field"));
    }
    let n = u64::from_le_bytes(bytes[..8].try_into().expect("8 bytes")) as usize;
    let rest = &bytes[8..];
    if n > rest.len() {
        return Err(bad("the header length exceeds the payload"));
    }
    let json: serde_json::Value = serde_json::from_slice(&rest[..n])
        .map_err(|e| bad(&format!("the header does not parse: {e}")))?;
    check_versions(&json)?;
    let header: Header = serde_json::from_value(json)
        .map_err(|e| bad(&format!("the header does not parse: {e}")))?;
    let fields = &rest[n..];
    let sim = match &header.sim {
        None => {
            if !fields.is_empty() {
                return Err(bad("particle data without a simulation"));
            }
            None
        }
        Some(sh) => Some(particles(sh, &header.scene, fields)?),
    };
    // A state with a simulation must hold the valid scene it was built
    // from. One saved before fmi2ExitInitializationMode holds parameter
    // values the importer may still be changing (each was range-checked
    // by its setter; exitInit checks them together), so it need not be
    // a valid scene yet: fmi2SetFMUstate accepts it, and so does this.
    if header.sim.is_some() {
        header
            .scene
            .validate()
            .map_err(|e| bad(&format!("the saved scene is invalid: {e}")))?;
        check_pairs(&header)?;
    }
    Ok(MpsCrackState { header, sim })
}

/// The versions first, so that a blob of another engine is named as such
/// rather than as a parse error of a field it lacks.
fn check_versions(json: &serde_json::Value) -> Result<(), ModelError> {
    let engine = json
        .get("engine")
        .and_then(|v| v.as_str())
        .unwrap_or("before 0.1.0's versioned states");
    let schema = json.get("schema").and_then(|v| v.as_u64()).unwrap_or(1);
    let layout = json.get("layout").and_then(|v| v.as_u64());
    if engine != ENGINE_VERSION
        || schema != u64::from(STATE_SCHEMA)
        || layout != Some(layout_fingerprint())
    {
        return Err(bad(&format!(
            "the state was saved by mpscrack {engine} (state schema {schema}, layout {}), this FMU is mpscrack {ENGINE_VERSION} (schema {STATE_SCHEMA}, layout {:016x}); it restores only in the engine that saved it",
            layout.map_or("unknown".to_string(), |l| format!("{l:016x}")),
            layout_fingerprint()
        )));
    }
    Ok(())
}

/// The particle fields of a saved simulation, checked against the lattice
/// its scene builds at the saved spacing.
fn particles(sh: &SimHeader, scene: &Scene, fields: &[u8]) -> Result<SimState, ModelError> {
    // The lattice the saved scene builds at the saved spacing
    // must hold the saved particles.
    let g = &scene.geometry;
    let asked = scene.mesh.spacing;
    if !(sh.spacing.is_finite() && sh.spacing > 0.0) || (asked != 0.0 && asked != sh.spacing) {
        return Err(bad(&format!(
            "the saved spacing {} m does not match the saved scene's mesh.spacing = {asked} m",
            sh.spacing
        )));
    }
    // Counted in f64 first: a damaged width must not overflow
    // the lattice's integer size.
    let [nx, nz] = crate::engine::lattice::Lattice::counts(
        g.width,
        g.height,
        sh.spacing,
        [g.periodic_x1, g.periodic_x3],
    );
    if !(nx >= 1.0 && nz >= 1.0 && nx * nz <= crate::engine::scene::MAX_PARTICLES) {
        return Err(bad(&format!(
            "its scene's lattice at l0 = {} m has {nx} x {nz} particles",
            sh.spacing
        )));
    }
    // Formulation 3 adds a twin per particle on a crack.
    let (nx, nz) = (nx as usize, nz as usize);
    let count = if scene.solver.formulation == Formulation::HighOrder {
        crate::engine::high_order::particle_count(scene, nx, nz, sh.spacing)
            .map_err(|e| bad(&e.to_string()))?
    } else {
        nx * nz
    };
    if count != sh.particles {
        return Err(bad(&format!(
            "the state holds {} particles; its scene at l0 = {} m has {count} ({nx} x {nz}{})",
            sh.particles,
            sh.spacing,
            if count != nx * nz {
                " and the cracks' twins"
            } else {
                ""
            }
        )));
    }
    let want = sh
        .particles
        .checked_mul(32)
        .ok_or_else(|| bad("particle count overflows"))?;
    if fields.len() != want {
        return Err(bad(&format!(
            "expected {want} bytes of particle data for {} particles, found {}",
            sh.particles,
            fields.len()
        )));
    }
    let read = |k: usize| -> Vec<f64> {
        fields[k * 8 * sh.particles..(k + 1) * 8 * sh.particles]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
            .collect()
    };
    let st = SimState {
        step: sh.step,
        t_start: sh.t_start,
        u1: read(0),
        u3: read(1),
        v1: read(2),
        v3: read(3),
        prev: sh.prev,
        cur: sh.cur,
        drive: sh.drive,
        slip: sh.slip.clone(),
        dissipated: sh.dissipated,
        harmonics: sh.harmonics,
    };
    if st
        .u1
        .iter()
        .chain(&st.u3)
        .chain(&st.v1)
        .chain(&st.v3)
        .any(|x| !x.is_finite())
    {
        return Err(bad("the particle data holds non-finite numbers"));
    }
    Ok(st)
}

/// Its cracks make the saved contact pairs (counted once the scene is
/// known to be valid: its mesh.radius bounds the work).
fn check_pairs(header: &Header) -> Result<(), ModelError> {
    if let Some(sh) = &header.sim {
        let g = &header.scene.geometry;
        let lattice = crate::engine::lattice::Lattice::with_periodicity(
            g.width,
            g.height,
            sh.spacing,
            [g.periodic_x1, g.periodic_x3],
        );
        let pairs = crate::engine::crack::pair_count(&header.scene, &lattice)
            .map_err(|e| bad(&e.to_string()))?;
        if sh.slip.len() != pairs {
            return Err(bad(&format!(
                "the state holds {} contact pairs; its scene's cracks at l0 = {} m make {pairs}",
                sh.slip.len(),
                sh.spacing
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::model::MpsCrack;
    use super::*;
    use fmi_export::{Fmi2Model, Status};

    /// Every field of the saved state is named in SimState::LAYOUT (the
    /// destructuring below fails to compile when a field is added or
    /// removed, so the fingerprint cannot go stale silently).
    #[test]
    fn layout_lists_every_field() {
        let st = SimState {
            step: 0,
            t_start: 0.0,
            u1: vec![],
            u3: vec![],
            v1: vec![],
            v3: vec![],
            prev: Outputs::default(),
            cur: Outputs::default(),
            drive: DriveState::Burst { amplitude: 0.0 },
            slip: vec![],
            dissipated: 0.0,
            harmonics: [[Dft::new(1e6, 1e-8); 3]; 2],
        };
        let SimState {
            step: _,
            t_start: _,
            u1: _,
            u3: _,
            v1: _,
            v3: _,
            prev: _,
            cur: _,
            drive: _,
            slip: _,
            dissipated: _,
            harmonics: _,
        } = st;
        let Outputs {
            probe: _,
            probe2: _,
            opening: _,
            contact_ratio: _,
            drive_u3: _,
            friction_energy: _,
            drive_force: _,
            drive_v3: _,
            probe_v: _,
            probe2_v: _,
            spectrum: _,
        } = Outputs::default();
        for name in [
            "step",
            "t_start",
            "u1",
            "u3",
            "v1",
            "v3",
            "prev",
            "cur",
            "drive",
            "slip",
            "dissipated",
            "harmonics",
            "probe",
            "probe2",
            "opening",
            "contact_ratio",
            "drive_u3",
            "friction_energy",
            "drive_force",
            "drive_v3",
            "probe_v",
            "probe2_v",
            "spectrum",
        ] {
            assert!(SimState::LAYOUT.contains(name), "{name}");
        }
    }

    fn tiny_state(u1: Vec<f64>) -> MpsCrackState {
        let n = u1.len();
        let z = vec![0.0; n];
        let mut header = MpsCrack::fresh(None).header(None);
        header.sim = Some(SimHeader {
            spacing: 1e-3,
            step: 0,
            t_start: 0.0,
            prev: Outputs::default(),
            cur: Outputs::default(),
            drive: DriveState::Burst { amplitude: 1e-8 },
            particles: n,
            slip: vec![],
            dissipated: 0.0,
            harmonics: [[Dft::new(1e6, 1e-8); 3]; 2],
        });
        MpsCrackState {
            header,
            sim: Some(SimState {
                step: 0,
                t_start: 0.0,
                u1,
                u3: z.clone(),
                v1: z.clone(),
                v3: z,
                prev: Outputs::default(),
                cur: Outputs::default(),
                drive: DriveState::Burst { amplitude: 1e-8 },
                slip: vec![],
                dissipated: 0.0,
                harmonics: [[Dft::new(1e6, 1e-8); 3]; 2],
            }),
        }
    }

    /// A state holding NaN (saved after a blow-up) is refused when it is
    /// serialized, as an fmi2Error that changes nothing; a finite one is
    /// not. The computed size equals the serialized length.
    #[test]
    fn non_finite_states_are_refused_at_serialization() {
        let ok = tiny_state(vec![0.0, 1e-9, -2e-9]);
        assert!(MpsCrack::check_serializable(&ok).is_ok());
        assert_eq!(
            MpsCrack::serialized_len(&ok),
            MpsCrack::serialize_state(&ok).len()
        );
        let e = MpsCrack::check_serializable(&tiny_state(vec![0.0, f64::NAN, 1.0])).unwrap_err();
        assert!(e.unchanged && e.status == Status::Error, "{e:?}");
        assert!(e.message.contains("non-finite"), "{}", e.message);
        let fresh = MpsCrack::fresh(None).get_state();
        assert!(MpsCrack::check_serializable(&fresh).is_ok());
        assert_eq!(
            MpsCrack::serialized_len(&fresh),
            MpsCrack::serialize_state(&fresh).len()
        );
    }
}

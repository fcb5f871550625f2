//! The scene resolved once: every choice the parameters leave to the engine
//! made before anything is built. Today that is the spacing: `mesh.spacing
//! = 0` asks for the largest spacing whose measured dispersion meets
//! `mesh.accuracy` at `mesh.harmonics` times the drive frequency
//! ([`verify::auto_spacing`]).
//!
//! The data path: parameters ([`Scene`]) -> [`Scene::resolve`] -> the
//! resolved scene ([`Resolved`]) -> [`Simulation`] (lattice, operators,
//! steps) -> outputs. The FMU builds its simulation from one resolved
//! scene, so its calculated parameters (`solver.timeStep`, `mesh.particles`,
//! `solver.stabilityLimit`) and the run read the same values.

use super::solver::{EngineError, Simulation};
use super::verify;
use super::Scene;

/// A scene with every automatic choice made.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// The scene as asked, with the spacing it resolved to.
    pub scene: Scene,
    /// What was chosen and why (for the log).
    pub notes: Vec<String>,
}

impl Scene {
    /// The scene with its automatic choices made: `mesh.spacing = 0`
    /// resolved to the measured spacing (a few hundred milliseconds of
    /// dispersion measurements); any other scene as it is.
    pub fn resolve(&self) -> Result<Resolved, EngineError> {
        if self.mesh.spacing != 0.0 {
            return Ok(Resolved {
                scene: self.clone(),
                notes: Vec::new(),
            });
        }
        let auto = verify::auto_spacing(self)?;
        let mut scene = self.clone();
        scene.mesh.spacing = auto.l0;
        Ok(Resolved {
            scene,
            notes: vec![auto.note],
        })
    }
}

impl Simulation {
    /// Build the simulation of a scene starting at time `t_start` [s]:
    /// resolve it ([`Scene::resolve`]), validate, lay out the lattice, cut
    /// the crack, compute the stability limit and refuse a time step above
    /// it.
    pub fn new(scene: &Scene, t_start: f64) -> Result<Self, EngineError> {
        Simulation::from_resolved(&scene.resolve()?, t_start, true)
    }

    /// As [`Simulation::new`] but without refusing a time step above the
    /// stability limit: for the tests that show what the limit protects
    /// against (a blow-up, detected and reported).
    #[doc(hidden)]
    pub fn new_without_stability_check(scene: &Scene, t_start: f64) -> Result<Self, EngineError> {
        Simulation::from_resolved(&scene.resolve()?, t_start, false)
    }
}

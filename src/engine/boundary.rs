//! Absorbing faces: a graded damping layer (a sponge) inside the body
//! along each absorbing face (`boundary.left`, `boundary.right`,
//! `boundary.bottom`; the driven top face stays free).
//!
//! A particle at depth d into a layer of thickness L (d = 0 at the layer's
//! inner edge, d = L on the face) has the damping rate
//! sigma(d) = sigma_max (d / L)^2, sigma_max = s c / L with s the
//! dimensionless `boundary.strength` and c the longitudinal wave speed
//! along the face's normal (sqrt(C11 / rho) for the left and right faces,
//! sqrt(C33 / rho) for the bottom); where two layers overlap (the corners)
//! the rates add. The equation of motion in the layer is
//! rho (dv/dt + sigma v) = div stress, stepped by the leapfrog with the
//! damping centred in time:
//!
//!   v_{k+1/2} = ((1 - h) v_{k-1/2} + dt a(u_k)) / (1 + h),  h = sigma dt / 2,
//!   u_{k+1}   = u_k + dt v_{k+1/2}.
//!
//! The sweeps compute w = v_{k-1/2} + dt a(u_k) as everywhere; after them
//! and before the drive's constraint the layer's velocities become
//! (w - h v_{k-1/2}) / (1 + h) (v_{k-1/2} kept before the sweep) and its
//! next displacements are recomputed from them. The engine's energy
//! (kinetic from the leapfrog product v_{k-1/2} . w, plus the strain
//! energy) then changes in one step by exactly
//! -(1/4) sum m sigma dt |v_{k+1/2} + v_{k-1/2}|^2 <= 0 for a linear
//! operator: it only decreases, for every formulation and precision
//! (up to the precision's round-off), whatever the anisotropy, unlike a
//! split PML, which this CFRP makes unstable.
//!
//! The layer is a function of the scene (nothing of it is saved with the
//! state, and the velocities kept before the sweep are the state's own),
//! and it touches only rows that are not at rest: a row at rest in both
//! the current and the new state holds +0 in v_{k-1/2}, w and the next u,
//! which the damping leaves +0, so skipping them is bit-identical (the
//! flags of [`crate::engine::solver`]'s rows at rest). With every face
//! free there is no layer and no pass: every result is bit-identical to
//! the free plate's.

pub mod reflection;

use super::lattice::Lattice;
use super::leap::Leap;
use super::scene::{Face, Scene};
use super::stencil::Real;

/// The exponent p of the profile sigma_max (d / L)^p.
pub const PROFILE_POWER: i32 = 2;

/// The damping layers of a scene on its lattice: the particles with a
/// damping rate above zero.
#[derive(Debug, Clone, PartialEq)]
pub struct Absorber {
    /// The damped particles, in index order.
    at: Vec<u32>,
    /// Their lattice rows (for the flags of the rows at rest).
    row: Vec<u32>,
    /// Their h = sigma dt / 2.
    h: Vec<f64>,
    /// Their 1 / (1 + h) and exp(-2 h) (the Cerjan form's factor), fixed
    /// with the time step.
    q: Vec<f64>,
    g: Vec<f64>,
    /// Their velocities v_{k-1/2} before this step's sweep [m/s].
    before: Vec<[f64; 2]>,
    /// Damp the displacement as well (u_{k+1} scaled by exp(-sigma dt),
    /// the Cerjan form): off by default; for the measurements that
    /// compare the two (examples/absorb.rs).
    displacement: bool,
}

/// The damping rate sigma [1/s] at (x1, x3) of `scene`'s layers (0 outside
/// them and when every face is free).
pub fn sigma(scene: &Scene, x1: f64, x3: f64) -> f64 {
    let b = &scene.boundary;
    let m = &scene.material;
    let l = b.layer;
    if !b.any() || l <= 0.0 {
        return 0.0;
    }
    let c1 = (m.C11 / m.density).sqrt();
    let c3 = (m.C33 / m.density).sqrt();
    let width = scene.geometry.width;
    let ramp = |depth: f64, c: f64| {
        // The layer's inner edge to round-off carries no damping.
        if depth <= 1e-9 * l {
            0.0
        } else {
            b.strength * c / l * (depth.min(l) / l).powi(PROFILE_POWER)
        }
    };
    let mut s = 0.0;
    if b.left == Face::Absorbing {
        s += ramp(l - x1, c1);
    }
    if b.right == Face::Absorbing {
        s += ramp(x1 - (width - l), c1);
    }
    if b.bottom == Face::Absorbing {
        s += ramp(l - x3, c3);
    }
    s
}

impl Absorber {
    /// The layers of `scene` on `lattice` at time step `dt` over the
    /// particles 0..n, particle i at lattice site `site(i)`; None when
    /// every face is free.
    pub fn new(
        scene: &Scene,
        lattice: &Lattice,
        dt: f64,
        n: usize,
        site: impl Fn(usize) -> usize,
    ) -> Option<Absorber> {
        if !scene.boundary.any() {
            return None;
        }
        let mut a = Absorber {
            at: Vec::new(),
            row: Vec::new(),
            h: Vec::new(),
            q: Vec::new(),
            g: Vec::new(),
            before: Vec::new(),
            displacement: false,
        };
        for i in 0..n {
            let s = site(i);
            let [x1, x3] = lattice.position(s);
            let rate = sigma(scene, x1, x3);
            if rate > 0.0 {
                a.at.push(i as u32);
                a.row.push((s / lattice.nx) as u32);
                a.h.push(0.5 * rate * dt);
            }
        }
        a.q = a.h.iter().map(|h| 1.0 / (1.0 + h)).collect();
        a.g = a.h.iter().map(|h| (-2.0 * h).exp()).collect();
        a.before = vec![[0.0; 2]; a.at.len()];
        Some(a)
    }

    /// The number of damped particles.
    pub fn len(&self) -> usize {
        self.at.len()
    }

    pub fn is_empty(&self) -> bool {
        self.at.is_empty()
    }

    /// Damp the displacement as well (the Cerjan form; off by default).
    pub fn set_displacement(&mut self, on: bool) {
        self.displacement = on;
    }

    /// Keep the damped particles' velocities v_{k-1/2} before the step's
    /// sweep overwrites them.
    pub fn keep<T: Real>(&mut self, v1: &[T], v3: &[T]) {
        for (b, &i) in self.before.iter_mut().zip(&self.at) {
            let i = i as usize;
            *b = [v1[i].wide(), v3[i].wide()];
        }
    }

    /// The damping of one step in the damped particles whose rows are not
    /// at rest in `rows` (the current state's flags and the new state's,
    /// None: every row): the sweep's w = v + dt a becomes
    /// v = (w - h v_{k-1/2}) / (1 + h) and the next displacement
    /// un = u + dt v (times exp(-2 h) in the Cerjan form), flushed at
    /// `leap`'s floor. `f` = [u1, u3, v1, v3, un1, un3].
    pub fn damp<T: Real>(&self, f: [&mut [T]; 6], rows: [Option<&[bool]>; 2], leap: Leap<T>) {
        let [u1, u3, v1, v3, un1, un3] = f;
        let live = |r: usize| rows.iter().any(|f| f.is_none_or(|f| f[r]));
        for (k, (&i, &r)) in self.at.iter().zip(&self.row).enumerate() {
            if !live(r as usize) {
                continue;
            }
            let (i, h, q, b) = (i as usize, self.h[k], self.q[k], self.before[k]);
            v1[i] = T::of((v1[i].wide() - h * b[0]) * q).flushed(leap.floor);
            v3[i] = T::of((v3[i].wide() - h * b[1]) * q).flushed(leap.floor);
            let next1 = (u1[i] + leap.dt * v1[i]).flushed(leap.floor);
            let next3 = (u3[i] + leap.dt * v3[i]).flushed(leap.floor);
            if self.displacement {
                let g = self.g[k];
                un1[i] = T::of(g * next1.wide()).flushed(leap.floor);
                un3[i] = T::of(g * next3.wide()).flushed(leap.floor);
            } else {
                un1[i] = next1;
                un3[i] = next3;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn absorbing() -> Scene {
        let mut s = Scene::small_box();
        s.boundary.left = Face::Absorbing;
        s.boundary.right = Face::Absorbing;
        s.boundary.bottom = Face::Absorbing;
        s.boundary.layer = 10.0 * s.mesh.spacing;
        s
    }

    #[test]
    fn free_faces_have_no_layer() {
        let s = Scene::small_box();
        let lattice = Lattice::new(s.geometry.width, s.geometry.height, s.mesh.spacing);
        assert!(Absorber::new(&s, &lattice, 1e-8, lattice.len(), |i| i).is_none());
        assert_eq!(sigma(&s, 0.0, 0.0), 0.0);
    }

    #[test]
    fn the_profile_grows_to_the_face_and_adds_in_corners() {
        let s = absorbing();
        let (l, w) = (s.boundary.layer, s.geometry.width);
        let c1 = (s.material.C11 / s.material.density).sqrt();
        let c3 = (s.material.C33 / s.material.density).sqrt();
        let mid = s.geometry.height / 2.0;
        assert_eq!(sigma(&s, l, mid), 0.0);
        assert_eq!(sigma(&s, w / 2.0, mid), 0.0);
        let face = s.boundary.strength * c1 / l;
        assert!((sigma(&s, 0.0, mid) - face).abs() < 1e-9 * face);
        assert!((sigma(&s, w, mid) - face).abs() < 1e-9 * face);
        assert!((sigma(&s, l / 2.0, mid) - face / 4.0).abs() < 1e-9 * face);
        let bottom = s.boundary.strength * c3 / l;
        assert!((sigma(&s, w / 2.0, 0.0) - bottom).abs() < 1e-9 * bottom);
        assert!((sigma(&s, 0.0, 0.0) - face - bottom).abs() < 1e-9 * face);
        // The lattice's damped particles: the layers' rows and columns
        // but their inner edges.
        let lattice = Lattice::new(w, s.geometry.height, s.mesh.spacing);
        let a = Absorber::new(&s, &lattice, 1e-8, lattice.len(), |i| i).unwrap();
        let (nx, nz) = (lattice.nx, lattice.nz);
        let free = (nx - 20) * (nz - 10);
        assert_eq!(a.len(), lattice.len() - free);
    }

    #[test]
    fn the_damping_is_centred_and_skips_rows_at_rest() {
        let s = absorbing();
        let lattice = Lattice::new(s.geometry.width, s.geometry.height, s.mesh.spacing);
        let n = lattice.len();
        let dt = 1e-8;
        let mut a = Absorber::new(&s, &lattice, dt, n, |i| i).unwrap();
        // v_{k-1/2} = 0.5 everywhere, the sweep's w = 1.
        a.keep(&vec![0.5; n], &vec![0.5; n]);
        let mut f: Vec<Vec<f64>> = (0..6).map(|_| vec![1.0; n]).collect();
        let mut rows = vec![true; lattice.nz];
        rows[0] = false;
        let [u1, u3, v1, v3, un1, un3] = &mut f[..] else {
            unreachable!()
        };
        a.damp(
            [u1, u3, v1, v3, un1, un3],
            [Some(&rows), Some(&rows)],
            Leap::new(dt, false),
        );
        // Row 0 at rest in both states is untouched; the left face's
        // particle of row 1 gets (w - h v) / (1 + h).
        assert_eq!(f[2][0], 1.0);
        let i = lattice.nx;
        let [x1, x3] = lattice.position(i);
        let h = 0.5 * sigma(&s, x1, x3) * dt;
        assert!(h > 0.0);
        let v = (1.0 - h * 0.5) / (1.0 + h);
        assert_eq!(f[2][i], v);
        assert_eq!(f[4][i], 1.0 + dt * v);
        // Outside the layers nothing changes.
        let centre = lattice.nx * (lattice.nz / 2) + lattice.nx / 2;
        assert_eq!(f[2][centre], 1.0);
        assert_eq!(f[4][centre], 1.0);
    }
}

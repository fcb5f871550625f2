//! One particle's time step, eq. (7)-(8): v += dt a, then the next
//! displacement u + dt v, the same arithmetic on every path; and the
//! flush of values too small to matter (`solver.flushSubnormals`, always
//! on in single precision).
//!
//! Far ahead of the wave the numerical precursor decays through the
//! subnormal range (below 2.2e-308 in double, 1.2e-38 in single
//! precision), where x86 processors take a slow microcode path for every
//! operation that reads or produces such a value (a fifth of a run,
//! docs/performance.md). The flush is explicit and part of the update: a
//! velocity or displacement whose magnitude is below the precision's
//! [`Real::FLOOR`] is stored as +0, by a compare and a select in the
//! kernel (ordinary IEEE arithmetic, so the compiler's view of the
//! program is the processor's; the processor's flush-to-zero mode is not
//! used). The floors (2^-960 = 1.0e-289 in double, 2^-90 = 8.1e-28 in
//! single precision, metres and metres per second) sit far enough above
//! the subnormal range that the operations of a step stay out of it for
//! stored values at or above them: a difference of two such values is 0
//! or at least FLOOR 2^-53 (2^-24 in single precision), and the one
//! factor below 1, dt (above 2^-33 = 1.2e-10 s for every admitted
//! lattice), multiplies stored velocities only (both checked at compile
//! time below).
//! A flushed value is +0, so rows that fall below the floor count as at
//! rest and are skipped ([`crate::engine::solver`]'s rows at rest).
//!
//! With the flush off the floor is 0 and the select never fires (|x| < 0
//! is false, also for -0 and NaN): the update is bit-identical to the
//! unflushed arithmetic.

use super::stencil::Real;

/// The step size and flush floor of one sweep, in the state's precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leap<T = f64> {
    /// The time step [s].
    pub dt: T,
    /// Magnitudes below this are stored as +0 (0: no flush).
    pub floor: T,
}

impl<T: Real> Leap<T> {
    /// Time step `dt` [s], flushing at [`Real::FLOOR`] when `flush`.
    pub fn new(dt: f64, flush: bool) -> Self {
        Leap {
            dt: T::of(dt),
            floor: if flush { T::FLOOR } else { T::of(0.0) },
        }
    }

    /// The same step in precision U (the floor is U's own, not a rounding
    /// of this one's).
    #[inline(always)]
    pub fn to<U: Real>(self) -> Leap<U> {
        Leap::new(self.dt.wide(), self.floor.wide() > 0.0)
    }

    /// eq. (7)-(8) at one particle: v += dt a and the next displacement
    /// u + dt v, each flushed to +0 below the floor.
    #[inline(always)]
    pub fn advance(self, u: T, v: &mut T, a: T) -> T {
        *v = (*v + self.dt * a).flushed(self.floor);
        (u + self.dt * *v).flushed(self.floor)
    }
}

/// 2^-33 = 1.2e-10 s, below every admitted time step.
const DT_MIN: f64 = f64::from_bits(990 << 52);

// The floors' margins (the module doc), checked when compiling: the
// smallest non-zero difference of two values at or above the floor, and
// the floor times the smallest time step, are normal numbers.
const _: () = assert!(<f64 as Real>::FLOOR * f64::EPSILON * 0.5 >= f64::MIN_POSITIVE);
const _: () = assert!(<f64 as Real>::FLOOR * DT_MIN >= f64::MIN_POSITIVE);
const _: () = assert!(<f32 as Real>::FLOOR * f32::EPSILON * 0.5 >= f32::MIN_POSITIVE);
const _: () = assert!(<f32 as Real>::FLOOR * (DT_MIN as f32) >= f32::MIN_POSITIVE);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn without_the_flush_the_update_is_the_plain_arithmetic() {
        let leap = Leap::<f64>::new(1e-8, false);
        for (u, v, a) in [
            (1e-300, -3e-301, 1e-290),
            (-0.0, -0.0, -0.0),
            (1e-310, 1e-310, 0.0),
            (f64::NAN, 0.0, 1.0),
        ] {
            let mut v1 = v;
            let un = leap.advance(u, &mut v1, a);
            let v2 = v + 1e-8 * a;
            assert_eq!(v1.to_bits(), v2.to_bits());
            assert_eq!(un.to_bits(), (u + 1e-8 * v2).to_bits());
        }
    }

    #[test]
    fn below_the_floor_values_are_stored_as_plus_zero() {
        {
            let leap = Leap::<f64>::new(1e-8, true);
            let tiny = f64::FLOOR * 0.5;
            let mut v = -tiny;
            let un = leap.advance(-tiny, &mut v, 0.0);
            assert_eq!(v.to_bits(), 0);
            assert_eq!(un.to_bits(), 0);
            // At the floor and above: unchanged arithmetic.
            let mut v = f64::FLOOR;
            let un = leap.advance(1.0, &mut v, 0.0);
            assert_eq!(v, f64::FLOOR);
            assert_eq!(un, 1.0 + 1e-8 * f64::FLOOR);
            let s = Leap::<f64>::new(1e-8, true).to::<f32>();
            assert_eq!(s.floor, f32::FLOOR);
            let mut v = f32::FLOOR * 0.99;
            assert_eq!(s.advance(0.0, &mut v, 0.0).to_bits(), 0);
            assert_eq!(v.to_bits(), 0);
        }
    }
}

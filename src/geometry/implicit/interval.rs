//! Interval arithmetic ([`Interval`]) for the expression evaluator: run over a box of points, a
//! program gives an interval that holds every value the expression takes in that box (Moore's
//! inclusion property), which is what lets the isosurface discard a stretch of a ray that cannot
//! meet the surface without a bound on the gradient.
//!
//! Each operation is exact up to the rounding of its end points (no directed rounding: the
//! caller widens the final interval by a few ulps). Where a result is undefined somewhere in the
//! box (a division by an interval holding 0, a log or square root of negative numbers, a NaN)
//! the interval is the whole real line, which never discards anything.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use super::eval::Arith;
use super::expr::Unary;

/// The closed interval [lo, hi] (lo ≤ hi), or the whole line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// [lo, hi], the whole line where either end is NaN.
    pub fn new(lo: f64, hi: f64) -> Interval {
        if lo.is_nan() || hi.is_nan() {
            return Interval::ENTIRE;
        }
        Interval {
            lo: lo.min(hi),
            hi: lo.max(hi),
        }
    }

    /// Every real number.
    pub const ENTIRE: Interval = Interval {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
    };

    /// Whether `v` lies in it.
    pub fn contains(&self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }

    /// The interval grown by a few ulps of its ends (the rounding the operations did not direct).
    pub fn widened(self) -> Interval {
        let pad = |v: f64| 1e-12 * v.abs() + 1e-300;
        Interval::new(self.lo - pad(self.lo), self.hi + pad(self.hi))
    }

    fn of_four(a: f64, b: f64, c: f64, d: f64) -> Interval {
        if [a, b, c, d].iter().any(|v| v.is_nan()) {
            return Interval::ENTIRE;
        }
        Interval::new(a.min(b).min(c.min(d)), a.max(b).max(c.max(d)))
    }

    /// sin over the interval: the ends, and ±1 where a peak or trough lies inside.
    fn sin(self) -> Interval {
        if (self.hi - self.lo >= TAU) || self.hi.is_nan() || self.lo.is_nan() {
            return Interval::new(-1.0, 1.0);
        }
        let (a, b) = (self.lo.sin(), self.hi.sin());
        let holds = |phase: f64| {
            // Is there a k with phase + 2kπ in [lo, hi]?
            let k = ((self.lo - phase) / TAU).ceil();
            phase + k * TAU <= self.hi
        };
        let hi = if holds(FRAC_PI_2) { 1.0 } else { a.max(b) };
        let lo = if holds(-FRAC_PI_2) { -1.0 } else { a.min(b) };
        Interval::new(lo, hi)
    }

    /// tan: increasing between its poles; the whole line when a pole lies inside.
    fn tan(self) -> Interval {
        let branch = |v: f64| ((v - FRAC_PI_2) / PI).floor();
        if self.hi - self.lo >= PI || branch(self.lo) != branch(self.hi) {
            return Interval::ENTIRE;
        }
        Interval::new(self.lo.tan(), self.hi.tan())
    }

    /// An increasing function applied to both ends.
    fn increasing(self, f: impl Fn(f64) -> f64) -> Interval {
        Interval::new(f(self.lo), f(self.hi))
    }

    /// `f` (increasing, defined for x ≥ 0 or x > 0) over the part of the interval where it is
    /// defined; the whole line where none of it is.
    fn on_non_negative(self, f: impl Fn(f64) -> f64) -> Interval {
        if self.hi < 0.0 || self.hi.is_nan() {
            return Interval::ENTIRE;
        }
        Interval::new(f(self.lo.max(0.0)), f(self.hi))
    }
}

impl Arith for Interval {
    fn constant(c: f64) -> Interval {
        Interval::new(c, c)
    }
    fn add(self, b: Interval) -> Interval {
        Interval::new(self.lo + b.lo, self.hi + b.hi)
    }
    fn sub(self, b: Interval) -> Interval {
        Interval::new(self.lo - b.hi, self.hi - b.lo)
    }
    fn mul(self, b: Interval) -> Interval {
        Interval::of_four(
            self.lo * b.lo,
            self.lo * b.hi,
            self.hi * b.lo,
            self.hi * b.hi,
        )
    }
    fn div(self, b: Interval) -> Interval {
        if b.contains(0.0) {
            return Interval::ENTIRE;
        }
        self.mul(Interval::new(1.0 / b.hi, 1.0 / b.lo))
    }
    fn pow(self, b: Interval) -> Interval {
        if self.lo > 0.0 {
            // x^y = exp(y · ln x), increasing in each factor's result.
            b.mul(self.unary(Unary::Log)).unary(Unary::Exp)
        } else {
            Interval::ENTIRE
        }
    }
    fn powi(self, n: i32) -> Interval {
        if n < 0 {
            return Interval::constant(1.0).div(self.powi(-n));
        }
        let (a, b) = (self.lo.powi(n), self.hi.powi(n));
        if n % 2 == 1 {
            Interval::new(a, b)
        } else if self.contains(0.0) {
            Interval::new(if n == 0 { 1.0 } else { 0.0 }, a.max(b))
        } else {
            Interval::new(a.min(b), a.max(b))
        }
    }
    fn neg(self) -> Interval {
        Interval::new(-self.hi, -self.lo)
    }
    fn unary(self, f: Unary) -> Interval {
        match f {
            Unary::Sin => self.sin(),
            Unary::Cos => self.add(Interval::constant(FRAC_PI_2)).sin(),
            Unary::Tan => self.tan(),
            Unary::Exp => self.increasing(f64::exp),
            Unary::Log => self.on_non_negative(f64::ln),
            Unary::Sqrt => self.on_non_negative(f64::sqrt),
            Unary::Floor => self.increasing(f64::floor),
            Unary::Abs if self.contains(0.0) => Interval::new(0.0, self.hi.max(-self.lo)),
            Unary::Abs => Interval::new(self.lo.abs(), self.hi.abs()),
        }
    }
    fn min(self, b: Interval) -> Interval {
        Interval::new(self.lo.min(b.lo), self.hi.min(b.hi))
    }
    fn max(self, b: Interval) -> Interval {
        Interval::new(self.lo.max(b.lo), self.hi.max(b.hi))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enclosures_hold_the_samples() {
        let x = Interval::new(-0.3, 2.5);
        for f in [
            Unary::Sin,
            Unary::Cos,
            Unary::Tan,
            Unary::Exp,
            Unary::Abs,
            Unary::Floor,
        ] {
            let r = x.unary(f);
            for k in 0..=100 {
                let v = -0.3 + 2.8 * f64::from(k) / 100.0;
                assert!(
                    r.contains(v.unary(f)) || v.unary(f).is_nan(),
                    "{f:?} {v} {r:?}"
                );
            }
        }
        assert_eq!(x.powi(2), Interval::new(0.0, 6.25));
        assert_eq!(x.div(x), Interval::ENTIRE);
    }
}

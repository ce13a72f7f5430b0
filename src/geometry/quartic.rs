//! Real roots of a polynomial (degree ≤ 4) on an interval, by bracketing: the roots of the
//! derivative cut the interval into pieces on which the polynomial is monotonic, and each piece
//! whose ends differ in sign holds exactly one root, found by Newton steps kept inside the
//! shrinking bracket (bisection where a step leaves it). No closed form, so no cancellation in
//! Cardano's or Ferrari's square and cube roots: every root is as accurate as the polynomial's
//! own evaluation, and a double root (a tangent ray) is found where the polynomial touches zero.

/// The most roots a quartic has.
pub const MAX_ROOTS: usize = 4;

/// Up to [`MAX_ROOTS`] roots, ascending.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Roots {
    values: [f64; MAX_ROOTS],
    len: usize,
}

impl Roots {
    /// The roots found, ascending.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.len]
    }

    fn push(&mut self, x: f64) {
        // A root at a piece's end is found from both pieces: keep it once.
        if self.len > 0 && self.values[self.len - 1] == x {
            return;
        }
        if self.len < MAX_ROOTS {
            self.values[self.len] = x;
            self.len += 1;
        }
    }
}

/// p(x) for `coeffs[k]` the coefficient of xᵏ (Horner).
pub fn eval(coeffs: &[f64], x: f64) -> f64 {
    coeffs.iter().rev().fold(0.0, |acc, &c| acc * x + c)
}

/// The real roots in [lo, hi] of the polynomial with `coeffs[k]` the coefficient of xᵏ, whose
/// leading coefficient (the last) must be non-zero and whose degree is 1 to 4. NaN input finds
/// nothing.
pub fn roots_in(coeffs: &[f64], lo: f64, hi: f64) -> Roots {
    let mut out = Roots::default();
    let n = coeffs.len().saturating_sub(1);
    let bad_interval = lo.is_nan() || hi.is_nan() || lo > hi;
    if n == 0 || n > MAX_ROOTS || bad_interval || coeffs.iter().any(|c| !c.is_finite()) {
        return out;
    }
    if n == 1 {
        let x = -coeffs[0] / coeffs[1];
        if x >= lo && x <= hi {
            out.push(x);
        }
        return out;
    }
    let mut derivative = [0.0; MAX_ROOTS];
    for k in 1..=n {
        derivative[k - 1] = k as f64 * coeffs[k];
    }
    let critical = roots_in(&derivative[..n], lo, hi);
    let mut a = lo;
    let mut pa = eval(coeffs, a);
    for &b in critical.as_slice().iter().chain(std::iter::once(&hi)) {
        let pb = eval(coeffs, b);
        if pa == 0.0 {
            out.push(a);
        }
        if (pa < 0.0 && pb > 0.0) || (pa > 0.0 && pb < 0.0) {
            out.push(bracketed_root(coeffs, &derivative[..n], a, b, pa));
        }
        (a, pa) = (b, pb);
    }
    if pa == 0.0 {
        out.push(a);
    }
    out
}

/// The root of p in (a, b), where p is monotonic and p(a) = `pa` and p(b) differ in sign:
/// Newton steps from the bracket's middle, a bisection wherever a step would leave the bracket,
/// until the bracket is as narrow as f64 makes it.
fn bracketed_root(coeffs: &[f64], derivative: &[f64], mut a: f64, mut b: f64, pa: f64) -> f64 {
    let rising = pa < 0.0;
    let mut x = 0.5 * (a + b);
    for _ in 0..200 {
        let px = eval(coeffs, x);
        if px == 0.0 {
            return x;
        }
        if (px < 0.0) == rising {
            a = x;
        } else {
            b = x;
        }
        let step = px / eval(derivative, x);
        let newton = x - step;
        let next = if newton > a && newton < b {
            newton
        } else {
            0.5 * (a + b)
        };
        if next == x || b - a <= 2.0 * f64::EPSILON * a.abs().max(b.abs()) {
            return next;
        }
        x = next;
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(r: &[f64]) -> Vec<f64> {
        let mut c = vec![1.0];
        for &x in r {
            let mut next = vec![0.0; c.len() + 1];
            for (k, &ck) in c.iter().enumerate() {
                next[k + 1] += ck;
                next[k] -= x * ck;
            }
            c = next;
        }
        c
    }

    #[test]
    fn finds_every_simple_root_in_order() {
        let r = [-3.0, -0.5, 0.25, 2.0];
        let found = roots_in(&from_roots(&r), -10.0, 10.0);
        assert_eq!(found.as_slice().len(), 4);
        for (a, b) in found.as_slice().iter().zip(r) {
            assert!((a - b).abs() < 1e-14, "{a} vs {b}");
        }
        // Only the roots inside the interval.
        let found = roots_in(&from_roots(&r), 0.0, 1.0);
        assert_eq!(found.as_slice().len(), 1);
    }

    #[test]
    fn a_double_root_is_found_and_a_near_miss_is_not() {
        let touching = from_roots(&[1.0, 1.0, 3.0, 4.0]);
        // Rounding may split a double root in two, never move it.
        let found = roots_in(&touching, 0.0, 2.0);
        assert!(!found.as_slice().is_empty());
        assert!(
            found.as_slice().iter().all(|x| (x - 1.0).abs() < 1e-7),
            "{found:?}"
        );
        let mut lifted = touching.clone();
        lifted[0] += 1e-9;
        let lifted_roots = roots_in(&lifted, 0.0, 2.0);
        assert!(lifted_roots.as_slice().is_empty(), "{lifted_roots:?}");
        let mut lowered = touching;
        lowered[0] -= 1e-9;
        assert_eq!(roots_in(&lowered, 0.0, 2.0).as_slice().len(), 2);
    }

    #[test]
    fn nan_and_bad_intervals_find_nothing() {
        assert!(roots_in(&[f64::NAN, 1.0], -1.0, 1.0).as_slice().is_empty());
        assert!(roots_in(&[0.0, 1.0], 1.0, -1.0).as_slice().is_empty());
        assert!(roots_in(&[1.0], -1.0, 1.0).as_slice().is_empty());
    }
}

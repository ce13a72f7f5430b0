//! Choosing one light among many in proportion to its power: a cumulative table over the
//! emitters' estimated powers, inverted by binary search (O(log n) a draw, exact
//! probabilities, the same bytes on any thread).

/// The probabilities of a set of emitters, by power.
#[derive(Clone, Debug, PartialEq)]
pub struct PowerTable {
    /// cdf[i] = share of emitters 0..i; cdf[n] = 1.
    cdf: Vec<f32>,
}

impl PowerTable {
    /// The table of `powers` (negative or NaN count as 0; all zero: an even choice).
    pub fn new(powers: &[f32]) -> PowerTable {
        let clean = |p: f32| {
            if p.is_finite() && p > 0.0 {
                f64::from(p)
            } else {
                0.0
            }
        };
        let total: f64 = powers.iter().map(|&p| clean(p)).sum();
        let n = powers.len();
        let mut cdf = Vec::with_capacity(n + 1);
        let mut sum = 0.0f64;
        cdf.push(0.0);
        for (i, &p) in powers.iter().enumerate() {
            sum += if total > 0.0 { clean(p) } else { 1.0 };
            let whole = if total > 0.0 { total } else { n as f64 };
            cdf.push(if i + 1 == n {
                1.0
            } else {
                (sum / whole) as f32
            });
        }
        PowerTable { cdf }
    }

    /// How many emitters there are.
    pub fn len(&self) -> usize {
        self.cdf.len() - 1
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The probability of emitter `i`.
    pub fn probability(&self, i: usize) -> f32 {
        self.cdf[i + 1] - self.cdf[i]
    }

    /// The emitter `u` ∈ [0, 1) falls on, with its probability (`None` when there are none, or
    /// where `u` falls on an emitter of probability 0, which cannot happen for u < 1).
    pub fn sample(&self, u: f32) -> Option<(usize, f32)> {
        if self.is_empty() {
            return None;
        }
        let i = self.cdf[1..]
            .partition_point(|&c| c <= u)
            .min(self.len() - 1);
        let p = self.probability(i);
        (p > 0.0).then_some((i, p))
    }

    /// Where `u` lies inside the share of emitter `i` it fell on, as a number in [0, 1) again
    /// (for a second choice by the same number).
    pub fn rescaled(&self, i: usize, u: f32) -> f32 {
        let p = self.probability(i);
        if p <= 0.0 {
            return 0.0;
        }
        ((u - self.cdf[i]) / p).clamp(0.0, 1.0 - f32::EPSILON / 2.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_each_emitter_in_proportion_to_its_power() {
        let table = PowerTable::new(&[1.0, 0.0, 3.0]);
        assert_eq!(table.probability(0), 0.25);
        assert_eq!(table.probability(1), 0.0);
        assert_eq!(table.probability(2), 0.75);
        let n = 10_000;
        let mut counts = [0u32; 3];
        for k in 0..n {
            let (i, _) = table.sample((k as f32 + 0.5) / n as f32).unwrap();
            counts[i] += 1;
        }
        assert_eq!(counts, [2500, 0, 7500]);
        let even = PowerTable::new(&[0.0, 0.0]);
        assert_eq!(even.probability(1), 0.5);
        assert!(PowerTable::new(&[]).sample(0.5).is_none());
    }
}

//! Roth's classification: the boolean combination of two operands' surface events along one
//! line. An event is a surface crossing, with the operand solid's state (inside or not) just
//! before and just after it. Walking both lists in order of t, every group of events at the
//! same t changes the operands' states together; the combination keeps
//!
//! * union: every event (POV-Ray's union keeps its operands' inner surfaces, which glass shows);
//! * merge, intersection and difference: one event per group where the combined state changes,
//!   and, except for merge (which exists to drop them), an operand's inner surface (an event
//!   with the operand inside on both sides) where the combined solid is inside on both sides.
//!
//! Events at exactly the same t are one group, so two faces that coincide (a box minus a box
//! sharing its face, both met at bit-identical t) change the states at once and leave no speck.

/// A surface crossing on the line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// Line parameter.
    pub t: f64,
    /// The solid (leaf) whose surface this is.
    pub leaf: u32,
    /// Inside the (sub)tree's solid just before t.
    pub before: bool,
    /// Inside just after t.
    pub after: bool,
}

/// A boolean operation of CSG.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Op {
    /// Both, every surface kept.
    Union,
    /// Both, the inner surfaces removed.
    Merge,
    /// What lies in both.
    Intersection,
    /// What lies in the first and not in the second.
    Difference,
}

impl Op {
    /// The operation of a name, as the scene file writes it.
    pub fn from_name(name: &str) -> Option<Op> {
        match name {
            "union" => Some(Op::Union),
            "merge" => Some(Op::Merge),
            "intersection" => Some(Op::Intersection),
            "difference" => Some(Op::Difference),
            _ => None,
        }
    }

    /// Whether a point is inside the combination, from whether it is inside each operand.
    pub fn apply(self, a: bool, b: bool) -> bool {
        match self {
            Op::Union | Op::Merge => a || b,
            Op::Intersection => a && b,
            Op::Difference => a && !b,
        }
    }
}

/// The events of `op` applied to operands with events `a` and `b` (each sorted by t), sorted;
/// `start` says whether the line starts inside each operand (never, for a whole line).
pub fn combine(op: Op, a: &[Event], b: &[Event], start: (bool, bool)) -> Vec<Event> {
    let mut out = Vec::with_capacity(a.len() + b.len());
    let (mut i, mut j) = (0, 0);
    let (mut in_a, mut in_b) = start;
    while i < a.len() || j < b.len() {
        let t = match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) => x.t.min(y.t),
            (Some(x), None) => x.t,
            (None, Some(y)) => y.t,
            (None, None) => unreachable!("the loop runs while events remain"),
        };
        let ga = group(a, i, t);
        let gb = group(b, j, t);
        let (after_a, after_b) = (
            ga.last().map_or(in_a, |e| e.after),
            gb.last().map_or(in_b, |e| e.after),
        );
        let before = op.apply(in_a, in_b);
        let after = op.apply(after_a, after_b);
        let mut changed = false;
        for e in ga.iter().chain(gb) {
            let keep = match op {
                Op::Union => true,
                _ if before != after => !std::mem::replace(&mut changed, true),
                Op::Merge => false,
                _ => before && after && e.before && e.after,
            };
            if keep {
                out.push(Event {
                    t,
                    leaf: e.leaf,
                    before,
                    after,
                });
            }
        }
        (i, j) = (i + ga.len(), j + gb.len());
        (in_a, in_b) = (after_a, after_b);
    }
    out
}

/// The events of `list` from `start` on whose parameter is `t`.
fn group(list: &[Event], start: usize, t: f64) -> &[Event] {
    let rest = &list[start.min(list.len())..];
    let n = rest.iter().take_while(|e| e.t == t).count();
    &rest[..n]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn span(leaf: u32, t0: f64, t1: f64) -> Vec<Event> {
        vec![
            Event {
                t: t0,
                leaf,
                before: false,
                after: true,
            },
            Event {
                t: t1,
                leaf,
                before: true,
                after: false,
            },
        ]
    }

    const NO: (bool, bool) = (false, false);

    fn ts(events: &[Event]) -> Vec<(f64, u32)> {
        events.iter().map(|e| (e.t, e.leaf)).collect()
    }

    #[test]
    fn the_four_operations_on_overlapping_spans() {
        let (a, b) = (span(0, 0.0, 2.0), span(1, 1.0, 3.0));
        assert_eq!(ts(&combine(Op::Union, &a, &b, NO)).len(), 4);
        assert_eq!(
            ts(&combine(Op::Merge, &a, &b, NO)),
            vec![(0.0, 0), (3.0, 1)]
        );
        assert_eq!(
            ts(&combine(Op::Intersection, &a, &b, NO)),
            vec![(1.0, 1), (2.0, 0)]
        );
        assert_eq!(
            ts(&combine(Op::Difference, &a, &b, NO)),
            vec![(0.0, 0), (1.0, 1)]
        );
    }

    #[test]
    fn coinciding_faces_leave_nothing() {
        // A box minus a box that shares its entry face: nothing of the first is left there.
        let (a, b) = (span(0, 1.0, 2.0), span(1, 1.0, 2.5));
        assert!(combine(Op::Difference, &a, &b, NO).is_empty());
        // Two boxes side by side, merged: one solid, no inner face.
        let (a, b) = (span(0, 0.0, 1.0), span(1, 1.0, 2.0));
        assert_eq!(
            ts(&combine(Op::Merge, &a, &b, NO)),
            vec![(0.0, 0), (2.0, 1)]
        );
        assert_eq!(combine(Op::Union, &a, &b, NO).len(), 4);
    }

    #[test]
    fn inner_surfaces_of_a_union_survive_an_intersection_but_not_a_merge() {
        let union = combine(Op::Union, &span(0, 0.0, 2.0), &span(1, 1.0, 3.0), NO);
        let cut = combine(Op::Intersection, &union, &span(2, -1.0, 5.0), NO);
        assert_eq!(cut.len(), 4);
        let merged = combine(Op::Merge, &union, &span(2, -1.0, 5.0), NO);
        assert_eq!(ts(&merged), vec![(-1.0, 2), (5.0, 2)]);
    }
}

//! `[[curve]]`: curves for hair and fibres — one curve's `points` with `radii` (or one
//! `radius`), or a `file` of many curves, one a line — in a basis (Bézier, B-spline,
//! Catmull–Rom) converted exactly to Bézier segments, round or flat, moved by `translate`,
//! `rotate` and `scale` (the control points move exactly; the radii scale by the mean scale)
//! and cut into the pieces the BVH holds.

use glam::{DVec4, Vec3};
use toml::Spanned;

use super::Builder;
use super::mesh::transform;
use super::paths;
use super::schema::{CurveBasisName, CurveKindName, CurveTable, vec3};
use crate::geometry::curve::{Basis, Joined, Segment, bezier_segments};
use crate::geometry::curved::{CurvedKind, CurvedShape};

/// Most curves one `file` may hold.
const MAX_CURVES: usize = 10_000_000;

/// The curves of a `file`: one a line, each four numbers x y z r a control point; blank lines
/// and lines starting with `#` are skipped.
fn read_curves(what: &str, path: &std::path::Path) -> Result<Vec<Vec<DVec4>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        format!(
            "{what}: cannot read the curves file {}: {e}",
            path.display()
        )
    })?;
    let mut curves = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let at = || format!("{what}: {} line {}", path.display(), n + 1);
        let numbers = line
            .split_whitespace()
            .map(|w| w.parse::<f32>().ok().filter(|x| x.is_finite()))
            .collect::<Option<Vec<f32>>>()
            .ok_or_else(|| format!("{}: every value must be a finite number", at()))?;
        if numbers.len() % 4 != 0 {
            return Err(format!(
                "{}: a curve is a list of control points x y z r, found {} numbers",
                at(),
                numbers.len()
            ));
        }
        curves.push(
            numbers
                .chunks(4)
                .map(|p| DVec4::new(p[0].into(), p[1].into(), p[2].into(), p[3].into()))
                .collect(),
        );
        if curves.len() > MAX_CURVES {
            return Err(format!("{}: more than {MAX_CURVES} curves", at()));
        }
    }
    Ok(curves)
}

impl Builder<'_> {
    /// One curve's segments, cut into pieces; a round curve's pieces know the segments next to
    /// theirs, so that its joints are no surface inside the tube.
    fn add_segments(
        &mut self,
        what: &str,
        segments: &[Joined],
        flat: bool,
        material: Option<&str>,
    ) -> Result<(), String> {
        for (i, s) in segments.iter().enumerate() {
            let neighbour = |k: Option<usize>| k.and_then(|k| segments.get(k)).filter(|_| !flat);
            let (before, after) = (neighbour(i.checked_sub(1)), neighbour(Some(i + 1)));
            for piece in Segment::pieces(s.points, s.radii, flat) {
                let shape = CurvedShape {
                    kind: CurvedKind::Curve(piece.joined_to(before.copied(), after.copied())),
                    origin: Vec3::ZERO,
                    axes: [Vec3::X, Vec3::Y, Vec3::Z],
                };
                self.add_curved(what, shape, material)?;
            }
        }
        Ok(())
    }

    /// The control points (centre, radius) of the table's curves, before the transform.
    fn curve_points(&self, what: &str, t: &CurveTable) -> Result<Vec<Vec<DVec4>>, String> {
        match (&t.points, &t.file) {
            (Some(_), Some(_)) => Err(format!(
                "{what}: give either `points` (one curve) or `file` (many), not both"
            )),
            (None, None) => Err(format!(
                "{what}: a curve needs `points` (with `radii` or `radius`) or a `file` of curves"
            )),
            (None, Some(file)) => {
                if t.radii.is_some() || t.radius.is_some() {
                    return Err(format!(
                        "{what}: a `file` gives each point's radius; `radii` and `radius` have no effect"
                    ));
                }
                let path = paths::resolve(self.source, &format!("{what}: `file`"), file)?;
                read_curves(what, &path)
            }
            (Some(points), None) => {
                let radii: Vec<f32> = match (&t.radii, t.radius) {
                    (Some(_), Some(_)) => {
                        return Err(format!("{what}: give either `radii` or `radius`, not both"));
                    }
                    (None, None) => {
                        return Err(format!(
                            "{what}: a curve needs `radii` (one per point) or `radius`"
                        ));
                    }
                    (Some(radii), None) => radii.iter().map(|r| r.0).collect(),
                    (None, Some(r)) => vec![r.0; points.len()],
                };
                if radii.len() != points.len() {
                    return Err(format!(
                        "{what}: `radii` must hold one radius per point ({} points), found {}",
                        points.len(),
                        radii.len()
                    ));
                }
                Ok(vec![
                    points
                        .iter()
                        .zip(radii)
                        .map(|(&p, r)| vec3(p).as_dvec3().extend(f64::from(r)))
                        .collect(),
                ])
            }
        }
    }

    pub(super) fn curve(&mut self, index: usize, t: Spanned<CurveTable>) -> Result<(), String> {
        let what = self.label("curve", index, None, t.span());
        let t = t.into_inner();
        let place = transform(&what, t.translate, t.rotate, t.scale)?;
        let basis = match t.basis.unwrap_or(CurveBasisName::Bezier) {
            CurveBasisName::Bezier => Basis::Bezier,
            CurveBasisName::Bspline => Basis::BSpline,
            CurveBasisName::CatmullRom => Basis::CatmullRom,
        };
        let flat = t.kind == Some(CurveKindName::Flat);
        let scale = place.mean_scale();
        for (k, curve) in self.curve_points(&what, &t)?.into_iter().enumerate() {
            let which = || {
                if t.file.is_some() {
                    format!("{what}: curve {}", k + 1)
                } else {
                    what.clone()
                }
            };
            if let Some(r) = curve.iter().map(|p| p.w).find(|r| *r < 0.0) {
                return Err(format!(
                    "{}: a radius must not be negative, found {r}",
                    which()
                ));
            }
            let segments =
                bezier_segments(basis, &curve).map_err(|e| format!("{}: {e}", which()))?;
            let mut placed = Vec::with_capacity(segments.len());
            for c in segments {
                let points = c.map(|p| place.matrix.transform_point3(p.truncate().as_vec3()));
                let radii = c.map(|p| p.w as f32 * scale);
                if !points.iter().all(|p| p.is_finite()) || !radii.iter().all(|r| r.is_finite()) {
                    return Err(format!(
                        "{}: a control point or radius is not finite after the transform",
                        which()
                    ));
                }
                if radii.iter().all(|r| *r == 0.0) {
                    return Err(format!("{}: a segment's radii are all 0", which()));
                }
                placed.push(Joined { points, radii });
            }
            self.add_segments(&which(), &placed, flat, t.material.as_deref())?;
        }
        Ok(())
    }
}

//! The lecture's wireframe exercise: an object given by a table of points (id x y z) and edges
//! (id, point, point), each point projected onto the picture plane by one of the lecture's
//! projections, printed as CSV and drawn as SVG.
//!
//! Coordinates are the lecture's: x right, y up, z the depth away from the eye. For the kinds
//! whose direction is free (perspective, orthographic, oblique) the eye sits at the origin and
//! looks along +z, so perspective onto the plane z = d gives x' = x·d/z, y' = y·d/z, and the
//! oblique projection onto z = 0 gives x + z·l·cos α, y + z·l·sin α. The kinds with a preset
//! direction look at the object's centroid from that direction, from as far as the origin is.

use std::fmt::Write as _;
use std::path::Path;

use glam::{DVec2, DVec3, DVec4, Mat4};

use crate::camera::view::ProjectionKind;
use crate::camera::{Camera, look_at};
use crate::error::{Error, Result};

/// A wireframe object.
#[derive(Clone, Debug, PartialEq)]
pub struct Wireframe {
    /// Points: id and position (lecture coordinates).
    pub points: Vec<(u32, DVec3)>,
    /// Edges: id and the ids of the two points they join.
    pub edges: Vec<(u32, u32, u32)>,
}

/// Reads a wireframe file; see [`parse`].
pub fn load(path: &Path) -> Result<Wireframe> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::file(path, format!("cannot read the wireframe file: {e}")))?;
    parse(&text, path)
}

/// Parses a wireframe: a `points` line followed by lines `ID X Y Z`, and an `edges` line
/// followed by lines `ID P Q` (point ids, optionally written P1). Commas and parentheses are
/// read as spaces, so the lecture's `lado (1, P1, P2)` rows may be pasted after `edges` without
/// the word `lado`; `#` starts a comment. `source` names the file in messages.
pub fn parse(text: &str, source: &Path) -> Result<Wireframe> {
    let bad = |line: usize, message: String| Error::file(source, format!("line {line}: {message}"));
    let mut section = None;
    let mut w = Wireframe {
        points: Vec::new(),
        edges: Vec::new(),
    };
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = raw.split('#').next().unwrap_or("");
        let cleaned: String = content
            .chars()
            .map(|c| if matches!(c, ',' | '(' | ')') { ' ' } else { c })
            .collect();
        let fields: Vec<&str> = cleaned.split_whitespace().collect();
        match fields.as_slice() {
            [] => continue,
            ["points"] => section = Some(true),
            ["edges"] => section = Some(false),
            _ => match section {
                None => {
                    return Err(bad(
                        line,
                        "expected a `points` or `edges` line first".to_string(),
                    ));
                }
                Some(true) => {
                    let [id, x, y, z] = fields.as_slice() else {
                        return Err(bad(
                            line,
                            format!("expected `ID X Y Z`, found '{}'", raw.trim()),
                        ));
                    };
                    let id =
                        point_id(id).ok_or_else(|| bad(line, format!("bad point id '{id}'")))?;
                    let coords: Vec<f64> = [x, y, z]
                        .iter()
                        .map(|v| v.parse::<f64>().ok().filter(|v| v.is_finite()))
                        .collect::<Option<_>>()
                        .ok_or_else(|| bad(line, "coordinates must be finite numbers".into()))?;
                    if w.points.iter().any(|(p, _)| *p == id) {
                        return Err(bad(line, format!("point {id} is defined twice")));
                    }
                    w.points
                        .push((id, DVec3::new(coords[0], coords[1], coords[2])));
                }
                Some(false) => {
                    let [id, a, b] = fields.as_slice() else {
                        return Err(bad(
                            line,
                            format!("expected `ID P Q`, found '{}'", raw.trim()),
                        ));
                    };
                    let parsed = [id, a, b].map(|v| point_id(v));
                    let [Some(id), Some(a), Some(b)] = parsed else {
                        return Err(bad(line, "edge ids and point ids must be integers".into()));
                    };
                    for p in [a, b] {
                        if !w.points.iter().any(|(q, _)| *q == p) {
                            return Err(bad(
                                line,
                                format!("edge {id} uses point {p}, which is not defined above"),
                            ));
                        }
                    }
                    w.edges.push((id, a, b));
                }
            },
        }
    }
    if w.points.is_empty() {
        return Err(Error::file(source, "the file lists no points"));
    }
    Ok(w)
}

/// An id written `7` or `P7`.
fn point_id(text: &str) -> Option<u32> {
    text.trim_start_matches(['P', 'p']).parse().ok()
}

/// Projects every point: (id, picture-plane coordinates), in file order. A conical projection
/// refuses points that are not in front of the eye.
pub fn project(w: &Wireframe, kind: &ProjectionKind) -> Result<Vec<(u32, DVec2)>> {
    // Lecture coordinates (z away from the eye) are raio's world with z turned around.
    let world = |p: DVec3| DVec3::new(p.x, p.y, -p.z);
    let centroid = w.points.iter().map(|(_, p)| world(*p)).sum::<DVec3>() / w.points.len() as f64;
    let (world_from_camera, plane_distance) = match kind.preset_direction() {
        None => (Mat4::IDENTITY, 0.0),
        Some((toward_eye, up)) => {
            let distance = centroid.length().max(1.0) as f32;
            let target = centroid.as_vec3();
            (
                look_at(target + toward_eye * distance, target, up),
                distance,
            )
        }
    };
    let projection = kind.projection(2.0, plane_distance);
    let clip_from_camera = projection.clip_from_camera(1.0, 1e-3, None);
    let clip_from_world =
        Camera::from_matrices(world_from_camera, clip_from_camera, 1, 1).clip_from_world_f64();
    let half = projection.picture_half_extent(1.0).as_dvec2();
    w.points
        .iter()
        .map(|&(id, p)| {
            let clip: DVec4 = clip_from_world * world(p).extend(1.0);
            if kind.is_conical() && clip.w <= 0.0 {
                return Err(Error::invalid(format!(
                    "point {id} ({}, {}, {}) is not in front of the eye: a perspective cannot project it",
                    p.x, p.y, p.z
                )));
            }
            Ok((id, DVec2::new(clip.x / clip.w, clip.y / clip.w) * half))
        })
        .collect()
}

/// A number with at most `decimals` decimals, trailing zeros dropped (20, 6.67, 11.43).
fn number(v: f64, decimals: usize) -> String {
    let text = format!("{v:.decimals$}");
    let text = if text.contains('.') {
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        text
    };
    if text == "-0" { "0".to_string() } else { text }
}

/// The projected points as CSV: a header `id,x,y`, then one row per point.
pub fn csv(projected: &[(u32, DVec2)], decimals: usize) -> String {
    let mut out = String::from("id,x,y\n");
    for (id, p) in projected {
        let _ = writeln!(
            out,
            "{id},{},{}",
            number(p.x, decimals),
            number(p.y, decimals)
        );
    }
    out
}

/// The projected wireframe as an SVG drawing: edges as lines, points as dots with their ids,
/// +y up as in the lecture's figures.
pub fn svg(w: &Wireframe, projected: &[(u32, DVec2)], title: &str) -> String {
    let (min, max) = projected.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), (_, p)| (lo.min(*p), hi.max(*p)),
    );
    let extent = (max - min).max_element().max(1e-9);
    let size = 480.0;
    let margin = 40.0;
    let scale = size / extent;
    let to_svg = |p: DVec2| {
        DVec2::new(
            margin + (p.x - min.x) * scale,
            margin + (max.y - p.y) * scale,
        )
    };
    let width = (max.x - min.x) * scale + 2.0 * margin;
    let height = (max.y - min.y) * scale + 2.0 * margin;
    let at = |id: u32| {
        projected
            .iter()
            .find(|(p, _)| *p == id)
            .map(|(_, q)| to_svg(*q))
    };
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" viewBox="0 0 {width:.2} {height:.2}">"#
    );
    let _ = writeln!(out, "  <title>{}</title>", escape(title));
    let _ = writeln!(out, r#"  <rect width="100%" height="100%" fill="white"/>"#);
    let _ = writeln!(
        out,
        r#"  <g stroke="black" stroke-width="2" stroke-linecap="round">"#
    );
    for &(id, a, b) in &w.edges {
        if let (Some(p), Some(q)) = (at(a), at(b)) {
            let _ = writeln!(
                out,
                r#"    <line x1="{:.2}" y1="{:.2}" x2="{:.2}" y2="{:.2}"><title>edge {id}</title></line>"#,
                p.x, p.y, q.x, q.y
            );
        }
    }
    let _ = writeln!(out, "  </g>");
    let _ = writeln!(out, r#"  <g font-family="sans-serif" font-size="14">"#);
    for (id, p) in projected {
        let q = to_svg(*p);
        let _ = writeln!(
            out,
            r#"    <circle cx="{:.2}" cy="{:.2}" r="4" fill="crimson"/><text x="{:.2}" y="{:.2}">P{id}</text>"#,
            q.x,
            q.y,
            q.x + 6.0,
            q.y - 6.0
        );
    }
    let _ = writeln!(out, "  </g>\n</svg>");
    out
}

/// `text` with the XML special characters escaped.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

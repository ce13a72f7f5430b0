//! Triangles from a primitive's index list in each of glTF's triangle modes (TRIANGLES,
//! TRIANGLE_STRIP, TRIANGLE_FAN), in the order that keeps counter-clockwise the front.

use gltf::json::mesh::Mode;

/// Triangles of a TRIANGLES, TRIANGLE_STRIP or TRIANGLE_FAN index list, in glTF's vertex order
/// (counter-clockwise is the front); `None` for the point and line modes.
pub fn assemble(mode: Mode, indices: &[u32]) -> Option<Vec<[u32; 3]>> {
    let triangles = match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .filter_map(|c| match *c {
                [a, b, c] => Some([a, b, c]),
                _ => None,
            })
            .collect(),
        // p_i = (v_i, v_{i+1+i%2}, v_{i+2-i%2})
        Mode::TriangleStrip => indices
            .windows(3)
            .enumerate()
            .filter_map(|(i, w)| match *w {
                [a, b, c] if i % 2 == 0 => Some([a, b, c]),
                [a, b, c] => Some([a, c, b]),
                _ => None,
            })
            .collect(),
        // p_i = (v_{i+1}, v_{i+2}, v_0)
        Mode::TriangleFan => match indices.split_first() {
            Some((&first, rest)) => rest
                .windows(2)
                .filter_map(|w| match *w {
                    [a, b] => Some([a, b, first]),
                    _ => None,
                })
                .collect(),
            None => Vec::new(),
        },
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => return None,
    };
    Some(triangles)
}

/// The mode's name in the glTF specification.
pub fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strips_and_fans_keep_winding() {
        assert_eq!(
            assemble(Mode::TriangleStrip, &[0, 1, 2, 3]).unwrap(),
            vec![[0, 1, 2], [1, 3, 2]]
        );
        assert_eq!(
            assemble(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap(),
            vec![[1, 2, 0], [2, 3, 0]]
        );
        assert_eq!(
            assemble(Mode::Triangles, &[0, 1, 2, 3]).unwrap(),
            vec![[0, 1, 2]]
        );
        assert!(assemble(Mode::TriangleFan, &[]).unwrap().is_empty());
        assert!(assemble(Mode::Lines, &[0, 1]).is_none());
    }
}

//! Finding, in camera rays given row by row (an image's raster order), square bundles of
//! 4 × 4 neighbouring pixels to trace one packet each: a bundle spans a quarter of the
//! directions that sixteen pixels of one row span, so its packet enters fewer boxes and keeps
//! its lanes busy.
//!
//! The row length is read off the stream itself: along a row consecutive directions are a
//! pixel apart, and where a row ends and the next begins they jump back across the image. A
//! sample of rays then checks that the ray one row length on lies a pixel below; where any
//! check fails, the stream is left in its order.

use glam::Vec3;

use crate::geometry::ray::Ray;

/// Rays per bundle: one packet.
pub const BUNDLE: usize = super::packet::PACKET;

/// Rows (and columns) of a bundle.
const SIDE: usize = 4;

/// A step between consecutive directions of this many pixel steps ends a row.
const ROW_JUMP: f32 = 8.0;

/// Rays checked for a neighbour one row on, spread over the stream.
const CHECKS: usize = 64;

/// A stream of rays laid out as a raster's rows: a partial row of `start` rays, then rows of
/// `width` rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rows {
    /// Where the first whole row starts.
    pub start: usize,
    /// Rays per row.
    pub width: usize,
}

impl Rows {
    /// The rows of `rays`, when they are a raster's: one origin and a row length that a sample
    /// of rays confirms, and at least one band of four whole rows.
    pub fn of(rays: &[Ray]) -> Option<Rows> {
        let rows = raster_rows(rays)?;
        (rows.bands(rays.len()) > 0).then_some(rows)
    }

    /// Whole bands of four rows in a stream of `len` rays.
    pub fn bands(self, len: usize) -> usize {
        (len - self.start) / (self.width * SIDE)
    }

    /// The rays of band `band`, from its first ray on.
    pub fn band(self, band: usize) -> std::ops::Range<usize> {
        let top = self.start + band * SIDE * self.width;
        top..top + SIDE * self.width
    }

    /// Bundles across a row: 4 × 4 pixels each; where the row length is not a multiple of four
    /// the last columns are left out (see [`Rows::left_out`]).
    pub fn bundles_per_band(self) -> usize {
        self.width / SIDE
    }

    /// The stream indices of bundle `bundle` of band `band`, row by row.
    pub fn bundle(self, band: usize, bundle: usize) -> [usize; BUNDLE] {
        let top = self.band(band).start + bundle * SIDE;
        std::array::from_fn(|k| top + (k / SIDE) * self.width + k % SIDE)
    }

    /// The rays of band `band` in no bundle: its rows' last columns, when the row length is not
    /// a multiple of four.
    pub fn left_out(self, band: usize) -> impl Iterator<Item = std::ops::Range<usize>> {
        let top = self.band(band).start;
        let (width, covered) = (self.width, self.bundles_per_band() * SIDE);
        (0..SIDE)
            .map(move |row| top + row * width + covered..top + (row + 1) * width)
            .filter(|r| !r.is_empty())
    }
}

/// Where the first whole row of `rays` starts and how long rows are, when `rays` are a
/// raster's rows: consecutive directions a pixel apart along a row, a jump where a row ends,
/// and (on a sample) the ray one row on a pixel away, all of these with the first ray's origin.
fn raster_rows(rays: &[Ray]) -> Option<Rows> {
    let first = rays.first()?;
    if rays.len() < 2 * SIDE * SIDE {
        return None;
    }
    // One origin, on the rays looked at here (a pass over every ray cost 2.5 % of a trace's
    // instructions; each packet checks its own rays anyway).
    let same_origin = |i: usize| rays[i].origin == first.origin;
    let unit = |i: usize| rays[i].dir.normalize_or_zero();
    let gap = |i: usize, j: usize| unit(i).distance(unit(j));
    // A pixel's step: of three consecutive steps at most one is a row's end.
    let pixel = (0..3).map(|i| gap(i, i + 1)).fold(f32::INFINITY, f32::min);
    if !(pixel > 0.0 && pixel.is_finite()) {
        return None;
    }
    // A row ends where the step between two unit directions jumps back across the image
    // (compared squared).
    let jump_squared = (ROW_JUMP * pixel).powi(2);
    let ends_row = |before: Vec3, here: Vec3| here.distance_squared(before) > jump_squared;
    // The first two row ends, each direction normalised once; the scan stops at another origin.
    let mut previous = unit(0);
    let mut ends = (1..rays.len())
        .take_while(|&i| same_origin(i))
        .filter(|&i| {
            let here = unit(i);
            let jump = ends_row(previous, here);
            previous = here;
            jump
        });
    let start = ends.next()?;
    let width = ends.next()? - start;
    let rows = (rays.len() - start) / width;
    if width < SIDE || rows < 2 {
        return None;
    }
    // Every sampled row ends where the row length says, and every sampled ray has a
    // neighbour about a pixel away one row on.
    let close = |d: f32| d > 0.25 * pixel && d < 4.0 * pixel;
    let sampled_end = |k: usize| start + (1 + k * (rows - 1) / CHECKS) * width;
    let sampled_ray = |k: usize| start + k * (rays.len() - start - width) / CHECKS;
    let confirmed = (0..CHECKS).all(|k| {
        let end = sampled_end(k);
        let ray = sampled_ray(k);
        (end >= rays.len() || ends_row(unit(end - 1), unit(end)))
            && same_origin(ray)
            && same_origin(ray + width)
            && close(gap(ray, ray + width))
    });
    confirmed.then_some(Rows { start, width })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// How far apart two rays look: the distance of their unit directions.
    fn apart(a: &Ray, b: &Ray) -> f32 {
        a.dir.normalize().distance(b.dir.normalize())
    }

    /// The camera rays of a `width` × `height` raster, row by row, through a pinhole looking
    /// down a tilted axis.
    fn raster(width: usize, height: usize) -> Vec<Ray> {
        let tilt = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.3, 0.5, 0.2);
        (0..width * height)
            .map(|k| {
                let (x, y) = ((k % width) as f32, (k / width) as f32);
                let on_plane = Vec3::new(
                    (x - width as f32 / 2.0) * 1e-3,
                    (height as f32 / 2.0 - y) * 1e-3,
                    -1.0,
                );
                Ray::new(Vec3::new(1.0, 2.0, 3.0), tilt * on_plane)
            })
            .collect()
    }

    #[test]
    fn rows_become_four_by_four_bundles() {
        let width = 64;
        // Start mid-row, as a chunk of a longer stream does: 10 rays of a row, then 8 whole
        // rows and 5 rays of a ninth.
        let mut rays = raster(width, 10);
        rays.drain(..width - 10);
        rays.truncate(10 + 8 * width + 5);
        let rows = Rows::of(&rays).unwrap();
        assert_eq!(rows, Rows { start: 10, width });
        assert_eq!(rows.bands(rays.len()), 2);
        let mut all: Vec<usize> = (0..10).collect();
        let pixel = apart(&rays[10], &rays[11]);
        for band in 0..2 {
            assert_eq!(rows.left_out(band).count(), 0);
            for b in 0..rows.bundles_per_band() {
                let bundle = rows.bundle(band, b);
                let xs: Vec<usize> = bundle.iter().map(|&i| (i - 10) % width).collect();
                let ys: Vec<usize> = bundle.iter().map(|&i| (i - 10) / width).collect();
                let span = |v: &[usize]| v.iter().max().unwrap() - v.iter().min().unwrap();
                assert_eq!((span(&xs), span(&ys)), (3, 3), "bundle {bundle:?}");
                // At most 3√2 pixels apart, where sixteen rays of a row span fifteen.
                for &i in &bundle {
                    for &j in &bundle {
                        let d = apart(&rays[i], &rays[j]);
                        assert!(d < 4.5 * pixel, "{d} against a pixel of {pixel}");
                    }
                }
                all.extend_from_slice(&bundle);
            }
        }
        all.extend(rows.band(1).end..rays.len());
        all.sort_unstable();
        assert_eq!(all, (0..rays.len()).collect::<Vec<_>>(), "each ray once");
    }

    #[test]
    fn a_row_length_not_a_multiple_of_four_leaves_the_last_columns_out() {
        let width = 66;
        let mut rays = raster(width, 5);
        rays.drain(..width - 1);
        let rows = Rows::of(&rays).unwrap();
        assert_eq!(rows, Rows { start: 1, width });
        assert_eq!(rows.bundles_per_band(), 16);
        assert_eq!(rows.bundle(0, 15)[15], 1 + 3 * width + 63);
        let left: Vec<_> = rows.left_out(0).collect();
        assert_eq!(left, [65..67, 131..133, 197..199, 263..265]);
    }

    #[test]
    fn streams_that_are_not_rows_are_left_alone() {
        let mut moved = raster(16, 6);
        moved[5].origin += Vec3::X;
        assert_eq!(Rows::of(&moved), None, "two origins");
        // Past the rows read for the row length, another origin is left to the packets.
        // (Ray 400 is neither a sampled ray nor one row on from one.)
        let mut late = raster(16, 40);
        late[400].origin += Vec3::X;
        assert_eq!(
            Rows::of(&late),
            Some(Rows {
                start: 16,
                width: 16
            })
        );
        // The same rays in a scrambled order: no row length holds.
        let mut scrambled = raster(16, 6);
        for i in 0..scrambled.len() {
            scrambled.swap(i, (i * 37 + 11) % 96);
        }
        assert_eq!(Rows::of(&scrambled), None, "scrambled");
        assert_eq!(
            Rows::of(&raster(16, 4)),
            None,
            "under four whole rows after the first"
        );
    }
}

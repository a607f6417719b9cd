//! The paper's 24-neighbourhood fork-pixel test (section 3.1).
//!
//! tau_mn is the sum over the 5 x 5 window centred on a boundary pixel of the binarised image in
//! the scale floor = `floor_value` (8 by default), tape = 0, so a full floor window sums to
//! 25 * 8 = 200. Pixels outside the image count as floor. With the paper's tau1 = 41 and
//! tau2 = 82: tau_mn > 82 (>= 11 floor pixels of 25) is a normal boundary pixel, 41..=82
//! (6..10 floor pixels: tape closing in from above or the side) a fork pixel. A straight edge
//! gives 15 floor pixels, a 1-px width step of a perspective-narrowed tape 13, a crossing two
//! rows above 9. Below tau1 the pixel lies inside a junction blob; it is treated as a fork
//! pixel too.

use super::binarize::Mask;

/// Classification of one boundary pixel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoundaryKind {
    Normal,
    Fork,
}

/// Window sum tau_mn at (x, y).
pub fn window_sum(mask: &Mask, x: isize, y: isize, floor_value: u32) -> u32 {
    let (w, h) = (mask.width as isize, mask.height as isize);
    let floor = if x >= 2 && y >= 2 && x + 2 < w && y + 2 < h {
        // Inside: five row slices of the 0/1 mask; floor is what is not tape.
        let (x, y, w) = (x as usize, y as usize, w as usize);
        let tape: u32 = (y - 2..=y + 2)
            .map(|yy| {
                let i = yy * w + x - 2;
                mask.data[i..i + 5]
                    .iter()
                    .map(|&p| (p != 0) as u32)
                    .sum::<u32>()
            })
            .sum();
        25 - tape
    } else {
        let mut floor = 0u32;
        for yy in y - 2..=y + 2 {
            for xx in x - 2..=x + 2 {
                let inside = xx >= 0 && yy >= 0 && xx < w && yy < h;
                floor += (!inside || mask.at(xx as usize, yy as usize) == 0) as u32;
            }
        }
        floor
    };
    floor * floor_value
}

/// Classify the boundary pixel at (x, y) with thresholds tau1 <= tau2.
pub fn classify(
    mask: &Mask,
    x: isize,
    y: isize,
    tau1: u32,
    tau2: u32,
    floor_value: u32,
) -> BoundaryKind {
    let _ = tau1; // below tau1 is inside a junction: also a fork (see module docs)
    if window_sum(mask, x, y, floor_value) > tau2 {
        BoundaryKind::Normal
    } else {
        BoundaryKind::Fork
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mask(rows: &[&str]) -> Mask {
        let width = rows[0].len();
        Mask {
            width,
            height: rows.len(),
            data: rows
                .iter()
                .flat_map(|r| r.bytes().map(|b| (b == b'#') as u8))
                .collect(),
            threshold: Some(100),
            faint: false,
        }
    }

    #[test]
    fn straight_edge_is_a_normal_boundary() {
        let m = mask(&[
            "..###...", "..###...", "..###...", "..###...", "..###...", "..###...",
        ]);
        // First floor pixel right of the tape: 10 tape + 15 floor -> 120 > 82.
        assert_eq!(window_sum(&m, 5, 3, 8), 120);
        assert_eq!(classify(&m, 5, 3, 41, 82, 8), BoundaryKind::Normal);
    }

    #[test]
    fn crossing_above_the_boundary_makes_a_fork_pixel() {
        let m = mask(&[
            "########", "########", "..###...", "..###...", "..###...", "..###...",
        ]);
        // Rows y-2, y-1 are the crossing: 10 + 6 tape -> 9 floor -> 72 in [41, 82].
        let s = window_sum(&m, 5, 2, 8);
        assert_eq!(s, 72);
        assert_eq!(classify(&m, 5, 2, 41, 82, 8), BoundaryKind::Fork);
    }

    #[test]
    fn one_pixel_width_step_is_not_a_fork() {
        // The tape narrows by one pixel going up (perspective): 13 floor pixels -> normal.
        let m = mask(&[
            "...##...", "...##...", "...##...", "..###...", "..###...", "..###...",
        ]);
        assert_eq!(classify(&m, 2, 2, 41, 82, 8), BoundaryKind::Normal);
    }

    #[test]
    fn the_window_sum_equals_its_definition_everywhere_and_at_the_borders() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        for _ in 0..20 {
            let (w, h) = (rng.random_range(1..20), rng.random_range(1..12));
            let data = (0..w * h).map(|_| rng.random_bool(0.4) as u8).collect();
            let m = Mask {
                width: w,
                height: h,
                data,
                threshold: Some(100),
                faint: false,
            };
            for y in -3..h as isize + 3 {
                for x in -3..w as isize + 3 {
                    // Pixels outside the image count as floor.
                    let floor = (-2..=2)
                        .flat_map(|dy| (-2..=2).map(move |dx| (x + dx, y + dy)))
                        .filter(|&(xx, yy)| {
                            xx < 0
                                || yy < 0
                                || xx >= w as isize
                                || yy >= h as isize
                                || m.at(xx as usize, yy as usize) == 0
                        })
                        .count() as u32;
                    assert_eq!(window_sum(&m, x, y, 8), floor * 8, "({x}, {y}) in {w}x{h}");
                }
            }
        }
    }
}

//! Glare: a lamp's reflection on the floor adds light to floor and tape alike. Divided by
//! the floor level around it ([`super::flatten`]), a glare spot reads far above the floor,
//! and tape under it, lifted by the same light, reads as floor: on a dark floor the tape
//! then vanishes from the mask where it runs through the spot, or keeps a fraction of its
//! contrast. [`Lift`] takes the added light off around the blocks that [`super::flatten`]
//! found glaring, before the frame is flattened and before its contrast is measured.
//!
//! The light added at a pixel is its row's upper envelope there (`envelope`: the level
//! the floor has around it, bridging tape narrower than 2 `REACH` px) above `LIFT_ABOVE`
//! times the floor level around the spot and twice the frame's noise (the envelope of a
//! noisy or textured floor is above its level without any glare). Floor under the spot then
//! reads `LIFT_ABOVE` times its level, tape its own depth below that.

/// Half-window of the row envelope ([`envelope`]), px at a 128 px wide frame: tape up to
/// twice as wide is bridged.
const REACH: usize = 8;

/// Light above this multiple of the floor level around the spot (and the noise allowance)
/// is glare: 1.05 of 0.95-1.3 on mixed training draws 1-8 (docs/vision.md, "Glare on a
/// dark floor: the spot's light taken off").
const LIFT_ABOVE: f32 = 1.05;

/// The noise allowance, times the frame's noise (std): the envelope of a noisy floor is
/// about twice its noise above its level.
const NOISE_ALLOWANCE: f32 = 2.0;

/// A rectangle of a frame or of its block grid: columns `.0.0..0.1`, rows `.1.0..1.1`.
pub type Zone = ((usize, usize), (usize, usize));

/// What [`Lift::measure`] takes from a frame besides its grey levels.
#[derive(Debug, Clone, Copy)]
pub struct Around {
    /// First and last column of the camera's image (the rest is padding).
    pub content: (usize, usize),
    /// The frame's sensor noise, grey levels (std).
    pub noise: f64,
}

/// The light a glare spot added to a frame, grey levels, over a rectangle of it.
#[derive(Debug, Clone, PartialEq)]
pub struct Lift {
    /// The rectangle of the frame, px.
    pub zone: Zone,
    /// Row-major over the rectangle.
    pub excess: Vec<u8>,
}

impl Lift {
    /// The light added over `zone` (columns, rows: the glaring blocks and those beside them)
    /// of `grey` (`width` px wide), above `LIFT_ABOVE` times `floor` (the floor level around
    /// the spot) and the noise allowance of `around`; None where there is none.
    pub fn measure(
        grey: &[u8],
        width: usize,
        zone: Zone,
        floor: f32,
        around: Around,
    ) -> Option<Self> {
        let (lo, hi) = around.content;
        let (x0, x1) = (zone.0.0.max(lo), zone.0.1.min(hi + 1));
        let (y0, y1) = zone.1;
        if x1 <= x0 || y1 <= y0 {
            return None;
        }
        let reach = (REACH * width).div_ceil(128).max(1);
        let allowance = NOISE_ALLOWANCE * around.noise as f32;
        let mut excess = vec![0u8; (x1 - x0) * (y1 - y0)];
        let mut any = false;
        let mut top = Vec::new();
        for (y, out) in (y0..y1).zip(excess.chunks_mut(x1 - x0)) {
            let row = &grey[y * width..(y + 1) * width];
            envelope(row, (lo, hi), (x0, x1), reach, &mut top);
            for (e, &c) in out.iter_mut().zip(&top) {
                let lift = c as f32 - LIFT_ABOVE * floor - allowance;
                if lift >= 1.0 {
                    *e = lift.round().min(255.0) as u8;
                    any = true;
                }
            }
        }
        any.then_some(Self {
            zone: ((x0, x1), (y0, y1)),
            excess,
        })
    }

    /// Take the light off `grey` (`width` px wide).
    pub fn apply(&self, grey: &mut [u8], width: usize) {
        let ((x0, x1), (y0, y1)) = self.zone;
        for (y, ex) in (y0..y1).zip(self.excess.chunks(x1 - x0)) {
            let row = &mut grey[y * width + x0..y * width + x1];
            for (g, &e) in row.iter_mut().zip(ex) {
                *g = g.saturating_sub(e);
            }
        }
    }
}

/// The upper envelope of `row` over columns `x.0..x.1` into `out`, within the columns
/// `content` (inclusive): the level the floor has at each column, bridging a valley
/// narrower than `2 reach` px (tape). On a slope the mean of two levels `d` px either side
/// of a column is the slope's level there, so the brightest such mean (`d` = 1..=`reach`)
/// bridges tape whichever way the light falls; but on the convex flank of a spot it
/// overshoots the floor's own level. The grey closing (the darkest, within `reach`, of the
/// brightest levels within `reach`) is a column's own level wherever the row rises or falls
/// steadily, and fills a valley only to its lower rim. The envelope is the mean of pairs,
/// but no more above the closing than the closing is above the column's level: the floor's
/// own level on a flank, its rims' level over tape.
fn envelope(
    row: &[u8],
    content: (usize, usize),
    x: (usize, usize),
    reach: usize,
    out: &mut Vec<u8>,
) {
    let (lo, hi) = content;
    let (d0, d1) = (x.0.saturating_sub(reach).max(lo), (x.1 + reach).min(hi + 1));
    let window = |c: usize, from: usize, to: usize| {
        (c.saturating_sub(reach).max(from), (c + reach + 1).min(to))
    };
    let dilated: Vec<u8> = (d0..d1)
        .map(|c| {
            let (a, b) = window(c, lo, hi + 1);
            row[a..b].iter().copied().max().unwrap_or(0)
        })
        .collect();
    out.clear();
    out.extend((x.0..x.1).map(|c| {
        let (a, b) = window(c, d0, d1);
        let closed = dilated[a - d0..b - d0].iter().copied().min().unwrap_or(0) as u16;
        let reach = reach.min(c - lo).min(hi - c);
        let pairs = (1..=reach)
            .fold(row[c] as u16 * 2, |m, d| {
                m.max(row[c - d] as u16 + row[c + d] as u16)
            })
            .div_ceil(2);
        pairs.min(2 * closed - (row[c] as u16).min(closed)).min(255) as u8
    }));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_bridges_a_narrow_valley_on_a_slope() {
        let mut row: Vec<u8> = (0..40).map(|x| 40 + 3 * x as u8).collect();
        for v in &mut row[18..22] {
            *v = 20;
        }
        let mut out = Vec::new();
        envelope(&row, (0, 39), (0, 40), 4, &mut out);
        assert_eq!(out.len(), 40);
        for (x, &v) in out.iter().enumerate() {
            assert_eq!(v, 40 + 3 * x as u8, "column {x}");
        }
    }

    #[test]
    fn glare_over_a_dark_floor_is_taken_off_and_the_tape_under_it_stays_a_dip() {
        // A dark floor (40) with tape (15) in columns 30..34, and a glare spot adding up to
        // 150 around column 32.
        let (w, h) = (64, 12);
        let glare = |x: usize| 150.0 * (-((x as f32 - 32.0) / 6.0).powi(2) / 2.0).exp();
        let mut grey = vec![0u8; w * h];
        for y in 0..h {
            for x in 0..w {
                let base = if (30..34).contains(&x) { 15.0 } else { 40.0 };
                grey[y * w + x] = (base + glare(x)).min(255.0) as u8;
            }
        }
        let around = Around {
            content: (0, w - 1),
            noise: 0.0,
        };
        let lift = Lift::measure(&grey, w, ((0, w), (0, h)), 40.0, around).unwrap();
        lift.apply(&mut grey, w);
        // Floor reads no more than LIFT_ABOVE times its level (42). Tape stays a dip of 7
        // to 11 of its 25 levels: the envelope over it bridges its rims, under the top of
        // the spot (the narrow spot's top falls 15 levels over the 3 px to a rim).
        for x in 0..w {
            let g = grey[5 * w + x] as f32;
            if (30..34).contains(&x) {
                assert!((15.0..=36.0).contains(&g), "tape column {x}: {g}");
            } else {
                assert!((40.0..=43.0).contains(&g), "floor column {x}: {g}");
            }
        }
    }

    #[test]
    fn a_bare_floor_without_glare_is_left_alone() {
        let (w, h) = (32, 4);
        let grey: Vec<u8> = (0..w * h).map(|i| 60 + (i * 7 % 9) as u8).collect();
        let around = Around {
            content: (0, w - 1),
            noise: 3.0,
        };
        assert_eq!(
            Lift::measure(&grey, w, ((0, w), (0, h)), 66.0, around),
            None
        );
    }
}

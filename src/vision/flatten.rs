//! Lighting flattening: the grey image divided by a background estimate, so that the floor
//! reads about 230 whatever the lighting. The background is the 90th percentile of each
//! 16 x 12 px block, bilinearly interpolated between block centres: the floor is the majority
//! of every block because the tape is narrower than a block; a block inside a wider band and
//! a block under a glare spot take the floor level around them. This removes lighting
//! gradients and brightness changes before [`super::binarize`] cuts tape from floor. A glare
//! spot adds light rather than scaling it: where one is found, its light is taken off first
//! ([`super::glare`]) and the blocks measured again.

use super::glare::{Around, Lift, Zone};
use multiversion::multiversion;

/// Add `px` to four interleaved histograms (pixel k to histogram k mod 4).
#[inline]
pub(super) fn count4<T: Copy + std::ops::AddAssign + From<u8>>(px: &[u8], h: &mut [[T; 256]; 4]) {
    let mut quads = px.chunks_exact(4);
    for q in &mut quads {
        for k in 0..4 {
            h[k][q[k] as usize] += T::from(1);
        }
    }
    for &g in quads.remainder() {
        h[0][g as usize] += T::from(1);
    }
}

/// A block's background below this fraction of its neighbourhood's floor level is tape (see
/// [`fill_bands`]).
const BAND_RATIO: f32 = 0.5;

/// [`BAND_RATIO`] on a frame smoothed against its noise ([`super::noise`]): there the noise
/// left after smoothing and the floor's texture lift a block's top-10 % level, and a block
/// inside wide tape on a dark textured floor reads 0.5-0.7 of the floor around it.
const BAND_RATIO_SMOOTHED: f32 = 0.7;

/// A block's background above this multiple of the median of its neighbours' is a glare
/// spot's (see [`cap_glare`]).
const GLARE_RATIO: f32 = 1.3;

/// The rank in its 3 x 3 neighbourhood (itself included) of the level a band block takes:
/// the third brightest, so that a glare spot over one or two blocks is not the floor's level
/// (see [`fill_bands`]).
const FLOOR_RANK: usize = 3;

/// Block size of the background estimate, px.
const BLOCK: (usize, usize) = (16, 12);

/// Flatten the lighting of `grey` in place (see the module docs); `smoothed`: the frame was
/// smoothed against its noise ([`BAND_RATIO_SMOOTHED`]). With `around`, the light of a glare
/// spot is taken off first around the blocks `cap_glare` capped ([`Lift`]), and returned
/// for the caller's unflattened copy of the frame.
pub fn flatten(
    grey: &mut [u8],
    width: usize,
    height: usize,
    smoothed: bool,
    around: Option<Around>,
) -> Option<Lift> {
    let blocks = (width.div_ceil(BLOCK.0), height.div_ceil(BLOCK.1));
    let mut bg = block_backgrounds(grey, width, height, blocks);
    let uncapped = cap_glare(&mut bg, blocks);
    let lift = around.zip(uncapped).and_then(|(around, uncapped)| {
        let (zone, floor) = glare_zone(&uncapped, &bg, blocks, (width, height))?;
        let lift = Lift::measure(grey, width, zone, floor, around)?;
        lift.apply(grey, width);
        Some(lift)
    });
    if lift.is_some() {
        // The blocks' levels of the frame without the glare's light.
        bg = block_backgrounds(grey, width, height, blocks);
        cap_glare(&mut bg, blocks);
    }
    let band_ratio = if smoothed {
        BAND_RATIO_SMOOTHED
    } else {
        BAND_RATIO
    };
    fill_bands(&mut bg, blocks, band_ratio);
    for b in bg.iter_mut() {
        *b = 230.0 / *b;
    }
    apply_interpolated_gains(grey, width, height, &bg, blocks);
    lift
}

/// The rectangle (columns, rows, px) of a glare spot and its halo, and the floor level
/// there; None without one. The spot is the blocks [`cap_glare`] lowered (`uncapped` above
/// `capped`) that are brighter than `GLARE_RATIO` times the floor level around them (a
/// floor block beside wide tape is lowered too, but no brighter than the floor), and its
/// halo the blocks beside them. The floor level is the upper quartile of the levels of the
/// blocks around the rectangle (of all other blocks where it borders the whole frame; the
/// blocks around a floor block lowered beside tape are tape and floor). A floor level
/// below `BAND_RATIO` of the frame's (the upper quartile of all its blocks) is tape's: a
/// brighter patch inside wide tape is no glare.
fn glare_zone(
    uncapped: &[f32],
    capped: &[f32],
    blocks: (usize, usize),
    (width, height): (usize, usize),
) -> Option<(Zone, f32)> {
    let lowered: Vec<usize> = (0..uncapped.len())
        .filter(|&i| uncapped[i] > capped[i])
        .collect();
    let rect = halo(&lowered, blocks)?;
    let floor = floor_around(uncapped, blocks, rect)?;
    let spot: Vec<usize> = lowered
        .into_iter()
        .filter(|&i| uncapped[i] > GLARE_RATIO * floor)
        .collect();
    let rect = halo(&spot, blocks)?;
    let floor = floor_around(uncapped, blocks, rect)?;
    // Around a brighter patch inside wide tape, the blocks are tape: no floor to lift to.
    let frame = upper_quartile(uncapped.to_vec())?;
    if floor < BAND_RATIO * frame {
        return None;
    }
    let ((x0, x1), (y0, y1)) = rect;
    let px = (x0 * BLOCK.0, (x1 * BLOCK.0).min(width));
    let py = (y0 * BLOCK.1, (y1 * BLOCK.1).min(height));
    Some(((px, py), floor))
}

/// The blocks (columns `x.0..x.1`, rows `y.0..y.1`) of the rectangle around the blocks
/// `spot` of a `(bw, bh)` grid and one block beside them; None for no block.
fn halo(spot: &[usize], (bw, bh): (usize, usize)) -> Option<Zone> {
    let (mut x, mut y) = ((usize::MAX, 0), (usize::MAX, 0));
    for &i in spot {
        let (bx, by) = (i % bw, i / bw);
        x = (x.0.min(bx.saturating_sub(1)), x.1.max((bx + 2).min(bw)));
        y = (y.0.min(by.saturating_sub(1)), y.1.max((by + 2).min(bh)));
    }
    (x.0 < x.1).then_some((x, y))
}

/// The upper quartile of the levels `bg` of the blocks just around the blocks `rect` (of
/// all blocks outside it where none is just around it); None where none is outside.
fn floor_around(bg: &[f32], (bw, bh): (usize, usize), ((x0, x1), (y0, y1)): Zone) -> Option<f32> {
    let inside = |bx: usize, by: usize| (x0..x1).contains(&bx) && (y0..y1).contains(&by);
    let near = |bx: usize, by: usize| bx + 1 >= x0 && bx <= x1 && by + 1 >= y0 && by <= y1;
    let level = |ring: bool| {
        let v: Vec<f32> = (0..bw * bh)
            .filter(|&i| !inside(i % bw, i / bw) && (!ring || near(i % bw, i / bw)))
            .map(|i| bg[i])
            .collect();
        upper_quartile(v)
    };
    level(true).or_else(|| level(false))
}

/// The upper quartile of `v`; None for none.
fn upper_quartile(mut v: Vec<f32>) -> Option<f32> {
    v.sort_by(f32::total_cmp);
    v.get(v.len() * 3 / 4).copied()
}

/// The background of each `BLOCK` of `grey`: its top-10 % grey level (at least 8), row-major
/// over the `(bw, bh)` blocks.
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
fn block_backgrounds(
    grey: &[u8],
    width: usize,
    height: usize,
    (bw, bh): (usize, usize),
) -> Vec<f32> {
    let mut bg = vec![0f32; bw * bh];
    // Four interleaved histograms: consecutive pixels of one grey level (most of a flat
    // floor) would otherwise serialise on one counter's load-increment-store.
    let mut hist = [[0u16; 256]; 4];
    for by in 0..bh {
        for bx in 0..bw {
            let (x0, y0) = (bx * BLOCK.0, by * BLOCK.1);
            let (x1, y1) = ((x0 + BLOCK.0).min(width), (y0 + BLOCK.1).min(height));
            // The block's darkest and brightest levels: the walk starts at the brightest
            // and only the levels between them are cleared for the next block.
            let (mut darkest, mut brightest) = (255u8, 0u8);
            for y in y0..y1 {
                let row = &grey[y * width + x0..y * width + x1];
                count4(row, &mut hist);
                darkest = row.iter().fold(darkest, |m, &g| m.min(g));
                brightest = row.iter().fold(brightest, |m, &g| m.max(g));
            }
            let n = ((x1 - x0) * (y1 - y0)) as u32;
            let mut need = n / 10; // top 10 %
            let mut level = brightest as usize;
            while level > 0 {
                let h = hist.iter().map(|h| h[level] as u32).sum::<u32>();
                if h > need {
                    break;
                }
                need -= h;
                level -= 1;
            }
            for h in hist.iter_mut() {
                h[darkest as usize..=brightest as usize].fill(0);
            }
            bg[by * bw + bx] = (level as f32).max(8.0);
        }
    }
    bg
}

/// Call `f(i, level, around)` for each block `i` of the `(bw, bh)` grid `bg` (row-major): its
/// background `level` and the backgrounds of the blocks around it (itself included when
/// `centre`), in the 3 x 3 neighbourhood the grid has there, for `f` to reorder.
fn each_neighbourhood(
    bg: &[f32],
    (bw, bh): (usize, usize),
    centre: bool,
    mut f: impl FnMut(usize, f32, &mut [f32]),
) {
    for by in 0..bh {
        for bx in 0..bw {
            let (mut around, mut n) = ([0f32; 9], 0);
            for ny in by.saturating_sub(1)..(by + 2).min(bh) {
                for nx in bx.saturating_sub(1)..(bx + 2).min(bw) {
                    if centre || (nx, ny) != (bx, by) {
                        around[n] = bg[ny * bw + nx];
                        n += 1;
                    }
                }
            }
            let i = by * bw + bx;
            f(i, bg[i], &mut around[..n]);
        }
    }
}

/// A glare spot (a lamp's reflection) is far brighter than the floor around it, and the
/// top-10 % level of a block it covers is the glare's: divided by it, the floor in that
/// block would read dark, and [`fill_bands`] would spread the glare's level to the blocks
/// around it, so that the whole floor near the spot read as dark as tape. Lighting varies
/// slowly from block to block: a block brighter than `GLARE_RATIO` times the median of its
/// neighbours takes that median (the glare then reads above 255, which is floor). Returns the
/// levels before, where a block was lowered.
fn cap_glare(bg: &mut [f32], blocks: (usize, usize)) -> Option<Vec<f32>> {
    let prev = bg.to_vec();
    let mut lowered = false;
    each_neighbourhood(&prev, blocks, false, |i, level, around| {
        // No brighter than GLARE_RATIO times the darkest neighbour (infinite where there is
        // none): not above the median's.
        let darkest = around.iter().fold(f32::INFINITY, |m, &v| m.min(v));
        if level <= GLARE_RATIO * darkest {
            return;
        }
        around.sort_by(f32::total_cmp);
        let median = around[around.len() / 2];
        if level > GLARE_RATIO * median {
            bg[i] = median;
            lowered = true;
        }
    });
    lowered.then_some(prev)
}

/// A block inside a band of tape wider than the block has tape as its top-10 % level, and
/// dividing by it would turn the inside of the band into floor. Lighting varies slowly from
/// block to block, tape against floor by 3x or more: a block darker than `ratio`
/// ([`BAND_RATIO`]) of the `FLOOR_RANK`-th brightest level of its neighbourhood takes that
/// level (the brightest alone would be a glare spot's, where [`cap_glare`] left one). Three
/// passes fill bands up to six blocks (96 px) across from their edges.
fn fill_bands(bg: &mut [f32], blocks: (usize, usize), ratio: f32) {
    for _ in 0..3 {
        let prev = bg.to_vec();
        each_neighbourhood(&prev, blocks, true, |i, level, around| {
            // Not darker than `ratio` of the brightest: not of any lower rank either.
            let brightest = around.iter().fold(0f32, |m, &v| m.max(v));
            if level >= ratio * brightest {
                return;
            }
            around.sort_by(|a, b| b.total_cmp(a));
            let floor = around[FLOOR_RANK.min(around.len()) - 1];
            if level < ratio * floor {
                bg[i] = floor;
            }
        });
    }
}

/// Multiply `grey` by the block gains `gain` (230 / background), bilinearly interpolated
/// between block centres; the column weights are shared by all rows, the row weights by all
/// columns. Integer walk: gains in 16.16 fixed point, column weights in 0..=256. The
/// columns between two block centres (and those beyond the outer centres) share their two
/// blocks: one run each, so the inner loops are over plain slices and vectorise.
#[multiversion(targets("x86_64+avx2", "x86_64+sse4.2"))]
fn apply_interpolated_gains(
    grey: &mut [u8],
    width: usize,
    height: usize,
    gain: &[f32],
    (bw, bh): (usize, usize),
) {
    // Each column's weight, and (first column, end, left block, right block) of each run.
    let mut weights = Vec::with_capacity(width);
    let mut runs: Vec<(usize, usize, usize, usize)> = Vec::with_capacity(bw + 1);
    for x in 0..width {
        let fx = ((x as f32 + 0.5) / BLOCK.0 as f32 - 0.5).clamp(0.0, (bw - 1) as f32);
        let (x0, x1) = (fx as usize, (fx as usize + 1).min(bw - 1));
        weights.push(((fx - x0 as f32) * 256.0) as i32);
        match runs.last_mut() {
            Some(r) if (r.2, r.3) == (x0, x1) => r.1 = x + 1,
            _ => runs.push((x, x + 1, x0, x1)),
        }
    }
    let (mut row_gain, mut gains) = (vec![0i32; bw], vec![0i32; width]);
    for y in 0..height {
        let fy = ((y as f32 + 0.5) / BLOCK.1 as f32 - 0.5).clamp(0.0, (bh - 1) as f32);
        let y0 = fy as usize;
        let (y1, ty) = ((y0 + 1).min(bh - 1), fy - y0 as f32);
        for (bx, g) in row_gain.iter_mut().enumerate() {
            *g = ((gain[y0 * bw + bx] * (1.0 - ty) + gain[y1 * bw + bx] * ty) * 65536.0) as i32;
        }
        for &(from, to, x0, x1) in &runs {
            let (a, b) = (row_gain[x0], row_gain[x1]);
            for (k, &tx) in gains[from..to].iter_mut().zip(&weights[from..to]) {
                *k = interpolate(a, b, tx);
            }
        }
        apply_gains(&mut grey[y * width..(y + 1) * width], &gains);
    }
}

/// The gain `tx` / 256 of the way from `a` to `b` (16.16 fixed point). Exact in i32: a gain
/// is at most 230 / 8 (a block's background is at least 8), 1.9e6 in 16.16, so the product
/// with a weight of at most 256 stays under 2^29.
#[inline(always)]
fn interpolate(a: i32, b: i32, tx: i32) -> i32 {
    a + (((b - a) * tx) >> 8)
}

/// Multiply each grey level by its 16.16 gain, (g k) >> 16 saturated at 255, in 16-bit lanes:
/// with k = 65536 hi + lo, (g k) >> 16 = g hi + (g lo) >> 16 exactly, and g hi <= 255 x 28
/// fits 16 bits; the second term is the high half of a 16 x 16-bit product, one
/// instruction for eight pixels even on baseline x86-64 (SSE2) and on NEON.
#[inline(always)]
fn apply_gains(row: &mut [u8], gains: &[i32]) {
    for (g, &k) in row.iter_mut().zip(gains) {
        let (hi, lo) = ((k >> 16) as u16, (k & 0xffff) as u32);
        let v = *g as u16 * hi + ((*g as u32 * lo) >> 16) as u16;
        *g = v.min(255) as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_16_bit_gain_walk_equals_64_bit_arithmetic_at_the_largest_gains() {
        // The largest gain is 230 / 8 in 16.16; the walk must agree with 64-bit arithmetic
        // there and between a largest and a smallest gain.
        let (hi, lo) = ((230.0f32 / 8.0 * 65536.0) as i32, 65536);
        for (a, b) in [(hi, hi), (hi, lo), (lo, hi)] {
            for tx in 0..=256 {
                let k = interpolate(a, b, tx);
                let wide = a as i64 + (((b as i64 - a as i64) * tx as i64) >> 8);
                assert_eq!(k as i64, wide);
                let mut row: Vec<u8> = (0..=255).collect();
                apply_gains(&mut row, &vec![k; 256]);
                for (g, &v) in row.iter().enumerate() {
                    assert_eq!(v as i64, ((g as i64 * wide) >> 16).min(255));
                }
            }
        }
    }
}

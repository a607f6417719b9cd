//! Unit tests of glare removal ([`super::glare`]) through the binarisation
//! ([`super::binarize`]): tape running through a glare spot on a dark floor.
use super::binarize::{Mask, binarize};
use super::glare::Around;
use crate::config::VisionConfig;

#[test]
fn tape_through_a_glare_spot_on_a_dark_floor_keeps_most_of_its_rows_once_the_glare_is_off() {
    // A dark floor (40) with a 6 px tape (15) running down through a lamp's reflection
    // (up to +150, centred on the tape). Divided by the floor level around
    // the spot, the tape under it read as bright as floor: with the spot's light taken
    // off first, it stays tape but on the rows through the spot's top, where the
    // envelope bridging it (its rims') is under the spot's peak by more than the depth.
    // (Where a spot is steeper across the tape than the tape's depth, the tape is no
    // dip in its row at all and is lost all the same.)
    let (w, h) = (128, 72);
    let frame = || -> Vec<u8> {
        (0..w * h)
            .map(|i| {
                let (x, y) = ((i % w) as f64, (i / w) as f64);
                let r2 = ((x - 63.0).powi(2) + (y - 36.0).powi(2)) / (2.0 * 10.0f64.powi(2));
                let base = if (60.0..66.0).contains(&x) {
                    15.0
                } else {
                    40.0
                };
                (base + 150.0 * (-r2).exp()).min(255.0) as u8
            })
            .collect()
    };
    let tape_rows = |m: &Mask| {
        (0..h)
            .filter(|&y| (61..65).all(|x| m.at(x, y) == 1))
            .count()
    };
    let around = Around {
        content: (0, w - 1),
        noise: 0.0,
    };
    // The frame binarised with the default vision, the glare taken off with `around`.
    let cut = |around: Option<Around>| {
        let mut m = Mask::default();
        let cfg = VisionConfig::default();
        let lift = binarize(&mut frame(), (w, h), &cfg, (false, around), &mut m);
        (m, lift)
    };
    let (m, lift) = cut(Some(around));
    assert!(lift.is_some());
    let with = tape_rows(&m);
    assert!(with >= 60, "{with} of {h} rows");
    let floor = (0..w * h).filter(|&i| !(58..68).contains(&(i % w)));
    assert!(floor.clone().all(|i| m.data[i] == 0));
    // Without it, the rows through the spot lose the tape.
    let (m, _) = cut(None);
    assert!(tape_rows(&m) <= 45, "{} of {h} rows", tape_rows(&m));
}

//! Tests of the realism generator ([`super`]): seeded draws, what each condition does to
//! a frame, and what a combination says it drew.
use super::*;
use rand::SeedableRng;
use rand::rngs::StdRng;

fn tape_frame() -> RgbImage {
    RgbImage::from_fn(128, 72, |x, _| {
        if (60..68).contains(&x) {
            Rgb([30, 30, 32])
        } else {
            Rgb([200, 196, 190])
        }
    })
}

#[test]
fn every_condition_is_seeded_and_keeps_the_tape_darker_than_the_floor() {
    for c in Condition::ALL {
        let a = apply(&tape_frame(), c, &mut StdRng::seed_from_u64(5));
        let b = apply(&tape_frame(), c, &mut StdRng::seed_from_u64(5));
        assert_eq!(a, b, "{}", c.name());
        assert_eq!(Condition::parse(c.name()), Some(c));
        // The tape (columns 60..68 of 128, centred) stays darker than the floor.
        let (w, h) = a.dimensions();
        let (mut tape, mut floor) = ((0.0, 0), (0.0, 0));
        for (x, _, p) in a.enumerate_pixels() {
            // The frame shows the render's centre columns at the scale of its height.
            let k = 72.0 / h as f64;
            let u = (x as f64 + 0.5) * k + (128.0 - w as f64 * k) / 2.0;
            let g = grey(p) as f64;
            if (61.0..67.0).contains(&u) {
                tape = (tape.0 + g, tape.1 + 1);
            } else if !(56.0..72.0).contains(&u) {
                floor = (floor.0 + g, floor.1 + 1);
            }
        }
        let (t, f) = (tape.0 / tape.1 as f64, floor.0 / floor.1 as f64);
        assert!(t < 0.8 * f, "{}: tape {t:.0} floor {f:.0}", c.name());
    }
}

#[test]
fn a_combination_says_what_it_drew_and_draws_as_apply_does() {
    for seed in 0..40 {
        let (img, drawn) = apply_traced(
            &tape_frame(),
            Condition::Mixed,
            &mut StdRng::seed_from_u64(seed),
        );
        let plain = apply(
            &tape_frame(),
            Condition::Mixed,
            &mut StdRng::seed_from_u64(seed),
        );
        assert_eq!(img, plain, "seed {seed}");
        assert!((3..=5).contains(&drawn.len()), "{drawn:?}");
        let singles = &Condition::ALL[Condition::SINGLE];
        assert!(drawn.iter().all(|c| singles.contains(c)), "{drawn:?}");
        let distinct: std::collections::HashSet<_> = drawn.iter().collect();
        assert_eq!(distinct.len(), drawn.len(), "{drawn:?}");
        assert!(
            drawn.windows(2).all(|w| w[0].stage() <= w[1].stage()),
            "{drawn:?}"
        );
        assert!(
            drawn.iter().filter(|c| c.stage() == 5).count() <= 1,
            "{drawn:?}"
        );
    }
    let (_, drawn) = apply_traced(
        &tape_frame(),
        Condition::DarkTexturedFloor,
        &mut StdRng::seed_from_u64(1),
    );
    assert_eq!(drawn, DARK_TEXTURED);
    let (_, drawn) = apply_traced(
        &tape_frame(),
        Condition::Glare,
        &mut StdRng::seed_from_u64(1),
    );
    assert_eq!(drawn, [Condition::Glare]);
}

#[test]
fn resolution_conditions_deliver_the_camera_size() {
    let mut rng = StdRng::seed_from_u64(1);
    let f = tape_frame();
    assert_eq!(
        apply(&f, Condition::LowRes80x48, &mut rng).dimensions(),
        (80, 48)
    );
    assert_eq!(
        apply(&f, Condition::LowRes160x120, &mut rng).dimensions(),
        (160, 120)
    );
    assert_eq!(
        apply(&f, Condition::Aspect4x3, &mut rng).dimensions(),
        (96, 72)
    );
}

#[test]
fn vignetting_darkens_the_corners_not_the_centre() {
    let flat = RgbImage::from_pixel(128, 72, Rgb([200, 200, 200]));
    let v = apply(&flat, Condition::Vignette, &mut StdRng::seed_from_u64(2));
    assert!(v.get_pixel(0, 0)[0] < 150);
    assert!(v.get_pixel(64, 36)[0] > 190);
}

#[test]
fn a_dark_floor_is_dark_and_the_tape_still_darker() {
    let d = apply(
        &tape_frame(),
        Condition::DarkFloor,
        &mut StdRng::seed_from_u64(3),
    );
    let (floor, tape) = (d.get_pixel(10, 30)[0], d.get_pixel(64, 30)[0]);
    assert!(floor < 80, "{floor}");
    assert!(tape < floor, "{tape} {floor}");
}

#[test]
fn a_4_3_or_5_3_camera_keeps_the_centre_of_the_render() {
    use Condition::*;
    assert_eq!(kept_width(&[Aspect4x3], 128, 72), 0.75);
    assert_eq!(kept_width(&[Noise, LowRes160x120], 128, 72), 0.75);
    assert_eq!(kept_width(&[LowRes80x48, Jpeg], 128, 72), 120.0 / 128.0);
    assert_eq!(kept_width(&[Glare, Vignette], 128, 72), 1.0);
    assert_eq!(kept_width(&[], 128, 72), 1.0);
    // What apply delivers is that part, scaled.
    let f = tape_frame();
    let mut rng = StdRng::seed_from_u64(1);
    let crop = apply(&f, Aspect4x3, &mut rng);
    assert_eq!(
        crop.width() as f64,
        kept_width(&[Aspect4x3], 128, 72) * 128.0
    );
}

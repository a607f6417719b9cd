//! Unit tests of the line-presence check ([`super::presence`]) against the frame's sensor
//! noise: a band as faint as the noise, a few rows against a long band, a smoothed frame's
//! short regions, a few faint rows bridged upward.
use super::noise::Noise;
use super::presence::*;
use super::presence_tests::{calibration, image, mask_and_grey, spans};
use crate::config::PresenceConfig;

#[test]
fn a_dark_band_as_faint_as_the_noise_is_not_tape() {
    // A band 12 grey levels darker than a floor of 40 (relative contrast 0.3 would pass
    // a lower threshold; against noise of std 8 it is 1.5 sigma).
    let data = image(|x, _| if (60..64).contains(&x) { 28 } else { 40 });
    let (mask, g) = mask_and_grey(&data, 34);
    let t = spans(30..72, |_| (60.0, 63.0));
    let cfg = PresenceConfig {
        min_contrast: 0.2,
        ..PresenceConfig::default()
    };
    let judge_at = |level: f64| {
        let noise = Noise {
            level,
            smoothed: false,
        };
        judge(&Grey { noise, ..g }, &mask, &t, &calibration(), &cfg)
    };
    let quiet = judge_at(1.0);
    assert!(quiet.is_tape() && quiet.snr > 10.0, "{quiet:?}");
    let noisy = judge_at(8.0);
    assert_eq!(noisy.rejected, Some(Rejection::LowContrast), "{noisy:?}");
}

/// A band 100 grey levels darker than a floor of 200 at columns 60-63 over `rows`, judged on
/// a frame of sensor noise `level` (std), `smoothed` or not, with the default thresholds.
fn judge_band(level: f64, smoothed: bool, rows: std::ops::Range<usize>) -> Verdict {
    let data = image(|x, _| if (60..64).contains(&x) { 100 } else { 200 });
    let (mask, g) = mask_and_grey(&data, 150);
    let noise = Noise { level, smoothed };
    let g = Grey {
        split: false,
        noise,
        ..g
    };
    let t = spans(rows, |_| (60.0, 63.0));
    judge(&g, &mask, &t, &calibration(), &PresenceConfig::default())
}

#[test]
fn a_few_rows_must_stand_further_above_the_noise_than_a_long_band() {
    // Against noise of std 20 the band is 5 sigma. Over 42 rows it is tape; as three rows
    // at the bottom (a noisy floor's blob is as tall) it is not, and the same three rows at
    // 25 sigma are (tape leaving the view).
    let long = judge_band(20.0, false, 30..72);
    assert!(long.is_tape() && (4.0..6.0).contains(&long.snr), "{long:?}");
    let short = judge_band(20.0, false, 69..72);
    assert_eq!(short.rejected, Some(Rejection::LowContrast), "{short:?}");
    let clear = judge_band(4.0, false, 69..72);
    assert!(clear.is_tape(), "{clear:?}");
}

#[test]
fn on_a_smoothed_frame_a_few_rows_are_too_short_for_tape() {
    // Three rows at 25 sigma are tape (tape leaving the view) on a frame binarised as it
    // is; on a smoothed frame a blob of the noise's grain is that tall.
    assert!(judge_band(4.0, false, 69..72).is_tape());
    let v = judge_band(4.0, true, 69..72);
    assert_eq!(v.rejected, Some(Rejection::TooShort), "{v:?}");
    // Short is under 0.1 of the height: 7 of 72 rows are, 8 are not.
    assert_eq!(
        judge_band(4.0, true, 65..72).rejected,
        Some(Rejection::TooShort)
    );
    let v = judge_band(4.0, true, 64..72);
    assert!(v.is_tape(), "{v:?}");
}

#[test]
fn on_a_smoothed_frame_a_few_faint_rows_bridged_upward_are_not_tape() {
    // A band 100 levels deep against noise of std 30 (3.3 sigma): 4 rows seen at the bottom
    // and 30 bridged above them (a blob of the smoothed grain), then seen over 34 rows.
    let judge_seen = |seen: usize, smoothed: bool| {
        let data = image(|x, y| {
            if (60..64).contains(&x) && y >= 72 - seen {
                100
            } else {
                200
            }
        });
        let (mask, g) = mask_and_grey(&data, 150);
        let noise = Noise {
            level: 30.0,
            smoothed,
        };
        let mut t = spans(38..72, |_| (60.0, 63.0));
        for s in t.spans.iter_mut().filter(|s| s.row < 72 - seen) {
            s.fitted = true;
        }
        judge(
            &Grey { noise, ..g },
            &mask,
            &t,
            &calibration(),
            &PresenceConfig::default(),
        )
    };
    let bridged = judge_seen(4, true);
    assert_eq!((bridged.rows, bridged.seen_rows), (34, 4), "{bridged:?}");
    assert!(bridged.evidence() < 8.0, "{bridged:?}");
    assert_eq!(
        bridged.rejected,
        Some(Rejection::LowContrast),
        "{bridged:?}"
    );
    assert!(judge_seen(4, false).is_tape());
    let seen = judge_seen(34, true);
    assert!(seen.is_tape(), "{seen:?}");
}

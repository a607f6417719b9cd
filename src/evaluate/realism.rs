//! `vision-eval --realism`: the pipeline on frames of the realism generator
//! ([`crate::camera::realism`]), per condition: tape frames (poses along the paths, tape
//! 19-60 mm wide, the line truly in the bottom third of the view) and bare floors (no tape
//! anywhere in view). Line presence: recall on tape frames, the rate of lines reported on
//! bare floors, precision over both; and the x4 error where the line was found.

use super::realism_regions::{RegionRow, rows_of};
use super::vision::{median, p95};
use crate::camera::Calibration;
use crate::camera::realism::{Condition, apply_traced, kept_width};
use crate::config::Config;
use crate::sim::{Renderer, truth};
use crate::track::{Pose, Track};
use crate::vision::Pipeline;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use serde::Serialize;

/// Tape widths drawn for tape frames, m (19 mm electrical tape to 60 mm floor tape).
pub const TAPE_WIDTHS: [f64; 5] = [0.019, 0.025, 0.035, 0.048, 0.060];

/// Cameras the pipeline is not calibrated for (`vision-eval --realism --other-cameras`):
/// each sample's frame comes from a camera drawn from these ranges, and the pipeline reads
/// it with the config's calibration, as on a robot whose camera nobody calibrated.
/// Mount height, m: a small robot's 8 cm to 0.4 m; downward pitch and horizontal field of
/// view, degrees.
pub const OTHER_MOUNT_HEIGHT: (f64, f64) = (0.08, 0.4);
pub const OTHER_PITCH_DEG: (f64, f64) = (20.0, 60.0);
pub const OTHER_HFOV_DEG: (f64, f64) = (50.0, 100.0);

/// A camera drawn from the `OTHER_*` ranges, otherwise `nominal`.
fn other_camera(
    nominal: &crate::config::CameraConfig,
    rng: &mut StdRng,
) -> crate::config::CameraConfig {
    let mut cam = nominal.clone();
    cam.randomize.enabled = false;
    cam.intrinsics = None;
    cam.mount_height = rng.random_range(OTHER_MOUNT_HEIGHT.0..OTHER_MOUNT_HEIGHT.1);
    cam.pitch_deg = rng.random_range(OTHER_PITCH_DEG.0..OTHER_PITCH_DEG.1);
    cam.hfov_deg = rng.random_range(OTHER_HFOV_DEG.0..OTHER_HFOV_DEG.1);
    cam
}

/// One condition's row.
#[derive(Debug, Clone, Serialize)]
pub struct RealismRow {
    pub condition: String,
    pub tape_frames: usize,
    /// Tape frames where a line was reported.
    pub found: usize,
    pub bare_frames: usize,
    /// Bare floors where a line was reported (must be none).
    pub false_lines: usize,
    /// found / tape_frames.
    pub recall: f64,
    /// found / (found + false_lines).
    pub precision: f64,
    /// false_lines / bare_frames.
    pub false_line_rate: f64,
    pub x4_err_median: f64,
    pub x4_err_p95: f64,
    /// Found tape frames with |x4 error| > 0.2 (another line, or none of the tape's).
    pub wrong_place: usize,
    /// Regions traced but not taken for tape, by the presence check that failed: too short,
    /// low contrast, soft edges, width, ragged edges, not clearly (a later region short of
    /// the strict thresholds); on tape frames and on bare floors.
    pub tape_rejected: [usize; 6],
    pub bare_rejected: [usize; 6],
    /// For a combination (`mixed`, `dark_textured_floor`): one row per single condition
    /// drawn into it, over the frames that had it; which parts of a combination cost.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub components: Vec<ComponentRow>,
    /// The first frames the pipeline got wrong (at most [`Keep::failures`] of each kind),
    /// to look at.
    #[serde(skip)]
    pub failures: Vec<Failure>,
    /// Every region judged on every frame, where [`Keep::regions`].
    #[serde(skip)]
    pub regions: Vec<RegionRow>,
}

/// What [`eval_realism`] keeps besides the counts.
#[derive(Debug, Clone, Copy, Default)]
pub struct Keep {
    /// The first frames of each kind each condition got wrong.
    pub failures: usize,
    /// Every region judged on every frame ([`RegionRow`]).
    pub regions: bool,
}

/// The frames of a combination that had one single condition among their draws.
#[derive(Debug, Clone, Default, Serialize)]
pub struct ComponentRow {
    pub condition: String,
    pub tape_frames: usize,
    /// Of those, where a line was reported.
    pub found: usize,
    pub bare_frames: usize,
    /// Bare floors with this condition read as a line.
    pub false_lines: usize,
}

/// Per-component counts of a combination, in [`Condition::ALL`] order.
#[derive(Default)]
struct Components(std::collections::BTreeMap<usize, ComponentRow>);

impl Components {
    /// Count one frame that had `applied`; `tape` frames count `hit` as found, bare floors
    /// as a false line.
    fn count(&mut self, applied: &[Condition], tape: bool, hit: bool) {
        for &c in applied {
            let k = Condition::ALL.iter().position(|&a| a == c).unwrap_or(0);
            let row = self.0.entry(k).or_insert_with(|| ComponentRow {
                condition: c.name().to_string(),
                ..Default::default()
            });
            if tape {
                row.tape_frames += 1;
                row.found += hit as usize;
            } else {
                row.bare_frames += 1;
                row.false_lines += hit as usize;
            }
        }
    }

    /// The rows, or none for a single condition (its one row is the condition's own).
    fn rows(self) -> Vec<ComponentRow> {
        if self.0.len() <= 1 {
            return Vec::new();
        }
        self.0.into_values().collect()
    }
}

/// A frame the pipeline got wrong.
#[derive(Debug, Clone)]
pub struct Failure {
    /// `miss`: a tape frame with no line found (or found more than 0.2 off); `false`: a
    /// bare floor read as a line.
    pub kind: &'static str,
    /// The sample's index within its condition (0..samples).
    pub sample: usize,
    /// The single conditions the frame was given (several for a combination).
    pub applied: Vec<&'static str>,
    pub frame: image::RgbImage,
}

fn count_rejection(p: &crate::vision::Perception, into: &mut [usize; 6]) {
    use crate::vision::presence::Rejection;
    if let Some(r) = p.presence.and_then(|v| v.rejected) {
        into[match r {
            Rejection::TooShort => 0,
            Rejection::LowContrast => 1,
            Rejection::SoftEdges => 2,
            Rejection::Width => 3,
            Rejection::RaggedEdges => 4,
            Rejection::NotClearly => 5,
        }] += 1;
    }
}

/// The renderers of one path: one per tape width.
struct Scene {
    track: Track,
    renderers: Vec<Renderer>,
}

fn scenes(cfg: &Config, tracks: &[Track]) -> Vec<Scene> {
    let mut cam = cfg.camera.clone();
    cam.randomize.enabled = false;
    tracks
        .iter()
        .map(|t| Scene {
            track: t.clone(),
            renderers: TAPE_WIDTHS
                .iter()
                .map(|&w| {
                    let mut tw = t.clone();
                    tw.line_width = w;
                    Renderer::new(&tw, &cam)
                })
                .collect(),
        })
        .collect()
}

/// The rows a tape frame's line must cross: the bottom row, a sixth and a third of the way up.
fn tape_rows(h: usize) -> [usize; 3] {
    [h - 1, h - 1 - h / 6, h - h / 3]
}

/// Whether the line of a tape frame crosses its [`tape_rows`] within the centre `kept` of the
/// view's width (a 4:3 or 5:3 camera's part of the render, [`kept_width`]).
fn in_kept_view(scene: &Scene, pose: &Pose, s: f64, calib: &Calibration, kept: f64) -> bool {
    tape_rows(calib.height as usize)
        .iter()
        .all(|&r| truth::x_at_row(&scene.track, pose, s, calib, r).is_some_and(|x| x.abs() < kept))
}

/// A tape frame: a pose whose line crosses the bottom third of the view; (renderer index,
/// arc length, pose).
fn tape_pose(scene: &Scene, calib: &Calibration, rng: &mut StdRng) -> (usize, f64, Pose) {
    let t = &scene.track;
    let h = calib.height as usize;
    let junctions = t.junctions();
    loop {
        let s = if !junctions.is_empty() && rng.random_bool(0.3) {
            junctions[rng.random_range(0..junctions.len())] - rng.random_range(0.35..1.3)
        } else {
            rng.random_range(0.0..t.main.length)
        };
        let s = t.main.wrap_s(s);
        let pose = t.pose_at(
            s,
            rng.random_range(-0.05..0.05),
            rng.random_range(-8.0f64..8.0).to_radians(),
        );
        let visible = tape_rows(h)
            .iter()
            .all(|&r| truth::x_at_row(t, &pose, s, calib, r).is_some());
        if visible {
            return (rng.random_range(0..scene.renderers.len()), s, pose);
        }
    }
}

/// A pose far from any tape.
fn bare_pose(rng: &mut StdRng) -> Pose {
    Pose {
        x: 500.0 + rng.random_range(0.0..100.0),
        y: 500.0 + rng.random_range(0.0..100.0),
        theta: rng.random_range(0.0..std::f64::consts::TAU),
    }
}

/// Keep `frame` as a failure of `kind` unless `keep` of that kind are kept already.
fn keep_first(
    failures: &mut Vec<Failure>,
    keep: usize,
    kind: &'static str,
    sample: usize,
    (frame, applied): &Drawn,
) {
    if failures.iter().filter(|f| f.kind == kind).count() < keep {
        failures.push(Failure {
            kind,
            sample,
            applied: applied.iter().map(|c| c.name()).collect(),
            frame: frame.clone(),
        });
    }
}

/// A frame drawn by `cond` and the conditions in it.
type Drawn = (image::RgbImage, Vec<Condition>);

/// A tape frame of `scene` through `cond`, rendered by `renderer(k)` (the k-th tape width)
/// and seen by `seen_by`: (arc length, pose, frame). Drawn again where the condition's camera
/// keeps only the centre of the render and the line lies outside it: that frame shows no
/// tape.
fn tape_frame<'a>(
    scene: &Scene,
    renderer: &impl Fn(usize) -> std::borrow::Cow<'a, Renderer>,
    seen_by: &Calibration,
    cond: Condition,
    rng: &mut StdRng,
) -> (f64, Pose, Drawn) {
    loop {
        let (k, s, pose) = tape_pose(scene, seen_by, rng);
        let drawn = apply_traced(&renderer(k).render(&pose), cond, rng);
        let kept = kept_width(&drawn.1, seen_by.width, seen_by.height);
        if kept >= 1.0 || in_kept_view(scene, &pose, s, seen_by, kept) {
            return (s, pose, drawn);
        }
    }
}

/// The counts of one condition as its frames are judged.
#[derive(Default)]
struct Tally {
    found: usize,
    false_lines: usize,
    wrong: usize,
    errs: Vec<f64>,
    tape_rejected: [usize; 6],
    bare_rejected: [usize; 6],
    components: Components,
    failures: Vec<Failure>,
    regions: Vec<RegionRow>,
}

impl Tally {
    /// The row of condition `cond` after `samples` frames of each kind.
    fn into_row(mut self, cond: Condition, samples: usize) -> RealismRow {
        let ratio = |a: usize, b: usize| if b == 0 { 1.0 } else { a as f64 / b as f64 };
        RealismRow {
            condition: cond.name().to_string(),
            tape_frames: samples,
            found: self.found,
            bare_frames: samples,
            false_lines: self.false_lines,
            recall: ratio(self.found, samples),
            precision: ratio(self.found, self.found + self.false_lines),
            false_line_rate: ratio(self.false_lines, samples),
            x4_err_median: median(&mut self.errs),
            x4_err_p95: p95(&mut self.errs),
            wrong_place: self.wrong,
            tape_rejected: self.tape_rejected,
            bare_rejected: self.bare_rejected,
            components: self.components.rows(),
            failures: self.failures,
            regions: self.regions,
        }
    }
}

/// Evaluate one condition on `samples` tape frames and `samples` bare floors.
fn eval_condition(
    cfg: &Config,
    scenes: &[Scene],
    cond: Condition,
    samples: usize,
    seed: u64,
    keep: Keep,
    other_cameras: bool,
) -> RealismRow {
    let calib = scenes[0].renderers[0].calib;
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    // Kept only where asked: `rows_of` reads none otherwise.
    pipe.keep_judged(keep.regions);
    let mut rng = StdRng::seed_from_u64(seed);
    let mut t = Tally::default();
    let mut keep_failure = |kind: &'static str, sample: usize, drawn: &_| {
        keep_first(&mut t.failures, keep.failures, kind, sample, drawn)
    };
    for i in 0..samples {
        let scene = &scenes[i % scenes.len()];
        let cam = other_cameras.then(|| other_camera(&cfg.camera, &mut rng));
        let seen_by = cam.as_ref().map_or(calib, Calibration::from_config);
        let renderer = |k: usize| match &cam {
            Some(c) => std::borrow::Cow::Owned(scene.renderers[k].with_camera(c)),
            None => std::borrow::Cow::Borrowed(&scene.renderers[k]),
        };
        let (s, pose, drawn) = tape_frame(scene, &renderer, &seen_by, cond, &mut rng);
        let p = pipe.process_still(&drawn.0, 0.3, 0.0);
        let truth = |row| truth::x_at_row(&scene.track, &pose, s, &seen_by, row);
        let frame = (cond.name(), i, &drawn.1[..]);
        t.regions.extend(rows_of(&pipe, frame, Some(&truth)));
        count_rejection(&p, &mut t.tape_rejected);
        t.components.count(&drawn.1, true, p.state.is_some());
        if let Some(st) = p.state {
            t.found += 1;
            let err = truth(p.rows[3]).map(|x| (st.x4() - x).abs());
            t.errs.extend(err);
            if err.is_none_or(|e| e > 0.2) {
                t.wrong += 1;
                keep_failure("miss", i, &drawn);
            }
        } else {
            keep_failure("miss", i, &drawn);
        }
        let bare = renderer(0).render(&bare_pose(&mut rng));
        let drawn = apply_traced(&bare, cond, &mut rng);
        let p = pipe.process_still(&drawn.0, 0.3, 0.0);
        t.regions
            .extend(rows_of(&pipe, (cond.name(), i, &drawn.1[..]), None));
        count_rejection(&p, &mut t.bare_rejected);
        t.components.count(&drawn.1, false, p.state.is_some());
        if p.state.is_some() {
            t.false_lines += 1;
            keep_failure("false", i, &drawn);
        }
    }
    t.into_row(cond, samples)
}

/// Every condition of `conds` on the paths `tracks`, `samples` frames of each kind; the
/// seed of condition k is `seed + k`. Each row keeps what `keep` asks for.
/// With `other_cameras`, every frame comes from a camera of its own ([`OTHER_MOUNT_HEIGHT`]
/// and the rest), read with `cfg`'s calibration. `done` is called after each condition.
#[allow(clippy::too_many_arguments)]
pub fn eval_realism(
    cfg: &Config,
    tracks: &[Track],
    conds: &[Condition],
    samples: usize,
    seed: u64,
    keep: Keep,
    other_cameras: bool,
    mut done: impl FnMut(&RealismRow),
) -> Vec<RealismRow> {
    let scenes = scenes(cfg, tracks);
    conds
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let seed = seed.wrapping_add(k as u64);
            let row = eval_condition(cfg, &scenes, c, samples, seed, keep, other_cameras);
            done(&row);
            row
        })
        .collect()
}

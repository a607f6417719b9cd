//! Golden tests of the vision pipeline on committed frames (tests/data/*.png) with expected
//! states from ground truth (tests/data/golden.toml). The frames are the renderer's output at
//! the poses listed in golden.toml; `cargo test --release --test vision_golden -- --ignored`
//! regenerates them (and the truth values) after a deliberate renderer change.

use sacpid::camera::Calibration;
use sacpid::config::{Config, CurvatureFit};
use sacpid::sim::{Renderer, truth};
use sacpid::track::Track;
use sacpid::vision::Pipeline;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

#[derive(Debug, Serialize, Deserialize)]
struct Case {
    name: String,
    path: String,
    at: f64,
    offset: f64,
    heading_deg: f64,
    /// None: the line must be reported lost.
    x4: Option<f64>,
    /// Sign of the line curvature in view: -1, 0 (straight) or 1.
    curve_sign: i32,
    /// A fork or crossing is in view: the pipeline must have marked fork pixels.
    junction: bool,
}

#[derive(Debug, Serialize, Deserialize)]
struct Golden {
    case: Vec<Case>,
}

fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

fn poses() -> Vec<(&'static str, &'static str, f64, f64, f64)> {
    vec![
        ("straight", "path1", 1.5, 0.02, 3.0),
        ("curve_left", "path1", 7.5, -0.01, 0.0),
        ("crossing", "path4", 0.7, 0.0, 0.0),
        ("branch", "path2", 1.6, 0.01, -2.0),
        ("s_bend", "path4", 4.0, 0.0, 0.0),
        ("line_lost", "path1", 3.0, 0.6, 0.0),
    ]
}

#[test]
#[ignore = "regenerates the golden frames; run deliberately"]
fn regenerate_golden_frames() {
    let cfg = Config::default();
    let mut cases = Vec::new();
    for (name, path, at, offset, hd) in poses() {
        let track = Track::load(path).unwrap();
        let r = Renderer::new(&track, &cfg.camera);
        let pose = track.pose_at(at, offset, hd.to_radians());
        let img = r.render(&pose);
        img.save(data_dir().join(format!("{name}.png"))).unwrap();
        let mut pipe = Pipeline::new(r.calib, &cfg.vision);
        let p = pipe.process(&img, 0.3, 0.0);
        let s = track.main.project([pose.x, pose.y]).s;
        let x4 = if offset.abs() > cfg.sim.off_line_distance {
            None
        } else {
            truth::x_at_row(&track, &pose, s, &r.calib, p.rows[3])
        };
        let k = truth::curvature_ahead(&track, s, cfg.vision.topview_near, cfg.vision.topview_far);
        let curve_sign = if k.abs() < 0.2 { 0 } else { k.signum() as i32 };
        let junction = truth::junction_ahead(&track, s, 1.4).is_some();
        cases.push(Case {
            name: name.into(),
            path: path.into(),
            at,
            offset,
            heading_deg: hd,
            x4,
            curve_sign,
            junction,
        });
    }
    let text = toml::to_string_pretty(&Golden { case: cases }).unwrap();
    std::fs::write(data_dir().join("golden.toml"), text).unwrap();
}

#[test]
fn golden_frames_give_the_expected_states() {
    let cfg = Config::default();
    let golden: Golden =
        toml::from_str(&std::fs::read_to_string(data_dir().join("golden.toml")).unwrap()).unwrap();
    assert_eq!(golden.case.len(), poses().len());
    let calib = Calibration::from_config(&cfg.camera);
    let mut pipe = Pipeline::new(calib, &cfg.vision);
    for c in &golden.case {
        let img = image::open(data_dir().join(format!("{}.png", c.name)))
            .unwrap()
            .to_rgb8();
        let p = pipe.process(&img, 0.3, 0.0);
        match (c.x4, p.state) {
            (None, None) => continue,
            (None, Some(s)) => panic!("{}: expected line lost, got x4 = {}", c.name, s.x4()),
            (Some(_), None) => panic!("{}: line lost", c.name),
            (Some(x4), Some(s)) => {
                assert!(
                    (s.x4() - x4).abs() < 0.05,
                    "{}: x4 {} vs truth {x4}",
                    c.name,
                    s.x4()
                );
                // x1..x5 ordered top to bottom, all in [-1, 1].
                for d in 1..=5 {
                    let (x, y) = s.point(d);
                    assert!(
                        (-1.0..=1.0).contains(&x) && (-1.0..=1.0).contains(&y),
                        "{}",
                        c.name
                    );
                }
                assert!(s.point(1).1 < s.point(5).1, "{}", c.name);
                // With w = 0, e_c = -c_line / scale: its sign is the curve's, flipped.
                if c.curve_sign != 0 {
                    assert_eq!(
                        -(s.ec().signum() as i32),
                        c.curve_sign,
                        "{}: e_c {}",
                        c.name,
                        s.ec()
                    );
                } else {
                    assert!(
                        s.ec().abs() < 0.15,
                        "{}: e_c {} on a straight",
                        c.name,
                        s.ec()
                    );
                }
                if c.junction {
                    assert!(!pipe.trace().forks.is_empty(), "{}: no fork pixels", c.name);
                }
            }
        }
    }
}

/// `vision.curvature_fit = "circle"` measures a bend seen from inside it and turned into it
/// (where the bend leaves the top view steeply) close to its true curvature; the quadratic
/// fit roughly doubles it there.
#[test]
fn circle_curvature_fit_measures_a_bend_seen_at_an_angle() {
    let track = Track::load("fork_curves_mixed").unwrap(); // R = 0.9 m bends
    let mut cfg = Config::default();
    let r = Renderer::new(&track, &cfg.camera);
    let truth = 1.0 / 0.9;
    for (at, offset, hd) in [(3.9, 0.08, 7.0), (4.5, 0.08, 7.0)] {
        let img = r.render(&track.pose_at(at, offset, f64::to_radians(hd)));
        let mut c = |fit: CurvatureFit| {
            cfg.vision.curvature_fit = fit;
            Pipeline::new(r.calib, &cfg.vision)
                .process(&img, 0.3, 0.0)
                .c_line
                .unwrap()
        };
        let (circle, quad) = (c(CurvatureFit::Circle), c(CurvatureFit::Quadratic));
        assert!(
            (circle - truth).abs() < 0.15 * truth,
            "at {at}: circle {circle}"
        );
        assert!(quad > 1.5 * truth, "at {at}: quadratic {quad}");
    }
}

/// The heading rule (`vision.heading_weight`): once a fork on a straight has passed under the
/// camera, the line and the branch both start at the bottom row and the branch can be nearer
/// the image centre; the paper's start rule (nearest the centre) then follows the branch, the
/// heading rule keeps the line.
#[test]
fn heading_rule_keeps_the_line_where_a_fork_has_passed_under_the_camera() {
    let track = Track::load("wide_hairpins").unwrap(); // 50 mm tape, 25-deg fork at s = 2.5 m
    let mut cfg = Config::default();
    let r = Renderer::new(&track, &cfg.camera);
    let (at, offset, hd) = (2.3, 0.04, 3.0f64.to_radians());
    let pose = track.pose_at(at, offset, hd);
    let img = r.render(&pose);
    let mut x5_err = |weight: f64| {
        cfg.vision.heading_weight = weight;
        let p = Pipeline::new(r.calib, &cfg.vision).process(&img, 0.3, 0.0);
        let x5 = p.state.expect("line in view").point(5).0;
        let truth = truth::x_at_row(&track, &pose, at, &r.calib, p.rows[4]).unwrap();
        (x5 - truth).abs()
    };
    let (paper, heading) = (x5_err(0.0), x5_err(0.5));
    assert!(
        paper > 0.2,
        "the paper's rule follows the branch here: error {paper}"
    );
    assert!(
        heading < 0.05,
        "the heading rule follows the line: error {heading}"
    );
}

/// A fork 0.34 m ahead on 50 mm tape (wide_tape_fork, training suite): the two tapes are one
/// blob from the bottom row up to where they split, so the blob's centre heads between them.
/// The heading rule restarts the line there by the start rule instead of continuing the blob
/// (before: x5 on the branch, error 0.108).
#[test]
fn heading_rule_restarts_the_line_above_a_fork_merged_from_the_bottom_row() {
    let track = Track::load("wide_tape_fork").unwrap(); // 30-deg fork at s = 2.0 m
    let mut cfg = Config::default();
    cfg.vision.curvature_fit = CurvatureFit::Circle;
    cfg.vision.heading_weight = 0.5;
    let r = Renderer::new(&track, &cfg.camera);
    let at = 1.66;
    let pose = track.pose_at(at, 0.02, 0.0);
    let p = Pipeline::new(r.calib, &cfg.vision).process(&r.render(&pose), 0.3, 0.0);
    let x5 = p.state.expect("line in view").point(5).0;
    let truth = truth::x_at_row(&track, &pose, at, &r.calib, p.rows[4]).unwrap();
    assert!(
        (x5 - truth).abs() < 0.05,
        "x5 {x5} against the line's {truth}"
    );
}

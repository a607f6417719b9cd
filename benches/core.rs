//! Criterion benches of the per-step pipeline stages (targets in README.md):
//! render one 128x72 frame, one sim control period, one frame through the vision pipeline
//! (a clean one and a noisy one), and its lighting flattening alone.

use criterion::{Criterion, criterion_group, criterion_main};
use sacpid::config::Config;
use sacpid::control::{Controller, DualPid, FuzzyPid};
use sacpid::sim::{Renderer, World};
use sacpid::track::Track;
use sacpid::vision::Pipeline;
use std::hint::black_box;

fn bench_render(c: &mut Criterion) {
    let cfg = Config::default();
    let track = Track::load("path4").unwrap();
    let r = Renderer::new(&track, &cfg.camera);
    let mut img = r.blank();
    let mut s = 0.0;
    c.bench_function("render_128x72_ss2", |b| {
        b.iter(|| {
            s = (s + 0.37) % track.main.length;
            let pose = track.pose_at(s, 0.02, 0.05);
            r.render_into(black_box(&pose), &mut img);
            black_box(&img);
        })
    });
}

fn bench_sim(c: &mut Criterion) {
    let cfg = Config::default();
    let track = Track::load("path4").unwrap();
    let mut world = World::new(&track, &cfg.sim, &cfg.robot);
    let mut k = 0u32;
    c.bench_function("sim_control_period", |b| {
        b.iter(|| {
            k += 1;
            if k % 500 == 0 {
                world.reset(&track, track.start);
            }
            black_box(world.step(&track, black_box(0.3), black_box(0.05)));
        })
    });
}

fn bench_vision(c: &mut Criterion) {
    let cfg = Config::default();
    let track = Track::load("path4").unwrap();
    let r = Renderer::new(&track, &cfg.camera);
    // A spread of frames: straights, curves, crossings and forks.
    let frames: Vec<_> = (0..64)
        .map(|i| r.render(&track.pose_at(i as f64 * track.main.length / 64.0, 0.02, 0.03)))
        .collect();
    let mut pipe = Pipeline::new(r.calib, &cfg.vision);
    let mut i = 0;
    c.bench_function("vision_frame_to_state", |b| {
        b.iter(|| {
            i = (i + 1) % frames.len();
            black_box(pipe.process(black_box(&frames[i]), 0.3, 0.1));
        })
    });
}

/// The lighting flattening of the Otsu binarisation alone (the background estimate and its
/// gains), on the grey of path4's frames.
fn bench_flatten(c: &mut Criterion) {
    let cfg = Config::default();
    let track = Track::load("path4").unwrap();
    let r = Renderer::new(&track, &cfg.camera);
    let greys: Vec<Vec<u8>> = (0..64)
        .map(|i| {
            let img = r.render(&track.pose_at(i as f64 * track.main.length / 64.0, 0.02, 0.03));
            let mut g = Vec::new();
            sacpid::vision::binarize::grey_from_rgb(img.as_raw(), &mut g);
            g
        })
        .collect();
    let (w, h) = (cfg.camera.width as usize, cfg.camera.height as usize);
    let (mut i, mut g) = (0, Vec::new());
    c.bench_function("flatten_128x72", |b| {
        b.iter(|| {
            i = (i + 1) % greys.len();
            g.clone_from(&greys[i]);
            sacpid::vision::flatten::flatten(black_box(&mut g), w, h, false, None);
            black_box(&g);
        })
    });
}

/// The same frames as a dim room's noisy, blotchy floor (`dark_textured_floor`): each is
/// smoothed against its noise before it is binarised (`vision.denoise`), and the same frames
/// with smoothing off.
fn bench_vision_noisy(c: &mut Criterion) {
    use rand::SeedableRng;
    use sacpid::camera::realism::{Condition, apply};
    let cfg = Config::default();
    let track = Track::load("path4").unwrap();
    let r = Renderer::new(&track, &cfg.camera);
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let frames: Vec<_> = (0..64)
        .map(|i| r.render(&track.pose_at(i as f64 * track.main.length / 64.0, 0.02, 0.03)))
        .map(|f| apply(&f, Condition::DarkTexturedFloor, &mut rng))
        .collect();
    // And binarised as they are (what smoothing saves or costs).
    for (name, denoise) in [
        ("vision_noisy_frame_to_state", true),
        ("vision_noisy_frame_unsmoothed", false),
    ] {
        let mut vision = cfg.vision.clone();
        vision.denoise.enabled = denoise;
        let mut pipe = Pipeline::new(r.calib, &vision);
        let mut i = 0;
        c.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % frames.len();
                black_box(pipe.process(black_box(&frames[i]), 0.3, 0.1));
            })
        });
    }
}

fn bench_control(c: &mut Criterion) {
    let cfg = Config::default();
    let track = Track::load("path4").unwrap();
    let r = Renderer::new(&track, &cfg.camera);
    let mut pipe = Pipeline::new(r.calib, &cfg.vision);
    let states: Vec<_> = (0..64)
        .filter_map(|i| {
            let f = r.render(&track.pose_at(i as f64 * track.main.length / 64.0, 0.02, 0.03));
            pipe.process(&f, 0.3, 0.1).state
        })
        .collect();
    let mut fz = FuzzyPid::new(&cfg.control);
    let mut i = 0;
    c.bench_function("fuzzy_pid_step", |b| {
        b.iter(|| {
            i = (i + 1) % states.len();
            black_box(fz.step(Some(black_box(&states[i]))));
        })
    });
    let mut d = DualPid::new(&cfg.control);
    let k = [2.5, 0.35, 0.3, 0.05, 0.02, 0.0];
    let mut x = 0.0;
    c.bench_function("dual_pid_step", |b| {
        b.iter(|| {
            x = (x + 0.013) % 0.5;
            black_box(d.step(black_box(x), black_box(-x), black_box(&k)));
        })
    });
}

criterion_group!(
    benches,
    bench_render,
    bench_sim,
    bench_vision,
    bench_flatten,
    bench_vision_noisy,
    bench_control
);
criterion_main!(benches);

//! The SAC update on burn's wgpu backend against the CPU backend, and a seeded training run
//! on wgpu: `cargo test --release --features wgpu --test gpu_wgpu`. Any Vulkan, Metal or
//! DX12 device serves; CI runs it on Mesa's llvmpipe (a software Vulkan device on the CPU,
//! `apt-get install mesa-vulkan-drivers`). Without the feature this file is empty.
#![cfg(feature = "wgpu")]

use rand::SeedableRng;
use rand::rngs::StdRng;
use sacpid::config::{SacAlgo, SacConfig, SacDevice};
use sacpid::sac::backend;
use sacpid::sac::nets::{Mlp, flat_params};
use sacpid::sac::training::agent::{Agent, Losses};
use sacpid::sac::training::replay::{Batch, Replay};
use std::process::Command;

fn cfg(algo: SacAlgo) -> SacConfig {
    SacConfig {
        algo,
        hidden_units: 64,
        batch_size: 128,
        ..SacConfig::default()
    }
}

/// Largest |a - b| over two parameter lists.
fn max_diff(a: &Mlp, b: &Mlp) -> f32 {
    let (a, b) = (flat_params(a), flat_params(b));
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f32::max)
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs()).max(1e-3)
}

fn loss_diff(c: &Losses, g: &Losses) -> f64 {
    [
        rel(c.value, g.value),
        rel(c.critic, g.critic),
        rel(c.actor, g.actor),
        rel(c.log_prob, g.log_prob),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// Tolerances, and why:
/// - initial weights: exactly equal (made on the CPU backend from the seed, then moved);
/// - losses: relative 1e-4. The two backends sum the same f32 products in another order
///   (GEMM tiling, reductions), which moves a 128-sample mean by a few ulps of its terms;
///   1e-4 is far below any difference a bug would make (a wrong target or a missing term
///   changes the losses by percent);
/// - weights after the updates: 1e-5. Adam's step is lr * m / (sqrt(v) + eps), about lr =
///   3e-4 per weight on the first update whatever the gradient's size, so the weights move
///   identically up to the rounding of the gradient's float order: a few 1e-7 after five
///   updates. A weight whose gradient is zero on one side and not on the other (a ReLU
///   exactly at 0) would differ by about lr = 3e-4, above the tolerance: the test would
///   catch a backend that computes a different gradient.
const LOSS_REL_TOL: f64 = 1e-4;
const WEIGHT_TOL: f32 = 1e-5;

fn compare_updates(algo: SacAlgo) {
    let c = cfg(algo);
    let mut cpu = Agent::new(&c, 7);
    let dev = backend::training_device(SacDevice::Wgpu).expect("a wgpu adapter");
    let mut gpu = Agent::new(
        &SacConfig {
            device: SacDevice::Wgpu,
            ..c.clone()
        },
        7,
    )
    .to_device(&dev);
    assert_eq!(flat_params(&cpu.policy), flat_params(&gpu.policy));
    assert_eq!(flat_params(&cpu.q1), flat_params(&gpu.q1));
    let mut rng = StdRng::seed_from_u64(3);
    let replay = Replay::random(5_000, &mut rng);
    let mut batch = Batch::default();
    for k in 0..5 {
        replay.sample(c.batch_size, &mut rng, &mut batch);
        let (lc, lg) = (cpu.update(&batch), gpu.update(&batch));
        let d = loss_diff(&lc, &lg);
        eprintln!(
            "{algo:?} update {k}: cpu {lc:?}\n{algo:?} update {k}: wgpu {lg:?} (max rel diff {d:.2e})"
        );
        assert!(d <= LOSS_REL_TOL, "update {k}: losses differ by {d:.2e}");
    }
    let nets = [
        ("policy", max_diff(&cpu.policy, &gpu.policy)),
        ("q1", max_diff(&cpu.q1, &gpu.q1)),
        ("q2", max_diff(&cpu.q2, &gpu.q2)),
    ];
    for (name, d) in nets {
        eprintln!("{algo:?} {name}: max |w_cpu - w_wgpu| after 5 updates {d:.2e}");
        assert!(d <= WEIGHT_TOL, "{name}: weights differ by {d:.2e}");
    }
    if let (Some(a), Some(b)) = (&cpu.v, &gpu.v) {
        let d = max_diff(a, b);
        eprintln!("{algo:?} v: max |w_cpu - w_wgpu| after 5 updates {d:.2e}");
        assert!(d <= WEIGHT_TOL, "v: weights differ by {d:.2e}");
    }
}

#[test]
fn sac_v1_updates_on_wgpu_match_the_cpu_backend() {
    compare_updates(SacAlgo::SacV1);
}

#[test]
fn sac_v2_updates_on_wgpu_match_the_cpu_backend() {
    compare_updates(SacAlgo::SacV2);
}

#[test]
fn a_seeded_training_run_on_wgpu_reaches_the_goal() {
    let dir = std::env::temp_dir().join(format!("sacpid-wgpu-train-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_sacpid"))
        .args(["train", "--path", "path1", "--config", "configs/fast.toml"])
        .args(["--episodes", "3", "--seed", "1", "--device", "wgpu"])
        .arg("--out")
        .arg(dir.join("run"))
        .arg("--models-dir")
        .arg(dir.join("models"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("training on wgpu ("), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("run/summary.json")).unwrap()).unwrap();
    eprintln!("{summary:#}");
    assert!(summary["device"].as_str().unwrap().starts_with("wgpu ("));
    assert!(summary["updates"].as_u64().unwrap() > 0);
    let metrics = std::fs::read_to_string(dir.join("run/metrics.csv")).unwrap();
    let successes: Vec<&str> = metrics
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap())
        .collect();
    assert_eq!(successes.len(), 3);
    assert!(
        successes.iter().all(|s| *s == "1"),
        "episodes: {successes:?}"
    );
    assert_eq!(summary["final_eval_success"].as_f64(), Some(1.0));
    let _ = std::fs::remove_dir_all(&dir);
}

//! Adam for one [`Mlp`] as one fused pass per parameter tensor on the host.
//!
//! burn's `ModuleOptimizer` with `Adam` runs each step as thirteen separate tensor ops per
//! parameter (each a pass over the tensor that allocates its result). This does the same
//! arithmetic, in the same order and in f32, in one loop per tensor, so its results are
//! bit-identical to burn's Adam (tested below):
//!
//! ```text
//! m <- m b1 + g (1 - b1)          v <- v b2 + g^2 (1 - b2)          t <- t + 1
//! c2 = sqrt(1 - b2^t)             k = c2 / (1 - b1^t)
//! p <- p - lr (m k / (sqrt(v) + eps c2))
//! ```
//!
//! State (t and both moments, per tensor in the net's forward order) is saved in checkpoints
//! as a little-endian binary file.

use crate::error::InputError;
use crate::sac::nets::Mlp;
use anyhow::Result;
use burn::module::Param;
use burn::nn::Linear;
use burn::tensor::{Tensor, TensorData};
use std::io::{Read, Write};
use std::path::Path;

/// beta1, beta2 and epsilon of burn's `AdamConfig` defaults with PyTorch's epsilon.
const BETA1: f32 = 0.9;
const BETA2: f32 = 0.999;
const EPSILON: f32 = 1e-8;
const MAGIC: &[u8; 8] = b"SPADAM01";

/// Adam moments of every parameter tensor of one net.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Adam {
    /// Steps taken.
    pub t: u64,
    /// (first moment, second moment) per tensor, in forward order (per layer weight, bias).
    moments: Vec<(Vec<f32>, Vec<f32>)>,
}

/// One fused Adam update of `p` with gradient `g` and moments `m`, `v`.
fn fused(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], lr: f32, k: f32, e: f32) {
    let (f1, f2) = (1.0 - BETA1, 1.0 - BETA2);
    for i in 0..p.len() {
        let gi = g[i];
        let mi = m[i] * BETA1 + gi * f1;
        let vi = v[i] * BETA2 + (gi * gi) * f2;
        m[i] = mi;
        v[i] = vi;
        p[i] -= ((mi * k) / (vi.sqrt() + e)) * lr;
    }
}

fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_into_vec::<f32>().expect("f32 parameters")
}

/// The stepped parameter: `param` taken out (an empty placeholder left behind), its
/// gradient removed from `grads`, `update` applied on the host. Without a gradient the
/// parameter comes back unchanged.
fn step_param<const D: usize>(
    param: &mut Param<Tensor<D>>,
    grads: &mut burn::tensor::Gradients,
    update: &mut impl FnMut(&mut [f32], &[f32]),
) -> Param<Tensor<D>> {
    let id = param.id;
    let dev = param.val().device();
    let placeholder = Param::initialized(id, Tensor::<D>::empty([0; D], &dev));
    let (id, w, _) = std::mem::replace(param, placeholder).consume();
    let Some(g) = w.grad_remove(grads) else {
        return Param::initialized(id, w);
    };
    let dims = w.dims();
    let g = host(g);
    let mut p = host(w.inner());
    update(&mut p, &g);
    let t = Tensor::<D>::from_data(TensorData::new(p, dims), &dev).require_grad();
    Param::initialized(id, t)
}

impl Adam {
    /// One step of every parameter of `net` from the gradients of `grads` (a backward of a
    /// loss that depends on `net`); parameters without a gradient are left as they are.
    ///
    /// The gradients are taken out of `grads` and each parameter out of its `Param`, so a
    /// tensor that nothing else holds moves to the host and back without a copy (a parameter
    /// still shared, e.g. with the Q copies of the actor loss, is copied, as it must be).
    pub fn step(&mut self, lr: f64, net: &mut Mlp, grads: &mut burn::tensor::Gradients) {
        self.t += 1;
        let t = self.t as i32;
        let c2 = (1.0 - BETA2.powi(t)).sqrt();
        let k = c2 / (1.0 - BETA1.powi(t));
        let (lr, e) = (lr as f32, EPSILON * c2);
        let mut idx = 0usize;
        let moments = &mut self.moments;
        // Parameter i (forward order) stepped on the host in place.
        let mut update = |p: &mut [f32], g: &[f32]| {
            let i = idx;
            idx += 1;
            if moments.len() <= i {
                moments.resize_with(i + 1, Default::default);
            }
            let (m, v) = &mut moments[i];
            if m.len() != p.len() {
                *m = vec![0.0; p.len()];
                *v = vec![0.0; p.len()];
            }
            fused(p, g, m, v, lr, k, e);
        };
        let mut layer = |l: &mut Linear| {
            l.weight = step_param(&mut l.weight, grads, &mut update);
            if let Some(b) = &mut l.bias {
                *b = step_param(b, grads, &mut update);
            }
        };
        for l in net.hidden.iter_mut() {
            layer(l);
        }
        layer(&mut net.out);
    }

    /// Write t and the moments to `path`.
    pub fn save(&self, path: &Path) -> Result<()> {
        let mut f = std::io::BufWriter::new(std::fs::File::create(path)?);
        f.write_all(MAGIC)?;
        f.write_all(&self.t.to_le_bytes())?;
        f.write_all(&(self.moments.len() as u64).to_le_bytes())?;
        for (m, v) in &self.moments {
            f.write_all(&(m.len() as u64).to_le_bytes())?;
            for x in m.iter().chain(v) {
                f.write_all(&x.to_le_bytes())?;
            }
        }
        f.flush()?;
        Ok(())
    }

    /// Read what [`Adam::save`] wrote; a bad file is an error naming it.
    pub fn load(path: &Path) -> Result<Self> {
        let bad = |why: &str| -> anyhow::Error {
            InputError(format!("corrupt optimiser state {}: {why}", path.display())).into()
        };
        let bytes = std::fs::read(path).map_err(|e| {
            anyhow::Error::from(InputError(format!(
                "missing optimiser state {}: {e}",
                path.display()
            )))
        })?;
        let mut r = bytes.as_slice();
        let mut magic = [0u8; 8];
        r.read_exact(&mut magic).map_err(|_| bad("truncated"))?;
        if &magic != MAGIC {
            return Err(bad("not a sacpid Adam state"));
        }
        let u64_ = |r: &mut &[u8]| -> Result<u64> {
            let mut b = [0u8; 8];
            r.read_exact(&mut b).map_err(|_| bad("truncated"))?;
            Ok(u64::from_le_bytes(b))
        };
        let t = u64_(&mut r)?;
        let n = u64_(&mut r)? as usize;
        if n > 1024 {
            return Err(bad("implausible tensor count"));
        }
        let mut moments = Vec::with_capacity(n);
        for _ in 0..n {
            let len = u64_(&mut r)? as usize;
            if r.len() < len.saturating_mul(8) {
                return Err(bad("truncated"));
            }
            let read = |r: &mut &[u8]| -> Vec<f32> {
                let (head, rest) = r.split_at(len * 4);
                *r = rest;
                head.chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
                    .collect()
            };
            let m = read(&mut r);
            let v = read(&mut r);
            moments.push((m, v));
        }
        if !r.is_empty() {
            return Err(bad("trailing bytes"));
        }
        Ok(Self { t, moments })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sac::backend;
    use crate::sac::nets::{MlpConfig, flat_params};
    use burn::optim::{AdamConfig, GradientsParams};

    fn loss(net: &Mlp, dev: &burn::tensor::Device, k: usize) -> Tensor<1> {
        let x: Vec<f32> = (0..8 * 5)
            .map(|i| ((i * 7 + k * 3) % 11) as f32 / 5.0 - 1.0)
            .collect();
        let x = Tensor::<2>::from_data(TensorData::new(x, [8, 5]), dev);
        net.forward(x).powi_scalar(2).mean()
    }

    #[test]
    fn fused_adam_is_bit_identical_to_burns_adam() {
        let dev = backend::device();
        let init = crate::sac::nets::init_lock();
        dev.seed(3);
        let cfg = MlpConfig {
            input: 5,
            hidden: 16,
            layers: 2,
            output: 3,
        };
        let net = cfg.init(&dev);
        net.touch_params();
        drop(init);
        let (mut a, mut b) = (net.clone(), net);
        let mut burn_opt = AdamConfig::new().with_epsilon(1e-8).init();
        let mut ours = Adam::default();
        for k in 0..5 {
            let g = loss(&a, &dev, k).backward();
            let ga = GradientsParams::from_grads(g, &a);
            a = burn_opt.step(1e-2, a.clone(), ga);
            let mut g = loss(&b, &dev, k).backward();
            ours.step(1e-2, &mut b, &mut g);
            let (pa, pb) = (flat_params(&a), flat_params(&b));
            let (ba, bb): (Vec<u32>, Vec<u32>) = (
                pa.iter().map(|x| x.to_bits()).collect(),
                pb.iter().map(|x| x.to_bits()).collect(),
            );
            let differ: Vec<usize> = (0..ba.len()).filter(|&j| ba[j] != bb[j]).collect();
            assert!(differ.is_empty(), "step {k}: parameters {differ:?} differ");
        }
    }

    #[test]
    fn adam_state_round_trips_and_bad_files_are_named() {
        let dev = backend::device();
        let init = crate::sac::nets::init_lock();
        let mut net = MlpConfig {
            input: 3,
            hidden: 4,
            layers: 1,
            output: 2,
        }
        .init(&dev);
        net.touch_params();
        drop(init);
        let mut opt = Adam::default();
        let mut g = loss_small(&net, &dev).backward();
        opt.step(1e-3, &mut net, &mut g);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("adam.bin");
        opt.save(&p).unwrap();
        assert_eq!(Adam::load(&p).unwrap(), opt);
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() - 3]).unwrap();
        let e = format!("{:#}", Adam::load(&p).unwrap_err());
        assert!(e.contains("adam.bin") && e.contains("truncated"), "{e}");
        std::fs::write(&p, b"junk").unwrap();
        assert!(format!("{:#}", Adam::load(&p).unwrap_err()).contains("adam.bin"));
    }

    fn loss_small(net: &Mlp, dev: &burn::tensor::Device) -> Tensor<1> {
        let x = Tensor::<2>::from_data(TensorData::new(vec![0.5f32, -0.2, 0.1], [1, 3]), dev);
        net.forward(x).powi_scalar(2).mean()
    }
}

//! The SAC networks on burn 0.22: one ReLU MLP type used for the value net V, the twin soft
//! Q nets and the Gaussian policy (paper Appendix A: 2 hidden layers of 512 ReLU units).

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};

/// burn draws initial parameters from one device RNG per process. Seeding it and drawing a
/// net's parameters hold this lock, so that initialisations on several threads (parallel
/// tests, several agents) cannot interleave their draws and a seed always gives the same nets.
pub fn init_lock() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// Shape of an MLP.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MlpConfig {
    pub input: usize,
    pub hidden: usize,
    pub layers: usize,
    pub output: usize,
}

/// Fully connected ReLU network: `layers` hidden layers of `hidden` units, linear output.
#[derive(Module, Debug)]
pub struct Mlp {
    pub hidden: Vec<Linear>,
    pub out: Linear,
}

impl MlpConfig {
    pub fn init(&self, device: &Device) -> Mlp {
        let mut hidden = Vec::with_capacity(self.layers);
        let mut d = self.input;
        for _ in 0..self.layers {
            hidden.push(LinearConfig::new(d, self.hidden).init(device));
            d = self.hidden;
        }
        Mlp {
            hidden,
            out: LinearConfig::new(d, self.output).init(device),
        }
    }
}

impl Mlp {
    /// # Shapes
    /// - input: `[batch, input]`
    /// - output: `[batch, output]`
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mut x = x;
        for l in &self.hidden {
            x = relu(l.forward(x));
        }
        self.out.forward(x)
    }

    /// The same net with its output layer's weights scaled by `w_scale` and its bias set to
    /// `bias` (the policy's initialisation: near-zero mean action, a chosen log std).
    pub fn with_output_init(self, w_scale: f32, bias: &[f32]) -> Mlp {
        let leaf = |v: Vec<f32>, dims: Vec<usize>, dev: &Device| -> Tensor<2> {
            Tensor::from_data(TensorData::new(v, dims), dev).require_grad()
        };
        let Mlp { hidden, out } = self;
        let weight = out.weight.map(|w| {
            let (dev, dims) = (w.device(), w.dims().to_vec());
            let v = w.into_data().try_to_vec::<f32>().expect("f32 weights");
            leaf(v.into_iter().map(|x| x * w_scale).collect(), dims, &dev)
        });
        let bias = out.bias.map(|b| {
            b.map(|t| {
                let dev = t.device();
                assert_eq!(t.dims()[0], bias.len(), "bias length");
                Tensor::<1>::from_data(TensorData::new(bias.to_vec(), [bias.len()]), &dev)
                    .require_grad()
            })
        });
        Mlp {
            hidden,
            out: Linear { weight, bias },
        }
    }

    /// A copy for inference: no autodiff, on the CPU device (where the policy acts one
    /// observation at a time, whichever device trains it).
    pub fn inference_copy(&self) -> Mlp {
        let cpu = super::backend::device().inner();
        let m = self.valid();
        if m.devices().first() == Some(&cpu) {
            m
        } else {
            m.to_device(&cpu)
        }
    }

    /// Initialise every (lazily initialised) parameter now, in forward order: per layer the
    /// weight, then the bias. burn draws a parameter's initial values from the seeded device
    /// RNG on first access, so the order of first accesses decides which net gets which
    /// numbers; doing it here keeps that order fixed however the update schedules its steps.
    pub fn touch_params(&self) {
        for l in self.hidden.iter().chain(std::iter::once(&self.out)) {
            let _ = l.weight.val();
            if let Some(b) = &l.bias {
                let _ = b.val();
            }
        }
    }

    /// A copy whose weights are graph constants: gradients flow through it to its input but
    /// not into its weights (used for the actor loss through Q).
    pub fn constant_copy(&self) -> Mlp {
        use burn::module::{Param, ParamId};
        let c = |l: &Linear| Linear {
            weight: Param::initialized(ParamId::new(), l.weight.val().detach()),
            bias: l
                .bias
                .as_ref()
                .map(|b| Param::initialized(ParamId::new(), b.val().detach())),
        };
        Mlp {
            hidden: self.hidden.iter().map(c).collect(),
            out: c(&self.out),
        }
    }

    /// Polyak averaging towards `online`: self <- (1 - tau) self + tau online, computed on
    /// plain (non-autodiff) tensors; `self` is a target net made with `valid()`.
    /// Both nets come from the same [`MlpConfig`]; a shape mismatch panics.
    pub fn soft_update(self, online: &Mlp, tau: f64) -> Mlp {
        assert_eq!(
            self.hidden.len(),
            online.hidden.len(),
            "soft update between different nets"
        );
        let mix = |t: Linear, o: &Linear| -> Linear {
            let w = o.weight.val().inner();
            let weight = t.weight.map(|x| {
                assert_eq!(
                    x.dims(),
                    w.dims(),
                    "soft update between different layer shapes"
                );
                x.inner().mul_scalar(1.0 - tau).add(w.mul_scalar(tau))
            });
            let bias = match (t.bias, &o.bias) {
                (Some(tb), Some(ob)) => {
                    let b = ob.val().inner();
                    Some(tb.map(|x| x.inner().mul_scalar(1.0 - tau).add(b.mul_scalar(tau))))
                }
                (tb, _) => tb,
            };
            Linear { weight, bias }
        };
        let hidden = self
            .hidden
            .into_iter()
            .zip(&online.hidden)
            .map(|(t, o)| mix(t, o))
            .collect();
        Mlp {
            hidden,
            out: mix(self.out, &online.out),
        }
    }
}

/// Flatten every parameter of a net into one vector (tests and checksums).
pub fn flat_params(m: &Mlp) -> Vec<f32> {
    let mut v = Vec::new();
    for l in m.hidden.iter().chain(std::iter::once(&m.out)) {
        v.extend(
            l.weight
                .val()
                .into_data()
                .try_to_vec::<f32>()
                .expect("f32 weights"),
        );
        if let Some(b) = &l.bias {
            v.extend(b.val().into_data().try_to_vec::<f32>().expect("f32 bias"));
        }
    }
    v
}

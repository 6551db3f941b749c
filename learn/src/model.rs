//! The regressor: a burn multilayer perceptron as in the paper — hidden layers with ReLU and
//! tanh activations, dropout before a linear (identity) output of size 2.

use burn::module::{Module, Param};
use burn::nn::{Dropout, DropoutConfig, Linear, LinearConfig};
use burn::tensor::{Device, Tensor, TensorData, activation};
use rand::{RngExt, SeedableRng, rngs::StdRng};
use serde::{Deserialize, Serialize};

use crate::error::LearnError;

/// A hidden layer's non-linearity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Activation {
    /// max(0, x).
    Relu,
    /// tanh(x).
    Tanh,
}

/// Most hidden layers a network may have.
pub const MAX_LAYERS: usize = 16;
/// Widest hidden layer allowed.
pub const MAX_WIDTH: usize = 8192;
/// Most weights between hidden layers (about 200 MB of f32 plus the same again for gradients
/// and momentum): generous for a detector, and a bound on what a config can make us allocate.
pub const MAX_HIDDEN_WEIGHTS: usize = 50_000_000;

/// The network's shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MlpConfig {
    /// Hidden layer widths. Default [256, 128, 64] (the paper gives none; other widths are not
    /// yet compared by measurement).
    pub hidden: Vec<usize>,
    /// One activation per hidden layer. Default ReLU, ReLU, tanh (the paper's "ReLU and tanh").
    pub activations: Vec<Activation>,
    /// Dropout probability before the output layer. Default 0.1.
    pub dropout: f64,
}

impl Default for MlpConfig {
    fn default() -> Self {
        MlpConfig {
            hidden: vec![256, 128, 64],
            activations: vec![Activation::Relu, Activation::Relu, Activation::Tanh],
            dropout: 0.1,
        }
    }
}

impl MlpConfig {
    /// Checks widths, activations and dropout.
    pub fn validate(&self) -> Result<(), LearnError> {
        if self.hidden.is_empty()
            || self.hidden.len() > MAX_LAYERS
            || self.hidden.iter().any(|&w| w == 0 || w > MAX_WIDTH)
        {
            return Err(LearnError::config(
                "mlp.hidden",
                &self.hidden,
                format!("needs 1..={MAX_LAYERS} layers, each 1..={MAX_WIDTH} wide"),
            ));
        }
        let weights: usize = self.hidden.windows(2).map(|w| w[0] * w[1]).sum();
        if weights > MAX_HIDDEN_WEIGHTS {
            return Err(LearnError::config(
                "mlp.hidden",
                &self.hidden,
                format!(
                    "{weights} weights between hidden layers, more than the limit of {MAX_HIDDEN_WEIGHTS}"
                ),
            ));
        }
        if self.activations.len() != self.hidden.len() {
            return Err(LearnError::config(
                "mlp.activations",
                &self.activations,
                format!(
                    "needs one activation per hidden layer ({})",
                    self.hidden.len()
                ),
            ));
        }
        if !(0.0..1.0).contains(&self.dropout) {
            return Err(LearnError::config(
                "mlp.dropout",
                self.dropout,
                "must be in [0, 1)",
            ));
        }
        Ok(())
    }

    /// A freshly initialised network with `inputs` inputs on `device`, its weights drawn from
    /// its own generator seeded by `seed`: burn's initialisers draw from the device's global
    /// generator, lazily, so a network initialised while another thread uses that generator
    /// (two trainings at once, or tests) would not be reproducible. The distribution is burn's
    /// default for [`Linear`] (weights and biases uniform in ±1/√fan-in).
    pub fn init_seeded(&self, inputs: usize, device: &Device, seed: u64) -> Mlp {
        let mut g = StdRng::seed_from_u64(seed);
        let mut linear = |i: usize, o: usize| {
            let k = (1.0 / i as f64).sqrt() as f32;
            let w: Vec<f32> = (0..i * o).map(|_| g.random_range(-k..k)).collect();
            let b: Vec<f32> = (0..o).map(|_| g.random_range(-k..k)).collect();
            Linear {
                weight: Param::from_data(TensorData::new(w, [i, o]), device),
                bias: Some(Param::from_data(TensorData::new(b, [o]), device)),
            }
        };
        let mut width = inputs;
        let mut hidden = Vec::with_capacity(self.hidden.len());
        for &w in &self.hidden {
            hidden.push(linear(width, w));
            width = w;
        }
        Mlp {
            hidden,
            out: linear(width, 2),
            dropout: DropoutConfig::new(self.dropout).init(),
            activations: self.activations.clone(),
        }
    }

    /// A freshly initialised network with `inputs` inputs on `device` (burn's initialisers and
    /// generator; [`MlpConfig::init_seeded`] is what training uses).
    pub fn init(&self, inputs: usize, device: &Device) -> Mlp {
        let mut width = inputs;
        let hidden = self
            .hidden
            .iter()
            .map(|&w| {
                let l = LinearConfig::new(width, w).init(device);
                width = w;
                l
            })
            .collect();
        Mlp {
            hidden,
            out: LinearConfig::new(width, 2).init(device),
            dropout: DropoutConfig::new(self.dropout).init(),
            activations: self.activations.clone(),
        }
    }
}

/// The network. Inputs are standardised features, outputs standardised targets.
#[derive(Module, Debug)]
pub struct Mlp {
    hidden: Vec<Linear>,
    out: Linear,
    dropout: Dropout,
    #[module(skip)]
    activations: Vec<Activation>,
}

impl Mlp {
    /// [batch, inputs] -> [batch, 2].
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        self.out
            .forward(self.dropout.forward(self.hidden_forward(x)))
    }

    /// [`Mlp::forward`] with the dropout given as a tensor: `keep` holds, for each row and unit
    /// of the last hidden layer, 0 (dropped) or 1 / (1 - p) (kept). The training loop draws
    /// these itself (burn's dropout draws each element through its generic random path, about
    /// 6 % of a training step); `None` means no dropout.
    pub fn forward_with_keep(&self, x: Tensor<2>, keep: Option<Tensor<2>>) -> Tensor<2> {
        let x = self.hidden_forward(x);
        self.out.forward(match keep {
            Some(k) => x * k,
            None => x,
        })
    }

    /// The hidden layers and their activations.
    fn hidden_forward(&self, x: Tensor<2>) -> Tensor<2> {
        let mut x = x;
        for (layer, act) in self.hidden.iter().zip(&self.activations) {
            x = layer.forward(x);
            x = match act {
                Activation::Relu => activation::relu(x),
                Activation::Tanh => tanh(x),
            };
        }
        x
    }

    /// Dropout probability before the output layer.
    pub fn dropout_prob(&self) -> f64 {
        self.dropout.prob
    }

    /// Width of the last hidden layer (the one dropout acts on).
    pub fn last_hidden_width(&self) -> usize {
        self.hidden.last().map_or(0, |l| l.weight.val().dims()[1])
    }

    /// The layers in order, each with its activation (`None` for the linear output layer).
    pub(crate) fn layers(&self) -> impl Iterator<Item = (&Linear, Option<Activation>)> {
        self.hidden
            .iter()
            .zip(self.activations.iter().copied().map(Some))
            .chain(std::iter::once((&self.out, None)))
    }
}

/// tanh(x) as 2·sigmoid(2x) − 1 (equal to within f32 rounding, about 1e-7 absolute). burn's own
/// tanh calls the C library's `tanhf` (about 17 ns an element here) in the forward pass and
/// again in the backward pass, where it recomputes the output: with the anchor's 128-wide tanh
/// layer that was a quarter of a training step. Its sigmoid costs a third of that, and the
/// scalar multiply and subtract are cheap element-wise passes.
pub fn tanh(x: Tensor<2>) -> Tensor<2> {
    activation::sigmoid(x.mul_scalar(2.0))
        .mul_scalar(2.0)
        .sub_scalar(1.0)
}

/// RMSE loss: sqrt of the mean squared error over both outputs (the paper's loss; the epsilon
/// keeps the gradient finite at zero error).
pub fn rmse_loss(pred: Tensor<2>, target: Tensor<2>) -> Tensor<1> {
    (pred - target)
        .powi_scalar(2)
        .mean()
        .add_scalar(1e-8)
        .sqrt()
}

/// The sum of squared errors over both outputs of every row: a shard's share of the RMSE loss,
/// from which the training loop forms the batch's loss and gradient when a batch is split
/// across threads.
pub fn squared_error_sum(pred: Tensor<2>, target: Tensor<2>) -> Tensor<1> {
    (pred - target).powi_scalar(2).sum()
}

//! Nesterov SGD (dampening 0, as in PyTorch and burn's `Sgd`) over the network's parameters in
//! plain f32, fused with the sum of the shards' gradients.
//!
//! burn's optimizer takes each parameter through its generic machinery (a path string built
//! twice, a state map, dynamic dispatch) and five tensor operations, each a pass over memory:
//! about 5 % of a training step at batch 256, all on one thread. Here one loop per parameter
//! reads the shards' gradients, the velocity and the weights and writes the velocity and the
//! weights, the parameters spread over the rayon pool's threads. The arithmetic is burn's,
//! operation for operation in f32 (the sum, the scale, `g + m·v`, then `m·v + g`, then
//! `w − lr·out`), so it matches burn's `Sgd` given the same scaled sum bit for bit (the tests
//! check it).

use std::collections::HashMap;

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param, ParamId};
use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};
use rayon::prelude::*;

use crate::model::Mlp;

/// The optimizer's state: the momentum factor and each parameter's velocity.
#[derive(Debug)]
pub(crate) struct Nesterov {
    momentum: f32,
    velocity: HashMap<ParamId, Vec<f32>>,
}

impl Nesterov {
    /// A fresh optimizer: every velocity starts as the parameter's first gradient.
    pub(crate) fn new(momentum: f64) -> Nesterov {
        Nesterov {
            momentum: momentum as f32,
            velocity: HashMap::new(),
        }
    }

    /// One step of learning rate `lr` along `scale` times the sum of `shards` (gradients of the
    /// same model, summed in the order given, then scaled). A parameter no shard has a
    /// gradient for is left as it is. The parameters are updated in parallel, each on one
    /// thread of the current rayon pool, so the thread count changes no bit.
    pub(crate) fn step(
        &mut self,
        lr: f64,
        scale: f32,
        model: Mlp,
        mut shards: Vec<GradientsParams>,
    ) -> Mlp {
        let mut collect = Collect {
            shards: &mut shards,
            jobs: Vec::new(),
        };
        model.visit(&mut collect);
        let jobs: Vec<(Job, Option<Vec<f32>>)> = collect
            .jobs
            .into_iter()
            .map(|j| {
                let v = self.velocity.remove(&j.id);
                (j, v)
            })
            .collect();
        let (m, lr) = (self.momentum, lr as f32);
        let done: Vec<(ParamId, Vec<f32>, Vec<f32>)> = jobs
            .into_par_iter()
            .map(|(job, v)| job.run(m, lr, scale, v))
            .collect();
        let mut updated = HashMap::with_capacity(done.len());
        for (id, w, v) in done {
            self.velocity.insert(id, v);
            updated.insert(id, w);
        }
        model.map(&mut Replace { updated })
    }
}

/// Reads a tensor's values when called (f32 on every backend this crate trains on), so that
/// the copies out of burn run on the threads that need them.
type Values = Box<dyn FnOnce() -> Vec<f32> + Send>;

/// A tensor's values (f32 on every backend this crate trains on).
fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data()
        .try_into_vec::<f32>()
        .expect("the network's parameters and gradients are f32")
}

/// One parameter's update: its weights and its shards' gradients, still in burn.
struct Job {
    id: ParamId,
    weights: Values,
    grads: Vec<Values>,
}

impl Job {
    /// The new weights and velocity, in burn's order of operations: the gradients' sum, the
    /// scale, `g + m·v` (or `g` on the first step), then `w − (m·v + g)·lr`.
    fn run(
        self,
        m: f32,
        lr: f32,
        scale: f32,
        v: Option<Vec<f32>>,
    ) -> (ParamId, Vec<f32>, Vec<f32>) {
        let mut grads = self.grads.into_iter().map(|f| f());
        let mut g = grads.next().expect("a job has a gradient");
        for more in grads {
            g.iter_mut().zip(&more).for_each(|(a, b)| *a += b);
        }
        g.iter_mut().for_each(|a| *a *= scale);
        let mut w = (self.weights)();
        let v = match v {
            Some(mut v) => {
                for ((w, v), g) in w.iter_mut().zip(v.iter_mut()).zip(&g) {
                    *v = *g + *v * m;
                    *w -= (*v * m + *g) * lr;
                }
                v
            }
            None => {
                for (w, g) in w.iter_mut().zip(&g) {
                    *w -= (*g * m + *g) * lr;
                }
                g
            }
        };
        (self.id, w, v)
    }
}

/// The visitor that takes every float parameter with a gradient into a [`Job`].
struct Collect<'a> {
    shards: &'a mut Vec<GradientsParams>,
    jobs: Vec<Job>,
}

impl ModuleVisitor for Collect<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let grads: Vec<Values> = self
            .shards
            .iter_mut()
            .filter_map(|g| g.remove::<D>(param.id))
            .map(|t| Box::new(move || values(t)) as Values)
            .collect();
        if grads.is_empty() {
            return;
        }
        let w = param.val();
        self.jobs.push(Job {
            id: param.id,
            weights: Box::new(move || values(w)),
            grads,
        });
    }
}

/// The mapper that puts the updated weights into the network as fresh trainable leaves.
struct Replace {
    updated: HashMap<ParamId, Vec<f32>>,
}

impl ModuleMapper for Replace {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let (id, tensor, mapper) = param.consume();
        let Some(w) = self.updated.remove(&id) else {
            return Param::from_mapped_value(id, tensor, mapper);
        };
        let (device, shape) = (tensor.device(), tensor.shape());
        let updated = Tensor::<D>::from_data(TensorData::new(w, shape), &device).require_grad();
        Param::from_mapped_value(id, updated, mapper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Activation, MlpConfig, squared_error_sum};
    use burn::optim::momentum::MomentumConfig;
    use burn::optim::{GradientsAccumulator, SgdConfig};
    use rand::{RngExt, SeedableRng, rngs::StdRng};
    use rand_distr::StandardNormal;

    /// Every weight and bias, as bits.
    fn bits(model: &Mlp) -> Vec<u32> {
        let mut w = Vec::new();
        for (l, _) in model.layers() {
            w.extend(values(l.weight.val()).into_iter().map(f32::to_bits));
            if let Some(b) = &l.bias {
                w.extend(values(b.val()).into_iter().map(f32::to_bits));
            }
        }
        w
    }

    fn grads(model: &Mlp, x: &[f32], y: &[f32], dim: usize) -> GradientsParams {
        let device = crate::train::default_device().autodiff();
        let rows = y.len() / 2;
        let x = Tensor::<2>::from_data(TensorData::new(x.to_vec(), [rows, dim]), &device);
        let y = Tensor::<2>::from_data(TensorData::new(y.to_vec(), [rows, 2]), &device);
        let loss = squared_error_sum(model.forward_with_keep(x, None), y).mul_scalar(0.01);
        GradientsParams::from_grads(loss.backward(), model)
    }

    /// Four steps on one shard, then on two shards (burn given the shards' scaled sum), against
    /// burn's Nesterov `Sgd` at a learning rate and scale that change every step: the same
    /// bits.
    #[test]
    fn matches_burns_nesterov_sgd_bit_for_bit() {
        let device = crate::train::default_device().autodiff();
        let cfg = MlpConfig {
            hidden: vec![16, 8],
            activations: vec![Activation::Relu, Activation::Tanh],
            dropout: 0.0,
        };
        let dim = 5;
        let mut rng = StdRng::seed_from_u64(3);
        let mut draw =
            |n: usize| -> Vec<f32> { (0..n).map(|_| rng.sample(StandardNormal)).collect() };
        for shards in [1usize, 2] {
            let mut ours = cfg.init_seeded(dim, &device, 11);
            let mut theirs = ours.clone();
            let mut fused = Nesterov::new(0.9);
            let mut burn = SgdConfig::new()
                .with_momentum(Some(
                    MomentumConfig::new()
                        .with_momentum(0.9)
                        .with_dampening(0.0)
                        .with_nesterov(true),
                ))
                .init();
            for step in 0..4 {
                let lr = 0.05 * 0.7f64.powi(step);
                let batches: Vec<(Vec<f32>, Vec<f32>)> =
                    (0..shards).map(|_| (draw(7 * dim), draw(14))).collect();
                let g_ours = batches
                    .iter()
                    .map(|(x, y)| grads(&ours.clone().fork(&device), x, y, dim))
                    .collect();
                let mut sum = GradientsAccumulator::new();
                for (x, y) in &batches {
                    sum.accumulate(&theirs, grads(&theirs.clone().fork(&device), x, y, dim));
                }
                let scale = 0.3 + step as f32;
                let mut scaled = sum.grads();
                for (l, _) in theirs.layers() {
                    let id = l.weight.id;
                    let g = scaled.remove::<2>(id).unwrap().mul_scalar(scale);
                    scaled.register(id, g);
                    if let Some(b) = &l.bias {
                        let g = scaled.remove::<1>(b.id).unwrap().mul_scalar(scale);
                        scaled.register(b.id, g);
                    }
                }
                ours = fused.step(lr, scale, ours, g_ours);
                theirs = burn.step(lr, theirs, scaled);
                assert_eq!(bits(&ours), bits(&theirs), "{shards} shards, step {step}");
            }
            let initial = bits(&cfg.init_seeded(dim, &device, 11));
            assert_ne!(bits(&ours), initial, "the steps moved the weights");
        }
    }
}

//! [`Detector`]: observation in, the person's floor position out — a geometric estimator or a
//! trained network — with save/load.
//!
//! A saved network is a directory: `detector.json` (kind, feature spec, standardisation,
//! training config, and the weight file's length and FNV-1a checksum) and `model.bpk` (burn's
//! burnpack record). burn's reader may panic on malformed bytes, so loading first compares the
//! file with the recorded length and checksum (a truncated or bit-flipped file is a
//! [`LearnError::Corrupt`] before burn sees it) and, as a last resort for files that pass the
//! checksum yet are not valid burnpack, runs burn's parser under `catch_unwind`.

use std::fmt;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::str::FromStr;

use burn::module::Module;
use burn::store::ModuleRecord;
use burn::tensor::Bytes;
use insideout_env::{Label, Observation};
use serde::{Deserialize, Serialize};

use crate::circle_fit::{CircleFitConfig, fit_circle, floor_hits, pushed_out};
use crate::classed::Classed;
use crate::error::LearnError;
use crate::features::{FeatureSpec, FeatureTable, Layout, Standardiser};
use crate::model::Mlp;
use crate::train::{EpochStats, PlainMlp, TrainConfig, default_device, infer_plain, train};
use insideout_data::Dataset;
use insideout_data::checksum::fnv1a64_hex;

/// Version of `detector.json`'s layout.
pub const DETECTOR_FORMAT_VERSION: u32 = 2;

/// What kind of detector to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DetectorKind {
    /// The mean human hit point pushed out by the body radius along the mean ray.
    PushedOut,
    /// The least-squares circle of the body radius through the floor-projected hits.
    CircleFit,
    /// The same circle fit through the true hit points of the cone rays that returned: a
    /// simulation-only oracle (a single-zone sensor does not know which part of its cone
    /// returned), for comparison with references that use exact hit points.
    OracleCircleFit,
    /// A trained network on a feature layout, with or without the joint angles.
    Network {
        /// Its input.
        layout: Layout,
        /// Whether the six joint angles are part of the input.
        joints: bool,
    },
}

impl DetectorKind {
    /// The paper's detector: the network on 48 distances and 6 joint angles.
    pub const PAPER: DetectorKind = DetectorKind::Network {
        layout: Layout::Paper,
        joints: true,
    };
    /// The default (most accurate measured): a network predicting the circle fit's residual.
    pub const BEST: DetectorKind = DetectorKind::Network {
        layout: Layout::Residual,
        joints: true,
    };

    /// Whether this kind needs training data.
    pub fn is_network(self) -> bool {
        matches!(self, DetectorKind::Network { .. })
    }

    /// The same kind with the joint angles on or off (no effect on geometric kinds).
    pub fn with_joints(self, joints: bool) -> DetectorKind {
        match self {
            DetectorKind::Network { layout, .. } => DetectorKind::Network { layout, joints },
            k => k,
        }
    }
}

impl Default for DetectorKind {
    fn default() -> Self {
        DetectorKind::BEST
    }
}

impl fmt::Display for DetectorKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DetectorKind::PushedOut => f.write_str("pushed-out"),
            DetectorKind::CircleFit => f.write_str("circle-fit"),
            DetectorKind::OracleCircleFit => f.write_str("oracle-circle-fit"),
            DetectorKind::Network { layout, joints } => {
                write!(f, "{layout}{}", if *joints { "" } else { "-no-joints" })
            }
        }
    }
}

impl FromStr for DetectorKind {
    type Err = LearnError;
    /// `pushed-out`, `circle-fit`, or a layout name (`paper`, `hit-points`, `floor-hits`,
    /// `residual`) optionally suffixed `-no-joints`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "pushed-out" => Ok(DetectorKind::PushedOut),
            "circle-fit" => Ok(DetectorKind::CircleFit),
            "oracle-circle-fit" => Ok(DetectorKind::OracleCircleFit),
            _ => {
                let (name, joints) = match s.strip_suffix("-no-joints") {
                    Some(n) => (n, false),
                    None => (s, true),
                };
                let layout = name.parse::<Layout>().map_err(|_| {
                    LearnError::config(
                        "kind",
                        s,
                        "expected pushed-out, circle-fit, oracle-circle-fit, paper, hit-points, floor-hits or \
                         residual (a network kind may end in -no-joints)",
                    )
                })?;
                Ok(DetectorKind::Network { layout, joints })
            }
        }
    }
}

/// A trained network with what it needs to run: feature spec and standardisation.
#[derive(Debug)]
pub struct Network {
    /// The input layout.
    pub spec: FeatureSpec,
    /// Standardisation from the training split.
    pub standardiser: Standardiser,
    /// How it was trained.
    pub config: TrainConfig,
    /// Per-epoch statistics of its training (empty when loaded from a file without them).
    pub history: Vec<EpochStats>,
    /// Training rows per second measured while it trained (0 when loaded).
    pub samples_per_second: f64,
    model: Mlp,
    /// The weights of `model` in plain f32, which inference runs on (see [`PlainMlp`]).
    plain: PlainMlp,
}

impl Network {
    fn new(
        spec: FeatureSpec,
        standardiser: Standardiser,
        config: TrainConfig,
        history: Vec<EpochStats>,
        samples_per_second: f64,
        model: Mlp,
    ) -> Network {
        Network {
            spec,
            standardiser,
            config,
            history,
            samples_per_second,
            plain: PlainMlp::from_mlp(&model),
            model,
        }
    }

    /// The trained burn module (what is saved and loaded).
    pub fn model(&self) -> &Mlp {
        &self.model
    }
}

/// A detector of the person's floor position.
#[derive(Debug)]
pub enum Detector {
    /// [`DetectorKind::PushedOut`].
    PushedOut(CircleFitConfig),
    /// [`DetectorKind::CircleFit`].
    CircleFit(CircleFitConfig),
    /// [`DetectorKind::OracleCircleFit`]: the circle fit tuned for exact hit points; give it
    /// oracle data ([`Dataset::with_true_hits`]).
    OracleCircleFit(CircleFitConfig),
    /// [`DetectorKind::Network`].
    Network(Box<Network>),
}

/// `detector.json`.
#[derive(Serialize, Deserialize)]
struct DetectorFile {
    format_version: u32,
    crate_version: String,
    kind: DetectorKind,
    fit: CircleFitConfig,
    network: Option<NetworkFile>,
}

#[derive(Serialize, Deserialize)]
struct NetworkFile {
    spec: FeatureSpec,
    standardiser: Standardiser,
    config: TrainConfig,
    history: Vec<EpochStats>,
    weights: String,
    weights_bytes: u64,
    weights_fnv1a64: String,
}

impl Detector {
    /// Builds a detector of `kind` for the data's sensors, assuming the body `fit.body` (the
    /// detector's own prior; it is not told the simulated person): geometric kinds need no
    /// training; network kinds train on `train`, keeping the epoch with the best RMSE on `val`.
    pub fn train(
        kind: DetectorKind,
        fit: &CircleFitConfig,
        train_data: Classed<'_>,
        val_data: Classed<'_>,
        cfg: &TrainConfig,
        seed: u64,
    ) -> Result<Detector, LearnError> {
        let fit = *fit;
        fit.validate()?;
        match kind {
            DetectorKind::PushedOut => Ok(Detector::PushedOut(fit)),
            DetectorKind::CircleFit => Ok(Detector::CircleFit(fit)),
            DetectorKind::OracleCircleFit => Ok(Detector::OracleCircleFit(fit.for_true_hits())),
            DetectorKind::Network { layout, joints } => {
                let spec =
                    FeatureSpec::new(layout, joints, &train_data.data().meta.env.sensors, fit);
                let tt = FeatureTable::build(&spec, train_data)?;
                let vt = FeatureTable::build(&spec, val_data)?;
                let t = train(&tt, &vt, cfg, seed)?;
                Ok(Detector::Network(Box::new(Network::new(
                    spec,
                    t.standardiser,
                    cfg.clone(),
                    t.history,
                    t.samples_per_second,
                    t.model,
                ))))
            }
        }
    }

    /// What kind it is.
    pub fn kind(&self) -> DetectorKind {
        match self {
            Detector::PushedOut(_) => DetectorKind::PushedOut,
            Detector::CircleFit(_) => DetectorKind::CircleFit,
            Detector::OracleCircleFit(_) => DetectorKind::OracleCircleFit,
            Detector::Network(n) => DetectorKind::Network {
                layout: n.spec.layout,
                joints: n.spec.joints,
            },
        }
    }

    fn fit_config(&self) -> &CircleFitConfig {
        match self {
            Detector::PushedOut(c) | Detector::CircleFit(c) | Detector::OracleCircleFit(c) => c,
            Detector::Network(n) => &n.spec.fit,
        }
    }

    /// The person's floor position (x, y) in metres, world frame, from `obs` with its readings
    /// classed by `labels` (one per reading: the twin's association); `None` when no reading
    /// is classed as the person, and also when the input does not fit the detector's layout
    /// (use [`Detector::try_predict`] to tell the two apart).
    pub fn predict(&self, obs: &Observation, labels: &[Label]) -> Option<[f32; 2]> {
        self.try_predict(obs, labels).ok().flatten()
    }

    /// [`Detector::predict`], with a [`LearnError::Layout`] for an observation whose sensor count
    /// differs from the one the network was trained on, or classes that are not one per
    /// reading.
    pub fn try_predict(
        &self,
        obs: &Observation,
        labels: &[Label],
    ) -> Result<Option<[f32; 2]>, LearnError> {
        crate::classed::check_frame(obs, labels)?;
        let mut hits = Vec::new();
        match self {
            Detector::PushedOut(c) => {
                floor_hits(obs, labels, c, &mut hits);
                Ok(pushed_out(&hits))
            }
            Detector::CircleFit(c) | Detector::OracleCircleFit(c) => {
                floor_hits(obs, labels, c, &mut hits);
                Ok(pushed_out(&hits).map(|s| fit_circle(&hits, s, c)))
            }
            Detector::Network(n) => {
                let mut x = Vec::with_capacity(n.spec.dim());
                let Some(base) = n.spec.extract(obs, labels, &mut x, &mut hits)? else {
                    return Ok(None);
                };
                n.standardiser.apply(&mut x);
                let y = n.plain.forward_row(&x);
                let d = n.standardiser.unapply_target([y[0], y[1]]);
                Ok(Some([base[0] + d[0], base[1] + d[1]]))
            }
        }
    }

    /// Checks that `data` comes from the sensors this detector was built for.
    pub fn check_data(&self, data: &Dataset) -> Result<(), LearnError> {
        let env = &data.meta.env;
        if let Detector::Network(n) = self {
            if data.sensors() != n.spec.sensors {
                return Err(LearnError::Layout {
                    reason: format!(
                        "the data have {} sensors per frame, the {} network was trained on {}",
                        data.sensors(),
                        n.spec.layout,
                        n.spec.sensors
                    ),
                });
            }
            if env.sensors.scan_range() != n.spec.max_range {
                return Err(LearnError::Layout {
                    reason: format!(
                        "the data's sensors reach {} m, the network was trained for {} m",
                        env.sensors.scan_range(),
                        n.spec.max_range
                    ),
                });
            }
        }
        // The person is not checked: a detector assumes its own body prior and must work on
        // whoever walks in.
        Ok(())
    }

    /// Predictions for every frame of `classed` (`None` where no reading of a frame is classed
    /// as the person), the frames batched through the network (the same numbers as
    /// [`Detector::predict`] frame by frame).
    pub fn predict_dataset(
        &self,
        classed: Classed<'_>,
    ) -> Result<Vec<Option<[f32; 2]>>, LearnError> {
        let data = classed.data();
        self.check_data(data)?;
        let mut out = vec![None; data.len()];
        match self {
            Detector::Network(n) => {
                let mut t = FeatureTable::build(&n.spec, classed)?;
                n.standardiser.apply(&mut t.x);
                let y = infer_plain(&n.plain, &t.x, &n.standardiser);
                for ((&i, b), d) in t.frame.iter().zip(&t.base).zip(y) {
                    out[i] = Some([b[0] + d[0], b[1] + d[1]]);
                }
            }
            _ => {
                let mut obs = Observation::default();
                for (i, o) in out.iter_mut().enumerate() {
                    if classed.sees_person(i) {
                        data.observation_into(i, &mut obs);
                        *o = self.try_predict(&obs, classed.frame(i))?;
                    }
                }
            }
        }
        Ok(out)
    }

    /// Writes `detector.json` (and `model.bpk` for a network) into `dir`, creating it.
    pub fn save(&self, dir: impl AsRef<Path>) -> Result<(), LearnError> {
        let dir = dir.as_ref();
        std::fs::create_dir_all(dir).map_err(|e| LearnError::io(dir, e))?;
        let network = match self {
            Detector::Network(n) => {
                let bytes = n.model.clone().into_record().into_bytes().map_err(|e| {
                    LearnError::Corrupt {
                        path: dir.join("model.bpk"),
                        reason: format!("burn cannot serialise the network: {e:?}"),
                    }
                })?;
                let path = dir.join("model.bpk");
                std::fs::write(&path, &bytes[..]).map_err(|e| LearnError::io(&path, e))?;
                Some(NetworkFile {
                    spec: n.spec,
                    standardiser: n.standardiser.clone(),
                    config: n.config.clone(),
                    history: n.history.clone(),
                    weights: "model.bpk".into(),
                    weights_bytes: bytes.len() as u64,
                    weights_fnv1a64: fnv1a64_hex(&bytes),
                })
            }
            _ => None,
        };
        let file = DetectorFile {
            format_version: DETECTOR_FORMAT_VERSION,
            crate_version: env!("CARGO_PKG_VERSION").into(),
            kind: self.kind(),
            fit: *self.fit_config(),
            network,
        };
        let path = dir.join("detector.json");
        let text = serde_json::to_string_pretty(&file).map_err(|e| LearnError::Json {
            path: path.clone(),
            message: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(|e| LearnError::io(&path, e))
    }

    /// Reads a detector written by [`Detector::save`]. Missing, malformed, truncated or
    /// corrupted files are errors naming the file (and, for a value out of range, the field or
    /// weight tensor), never panics; a forged file whose checksum matches is an error or a
    /// working network, and loading allocates no more than the weight file's size implies
    /// (the weight file is checked against its recorded size before burn reads it).
    pub fn load(dir: impl AsRef<Path>) -> Result<Detector, LearnError> {
        let dir = dir.as_ref();
        let path = dir.join("detector.json");
        let text = std::fs::read_to_string(&path).map_err(|e| LearnError::io(&path, e))?;
        let json_err = |message: String| LearnError::Json {
            path: path.clone(),
            message,
        };
        let file: DetectorFile =
            serde_json::from_str(&text).map_err(|e| json_err(e.to_string()))?;
        if file.format_version != DETECTOR_FORMAT_VERSION {
            return Err(json_err(format!(
                "format version {} (this build reads {DETECTOR_FORMAT_VERSION})",
                file.format_version
            )));
        }
        // The checks name the field as it is spelled in detector.json.
        let field = |section: &str, e: LearnError| json_err(format!("`{section}`: {e}"));
        file.fit.validate().map_err(|e| field("fit", e))?;
        match (file.kind, file.network) {
            (DetectorKind::PushedOut, None) => Ok(Detector::PushedOut(file.fit)),
            (DetectorKind::CircleFit, None) => Ok(Detector::CircleFit(file.fit)),
            (DetectorKind::OracleCircleFit, None) => Ok(Detector::OracleCircleFit(file.fit)),
            (DetectorKind::Network { layout, joints }, Some(nf)) => {
                if nf.spec.layout != layout || nf.spec.joints != joints {
                    return Err(json_err(format!(
                        "kind {} disagrees with the feature spec ({}, joints {})",
                        file.kind, nf.spec.layout, nf.spec.joints
                    )));
                }
                check_network_file(&nf).map_err(json_err)?;
                nf.spec
                    .fit
                    .validate()
                    .map_err(|e| field("network.spec.fit", e))?;
                nf.config
                    .validate()
                    .map_err(|e| field("network.config", e))?;
                let dim = nf.spec.dim();
                let model = load_weights(&path, &dir.join(&nf.weights), &nf, dim)?;
                Ok(Detector::Network(Box::new(Network::new(
                    nf.spec,
                    nf.standardiser,
                    nf.config,
                    nf.history,
                    0.0,
                    model,
                ))))
            }
            (k, _) => Err(json_err(format!(
                "kind {k} {} network section",
                if k.is_network() {
                    "lacks its"
                } else {
                    "has a stray"
                }
            ))),
        }
    }
}

/// The largest weight magnitude a loaded network may have. Training starts from ±1/√fan-in and
/// no network trained here comes near it (the largest weight of a one-epoch network is about
/// 0.1); a larger one is a corrupted or forged file, and would overflow f32 on the way through
/// the layers.
pub const MAX_ABS_WEIGHT: f32 = 1e4;

/// Checks of `detector.json`'s network section that its types cannot express: the sensor
/// count and the standardiser's statistics (one finite mean and positive standard deviation
/// per input), in that order so that the input count is computed without overflow.
fn check_network_file(nf: &NetworkFile) -> Result<(), String> {
    let (spec, st) = (&nf.spec, &nf.standardiser);
    if !(spec.max_range.is_finite() && spec.max_range > 0.0) {
        return Err(format!(
            "`network.spec.max_range` = {} must be positive and finite",
            spec.max_range
        ));
    }
    // Every reading (or slot) contributes at least one input, so a count above the
    // standardiser's length cannot fit it (and `spec.dim()` would overflow for a forged huge
    // count).
    if spec.slot_count() > st.mean.len() {
        return Err(format!(
            "`network.spec.sensors` = {} ({} slots) is more than the standardiser's {} inputs",
            spec.sensors,
            spec.slot_count(),
            st.mean.len()
        ));
    }
    let dim = spec.dim();
    for (name, len) in [("mean", st.mean.len()), ("std", st.std.len())] {
        if len != dim {
            return Err(format!(
                "`network.standardiser.{name}` has {len} entries, the {} layout with {} sensors \
                 has {dim} inputs",
                spec.layout, spec.sensors
            ));
        }
    }
    if let Some(k) = st.mean.iter().position(|m| !m.is_finite()) {
        return Err(format!(
            "`network.standardiser.mean[{k}]` = {} is not finite",
            st.mean[k]
        ));
    }
    if let Some(k) = st.std.iter().position(|s| !(s.is_finite() && *s > 0.0)) {
        return Err(format!(
            "`network.standardiser.std[{k}]` = {} must be positive and finite",
            st.std[k]
        ));
    }
    if !st.target_mean.iter().all(|m| m.is_finite()) {
        return Err(format!(
            "`network.standardiser.target_mean` = {:?} is not finite",
            st.target_mean
        ));
    }
    if !(st.target_scale.is_finite() && st.target_scale > 0.0) {
        return Err(format!(
            "`network.standardiser.target_scale` = {} must be positive and finite",
            st.target_scale
        ));
    }
    Ok(())
}

/// The (name, shape) of every parameter of the network `mlp` on `dim` inputs, as burn names
/// them in the record: `hidden.{i}.weight` `[inputs, outputs]`, `hidden.{i}.bias` `[outputs]`,
/// then `out.weight` and `out.bias` (2 outputs).
fn expected_params(mlp: &crate::model::MlpConfig, dim: usize) -> Vec<(String, Vec<usize>)> {
    let mut v = Vec::with_capacity(2 * mlp.hidden.len() + 2);
    let mut width = dim;
    for (i, &w) in mlp.hidden.iter().enumerate() {
        v.push((format!("hidden.{i}.weight"), vec![width, w]));
        v.push((format!("hidden.{i}.bias"), vec![w]));
        width = w;
    }
    v.push(("out.weight".into(), vec![width, 2]));
    v.push(("out.bias".into(), vec![2]));
    v
}

/// Reads the burnpack weight file at `path` for the network `nf` describes, on `dim` inputs.
///
/// What a forged file could do, and what stops it before burn allocates or panics:
/// - a length or checksum that differs from `detector.json`: [`LearnError::Corrupt`] before
///   the file is read;
/// - an architecture in `detector.json` with more parameters than the weight file can hold (4
///   bytes each): an error before the network is built, so the parameters allocated are
///   bounded by the file's size;
/// - a burnpack header claiming huge tensors: burn checks every tensor's byte range against
///   the file and its shape against the network's, before any tensor is materialised;
/// - a header that burn's parser cannot handle: it runs under `catch_unwind`;
/// - tensors of another dtype (burn loads a record's dtype as is, and inference reads f32), or
///   non-finite or implausibly large weights: an error naming the tensor.
fn load_weights(json: &Path, path: &Path, nf: &NetworkFile, dim: usize) -> Result<Mlp, LearnError> {
    let corrupt = |reason: String| LearnError::Corrupt {
        path: path.to_path_buf(),
        reason,
    };
    let len = std::fs::metadata(path)
        .map_err(|e| LearnError::io(path, e))?
        .len();
    if len != nf.weights_bytes {
        return Err(corrupt(format!(
            "{len} bytes, detector.json records {} (truncated or overwritten)",
            nf.weights_bytes
        )));
    }
    let expected = expected_params(&nf.config.mlp, dim);
    let params: u128 = expected
        .iter()
        .map(|(_, s)| s.iter().map(|&d| d as u128).product::<u128>())
        .sum();
    if params * 4 > len as u128 {
        return Err(LearnError::Json {
            path: json.to_path_buf(),
            message: format!(
                "`network.config.mlp.hidden` = {:?} on {dim} inputs has {params} parameters \
                 ({} bytes of f32), more than the {len} bytes of {}",
                nf.config.mlp.hidden,
                params * 4,
                path.display()
            ),
        });
    }
    let bytes = std::fs::read(path).map_err(|e| LearnError::io(path, e))?;
    if bytes.len() as u64 != nf.weights_bytes {
        return Err(corrupt(format!(
            "{} bytes, detector.json records {} (changed while it was read)",
            bytes.len(),
            nf.weights_bytes
        )));
    }
    if fnv1a64_hex(&bytes) != nf.weights_fnv1a64 {
        return Err(corrupt("checksum differs from detector.json".into()));
    }
    let device = default_device();
    let skeleton = nf.config.mlp.init(dim, &device);
    // The checksum passed, so the bytes are what `save` wrote — or a forgery with a matching
    // checksum; burn could reject (or, on malformed input, panic on) either, hence the guard.
    let loaded = catch_unwind(AssertUnwindSafe(|| {
        ModuleRecord::from_bytes(Bytes::from_bytes_vec(bytes))
            .map_err(|e| format!("{e}"))
            .and_then(|r| skeleton.try_load_record(r).map_err(|e| format!("{e}")))
    }));
    let model = match loaded {
        Ok(Ok(m)) => m,
        Ok(Err(e)) => return Err(corrupt(format!("burn rejected the weights: {e}"))),
        Err(_) => return Err(corrupt("burn panicked while parsing the weights".into())),
    };
    check_weights(&model, &expected).map_err(corrupt)?;
    Ok(model)
}

/// Checks every parameter of a loaded network: the shape `expected` names (burn has checked
/// it too), dtype f32, and finite values of magnitude at most [`MAX_ABS_WEIGHT`]. The error
/// names the tensor (and the first bad element).
fn check_weights(model: &Mlp, expected: &[(String, Vec<usize>)]) -> Result<(), String> {
    let mut want = expected.iter();
    for (l, _) in model.layers() {
        let tensors = [
            Some(l.weight.val().into_data()),
            l.bias.as_ref().map(|b| b.val().into_data()),
        ];
        for data in tensors {
            let (name, shape) = want
                .next()
                .ok_or("the network has more tensors than expected")?;
            let data = data.ok_or_else(|| format!("tensor `{name}` is missing"))?;
            if data.shape().as_slice() != shape.as_slice() {
                return Err(format!(
                    "tensor `{name}` has shape {:?}, the network needs {shape:?}",
                    data.shape().as_slice()
                ));
            }
            let values = data.as_slice::<f32>().map_err(|_| {
                format!(
                    "tensor `{name}` has dtype {:?}, the network needs F32",
                    data.dtype()
                )
            })?;
            if let Some(k) = values
                .iter()
                .position(|w| !(w.is_finite() && w.abs() <= MAX_ABS_WEIGHT))
            {
                return Err(format!(
                    "tensor `{name}` element {k} is {}, outside ±{MAX_ABS_WEIGHT:e}",
                    values[k]
                ));
            }
        }
    }
    match want.next() {
        Some((name, _)) => Err(format!("tensor `{name}` is missing")),
        None => Ok(()),
    }
}

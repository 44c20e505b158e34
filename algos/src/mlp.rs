//! A multi-layer perceptron whose parameters live in one flat candle [`Var`].
//!
//! Layer `l` maps `[B, d_l] → [B, d_{l+1}]` as `x Wₗᵀ + bₗ` (PyTorch's `nn.Linear` layout: `W` is
//! `[out, in]` row-major), followed by the activation on every layer but the last. The flat
//! parameter vector stores, per layer, `W` then `b`.
//!
//! Two implementations of the same function:
//! - **fused** (CPU, the default there): one candle [`CustomOp2`] running the whole forward with
//!   `gemm`, bias and the vectorized activation fused into the output buffer, caching the hidden
//!   activations; its hand-written backward returns the gradient of the flat parameters in one
//!   tensor (the input gets none: inputs are observations). This avoids candle's per-op temporaries
//!   and the scalar ELU;
//! - **composed** candle ops (`matmul`, `broadcast_add`, `elu`/`relu`/`tanh`): any device (CUDA),
//!   and the independent reference the fused gradient is tested against.

use std::sync::{Arc, Mutex};

use candle_core::{CpuStorage, CustomOp2, DType, Device, Layout, Shape, Storage, Tensor, Var};
use gemm::Parallelism;
use rand::Rng;
use rayon::prelude::*;

use crate::error::Result;
use crate::fastmath::Activation;
use crate::init::orthogonal;

/// Position of one layer inside the flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerSlot {
    /// Input width.
    pub inp: usize,
    /// Output width.
    pub out: usize,
    /// Offset of `W` (`out × inp`).
    pub w: usize,
    /// Offset of `b` (`out`).
    pub b: usize,
}

/// Shapes of an MLP: widths and the hidden activation.
#[derive(Debug, Clone, PartialEq)]
pub struct MlpLayout {
    /// Layer widths: input, hidden..., output.
    pub dims: Vec<usize>,
    /// Activation after every hidden layer.
    pub activation: Activation,
    /// Per-layer parameter slots.
    pub slots: Vec<LayerSlot>,
    /// Total parameter count.
    pub n_params: usize,
}

impl MlpLayout {
    /// Layout for `dims = [in, h1, ..., out]` (at least two entries).
    pub fn new(dims: &[usize], activation: Activation) -> Self {
        let mut slots = Vec::with_capacity(dims.len().saturating_sub(1));
        let mut off = 0;
        for pair in dims.windows(2) {
            let (inp, out) = (pair[0], pair[1]);
            slots.push(LayerSlot {
                inp,
                out,
                w: off,
                b: off + inp * out,
            });
            off += inp * out + out;
        }
        Self {
            dims: dims.to_vec(),
            activation,
            slots,
            n_params: off,
        }
    }

    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.dims[0]
    }

    /// Output width.
    pub fn output_dim(&self) -> usize {
        *self.dims.last().unwrap_or(&0)
    }
}

/// An MLP with orthogonally initialized weights and zero biases.
#[derive(Debug, Clone)]
pub struct Mlp {
    layout: Arc<MlpLayout>,
    params: Var,
    fused: bool,
}

impl Mlp {
    /// Builds the MLP on `device`: hidden weights orthogonal with `hidden_gain`, the last layer
    /// with `out_gain`, biases zero. The fused kernel is used on CPU.
    pub fn new(
        dims: &[usize],
        activation: Activation,
        hidden_gain: f32,
        out_gain: f32,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Result<Self> {
        let layout = MlpLayout::new(dims, activation);
        let mut flat = vec![0.0_f32; layout.n_params];
        let last = layout.slots.len().saturating_sub(1);
        for (l, s) in layout.slots.iter().enumerate() {
            let gain = if l == last { out_gain } else { hidden_gain };
            let w = orthogonal(s.out, s.inp, gain, rng);
            flat[s.w..s.w + w.len()].copy_from_slice(&w);
        }
        let params = Var::from_tensor(&Tensor::from_vec(flat, layout.n_params, device)?)?;
        Ok(Self {
            layout: Arc::new(layout),
            params,
            fused: device.is_cpu(),
        })
    }

    /// Chooses the fused CPU kernel (`true`) or composed candle ops (`false`).
    pub fn set_fused(&mut self, fused: bool) {
        self.fused = fused && self.params.device().is_cpu();
    }

    /// The layout.
    pub fn layout(&self) -> &MlpLayout {
        &self.layout
    }

    /// The flat parameter variable (`[n_params]`).
    pub fn params(&self) -> &Var {
        &self.params
    }

    /// Forward pass with autograd: `x` is `[B, in]`, the result `[B, out]`.
    pub fn forward(&self, x: &Tensor) -> Result<Tensor> {
        if self.fused {
            let op = FusedMlp::new(self.layout.clone(), true);
            Ok(x.contiguous()?.apply_op2(self.params.as_tensor(), op)?)
        } else {
            self.forward_composed(x)
        }
    }

    /// Forward pass with composed candle ops (any device; the reference implementation).
    pub fn forward_composed(&self, x: &Tensor) -> Result<Tensor> {
        let p = self.params.as_tensor();
        let mut h = x.clone();
        let last = self.layout.slots.len().saturating_sub(1);
        for (l, s) in self.layout.slots.iter().enumerate() {
            let w = p.narrow(0, s.w, s.inp * s.out)?.reshape((s.out, s.inp))?;
            let b = p.narrow(0, s.b, s.out)?;
            h = h.matmul(&w.t()?)?.broadcast_add(&b)?;
            if l != last {
                h = match self.layout.activation {
                    Activation::Elu => h.elu(1.0)?,
                    Activation::Relu => h.relu()?,
                    Activation::Tanh => h.tanh()?,
                };
            }
        }
        Ok(h)
    }

    /// Inference without a graph: `x` is `[batch, in]` row-major; returns `[batch, out]`.
    pub fn infer(&self, x: &[f32], batch: usize) -> Result<Vec<f32>> {
        let xt = Tensor::from_slice(x, (batch, self.layout.input_dim()), self.params.device())?;
        let y = if self.fused {
            let op = FusedMlp::new(self.layout.clone(), false);
            xt.apply_op2_no_bwd(self.params.as_tensor(), &op)?
        } else {
            self.forward_composed(&xt)?
        };
        Ok(y.flatten_all()?.to_vec1()?)
    }

    /// Per-layer views `(suffix, tensor)`: `"{l}.weight"` `[out, in]` and `"{l}.bias"` `[out]`.
    pub fn named_tensors(&self) -> Result<Vec<(String, Tensor)>> {
        let p = self.params.as_tensor();
        let mut out = Vec::new();
        for (l, s) in self.layout.slots.iter().enumerate() {
            let w = p.narrow(0, s.w, s.inp * s.out)?.reshape((s.out, s.inp))?;
            out.push((format!("{l}.weight"), w));
            out.push((format!("{l}.bias"), p.narrow(0, s.b, s.out)?));
        }
        Ok(out)
    }
}

/// Reads a contiguous CPU f32 tensor's data.
fn with_cpu_f32<R>(t: &Tensor, f: impl FnOnce(&[f32]) -> R) -> candle_core::Result<R> {
    let (storage, layout) = t.storage_and_layout();
    match (&*storage, layout.contiguous_offsets()) {
        (Storage::Cpu(CpuStorage::F32(v)), Some((a, b))) => Ok(f(&v[a..b])),
        _ => Err(candle_core::Error::Msg(
            "fused mlp: expected a contiguous cpu f32 tensor".into(),
        )),
    }
}

fn cpu_slice<'a>(s: &'a CpuStorage, l: &Layout, what: &str) -> candle_core::Result<&'a [f32]> {
    match (s, l.contiguous_offsets()) {
        (CpuStorage::F32(v), Some((a, b))) => Ok(&v[a..b]),
        _ => Err(candle_core::Error::Msg(format!(
            "fused mlp: {what} must be contiguous f32"
        ))),
    }
}

/// The fused MLP as a candle op: `(x [B, in], params [n]) → [B, out]`.
struct FusedMlp {
    layout: Arc<MlpLayout>,
    /// Hidden activations of the forward pass, kept for the backward pass.
    cache: Option<Mutex<Vec<Vec<f32>>>>,
}

impl FusedMlp {
    fn new(layout: Arc<MlpLayout>, keep_activations: bool) -> Self {
        Self {
            layout,
            cache: keep_activations.then(|| Mutex::new(Vec::new())),
        }
    }
}

impl CustomOp2 for FusedMlp {
    fn name(&self) -> &'static str {
        "fused-mlp"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> candle_core::Result<(CpuStorage, Shape)> {
        let x = cpu_slice(s1, l1, "input")?;
        let p = cpu_slice(s2, l2, "params")?;
        let dims = l1.dims();
        if dims.len() != 2 || dims[1] != self.layout.input_dim() || p.len() != self.layout.n_params
        {
            let msg = format!(
                "fused mlp: input {dims:?} does not match layout {:?}",
                self.layout.dims
            );
            return Err(candle_core::Error::Msg(msg));
        }
        let batch = dims[0];
        let (y, hidden) = forward_raw(&self.layout, p, x, batch);
        if let Some(cache) = &self.cache {
            *cache
                .lock()
                .map_err(|_| candle_core::Error::Msg("poisoned cache".into()))? = hidden;
        }
        Ok((
            CpuStorage::F32(y),
            Shape::from((batch, self.layout.output_dim())),
        ))
    }

    fn bwd(
        &self,
        x: &Tensor,
        params: &Tensor,
        _res: &Tensor,
        grad: &Tensor,
    ) -> candle_core::Result<(Option<Tensor>, Option<Tensor>)> {
        let cache = self
            .cache
            .as_ref()
            .ok_or_else(|| candle_core::Error::Msg("no cache".into()))?;
        let hidden = cache
            .lock()
            .map_err(|_| candle_core::Error::Msg("poisoned cache".into()))?;
        let grad = grad.contiguous()?;
        let batch = x.dim(0)?;
        let g = with_cpu_f32(x, |xs| {
            with_cpu_f32(params, |ps| {
                with_cpu_f32(&grad, |gs| {
                    backward_raw(&self.layout, ps, xs, &hidden, gs, batch)
                })
            })
        })????;
        let n = g.len();
        Ok((None, Some(Tensor::from_vec(g, n, params.device())?)))
    }
}

fn parallelism(m: usize, n: usize, k: usize) -> Parallelism {
    if m * n * k >= 1 << 18 {
        Parallelism::Rayon(rayon::current_num_threads())
    } else {
        Parallelism::None
    }
}

/// A strided read-only matrix view: element `(i, j)` at `data[i * rs + j * cs]`.
#[derive(Clone, Copy)]
struct View<'a> {
    data: &'a [f32],
    rs: usize,
    cs: usize,
}

impl View<'_> {
    fn covers(&self, rows: usize, cols: usize) -> bool {
        rows == 0 || cols == 0 || (rows - 1) * self.rs + (cols - 1) * self.cs < self.data.len()
    }
}

/// `dst[m × n] (row-major) = [dst +] lhs[m × k] · rhs[k × n]`.
fn matmul(m: usize, n: usize, k: usize, dst: &mut [f32], acc: bool, lhs: View, rhs: View) {
    assert!(
        dst.len() >= m * n && lhs.covers(m, k) && rhs.covers(k, n),
        "matmul bounds"
    );
    if m == 0 || n == 0 {
        return;
    }
    if k == 0 {
        if !acc {
            dst[..m * n].fill(0.0);
        }
        return;
    }
    // SAFETY: every index gemm touches lies inside the slices (checked by `covers` above), the
    // destination is exclusively borrowed and does not alias the inputs.
    unsafe {
        gemm::gemm(
            m,
            n,
            k,
            dst.as_mut_ptr(),
            1,
            n as isize,
            acc,
            lhs.data.as_ptr(),
            lhs.cs as isize,
            lhs.rs as isize,
            rhs.data.as_ptr(),
            rhs.cs as isize,
            rhs.rs as isize,
            1.0,
            1.0,
            false,
            false,
            false,
            parallelism(m, n, k),
        );
    }
}

/// Rows per parallel chunk for elementwise work.
const ROWS_PER_TASK: usize = 64;

/// Forward: returns the output `[B, out]` and the hidden activations (post-activation).
pub(crate) fn forward_raw(
    layout: &MlpLayout,
    p: &[f32],
    x: &[f32],
    batch: usize,
) -> (Vec<f32>, Vec<Vec<f32>>) {
    let last = layout.slots.len() - 1;
    let mut hidden: Vec<Vec<f32>> = Vec::with_capacity(last);
    let mut out = Vec::new();
    for (l, s) in layout.slots.iter().enumerate() {
        let input = if l == 0 { x } else { hidden[l - 1].as_slice() };
        let mut z = vec![0.0_f32; batch * s.out];
        let bias = &p[s.b..s.b + s.out];
        let act = (l != last).then_some(layout.activation);
        z.par_chunks_mut(s.out * ROWS_PER_TASK).for_each(|rows| {
            rows.chunks_exact_mut(s.out)
                .for_each(|r| r.copy_from_slice(bias));
        });
        let lhs = View {
            data: input,
            rs: s.inp,
            cs: 1,
        };
        let rhs = View {
            data: &p[s.w..s.w + s.inp * s.out],
            rs: 1,
            cs: s.inp,
        }; // Wᵀ
        matmul(batch, s.out, s.inp, &mut z, true, lhs, rhs);
        if let Some(a) = act {
            z.par_chunks_mut(s.out * ROWS_PER_TASK)
                .for_each(|c| a.apply(c));
            hidden.push(z);
        } else {
            out = z;
        }
    }
    (out, hidden)
}

/// Backward: gradient of the flat parameters given `grad_out = dL/dy` (`[B, out]`).
pub(crate) fn backward_raw(
    layout: &MlpLayout,
    p: &[f32],
    x: &[f32],
    hidden: &[Vec<f32>],
    grad_out: &[f32],
    batch: usize,
) -> candle_core::Result<Vec<f32>> {
    if hidden.len() + 1 != layout.slots.len() {
        return Err(candle_core::Error::Msg(
            "fused mlp: backward without a forward cache".into(),
        ));
    }
    let mut grads = vec![0.0_f32; layout.n_params];
    let mut g = grad_out.to_vec();
    for (l, s) in layout.slots.iter().enumerate().rev() {
        let input = if l == 0 { x } else { hidden[l - 1].as_slice() };
        // dW = gᵀ · input : [out, B] · [B, inp]
        let (gw, rest) = grads[s.w..].split_at_mut(s.inp * s.out);
        let lhs = View {
            data: &g,
            rs: 1,
            cs: s.out,
        };
        let rhs = View {
            data: input,
            rs: s.inp,
            cs: 1,
        };
        matmul(s.out, s.inp, batch, gw, false, lhs, rhs);
        column_sums(&g, s.out, &mut rest[..s.out]);
        if l > 0 {
            // g_prev = g · W : [B, out] · [out, inp], then times act'(hidden).
            let mut gp = vec![0.0_f32; batch * s.inp];
            let lhs = View {
                data: &g,
                rs: s.out,
                cs: 1,
            };
            let rhs = View {
                data: &p[s.w..s.w + s.inp * s.out],
                rs: s.inp,
                cs: 1,
            };
            matmul(batch, s.inp, s.out, &mut gp, false, lhs, rhs);
            let act = layout.activation;
            gp.par_chunks_mut(s.inp * ROWS_PER_TASK)
                .zip(input.par_chunks(s.inp * ROWS_PER_TASK))
                .for_each(|(gc, yc)| act.grad_from_output(yc, gc));
            g = gp;
        }
    }
    Ok(grads)
}

/// `out[j] = Σ_i g[i, j]`, in a fixed reduction order (deterministic for any thread count).
fn column_sums(g: &[f32], cols: usize, out: &mut [f32]) {
    let partial: Vec<Vec<f32>> = g
        .par_chunks(cols * 256)
        .map(|chunk| {
            let mut acc = vec![0.0_f32; cols];
            for row in chunk.chunks_exact(cols) {
                acc.iter_mut().zip(row).for_each(|(a, v)| *a += v);
            }
            acc
        })
        .collect();
    out.fill(0.0);
    for acc in &partial {
        out.iter_mut().zip(acc).for_each(|(o, a)| *o += a);
    }
}

/// Dtype used for all networks.
pub const DTYPE: DType = DType::F32;

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn grads_of(mlp: &Mlp, x: &Tensor, composed: bool) -> Vec<f32> {
        let y = if composed {
            mlp.forward_composed(x)
        } else {
            mlp.forward(x)
        }
        .expect("fwd");
        // A loss touching every output with different weights.
        let w = Tensor::arange(0.0_f32, y.elem_count() as f32, x.device())
            .and_then(|t| t.reshape(y.shape()))
            .and_then(|t| t.affine(0.01, -0.3))
            .expect("weights");
        let loss = (y.sqr().expect("sqr") * w)
            .and_then(|t| t.sum_all())
            .expect("loss");
        let gs = loss.backward().expect("bwd");
        gs.get(mlp.params().as_tensor())
            .expect("grad")
            .to_vec1()
            .expect("vec")
    }

    #[test]
    fn fused_matches_composed_forward_and_gradient() {
        for act in [Activation::Elu, Activation::Relu, Activation::Tanh] {
            let mut rng = ChaCha8Rng::seed_from_u64(7);
            let mlp = Mlp::new(&[5, 16, 8, 3], act, 1.4, 0.5, &mut rng, &Device::Cpu).expect("mlp");
            let xs: Vec<f32> = (0..37 * 5)
                .map(|i| ((i * 7919) % 101) as f32 / 25.0 - 2.0)
                .collect();
            let x = Tensor::from_vec(xs.clone(), (37, 5), &Device::Cpu).expect("x");
            let a = mlp
                .forward(&x)
                .and_then(|t| Ok(t.flatten_all()?.to_vec1::<f32>()?));
            let b = mlp
                .forward_composed(&x)
                .and_then(|t| Ok(t.flatten_all()?.to_vec1::<f32>()?));
            let (a, b) = (a.expect("fused"), b.expect("composed"));
            let inf = mlp.infer(&xs, 37).expect("infer");
            for ((u, v), w) in a.iter().zip(&b).zip(&inf) {
                assert!((u - v).abs() < 1e-5 && u == w, "{act:?}: {u} vs {v} vs {w}");
            }
            let ga = grads_of(&mlp, &x, false);
            let gb = grads_of(&mlp, &x, true);
            let scale = gb.iter().fold(0.0_f32, |m, v| m.max(v.abs()));
            for (i, (u, v)) in ga.iter().zip(&gb).enumerate() {
                assert!(
                    (u - v).abs() < 1e-4 * scale.max(1.0),
                    "{act:?} param {i}: {u} vs {v}"
                );
            }
        }
    }

    #[test]
    fn layout_counts_parameters() {
        // The benchmark networks: 200-512-256-128-19 and 200-512-256-128-1 (rsl_rl sizes).
        let a = MlpLayout::new(&[200, 512, 256, 128, 19], Activation::Elu);
        let c = MlpLayout::new(&[200, 512, 256, 128, 1], Activation::Elu);
        assert_eq!(a.n_params + 19 + c.n_params, 536_871);
        assert_eq!(
            a.slots[1],
            LayerSlot {
                inp: 512,
                out: 256,
                w: 102_912,
                b: 102_912 + 131_072
            }
        );
    }
}

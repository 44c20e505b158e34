//! Times one PPO mini-batch update (batch 4096; actor 200→512→256→128→19 ELU with a
//! state-independent log-std, critic 200→512→256→128→1 ELU; 536,871 parameters): forward,
//! Gaussian log-prob and entropy, clipped surrogate + clipped value loss + 0.01·entropy, backward,
//! global grad-norm clip at 1.0, Adam. The same update as `benchmarks/torch_compare.py`.
//!
//! `cargo bench -p interplay-algos --bench ppo_update` prints `name median_ms min_ms` lines for
//! the fused CPU MLP and for composed candle ops. Env: `BENCH_REPS` (default 20).

use std::time::Instant;

use candle_core::{Device, Tensor};
use interplay_algos::config::NetworkConfig;
use interplay_algos::distributions::{entropy, log_prob};
use interplay_algos::loss::{LossCoefs, LossInputs, ppo_loss};
use interplay_algos::optim::{Adam, clip_grad_norm, collect_grads};
use interplay_algos::policy::{ActorCritic, NetDims};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

const B: usize = 4096;
const OBS: usize = 200;
const ACT: usize = 19;

struct Batch {
    obs: Tensor,
    actions: Tensor,
    old_lp: Tensor,
    adv: Tensor,
    old_v: Tensor,
    ret: Tensor,
    mask: Tensor,
}

fn randn(rng: &mut ChaCha8Rng, n: usize, scale: f32) -> Vec<f32> {
    (0..n)
        .map(|_| scale * rng.sample::<f32, _>(rand_distr::StandardNormal))
        .collect()
}

fn batch(rng: &mut ChaCha8Rng) -> candle_core::Result<Batch> {
    let d = Device::Cpu;
    Ok(Batch {
        obs: Tensor::from_vec(randn(rng, B * OBS, 1.0), (B, OBS), &d)?,
        actions: Tensor::from_vec(randn(rng, B * ACT, 1.0), (B, ACT), &d)?,
        old_lp: Tensor::from_vec(randn(rng, B, 1.0), B, &d)?.affine(1.0, -26.0)?,
        adv: Tensor::from_vec(randn(rng, B, 1.0), B, &d)?,
        old_v: Tensor::from_vec(randn(rng, B, 1.0), B, &d)?,
        ret: Tensor::from_vec(randn(rng, B, 1.0), B, &d)?,
        mask: Tensor::ones(B, candle_core::DType::F32, &d)?,
    })
}

fn update(ac: &ActorCritic, opt: &mut Adam, b: &Batch) -> interplay_algos::error::Result<f32> {
    let mean = ac.forward_means(&b.obs, B)?;
    let ls = ac.log_stds[0].as_tensor();
    let lp = log_prob(&b.actions, &mean, ls)?;
    let ent = entropy(ls)?;
    let v = ac.forward_values(&b.obs, B)?;
    let inp = LossInputs {
        log_probs: &lp,
        old_log_probs: &b.old_lp,
        advantages: &b.adv,
        values: &v,
        old_values: &b.old_v,
        returns: &b.ret,
        mask: &b.mask,
        entropy: &ent,
    };
    let coefs = LossCoefs {
        clip: 0.2,
        clip_value: true,
        value_coef: 1.0,
        entropy_coef: 0.01,
    };
    let loss = ppo_loss(&inp, coefs)?;
    let grads = loss.total.backward()?;
    let mut g = collect_grads(&grads, opt.vars())?;
    clip_grad_norm(&mut g, 1.0);
    opt.apply(&g)?;
    Ok(loss.total.to_scalar::<f32>()?)
}

fn time(name: &str, fused: bool, reps: usize) -> interplay_algos::error::Result<()> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let cfg = NetworkConfig::default(); // 512-256-128 ELU
    let dims = NetDims {
        actor_in: OBS,
        critic_in: OBS,
        act: ACT,
    };
    let mut ac = ActorCritic::new(&cfg, 1, dims, &mut rng, &Device::Cpu)?;
    ac.actors
        .iter_mut()
        .chain(ac.critics.iter_mut())
        .for_each(|m| m.set_fused(fused));
    let n_params: usize = ac.vars().iter().map(|v| v.elem_count()).sum();
    assert_eq!(n_params, 536_871);
    let mut opt = Adam::new(ac.vars(), 1e-4, 1e-8);
    let b = batch(&mut rng)?;
    for _ in 0..3 {
        update(&ac, &mut opt, &b)?;
    }
    let mut ms: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            update(&ac, &mut opt, &b).map(|_| t.elapsed().as_secs_f64() * 1e3)
        })
        .collect::<Result<_, _>>()?;
    ms.sort_by(f64::total_cmp);
    println!("{name} {:.2} {:.2}", ms[ms.len() / 2], ms[0]);
    let x = b.obs.flatten_all()?.to_vec1::<f32>()?;
    let mut fwd: Vec<f64> = (0..reps)
        .map(|_| {
            let t = Instant::now();
            let a = ac.infer_means(&x, B).and_then(|_| ac.infer_values(&x, B));
            a.map(|_| t.elapsed().as_secs_f64() * 1e3)
        })
        .collect::<Result<_, _>>()?;
    fwd.sort_by(f64::total_cmp);
    println!(
        "{name}_forward_only {:.2} {:.2}",
        fwd[fwd.len() / 2],
        fwd[0]
    );
    Ok(())
}

fn main() -> interplay_algos::error::Result<()> {
    let reps = std::env::var("BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let threads = rayon::current_num_threads();
    println!("# ppo minibatch update, batch {B}, {threads} threads: name median_ms min_ms");
    time("candle_fused_update", true, reps)?;
    if std::env::var_os("BENCH_SKIP_COMPOSED").is_none() {
        time("candle_composed_update", false, reps.min(10))?;
    }
    Ok(())
}

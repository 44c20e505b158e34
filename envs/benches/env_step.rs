//! Env control steps/s (observations and rewards included) vs raw physics of the same scenes.
//! Run: `cargo bench -p interplay-envs`.

fn main() {
    for threads in [1, 2] {
        let opts = interplay_envs::bench::BenchEnvOptions {
            n_envs: 4,
            steps: 150,
            threads: Some(threads),
        };
        match interplay_envs::bench::bench_env(&opts) {
            Ok(r) => println!(
                "threads {threads}: env {:.0} steps/s, raw physics {:.0} steps/s, overhead {:.1} % (in-step {:.1} %), dims {:?}",
                r.env_steps_per_s,
                r.physics_steps_per_s,
                r.overhead_pct,
                r.in_step_overhead_pct,
                r.dims
            ),
            Err(e) => eprintln!("bench failed: {e}"),
        }
    }
}

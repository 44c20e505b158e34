//! Retargeting throughput: `cargo bench -p interplay-retarget` (release build, paper-default
//! iteration counts: shape fit 3000, motion fit 500).

use interplay_retarget::bench::{run, table};
use interplay_retarget::{Method, RetargetContext, RetargetParams};

fn main() {
    let ctx = RetargetContext::h1_builtin();
    let params = RetargetParams::default();
    match run(
        &ctx,
        &params,
        &Method::all(),
        &["hug", "handshake", "linked_arms"],
        3.0,
    ) {
        Ok(rows) => println!("{}", table(&rows)),
        Err(e) => eprintln!("benchmark failed: {e}"),
    }
}

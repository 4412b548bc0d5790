//! What one pass of the thread team costs beyond its work: two threads
//! each run one chunk of a given number of multiply-adds, 100 000 passes,
//! against one chunk run alone on the calling thread.
//!
//! ```text
//! cargo run --release -p sim --example pass_latency
//! ```
//!
//! Prints per amount of work the time of a pass, of one chunk alone, and
//! their difference (the pass's overhead: publishing it, the helper seeing
//! it, the caller seeing the helper's "done").

use std::time::{Duration, Instant};

fn main() {
    let team = sim::team::Team::get(2);
    let mut busy = [Duration::ZERO; 2];
    let passes = 100_000;
    for work in [0usize, 1000, 10_000] {
        let chunk = |c: usize| {
            let mut x = c as f64;
            for _ in 0..work {
                x = x * 1.000_000_1 + 1e-9;
            }
            std::hint::black_box(x);
        };
        let t = Instant::now();
        for _ in 0..passes {
            team.run_split(&[0, 1, 2], &chunk, &mut busy);
        }
        let pass = t.elapsed().as_secs_f64() / passes as f64;
        let t = Instant::now();
        for _ in 0..passes {
            chunk(0);
        }
        let alone = t.elapsed().as_secs_f64() / passes as f64;
        println!(
            "{work} multiply-adds a chunk: a pass of two chunks {:.2} µs, one chunk alone {:.2} µs, overhead {:.2} µs",
            pass * 1e6,
            alone * 1e6,
            (pass - alone) * 1e6
        );
    }
}

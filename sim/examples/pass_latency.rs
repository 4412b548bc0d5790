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
//! it, the caller seeing the helper's "done"); then the machine's floor
//! under it: the round trip of one cache line between two cores (two
//! threads taking turns to write one counter, each waiting for the
//! other's write).

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Round trips of one cache line between two threads: ns each.
fn line_round_trip(trips: u64) -> f64 {
    #[repr(align(128))]
    struct Line(AtomicU64);
    let line = Line(AtomicU64::new(0));
    let turn = |parity: u64| {
        for k in 0..trips {
            let mine = 2 * k + parity;
            while line.0.load(Ordering::Acquire) != mine {
                std::hint::spin_loop();
            }
            line.0.store(mine + 1, Ordering::Release);
        }
    };
    let t = Instant::now();
    std::thread::scope(|s| {
        s.spawn(|| turn(1));
        turn(0);
    });
    t.elapsed().as_secs_f64() / trips as f64 * 1e9
}

fn main() {
    let team = sim::par::team::Team::get(2);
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
    for _ in 0..3 {
        println!(
            "a cache line's round trip between two cores: {:.0} ns",
            line_round_trip(1_000_000)
        );
    }
}

//! Shared by the property tests.

/// The proptest seed: fixed (1) so that CI runs the same cases every time;
/// `PROPTEST_RNG_SEED=random` explores others, `PROPTEST_RNG_SEED=N` replays seed N.
pub fn seed() -> proptest::test_runner::RngSeed {
    match std::env::var("PROPTEST_RNG_SEED").as_deref() {
        Ok("random") => proptest::test_runner::RngSeed::Random,
        Ok(s) => s
            .parse()
            .map(proptest::test_runner::RngSeed::Fixed)
            .unwrap_or(proptest::test_runner::RngSeed::Fixed(1)),
        Err(_) => proptest::test_runner::RngSeed::Fixed(1),
    }
}

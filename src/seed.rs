//! Seeding: every random draw of a run comes from [`rng_for`]`(seed, stream, counter)`, a
//! hash of the run's seed, the draw's purpose (a stream number) and a counter (episode,
//! update, candidate). A resumed run, a parallel tune and a sweep point therefore repeat
//! exactly what a sequential, uninterrupted run draws. Below every module that draws.
//!
//! Streams in use: 1 agent update noise, 2 episode seeds, 3 exploration, 4 minibatches,
//! 5 episode set-up, 6-9 tests and benches, 11 tuning generations.

use rand::SeedableRng;
use rand::rngs::StdRng;

/// Deterministic RNG for one use: a hash of (seed, stream, counter).
pub fn rng_for(seed: u64, stream: u64, counter: u64) -> StdRng {
    let mut x = seed
        ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ counter.wrapping_mul(0xD1B5_4A32_D192_ED03);
    x = (x ^ (x >> 33)).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
    x ^= x >> 33;
    StdRng::seed_from_u64(x)
}

#[cfg(test)]
mod tests {
    use super::rng_for;
    use rand::Rng;

    #[test]
    fn streams_and_counters_give_different_repeatable_draws() {
        let a = rng_for(1, 2, 3).random::<u64>();
        assert_eq!(a, rng_for(1, 2, 3).random::<u64>());
        assert_ne!(a, rng_for(1, 2, 4).random::<u64>());
        assert_ne!(a, rng_for(1, 3, 3).random::<u64>());
        assert_ne!(a, rng_for(2, 2, 3).random::<u64>());
    }
}

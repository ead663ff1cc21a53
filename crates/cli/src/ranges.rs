//! The documented ranges of the numeric flags, checked by clap while parsing, so a value
//! out of range is exit 2 with a message naming the flag and the range (never a panic or
//! an allocation the machine cannot make).

use std::fmt::Display;
use std::str::FromStr;

/// Most FMT* samples per navigation subgoal (`--fmt-samples` of `plan` and `execute`);
/// a failing subgoal grows its budget up to 8 times that. The façade's limit, which
/// Python's `plan` and `execute` meet too.
pub use limp_pipeline::MAX_FMT_SAMPLES;
/// Most samples of one `limp fmt` run (`--samples`).
pub const MAX_BENCH_SAMPLES: usize = 1_000_000;
/// Most k-nearest neighbour entries of one `limp fmt` run (samples times k, 4 bytes
/// each: 1 GiB).
pub const MAX_NEIGHBOUR_ENTRIES: usize = 1 << 28;
/// Largest FMT* radius multiplier η (`limp fmt --radius-multiplier`).
pub const MAX_RADIUS_MULTIPLIER: f64 = 10.0;
/// Longest `limp fmt --time-limit`, seconds (a day).
pub const MAX_TIME_LIMIT: f64 = 86_400.0;
/// Longest `--llm-timeout`, seconds (an hour).
pub const MAX_LLM_TIMEOUT: f64 = 3_600.0;
/// Largest θ, `plan --near`, metres (the largest scene extent).
pub const MAX_NEAR: f64 = limp_scene_io::scene::MAX_EXTENT;

/// A clap value parser accepting numbers greater than zero and at most `max`: a count
/// from 1, or a finite positive length or duration (NaN and infinity are refused).
pub fn positive_up_to<T>(
    max: T,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static
where
    T: FromStr + PartialOrd + Default + Display + Copy + Send + Sync + 'static,
    T::Err: Display,
{
    move |text: &str| {
        let range = format!("must be greater than 0 and at most {max}");
        match text.trim().parse::<T>() {
            Ok(value) if value > T::default() && value <= max => Ok(value),
            Ok(_) => Err(range),
            Err(e) => Err(format!("not a number of this kind ({e}); it {range}")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_lengths_are_checked_against_both_ends() {
        let count = positive_up_to(MAX_FMT_SAMPLES);
        assert_eq!(count("2000"), Ok(2000));
        assert_eq!(count("100000"), Ok(MAX_FMT_SAMPLES));
        for bad in ["0", "100001", "2305843009213693952"] {
            let err = count(bad).unwrap_err();
            assert_eq!(err, "must be greater than 0 and at most 100000");
        }
        let err = count("1e3").unwrap_err();
        assert_eq!(
            err,
            "not a number of this kind (invalid digit found in string); it must be greater than 0 and at most 100000"
        );
        let seconds = positive_up_to(MAX_LLM_TIMEOUT);
        assert_eq!(seconds("0.5"), Ok(0.5));
        for bad in ["0", "-1", "1e20", "NaN", "inf"] {
            let err = seconds(bad).unwrap_err();
            assert_eq!(err, "must be greater than 0 and at most 3600", "{bad}");
        }
    }
}

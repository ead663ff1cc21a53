//! The grounding options `limp ground`, `limp plan` and `limp verify` share: the frame
//! comparators read directions in and the comparator thresholds, parsed into the
//! façade's [`Options`].

use anyhow::Context;
use limp_pipeline::{FrameChoice, Options};

/// The frame comparator directions are read in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrameArg {
    /// The robot's start pose (REP-103: x forward, y left, z up).
    Viewer,
    /// The scene's map frame.
    Map,
}

/// `--frame` and `--comparator-threshold`.
#[derive(Debug, Clone, clap::Args)]
pub struct GroundingArgs {
    /// Where "left", "in front" and "above" are read.
    #[arg(long, value_enum, default_value_t = FrameArg::Viewer)]
    pub frame: FrameArg,
    /// Override a comparator threshold, metres (repeatable): `isleftof=0.2`. Names:
    /// isbetween, isabove, isbelow, isleftof, isrightof, isinfrontof, isbehind, isnextto,
    /// direction_range, nextto_center_distance, footprint_margin, footprint_radius.
    #[arg(long = "comparator-threshold", value_name = "NAME=VALUE")]
    pub comparator_threshold: Vec<String>,
    /// Refuse instead of guessing: no nearest matches for relations that hold for no
    /// candidate, and no plan when a singular referent ("the table") matches several
    /// objects (exit 1).
    #[arg(long)]
    pub strict: bool,
}

impl GroundingArgs {
    /// The default options with this frame and these thresholds.
    pub fn options(&self) -> anyhow::Result<Options> {
        let mut options = Options {
            frame: match self.frame {
                FrameArg::Viewer => FrameChoice::Viewer,
                FrameArg::Map => FrameChoice::Map,
            },
            strict: self.strict,
            ..Options::default()
        };
        for assignment in &self.comparator_threshold {
            options
                .comparators
                .set_from_str(assignment)
                .context("bad --comparator-threshold")?;
        }
        Ok(options)
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        grounding: super::GroundingArgs,
    }

    #[test]
    fn help_lists_every_threshold_name() {
        let help = Cli::command().render_long_help().to_string();
        for name in limp_crd::ComparatorConfig::NAMES {
            assert!(help.contains(name), "--help does not list {name}:\n{help}");
        }
        assert!(help.contains("--strict"));
    }
}

//! Comparator thresholds (`docs/grounding.md`): one struct with the documented defaults and a
//! by-name setter for `--comparator-threshold name=value`.

use crate::error::Error;

/// Thresholds of the eight comparators, in metres.
///
/// Strictness follows `docs/grounding.md`: "by more than t" is strict (`>`), "within
/// t" and "≤ t" are inclusive (`≤`). So with the default `isleftof = 0.1`, an object
/// exactly 0.1 m to the left is *not* left of; one exactly 1.0 m from the segment *is*
/// between.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComparatorConfig {
    /// `isbetween`: largest distance from the segment between the two arguments (`≤`).
    /// Default 1.0.
    pub isbetween: f64,
    /// `isabove`: z must exceed the argument's z by more than this (`>`). Default 0.05.
    pub isabove: f64,
    /// `isbelow`: z must be below the argument's z by more than this (`>`). Default 0.05.
    pub isbelow: f64,
    /// `isleftof`: y must exceed the argument's y by more than this (`>`). Default 0.1.
    pub isleftof: f64,
    /// `isrightof`: y must be below the argument's y by more than this (`>`). Default 0.1.
    pub isrightof: f64,
    /// `isinfrontof`: x must be below the argument's x by more than this (`>`). Default 0.1.
    pub isinfrontof: f64,
    /// `isbehind`: x must exceed the argument's x by more than this (`>`). Default 0.1.
    pub isbehind: f64,
    /// `isnextto`: largest gap between the two boxes (`≤`). Default 0.5.
    pub isnextto: f64,
    /// g of `isleftof`/`isrightof`/`isinfrontof`/`isbehind`: largest planar gap between
    /// the two boxes (centre-to-box or centre distance where a box is missing) (`≤`), so
    /// that "the chair right of the desk" is a chair at that desk. Default 2.0.
    pub direction_range: f64,
    /// `isnextto` where neither instance has a box: largest centre distance (`≤`).
    /// Default 1.0.
    pub nextto_center_distance: f64,
    /// `isabove`/`isbelow` footprint: the argument's box is grown by this much on every
    /// side in the plane before testing whether the centre lies over it (`≤`). Default 0.1.
    pub footprint_margin: f64,
    /// `isabove`/`isbelow` footprint where the argument has no box: largest planar centre
    /// distance (`≤`). Default 0.5.
    pub footprint_radius: f64,
}

impl Default for ComparatorConfig {
    fn default() -> Self {
        Self {
            isbetween: 1.0,
            isabove: 0.05,
            isbelow: 0.05,
            isleftof: 0.1,
            isrightof: 0.1,
            isinfrontof: 0.1,
            isbehind: 0.1,
            isnextto: 0.5,
            direction_range: 2.0,
            nextto_center_distance: 1.0,
            footprint_margin: 0.1,
            footprint_radius: 0.5,
        }
    }
}

impl ComparatorConfig {
    /// The names [`ComparatorConfig::set`] accepts, in documentation order.
    pub const NAMES: [&'static str; 12] = [
        "isbetween",
        "isabove",
        "isbelow",
        "isleftof",
        "isrightof",
        "isinfrontof",
        "isbehind",
        "isnextto",
        "direction_range",
        "nextto_center_distance",
        "footprint_margin",
        "footprint_radius",
    ];

    fn slot(&mut self, name: &str) -> Option<&mut f64> {
        Some(match name {
            "isbetween" => &mut self.isbetween,
            "isabove" => &mut self.isabove,
            "isbelow" => &mut self.isbelow,
            "isleftof" => &mut self.isleftof,
            "isrightof" => &mut self.isrightof,
            "isinfrontof" => &mut self.isinfrontof,
            "isbehind" => &mut self.isbehind,
            "isnextto" => &mut self.isnextto,
            "direction_range" => &mut self.direction_range,
            "nextto_center_distance" => &mut self.nextto_center_distance,
            "footprint_margin" => &mut self.footprint_margin,
            "footprint_radius" => &mut self.footprint_radius,
            _ => return None,
        })
    }

    /// The tolerance band of graded relations (`docs/semantics.md`): the same thresholds
    /// with `isnextto` (and its centre distance) and the directional range doubled.
    #[must_use]
    pub fn tolerance_band(&self) -> Self {
        Self {
            isnextto: 2.0 * self.isnextto,
            nextto_center_distance: 2.0 * self.nextto_center_distance,
            direction_range: 2.0 * self.direction_range,
            ..*self
        }
    }

    /// Whether [`ComparatorConfig::tolerance_band`] loosens `comparator`: `isnextto` and
    /// the four directions (through their range); the others keep their thresholds.
    pub fn band_widens(comparator: limp_ltl::Comparator) -> bool {
        use limp_ltl::Comparator::{IsBehind, IsInFrontOf, IsLeftOf, IsNextTo, IsRightOf};
        matches!(
            comparator,
            IsNextTo | IsLeftOf | IsRightOf | IsInFrontOf | IsBehind
        )
    }

    /// The threshold called `name` (one of [`ComparatorConfig::NAMES`]).
    pub fn get(&self, name: &str) -> Option<f64> {
        let mut copy = *self;
        copy.slot(name).map(|v| *v)
    }

    /// Sets the threshold called `name` (one of [`ComparatorConfig::NAMES`]).
    ///
    /// # Errors
    /// [`Error::UnknownThreshold`] for a name not in the list (the error lists the known
    /// names); [`Error::InvalidThreshold`] for a negative or non-finite value.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), Error> {
        if !value.is_finite() || value < 0.0 {
            return Err(Error::InvalidThreshold {
                name: name.to_owned(),
                value,
            });
        }
        match self.slot(name) {
            Some(slot) => {
                *slot = value;
                Ok(())
            }
            None => Err(Error::UnknownThreshold {
                name: name.to_owned(),
                known: Self::NAMES.join(", "),
            }),
        }
    }

    /// Parses and applies one `name=value` assignment (the CLI's
    /// `--comparator-threshold`).
    ///
    /// # Errors
    /// [`Error::BadThresholdAssignment`] when the text is not `name=number`, otherwise as
    /// [`ComparatorConfig::set`].
    pub fn set_from_str(&mut self, assignment: &str) -> Result<(), Error> {
        let bad = || Error::BadThresholdAssignment {
            text: assignment.to_owned(),
        };
        let (name, value) = assignment.split_once('=').ok_or_else(bad)?;
        let value: f64 = value.trim().parse().map_err(|_| bad())?;
        self.set(name.trim(), value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_match_design() {
        let c = ComparatorConfig::default();
        assert_eq!(c.get("isbetween"), Some(1.0));
        assert_eq!(c.get("isabove"), Some(0.05));
        assert_eq!(c.get("isbelow"), Some(0.05));
        for n in ["isleftof", "isrightof", "isinfrontof", "isbehind"] {
            assert_eq!(c.get(n), Some(0.1), "{n}");
        }
        assert_eq!(c.get("isnextto"), Some(0.5));
        assert_eq!(c.get("direction_range"), Some(2.0));
        assert_eq!(c.get("nextto_center_distance"), Some(1.0));
        assert_eq!(c.get("footprint_margin"), Some(0.1));
        assert_eq!(c.get("footprint_radius"), Some(0.5));
    }

    #[test]
    fn every_name_round_trips() {
        for (i, name) in ComparatorConfig::NAMES.iter().enumerate() {
            let mut c = ComparatorConfig::default();
            let v = 10.0 + i as f64;
            c.set(name, v).unwrap();
            assert_eq!(c.get(name), Some(v));
        }
    }

    #[test]
    fn set_by_name_and_from_str() {
        let mut c = ComparatorConfig::default();
        c.set("isleftof", 0.2).unwrap();
        assert_eq!(c.isleftof, 0.2);
        c.set_from_str(" isnextto = 0.75 ").unwrap();
        assert_eq!(c.isnextto, 0.75);
    }

    #[test]
    fn unknown_name_lists_known_names() {
        let err = ComparatorConfig::default().set("isleft", 0.2).unwrap_err();
        let text = err.to_string();
        assert!(text.contains("`isleft`"), "{text}");
        assert!(text.contains("isleftof"), "{text}");
        assert!(text.contains("footprint_radius"), "{text}");
    }

    #[test]
    fn bad_values_are_rejected() {
        let mut c = ComparatorConfig::default();
        assert!(matches!(
            c.set("isabove", -1.0),
            Err(Error::InvalidThreshold { .. })
        ));
        assert!(matches!(
            c.set("isabove", f64::NAN),
            Err(Error::InvalidThreshold { .. })
        ));
        assert!(matches!(
            c.set_from_str("isabove"),
            Err(Error::BadThresholdAssignment { .. })
        ));
        assert!(matches!(
            c.set_from_str("isabove=x"),
            Err(Error::BadThresholdAssignment { .. })
        ));
        assert_eq!(c, ComparatorConfig::default());
    }
}

//! Property tests: the printer and parser agree, and the parser never panics.

#![allow(clippy::unwrap_used, reason = "tests")]

use limp_ltl::{parse, parse_referent, strategy};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn print_then_parse_is_identity(f in strategy::crd_formula(6, 40)) {
        let printed = f.to_string();
        let reparsed = parse(&printed);
        prop_assert_eq!(reparsed.as_ref(), Ok(&f), "printed as {}", printed);
        // The canonical form is a fixpoint.
        prop_assert_eq!(reparsed.map(|g| g.to_string()), Ok(printed));
    }

    #[test]
    fn plain_formulas_round_trip(f in strategy::plain_formula(4, 8, 60)) {
        let printed = f.to_string();
        prop_assert_eq!(parse(&printed), Ok(f), "printed as {}", printed);
    }

    #[test]
    fn referents_round_trip(r in strategy::referent(vec!["a".into(), "kettle".into(), "seat_2".into()], 4)) {
        prop_assert_eq!(parse_referent(&r.to_string()), Ok(r));
    }

    #[test]
    fn parser_never_panics_on_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = parse(&text) {
            prop_assert!(e.span.start <= e.span.end && e.span.end <= text.len());
            prop_assert!(text.is_char_boundary(e.span.start) && text.is_char_boundary(e.span.end));
        }
        let _ = parse_referent(&text);
    }

    #[test]
    fn parser_never_panics_on_token_soup(tokens in proptest::collection::vec(proptest::sample::select(vec![
        "(", ")", "[", "]", "!", "&", "|", "->", "<->", "<", "-", "=", "X", "F", "G", "U", "R", "W", "M",
        "near", "pick", "release", "[]", "<>", "::", ":", ",", "isbetween", "isleftof", "a", "b_2", " ",
        "true", "0", "1", "\"", "\\", "Fa", "X0", "∧", "→", "é", "^", "~", "12", "xor", "⊕",
    ]), 0..24)) {
        let text: String = tokens.concat();
        match parse(&text) {
            Ok(f) => prop_assert_eq!(parse(&f.to_string()), Ok(f)),
            Err(e) => {
                prop_assert!(e.span.start <= e.span.end && e.span.end <= text.len());
                prop_assert!(!e.to_string().is_empty());
            }
        }
        let _ = parse_referent(&text);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn english_is_total_and_balanced(f in strategy::crd_formula(5, 30)) {
        for text in [limp_ltl::english(&f), limp_ltl::guard_english(&f)] {
            prop_assert!(!text.is_empty());
            // Grouping parentheses (outside referent brackets) are balanced.
            let mut depth = 0i32;
            let mut in_brackets = 0i32;
            for c in text.chars() {
                match c {
                    '[' => in_brackets += 1,
                    ']' => in_brackets -= 1,
                    '(' if in_brackets == 0 => depth += 1,
                    ')' if in_brackets == 0 => depth -= 1,
                    _ => {}
                }
                prop_assert!(depth >= 0, "{}", text);
            }
            prop_assert_eq!(depth, 0, "{}", text);
        }
    }

    #[test]
    fn abbreviation_round_trips_through_the_legend(f in strategy::crd_formula(5, 30)) {
        let (short, legend) = limp_ltl::extract::abbreviate(&f);
        let back = short.map_atoms(&mut |name| {
            legend.iter().find(|(k, _)| k == name).map(|(_, a)| (*a).clone()).unwrap()
        });
        prop_assert_eq!(back, f);
    }
}

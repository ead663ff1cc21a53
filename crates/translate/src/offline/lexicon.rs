//! The word lists of the offline grammar: function words that end a noun phrase,
//! attribute adjectives, surfaces, numbers and the spatial prepositions.
//!
//! Everything not listed as a function word may be part of a noun phrase, so unseen object
//! names (`zisha tea pot`, `axe body spray`) become referents; verbs are only recognised
//! from the clause grammar, so an unknown verb is refused rather than guessed.

use limp_ltl::Comparator;

/// Words that can never be part of a referent name: they end a noun phrase.
pub fn is_function_word(word: &str) -> bool {
    matches!(
        word,
        // determiners and quantifiers
        "the" | "a" | "an" | "any" | "my" | "your" | "our" | "his" | "her" | "their" | "some"
            | "that" | "this" | "these" | "those" | "another" | "each" | "every" | "all"
            | "both" | "either" | "neither" | "no" | "which" | "who" | "whose" | "what"
            | "where" | "whichever"
            // pronouns
            | "it" | "them" | "me" | "you" | "i" | "we" | "he" | "she" | "they" | "us"
            | "him" | "yourself" | "myself" | "itself" | "one" | "ones"
            // prepositions
            | "to" | "on" | "in" | "at" | "from" | "of" | "with" | "by" | "near" | "next"
            | "beside" | "besides" | "between" | "behind" | "under" | "below" | "above"
            | "over" | "inside" | "outside" | "across" | "through" | "toward" | "towards"
            | "around" | "along" | "past" | "via" | "for" | "about" | "after" | "before"
            | "until" | "till" | "since" | "during" | "without" | "within" | "among" | "off"
            | "out" | "up" | "down" | "underneath" | "beneath" | "atop" | "upon" | "against"
            | "close" | "left" | "right" | "away"
            | "nearby" | "adjacent" | "alongside" | "than" | "as"
            // conjunctions and discourse markers
            | "and" | "or" | "but" | "then" | "nor" | "so" | "because" | "while" | "when"
            | "once" | "if" | "unless" | "though" | "although" | "also" | "instead"
            | "alternatively" | "otherwise" | "actually" | "finally" | "lastly" | "afterwards"
            | "afterward" | "additionally" | "plus"
            // auxiliaries and verbs the grammar knows
            | "is" | "are" | "am" | "was" | "were" | "be" | "been" | "being" | "have" | "has"
            | "had" | "do" | "does" | "did" | "can" | "could" | "would" | "will" | "shall"
            | "should" | "must" | "may" | "might" | "need" | "want" | "go" | "goes" | "going"
            | "went" | "visit" | "visiting" | "visited" | "bring" | "take" | "get" | "put"
            | "place" | "move" | "drop" | "throw" | "give" | "fill" | "find" | "avoid"
            | "avoiding" | "pass" | "passing" | "navigate" | "head" | "stop" | "check"
            | "return" | "come" | "stand" | "pick" | "grab" | "fetch" | "carry" | "deliver"
            | "leave" | "make" | "try" | "keep" | "keeping" | "stay" | "staying" | "watch" | "never"
            | "not" | "always" | "only" | "just" | "exactly" | "least" | "most" | "again"
            | "too" | "still" | "already" | "yet" | "now" | "here" | "there" | "somewhere"
            | "anywhere" | "everywhere" | "please" | "times" | "time" | "twice" | "thrice"
            | "let" | "think" | "like" | "mind" | "ignore" | "forget" | "hold" | "wait"
            | "sure" | "reach" | "approach" | "enter" | "hit" | "touch" | "revisit" | "seen"
            | "see" | "done" | "start" | "starting" | "doing" | "returning" | "heading"
            | "walk" | "drive" | "proceed" | "travel" | "locate" | "look" | "set" | "collect"
            | "retrieve" | "hand" | "meet" | "sitting" | "standing" | "lying" | "waiting"
            | "seated" | "mentioned" | "asked" | "quickly" | "carefully" | "slowly"
            | "gently" | "safely" | "directly" | "straight" | "immediately" | "first"
            | "second" | "third" | "fourth" | "fifth" | "last" | "following" | "order"
            | "costs" | "even" | "ever" | "very" | "really"
    )
}

/// Attribute adjectives: they qualify a noun and are replaced, not kept, by `one`
/// anaphora (`the red sofa ... the blue one` → `blue_sofa`).
pub fn is_adjective(word: &str) -> bool {
    matches!(
        word,
        "red"
            | "blue"
            | "green"
            | "yellow"
            | "orange"
            | "purple"
            | "white"
            | "black"
            | "brown"
            | "grey"
            | "gray"
            | "pink"
            | "golden"
            | "gold"
            | "silver"
            | "beige"
            | "violet"
            | "dark"
            | "light"
            | "large"
            | "big"
            | "small"
            | "little"
            | "tiny"
            | "huge"
            | "tall"
            | "short"
            | "long"
            | "wide"
            | "narrow"
            | "wooden"
            | "metal"
            | "metallic"
            | "glass"
            | "plastic"
            | "steel"
            | "leather"
            | "ceramic"
            | "used"
            | "empty"
            | "full"
            | "open"
            | "opened"
            | "closed"
            | "rotting"
            | "dirty"
            | "clean"
            | "old"
            | "new"
            | "round"
            | "square"
            | "upside_down"
            | "broken"
            | "fresh"
            | "woven"
            | "pickled"
            | "slippery"
            | "striped"
            | "other"
            | "different"
            | "same"
    )
}

/// Objects whose top is where things lie: `from the table` means on it.
pub fn is_surface(head: &str) -> bool {
    matches!(
        head,
        "table"
            | "desk"
            | "counter"
            | "countertop"
            | "shelf"
            | "bookshelf"
            | "rack"
            | "sofa"
            | "couch"
            | "chair"
            | "bed"
            | "nightstand"
            | "floor"
            | "stool"
            | "bench"
            | "tray"
            | "surface"
            | "island"
            | "dresser"
            | "mat"
            | "ledge"
            | "windowsill"
            | "stove"
            | "seat"
            | "cupboard"
            | "sideboard"
            | "worktop"
    )
}

/// A count word or numeral (`two`, `3`); `once`/`twice` are handled by the count phrases.
pub fn number(word: &str) -> Option<u32> {
    let n = match word {
        "one" => 1,
        "two" => 2,
        "three" => 3,
        "four" => 4,
        "five" => 5,
        "six" => 6,
        "seven" => 7,
        "eight" => 8,
        "nine" => 9,
        "ten" => 10,
        _ => return word.parse().ok().filter(|n| (1..=20).contains(n)),
    };
    Some(n)
}

/// An ordinal (`second` → 2, `last` → `usize::MAX`).
pub fn ordinal(word: &str) -> Option<usize> {
    Some(match word {
        "first" | "1st" => 1,
        "second" | "2nd" => 2,
        "third" | "3rd" => 3,
        "fourth" | "4th" => 4,
        "fifth" | "5th" => 5,
        "last" | "final" => usize::MAX,
        _ => return None,
    })
}

/// How a spatial preposition relates its object to the noun it modifies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spatial {
    /// One of the eight comparators with the next noun phrase as argument (two for
    /// `between ... and ...`).
    Comparator(Comparator),
    /// `on the right side` / `on the left side` with no `of`: relative to the landmark
    /// named just before.
    SideOfPrevious(Comparator),
    /// Containment (`in`, `inside`, `out of`): no comparator exists for it, so it maps to
    /// `isnextto` (a contained object's box touches its container's).
    Containment,
    /// `from X`, `off X`: on X when X is a surface, else next to (inside) it.
    From,
}

/// Multi-word spatial prepositions, longest first within each comparator.
pub const SPATIAL: &[(&[&str], Spatial)] = {
    use Comparator::*;
    use Spatial::{Comparator as C, Containment, From, SideOfPrevious};
    &[
        (&["between"], C(IsBetween)),
        (&["in", "between"], C(IsBetween)),
        (&["to", "the", "left", "side", "of"], C(IsLeftOf)),
        (&["on", "the", "left", "side", "of"], C(IsLeftOf)),
        (&["the", "left", "side", "of"], C(IsLeftOf)),
        (&["at", "the", "left", "of"], C(IsLeftOf)),
        (&["to", "the", "left", "of"], C(IsLeftOf)),
        (&["on", "the", "left", "of"], C(IsLeftOf)),
        (&["the", "left", "of"], C(IsLeftOf)),
        (&["left", "of"], C(IsLeftOf)),
        (&["to", "the", "right", "side", "of"], C(IsRightOf)),
        (&["on", "the", "right", "side", "of"], C(IsRightOf)),
        (&["the", "right", "side", "of"], C(IsRightOf)),
        (&["at", "the", "right", "of"], C(IsRightOf)),
        (&["to", "the", "right", "of"], C(IsRightOf)),
        (&["on", "the", "right", "of"], C(IsRightOf)),
        (&["the", "right", "of"], C(IsRightOf)),
        (&["right", "of"], C(IsRightOf)),
        (&["on", "the", "right", "side"], SideOfPrevious(IsRightOf)),
        (&["to", "the", "right", "side"], SideOfPrevious(IsRightOf)),
        (&["on", "the", "right"], SideOfPrevious(IsRightOf)),
        (&["to", "the", "right"], SideOfPrevious(IsRightOf)),
        (&["on", "the", "left", "side"], SideOfPrevious(IsLeftOf)),
        (&["to", "the", "left", "side"], SideOfPrevious(IsLeftOf)),
        (&["on", "the", "left"], SideOfPrevious(IsLeftOf)),
        (&["to", "the", "left"], SideOfPrevious(IsLeftOf)),
        (&["on", "top", "of"], C(IsAbove)),
        (&["at", "the", "top", "of"], C(IsAbove)),
        (&["on"], C(IsAbove)),
        (&["above"], C(IsAbove)),
        (&["over"], C(IsAbove)),
        (&["atop"], C(IsAbove)),
        (&["upon"], C(IsAbove)),
        (&["under"], C(IsBelow)),
        (&["underneath"], C(IsBelow)),
        (&["below"], C(IsBelow)),
        (&["beneath"], C(IsBelow)),
        (&["next", "to"], C(IsNextTo)),
        (&["beside"], C(IsNextTo)),
        (&["besides"], C(IsNextTo)),
        (&["by"], C(IsNextTo)),
        (&["near"], C(IsNextTo)),
        (&["nearby"], C(IsNextTo)),
        (&["close", "to"], C(IsNextTo)),
        (&["adjacent", "to"], C(IsNextTo)),
        (&["alongside"], C(IsNextTo)),
        (&["in", "front", "of"], C(IsInFrontOf)),
        (&["at", "the", "front", "of"], C(IsInFrontOf)),
        (&["behind"], C(IsBehind)),
        (&["in", "back", "of"], C(IsBehind)),
        (&["at", "the", "back", "of"], C(IsBehind)),
        (&["out", "of"], Containment),
        (&["inside", "of"], Containment),
        (&["inside"], Containment),
        (&["in"], Containment),
        (&["within"], Containment),
        (&["from"], From),
        (&["off", "of"], From),
        (&["off"], From),
    ]
};

/// Nouns a person uses for "something suitable", which only commonsense can ground.
pub fn is_commonsense_noun(word: &str) -> bool {
    matches!(
        word,
        "something"
            | "anything"
            | "everything"
            | "someone"
            | "somebody"
            | "stuff"
            | "whatever"
            | "replacement"
            | "thing"
            | "things"
    )
}

/// The singular of a plural noun (`sodas` → `soda`, `boxes` → `box`), used only where a
/// count splits a plural into single objects.
pub fn singular(word: &str) -> String {
    let keep = [
        "glass", "grass", "bus", "gas", "lens", "chess", "news", "series", "species",
    ];
    if keep.contains(&word) || word.len() <= 3 {
        return word.to_owned();
    }
    if let Some(stem) = word.strip_suffix("ies") {
        return format!("{stem}y");
    }
    for suffix in ["ches", "shes", "sses", "xes", "zes"] {
        if word.ends_with(suffix) {
            return word[..word.len() - 2].to_owned();
        }
    }
    if word.ends_with("ss") || word.ends_with("us") {
        return word.to_owned();
    }
    word.strip_suffix('s').unwrap_or(word).to_owned()
}

/// Words that end a noun phrase when they follow its noun: adverbs and verbs that are
/// never part of an object's name (`visit the kitchen repeatedly`, `the garage happens`,
/// `the kitchen followed by ...`). Most `-ly` words are adverbs; the nouns and adjectives
/// among them are listed as exceptions.
pub fn ends_noun_phrase(word: &str) -> bool {
    const NOT_ADVERBS: &[&str] = &[
        "family",
        "monopoly",
        "ally",
        "doily",
        "lilly",
        "shelly",
        "beverly",
        "kimberly",
        "nelly",
        "wally",
        "sully",
        "shapely",
        "comely",
        "burly",
        "surly",
        "gnarly",
        "pearly",
        "jelly",
        "belly",
        "lily",
        "italy",
        "assembly",
        "supply",
        "bully",
        "holy",
        "ugly",
        "silly",
        "curly",
        "daily",
        "early",
        "friendly",
        "lonely",
        "lovely",
        "elderly",
        "chilly",
        "oily",
        "woolly",
        "fly",
        "butterfly",
        "ply",
        "anomaly",
        "rally",
        "tally",
        "jolly",
        "comply",
        "reply",
        "july",
        "emily",
        "kelly",
        "billy",
        "molly",
        "sally",
        "gully",
        "pulley",
        "trolly",
        "dolly",
        "polly",
        "melly",
        "holly",
        "wobbly",
        "bubbly",
        "sparkly",
        "fluffy",
        "cuddly",
        "weekly",
        "monthly",
        "yearly",
        "nightly",
        "hourly",
        "wholly",
        "lowly",
        "costly",
        "deadly",
        "lively",
        "manly",
        "orderly",
        "smelly",
        "homely",
        "kindly",
        "likely",
        "only",
        "timely",
        "unlikely",
        "wooly",
        "prickly",
    ];
    if word.len() > 4 && word.ends_with("ly") && !NOT_ADVERBS.contains(&word) {
        return true;
    }
    matches!(
        word,
        "forever"
            | "later"
            | "sometime"
            | "someday"
            | "anymore"
            | "often"
            | "nonstop"
            | "followed"
            | "happens"
            | "happened"
            | "occurs"
            | "occurred"
            | "has"
            | "is"
            | "are"
            | "gets"
            | "first"
            | "last"
            | "next"
            | "once"
            | "twice"
            | "thrice"
            | "again"
            | "more"
            | "less"
            | "ever"
            | "being"
            | "except"
            | "excluding"
            | "unless"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adverbs_end_noun_phrases_and_ly_nouns_do_not() {
        for w in [
            "repeatedly",
            "sequentially",
            "forever",
            "later",
            "first",
            "except",
        ] {
            assert!(ends_noun_phrase(w), "{w}");
        }
        for w in [
            "family", "jelly", "assembly", "supply", "sofa", "kitchen", "only",
        ] {
            assert!(!ends_noun_phrase(w), "{w}");
        }
    }

    #[test]
    fn singulars() {
        assert_eq!(singular("sodas"), "soda");
        assert_eq!(singular("cokes"), "coke");
        assert_eq!(singular("boxes"), "box");
        assert_eq!(singular("berries"), "berry");
        assert_eq!(singular("televisions"), "television");
        assert_eq!(singular("glass"), "glass");
        assert_eq!(singular("benches"), "bench");
    }

    #[test]
    fn numbers_and_ordinals() {
        assert_eq!(number("three"), Some(3));
        assert_eq!(number("6"), Some(6));
        assert_eq!(number("600"), None);
        assert_eq!(ordinal("second"), Some(2));
        assert_eq!(ordinal("last"), Some(usize::MAX));
    }

    #[test]
    fn spatial_table_has_no_shadowed_entries() {
        for (i, (a, _)) in SPATIAL.iter().enumerate() {
            for (b, _) in &SPATIAL[..i] {
                let shadows = b.len() <= a.len() && a[..b.len()] == b[..];
                assert!(
                    !shadows || b.len() == a.len() && a != b,
                    "{b:?} shadows {a:?}"
                );
            }
        }
    }
}

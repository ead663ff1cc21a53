//! Label matching (`docs/grounding.md`): does the referent name `red_sofa` denote an instance
//! labelled "Red Sofas"?
//!
//! 1. [`normalize`]: lowercase, `_`/`-`/spaces (any non-alphanumeric run) separate
//!    words, every word singular (`boxes` → `box`, `shelves` → `shelf`, `glasses` →
//!    `glass`, `batteries` → `battery`).
//! 2. A [`SynonymTable`] (data: `synonyms.txt`, compiled in) rewrites known phrases to a
//!    canonical one (`couch` → `sofa`, `dustbin` → `trash bin`).
//! 3. Head noun vs qualifiers: the last word is the head. A referent matches a label when
//!    the heads agree and every qualifier of the referent is among the label's qualifiers:
//!    `sofa` matches "red sofa"; `red_sofa` matches "red sofa" but not "blue sofa" nor
//!    "sofa". (Negated attributes, "the chair that is not red", are the translator's job.)
//! 4. Optionally a [`LabelSimilarity`] (sentence embeddings on the Python side) accepts
//!    further pairs whose similarity reaches a threshold: the lowest rank, `similar`,
//!    which grounding consults only when no label of the scene matches by the rules.

use std::collections::HashMap;
use std::fmt;
use std::sync::{Arc, OnceLock};

use crate::error::Error;

const SYNONYMS: &str = include_str!("synonyms.txt");

/// Irregular plurals (and plurals the suffix rules would get wrong) with their singular.
const IRREGULAR: &[(&str, &str)] = &[
    ("people", "person"),
    ("men", "man"),
    ("women", "woman"),
    ("children", "child"),
    ("feet", "foot"),
    ("teeth", "tooth"),
    ("geese", "goose"),
    ("mice", "mouse"),
    ("dice", "die"),
    ("knives", "knife"),
    ("wives", "wife"),
    ("lives", "life"),
    ("leaves", "leaf"),
    ("loaves", "loaf"),
    ("shelves", "shelf"),
    ("halves", "half"),
    ("wolves", "wolf"),
    ("calves", "calf"),
    ("scarves", "scarf"),
    ("thieves", "thief"),
    ("selves", "self"),
    ("tomatoes", "tomato"),
    ("potatoes", "potato"),
    ("heroes", "hero"),
    ("echoes", "echo"),
    ("mangoes", "mango"),
    ("dominoes", "domino"),
    ("mosquitoes", "mosquito"),
    ("volcanoes", "volcano"),
    ("tornadoes", "tornado"),
    ("buses", "bus"),
    ("gases", "gas"),
    ("lenses", "lens"),
    ("quizzes", "quiz"),
    ("cacti", "cactus"),
    ("fungi", "fungus"),
    ("indices", "index"),
    ("matrices", "matrix"),
    ("vertices", "vertex"),
    ("appendices", "appendix"),
    ("caches", "cache"),
    ("niches", "niche"),
    ("quiches", "quiche"),
    ("brioches", "brioche"),
    ("cliches", "cliche"),
    ("headaches", "headache"),
    ("avalanches", "avalanche"),
    ("mustaches", "mustache"),
    ("moustaches", "moustache"),
    ("menus", "menu"),
    ("emus", "emu"),
];

/// Words ending in `s` that are not plurals (or whose plural is the same word).
const INVARIANT: &[&str] = &[
    "series",
    "species",
    "news",
    "lens",
    "chassis",
    "canvas",
    "atlas",
    "means",
    "physics",
    "gas",
    "yes",
    "has",
    "was",
    "gps",
    "abs",
    "christmas",
];

/// Singular nouns ending in `ie`, whose plural `-ies` must not become `-y`.
const IE_WORDS: &[&str] = &[
    "cookie", "movie", "hoodie", "zombie", "brownie", "smoothie", "selfie", "rookie", "genie",
    "pixie", "pie", "tie", "lie", "calorie", "prairie", "auntie", "necktie", "bowtie", "birdie",
    "beanie", "onesie", "goalie", "hippie", "veggie", "walkie", "talkie", "magpie", "plushie",
];

fn singular_step(word: &str) -> String {
    if let Some((_, s)) = IRREGULAR.iter().find(|(p, _)| *p == word) {
        return (*s).to_owned();
    }
    if INVARIANT.contains(&word) || word.chars().count() < 3 {
        return word.to_owned();
    }
    if let Some(stem) = word.strip_suffix("ies") {
        let as_ie = &word[..word.len() - 1];
        if IE_WORDS.contains(&as_ie) {
            return as_ie.to_owned();
        }
        if stem.chars().count() >= 2 {
            return format!("{stem}y");
        }
    }
    for suffix in ["sses", "xes", "ches", "shes", "zzes"] {
        if word.ends_with(suffix) && word.len() > suffix.len() {
            return word[..word.len() - 2].to_owned();
        }
    }
    if word.ends_with("ss") || word.ends_with("us") || word.ends_with("is") {
        return word.to_owned();
    }
    match word.strip_suffix('s') {
        Some(stem) => stem.to_owned(),
        None => word.to_owned(),
    }
}

/// The singular of one lowercase word (`boxes` → `box`, `shelves` → `shelf`,
/// `glasses` → `glass`, `people` → `person`); a singular word is returned unchanged.
pub fn singular(word: &str) -> String {
    let mut current = word.to_owned();
    // Each suffix step shortens the word, an irregular step lands on a fixed point, so
    // this converges in a few steps; the bound only guards against a bad table.
    for _ in 0..8 {
        let next = singular_step(&current);
        if next == current {
            break;
        }
        current = next;
    }
    current
}

/// Whether a referent name is plural ("chairs", "the glasses"): its last word is not its
/// own singular. A plural referent means every instance it matches, so its relations are
/// never graded and several matches are not an ambiguity.
pub fn is_plural(name: &str) -> bool {
    let lower = name.to_lowercase();
    lower
        .split(|c: char| !c.is_alphanumeric())
        .rfind(|w| !w.is_empty())
        .is_some_and(|last| singular(last) != last)
}

/// The words of `text` after normalisation: lowercase, split at every run of
/// non-alphanumeric characters (`_`, `-`, spaces, ...), each word singular.
pub fn words(text: &str) -> Vec<String> {
    text.to_lowercase()
        .split(|c: char| !c.is_alphanumeric())
        .filter(|w| !w.is_empty())
        .map(singular)
        .collect()
}

/// The normalised form of `text`: its [`words`] joined by single spaces
/// (`"Red_Sofas"` → `"red sofa"`). Idempotent.
pub fn normalize(text: &str) -> String {
    words(text).join(" ")
}

/// A normalised, synonym-canonicalised phrase: qualifiers followed by the head noun.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Phrase {
    /// The words after synonyms, head noun last.
    pub words: Vec<String>,
    /// The words before synonyms (normalised only), head noun last.
    plain: Vec<String>,
}

impl Phrase {
    /// The normalised words as written, before the synonym table (`dustbin`, where
    /// [`Phrase::words`] has `trash bin`).
    pub fn plain(&self) -> &[String] {
        &self.plain
    }

    /// The head noun (last word), if the phrase is not empty.
    pub fn head(&self) -> Option<&str> {
        self.words.last().map(String::as_str)
    }

    /// The qualifiers (all words before the head).
    pub fn qualifiers(&self) -> &[String] {
        match self.words.split_last() {
            Some((_, q)) => q,
            None => &[],
        }
    }
}

impl fmt::Display for Phrase {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.words.join(" "))
    }
}

/// Groups of phrases that name the same kind of object; each group has a canonical phrase.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SynonymTable {
    /// Normalised phrase (words) → canonical phrase (words).
    canonical: HashMap<Vec<String>, Vec<String>>,
    /// Longest phrase, in words (bounds the matching window).
    longest: usize,
    groups: Vec<Vec<String>>,
}

impl Default for SynonymTable {
    fn default() -> Self {
        Self::builtin()
    }
}

impl SynonymTable {
    /// An empty table (no synonyms).
    pub fn empty() -> Self {
        Self {
            canonical: HashMap::new(),
            longest: 0,
            groups: Vec::new(),
        }
    }

    /// The table shipped with limp (`crates/crd/src/synonyms.txt`).
    pub fn builtin() -> Self {
        Self::shared_builtin().as_ref().clone()
    }

    /// The shipped table, parsed once per process.
    fn shared_builtin() -> Arc<Self> {
        static BUILTIN: OnceLock<Arc<SynonymTable>> = OnceLock::new();
        // The shipped table is tested to parse (`builtin_table_parses`); should it ever
        // not, matching degrades to no synonyms rather than a panic.
        BUILTIN
            .get_or_init(|| Arc::new(Self::parse(SYNONYMS).unwrap_or_else(|_| Self::empty())))
            .clone()
    }

    /// Parses a table in the format of `synonyms.txt`: one group per line,
    /// comma-separated phrases, the first canonical, `#` comments.
    ///
    /// # Errors
    /// [`Error::Synonyms`] naming the line of an empty phrase or of a phrase that is
    /// already in another group.
    pub fn parse(text: &str) -> Result<Self, Error> {
        let mut table = Self::empty();
        for (index, line) in text.lines().enumerate() {
            let line_no = index + 1;
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let phrases: Vec<Vec<String>> = line.split(',').map(words).collect();
            if phrases.iter().any(Vec::is_empty) {
                return Err(Error::Synonyms {
                    line: line_no,
                    reason: "empty phrase".into(),
                });
            }
            let canonical = phrases[0].clone();
            for phrase in phrases {
                if let Some(existing) = table.canonical.get(&phrase) {
                    if *existing != canonical {
                        return Err(Error::Synonyms {
                            line: line_no,
                            reason: format!(
                                "`{}` is already a synonym of `{}`",
                                phrase.join(" "),
                                existing.join(" ")
                            ),
                        });
                    }
                    continue;
                }
                table.longest = table.longest.max(phrase.len());
                table.canonical.insert(phrase, canonical.clone());
            }
            table.groups.push(canonical);
        }
        Ok(table)
    }

    /// The canonical phrases, one per group, in table order.
    pub fn canonical_phrases(&self) -> impl Iterator<Item = String> + '_ {
        self.groups.iter().map(|g| g.join(" "))
    }

    /// Rewrites every known phrase in `words` to its canonical phrase (greedy, longest
    /// match first, left to right).
    pub fn canonicalize(&self, words: &[String]) -> Vec<String> {
        let mut out = Vec::with_capacity(words.len());
        let mut i = 0;
        while i < words.len() {
            let longest = self.longest.min(words.len() - i);
            let hit = (1..=longest)
                .rev()
                .find_map(|n| self.canonical.get(&words[i..i + n]).map(|c| (n, c)));
            match hit {
                Some((n, canonical)) => {
                    out.extend(canonical.iter().cloned());
                    i += n;
                }
                None => {
                    out.push(words[i].clone());
                    i += 1;
                }
            }
        }
        out
    }
}

/// A similarity between a referent and a label, in `[0, 1]` (the Python side fills this
/// with sentence embeddings). Closures `Fn(&str, &str) -> f64` implement it.
pub trait LabelSimilarity: Send + Sync {
    /// Similarity of the referent (normalised words joined by spaces, `"green plush toy"`)
    /// and an instance label (as the map has it).
    fn similarity(&self, referent: &str, label: &str) -> f64;
}

impl<F> LabelSimilarity for F
where
    F: Fn(&str, &str) -> f64 + Send + Sync,
{
    fn similarity(&self, referent: &str, label: &str) -> f64 {
        self(referent, label)
    }
}

/// Why a label matched a referent name, best rank first: a referent resolves to the
/// instances of the best rank that has any (`docs/semantics.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
pub enum LabelMatch {
    /// Rank 1: the same words after normalisation (`dustbin` and "Dustbins").
    Exact,
    /// Rank 2: the same head noun, and the label carries qualifiers the referent does not
    /// ask for (`sofa` and "red sofa"; `purple elevator` and "purple door elevator").
    Head,
    /// Rank 3: exact or head-noun only through the synonym table (`dustbin` and
    /// "trash can").
    Synonym,
    /// Rank 4: accepted by the similarity hook (sentence embeddings on the Python side).
    Similar {
        /// The similarity it reported.
        score: f64,
    },
}

impl LabelMatch {
    /// 1 (exact) to 4 (similar); smaller is better.
    pub fn rank(&self) -> u8 {
        match self {
            LabelMatch::Exact => 1,
            LabelMatch::Head => 2,
            LabelMatch::Synonym => 3,
            LabelMatch::Similar { .. } => 4,
        }
    }

    /// The rule's name as explanations print it: `exact`, `head noun`, `synonym` or
    /// `similar`.
    pub fn rule(&self) -> &'static str {
        match self {
            LabelMatch::Exact => "exact",
            LabelMatch::Head => "head noun",
            LabelMatch::Synonym => "synonym",
            LabelMatch::Similar { .. } => "similar",
        }
    }
}

/// A label the scene has, ranked by closeness to a referent that matched nothing.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize))]
pub struct ClosestLabel {
    /// The label as the map has it.
    pub label: String,
    /// Closeness in `[0, 1]`: the larger of word overlap (Jaccard) and
    /// 1 − edit distance / length of the normalised texts.
    pub score: f64,
}

/// The least closeness a label needs to be suggested for a referent that matched nothing
/// (`kettel` and "kettle" are 0.67, `green_kettle` and "tea kettle" 0.67; `green_kettle`
/// and "kettle bell" 0.33, `xylophone` and "laptop" 0.33, `sofa` and "zebra" 0.2 are
/// left out).
pub const MIN_CLOSENESS: f64 = 0.4;

/// Decides whether a referent name matches an instance label.
pub struct LabelMatcher {
    synonyms: Arc<SynonymTable>,
    similarity: Option<(Box<dyn LabelSimilarity>, f64)>,
}

impl fmt::Debug for LabelMatcher {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LabelMatcher")
            .field("synonyms", &self.synonyms.groups.len())
            .field(
                "similarity_threshold",
                &self.similarity.as_ref().map(|(_, t)| *t),
            )
            .finish()
    }
}

impl Default for LabelMatcher {
    fn default() -> Self {
        Self::new()
    }
}

impl LabelMatcher {
    /// The matcher with the built-in synonym table and no similarity hook.
    pub fn new() -> Self {
        Self {
            synonyms: SynonymTable::shared_builtin(),
            similarity: None,
        }
    }

    /// The same matcher with another synonym table.
    #[must_use]
    pub fn with_synonyms(mut self, synonyms: SynonymTable) -> Self {
        self.synonyms = Arc::new(synonyms);
        self
    }

    /// The same matcher that also accepts a label when `similarity(referent, label)` is at
    /// least `threshold`.
    #[must_use]
    pub fn with_similarity(
        mut self,
        similarity: impl LabelSimilarity + 'static,
        threshold: f64,
    ) -> Self {
        self.similarity = Some((Box::new(similarity), threshold));
        self
    }

    /// The synonym table in use.
    pub fn synonyms(&self) -> &SynonymTable {
        &self.synonyms
    }

    /// `text` normalised and canonicalised.
    pub fn phrase(&self, text: &str) -> Phrase {
        let plain = words(text);
        Phrase {
            words: self.synonyms.canonicalize(&plain),
            plain,
        }
    }

    /// Whether the referent name `referent` matches the instance label `label`.
    pub fn matches(&self, referent: &str, label: &str) -> Option<LabelMatch> {
        self.match_phrases(&self.phrase(referent), &self.phrase(label), label)
    }

    /// [`LabelMatcher::matches`] on phrases already built with [`LabelMatcher::phrase`]
    /// (`label` is the label's original text, for the similarity hook).
    pub fn match_phrases(
        &self,
        query: &Phrase,
        candidate: &Phrase,
        label: &str,
    ) -> Option<LabelMatch> {
        self.rule_match_phrases(query, candidate)
            .or_else(|| self.similar(query, label))
    }

    /// The rules alone (exact or head-noun match after synonyms), without the
    /// similarity hook.
    pub fn rule_match_phrases(&self, query: &Phrase, candidate: &Phrase) -> Option<LabelMatch> {
        rule_match(query, candidate)
    }

    /// The similarity hook alone: [`LabelMatch::Similar`] when a hook is set and its
    /// similarity of `query` and `label` reaches the threshold (a non-finite similarity
    /// never does).
    pub fn similar(&self, query: &Phrase, label: &str) -> Option<LabelMatch> {
        let (similarity, threshold) = self.similarity.as_ref()?;
        if query.words.is_empty() {
            return None;
        }
        let score = similarity.similarity(&query.to_string(), label);
        (score.is_finite() && score >= *threshold).then_some(LabelMatch::Similar { score })
    }

    /// Up to `k` distinct labels of `labels` closest to `referent`, best first (ties by
    /// label text); none under [`MIN_CLOSENESS`], so an unrelated scene suggests nothing.
    pub fn closest_labels<'a>(
        &self,
        referent: &str,
        labels: impl IntoIterator<Item = &'a str>,
        k: usize,
    ) -> Vec<ClosestLabel> {
        let query = self.phrase(referent);
        let mut seen = std::collections::HashSet::new();
        let mut ranked: Vec<ClosestLabel> = labels
            .into_iter()
            .filter(|l| seen.insert(*l))
            .map(|label| ClosestLabel {
                label: label.to_owned(),
                score: closeness(&query, &self.phrase(label)),
            })
            .collect();
        ranked.retain(|c| c.score >= MIN_CLOSENESS);
        ranked.sort_by(|a, b| {
            b.score
                .total_cmp(&a.score)
                .then_with(|| a.label.cmp(&b.label))
        });
        ranked.truncate(k);
        ranked
    }
}

/// The rules of ranks 1–3: on the words as written, then through the synonym table.
fn rule_match(query: &Phrase, candidate: &Phrase) -> Option<LabelMatch> {
    head_match(&query.plain, &candidate.plain)
        .or_else(|| head_match(&query.words, &candidate.words).map(|_| LabelMatch::Synonym))
}

/// Same head noun and every qualifier of `query` among `label`'s: [`LabelMatch::Exact`]
/// when nothing is left over, else [`LabelMatch::Head`].
fn head_match(query: &[String], label: &[String]) -> Option<LabelMatch> {
    let (head, want) = query.split_last()?;
    let (label_head, have) = label.split_last()?;
    if head != label_head {
        return None;
    }
    let mut available: Vec<&String> = have.iter().collect();
    for q in want {
        let pos = available.iter().position(|h| *h == q)?;
        available.swap_remove(pos);
    }
    Some(if available.is_empty() {
        LabelMatch::Exact
    } else {
        LabelMatch::Head
    })
}

/// How close two phrases are, in `[0, 1]`: the better of their words as written and
/// their words after synonyms (a misspelt `fridg` is close to "fridge" as written, not to
/// its canonical `refrigerator`).
fn closeness(a: &Phrase, b: &Phrase) -> f64 {
    words_closeness(&a.plain, &b.plain).max(words_closeness(&a.words, &b.words))
}

/// The larger of word overlap (Jaccard) and 1 − edit distance / length of the texts.
fn words_closeness(a: &[String], b: &[String]) -> f64 {
    let sa: std::collections::HashSet<&String> = a.iter().collect();
    let sb: std::collections::HashSet<&String> = b.iter().collect();
    let union = sa.union(&sb).count();
    let jaccard = if union == 0 {
        0.0
    } else {
        sa.intersection(&sb).count() as f64 / union as f64
    };
    let (ta, tb): (Vec<char>, Vec<char>) =
        (a.join(" ").chars().collect(), b.join(" ").chars().collect());
    let longest = ta.len().max(tb.len());
    let edit = if longest == 0 {
        0.0
    } else {
        1.0 - levenshtein(&ta, &tb) as f64 / longest as f64
    };
    jaccard.max(edit)
}

/// Edit distance (insertions, deletions, substitutions) between two character strings.
pub fn levenshtein(a: &[char], b: &[char]) -> usize {
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = if ca == cb {
                diagonal
            } else {
                1 + diagonal.min(above).min(row[j])
            };
            diagonal = above;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_table_parses() {
        let table = SynonymTable::parse(SYNONYMS).unwrap();
        assert!(table.canonical_phrases().count() >= 25);
        // Canonical phrases are fixed points, so canonicalising twice changes nothing.
        for canonical in table.canonical_phrases() {
            let w = words(&canonical);
            assert_eq!(table.canonicalize(&w), w, "{canonical}");
        }
    }

    #[test]
    fn plurals() {
        for (plural, single) in [
            ("boxes", "box"),
            ("shelves", "shelf"),
            ("benches", "bench"),
            ("glasses", "glass"),
            ("batteries", "battery"),
            ("dishes", "dish"),
            ("knives", "knife"),
            ("chairs", "chair"),
            ("people", "person"),
            ("children", "child"),
            ("cookies", "cookie"),
            ("shoes", "shoe"),
            ("tomatoes", "tomato"),
            ("buses", "bus"),
            ("toys", "toy"),
            ("tvs", "tv"),
            ("gloves", "glove"),
            ("houses", "house"),
            ("sofas", "sofa"),
            ("menus", "menu"),
            ("matches", "match"),
        ] {
            assert_eq!(singular(plural), single, "{plural}");
            assert_eq!(singular(single), single, "{single} must stay singular");
        }
        for word in [
            "glass", "bus", "series", "lens", "news", "gas", "cactus", "tennis", "box",
        ] {
            assert_eq!(singular(word), word);
        }
    }

    #[test]
    fn irregular_singulars_are_fixed_points() {
        for (_, s) in IRREGULAR {
            assert_eq!(singular(s), *s);
        }
        for w in INVARIANT.iter().chain(IE_WORDS) {
            assert_eq!(singular(w), *w);
        }
    }

    #[test]
    fn normalisation() {
        assert_eq!(normalize("Red_Sofas"), "red sofa");
        assert_eq!(normalize("  trash-can  "), "trash can");
        assert_eq!(normalize("Book  Shelves"), "book shelf");
        assert_eq!(normalize("green_plush_toy"), "green plush toy");
        assert_eq!(normalize("__"), "");
    }

    #[test]
    fn head_noun_and_qualifiers() {
        let m = LabelMatcher::new();
        assert_eq!(m.matches("sofa", "red sofa"), Some(LabelMatch::Head));
        assert_eq!(m.matches("sofa", "blue sofa"), Some(LabelMatch::Head));
        assert_eq!(m.matches("red_sofa", "red sofa"), Some(LabelMatch::Exact));
        assert_eq!(m.matches("red_sofa", "Red Sofas"), Some(LabelMatch::Exact));
        assert_eq!(m.matches("red_sofa", "blue sofa"), None);
        assert_eq!(m.matches("red_sofa", "sofa"), None);
        assert_eq!(m.matches("sofa", "sofa chair"), None);
        assert_eq!(m.matches("table", "dining table"), Some(LabelMatch::Head));
        assert_eq!(
            m.matches("big_red_sofa", "red big sofa"),
            Some(LabelMatch::Exact)
        );
        assert_eq!(m.matches("", "sofa"), None);
    }

    #[test]
    fn synonyms() {
        let m = LabelMatcher::new();
        assert_eq!(m.matches("couch", "sofa"), Some(LabelMatch::Synonym));
        assert_eq!(m.matches("couch", "Couches"), Some(LabelMatch::Exact));
        assert_eq!(
            m.matches("red_couch", "red sofa"),
            Some(LabelMatch::Synonym)
        );
        assert_eq!(m.matches("couch", "red sofa"), Some(LabelMatch::Synonym));
        for label in ["trash can", "dustbin", "garbage can", "waste basket"] {
            assert_eq!(
                m.matches("trash_bin", label),
                Some(LabelMatch::Synonym),
                "{label}"
            );
        }
        assert_eq!(
            m.matches("trash_bin", "trash bins"),
            Some(LabelMatch::Exact)
        );
        assert_eq!(m.matches("dustbin", "dustbin"), Some(LabelMatch::Exact));
        assert_eq!(m.matches("tv", "television"), Some(LabelMatch::Synonym));
        assert_eq!(
            m.matches("fridge", "refrigerator"),
            Some(LabelMatch::Synonym)
        );
        assert_eq!(m.matches("shelf", "bookshelf"), Some(LabelMatch::Synonym));
        assert_eq!(m.matches("chair", "armchair"), Some(LabelMatch::Synonym));
        assert_eq!(m.matches("bin", "dustbin"), Some(LabelMatch::Synonym));
        assert_eq!(m.matches("tv", "tv stand"), None);
        assert_eq!(
            m.matches("tv_stand", "television stand"),
            Some(LabelMatch::Synonym)
        );
    }

    #[test]
    fn ranks_order_the_rules() {
        let m = LabelMatcher::new();
        let rank = |q: &str, l: &str| m.matches(q, l).map(|k| k.rank());
        // The cases: the exact label beats the qualified one and the synonym.
        assert_eq!(rank("dustbin", "dustbin"), Some(1));
        assert_eq!(rank("dustbin", "red dustbin"), Some(2));
        assert_eq!(rank("dustbin", "trash can"), Some(3));
        assert_eq!(rank("purple_elevator", "purple elevator"), Some(1));
        assert_eq!(rank("purple_elevator", "purple door elevator"), Some(2));
        assert_eq!(LabelMatch::Similar { score: 0.9 }.rank(), 4);
        assert_eq!(LabelMatch::Head.rule(), "head noun");
    }

    #[test]
    fn custom_table_and_errors() {
        let table = SynonymTable::parse("# c\nmug, cup\n\nkettle, teapot, tea pot\n").unwrap();
        let m = LabelMatcher::new().with_synonyms(table);
        assert_eq!(m.matches("cup", "mugs"), Some(LabelMatch::Synonym));
        assert_eq!(m.matches("tea_pot", "kettle"), Some(LabelMatch::Synonym));
        assert_eq!(m.matches("couch", "sofa"), None);
        let err = SynonymTable::parse("a, b\nc, b\n").unwrap_err();
        assert!(matches!(err, Error::Synonyms { line: 2, .. }), "{err}");
        let err = SynonymTable::parse("a, , b\n").unwrap_err();
        assert!(matches!(err, Error::Synonyms { line: 1, .. }), "{err}");
    }

    #[test]
    fn similarity_hook() {
        let m = LabelMatcher::new().with_similarity(
            |referent: &str, label: &str| {
                if referent == "teddy" && label == "plush bear" {
                    0.9
                } else {
                    0.1
                }
            },
            0.8,
        );
        assert_eq!(
            m.matches("teddy", "plush bear"),
            Some(LabelMatch::Similar { score: 0.9 })
        );
        assert_eq!(m.matches("teddy", "kettle"), None);
        // Rule matches win over the hook.
        assert_eq!(m.matches("sofa", "red sofa"), Some(LabelMatch::Head));
    }

    #[test]
    fn closest_labels_rank_by_overlap_and_edit_distance() {
        let m = LabelMatcher::new();
        let labels = [
            "tea kettle",
            "kettle bell",
            "sofa",
            "television",
            "ketle",
            "sofa",
        ];
        let closest = m.closest_labels("kettel", labels, 3);
        assert_eq!(closest.len(), 3);
        assert_eq!(closest[0].label, "ketle");
        let closest = m.closest_labels("green_kettle", labels, 10);
        let listed: Vec<&str> = closest.iter().map(|c| c.label.as_str()).collect();
        assert!(listed.contains(&"tea kettle"), "{listed:?}");
        assert!(
            !listed.contains(&"sofa") && !listed.contains(&"television"),
            "{listed:?}"
        );
        assert_eq!(closest[0].label, "tea kettle");
        assert!(closest.windows(2).all(|w| w[0].score >= w[1].score));
        let twice = m.closest_labels("sofa", ["sofa", "sofa", "zebra"], 10);
        assert_eq!(
            twice.len(),
            1,
            "duplicates are listed once, unrelated labels not at all"
        );
        // The documented examples of MIN_CLOSENESS.
        let score = |a: &str, b: &str| closeness(&m.phrase(a), &m.phrase(b));
        assert!(
            (score("kettel", "kettle") - 0.67).abs() < 0.01,
            "{}",
            score("kettel", "kettle")
        );
        assert!((score("green_kettle", "kettle bell") - 0.33).abs() < 0.01);
        assert!((score("green_kettle", "tea kettle") - 0.67).abs() < 0.01);
        assert!((score("xylophone", "laptop") - 0.33).abs() < 0.01);
        assert!(
            (score("sofa", "zebra") - 0.2).abs() < 0.01,
            "{}",
            score("sofa", "zebra")
        );
        assert!(
            m.closest_labels("xylophone", ["sofa", "table", "lamp"], 5)
                .is_empty()
        );
    }

    #[test]
    fn levenshtein_distances() {
        let d = |a: &str, b: &str| {
            levenshtein(
                &a.chars().collect::<Vec<_>>(),
                &b.chars().collect::<Vec<_>>(),
            )
        };
        assert_eq!(d("kitten", "sitting"), 3);
        assert_eq!(d("", "abc"), 3);
        assert_eq!(d("abc", "abc"), 0);
        assert_eq!(d("flaw", "lawn"), 2);
    }
}

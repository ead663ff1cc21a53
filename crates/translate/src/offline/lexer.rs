//! Normalisation and tokenisation of an instruction.
//!
//! Words are lower-cased and contractions expanded (`dont` → `do not`, `that's` → `that
//! is`, `infront` → `in front`), every token keeping the byte span of the text it came
//! from so that refusals can quote the instruction exactly.

use std::ops::Range;

/// One token: a lower-cased word or a punctuation mark, with its span in the instruction.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Token {
    /// Normalised text (`"go"`, `","`).
    pub text: String,
    /// Byte range in the original instruction.
    pub span: Range<usize>,
}

impl Token {
    /// Whether the token is a sentence-ending mark (`.`, `?`, `!`, `;`).
    pub fn is_sentence_end(&self) -> bool {
        matches!(self.text.as_str(), "." | "?" | "!" | ";")
    }
}

/// Splits an instruction into normalised tokens.
pub fn tokenize(input: &str) -> Vec<Token> {
    let mut raw: Vec<(String, Range<usize>)> = Vec::new();
    let mut chars = input.char_indices().peekable();
    while let Some(&(start, c)) = chars.peek() {
        if c.is_alphanumeric() {
            let mut end = start;
            let mut word = String::new();
            while let Some(&(i, c)) = chars.peek() {
                let apostrophe = matches!(c, '\'' | '’');
                let joiner = apostrophe || c == '-';
                if c.is_alphanumeric() {
                    word.extend(c.to_lowercase());
                } else if joiner && next_is_alnum(input, i + c.len_utf8()) && !word.is_empty() {
                    word.push(if apostrophe { '\'' } else { '-' });
                } else {
                    break;
                }
                end = i + c.len_utf8();
                chars.next();
            }
            raw.push((word, start..end));
        } else {
            chars.next();
            if matches!(c, ',' | '.' | '?' | '!' | ';' | ':') {
                let text = if c == ':' {
                    ","
                } else {
                    &input[start..start + c.len_utf8()]
                };
                raw.push((text.to_owned(), start..start + c.len_utf8()));
            }
        }
    }
    let mut tokens = Vec::with_capacity(raw.len() + 4);
    for (index, (word, span)) in raw.iter().enumerate() {
        let next = raw.get(index + 1).map(|(w, _)| w.as_str());
        for part in expand(word, next) {
            tokens.push(Token {
                text: part.to_owned(),
                span: span.clone(),
            });
        }
    }
    tokens
}

fn next_is_alnum(input: &str, at: usize) -> bool {
    input
        .get(at..)
        .and_then(|rest| rest.chars().next())
        .is_some_and(char::is_alphanumeric)
}

/// Contractions and run-together words, each expanded to the words the grammar reads.
fn expand<'a>(word: &'a str, next: Option<&str>) -> Vec<&'a str> {
    let spatial_next = matches!(
        next,
        Some(
            "at" | "on"
                | "in"
                | "under"
                | "behind"
                | "next"
                | "near"
                | "by"
                | "beside"
                | "between"
                | "above"
                | "below"
                | "inside"
                | "over"
                | "underneath"
                | "beneath"
        )
    );
    match word {
        "dont" | "don't" => vec!["do", "not"],
        "doesnt" | "doesn't" => vec!["does", "not"],
        "didnt" | "didn't" => vec!["did", "not"],
        "cant" | "can't" | "cannot" => vec!["can", "not"],
        "wont" | "won't" => vec!["will", "not"],
        "shouldnt" | "shouldn't" => vec!["should", "not"],
        "mustnt" | "mustn't" => vec!["must", "not"],
        "havent" | "haven't" => vec!["have", "not"],
        "hasnt" | "hasn't" => vec!["has", "not"],
        "isnt" | "isn't" => vec!["is", "not"],
        "arent" | "aren't" => vec!["are", "not"],
        "that's" | "thats" => vec!["that", "is"],
        "it's" => vec!["it", "is"],
        "its" if spatial_next => vec!["it", "is"],
        "there's" | "theres" => vec!["there", "is"],
        "i'm" | "im" => vec!["i", "am"],
        "i'll" => vec!["i", "will"],
        "you're" => vec!["you", "are"],
        "you've" => vec!["you", "have"],
        "i've" => vec!["i", "have"],
        "let's" | "lets" => vec!["let", "us"],
        "infront" => vec!["in", "front"],
        "ontop" => vec!["on", "top"],
        "nextto" => vec!["next", "to"],
        "watchout" => vec!["watch", "out"],
        "into" => vec!["in"],
        "thru" => vec!["through"],
        "onto" => vec!["on"],
        _ => vec![word],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn texts(input: &str) -> Vec<String> {
        tokenize(input).into_iter().map(|t| t.text).collect()
    }

    #[test]
    fn contractions_expand_and_keep_spans() {
        let tokens = tokenize("Dont go infront, it's here.");
        let words: Vec<_> = tokens.iter().map(|t| t.text.as_str()).collect();
        assert_eq!(
            words,
            [
                "do", "not", "go", "in", "front", ",", "it", "is", "here", "."
            ]
        );
        assert_eq!(tokens[0].span, 0..4);
        assert_eq!(tokens[1].span, 0..4);
        assert_eq!(tokens[3].span, 8..15);
    }

    #[test]
    fn apostrophes_and_hyphens_stay_inside_words() {
        assert_eq!(texts("McDonald's 7-up can"), ["mcdonald's", "7-up", "can"]);
        assert_eq!(
            texts("its at the same place"),
            ["it", "is", "at", "the", "same", "place"]
        );
        assert_eq!(texts("its handle"), ["its", "handle"]);
    }

    #[test]
    fn unicode_does_not_break_spans() {
        let tokens = tokenize("go to the café’s door");
        assert_eq!(tokens.last().map(|t| t.span.clone()), Some(20..24));
    }
}

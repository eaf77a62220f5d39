//! PDDL tokens: parentheses and words, each with its byte range. Comments run from `;` to the end of line.

use super::error::SourceSpan;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Tok<'s> {
    Open,
    Close,
    /// A name, keyword (`:types`), variable (`?x`), number or operator, as written.
    Word(&'s str),
    Eof,
}

#[derive(Clone, Copy, Debug)]
pub struct Lexer<'s> {
    src: &'s str,
    pos: usize,
}

impl<'s> Lexer<'s> {
    pub const fn new(src: &'s str) -> Self {
        Lexer { src, pos: 0 }
    }

    /// The source text of `span`.
    pub fn text(&self, span: SourceSpan) -> &'s str {
        self.src.get(span.start as usize..span.end as usize).unwrap_or_default()
    }

    /// The next token. Every call advances by at least one byte or returns `Eof`, so a loop over tokens
    /// is bounded by the length of the input.
    pub fn next_token(&mut self) -> (Tok<'s>, SourceSpan) {
        let bytes = self.src.as_bytes();
        let class = |at: usize| {
            bytes.get(at).map_or(Class::End, |&b| CLASS.get(usize::from(b)).copied().unwrap_or(Class::Word))
        };
        loop {
            match class(self.pos) {
                Class::Space => self.pos += 1,
                Class::Comment => {
                    self.pos = bytes
                        .get(self.pos..)
                        .and_then(|r| r.iter().position(|&c| c == b'\n'))
                        .map_or(bytes.len(), |n| self.pos + n);
                }
                _ => break,
            }
        }
        let start = self.pos;
        let tok = match class(start) {
            Class::End => Tok::Eof,
            Class::Open => {
                self.pos += 1;
                Tok::Open
            }
            Class::Close => {
                self.pos += 1;
                Tok::Close
            }
            _ => {
                self.pos += 1;
                while class(self.pos) == Class::Word {
                    self.pos += 1;
                }
                // Words end at ASCII bytes, so both ends are char boundaries.
                Tok::Word(self.src.get(start..self.pos).unwrap_or(""))
            }
        };
        (tok, span(start, self.pos))
    }
}

/// What a byte does to the lexer (`End`: past the input).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Class {
    Word,
    Space,
    Comment,
    Open,
    Close,
    End,
}

/// The class of every byte: one lookup per byte instead of a chain of tests. Computed by the compiler
/// only: an index out of range fails the build, never a run.
#[allow(clippy::indexing_slicing)]
const CLASS: [Class; 256] = {
    let mut class = [Class::Word; 256];
    let mut b = 0;
    while b < 256 {
        if (b as u8).is_ascii_whitespace() {
            class[b] = Class::Space;
        }
        b += 1;
    }
    class[b';' as usize] = Class::Comment;
    class[b'(' as usize] = Class::Open;
    class[b')' as usize] = Class::Close;
    class
};

fn span(start: usize, end: usize) -> SourceSpan {
    let clamp = |x: usize| u32::try_from(x).unwrap_or(u32::MAX);
    SourceSpan { start: clamp(start), end: clamp(end) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_words_parens_and_comments() {
        let mut lx = Lexer::new("(define ; comment (\n (domain Rover)) ?x-1");
        let mut toks = heapless::Vec::<_, 16>::new();
        loop {
            let (t, s) = lx.next_token();
            toks.push((t, s.start)).unwrap();
            if t == Tok::Eof {
                break;
            }
        }
        assert_eq!(
            toks.as_slice(),
            &[
                (Tok::Open, 0),
                (Tok::Word("define"), 1),
                (Tok::Open, 21),
                (Tok::Word("domain"), 22),
                (Tok::Word("Rover"), 29),
                (Tok::Close, 34),
                (Tok::Close, 35),
                (Tok::Word("?x-1"), 37),
                (Tok::Eof, 41),
            ]
        );
        // Every ASCII space ends a word; a byte beyond ASCII is part of one.
        let mut lx = Lexer::new("a\tb\rc\x0cd\ne f\u{e9}g;h");
        let words: heapless::Vec<_, 8> = core::iter::from_fn(|| match lx.next_token().0 {
            Tok::Word(w) => Some(w),
            _ => None,
        })
        .collect();
        assert_eq!(words.as_slice(), &["a", "b", "c", "d", "e", "f\u{e9}g"]);
    }
}

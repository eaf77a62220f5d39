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
        while let Some(&b) = bytes.get(self.pos) {
            if b == b';' {
                self.pos = bytes
                    .get(self.pos..)
                    .and_then(|r| r.iter().position(|&c| c == b'\n'))
                    .map_or(bytes.len(), |n| self.pos + n);
            } else if b.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
        let start = self.pos;
        let tok = match bytes.get(start) {
            None => Tok::Eof,
            Some(b'(') => {
                self.pos += 1;
                Tok::Open
            }
            Some(b')') => {
                self.pos += 1;
                Tok::Close
            }
            Some(_) => {
                let len = bytes
                    .get(start..)
                    .and_then(|r| r.iter().position(|&c| c.is_ascii_whitespace() || matches!(c, b'(' | b')' | b';')))
                    .unwrap_or(bytes.len() - start);
                self.pos = start + len;
                // Words end at ASCII bytes, so both ends are char boundaries.
                Tok::Word(self.src.get(start..self.pos).unwrap_or(""))
            }
        };
        (tok, span(start, self.pos))
    }
}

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
    }
}

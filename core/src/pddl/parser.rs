//! Recursive-descent parser from tokens to the [`ast`](super::ast), resolving every name as it goes.
//!
//! Recursion happens only inside conditions, effects and expressions, and each level counts against
//! [`MAX_DEPTH`]; every other loop consumes a token per turn, so parsing is bounded by the input length.

use super::ast::*;
use super::error::{ErrorKind, NameKind, PddlError, SourceSpan, Unsupported};
use super::lexer::{Lexer, Tok};
use super::table::{InsertError, Table};
use crate::limits::{Limit, MAX_ARITY, MAX_DEPTH, MAX_TYPE_LINKS, MAX_TYPES};
use crate::num::Fixed;
use crate::time::Time;
use heapless::Vec;

type Result<T> = core::result::Result<T, PddlError>;

fn error<T>(kind: ErrorKind, span: SourceSpan) -> Result<T> {
    Err(PddlError { kind, span })
}

fn full(limit: Limit, span: SourceSpan) -> PddlError {
    PddlError { kind: ErrorKind::Capacity(limit), span }
}

/// Pushes onto a pool, or names the limit that ran out.
fn push<T, const N: usize>(pool: &mut Vec<T, N>, item: T, limit: Limit, span: SourceSpan) -> Result<u16> {
    let index = pool.len();
    pool.push(item).map_err(|_| full(limit, span))?;
    u16::try_from(index).map_err(|_| full(limit, span))
}

/// Adds a declared name, mapping the table's refusal to an error at `span`.
fn declare<'s, T, const N: usize>(
    table: &mut Table<'s, T, N>,
    name: &'s str,
    item: T,
    kind: NameKind,
    limit: Limit,
    span: SourceSpan,
) -> Result<usize> {
    table.insert(name, item).map_err(|e| match e {
        InsertError::Full => full(limit, span),
        InsertError::Duplicate(_) => PddlError { kind: ErrorKind::Duplicate(kind), span },
    })
}

fn span_from(start: usize, end: usize) -> Span {
    Span { start: u16::try_from(start).unwrap_or(u16::MAX), len: u16::try_from(end.saturating_sub(start)).unwrap_or(0) }
}

fn is_name(w: &str) -> bool {
    let mut bytes = w.bytes();
    bytes.next().is_some_and(|b| b.is_ascii_alphabetic())
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

fn is_variable(w: &str) -> bool {
    w.strip_prefix('?').is_some_and(is_name)
}

fn looks_numeric(w: &str) -> bool {
    let body = w.strip_prefix('-').unwrap_or(w);
    body.bytes().next().is_some_and(|b| b.is_ascii_digit() || b == b'.')
}

/// One step of a typed list (`a b - t c`): a listed name, or the type that applies to the last `count`.
enum Typed<'s> {
    Name(&'s str, SourceSpan),
    Type {
        count: usize,
        name: &'s str,
        span: SourceSpan,
    },
    /// `- (either a b)` after `count` names.
    Either {
        count: usize,
        either: Either<'s>,
    },
}

/// `(either a b ...)`, read: its text, which names the union type it stands for, and where it is.
struct Either<'s> {
    text: &'s str,
    span: SourceSpan,
}

impl<'s> Either<'s> {
    /// Its member type names, with their spans in the source (read again from its text).
    fn members(&self) -> impl Iterator<Item = (&'s str, SourceSpan)> + use<'s> {
        let (mut lexer, base, mut keyword) = (Lexer::new(self.text), self.span.start, true);
        // Every token advances the lexer; the text ends.
        core::iter::from_fn(move || {
            loop {
                match lexer.next_token() {
                    (Tok::Word(w), s) if !core::mem::replace(&mut keyword, false) => {
                        return Some((w, SourceSpan { start: s.start + base, end: s.end + base }));
                    }
                    (Tok::Eof, _) => return None,
                    _ => {}
                }
            }
        })
    }
}

struct Parser<'s> {
    lexer: Lexer<'s>,
    peeked: Option<(Tok<'s>, SourceSpan)>,
    /// The span of the last token consumed.
    last: SourceSpan,
}

impl<'s> Parser<'s> {
    fn new(src: &'s str) -> Self {
        Parser { lexer: Lexer::new(src), peeked: None, last: SourceSpan::default() }
    }

    fn peek_full(&mut self) -> (Tok<'s>, SourceSpan) {
        *self.peeked.get_or_insert_with(|| self.lexer.next_token())
    }

    fn peek(&mut self) -> Tok<'s> {
        self.peek_full().0
    }

    /// The token after the next one.
    fn peek_second(&mut self) -> Tok<'s> {
        self.peek_full();
        let mut ahead = self.lexer;
        ahead.next_token().0
    }

    #[inline(always)]
    fn bump(&mut self) -> (Tok<'s>, SourceSpan) {
        let t = match self.peeked.take() {
            Some(t) => t,
            None => self.lexer.next_token(),
        };
        self.last = t.1;
        t
    }

    /// An error about the next token, which is not `expected`.
    fn unexpected<T>(&mut self, expected: &'static str) -> Result<T> {
        let (tok, span) = self.peek_full();
        match tok {
            Tok::Eof => error(ErrorKind::UnexpectedEof { expected }, span),
            _ => error(ErrorKind::Unexpected { expected }, span),
        }
    }

    fn open(&mut self, expected: &'static str) -> Result<SourceSpan> {
        match self.peek_full() {
            (Tok::Open, span) => {
                self.bump();
                Ok(span)
            }
            _ => self.unexpected(expected),
        }
    }

    fn close(&mut self) -> Result<SourceSpan> {
        match self.peek_full() {
            (Tok::Close, span) => {
                self.bump();
                Ok(span)
            }
            _ => self.unexpected("')'"),
        }
    }

    /// Consumes a `)` if it is next.
    fn at_close(&mut self) -> bool {
        let close = self.peek() == Tok::Close;
        if close {
            self.bump();
        }
        close
    }

    fn word(&mut self, expected: &'static str) -> Result<(&'s str, SourceSpan)> {
        match self.peek_full() {
            (Tok::Word(w), span) => {
                self.bump();
                Ok((w, span))
            }
            _ => self.unexpected(expected),
        }
    }

    /// The word `keyword`; `quoted` names it in the error.
    fn keyword(&mut self, keyword: &'static str, quoted: &'static str) -> Result<SourceSpan> {
        match self.peek_full() {
            (Tok::Word(w), span) if w.eq_ignore_ascii_case(keyword) => {
                self.bump();
                Ok(span)
            }
            _ => self.unexpected(quoted),
        }
    }

    fn name(&mut self, expected: &'static str) -> Result<(&'s str, SourceSpan)> {
        let (w, span) = self.word(expected)?;
        if is_name(w) { Ok((w, span)) } else { error(ErrorKind::InvalidName, span) }
    }

    fn number(&mut self) -> Result<(Fixed, SourceSpan)> {
        let (w, span) = self.word("number")?;
        if !looks_numeric(w) {
            return error(ErrorKind::Unexpected { expected: "number" }, span);
        }
        Fixed::parse(w).map(|x| (x, span)).map_err(|e| PddlError { kind: ErrorKind::Number(e), span })
    }

    /// `(define (KIND NAME)`.
    fn header(&mut self, kind: &'static str, quoted: &'static str) -> Result<&'s str> {
        self.open("'(define'")?;
        self.keyword("define", "'define'")?;
        self.open("'('")?;
        self.keyword(kind, quoted)?;
        let (name, _) = self.name("name")?;
        self.close()?;
        Ok(name)
    }

    /// After the final `)`: only whitespace and comments.
    fn end(&mut self) -> Result<()> {
        match self.peek_full() {
            (Tok::Eof, _) => Ok(()),
            (_, span) => error(ErrorKind::TrailingInput, span),
        }
    }

    /// The next section keyword, after its `(`; `None` at the closing `)` of the definition.
    fn section(&mut self) -> Result<Option<(&'s str, SourceSpan)>> {
        if self.at_close() {
            return Ok(None);
        }
        self.open("section or ')'")?;
        self.word("section keyword").map(Some)
    }

    /// Reads `:requirements` keywords up to `)`.
    fn requirements(&mut self) -> Result<Requirements> {
        let mut req = Requirements(0);
        while !self.at_close() {
            let (w, span) = self.word("requirement")?;
            if let Some(i) = REQUIREMENTS.iter().position(|r| r.eq_ignore_ascii_case(w)) {
                req.0 |= 1 << i;
            } else if UNSUPPORTED_REQUIREMENTS.iter().any(|r| r.eq_ignore_ascii_case(w)) {
                return error(ErrorKind::Unsupported(Unsupported::Requirement), span);
            } else {
                return error(ErrorKind::UnknownRequirement, span);
            }
        }
        Ok(req)
    }

    /// Reads a typed list up to and including `)`; names are variables when `variables`.
    fn typed_list(&mut self, variables: bool, mut each: impl FnMut(Typed<'s>) -> Result<()>) -> Result<()> {
        let mut count = 0;
        loop {
            match self.peek_full() {
                (Tok::Close, _) => {
                    self.bump();
                    return Ok(());
                }
                (Tok::Word("-"), _) => {
                    self.bump();
                    if self.peek() == Tok::Open {
                        let either = self.either()?;
                        each(Typed::Either { count, either })?;
                        count = 0;
                        continue;
                    }
                    let (name, span) = self.name("type name")?;
                    each(Typed::Type { count, name, span })?;
                    count = 0;
                }
                (Tok::Word(w), span) => {
                    self.bump();
                    if variables && !w.starts_with('?') {
                        return error(ErrorKind::Unexpected { expected: "variable" }, span);
                    }
                    let ok = if variables { is_variable(w) } else { is_name(w) };
                    if !ok {
                        return error(ErrorKind::InvalidName, span);
                    }
                    each(Typed::Name(w, span))?;
                    count += 1;
                }
                _ => return self.unexpected(if variables { "variable" } else { "name" }),
            }
        }
    }

    /// Reads `(either a b ...)`.
    fn either(&mut self) -> Result<Either<'s>> {
        let start = self.open("'(' before either")?;
        self.keyword("either", "'either'")?;
        let mut members = 0;
        while !self.at_close() {
            let (_, span) = self.name("type name")?;
            members += 1;
            if members > MAX_TYPE_LINKS {
                return error(ErrorKind::Capacity(Limit::TypeLinks), span);
            }
        }
        if members == 0 {
            return error(ErrorKind::Unexpected { expected: "type name" }, self.last);
        }
        let span = SourceSpan { start: start.start, end: self.last.end };
        Ok(Either { text: self.lexer.text(span), span })
    }

    /// Reads `(?a ?b - t ...)` into `params`, returning its span there.
    fn params(&mut self, domain: &mut Domain<'s>) -> Result<Span> {
        self.open("'(' before the parameters")?;
        self.param_list(domain)
    }

    /// Reads `?a ?b - t ...)` into `params`, returning its span there.
    fn param_list(&mut self, domain: &mut Domain<'s>) -> Result<Span> {
        let start = domain.params.len();
        let Domain { params, types, links, .. } = domain;
        self.typed_list(true, |item| match item {
            Typed::Name(name, span) => {
                let listed = params.get(start..).unwrap_or_default();
                if listed.iter().any(|p| p.name.eq_ignore_ascii_case(name)) {
                    return error(ErrorKind::Duplicate(NameKind::Variable), span);
                }
                if listed.len() >= MAX_ARITY {
                    return error(ErrorKind::Capacity(Limit::Arity), span);
                }
                push(params, Param { name, ty: TypeId::OBJECT }, Limit::DomainParams, span).map(drop)
            }
            Typed::Type { count, name, span } => {
                let ty = lookup_type(types, name, span)?;
                let from = params.len().saturating_sub(count);
                params.get_mut(from..).unwrap_or_default().iter_mut().for_each(|p| p.ty = ty);
                Ok(())
            }
            Typed::Either { count, either } => {
                // A type of its own, named by its text, whose subtypes are its members.
                let ty = match types.find(either.text) {
                    Some(i) => TypeId(i as u8),
                    None => {
                        let mut members: Vec<TypeId, MAX_TYPE_LINKS> = Vec::new();
                        for (name, span) in either.members() {
                            let _ = members.push(lookup_type(types, name, span)?);
                        }
                        let kind = NameKind::Type;
                        let ty =
                            TypeId(declare(types, either.text, TypeId::OBJECT, kind, Limit::Types, either.span)? as u8);
                        for m in members {
                            links.push((m, ty)).map_err(|_| full(Limit::TypeLinks, either.span))?;
                        }
                        ty
                    }
                };
                let from = params.len().saturating_sub(count);
                params.get_mut(from..).unwrap_or_default().iter_mut().for_each(|p| p.ty = ty);
                Ok(())
            }
        })?;
        Ok(span_from(start, domain.params.len()))
    }

    /// Reads the objects of a typed list into `table` (constants or problem objects).
    fn objects(
        &mut self,
        table: &mut Table<'s, TypeId, { crate::limits::MAX_OBJECTS }>,
        types: &Table<'s, TypeId, MAX_TYPES>,
        taken: &dyn Fn(&str) -> bool,
    ) -> Result<()> {
        self.typed_list(false, |item| match item {
            Typed::Name(name, span) => {
                if taken(name) {
                    return error(ErrorKind::Duplicate(NameKind::Object), span);
                }
                declare(table, name, TypeId::OBJECT, NameKind::Object, Limit::Objects, span).map(drop)
            }
            Typed::Type { count, name, span } => {
                let ty = lookup_type(types, name, span)?;
                let from = table.len().saturating_sub(count);
                table.items_from_mut(from).iter_mut().for_each(|t| *t = ty);
                Ok(())
            }
            // An object of several types at once.
            Typed::Either { either, .. } => error(ErrorKind::Unsupported(Unsupported::EitherType), either.span),
        })
    }

    // ----- domain -----

    fn domain(&mut self, d: &mut Domain<'s>) -> Result<()> {
        d.name = self.header("domain", "'domain'")?;
        declare(&mut d.types, "object", TypeId::OBJECT, NameKind::Type, Limit::Types, SourceSpan::default())?;
        let mut seen = Seen::default();
        while let Some((kw, span)) = self.section()? {
            let key = kw.to_ascii_lowercase_key();
            if !matches!(key, Key::Action | Key::DurativeAction) {
                seen.once(key, span)?;
            }
            match key {
                Key::Requirements => d.requirements = self.requirements()?,
                Key::Types => self.types(d)?,
                Key::Constants => {
                    let Domain { constants, types, .. } = d;
                    self.objects(constants, types, &|_| false)?;
                }
                Key::Predicates => self.predicates(d)?,
                Key::Functions => self.functions(d)?,
                Key::DurativeAction => self.action(d, true)?,
                Key::Action => self.action(d, false)?,
                Key::Derived => return error(ErrorKind::Unsupported(Unsupported::DerivedPredicate), span),
                Key::Constraints => return error(ErrorKind::Unsupported(Unsupported::Constraints), span),
                _ => return error(ErrorKind::Unexpected { expected: "domain section" }, span),
            }
        }
        self.end()
    }

    fn types(&mut self, d: &mut Domain<'s>) -> Result<()> {
        // Types listed so far in this section (a parent named earlier is declared only implicitly).
        let mut listed = [false; MAX_TYPES];
        let mut pending: Vec<u8, MAX_TYPES> = Vec::new();
        let Domain { types, links, .. } = d;
        self.typed_list(false, |item| match item {
            Typed::Name(name, span) => {
                let index = match types.find(name) {
                    Some(i) if !listed.get(i).copied().unwrap_or(true) => i,
                    Some(_) => return error(ErrorKind::Duplicate(NameKind::Type), span),
                    None => declare(types, name, TypeId::OBJECT, NameKind::Type, Limit::Types, span)?,
                };
                if let Some(l) = listed.get_mut(index) {
                    *l = true;
                }
                pending.push(index as u8).map_err(|_| full(Limit::Types, span))
            }
            Typed::Type { name, span, .. } => {
                let parent = match types.find(name) {
                    Some(i) => i,
                    None => declare(types, name, TypeId::OBJECT, NameKind::Type, Limit::Types, span)?,
                };
                let parent = TypeId(parent as u8);
                for &child in &pending {
                    if is_subtype(types, links, parent, TypeId(child)) {
                        return error(ErrorKind::TypeCycle, span);
                    }
                    if let Some(p) = types.get_mut(usize::from(child)) {
                        *p = parent;
                    }
                }
                pending.clear();
                Ok(())
            }
            // `c - (either a b)`: `c` is a subtype of each.
            Typed::Either { either, .. } => {
                for (name, span) in either.members() {
                    let parent = match types.find(name) {
                        Some(i) => TypeId(i as u8),
                        None => TypeId(declare(types, name, TypeId::OBJECT, NameKind::Type, Limit::Types, span)? as u8),
                    };
                    for &child in &pending {
                        if is_subtype(types, links, parent, TypeId(child)) {
                            return error(ErrorKind::TypeCycle, span);
                        }
                        links.push((TypeId(child), parent)).map_err(|_| full(Limit::TypeLinks, span))?;
                    }
                }
                pending.clear();
                Ok(())
            }
        })
    }

    fn predicates(&mut self, d: &mut Domain<'s>) -> Result<()> {
        while !self.at_close() {
            self.open("'(' before a predicate")?;
            let (name, span) = self.name("predicate name")?;
            if d.predicates.find(name).is_some() {
                return error(ErrorKind::Duplicate(NameKind::Predicate), span);
            }
            let params = self.param_list(d)?;
            declare(&mut d.predicates, name, params, NameKind::Predicate, Limit::Predicates, span)?;
        }
        Ok(())
    }

    fn functions(&mut self, d: &mut Domain<'s>) -> Result<()> {
        loop {
            match self.peek_full() {
                (Tok::Close, _) => {
                    self.bump();
                    return Ok(());
                }
                (Tok::Word("-"), _) => {
                    self.bump();
                    let (ty, span) = self.word("'number'")?;
                    if !ty.eq_ignore_ascii_case("number") {
                        return error(ErrorKind::Unsupported(Unsupported::ObjectFluent), span);
                    }
                }
                _ => {
                    self.open("'(' before a function")?;
                    let (name, span) = self.name("function name")?;
                    if d.functions.find(name).is_some() {
                        return error(ErrorKind::Duplicate(NameKind::Function), span);
                    }
                    let params = self.param_list(d)?;
                    let external = name.get(..3).is_some_and(|p| p.eq_ignore_ascii_case("ef-"));
                    declare(
                        &mut d.functions,
                        name,
                        Function { params, external },
                        NameKind::Function,
                        Limit::Functions,
                        span,
                    )?;
                }
            }
        }
    }

    fn action(&mut self, d: &mut Domain<'s>, durative: bool) -> Result<()> {
        let (name, name_span) = self.name("action name")?;
        if d.actions.find(name).is_some() {
            return error(ErrorKind::Duplicate(NameKind::Action), name_span);
        }
        let mut action = Action {
            params: Span::default(),
            durative,
            duration: Vec::new(),
            conditions: Span::default(),
            effects: Span::default(),
        };
        let mut seen = Seen::default();
        while !self.at_close() {
            let (kw, span) = self.word("action keyword")?;
            let key = kw.to_ascii_lowercase_key();
            seen.once(key, span)?;
            match key {
                Key::Parameters => action.params = self.params(d)?,
                Key::Duration if durative => action.duration = self.duration(d, action.params)?,
                Key::Condition if durative => action.conditions = self.conditions(d, &action)?,
                Key::Precondition if !durative => action.conditions = self.conditions(d, &action)?,
                Key::Effect => action.effects = self.effects(d, &action)?,
                _ => return error(ErrorKind::Unexpected { expected: "action keyword" }, span),
            }
        }
        if durative && !seen.has(Key::Duration) {
            return error(ErrorKind::Missing(":duration"), name_span);
        }
        declare(&mut d.actions, name, action, NameKind::Action, Limit::Actions, name_span).map(drop)
    }

    fn duration(&mut self, d: &mut Domain<'s>, params: Span) -> Result<Vec<DurationBound, 2>> {
        let mut scope = ActionScope { domain: d, params, durative: true, timing: Timing::AtStart };
        let mut bounds = Vec::new();
        self.open("'(' before the duration constraint")?;
        if self.at_close() {
            return Ok(bounds);
        }
        let conjunction = matches!(self.peek(), Tok::Word(w) if w.eq_ignore_ascii_case("and"));
        if conjunction {
            self.bump();
            while !self.at_close() {
                self.open("'(' before a duration bound")?;
                self.duration_bound(&mut scope, &mut bounds)?;
            }
        } else {
            self.duration_bound(&mut scope, &mut bounds)?;
        }
        Ok(bounds)
    }

    /// `OP ?duration EXPR)`, after its `(`.
    fn duration_bound(&mut self, scope: &mut ActionScope<'_, 's>, bounds: &mut Vec<DurationBound, 2>) -> Result<()> {
        let (op, span) = self.word("comparison")?;
        let op = comparison(op)
            .filter(|op| matches!(op, Comparison::Equal | Comparison::LessEq | Comparison::GreaterEq))
            .ok_or(PddlError { kind: ErrorKind::Unexpected { expected: "'=', '<=' or '>='" }, span })?;
        self.keyword("?duration", "'?duration'")?;
        let value = self.expr(scope, 0)?;
        self.close()?;
        bounds
            .push(DurationBound { op, value })
            .map_err(|_| PddlError { kind: ErrorKind::Unexpected { expected: "at most two duration bounds" }, span })
    }

    fn conditions(&mut self, d: &mut Domain<'s>, action: &Action) -> Result<Span> {
        let start = d.conditions.len();
        let mut scope =
            ActionScope { domain: d, params: action.params, durative: action.durative, timing: Timing::AtStart };
        if action.durative {
            self.timed_condition(&mut scope, 0)?
        } else {
            self.condition(&mut scope, 0)?
        }
        Ok(span_from(start, scope.domain.conditions.len()))
    }

    fn effects(&mut self, d: &mut Domain<'s>, action: &Action) -> Result<Span> {
        let start = d.effects.len();
        let mut scope =
            ActionScope { domain: d, params: action.params, durative: action.durative, timing: Timing::AtStart };
        self.effect(&mut scope, 0, action.durative)?;
        Ok(span_from(start, scope.domain.effects.len()))
    }

    /// `(and T*)` or one `(at start C)`, `(over all C)`, `(at end C)`.
    fn timed_condition(&mut self, scope: &mut ActionScope<'_, 's>, depth: usize) -> Result<()> {
        let open = self.open("'(' before a timed condition")?;
        check_depth(depth, open)?;
        if self.at_close() {
            return Ok(());
        }
        let (head, span) = self.word("'at start', 'over all' or 'at end'")?;
        if head.eq_ignore_ascii_case("and") {
            while !self.at_close() {
                self.timed_condition(scope, depth + 1)?;
            }
            return Ok(());
        }
        scope.timing = self.timing(head, span, true)?;
        self.condition(scope, depth + 1)?;
        self.close().map(drop)
    }

    /// The time specifier starting with `head`: `at start`, `at end`, or (for conditions) `over all`.
    fn timing(&mut self, head: &str, span: SourceSpan, over_all: bool) -> Result<Timing> {
        if head.eq_ignore_ascii_case("at") {
            let (second, sspan) = self.word("'start' or 'end'")?;
            if second.eq_ignore_ascii_case("start") {
                Ok(Timing::AtStart)
            } else if second.eq_ignore_ascii_case("end") {
                Ok(Timing::AtEnd)
            } else {
                error(ErrorKind::Unexpected { expected: "'start' or 'end'" }, sspan)
            }
        } else if over_all && head.eq_ignore_ascii_case("over") {
            let (second, sspan) = self.word("'all'")?;
            if second.eq_ignore_ascii_case("all") {
                Ok(Timing::OverAll)
            } else {
                error(ErrorKind::Unexpected { expected: "'all'" }, sspan)
            }
        } else {
            let expected = if over_all { "'at start', 'over all' or 'at end'" } else { "'at start' or 'at end'" };
            error(ErrorKind::Unexpected { expected }, span)
        }
    }

    /// A goal description: `()`, `(and GD*)` or a literal; each literal goes to `scope.emit`.
    fn condition<S: Scope<'s>>(&mut self, scope: &mut S, depth: usize) -> Result<()> {
        let open = self.open("'(' before a condition")?;
        check_depth(depth, open)?;
        if self.at_close() {
            return Ok(());
        }
        let (head, span) = self.word("condition")?;
        match head.to_ascii_lowercase_key() {
            Key::And => {
                while !self.at_close() {
                    self.condition(scope, depth + 1)?;
                }
                Ok(())
            }
            Key::Not => {
                self.open("'(' after 'not'")?;
                let (head, span) = self.word("atom or equality")?;
                let literal = match head.to_ascii_lowercase_key() {
                    Key::Compare(op) => self.comparison_after_head(scope, op, depth, false)?,
                    Key::And | Key::Not | Key::Or | Key::Imply | Key::Forall | Key::Exists => {
                        return error(ErrorKind::Unsupported(Unsupported::NegatedConjunction), span);
                    }
                    _ => Literal::Atom { atom: self.atom_after_head(scope, head, span)?, positive: false },
                };
                scope.emit(literal, span)?;
                self.close().map(drop)
            }
            Key::Or => error(ErrorKind::Unsupported(Unsupported::Disjunction), span),
            Key::Imply => error(ErrorKind::Unsupported(Unsupported::Implication), span),
            Key::Forall | Key::Exists => error(ErrorKind::Unsupported(Unsupported::Quantifier), span),
            Key::Preference => error(ErrorKind::Unsupported(Unsupported::NonGoalPreference), span),
            Key::Compare(op) => {
                let literal = self.comparison_after_head(scope, op, depth, true)?;
                scope.emit(literal, span)
            }
            _ => {
                let atom = self.atom_after_head(scope, head, span)?;
                scope.emit(Literal::Atom { atom, positive: true }, span)
            }
        }
    }

    /// The operands of a comparison and its `)`: object equality when `=` relates two names or
    /// variables, else a numeric comparison. `positive == false` for a comparison under `not`.
    fn comparison_after_head<S: Scope<'s>>(
        &mut self,
        scope: &mut S,
        op: Comparison,
        depth: usize,
        positive: bool,
    ) -> Result<Literal> {
        let is_term = |t: Tok<'_>| matches!(t, Tok::Word(w) if !looks_numeric(w) && !w.eq_ignore_ascii_case("?duration") && !w.eq_ignore_ascii_case("total-time"));
        if op == Comparison::Equal && is_term(self.peek()) && is_term(self.peek_second()) {
            let (a, a_span) = self.word("object")?;
            let (b, b_span) = self.word("object")?;
            let (lhs, _) = scope.term(a, a_span)?;
            let (rhs, _) = scope.term(b, b_span)?;
            self.close()?;
            return Ok(Literal::Equal { lhs, rhs, positive });
        }
        let (_, span) = self.peek_full();
        let op = if positive {
            op
        } else {
            op.negated().ok_or(PddlError { kind: ErrorKind::Unsupported(Unsupported::NegatedConjunction), span })?
        };
        let lhs = self.expr(scope, depth + 1)?;
        let rhs = self.expr(scope, depth + 1)?;
        self.close()?;
        Ok(Literal::Compare { op, lhs, rhs })
    }

    /// The arguments and `)` of an atom whose `(` and predicate name were read.
    fn atom_after_head<S: Scope<'s>>(&mut self, scope: &mut S, head: &'s str, span: SourceSpan) -> Result<Atom> {
        let index = scope
            .domain()
            .predicates
            .find(head)
            .ok_or(PddlError { kind: ErrorKind::Undeclared(NameKind::Predicate), span })?;
        let predicate = PredicateId(index as u8);
        let declared = param_types(scope.domain().predicate_params(predicate));
        let args = self.arguments(scope, &declared, span)?;
        Ok(Atom { predicate, args })
    }

    /// The arguments and `)` of a fluent whose `(` and function name were read.
    fn fluent_after_head<S: Scope<'s>>(&mut self, scope: &mut S, head: &'s str, span: SourceSpan) -> Result<Fluent> {
        let index = scope
            .domain()
            .functions
            .find(head)
            .ok_or(PddlError { kind: ErrorKind::Undeclared(NameKind::Function), span })?;
        let function = FunctionId(index as u8);
        let declared = param_types(scope.domain().function_params(function));
        let args = self.arguments(scope, &declared, span)?;
        Ok(Fluent { function, args })
    }

    /// Reads arguments up to `)`, checking their number and types against `declared`.
    fn arguments<S: Scope<'s>>(
        &mut self,
        scope: &mut S,
        declared: &Vec<TypeId, MAX_ARITY>,
        head: SourceSpan,
    ) -> Result<Span> {
        let start = scope.terms_len();
        let mut found: usize = 0;
        loop {
            match self.peek_full() {
                (Tok::Close, _) => {
                    self.bump();
                    break;
                }
                (Tok::Word(w), span) => {
                    self.bump();
                    let (term, ty) = scope.term(w, span)?;
                    if declared.get(found).is_some_and(|&want| !scope.domain().is_subtype(ty, want)) {
                        return error(ErrorKind::ArgumentType, span);
                    }
                    scope.push_term(term, span)?;
                    found += 1;
                }
                _ => return self.unexpected("argument or ')'"),
            }
        }
        if found != declared.len() {
            let expected = declared.len() as u8;
            let found = u8::try_from(found).unwrap_or(u8::MAX);
            return error(ErrorKind::WrongArity { expected, found }, head);
        }
        Ok(span_from(start, scope.terms_len()))
    }

    /// `(and E*)`, one timed effect (durative) or one effect (instantaneous), into `scope.domain.effects`.
    fn effect(&mut self, scope: &mut ActionScope<'_, 's>, depth: usize, timed: bool) -> Result<()> {
        let open = self.open("'(' before an effect")?;
        check_depth(depth, open)?;
        if self.at_close() {
            return Ok(());
        }
        let (head, span) = self.word("effect")?;
        let key = head.to_ascii_lowercase_key();
        match key {
            Key::And => {
                while !self.at_close() {
                    self.effect(scope, depth + 1, timed)?;
                }
                return Ok(());
            }
            Key::When => return error(ErrorKind::Unsupported(Unsupported::ConditionalEffect), span),
            Key::Forall | Key::Exists => return error(ErrorKind::Unsupported(Unsupported::Quantifier), span),
            // An update with no time specifier in a durative action is PDDL 2.1's continuous effect.
            Key::Update(_) if timed => return error(ErrorKind::Unsupported(Unsupported::ContinuousEffect), span),
            _ => {}
        }
        if timed {
            scope.timing = self.timing(head, span, false)?;
            self.effect(scope, depth + 1, false)?;
            return self.close().map(drop);
        }
        let kind = match key {
            Key::Not => {
                self.open("'(' after 'not'")?;
                let (head, span) = self.word("atom")?;
                let atom = self.atom_after_head(scope, head, span)?;
                self.close()?;
                EffectKind::Delete(atom)
            }
            Key::Update(op) => {
                self.open("'(' before a function")?;
                let (head, fspan) = self.word("function name")?;
                let fluent = self.fluent_after_head(scope, head, fspan)?;
                let value = self.expr(scope, depth + 1)?;
                self.close()?;
                EffectKind::Update { op, fluent, value }
            }
            _ => EffectKind::Add(self.atom_after_head(scope, head, span)?),
        };
        let timing = if scope.durative { scope.timing } else { Timing::AtStart };
        push(&mut scope.domain.effects, Effect { timing, kind }, Limit::Effects, span).map(drop)
    }

    /// A numeric expression.
    fn expr<S: Scope<'s>>(&mut self, scope: &mut S, depth: usize) -> Result<ExprId> {
        let (tok, span) = self.bump();
        if tok == Tok::Open {
            check_depth(depth, span)?;
        }
        let node = match tok {
            Tok::Word(w) if looks_numeric(w) => {
                let x = Fixed::parse(w).map_err(|e| PddlError { kind: ErrorKind::Number(e), span })?;
                Expr::Number(x)
            }
            Tok::Word(w) if w.eq_ignore_ascii_case("?duration") => {
                if !scope.duration_allowed() {
                    return error(ErrorKind::DurationOutsideAction, span);
                }
                Expr::Duration
            }
            Tok::Word(w) if w.eq_ignore_ascii_case("total-time") && scope.metric() => Expr::TotalTime,
            Tok::Word("#t") => return error(ErrorKind::Unsupported(Unsupported::ContinuousEffect), span),
            Tok::Open => {
                let (head, hspan) = self.word("operator or function")?;
                match head.to_ascii_lowercase_key() {
                    Key::Arith(op) => return self.arithmetic(scope, op, depth, hspan),
                    Key::TotalTime if scope.metric() => {
                        self.close()?;
                        Expr::TotalTime
                    }
                    Key::IsViolated if scope.metric() => {
                        let (name, nspan) = self.word("preference name")?;
                        let p = scope
                            .preference(name)
                            .ok_or(PddlError { kind: ErrorKind::Undeclared(NameKind::Preference), span: nspan })?;
                        self.close()?;
                        Expr::IsViolated(p)
                    }
                    _ => Expr::Fluent(self.fluent_after_head(scope, head, hspan)?),
                }
            }
            Tok::Eof => return error(ErrorKind::UnexpectedEof { expected: "expression" }, span),
            _ => return error(ErrorKind::Unexpected { expected: "number or expression" }, span),
        };
        scope.push_expr(node, span)
    }

    /// The operands and `)` of `(+ ...)`, `(- ...)`, `(* ...)`, `(/ ...)`: `+` and `*` take two or more
    /// (nested to the left), `-` one (negation) or two, `/` two.
    fn arithmetic<S: Scope<'s>>(
        &mut self,
        scope: &mut S,
        op: BinaryOp,
        depth: usize,
        span: SourceSpan,
    ) -> Result<ExprId> {
        let mut acc = self.expr(scope, depth + 1)?;
        if op == BinaryOp::Sub && self.at_close() {
            return scope.push_expr(Expr::Negate(acc), span);
        }
        let mut operands = 1;
        while !self.at_close() {
            if operands == 2 && matches!(op, BinaryOp::Sub | BinaryOp::Div) {
                return self.unexpected("')' after two operands");
            }
            // Folded into binary nodes as it is read: any number of operands, each a node of the
            // expression capacity (whose limit the push names).
            let rhs = self.expr(scope, depth + 1)?;
            acc = scope.push_expr(Expr::Binary { op, lhs: acc, rhs }, span)?;
            operands += 1;
        }
        if operands < 2 {
            return error(ErrorKind::Unexpected { expected: "two operands" }, span);
        }
        Ok(acc)
    }

    // ----- problem -----

    fn problem(&mut self, p: &mut Problem<'s>, d: &Domain<'s>) -> Result<()> {
        p.name = self.header("problem", "'problem'")?;
        p.first_object = u16::try_from(d.constants.len()).unwrap_or(u16::MAX);
        self.open("'(:domain'")?;
        self.keyword(":domain", "':domain'")?;
        let (name, span) = self.name("domain name")?;
        if !name.eq_ignore_ascii_case(d.name) {
            return error(ErrorKind::DomainMismatch, span);
        }
        p.domain_name = name;
        self.close()?;
        let mut seen = Seen::default();
        while let Some((kw, span)) = self.section()? {
            let key = kw.to_ascii_lowercase_key();
            seen.once(key, span)?;
            match key {
                Key::Requirements => p.requirements = self.requirements()?,
                Key::Objects => {
                    let constants = &d.constants;
                    self.objects(&mut p.objects, &d.types, &|n| constants.find(n).is_some())?;
                }
                Key::Init => self.init(p, d)?,
                Key::Goal => {
                    let mut scope = ProblemScope { domain: d, problem: p, preference: None, metric: false };
                    self.goal(&mut scope, 0)?;
                    self.close()?;
                }
                Key::Metric => {
                    let (sense, sspan) = self.word("'minimize' or 'maximize'")?;
                    let minimize = match sense.to_ascii_lowercase_key() {
                        Key::Minimize => true,
                        Key::Maximize => false,
                        _ => return error(ErrorKind::Unexpected { expected: "'minimize' or 'maximize'" }, sspan),
                    };
                    let mut scope = ProblemScope { domain: d, problem: p, preference: None, metric: true };
                    let expr = self.expr(&mut scope, 0)?;
                    p.metric = Some(Metric { minimize, expr });
                    self.close()?;
                }
                Key::Constraints => return error(ErrorKind::Unsupported(Unsupported::Constraints), span),
                _ => return error(ErrorKind::Unexpected { expected: "problem section" }, span),
            }
        }
        if !seen.has(Key::Goal) {
            return error(ErrorKind::Missing("(:goal ...)"), self.last);
        }
        self.end()
    }

    fn init(&mut self, p: &mut Problem<'s>, d: &Domain<'s>) -> Result<()> {
        let mut scope = ProblemScope { domain: d, problem: p, preference: None, metric: false };
        while !self.at_close() {
            self.open("'(' before an initial fact")?;
            let (head, span) = self.word("initial fact")?;
            match head.to_ascii_lowercase_key() {
                Key::Compare(Comparison::Equal) => {
                    self.open("'(' before a function")?;
                    let (f, fspan) = self.word("function name")?;
                    let fluent = self.fluent_after_head(&mut scope, f, fspan)?;
                    let (value, _) = self.number()?;
                    self.close()?;
                    // Two values for one fluent contradict each other, and the grounder and the validator
                    // read them differently (tests/fuzz found a plan the validator rejected).
                    let (values, terms) = (&scope.problem.values, &scope.problem.terms);
                    let args = fluent.args.of(terms);
                    if values.iter().any(|v| v.fluent.function == fluent.function && v.fluent.args.of(terms) == args) {
                        return error(ErrorKind::Repeated, fspan);
                    }
                    push(&mut scope.problem.values, InitValue { fluent, value }, Limit::InitValues, span)?;
                }
                Key::Not => return error(ErrorKind::Unsupported(Unsupported::NegativeInit), span),
                _ if head.eq_ignore_ascii_case("at") && matches!(self.peek(), Tok::Word(w) if looks_numeric(w)) => {
                    let (at, tspan) = self.number()?;
                    if at < Fixed::ZERO {
                        return error(ErrorKind::Unexpected { expected: "a time at or after 0" }, tspan);
                    }
                    self.open("'(' before a literal")?;
                    let (mut head, mut hspan) = self.word("literal")?;
                    let positive = !head.eq_ignore_ascii_case("not");
                    if !positive {
                        self.open("'(' after 'not'")?;
                        (head, hspan) = self.word("atom")?;
                    }
                    let atom = self.atom_after_head(&mut scope, head, hspan)?;
                    if !positive {
                        self.close()?;
                    }
                    self.close()?;
                    let til = TimedLiteral { at: Time::from_seconds(at), atom, positive };
                    push(&mut scope.problem.timed, til, Limit::TimedLiterals, span)?;
                }
                _ => {
                    let atom = self.atom_after_head(&mut scope, head, span)?;
                    push(&mut scope.problem.init, atom, Limit::InitFacts, span)?;
                }
            }
        }
        Ok(())
    }

    /// `(and G*)`, `(preference NAME GD)` or a goal description.
    fn goal(&mut self, scope: &mut ProblemScope<'_, 's>, depth: usize) -> Result<()> {
        let head = match self.peek_second() {
            Tok::Word(w) if self.peek() == Tok::Open => w.to_ascii_lowercase_key(),
            _ => Key::Other,
        };
        match head {
            Key::And => {
                let open = self.open("'('")?;
                check_depth(depth, open)?;
                self.bump();
                while !self.at_close() {
                    self.goal(scope, depth + 1)?;
                }
                Ok(())
            }
            Key::Preference if scope.preference.is_none() => {
                let open = self.open("'('")?;
                check_depth(depth, open)?;
                let (_, span) = self.bump();
                let (name, nspan) = match self.peek_full() {
                    (Tok::Word(w), s) if is_name(w) => (w, s),
                    _ => return error(ErrorKind::Unsupported(Unsupported::AnonymousPreference), span),
                };
                self.bump();
                let prefs = &mut scope.problem.preferences;
                let index = match prefs.find(name) {
                    Some(i) => i,
                    None => declare(prefs, name, (), NameKind::Preference, Limit::Preferences, nspan)?,
                };
                scope.preference = Some(PreferenceId(index as u8));
                self.condition(scope, depth + 1)?;
                scope.preference = None;
                self.close().map(drop)
            }
            _ => self.condition(scope, depth),
        }
    }
}

fn check_depth(depth: usize, span: SourceSpan) -> Result<()> {
    if depth >= MAX_DEPTH { error(ErrorKind::Capacity(Limit::Depth), span) } else { Ok(()) }
}

fn lookup_type(types: &Table<'_, TypeId, MAX_TYPES>, name: &str, span: SourceSpan) -> Result<TypeId> {
    types.find(name).map(|i| TypeId(i as u8)).ok_or(PddlError { kind: ErrorKind::Undeclared(NameKind::Type), span })
}

fn param_types(params: &[Param<'_>]) -> Vec<TypeId, MAX_ARITY> {
    params.iter().map(|p| p.ty).take(MAX_ARITY).collect()
}

fn comparison(w: &str) -> Option<Comparison> {
    match w.to_ascii_lowercase_key() {
        Key::Compare(op) => Some(op),
        _ => None,
    }
}

/// Where names and literals of one construct go: an action (parameters, domain pools) or a problem.
trait Scope<'s> {
    fn domain(&self) -> &Domain<'s>;
    /// Resolves an argument to a term and its type.
    fn term(&self, word: &'s str, span: SourceSpan) -> Result<(Term, TypeId)>;
    fn terms_len(&self) -> usize;
    fn push_term(&mut self, term: Term, span: SourceSpan) -> Result<()>;
    fn push_expr(&mut self, expr: Expr, span: SourceSpan) -> Result<ExprId>;
    /// Takes one literal of the condition being read.
    fn emit(&mut self, literal: Literal, span: SourceSpan) -> Result<()>;
    fn duration_allowed(&self) -> bool {
        false
    }
    /// Whether `total-time` and `is-violated` may appear.
    fn metric(&self) -> bool {
        false
    }
    fn preference(&self, _name: &str) -> Option<PreferenceId> {
        None
    }
}

struct ActionScope<'a, 's> {
    domain: &'a mut Domain<'s>,
    params: Span,
    durative: bool,
    /// Timing of the literals and effects being read.
    timing: Timing,
}

impl<'s> Scope<'s> for ActionScope<'_, 's> {
    fn domain(&self) -> &Domain<'s> {
        self.domain
    }

    fn term(&self, word: &'s str, span: SourceSpan) -> Result<(Term, TypeId)> {
        if word.starts_with('?') {
            let params = self.params.of(&self.domain.params);
            return match params.iter().position(|p| p.name.eq_ignore_ascii_case(word)) {
                Some(i) => Ok((Term::param(i as u8), params.get(i).map_or(TypeId::OBJECT, |p| p.ty))),
                None => error(ErrorKind::Undeclared(NameKind::Variable), span),
            };
        }
        match self.domain.constants.find(word) {
            Some(i) => {
                Ok((Term::object(ObjectId(i as u16)), self.domain.constants.get(i).copied().unwrap_or(TypeId::OBJECT)))
            }
            None => error(ErrorKind::Undeclared(NameKind::Object), span),
        }
    }

    fn terms_len(&self) -> usize {
        self.domain.terms.len()
    }

    fn push_term(&mut self, term: Term, span: SourceSpan) -> Result<()> {
        push(&mut self.domain.terms, term, Limit::DomainTerms, span).map(drop)
    }

    fn push_expr(&mut self, expr: Expr, span: SourceSpan) -> Result<ExprId> {
        push(&mut self.domain.exprs, expr, Limit::DomainExprs, span).map(ExprId)
    }

    fn emit(&mut self, literal: Literal, span: SourceSpan) -> Result<()> {
        let timing = if self.durative { self.timing } else { Timing::AtStart };
        push(&mut self.domain.conditions, Condition { timing, literal }, Limit::Conditions, span).map(drop)
    }

    fn duration_allowed(&self) -> bool {
        self.durative
    }
}

struct ProblemScope<'a, 's> {
    domain: &'a Domain<'s>,
    problem: &'a mut Problem<'s>,
    /// The preference whose goals are being read.
    preference: Option<PreferenceId>,
    metric: bool,
}

impl<'s> Scope<'s> for ProblemScope<'_, 's> {
    fn domain(&self) -> &Domain<'s> {
        self.domain
    }

    fn term(&self, word: &'s str, span: SourceSpan) -> Result<(Term, TypeId)> {
        let id = match self.problem.objects.find(word) {
            Some(i) => usize::from(self.problem.first_object) + i,
            None => self
                .domain
                .constants
                .find(word)
                .ok_or(PddlError { kind: ErrorKind::Undeclared(NameKind::Object), span })?,
        };
        let id = ObjectId(id as u16);
        Ok((Term::object(id), self.problem.object_type(self.domain, id)))
    }

    fn terms_len(&self) -> usize {
        self.problem.terms.len()
    }

    fn push_term(&mut self, term: Term, span: SourceSpan) -> Result<()> {
        push(&mut self.problem.terms, term, Limit::ProblemTerms, span).map(drop)
    }

    fn push_expr(&mut self, expr: Expr, span: SourceSpan) -> Result<ExprId> {
        push(&mut self.problem.exprs, expr, Limit::ProblemExprs, span).map(ExprId)
    }

    fn emit(&mut self, literal: Literal, span: SourceSpan) -> Result<()> {
        let goal = Goal { preference: self.preference, literal };
        push(&mut self.problem.goals, goal, Limit::Goals, span).map(drop)
    }

    fn metric(&self) -> bool {
        self.metric
    }

    fn preference(&self, name: &str) -> Option<PreferenceId> {
        self.problem.preferences.find(name).map(|i| PreferenceId(i as u8))
    }
}

/// The section or action keywords met so far, to refuse a repeated one.
#[derive(Default)]
struct Seen(u64);

impl Seen {
    fn bit(key: Key) -> u64 {
        KEYS.iter().position(|&(_, k)| k == key).map_or(0, |i| 1 << i)
    }

    fn has(&self, key: Key) -> bool {
        self.0 & Self::bit(key) != 0
    }

    fn once(&mut self, key: Key, span: SourceSpan) -> Result<()> {
        if self.has(key) {
            return error(ErrorKind::Repeated, span);
        }
        self.0 |= Self::bit(key);
        Ok(())
    }
}

/// Keywords and operators, matched without allocating a lowercase copy.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Key {
    Requirements,
    Types,
    Constants,
    Predicates,
    Functions,
    DurativeAction,
    Action,
    Derived,
    Constraints,
    Parameters,
    Duration,
    Condition,
    Precondition,
    Effect,
    Objects,
    Init,
    Goal,
    Metric,
    Minimize,
    Maximize,
    And,
    Not,
    Or,
    Imply,
    Forall,
    Exists,
    When,
    Preference,
    TotalTime,
    IsViolated,
    Compare(Comparison),
    Arith(BinaryOp),
    Update(UpdateOp),
    Other,
}

/// The keywords, shortest first ([`KEYS_OF_LENGTH`] checks it).
const KEYS: [(&str, Key); 44] = [
    ("<", Key::Compare(Comparison::Less)),
    ("=", Key::Compare(Comparison::Equal)),
    (">", Key::Compare(Comparison::Greater)),
    ("+", Key::Arith(BinaryOp::Add)),
    ("-", Key::Arith(BinaryOp::Sub)),
    ("*", Key::Arith(BinaryOp::Mul)),
    ("/", Key::Arith(BinaryOp::Div)),
    ("or", Key::Or),
    ("<=", Key::Compare(Comparison::LessEq)),
    (">=", Key::Compare(Comparison::GreaterEq)),
    ("and", Key::And),
    ("not", Key::Not),
    ("when", Key::When),
    (":init", Key::Init),
    (":goal", Key::Goal),
    ("imply", Key::Imply),
    (":types", Key::Types),
    ("forall", Key::Forall),
    ("exists", Key::Exists),
    ("assign", Key::Update(UpdateOp::Assign)),
    (":action", Key::Action),
    (":effect", Key::Effect),
    (":metric", Key::Metric),
    (":derived", Key::Derived),
    (":objects", Key::Objects),
    ("minimize", Key::Minimize),
    ("maximize", Key::Maximize),
    ("increase", Key::Update(UpdateOp::Increase)),
    ("decrease", Key::Update(UpdateOp::Decrease)),
    ("scale-up", Key::Update(UpdateOp::ScaleUp)),
    (":duration", Key::Duration),
    (":constants", Key::Constants),
    (":functions", Key::Functions),
    (":condition", Key::Condition),
    ("preference", Key::Preference),
    ("total-time", Key::TotalTime),
    ("scale-down", Key::Update(UpdateOp::ScaleDown)),
    (":predicates", Key::Predicates),
    (":parameters", Key::Parameters),
    ("is-violated", Key::IsViolated),
    (":constraints", Key::Constraints),
    (":requirements", Key::Requirements),
    (":precondition", Key::Precondition),
    (":durative-action", Key::DurativeAction),
];

/// The longest keyword's length.
const LONGEST_KEY: usize = 16;

/// Where the keywords of each length start in [`KEYS`] (a length no keyword has starts where the next
/// does): a word is compared only with the keywords as long as it is. Computed by the compiler only: an
/// index out of range, or `KEYS` out of order, fails the build, never a run.
#[allow(clippy::indexing_slicing)]
const KEYS_OF_LENGTH: [u8; LONGEST_KEY + 2] = {
    let mut starts = [KEYS.len() as u8; LONGEST_KEY + 2];
    let mut i = KEYS.len();
    while i > 0 {
        i -= 1;
        let n = KEYS[i].0.len();
        assert!(n <= LONGEST_KEY && (i == 0 || KEYS[i - 1].0.len() <= n), "KEYS: shortest first");
        starts[n] = i as u8;
    }
    let mut n = LONGEST_KEY + 1;
    while n > 0 {
        n -= 1;
        if starts[n] > starts[n + 1] {
            starts[n] = starts[n + 1];
        }
    }
    starts
};

trait ToKey {
    fn to_ascii_lowercase_key(&self) -> Key;
}

impl ToKey for str {
    fn to_ascii_lowercase_key(&self) -> Key {
        let n = self.len();
        let (Some(&from), Some(&to)) = (KEYS_OF_LENGTH.get(n), KEYS_OF_LENGTH.get(n + 1)) else { return Key::Other };
        let same_length = KEYS.get(usize::from(from)..usize::from(to)).unwrap_or_default();
        same_length.iter().find(|(k, _)| k.eq_ignore_ascii_case(self)).map_or(Key::Other, |&(_, key)| key)
    }
}

impl<'s> Domain<'s> {
    /// Parses `src` into `self`, replacing what it held.
    ///
    /// ```
    /// use gotcha_core::pddl::Domain;
    /// let mut d = Domain::new();
    /// d.parse("(define (domain d) (:predicates (on ?x)) (:action a :parameters (?x) :effect (on ?x)))")?;
    /// assert_eq!(d.predicates.len(), 1);
    /// # Ok::<(), gotcha_core::pddl::PddlError>(())
    /// ```
    ///
    /// # Errors
    /// The first [`PddlError`] in the text; `self` is then left empty.
    pub fn parse(&mut self, src: &'s str) -> Result<()> {
        self.clear();
        let result = Parser::new(src).domain(self);
        if result.is_err() {
            self.clear();
        }
        result
    }

    /// Empties every table and pool in place (no large temporary on the stack).
    pub fn clear(&mut self) {
        self.name = "";
        self.requirements = Requirements(0);
        self.types.clear();
        self.constants.clear();
        self.predicates.clear();
        self.functions.clear();
        self.actions.clear();
        self.params.clear();
        self.terms.clear();
        self.conditions.clear();
        self.effects.clear();
        self.exprs.clear();
    }
}

impl<'s> Problem<'s> {
    /// Parses `src`, a problem for `domain`, into `self`, replacing what it held.
    ///
    /// # Errors
    /// The first [`PddlError`] in the text; `self` is then left empty.
    pub fn parse(&mut self, src: &'s str, domain: &Domain<'s>) -> Result<()> {
        self.clear();
        let result = Parser::new(src).problem(self, domain);
        if result.is_err() {
            self.clear();
        }
        result
    }

    /// Empties every table and pool in place.
    pub fn clear(&mut self) {
        self.name = "";
        self.domain_name = "";
        self.requirements = Requirements(0);
        self.first_object = 0;
        self.objects.clear();
        self.init.clear();
        self.values.clear();
        self.timed.clear();
        self.goals.clear();
        self.preferences.clear();
        self.metric = None;
        self.terms.clear();
        self.exprs.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pddl::line_col;

    const DOMAIN: &str = "(define (domain sat) (:requirements :typing :fluents) (:types direction)
        (:predicates (pointing ?d - direction)) (:functions (slew_time ?a ?b - direction)))";

    #[test]
    fn every_keyword_is_found_in_any_case_and_only_a_keyword_is() {
        extern crate std;
        for &(k, key) in KEYS.iter() {
            assert!(k.to_ascii_lowercase_key() == key, "{k}");
            assert!(k.to_ascii_uppercase().as_str().to_ascii_lowercase_key() == key, "{k}");
        }
        // Names as long as keywords, longer than any, and empty.
        for word in ["a", "ad", "nand", ":Duration2", ":durative-actions", "", "robot_at"] {
            assert!(word.to_ascii_lowercase_key() == Key::Other, "{word}");
        }
    }

    /// Found by tests/fuzz (target `pddl`): a satellite problem that gave `(slew_time Planet4
    /// GroundStation2)` two values; the planner timed the turn with one, the validator with the other and
    /// rejected the plan. A second initial value is now an error at its function name.
    #[test]
    fn a_fluent_given_two_initial_values_is_an_error_at_the_second() {
        let mut d = Domain::new();
        d.parse(DOMAIN).unwrap();
        let init = "(= (slew_time Planet4 GroundStation2) 17.26)\n(= (slew_time GroundStation2 Planet4) 58.98)\n";
        let twice = "(= (slew_time Planet4 GroundStation2) 58.98)\n";
        let problem = |init: &[&str]| {
            let mut text: heapless::String<512> = heapless::String::new();
            text.push_str("(define (problem p) (:domain sat) (:objects Planet4 GroundStation2 - direction)\n(:init\n")
                .unwrap();
            init.iter().for_each(|l| text.push_str(l).unwrap());
            text.push_str(") (:goal (pointing Planet4)))").unwrap();
            text
        };
        let once = problem(&[init]);
        let mut p = Problem::new();
        assert_eq!(p.parse(&once, &d), Ok(()), "one value per fluent (the arguments in either order)");
        assert_eq!(p.values.len(), 2);
        let text = problem(&[init, twice]);
        let mut p = Problem::new();
        let e = p.parse(&text, &d).unwrap_err();
        assert_eq!(e.kind, ErrorKind::Repeated);
        assert_eq!(line_col(&text, e.span.start), (5, 5));
        assert_eq!(text.get(e.span.start as usize..e.span.end as usize), Some("slew_time"));
    }

    /// A sum of more operands than any fixed arity (a metric with a penalty per soft goal: the fault
    /// campaign's missions with nine soft goals were refused with `MAX_ARITY`) is read as nested binary
    /// nodes, each one of the expression capacity.
    #[test]
    fn a_sum_takes_any_number_of_operands() {
        let mut d = Domain::new();
        d.parse(DOMAIN).unwrap();
        let mut text: heapless::String<1024> = heapless::String::new();
        text.push_str("(define (problem p) (:domain sat) (:objects a b - direction) (:init (= (slew_time a b) 2))")
            .unwrap();
        text.push_str(" (:goal (pointing a)) (:metric minimize (+ (total-time)").unwrap();
        for _ in 0..20 {
            text.push_str(" (slew_time a b)").unwrap();
        }
        text.push_str(")))").unwrap();
        let mut p = Problem::new();
        assert_eq!(p.parse(&text, &d), Ok(()));
        // 21 leaves and the 20 additions that join them.
        assert_eq!(p.exprs.len(), 41);
    }
}

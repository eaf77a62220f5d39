//! PDDL out of the AST: `Display` for [`Domain`], and [`Problem::display`] with the domain it refers to.
//! Parsing the printed text gives back an equal AST (the round-trip tests check every benchmark file).

use super::ast::*;
use core::fmt::{self, Display, Formatter, Write};

/// What names are resolved against while printing one construct.
#[derive(Clone, Copy)]
struct Cx<'a, 's> {
    domain: &'a Domain<'s>,
    problem: Option<&'a Problem<'s>>,
    params: &'a [Param<'s>],
    terms: &'a [Term],
    exprs: &'a [Expr],
}

impl Cx<'_, '_> {
    fn term(&self, f: &mut Formatter<'_>, term: Term) -> fmt::Result {
        match term.kind() {
            TermKind::Param(i) => f.write_str(self.params.get(usize::from(i)).map_or("?", |p| p.name)),
            TermKind::Object(id) => match self.problem {
                Some(p) => f.write_str(p.object_name(self.domain, id)),
                None => f.write_str(self.domain.constants.name(usize::from(id.0)).unwrap_or("?")),
            },
        }
    }

    fn application(&self, f: &mut Formatter<'_>, head: &str, args: Span) -> fmt::Result {
        f.write_char('(')?;
        f.write_str(head)?;
        for &t in args.of(self.terms) {
            f.write_char(' ')?;
            self.term(f, t)?;
        }
        f.write_char(')')
    }

    fn atom(&self, f: &mut Formatter<'_>, atom: Atom) -> fmt::Result {
        self.application(f, self.domain.predicate_name(atom.predicate), atom.args)
    }

    fn fluent(&self, f: &mut Formatter<'_>, fluent: Fluent) -> fmt::Result {
        self.application(f, self.domain.function_name(fluent.function), fluent.args)
    }

    fn literal(&self, f: &mut Formatter<'_>, literal: Literal) -> fmt::Result {
        match literal {
            Literal::Atom { atom, positive: true } => self.atom(f, atom),
            Literal::Atom { atom, positive: false } => {
                f.write_str("(not ")?;
                self.atom(f, atom)?;
                f.write_char(')')
            }
            Literal::Equal { lhs, rhs, positive } => {
                f.write_str(if positive { "(= " } else { "(not (= " })?;
                self.term(f, lhs)?;
                f.write_char(' ')?;
                self.term(f, rhs)?;
                f.write_str(if positive { ")" } else { "))" })
            }
            Literal::Compare { op, lhs, rhs } => {
                write!(f, "({} ", op.symbol())?;
                self.expr(f, lhs, None)?;
                f.write_char(' ')?;
                self.expr(f, rhs, None)?;
                f.write_char(')')
            }
        }
    }

    /// Prints node `id`; `parent` is the id of the node referring to it. The parser pushes children before
    /// parents, so a child id not below its parent's marks a corrupt arena: printing `?` there bounds
    /// the recursion whatever the arena holds.
    fn expr(&self, f: &mut Formatter<'_>, id: ExprId, parent: Option<ExprId>) -> fmt::Result {
        let node = match self.exprs.get(usize::from(id.0)) {
            Some(node) if parent.is_none_or(|p| id.0 < p.0) => *node,
            _ => return f.write_char('?'),
        };
        match node {
            Expr::Number(x) => x.fmt(f),
            Expr::Fluent(fl) => self.fluent(f, fl),
            Expr::Duration => f.write_str("?duration"),
            Expr::TotalTime => f.write_str("(total-time)"),
            Expr::IsViolated(p) => {
                let name = self.problem.map_or("?", |pb| pb.preference_name(p));
                write!(f, "(is-violated {name})")
            }
            Expr::Negate(e) => {
                f.write_str("(- ")?;
                self.expr(f, e, Some(id))?;
                f.write_char(')')
            }
            Expr::Binary { op, .. } => {
                write!(f, "({}", op.symbol())?;
                self.operands(f, id, op)?;
                f.write_char(')')
            }
        }
    }

    /// The operands of `id`, flattening a left-nested chain of the same `+` or `*` into one n-ary list.
    fn operands(&self, f: &mut Formatter<'_>, id: ExprId, op: BinaryOp) -> fmt::Result {
        let Some(&Expr::Binary { lhs, rhs, .. }) = self.exprs.get(usize::from(id.0)) else {
            return Ok(());
        };
        let flatten = matches!(op, BinaryOp::Add | BinaryOp::Mul)
            && lhs.0 < id.0
            && matches!(self.exprs.get(usize::from(lhs.0)), Some(Expr::Binary { op: o, .. }) if *o == op);
        if flatten {
            self.operands(f, lhs, op)?;
        } else {
            f.write_char(' ')?;
            self.expr(f, lhs, Some(id))?;
        }
        f.write_char(' ')?;
        self.expr(f, rhs, Some(id))
    }
}

fn typed<'s>(f: &mut Formatter<'_>, domain: &Domain<'s>, name: &str, ty: TypeId) -> fmt::Result {
    if ty == TypeId::OBJECT { f.write_str(name) } else { write!(f, "{name} - {}", domain.type_name(ty)) }
}

fn param_list(f: &mut Formatter<'_>, domain: &Domain<'_>, params: &[Param<'_>]) -> fmt::Result {
    for p in params {
        f.write_char(' ')?;
        typed(f, domain, p.name, p.ty)?;
    }
    Ok(())
}

fn requirements(f: &mut Formatter<'_>, req: Requirements) -> fmt::Result {
    if req.0 == 0 {
        return Ok(());
    }
    f.write_str("  (:requirements")?;
    for r in req.iter() {
        write!(f, " {r}")?;
    }
    f.write_str(")\n")
}

impl Display for Domain<'_> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        writeln!(f, "(define (domain {})", self.name)?;
        requirements(f, self.requirements)?;
        if self.types.len() > 1 {
            f.write_str("  (:types")?;
            // Consecutive types of one parent share a line (`a b - p`), as they are usually declared:
            // read back, a parent named after its subtypes then gets the same id.
            let mut open: Option<TypeId> = None;
            let close = |f: &mut fmt::Formatter<'_>, open: &mut Option<TypeId>| match open.take() {
                Some(parent) => write!(f, " - {}", self.type_name(parent)),
                None => Ok(()),
            };
            // An `(either ...)` parameter type is named by its text: printed where it is used.
            for (i, (name, &parent)) in self.types.iter().enumerate().skip(1).filter(|(_, (n, _))| !n.starts_with('('))
            {
                // Links to an `(either ...)` parameter type are that type's, printed with it.
                let declared = |sup: TypeId| !self.type_name(sup).starts_with('(');
                let mut linked =
                    self.links.iter().filter(|&&(t, sup)| usize::from(t.0) == i && declared(sup)).peekable();
                if linked.peek().is_none() {
                    if open == Some(parent) {
                        write!(f, " {name}")?;
                    } else {
                        close(f, &mut open)?;
                        write!(f, "\n    {name}")?;
                        open = Some(parent);
                    }
                    continue;
                }
                close(f, &mut open)?;
                write!(f, "\n    {name} - (either")?;
                if parent != TypeId::OBJECT {
                    write!(f, " {}", self.type_name(parent))?;
                }
                for &(_, sup) in linked {
                    write!(f, " {}", self.type_name(sup))?;
                }
                f.write_char(')')?;
            }
            close(f, &mut open)?;
            f.write_str(")\n")?;
        }
        if !self.constants.is_empty() {
            f.write_str("  (:constants")?;
            for (name, &ty) in self.constants.iter() {
                f.write_str("\n    ")?;
                typed(f, self, name, ty)?;
            }
            f.write_str(")\n")?;
        }
        if !self.predicates.is_empty() {
            f.write_str("  (:predicates")?;
            for (name, params) in self.predicates.iter() {
                write!(f, "\n    ({name}")?;
                param_list(f, self, params.of(&self.params))?;
                f.write_char(')')?;
            }
            f.write_str(")\n")?;
        }
        if !self.functions.is_empty() {
            f.write_str("  (:functions")?;
            for (name, func) in self.functions.iter() {
                write!(f, "\n    ({name}")?;
                param_list(f, self, func.params.of(&self.params))?;
                f.write_char(')')?;
            }
            f.write_str(")\n")?;
        }
        for (name, action) in self.actions.iter() {
            self.action(f, name, action)?;
        }
        f.write_str(")\n")
    }
}

impl Domain<'_> {
    fn action(&self, f: &mut Formatter<'_>, name: &str, a: &Action) -> fmt::Result {
        let params = a.params.of(&self.params);
        let cx = Cx { domain: self, problem: None, params, terms: &self.terms, exprs: &self.exprs };
        let keyword = if a.durative { ":durative-action" } else { ":action" };
        write!(f, "  ({keyword} {name}\n    :parameters (")?;
        param_list(f, self, params)?;
        f.write_str(")\n")?;
        if a.durative {
            f.write_str("    :duration ")?;
            let bounds: &[DurationBound] = &a.duration;
            if bounds.len() > 1 {
                f.write_str("(and")?;
            }
            for b in bounds {
                write!(f, " ({} ?duration ", b.op.symbol())?;
                cx.expr(f, b.value, None)?;
                f.write_char(')')?;
            }
            f.write_str(if bounds.len() > 1 {
                ")\n"
            } else if bounds.is_empty() {
                "()\n"
            } else {
                "\n"
            })?;
        }
        f.write_str(if a.durative { "    :condition (and" } else { "    :precondition (and" })?;
        for c in a.conditions.of(&self.conditions) {
            f.write_str("\n      ")?;
            if a.durative {
                write!(f, "({} ", c.timing.keyword())?;
            }
            cx.literal(f, c.literal)?;
            if a.durative {
                f.write_char(')')?;
            }
        }
        f.write_str(")\n    :effect (and")?;
        for e in a.effects.of(&self.effects) {
            f.write_str("\n      ")?;
            if a.durative {
                write!(f, "({} ", e.timing.keyword())?;
            }
            match e.kind {
                EffectKind::Add(atom) => cx.atom(f, atom)?,
                EffectKind::Delete(atom) => {
                    f.write_str("(not ")?;
                    cx.atom(f, atom)?;
                    f.write_char(')')?;
                }
                EffectKind::Update { op, fluent, value } => {
                    write!(f, "({} ", op.keyword())?;
                    cx.fluent(f, fluent)?;
                    f.write_char(' ')?;
                    cx.expr(f, value, None)?;
                    f.write_char(')')?;
                }
            }
            if a.durative {
                f.write_char(')')?;
            }
        }
        f.write_str("))\n")
    }
}

/// A problem printed with the names of its domain.
pub struct ProblemDisplay<'a, 's> {
    problem: &'a Problem<'s>,
    domain: &'a Domain<'s>,
}

impl<'s> Problem<'s> {
    /// Prints as PDDL, resolving names against `domain` (the one it was parsed with).
    pub fn display<'a>(&'a self, domain: &'a Domain<'s>) -> ProblemDisplay<'a, 's> {
        ProblemDisplay { problem: self, domain }
    }
}

impl Display for ProblemDisplay<'_, '_> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let (p, d) = (self.problem, self.domain);
        let cx = Cx { domain: d, problem: Some(p), params: &[], terms: &p.terms, exprs: &p.exprs };
        writeln!(f, "(define (problem {})\n  (:domain {})", p.name, p.domain_name)?;
        requirements(f, p.requirements)?;
        f.write_str("  (:objects")?;
        for (name, &ty) in p.objects.iter() {
            f.write_str("\n    ")?;
            typed(f, d, name, ty)?;
        }
        f.write_str(")\n  (:init")?;
        for &atom in &p.init {
            f.write_str("\n    ")?;
            cx.atom(f, atom)?;
        }
        for v in &p.values {
            f.write_str("\n    (= ")?;
            cx.fluent(f, v.fluent)?;
            write!(f, " {})", v.value)?;
        }
        for t in &p.timed {
            write!(f, "\n    (at {} ", t.at)?;
            cx.literal(f, Literal::Atom { atom: t.atom, positive: t.positive })?;
            f.write_char(')')?;
        }
        f.write_str(")\n  (:goal (and")?;
        for g in &p.goals {
            f.write_str("\n    ")?;
            match g.preference {
                Some(pref) => {
                    write!(f, "(preference {} ", p.preference_name(pref))?;
                    cx.literal(f, g.literal)?;
                    f.write_char(')')?;
                }
                None => cx.literal(f, g.literal)?,
            }
        }
        f.write_str("))\n")?;
        if p.metric.is_some() {
            writeln!(f, "  (:metric {})", p.metric_display(d))?;
        }
        f.write_str(")\n")
    }
}

/// A problem's metric, `minimize EXPR`, printed with the names of its domain.
pub struct MetricDisplay<'a, 's>(ProblemDisplay<'a, 's>);

impl<'s> Problem<'s> {
    /// Prints the metric as `minimize EXPR` (nothing when the problem has none).
    pub fn metric_display<'a>(&'a self, domain: &'a Domain<'s>) -> MetricDisplay<'a, 's> {
        MetricDisplay(ProblemDisplay { problem: self, domain })
    }
}

impl Display for MetricDisplay<'_, '_> {
    fn fmt(&self, f: &mut Formatter<'_>) -> fmt::Result {
        let ProblemDisplay { problem: p, domain: d } = self.0;
        let Some(m) = p.metric else { return Ok(()) };
        let cx = Cx { domain: d, problem: Some(p), params: &[], terms: &p.terms, exprs: &p.exprs };
        f.write_str(if m.minimize { "minimize " } else { "maximize " })?;
        cx.expr(f, m.expr, None)
    }
}

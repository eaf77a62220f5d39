//! Folding a lifted numeric expression, under a parameter binding, into a linear form over the task's
//! variables and `?duration`, with static fluents replaced by their `:init` values.

use crate::limits::{Limit, MAX_DEPTH};
use crate::num::Fixed;
use crate::pddl::ast::{BinaryOp, Domain, Expr, ExprId, FunctionId, ObjectId, TermKind};
use crate::task::{Task, VarId};
use heapless::Vec;

/// Variables one expression may combine.
const TERMS: usize = 8;

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum NonLinear {
    /// A state variable where only static values are wanted.
    Dynamic,
    /// A product or quotient of state-dependent terms, or a value out of range.
    Product,
    Limit(Limit),
}

/// `(constant + per_duration * ?duration + sum(coef * var)) / divisor`, under construction. The divisor
/// (always positive) keeps `(/ (- 80 (energy ?x)) 11)` exact instead of rounding `1/11`.
#[derive(Clone, PartialEq, Debug)]
pub(super) struct Lin {
    pub constant: Fixed,
    pub per_duration: Fixed,
    pub terms: Vec<(VarId, Fixed), TERMS>,
    pub divisor: Fixed,
}

fn num(r: Result<Fixed, crate::num::NumError>) -> Result<Fixed, NonLinear> {
    r.map_err(|_| NonLinear::Product)
}

impl Lin {
    pub fn constant(c: Fixed) -> Lin {
        Lin { constant: c, per_duration: Fixed::ZERO, terms: Vec::new(), divisor: Fixed::ONE }
    }

    pub fn is_constant(&self) -> bool {
        self.terms.is_empty() && self.per_duration == Fixed::ZERO
    }

    pub fn add(&self, other: &Lin) -> Result<Lin, NonLinear> {
        if self.divisor != other.divisor {
            // a/p + b/q = (a*q + b*p) / (p*q)
            let mut a = self.scale(other.divisor)?;
            let b = other.scale(self.divisor)?;
            a.divisor = num(self.divisor.checked_mul(other.divisor))?;
            let mut b = b;
            b.divisor = a.divisor;
            return a.add(&b);
        }
        let mut out = Lin {
            constant: num(self.constant.checked_add(other.constant))?,
            per_duration: num(self.per_duration.checked_add(other.per_duration))?,
            terms: self.terms.clone(),
            divisor: self.divisor,
        };
        for &(v, c) in &other.terms {
            match out.terms.iter_mut().find(|(w, _)| *w == v) {
                Some((_, k)) => *k = num(k.checked_add(c))?,
                None => out.terms.push((v, c)).map_err(|_| NonLinear::Product)?,
            }
        }
        out.terms.retain(|(_, c)| *c != Fixed::ZERO);
        Ok(out)
    }

    pub fn scale(&self, k: Fixed) -> Result<Lin, NonLinear> {
        let mut terms = Vec::new();
        for &(v, c) in &self.terms {
            let c = num(c.checked_mul(k))?;
            if c != Fixed::ZERO {
                let _ = terms.push((v, c));
            }
        }
        Ok(Lin {
            constant: num(self.constant.checked_mul(k))?,
            per_duration: num(self.per_duration.checked_mul(k))?,
            terms,
            divisor: self.divisor,
        })
    }

    /// `self / k` for a non-zero constant form `k`, exactly: the divisor absorbs it.
    pub fn divide(&self, k: &Lin) -> Result<Lin, NonLinear> {
        if !k.is_constant() || k.constant == Fixed::ZERO {
            return Err(NonLinear::Product);
        }
        // (a/p) / (c/q) = (a*q) / (p*c), with the sign moved to the numerator.
        let sign = if k.constant < Fixed::ZERO { Fixed::from_int(-1) } else { Fixed::ONE };
        let mut out = self.scale(num(k.divisor.checked_mul(sign))?)?;
        out.divisor = num(self.divisor.checked_mul(num(k.constant.checked_mul(sign))?))?;
        Ok(out)
    }

    /// `self * k` for a constant form `k`.
    pub fn times(&self, k: &Lin) -> Result<Lin, NonLinear> {
        if !k.is_constant() {
            return Err(NonLinear::Product);
        }
        let mut out = self.scale(k.constant)?;
        out.divisor = num(self.divisor.checked_mul(k.divisor))?;
        Ok(out)
    }

    pub fn neg(&self) -> Result<Lin, NonLinear> {
        self.scale(Fixed::from_int(-1))
    }

    pub fn sub(&self, other: &Lin) -> Result<Lin, NonLinear> {
        self.add(&other.neg()?)
    }

    /// `1 / self` for a non-zero constant.
    pub fn reciprocal(&self) -> Result<Lin, NonLinear> {
        Lin::constant(Fixed::ONE).divide(self)
    }
}

/// The `:init` value of a static fluent (`Some(None)`: undefined), or `None` for a dynamic one.
pub(super) type StaticValue<'a> = &'a dyn Fn(FunctionId, &[ObjectId]) -> Option<Option<Fixed>>;

/// What an expression is folded against.
pub(super) struct Env<'a, 's, 't> {
    pub domain: &'a Domain<'s>,
    pub binding: &'a [ObjectId],
    /// The `:init` value of a static fluent (`Some(None)`: undefined); `None` for a dynamic one.
    pub statics: StaticValue<'a>,
    /// Where dynamic fluents become variables; `None` to refuse them ([`NonLinear::Dynamic`]).
    pub task: Option<&'t mut Task>,
}

/// The linear form of expression `id`; `Ok(None)` when it reads an undefined static fluent.
pub(super) fn linearize(env: &mut Env<'_, '_, '_>, id: ExprId, depth: usize) -> Result<Option<Lin>, NonLinear> {
    if depth > MAX_DEPTH * crate::limits::MAX_ARITY {
        return Err(NonLinear::Product);
    }
    let Some(&node) = env.domain.exprs.get(usize::from(id.0)) else { return Err(NonLinear::Product) };
    // The parser pushes children before parents: a child id at or above its parent's is corrupt.
    let child = |c: ExprId| if c.0 < id.0 { Ok(c) } else { Err(NonLinear::Product) };
    Ok(Some(match node {
        Expr::Number(x) => Lin::constant(x),
        Expr::Duration => Lin { per_duration: Fixed::ONE, ..Lin::constant(Fixed::ZERO) },
        Expr::TotalTime | Expr::IsViolated(_) => return Err(NonLinear::Product),
        Expr::Fluent(f) => {
            let mut args: Vec<ObjectId, { crate::limits::MAX_ARITY }> = Vec::new();
            for t in f.args.of(&env.domain.terms) {
                let o = match t.kind() {
                    TermKind::Object(o) => o,
                    TermKind::Param(i) => *env.binding.get(usize::from(i)).ok_or(NonLinear::Product)?,
                };
                args.push(o).map_err(|_| NonLinear::Limit(Limit::Arity))?;
            }
            match (env.statics)(f.function, &args) {
                Some(Some(value)) => Lin::constant(value),
                Some(None) => return Ok(None),
                None => {
                    let task = env.task.as_deref_mut().ok_or(NonLinear::Dynamic)?;
                    let var = task.intern_var(f.function, &args).map_err(NonLinear::Limit)?;
                    let mut l = Lin::constant(Fixed::ZERO);
                    let _ = l.terms.push((var, Fixed::ONE));
                    l
                }
            }
        }
        Expr::Negate(e) => match linearize(env, child(e)?, depth + 1)? {
            Some(l) => l.neg()?,
            None => return Ok(None),
        },
        Expr::Binary { op, lhs, rhs } => {
            let Some(a) = linearize(env, child(lhs)?, depth + 1)? else { return Ok(None) };
            let Some(b) = linearize(env, child(rhs)?, depth + 1)? else { return Ok(None) };
            match op {
                BinaryOp::Add => a.add(&b)?,
                BinaryOp::Sub => a.sub(&b)?,
                BinaryOp::Mul if b.is_constant() => a.times(&b)?,
                BinaryOp::Mul => b.times(&a)?,
                BinaryOp::Div => a.divide(&b)?,
            }
        }
    }))
}

/// The index of the last action parameter expression `id` reads.
pub(super) fn last_param(domain: &Domain<'_>, id: ExprId) -> Option<u8> {
    let mut max = None;
    // Children precede parents in the arena, so walking down from `id` visits each node once.
    let mut stack: Vec<ExprId, 32> = Vec::new();
    let _ = stack.push(id);
    while let Some(e) = stack.pop() {
        let children = match domain.exprs.get(usize::from(e.0)) {
            Some(Expr::Fluent(f)) => {
                for t in f.args.of(&domain.terms) {
                    if let TermKind::Param(i) = t.kind() {
                        max = max.max(Some(i));
                    }
                }
                [None, None]
            }
            Some(Expr::Negate(c)) if c.0 < e.0 => [Some(*c), None],
            Some(Expr::Binary { lhs, rhs, .. }) if lhs.0 < e.0 && rhs.0 < e.0 => [Some(*lhs), Some(*rhs)],
            _ => [None, None],
        };
        for c in children.into_iter().flatten() {
            if stack.push(c).is_err() {
                return Some(u8::MAX - 1); // too deep to tell: test once everything is bound
            }
        }
    }
    max
}

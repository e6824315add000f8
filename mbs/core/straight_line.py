"""Straight-line scalar code from symbolic arithmetic: the emitter of the model-specialised
right-hand side (:mod:`mbs.core.specialise`).

An :class:`Expr` is a constant or a piece of Python source naming locals; the operations
:func:`add`, :func:`mul`, :func:`neg` drop what is structurally zero and fold constants, so
that a zero offset, an axis along a coordinate axis or a diagonal inertia leave no arithmetic
behind. Products stay inline; every sum (and every call) becomes one assignment to a fresh
local of a :class:`Program`, the same source text always the same local (common
subexpressions). :meth:`Program.lines` then keeps only the statements that an effect (a write
into ``dy``, a ``return``) needs: dead-code elimination over straight-line code.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

_NAME = re.compile(r"[A-Za-z_]\w*")


@dataclass(frozen=True)
class Expr:
    """A constant (``const`` not None) or Python source ``code``; ``atom`` when the source is
    a name (no parentheses needed around it)."""

    code: str
    const: float | None = None
    atom: bool = True
    negated: Expr | None = None  # x of −x: sums write it as a subtraction


ZERO = Expr("0.0", 0.0)
ONE = Expr("1.0", 1.0)


def const(value: float) -> Expr:
    """A structural constant (0, ±1, 2, ½: never a number of the model)."""
    v = float(value)
    return Expr(repr(v) if v >= 0.0 else f"({v!r})", v)


def is_zero(x: Expr) -> bool:
    return x.const == 0.0


def _factor(x: Expr) -> str:
    return x.code if x.atom else f"({x.code})"


def neg(x: Expr) -> Expr:
    if x.const is not None:
        return const(-x.const)
    if x.negated is not None:
        return x.negated
    return Expr(f"-{_factor(x)}", atom=False, negated=x)


def mul(a: Expr, b: Expr) -> Expr:
    """a·b, with 0, 1 and −1 folded; the product stays inline (not a local)."""
    if is_zero(a) or is_zero(b):
        return ZERO
    if a.const is not None and b.const is not None:
        return const(a.const * b.const)
    if a.negated is not None:
        return neg(mul(a.negated, b))
    if b.negated is not None:
        return neg(mul(a, b.negated))
    for x, y in ((a, b), (b, a)):
        if x.const == 1.0:
            return y
        if x.const == -1.0:
            return neg(y)
    return Expr(f"{_factor(a)} * {_factor(b)}", atom=False)


def div(a: Expr, b: Expr) -> Expr:
    """a / b (inline), 0 / b and a / 1 folded."""
    if is_zero(a) or b.const == 1.0:
        return a
    return Expr(f"{_factor(a)} / {_factor(b)}", atom=False)


@dataclass
class Statement:
    """``text`` (lines of source) defining ``targets`` from ``uses``; an ``effect`` is always
    kept (a write into an output array, a ``return``)."""

    text: list[str]
    targets: frozenset
    uses: frozenset
    effect: bool = False


@dataclass
class Program:
    """The statements of one function body, in order, with the memo of emitted sources."""

    statements: list[Statement] = field(default_factory=list)
    _memo: dict = field(default_factory=dict)
    _count: int = 0

    def fresh(self, stem: str = "x") -> str:
        self._count += 1
        return f"{stem}{self._count}"

    def local(self, x: Expr, stem: str = "x") -> Expr:
        """``x`` as a local: an atom or constant as it is, other source assigned once."""
        if x.atom or x.const is not None or (x.negated is not None and x.negated.atom):
            return x
        name = self._memo.get(x.code)
        if name is None:
            name = self.fresh(stem)
            self._memo[x.code] = name
            self.assign(name, x.code)
        return Expr(name)

    def assign(self, name: str, code: str) -> Expr:
        self.statements.append(Statement([f"{name} = {code}"], frozenset((name,)),
                                         _names(code)))
        return Expr(name)

    def block(self, text: list[str], targets: tuple[str, ...]) -> None:
        """Several lines (a branch on time) that define ``targets``."""
        self.statements.append(Statement(list(text), frozenset(targets),
                                         _names(" ".join(text)) - frozenset(targets)))

    def effect(self, text: list[str]) -> None:
        self.statements.append(Statement(list(text), frozenset(), _names(" ".join(text)),
                                         effect=True))

    def call(self, function: str, *args: Expr) -> Expr:
        """``function(args)`` (e.g. ``np.cos``) as a local."""
        return self.local(Expr(f"{function}({', '.join(a.code for a in args)})", atom=False))

    def lines(self) -> list[str]:
        """The source lines that the effects need, in order (dead statements dropped)."""
        live: set = set()
        kept = []
        for s in reversed(self.statements):
            if s.effect or (s.targets & live):
                kept.append(s)
                live |= s.uses
        return [line for s in reversed(kept) for line in s.text]


def _names(code: str) -> frozenset:
    return frozenset(_NAME.findall(code))


def add(program: Program, *terms: Expr) -> Expr:
    """The sum of ``terms``, zeros dropped and constants folded, as a local."""
    total = 0.0
    parts = []
    for x in terms:
        if x.const is not None:
            total += x.const
        else:
            parts.append(x)
    if total != 0.0:
        parts.append(const(total))
    if not parts:
        return ZERO
    if len(parts) == 1:
        return program.local(parts[0])
    parts.sort(key=lambda x: x.negated is not None)  # a leading term that is not negated
    code = parts[0].code
    for x in parts[1:]:
        code += f" - {_factor(x.negated)}" if x.negated is not None else f" + {x.code}"
    return program.local(Expr(code, atom=False))


def dot(program: Program, a, b) -> Expr:
    """Σ a_i·b_i as a local."""
    return add(program, *(mul(x, y) for x, y in zip(a, b, strict=True)))


def matvec(program: Program, A, x) -> list[Expr]:
    return [dot(program, row, x) for row in A]


def matTvec(program: Program, A, x) -> list[Expr]:
    return [dot(program, [A[k][i] for k in range(3)], x) for i in range(3)]


def matmul(program: Program, A, B) -> list[list[Expr]]:
    return [[dot(program, A[i], [B[k][j] for k in range(3)]) for j in range(3)]
            for i in range(3)]


def transpose(A) -> list[list[Expr]]:
    return [[A[j][i] for j in range(3)] for i in range(3)]


def cross(program: Program, a, b) -> list[Expr]:
    return [add(program, mul(a[1], b[2]), neg(mul(a[2], b[1]))),
            add(program, mul(a[2], b[0]), neg(mul(a[0], b[2]))),
            add(program, mul(a[0], b[1]), neg(mul(a[1], b[0])))]


def vadd(program: Program, *vectors) -> list[Expr]:
    return [add(program, *(v[i] for v in vectors)) for i in range(3)]


def vneg(v) -> list[Expr]:
    return [neg(x) for x in v]


def vscale(program: Program, s: Expr, v) -> list[Expr]:
    return [program.local(mul(s, x)) for x in v]


IDENTITY = [[ONE, ZERO, ZERO], [ZERO, ONE, ZERO], [ZERO, ZERO, ONE]]
ZERO3 = [ZERO, ZERO, ZERO]

"""The equation recorded once as a straight-line program, replayed on every block of the bake.

Running ``equation.shade`` costs Python time per call: the plan, the folding, the backend's
type checks -- about as much as the arithmetic on a block of 16k points. The bake therefore
runs it once, on symbolic values (``Recorder``), and keeps the numpy operations it asked for
(a ``Program``: each step is one of ``NumpyBackend``'s own array operations, so the
arithmetic is the numpy backend's exactly). Every block then replays the program: no
folding, no plan, values dropped after their last use.

While recording, less work per light is asked for than a plain evaluation would do:

- a colour term (a constant colour times a scalar field: every term of the equation) stays a
  ``ColorSum`` -- a constant plus colours times (N,) fields -- until the RGB rows are
  needed: adding terms and scaling them by attenuation cost one row operation per field
  instead of three, and the sum is one small matrix product at the end;
- a dot product of the same two values (n.l feeds the diffuse term and the specular gate) is
  computed once.
"""

from __future__ import annotations

import numpy as np

from .backend import NumpyBackend, limited


class Sym:
    """A value the program computes: the step that makes it; ``rows`` for (3, N) vectors and
    colours, else an (N,) field."""

    __slots__ = ("index", "rows")

    def __init__(self, index, rows):
        self.index, self.rows = index, rows


class ColorSum:
    """``const + base + sum_k colours[k] * fields[k]``: constant RGB 3-tuples, symbolic
    fields, ``base`` symbolic RGB rows or None (what earlier fields were combined into)."""

    __slots__ = ("const", "colors", "fields", "base")

    def __init__(self, const, colors, fields, base=None):
        self.const, self.colors, self.fields, self.base = const, colors, fields, base


FIELDS = 4  # fields a ColourSum holds before they are combined (memory: 4 B per point each)


def _tuple_add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def _is_field(x) -> bool:
    return isinstance(x, Sym) and not x.rows


class BlockOps(NumpyBackend):
    """The array operations a program's steps call: ``NumpyBackend(soa=True)``'s, with
    normalize as one reciprocal and three products instead of three divisions."""

    def __init__(self, state, dtype, origin):
        super().__init__(state, dtype, origin=origin, soa=True)

    def _normalize(self, a):
        n = self._length(a)
        inv = np.zeros_like(n)
        np.divide(1.0, n, out=inv, where=n > 0)  # finite: n = sqrt(.) >= 3.7e-23 when > 0
        return a * inv

    def combine(self, colors, const, base, *fields):
        """``const + base + colours @ fields``: RGB rows (3, N) of a ``ColorSum``. einsum,
        not matmul: BLAS's own threads fight the bake's (measured 1.6x slower)."""
        rows = np.einsum("ck,kn->cn", colors, np.stack(fields))
        if base is not None:
            rows += base
        if const is not None:
            rows += const
        return rows


class Program:
    """Steps ``(function, arguments)``; arguments are ``Sym`` (a value made by an earlier
    step or an input) or constants already in the dtype. ``free[i]`` lists the values whose
    last use is step ``i``."""

    def __init__(self, n_inputs, steps, outputs):
        self.n_inputs, self.steps, self.outputs = n_inputs, steps, outputs
        last = {}
        for i, (_, args) in enumerate(steps):
            for a in args:
                if isinstance(a, Sym):
                    last[a.index] = i
        keep = {o.index for o in outputs if isinstance(o, Sym)}
        self.free = [[] for _ in steps]
        for index, i in last.items():
            if index not in keep:
                self.free[i].append(index)

    def run(self, *inputs):
        """The outputs for one block: arrays, or the constants an output folded to."""
        vals = list(inputs) + [None] * len(self.steps)
        base = self.n_inputs
        for i, (fn, args) in enumerate(self.steps):
            vals[base + i] = fn(*[vals[a.index] if type(a) is Sym else a for a in args])
            for index in self.free[i]:
                vals[index] = None
        return [vals[o.index] if type(o) is Sym else o for o in self.outputs]


class Recorder(NumpyBackend):
    """A backend whose values are ``Sym``: each array operation becomes a step of a program
    instead of running. Folding, the plan and every decision of the equation happen here,
    once."""

    def __init__(self, state, dtype=np.float32, origin=None):
        super().__init__(state, dtype, origin=origin, soa=True)
        self.ops = BlockOps(state, dtype, self.origin)
        self.steps = []
        self.n_inputs = 0
        self._consts = {}
        self._dots = {}

    def input(self, rows=True):
        """A value each block supplies (P, n, v), in the order of ``Program.run``'s arguments."""
        assert not self.steps, "inputs come before the first step"
        self.n_inputs += 1
        return Sym(self.n_inputs - 1, rows)

    def program(self, *outputs):
        return Program(self.n_inputs, self.steps, [self.materialize(o) for o in outputs])

    def _emit(self, fn, rows, *args):
        self.steps.append((fn, tuple(self._c(a) for a in args)))
        return Sym(self.n_inputs + len(self.steps) - 1, rows)

    def _c(self, x):
        """An argument as a step takes it: a ``Sym``, or a constant in the dtype."""
        if isinstance(x, ColorSum):
            return self.materialize(x)
        if isinstance(x, tuple):
            a = self._consts.get(x)
            if a is None:
                a = self._consts[x] = np.asarray(limited(x), dtype=self.dtype)[:, None]
            return a
        if isinstance(x, (float, int)):
            return self.dtype.type(limited(x))
        return x

    @staticmethod
    def _rows(*args):
        return any(isinstance(a, tuple) or isinstance(a, ColorSum) or
                   (isinstance(a, Sym) and a.rows) for a in args)

    def materialize(self, x):
        """A ``ColorSum`` as one step (or a constant); anything else as it is."""
        if not isinstance(x, ColorSum):
            return x
        if not x.fields:
            return x.const if x.base is None else self.add(x.base, x.const)
        colors = np.asarray([limited(c) for c in x.colors], dtype=self.dtype).T  # (3, K)
        const = np.asarray(limited(x.const), dtype=self.dtype)[:, None] if any(x.const) \
            else None
        self.steps.append((self.ops.combine, (colors, const, x.base) + tuple(x.fields)))
        return Sym(self.n_inputs + len(self.steps) - 1, True)

    def _sum(self, const, colors, fields, bases):
        """A ``ColorSum`` of these parts; past ``FIELDS`` fields they are combined into
        the base, so that a block holds a few fields at a time, not two per light."""
        bases = [b for b in bases if b is not None]
        base = bases[0] if bases else None
        for b in bases[1:]:
            base = self._emit(self.ops._add, True, base, b)
        if len(fields) > FIELDS:
            base = self.materialize(ColorSum((0.0, 0.0, 0.0), colors, fields, base))
            colors, fields = [], []
        return ColorSum(const, colors, fields, base)

    # the equation's operations, recorded
    def _add(self, a, b):
        ca, cb = isinstance(a, ColorSum), isinstance(b, ColorSum)
        if ca and cb:
            return self._sum(_tuple_add(a.const, b.const), a.colors + b.colors,
                             a.fields + b.fields, (a.base, b.base))
        if ca and isinstance(b, tuple):
            return ColorSum(_tuple_add(a.const, b), a.colors, a.fields, a.base)
        if cb and isinstance(a, tuple):
            return ColorSum(_tuple_add(a, b.const), b.colors, b.fields, b.base)
        return self._emit(self.ops._add, self._rows(a, b), a, b)

    def _scale(self, v, s):
        if isinstance(v, tuple) and _is_field(s):
            return ColorSum((0.0, 0.0, 0.0), [v], [s])
        if isinstance(v, ColorSum):
            if isinstance(s, (float, int)):
                base = None if v.base is None else self._emit(self.ops._scale, True, v.base, s)
                return ColorSum(tuple(c * s for c in v.const),
                                 [tuple(c * s for c in k) for k in v.colors], v.fields, base)
            if _is_field(s):
                colors = list(v.colors)
                fields = [self._emit(self.ops._mul, False, f, s) for f in v.fields]
                if any(v.const):
                    colors.append(v.const)
                    fields.append(s)
                base = None if v.base is None else self._emit(self.ops._scale, True, v.base, s)
                return self._sum((0.0, 0.0, 0.0), colors, fields, (base,))
        return self._emit(self.ops._scale, True, v, s)

    def _dot(self, a, b):
        key = (id(a), id(b)) if id(a) <= id(b) else (id(b), id(a))
        hit = self._dots.get(key)
        if hit is None:
            hit = self._dots[key] = (a, b, self._emit(self.ops._dot, False, a, b))
        return hit[2]  # the operands are kept in the entry so that their ids stay theirs

    def _sub(self, a, b):
        return self._emit(self.ops._sub, self._rows(a, b), a, b)

    def _mul(self, a, b):
        return self._emit(self.ops._mul, self._rows(a, b), a, b)

    def _div(self, a, b):
        return self._emit(self.ops._div, self._rows(a, b), a, b)

    def _neg(self, a):
        return self._emit(self.ops._neg, self._rows(a), a)

    def _maximum(self, a, b):
        return self._emit(self.ops._maximum, self._rows(a, b), a, b)

    def _minimum(self, a, b):
        return self._emit(self.ops._minimum, self._rows(a, b), a, b)

    def _power(self, a, b):
        if isinstance(b, (float, int)):  # NumpyBackend._power's fast path wants the number
            b = float(b)
            return self._emit(lambda x: self.ops._power(x, b), self._rows(a), a)
        return self._emit(self.ops._power, self._rows(a, b), a, b)

    def _mul_add(self, a, b, c):
        return self._emit(self.ops._mul_add, self._rows(a, b, c), a, b, c)

    def _exp(self, a):
        return self._emit(self.ops._exp, self._rows(a), a)

    def _cross(self, a, b):
        return self._emit(self.ops._cross, True, a, b)

    def _greater(self, a, b):
        return self._emit(self.ops._greater, self._rows(a, b), a, b)

    def _not_less(self, a, b):
        return self._emit(self.ops._not_less, self._rows(a, b), a, b)

    def _length(self, a):
        return self._emit(self.ops._length, False, a)

    def _normalize(self, a):
        return self._emit(self.ops._normalize, True, a)

    def _clamp01(self, a):
        return self._emit(self.ops._clamp01, self._rows(a), a)

"""CasADi SX Function -> SymPy expressions, by walking the Function's algorithm.

Used by the lambdify baseline (baseline_lambdify.py) to get SymPy expressions of exactly the
equations the compiled library evaluates: every instruction of the SX Function (an SSA list of
scalar operations on a work vector) becomes one SymPy operation on the work entry's expression.

Booleans: CasADi's comparisons give 0/1 numbers. Here a comparison stays a SymPy relational while
it only feeds NOT / IF_ELSE_ZERO (the usual case: if_else_zero(c, x) -> Piecewise((x, c), (0, True)));
used in arithmetic it becomes Piecewise((1, c), (0, True)).
"""
from __future__ import annotations

import casadi as ca
import sympy as sp
from sympy.logic.boolalg import Boolean

_UNARY = {
    ca.OP_NEG: lambda a: -a, ca.OP_SQ: lambda a: a * a, ca.OP_TWICE: lambda a: 2 * a,
    ca.OP_SQRT: sp.sqrt, ca.OP_EXP: sp.exp, ca.OP_LOG: sp.log, ca.OP_SIN: sp.sin, ca.OP_COS: sp.cos,
    ca.OP_TAN: sp.tan, ca.OP_ASIN: sp.asin, ca.OP_ACOS: sp.acos, ca.OP_ATAN: sp.atan, ca.OP_SINH: sp.sinh,
    ca.OP_COSH: sp.cosh, ca.OP_TANH: sp.tanh, ca.OP_ASINH: sp.asinh, ca.OP_ACOSH: sp.acosh,
    ca.OP_ATANH: sp.atanh, ca.OP_FABS: sp.Abs, ca.OP_SIGN: sp.sign, ca.OP_FLOOR: sp.floor,
    ca.OP_CEIL: sp.ceiling, ca.OP_INV: lambda a: 1 / a, ca.OP_ERF: sp.erf, ca.OP_ASSIGN: lambda a: a,
    ca.OP_EXPM1: lambda a: sp.exp(a) - 1, ca.OP_LOG1P: lambda a: sp.log(1 + a),
}
_BINARY = {
    ca.OP_ADD: lambda a, b: a + b, ca.OP_SUB: lambda a, b: a - b, ca.OP_MUL: lambda a, b: a * b,
    ca.OP_DIV: lambda a, b: a / b, ca.OP_POW: lambda a, b: a ** b, ca.OP_CONSTPOW: lambda a, b: a ** b,
    ca.OP_ATAN2: sp.atan2, ca.OP_FMIN: sp.Min, ca.OP_FMAX: sp.Max, ca.OP_HYPOT: lambda a, b: sp.sqrt(a * a + b * b),
    ca.OP_FMOD: sp.Mod, ca.OP_COPYSIGN: lambda a, b: sp.Abs(a) * sp.sign(b),
}
_RELATION = {ca.OP_LT: sp.StrictLessThan, ca.OP_LE: sp.LessThan, ca.OP_EQ: sp.Eq, ca.OP_NE: sp.Ne}


def _is_bool(e) -> bool:
    # sympy's Symbol is itself a Boolean subclass: only relationals and logic expressions count here
    return isinstance(e, Boolean) and not e.is_Symbol


def _num(e):
    """A boolean used as a number: 1 where true, 0 elsewhere."""
    return sp.Piecewise((1, e), (0, True)) if _is_bool(e) else e


def _cond(e):
    """A number used as a condition: nonzero is true."""
    if _is_bool(e):
        return e
    if e.is_Number:
        return sp.true if e != 0 else sp.false
    return sp.Ne(e, 0)


def to_sympy(f: ca.Function, symbols: list[list[sp.Symbol]], outputs=None, prefix: str = "w"):
    """SymPy form of ``f``: (replacements, {output index: [expression per structural nonzero]}).

    ``symbols[i]``: one SymPy symbol per nonzero of input i. Every intermediate result that the
    algorithm uses more than once becomes a symbol ``<prefix><k>`` with an entry (symbol, expression)
    in ``replacements`` (in evaluation order), the rest is inlined: the same sharing as the SX graph,
    in the (replacements, expressions) form sympy.cse returns and sympy.lambdify(cse=...) accepts.
    Building one nested expression instead would make SymPy re-flatten and re-hash ever larger sums
    (quadratic: the bogie's 48 000-operation Jacobian did not finish in 10 minutes).
    """
    if not f.is_a("SXFunction"):
        raise TypeError(f"{f.name()} is a {f.class_name()}, not an SXFunction")
    wanted = set(range(f.n_out())) if outputs is None else set(outputs)
    n = f.n_instructions()
    ops = [f.instruction_id(k) for k in range(n)]
    ins = [f.instruction_input(k) for k in range(n)]
    outs = [f.instruction_output(k) for k in range(n)]
    # value numbering: which instruction defined each work entry when it is read; count the reads
    uses = [0] * n
    defined: dict[int, int] = {}
    reads = []
    for k in range(n):
        op = ops[k]
        if op in (ca.OP_INPUT, ca.OP_CONST):
            src = []
        elif op == ca.OP_OUTPUT:
            src = [defined[ins[k][0]]]
        else:
            src = [defined[w] for w in ins[k]]
        reads.append(src)
        for d in src:
            uses[d] += 1
        if op != ca.OP_OUTPUT:
            defined[outs[k][0]] = k
    res = {i: [sp.Integer(0)] * f.nnz_out(i) for i in wanted}
    val: list = [None] * n
    repl = []
    for k in range(n):
        op, src = ops[k], reads[k]
        a = [val[d] for d in src]
        if op == ca.OP_INPUT:
            e = symbols[ins[k][0]][ins[k][1]]
        elif op == ca.OP_OUTPUT:
            if outs[k][0] in wanted:
                res[outs[k][0]][outs[k][1]] = _num(a[0])
            continue
        elif op == ca.OP_CONST:
            v = f.instruction_constant(k)
            e = sp.Integer(int(v)) if float(v).is_integer() else sp.Float(v)
        elif op == ca.OP_PARAMETER:
            raise ValueError("free parameters in the SX Function")
        elif op in _UNARY:
            e = _UNARY[op](_num(a[0]))
        elif op in _BINARY:
            e = _BINARY[op](_num(a[0]), _num(a[1]))
        elif op in _RELATION:
            e = _RELATION[op](_num(a[0]), _num(a[1]))
        elif op == ca.OP_NOT:
            e = sp.Not(_cond(a[0]))
        elif op == ca.OP_AND:
            e = sp.And(_cond(a[0]), _cond(a[1]))
        elif op == ca.OP_OR:
            e = sp.Or(_cond(a[0]), _cond(a[1]))
        elif op == ca.OP_IF_ELSE_ZERO:
            c, x = _cond(a[0]), _num(a[1])
            e = x if c is sp.true else (sp.Integer(0) if c is sp.false else sp.Piecewise((x, c), (0, True)))
        else:
            names = {getattr(ca, m): m for m in dir(ca) if m.startswith("OP_")}
            raise NotImplementedError(f"SX operation {names.get(op, op)} in {f.name()}")
        if uses[k] > 1 and not _is_bool(e) and not e.is_Atom:
            s = sp.Symbol(f"{prefix}{k}")
            repl.append((s, e))
            e = s
        val[k] = e
    return repl, res


def prune(repl, exprs):
    """Drop the replacements that ``exprs`` (a list of expressions) do not need."""
    need = set()
    for e in exprs:
        need |= e.free_symbols
    kept = []
    for s, e in reversed(repl):
        if s in need:
            kept.append((s, e))
            need |= e.free_symbols
    return kept[::-1]

"""Schemes as declared stage lists: :class:`Pass` and the driver that walks them.

A scheme's right-hand side is a tuple of passes run in order.  Each :class:`Pass` states, as
data, the body it launches over all particles, the inputs of that body (by name: geometry,
state fields x, u, rho, m, outputs of earlier passes, or scalar constants of the scheme), the
per-particle fields it writes, the fields it reads *at neighbours j* (which a domain
decomposition must refresh in its halo before the pass: :class:`lesph.halo.Halo`), and the
global reductions taken after it (a time-step limit, the power of the budget terms).

:func:`run_stages` is the driver: for each pass it refreshes the halo (each field once per
call: a field is written by one pass only), assembles the input tuple, launches the body on
the backend over the owned particles and applies the reductions over the owned particles of
every process.  Nothing in a scheme
launches a body itself.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ..gather import GEOMETRY_FIELDS, MATRIX, POWER, SCALAR, VECTOR, inputs

# u_div: the velocity the continuity term sees at a neighbour: the integrated velocity, which
# on wall particles the wall pass replaces by their impermeability velocity (lesph.schemes.walls)
STATE_FIELDS = ("x", "u", "rho", "m", "kind", "N", "body", "u_div")
REDUCTIONS = ("max", "sum")


def term_weight(term: str) -> str:
    """Name of the run-time weight of a term (1 selected, 0 not), a constant of the scheme that
    a body compiled with SELECT multiplies the term by."""
    return f"w_{term}"


def weighted_inputs(name: str, fields: str, module: str, terms) -> type:
    """:func:`lesph.gather.inputs` of a pair gather with ``fields`` and the weights of ``terms``."""
    return inputs(name, " ".join((fields,) + tuple(term_weight(t) for t in terms)), module)


@dataclass(frozen=True)
class Pass:
    """One launch over all particles.

    name:    the pass's name in the stage list (e.g. ``"closures"``).
    body:    ``body(scheme, terms) -> lesph.gather.Body``, the body specialised for the scheme's
             dimension, options, selected terms and budget flag (compile-time constants).
    In, Out: the body's input and output namedtuple types (:func:`lesph.gather.inputs` or
             :func:`weighted_inputs`, :func:`lesph.gather.outputs`); inputs name geometry
             fields, state fields, earlier outputs or constants of the scheme.
    reads:   per-particle fields the body reads at neighbours j (``x`` is always among them for a
             gather).  Empty for a pointwise pass.
    reduce:  ``(scalar, "max" | "sum", output)`` reductions over particles after the pass.  A
             max is taken at once; a sum is left per particle (the owned rows of its output)
             for its consumer to sum when it needs the total: the integrator sums the budget
             powers once per step, after weighting them by stage [docs/physics.md §7].
    source:  where the equations come from (docs/physics.md section, paper equation), for readers.
    replaces: the outputs are new values of fields that exist already (the boundary passes of
             :mod:`lesph.schemes.walls`: wall values completed, fluid values copied); later
             passes read the new arrays, and the halo refreshes them again.
    per_step: a discrete decision (the free-surface flag, the shifting mode:
             :mod:`lesph.schemes.free_surface`), taken at the first stage of a time step and
             held through its later stages, whose right-hand sides reuse the outputs of the
             first one (owned particles; the halo refreshes the copies).  Within a step the
             right-hand side is then a smooth function of the state, as a Runge-Kutta method
             and the budget's quadrature with its weights assume [docs/physics.md §7].
             Scalar outputs only.
    """

    name: str
    body: Callable
    In: type
    Out: type
    reads: tuple[str, ...] = ()
    reduce: tuple[tuple[str, str, str], ...] = ()
    source: str = ""
    replaces: bool = False
    per_step: bool = False

    @property
    def gathers(self) -> bool:
        """True for a neighbour gather (its inputs start with the geometry fields)."""
        return self.In._fields[:len(GEOMETRY_FIELDS)] == GEOMETRY_FIELDS


def check_stages(scheme_name: str, stages, constants) -> None:
    """Raise ValueError unless every input of every pass is available when the pass runs, every
    output is new, and ``reads`` and ``reduce`` name fields of the pass."""
    # the box (length, per) and the kernel constants are there for any pass that names them
    have = set(STATE_FIELDS) | set(GEOMETRY_FIELDS[3:])
    for p in stages:
        where = f"{scheme_name} pass {p.name!r}"
        fields = p.In._fields[len(GEOMETRY_FIELDS):] if p.gathers else p.In._fields
        for f in fields:
            if f not in have and f not in constants:
                raise ValueError(f"{where}: input {f!r} is neither a field computed before it "
                                 f"nor a constant")
        per_particle = {f for f in fields if f in have} | ({"x"} if p.gathers else set())
        if not set(p.reads) <= per_particle:
            raise ValueError(f"{where}: reads {sorted(set(p.reads) - per_particle)} that are "
                             f"not per-particle inputs")
        if p.gathers and "x" not in p.reads:
            raise ValueError(f"{where}: a gather reads x at its neighbours")
        if not p.gathers and p.reads:
            raise ValueError(f"{where}: a pointwise pass reads nothing at neighbours")
        for f in p.Out._fields:
            if (f in have) != p.replaces:
                raise ValueError(f"{where}: output {f!r} is " + (
                    "already a field" if f in have else "not a field it could replace"))
            have.add(f)
        for s, op, f in p.reduce:
            if op not in REDUCTIONS or f not in p.Out._fields:
                raise ValueError(f"{where}: bad reduction {(s, op, f)}")
        if p.per_step and (p.replaces or p.reduce
                           or set(p.Out.KINDS.values()) != {SCALAR}):
            raise ValueError(f"{where}: a per-step pass has new scalar outputs and no "
                             f"reductions")


def allocate(backend, Out: type, n: int, dim: int, n_budget: int, budget: bool):
    """An instance of Out with arrays of the declared kinds for n particles."""
    shapes = {SCALAR: (n,), VECTOR: (dim, n), MATRIX: (dim * dim, n),
              POWER: (n if budget else 0, n_budget)}
    return Out(*(backend.empty(shapes[k]) for k in Out.KINDS.values()))


def run_stages(stages, bodies, outs, backend, halo, state: dict, geometry: tuple,
               constants: dict, scalars: dict, held: dict, later_stage: bool = False) -> dict:
    """Run the passes in order on ``state`` (x, u, rho, m, kind, u_div); returns every field
    by name.

    bodies, outs: per pass, the specialised body and its output arrays.  Before a gather the
    halo refreshes the fields it reads at neighbours; after each pass its reductions are
    stored in ``scalars``.  ``held``: the owned values of the per-step passes' outputs, by
    field, stored by a first-stage call (``later_stage`` False) and copied back instead of
    launching those passes by a later-stage call.
    """
    fields = dict(state)
    geo = dict(zip(GEOMETRY_FIELDS, geometry))
    n = halo.owned(state["x"].shape[1])
    fresh: set[str] = set()      # refreshed in this call (every field is written once in it)
    for p, b, out in zip(stages, bodies, outs):
        if p.gathers:
            stale = tuple(r for r in p.reads if r not in fresh)
            halo.refresh(stale, fields)
            fresh.update(stale)
        if p.per_step and later_stage:
            for f, a in zip(p.Out._fields, out):
                if f not in held or held[f].shape[0] != n:
                    raise RuntimeError(f"pass {p.name!r}: a later stage of a step before its "
                                       f"first")
                backend.copyto(a[:n], held[f])
            fields.update(zip(p.Out._fields, out))
            continue
        P = p.In(*(geo[k] if k in geo else fields[k] if k in fields else constants[k]
                   for k in p.In._fields))
        backend.launch(b, n, P, out)
        fields.update(zip(p.Out._fields, out))
        if p.per_step:
            for f, a in zip(p.Out._fields, out):
                if f not in held or held[f].shape[0] != n:
                    held[f] = backend.empty((n,))
                backend.copyto(held[f], a[:n])
        if p.replaces:               # new arrays: their halo copies are not those refreshed
            fresh.difference_update(p.Out._fields)
        for s, op, f in p.reduce:
            a = fields[f]
            # a max of a scalar per particle now; a sum (the power array (n, terms)) left as
            # its owned rows, summed by the consumer
            scalars[s] = halo.max(a) if op == "max" else a[:n]
    return fields

"""Stage lists: the declarations are checked, the driver refreshes the halo before every gather
with what it reads, and every pass's ``reads`` is exactly the set of fields its body reads at
neighbours j (what a domain decomposition must exchange before it)."""

import numpy as np
import pytest

from lesph.gather import GEOMETRY_FIELDS, POWER, SCALAR, inputs, outputs
from lesph.halo import Halo
from lesph.operators import geometry
from lesph.schemes import SCHEMES
from lesph.schemes.stages import Pass, allocate, check_stages
from helpers import BE, defaults, random_state

In = inputs("In", "u V", __name__)
Out = outputs("Out", __name__, a=SCALAR)
Out2 = outputs("Out2", __name__, u=SCALAR)
PIn = inputs("PIn", "a", __name__, geometry=False)


@pytest.mark.parametrize("stages,match", [
    ((Pass("g", None, In, Out, reads=("x", "u")),), "input 'V' is neither"),
    ((Pass("g", None, In, Out2, reads=("x",)),), "input 'V' is neither"),
    ((Pass("p", None, PIn, Out),), "input 'a' is neither"),
    ((Pass("g", None, inputs("I2", "u", __name__), Out, reads=("x", "rho")),), "not per-particle"),
    ((Pass("g", None, inputs("I3", "u", __name__), Out, reads=("u",)),), "reads x"),
])
def test_bad_stage_lists_are_refused(stages, match):
    with pytest.raises(ValueError, match=match):
        check_stages("test", stages, {})


VOut = outputs("VOut", __name__, b="vector")


@pytest.mark.parametrize("per_step,match", [
    (Pass("g", None, inputs("I5", "u", __name__), VOut, reads=("x",), per_step=True),
     "per-step pass has new scalar outputs"),
    (Pass("g", None, inputs("I6", "u", __name__), Out, reads=("x",), per_step=True,
          reduce=(("a_max", "max", "a"),)), "per-step pass has new scalar outputs"),
])
def test_per_step_passes_hold_only_new_scalars(per_step, match):
    with pytest.raises(ValueError, match=match):
        check_stages("test", (per_step,), {})


def test_outputs_must_be_new():
    stages = (Pass("g", None, inputs("I4", "u", __name__), Out2, reads=("x", "u")),)
    with pytest.raises(ValueError, match="output 'u' is already a field"):
        check_stages("test", stages, {})


class RecordingHalo(Halo):
    def __init__(self):
        super().__init__(BE)
        self.calls = []

    def refresh(self, names, fields):
        assert all(f in fields for f in names)        # the fields exist when refreshed
        self.calls.append(tuple(names))


@pytest.mark.parametrize("name", sorted(SCHEMES))
def test_driver_refreshes_the_halo_before_every_gather(name):
    setup, nl, x, u, rho, m = random_state(2, 24, 0)
    cls = SCHEMES[name]
    halo = RecordingHalo()
    sch = cls(defaults(cls), setup, BE, halo)
    sch.rhs(x, u, rho, m, nl)
    # before every gather, the fields it reads at neighbours that no earlier gather of this
    # right-hand side refreshed (each field is written by one pass only)
    expect, seen = [], set()
    for p in sch.STAGES:
        if p.gathers:
            expect.append(tuple(r for r in p.reads if r not in seen))
            seen.update(p.reads)
    assert halo.calls == expect
    assert set().union(*halo.calls) == {r for p in sch.STAGES for r in p.reads}


def _run_pass(sch, k, fields, nl):
    """Launch pass k of sch's STAGES on ``fields``; its outputs (fresh arrays)."""
    p = sch.STAGES[k]
    body = sch._bodies[("rhs", sch.default_terms(), sch.budget)][k]
    geo = dict(zip(GEOMETRY_FIELDS, geometry(fields["x"], nl, sch.setup.h)))
    P = p.In(*(geo[f] if f in geo else fields[f] if f in fields else sch.consts[f]
               for f in p.In._fields))
    n = fields["x"].shape[1]
    out = allocate(BE, p.Out, n, sch.dim, len(sch.BUDGET_TERMS), sch.budget)
    for o in out:                  # no garbage of an empty allocation in a slot left alone
        o[...] = 0.0
    BE.launch(body, n, P, out)
    return out


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", sorted(SCHEMES))
def test_reads_are_exactly_the_fields_read_at_neighbours(name, dim):
    """For particle i, a per-particle input that is NaN at every other particle must leave
    i's outputs finite if and only if the pass does not declare it in ``reads``."""
    setup, nl, x, u, rho, m = random_state(dim, 24 if dim == 2 else 14, 1)
    cls = SCHEMES[name]
    sch = cls(defaults(cls), setup, BE)
    sch.budget = True
    sch.rhs(x, u, rho, m, nl)
    fields = {k: np.array(v) for k, v in sch.last.items()}
    i = 17
    for k, p in enumerate(sch.STAGES):
        if not p.gathers:
            continue
        per_particle = [f for f in p.In._fields[len(GEOMETRY_FIELDS):] if f in fields]
        for f in per_particle:
            poisoned = dict(fields)
            a = np.full_like(fields[f], np.nan)
            a[..., i] = fields[f][..., i]
            poisoned[f] = a
            out = _run_pass(sch, k, poisoned, nl)
            finite = all(np.isfinite(o[i] if kind == POWER else o[..., i]).all()
                         for o, kind in zip(out, p.Out.KINDS.values()))
            assert finite == (f not in p.reads), (p.name, f)

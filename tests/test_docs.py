"""The documentation against the code: every case, scheme, section and key that docs/ and the
README name exists, and every one that exists is documented (docs/cases.md lists each case's and
scheme's keys exactly; its meaning is the code's own, printed by ``lesph cases``)."""

import importlib
import re
from pathlib import Path

import pytest

from lesph.cases import CASES
from lesph.config import SECTIONS
from lesph.schemes import SCHEMES

ROOT = Path(__file__).resolve().parents[1]
PAGES = sorted((ROOT / "docs").glob("*.md")) + [ROOT / "README.md"]
SPECS = {**{n: c.PARAMS for n, c in CASES.items()}, **{n: s.PARAMS for n, s in SCHEMES.items()},
         **SECTIONS}
CASES_MD = (ROOT / "docs" / "cases.md").read_text()


def _module(name: str):
    pkg = "lesph.cases" if name in CASES else "lesph.schemes" if name in SCHEMES else None
    return importlib.import_module(f"{pkg}.{name}") if pkg else None


def _dotted(text: str):
    """(section, name) for every ``section.name`` in ``text`` whose section is a case, a scheme
    or a section, outside file names (``dam_break.py``) and paths (``cases/dam_break.py``)."""
    pat = re.compile(r"(?<![\w/.])(" + "|".join(sorted(SPECS, key=len, reverse=True))
                     + r")\.([A-Za-z_]\w*)")
    for m in pat.finditer(text):
        if m.group(2) not in ("py", "md", "toml", "csv", "png"):
            yield m.group(1), m.group(2)


@pytest.mark.parametrize("page", PAGES, ids=[p.name for p in PAGES])
def test_every_key_a_page_names_exists(page):
    """``CASE.KEY``, ``SCHEME.KEY`` and ``SECTION.KEY`` name a parameter, or, for a case or
    scheme, a function or constant of its module (docs point at code too)."""
    bad = sorted({f"{s}.{k}" for s, k in _dotted(page.read_text())
                  if k not in SPECS[s] and not hasattr(_module(s), k)})
    assert bad == [], f"{page.name} names what does not exist: {bad}"


def _keys_listed(title: str) -> list[str]:
    """The keys of the ``### `title` `` section of docs/cases.md (after "Keys:")."""
    m = re.search(rf"^### `{title}`\n(.*?)(?=^##|\Z)", CASES_MD, re.S | re.M)
    assert m, f"docs/cases.md has no section for {title}"
    keys = re.search(r"Keys: (.*?)\.\s*$", m.group(1), re.S)
    assert keys, f"docs/cases.md: the section of {title} lists no keys"
    return re.findall(r"`(\w+)`", keys.group(1))


@pytest.mark.parametrize("name", [*CASES, *SCHEMES])
def test_every_case_and_scheme_has_its_keys_listed_exactly(name):
    assert _keys_listed(name) == list(SPECS[name])


def test_every_section_and_its_keys_are_named():
    for sec, spec in SECTIONS.items():
        m = re.search(rf"`\[{sec}\]`\s*\((.*?)\)", CASES_MD, re.S)
        assert m, f"docs/cases.md does not list [{sec}]"
        assert re.findall(r"`(\w+)`", m.group(1)) == list(spec), sec


def test_every_key_has_a_meaning_in_the_code():
    """What `lesph cases` prints as the meaning of each key: a real sentence, not blank."""
    thin = [f"{s}.{k}" for s, spec in SPECS.items() for k, p in spec.items()
            if len(p.doc.split()) < 2]
    assert thin == []


def test_the_usage_page_shows_the_sections_with_their_defaults():
    """docs/usage.md's example case file: every section and key it sets exists, the generic
    sections are complete, and every value is the default of that case and scheme."""
    import tomllib
    from lesph.runconfig import resolve
    text = (ROOT / "docs" / "usage.md").read_text()
    doc = tomllib.loads(re.search(r"## Parameters.*?```toml\n(.*?)```", text, re.S).group(1))
    defaults = resolve({"case": doc["case"], "scheme": doc["scheme"]})
    for sec in SECTIONS:
        assert set(doc[sec]) == set(SECTIONS[sec]), sec
    for sec, vals in doc.items():
        if isinstance(vals, dict):
            for k, v in vals.items():
                assert v == defaults[sec][k], f"[{sec}] {k} = {v!r} in docs/usage.md"

"""R404: a citation does not have the required form."""

from __future__ import annotations

import re
from collections.abc import Iterable

from golsc_rules.errors import Diagnostic
from golsc_rules.ir.corpus import Corpus
from golsc_rules.lint.base import LintRule

STATUTE = re.compile(r"^CVC [0-9]{4,5}(\.[0-9]+)?(\([a-z0-9]+\))*$")
SOURCE_TAGS = ("H24", "H20", "Hold", "gk", "3p", "CVC")


class MalformedCitation(LintRule):
    """A statute, source tag or handbook citation is not written in the required form.

    ## What it catches
    - a `statute` that is not `CVC` followed by a section number and optional subdivisions,
      like `CVC 21800(b)(1)`;
    - a handbook citation without the ` > topic` part;
    - a `source` with a tag other than H24, H20, Hold, gk, 3p or CVC.

    ## Why it matters
    Citations are read by tools (reports link to the handbook and the Vehicle Code) as well as
    by people; a free-form citation cannot be checked or followed.

    ## Example
    ```
      statute "Vehicle Code 21800 a"
    ```

    ## Fix
    Write `statute "CVC 21800(a)"`; write the handbook citation as `"Chapter > topic"`.
    """

    code = "R404"
    name = "malformed-citation"

    def check(self, corpus: Corpus) -> Iterable[Diagnostic]:
        for a, _ in corpus.ast_rules:
            for s in a.statutes:
                if not STATUTE.match(s.value):
                    yield self.make(f"statute {s.value!r} is not of the form 'CVC 21800(a)'",
                                    s.span, "write CVC, a space, the section number and any "
                                    "subdivisions in parentheses")
            for h in a.handbook[:1]:
                if h.value.strip() and " > " not in h.value:
                    yield self.make("the handbook citation has no topic", h.span,
                                    'write "Chapter > topic", e.g. "Roundabouts > Entering"')
            for s in a.sources:
                bad = [t for t in s.value.replace(",", " ").split() if t not in SOURCE_TAGS]
                if bad or not s.value.strip():
                    yield self.make(f"unknown source tag {bad[0] if bad else s.value!r}", s.span,
                                    f"use the digest's tags: {', '.join(SOURCE_TAGS)}")

"""The reproduction report: every claim of the paper that the course recomputes.

``python -m lifter_lib reproduce`` prints the table; ``--json`` prints
``{"claims": [{"id", "paper", "reproduced", "holds", "note", "chapter"}, ...]}``.

Each chapter contributes one provider function below. A provider recomputes its numbers from the
library (nothing is hard-coded but the paper's own values) and decides ``holds`` by a stated rule.
Where the course does not reproduce the paper, ``holds`` is false and ``note`` says why.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class Claim:
    """One row of the report."""

    id: str
    paper: object
    reproduced: object
    holds: bool
    note: str = ""
    chapter: str = ""

    def as_dict(self) -> dict:
        d = asdict(self)
        d["holds"] = bool(self.holds)
        return d


def _chapter1() -> list[Claim]:
    from .kinematics import Linkage

    k = Linkage()
    return [
        Claim(
            "stroke_m",
            0.0579,
            round(k.stroke, 6),
            abs(k.stroke - 0.0579) <= 1e-4,
            "y_max - y_min of Eq. 1 with L=0.1, L1=0.025, L2=0.2 m; rule: within 0.1 mm",
            "01",
        ),
    ]


#: Providers in chapter order. Each returns a list of :class:`Claim`.
PROVIDERS: list[Callable[[], list[Claim]]] = [
    _chapter1,
]


def collect_claims() -> list[Claim]:
    """Run every provider and return all claims in chapter order."""
    claims: list[Claim] = []
    for provider in PROVIDERS:
        claims.extend(provider())
    return claims


def _fmt(v) -> str:
    if isinstance(v, float):
        return f"{v:.6g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


def format_table(claims: list[Claim]) -> str:
    """A plain-text table: claim, paper, reproduced, holds, note."""
    rows = [("claim", "paper", "reproduced", "holds", "note")]
    rows += [(c.id, _fmt(c.paper), _fmt(c.reproduced), "yes" if c.holds else "NO", c.note) for c in claims]
    widths = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = []
    for j, r in enumerate(rows):
        lines.append("  ".join(r[i].ljust(widths[i]) for i in range(4)) + "  " + r[4])
        if j == 0:
            lines.append("  ".join("-" * w for w in widths) + "  " + "-" * 4)
    held = sum(c.holds for c in claims)
    lines.append(f"{held} of {len(claims)} claims hold")
    return "\n".join(lines)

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


def _chapter4() -> list[Claim]:
    from pathlib import Path

    from .acoustics import analyze

    wav = Path(__file__).resolve().parents[1] / "data" / "drop_test.wav"
    if not wav.exists():
        return [Claim("e_drop_test", 0.65, None, False,
                      "data/drop_test.wav not found (run python data/make_recordings.py)", "04")]
    a = analyze(wav)
    r = a.restitution
    ok = abs(r.estimate - 0.65) <= 0.01 and abs(r.drag_corrected - 0.65) <= 0.01
    return [
        Claim(
            "e_drop_test",
            0.65,
            round(r.estimate, 4),
            ok,
            f"SYNTHESIZED drop test (rendered with e = 0.65, 0.30 m drop, air drag): regression of "
            f"log T on k over {r.n_used} impacts, 95 % [{r.ci95[0]:.4f}, {r.ci95[1]:.4f}]; "
            f"drag-corrected {r.drag_corrected:.4f}. This checks the measurement chain, not the "
            f"paper's plate; rule: both within 0.01 of 0.65",
            "04",
        ),
    ]


#: Providers in chapter order. Each returns a list of :class:`Claim`.
PROVIDERS: list[Callable[[], list[Claim]]] = [
    _chapter1,
    _chapter4,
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

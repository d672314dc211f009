"""The ablation: every reading of the paper that could move the reproduced figures, one change at a time
from the defaults (`paper.ABLATION`), and its effect on each row of Fig. 10a / 10c."""

from __future__ import annotations

from typing import Sequence

from . import fig10_quantization as fig10
from . import paper


def run(readings: Sequence[paper.Reading] = tuple(paper.ABLATION)):
    return [(r, fig10.rows(r)) for r in readings]


def table(results) -> str:
    labels = [label for label, *_ in fig10.ROWS]
    lines = ["| reading | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels),
             "| paper | " + " | ".join(str(p) for _, p, *_ in fig10.ROWS) + " |"]
    for reading, rows in results:
        lines.append(f"| {reading.label} | " + " | ".join(str(r.bits) for r in rows) + " |")
    return "\n".join(lines)


def main() -> str:
    return table(run())


if __name__ == "__main__":
    print(main())

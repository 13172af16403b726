"""One row of the DESIGN.md benchmark format, and the CPU it was measured on."""
from __future__ import annotations

import platform


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def result(name: str, metric: str, ours: float, baseline: float | None, baseline_name: str,
           better: str, target: float | None = None, **extra) -> dict:
    """One result row; ``ratio`` is always ours / baseline and ``met`` compares ours to target."""
    ratio = (ours / baseline) if baseline not in (None, 0) else None
    met = None
    if target is not None:
        met = ours <= target if better == "lower" else ours >= target
    row = {"name": name, "metric": metric, "ours": ours, "baseline": baseline,
           "baseline_name": baseline_name, "ratio": ratio, "better": better,
           "target": target, "met": met}
    row.update(extra)
    return row

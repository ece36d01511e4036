"""Memory use of the viewer process (resident set size now and at its peak)."""
from __future__ import annotations

import resource
import sys


def rss_mb() -> tuple[float, float]:
    """(current, peak) resident set size in MB. Linux: /proc/self/status; elsewhere the
    peak from getrusage is reported for both."""
    try:
        with open("/proc/self/status") as f:
            kb = {k: float(v.split()[0]) for k, v in (line.split(":", 1) for line in f)
                  if k in ("VmRSS", "VmHWM")}
        return kb["VmRSS"] / 1024, kb["VmHWM"] / 1024
    except (OSError, KeyError, ValueError):
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        peak = peak / 2**20 if sys.platform == "darwin" else peak / 1024  # bytes vs KB
        return peak, peak


def format_memory() -> str:
    now, peak = rss_mb()
    return f"RSS {now:.0f} MB (peak {peak:.0f} MB)"

"""What the machine was doing during a benchmark: CPU time the hypervisor gave to others.

On a shared VM the "steal" column of /proc/stat counts the time a virtual CPU wanted to run
but the host ran something else. Two processes on a 2-CPU guest then get less than two CPUs,
and wall-clock figures (and parallel speed-ups) drop with no change in the code. Benchmarks
print `CpuSteal` figures beside their own so a slow run can be told from a slow host.

    with CpuSteal() as steal:
        ...
    print(steal.line())   # "CPU steal during the run: 12 % of 2 CPUs"
"""
from __future__ import annotations

import os
from pathlib import Path

STAT = Path("/proc/stat")


def _cpu_jiffies() -> tuple[int, int] | None:
    """(total, steal) jiffies summed over all CPUs, or None where /proc/stat is missing."""
    try:
        fields = STAT.read_text().splitlines()[0].split()
    except OSError:
        return None
    values = [int(v) for v in fields[1:]]
    # user nice system idle iowait irq softirq steal guest guest_nice; guest is inside user
    total = sum(values[:8])
    return total, values[7] if len(values) > 7 else 0


class CpuSteal:
    """Context manager: the share of CPU time stolen by the host while the block ran."""

    def __enter__(self) -> "CpuSteal":
        self._start = _cpu_jiffies()
        self.fraction = None
        return self

    def __exit__(self, *exc) -> None:
        end = _cpu_jiffies()
        if self._start is not None and end is not None and end[0] > self._start[0]:
            self.fraction = (end[1] - self._start[1]) / (end[0] - self._start[0])

    def line(self) -> str:
        if self.fraction is None:
            return "CPU steal during the run: unknown (no /proc/stat)"
        return f"CPU steal during the run: {100 * self.fraction:.0f} % of {os.cpu_count()} CPUs"

"""What the machine was doing during a benchmark: CPU time the hypervisor gave to others.

On a shared VM the "steal" column of /proc/stat counts the time a virtual CPU wanted to run
but the host ran something else. Two processes on a 2-CPU guest then get less than two CPUs,
and wall-clock figures (and parallel speed-ups) drop with no change in the code. Benchmarks
print `CpuSteal` figures beside their own so a slow run can be told from a slow host.

    with CpuSteal() as steal:
        ...
    print(steal.line())   # "CPU steal during the run: 12 % of 2 CPUs"

`describe()` names the machine and the software (host, CPU model, CPUs, Python, exudyn, numba,
numpy) and `revision()` the code (the commit, and the tracked files that differ from it), for
the header of a `bench/RESULTS.md` entry.
"""
from __future__ import annotations

import os
import platform
import subprocess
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


def _cpu_model() -> str:
    """The CPU's model name from /proc/cpuinfo, else what `platform` knows."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def describe() -> str:
    """The machine and software as one line: host, CPU model, CPUs; python, exudyn, numba, numpy."""
    from importlib.metadata import PackageNotFoundError, version

    parts = [f"python {platform.python_version()}"]
    for package in ("exudyn", "numba", "numpy"):
        try:
            parts.append(f"{package} {version(package)}")
        except PackageNotFoundError:
            pass
    return f"{platform.node()}, {_cpu_model()}, {os.cpu_count()} CPUs; {', '.join(parts)}"


def revision(root: Path | None = None) -> str:
    """The checkout's commit (short hash), and the tracked files that differ from it, if any."""
    root = root or Path(__file__).resolve().parents[1]
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "diff", "--name-only", "HEAD"], cwd=root, capture_output=True,
                               text=True, check=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        return "unknown (no git)"
    if not dirty:
        return commit
    shown = ", ".join(dirty[:4]) + (f" and {len(dirty) - 4} more" if len(dirty) > 4 else "")
    return f"{commit} + uncommitted changes to {shown}"

"""How many CPUs this process may use: the default worker count.

Input: none (`usable_cpus()`), or a root folder standing for / (tests). Output: a whole number
of at least 1: the CPUs of this process's affinity mask (taskset, a container's cpuset),
lowered to its cgroup's CPU quota rounded up (docker --cpus, a Kubernetes limit), where
os.cpu_count() would count every CPU of the machine.

The quota is cgroup v2's `cpu.max` ("QUOTA PERIOD", or "max" for none) or cgroup v1's
`cpu.cfs_quota_us` / `cpu.cfs_period_us` (-1 for none), in the process's own cgroup (read
from /proc/self/cgroup), then in the cgroup root (how a container mounts its own).
"""
from __future__ import annotations

import math
import os


def _read(path: str) -> str | None:
    try:
        with open(path) as f:
            return f.read().strip()
    except (OSError, UnicodeDecodeError):
        return None


def _quota(root: str) -> float | None:
    """The cgroup CPU quota in CPUs, or None where there is none (or none can be read)."""
    v2, v1 = "", ""
    for line in (_read(os.path.join(root, "proc/self/cgroup")) or "").splitlines():
        parts = line.split(":", 2)
        if len(parts) == 3 and parts[0] == "0" and not parts[1]:
            v2 = parts[2]
        elif len(parts) == 3 and "cpu" in parts[1].split(","):
            v1 = parts[2]
    cg = os.path.join(root, "sys/fs/cgroup")
    for group in dict.fromkeys((v2.lstrip("/"), "")):   # its own cgroup, then the root
        text = _read(os.path.join(cg, group, "cpu.max"))
        if text:
            quota, _, period = text.partition(" ")
            if quota == "max":
                return None
            try:
                return int(quota) / int(period or 100_000)
            except ValueError:
                return None
    for group in dict.fromkeys((v1.lstrip("/"), "")):
        for folder in ("cpu", "cpu,cpuacct"):
            quota = _read(os.path.join(cg, folder, group, "cpu.cfs_quota_us"))
            period = _read(os.path.join(cg, folder, group, "cpu.cfs_period_us"))
            if quota and period:
                try:
                    q, p = int(quota), int(period)
                except ValueError:
                    return None
                return q / p if q > 0 and p > 0 else None
    return None


def usable_cpus(root: str = "/") -> int:
    try:
        n = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):   # not on Linux
        n = os.cpu_count() or 1
    quota = _quota(root)
    if quota is not None and quota > 0:
        n = min(n, math.ceil(quota))   # 1.5 CPUs of quota keep two workers busy part-time
    return max(1, n)

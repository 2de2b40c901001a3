"""Where the benchmarks write their tables: a Markdown page under docs/benchmarks/ that says which
benchmark wrote it, when, and on what machine."""

import datetime
import os
import platform
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PAGES = os.path.join(REPO, "docs", "benchmarks")


def cpu_model():
    if os.path.exists("/proc/cpuinfo"):
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    return platform.processor() or platform.machine()


def machine(extra=""):
    """One line: the CPU, cores, Python and numpy (and `extra`, e.g. the Blender release)."""
    import numpy
    parts = [cpu_model(), f"{os.cpu_count()} cores", f"Python {platform.python_version()}",
             f"numpy {numpy.__version__}"] + ([extra] if extra else [])
    if hasattr(os, "getloadavg"):
        parts.append(f"load average {os.getloadavg()[0]:.1f} at the end")
    return ", ".join(parts)


def write_page(name, title, script, intro, rows, extra="", notes=""):
    """Write docs/benchmarks/<name>.md: the title, who wrote it and where, the intro, the table rows
    (Markdown lines) and closing notes. Returns the path."""
    os.makedirs(PAGES, exist_ok=True)
    path = os.path.join(PAGES, f"{name}.md")
    command = " ".join([f"bench/{os.path.basename(script)}"] + sys.argv[1:])
    with open(path, "w", encoding="utf-8") as out:
        out.write(f"# {title}\n\n")
        out.write(f"Written by `{command}` on {datetime.date.today().isoformat()}: {machine(extra)}.\n\n")
        if intro:
            out.write(intro.strip() + "\n\n")
        out.write("\n".join(rows) + "\n")
        if notes:
            out.write("\n" + notes.strip() + "\n")
    return path

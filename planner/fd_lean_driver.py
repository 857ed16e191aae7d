"""Fast Downward's translator and search in one interpreter: its driver without the two start-ups.

Fast Downward's driver (``fast-downward.py``, www.fast-downward.org/PlannerUsage) starts a Python
interpreter of its own, which starts another for the translator (``python -m
fast_downward.translate``), which writes ``output.sas`` for the search binary. On a small task the
two interpreter start-ups cost about as much as the translation itself. This script is what the
driver does for one alias or search configuration, in one interpreter: it runs the translator
module as ``-m`` would (same arguments, same exit codes, same SIGXCPU handler), then replaces
itself with the search binary reading the translation on stdin, so the search's exit code is
the process's, as the driver passes it on. Killing the process kills whichever part is running.

A portfolio alias (or anything this script does not read) is handed to the real driver with the
arguments unchanged. It runs under ``python -S``: nothing here, nor in the translator, needs more
than the standard library.

Usage (the driver's own options, in the order unified-planning writes them)::

    python -S fd_lean_driver.py DOWNWARD_DIR [--plan-file P] [--search-time-limit T] [--log-level L]
        [--sas-file S] [--alias A] DOMAIN PROBLEM [--translate-options ...] [--search-options ...]
"""

from __future__ import annotations

import os
import resource
import runpy
import sys
from pathlib import Path

TRANSLATE_CRITICAL_ERROR = 30  # driver/returncodes.py: the translator crashed without its own code
DRIVER_INPUT_ERROR = 2  # driver/returncodes.py: the driver's own usage error
VALUED = {"--plan-file", "--search-time-limit", "--log-level", "--sas-file", "--alias"}


def _parse(argv: list[str]) -> dict[str, object] | None:
    """Return the options, inputs, translate and search options; None for anything else."""
    options: dict[str, object] = {"--plan-file": "sas_plan", "--sas-file": "output.sas"}
    inputs: list[str] = []
    translate: list[str] = []
    search: list[str] = []
    target: list[str] | None = None
    i = 0
    while i < len(argv):
        arg = argv[i]
        if arg == "--translate-options":
            target = translate
        elif arg == "--search-options":
            target = search
        elif target is not None:
            target.append(arg)
        elif arg in VALUED and i + 1 < len(argv):
            options[arg] = argv[i + 1]
            i += 1
        elif arg.startswith("--"):
            return None  # an option of the driver this script does not implement
        else:
            inputs.append(arg)
        i += 1
    if len(inputs) != 2 or (search and "--alias" in options) or not (search or "--alias" in options):
        return None
    options.update(inputs=inputs, translate=translate, search=search)
    return options


def _search_options(downward: Path, options: dict[str, object]) -> list[str] | None:
    """Return the search binary's options: an alias's configuration, or those given; None: a portfolio."""
    search = options["search"]
    assert isinstance(search, list)
    if search:
        return search
    sys.path.insert(0, str(downward))
    from driver import aliases  # Fast Downward's own table of aliases

    name = str(options["--alias"])
    if name not in aliases.ALIASES:
        return None
    return [x.replace(" ", "").replace("\n", "") for x in aliases.ALIASES[name]]


def _translate(downward: Path, inputs: list[str], sas_file: str, translate: list[str]) -> int:
    """Run ``python -m fast_downward.translate`` in this interpreter; return its exit code."""
    sys.path.insert(0, str(downward / "builds" / "release" / "bin"))
    sys.argv = ["translate", *inputs, "--sas-file", sas_file, *translate]
    try:
        runpy.run_module("fast_downward.translate", run_name="__main__", alter_sys=True)
    except SystemExit as done:
        code = done.code
        return code if isinstance(code, int) else (0 if code is None else TRANSLATE_CRITICAL_ERROR)
    return 0


def _limit_search_time(seconds: str | None) -> None:
    """Set the CPU limit the driver sets for the search (driver/limits.py, ``set_time_limit``)."""
    if seconds is None:
        return
    limit = int(float(seconds.rstrip("s")))
    _, hard = resource.getrlimit(resource.RLIMIT_CPU)
    if hard == resource.RLIM_INFINITY or limit + 1 <= hard:
        resource.setrlimit(resource.RLIMIT_CPU, (limit, limit + 1))


def main(argv: list[str]) -> int:
    """Translate, then become the search; hand what this script does not read to the real driver."""
    if not argv:
        print("usage: fd_lean_driver.py DOWNWARD_DIR DRIVER-ARGS...", file=sys.stderr)
        return DRIVER_INPUT_ERROR
    downward, driver_args = Path(argv[0]), argv[1:]
    options = _parse(driver_args)
    search = _search_options(downward, options) if options is not None else None
    if options is None or search is None:
        driver = str(downward / "fast-downward.py")
        os.execv(sys.executable, [sys.executable, driver, *driver_args])
    inputs, translate = options["inputs"], options["translate"]
    assert isinstance(inputs, list) and isinstance(translate, list)
    sas_file, plan_file = str(options["--sas-file"]), str(options["--plan-file"])
    code = _translate(downward, inputs, sas_file, translate)
    if code != 0:
        return TRANSLATE_CRITICAL_ERROR if code == 1 else code
    binary = str(downward / "builds" / "release" / "bin" / "downward")
    sys.stdout.flush()
    sys.stderr.flush()
    _limit_search_time(options.get("--search-time-limit"))  # type: ignore[arg-type]
    stdin = os.open(sas_file, os.O_RDONLY)
    os.dup2(stdin, 0)
    os.close(stdin)
    os.execv(binary, [binary, *search, "--internal-plan-file", plan_file])
    return 0  # not reached: execv replaces the process


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))

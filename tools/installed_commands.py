"""The generator's commands of the installed wheel (installed as ``quatspec/_commands.py``).

``pip install 'quatspec[generator]'`` ships quatspec's spec and generator as they are in the
repository, under ``quatspec/_source/`` (``spec/``, ``generator/`` and the ``pyproject.toml``
the generator reads the version from): they import each other as the top-level packages
``spec`` and ``generator``, so each command below puts that folder on ``sys.path`` for its
own process only, and nothing is installed under those generic names.

  quatspec-generate ...   python -m generator ... of a clone (docs/your-own-functions.md)
  quatspec-vectors ...    python -m conformance.vectors ... of a clone (--spec FILE --out DIR)

The generator's cache goes to ``~/.cache/quatspec/generator`` (``QUATSPEC_GENERATOR_CACHE``
or ``--cache DIR`` elsewhere), not into site-packages.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

SOURCE = Path(__file__).resolve().parent / "_source"


def _prepare(prog: str) -> None:
    if not (SOURCE / "spec").is_dir():
        raise SystemExit(f"{prog}: this quatspec installation has no spec/generator ({SOURCE} is missing)")
    for name in ("sympy", "jinja2"):
        try:
            __import__(name)
        except ImportError:
            raise SystemExit(f"{prog}: needs {name}: pip install 'quatspec[generator]'") from None
    sys.path.insert(0, str(SOURCE))
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "quatspec" / "generator"
    os.environ.setdefault("QUATSPEC_GENERATOR_CACHE", str(cache))


def generate() -> int:
    _prepare("quatspec-generate")
    from generator.__main__ import main

    return main(sys.argv[1:])


def vectors() -> int:
    _prepare("quatspec-vectors")
    from quatspec.conformance.vectors import main

    return main(sys.argv[1:])

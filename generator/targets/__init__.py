"""One folder per target: its printer, its configuration and its templates.

Each target module exposes ``NAME`` and ``render(ops, lowered, conventions) -> {relative
path: text}``; adding a target means adding a folder here and its name to ``TARGETS``.
"""

TARGETS = ["c", "numpy", "casadi"]

"""fcswarm tools: log reader, metrics, analysis of the formation-containment SITL runs.

Sub-modules: ``lcmlog`` (the one LCM log reader), ``metrics`` (SPEC sec 6, pure
functions on arrays; ``hull`` and ``topology`` are re-exported there), ``analysis``
(log -> metrics.json and plots), ``logtools`` (``fcswarm info`` and ``export``), ``cli``
(the ``fcswarm`` command).

The LCM types of ``lcmtypes/*.lcm`` are generated (``make lcmtypes``) into
``build/host/lcmgen/python/fcswarm``; that directory is joined to this package,
so ``fcswarm.truth_t`` etc. are the generated classes (see ``fcswarm.lcmgen``).
"""

__version__ = "0.1.0"


def __getattr__(name):
    # Generated LCM classes (names ending in _t), bound on first use.
    if name.endswith("_t") and not name.startswith("_"):
        from . import lcmgen

        classes = lcmgen.load()
        if name in classes:
            return classes[name]
    raise AttributeError(f"module 'fcswarm' has no attribute {name!r}")

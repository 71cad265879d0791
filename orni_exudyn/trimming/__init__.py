"""Trim methods: the shooting trim (``shooting.py``) and the time-marching one
(``time_marching.py``)."""

#: the trim methods, by the name the API and the CLI take
TRIM_METHODS = ("shooting", "time")
#: the trim method of trim(), sweep(), study plans and the CLI's trim, sweep and run
DEFAULT_METHOD = "shooting"
